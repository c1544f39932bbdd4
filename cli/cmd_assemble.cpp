// `aobake assemble LAYOUT -o DIR`: composite a level's instances (bake/level_assembly.h).
#include <cstdio>
#include <filesystem>

#include "bake/level_assembly.h"
#include "cli/commands.h"
#include "cli/terminal.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct AssembleArgs {
  std::string layout, outDir, tclip;
  bool noDirection = false, gltf = false, glb = false, json = false, quiet = false;
  int threads = 0;
};

int runAssemble(const AssembleArgs& a, const Context& ctx) {
  setThreads(a.threads);
  Terminal term(a.quiet);
  AssembleOptions o;
  o.model = a.noDirection ? OcclusionModel::Simple : OcclusionModel::Directional;
  o.tclipFile = fs::u8path(a.tclip);
  o.gltf = a.gltf;
  o.glb = a.glb;
  o.commandLine = ctx.commandLine;
  nlohmann::json m = assembleLevel(fs::u8path(a.layout), fs::u8path(a.outDir), o, term.progress("assemble"),
                                   [&](const std::string& l) { term.warn(l); });
  term.endProgress();
  const auto& t = m["totals"];
  char line[512];
  std::snprintf(line, sizeof line,
                "assembled %zu instances (%zu maps written, the others keep their block's map), %.3g texel-neighbour "
                "evaluations in %.2f s (%.3g /s), %s",
                t["instances"].get<size_t>(), t["written"].get<size_t>(), t["evaluations"].get<double>(),
                m["compositeSeconds"].get<double>(), m["evaluationsPerSecond"].get<double>(),
                m["variant"].get<std::string>().c_str());
  term.info(line);
  if (a.json) std::printf("%s\n", m.dump(2).c_str());
  return 0;
}

}  // namespace

Runner addAssembleCommand(CLI::App& app) {
  auto a = std::make_shared<AssembleArgs>();
  CLI::App* c = app.add_subcommand("assemble", "Composite a level's AO maps from its blocks' maps and neighbours' grids");
  c->footer("\nWrites INSTANCE.ao.exr and INSTANCE.ao.png for every instance whose map some neighbour's grid changes,\n"
            "manifest.json (instance -> map; the block's own map when nothing changed it), with --gltf level.gltf + level.bin,\n"
            "and with --glb level.glb (the same level in one file, every map embedded: for large levels).\n\n"
            "Example:\n  aobake assemble samples/layouts/dungeon.json -o out/dungeon --glb\n");
  c->add_option("layout", a->layout, "Layout file (JSON)")->required();
  c->add_option("-o,--output", a->outDir, "Output folder")->required();
  c->add_flag("--no-direction", a->noDirection, "Simple variant: AO_j = A_j, ignoring the average occluded direction");
  c->add_option("--tclip", a->tclip, "A T_clip table from 'aobake tclip', read bilinearly as a shader would (default: the closed form)");
  c->add_flag("--gltf", a->gltf, "Also write level.gltf: the level with each instance's map as its occlusionTexture");
  c->add_flag("--glb", a->glb, "Also write level.glb: the same level as one file with every map embedded");
  c->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->default_val(0);
  c->add_flag("--json", a->json, "Print the manifest as JSON on stdout");
  c->add_flag("-q,--quiet", a->quiet, "Print errors only");
  return [a](const Context& ctx) { return runAssemble(*a, ctx); };
}

}  // namespace aobake::cli
