// `aobake reference LAYOUT -o DIR`: the whole level ray-traced (bake/reference_bake.h).
#include <cstdio>
#include <filesystem>

#include "bake/errors.h"
#include "bake/reference_bake.h"
#include "cli/commands.h"
#include "cli/terminal.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct ReferenceArgs {
  std::string layout, outDir;
  int threads = 0;
  bool json = false, quiet = false;
  ReferenceOptions opt;
};

int runReference(ReferenceArgs& a, const Context& ctx) {
  setThreads(a.threads);
  Terminal term(a.quiet);
  a.opt.commandLine = ctx.commandLine;
  nlohmann::json m = referenceLevel(fs::u8path(a.layout), fs::u8path(a.outDir), a.opt, term.progress("reference"),
                                    [&](const std::string& l) { term.warn(l); });
  term.endProgress();
  char line[256];
  std::snprintf(line, sizeof line, "reference: %zu instances, %.3g rays in %.2f s (%.3g rays/s)",
                m["totals"]["instances"].get<size_t>(), m["totals"]["rays"].get<double>(), m["seconds"].get<double>(),
                m["raysPerSecond"].get<double>());
  term.info(line);
  if (a.json) std::printf("%s\n", m.dump(2).c_str());
  return 0;
}

}  // namespace

Runner addReferenceCommand(CLI::App& app) {
  auto a = std::make_shared<ReferenceArgs>();
  CLI::App* c = app.add_subcommand("reference", "Ray-trace a whole level: the ground truth the assembly approximates");
  c->footer("\nEvery instance's texels (the texel points of its block's maps) are traced against the whole level with the\n"
            "blocks' ray distance, sampler and seed. Writes INSTANCE.ao.exr / .ao.png and manifest.json, and with --gltf\n"
            "or --glb the level with these maps, as 'aobake assemble' does (to view the truth beside the assembly).\n\n"
            "Example:\n  aobake reference samples/layouts/room.json -o out/room_reference --samples 512\n");
  c->add_option("layout", a->layout, "Layout file (JSON)")->required();
  c->add_option("-o,--output", a->outDir, "Output folder")->required();
  auto* s = c->add_option("--samples", a->opt.samples, "Rays per texel (default: each block's bake setting)");
  c->add_option("--target-error", a->opt.targetError, "Sample adaptively to this standard error per texel")->excludes(s);
  c->add_option("--max-samples", a->opt.maxSamples, "Cap on rays per texel with --target-error")->default_val(16384);
  c->add_flag("--gltf", a->opt.gltf, "Also write level.gltf: the level with each instance's reference map as its occlusionTexture");
  c->add_flag("--glb", a->opt.glb, "Also write level.glb: the same as one file with every map embedded");
  c->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->default_val(0);
  c->add_flag("--json", a->json, "Print the manifest as JSON on stdout");
  c->add_flag("-q,--quiet", a->quiet, "Print errors only");
  return [a](const Context& ctx) { return runReference(*a, ctx); };
}

}  // namespace aobake::cli
