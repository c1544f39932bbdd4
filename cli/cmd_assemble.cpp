// `aobake assemble LAYOUT -o DIR`: composite a level's instances (bake/level_assembly.h).
#include <cstdio>
#include <filesystem>

#include "bake/pipeline/level_assembly.h"
#include "cli/commands.h"
#include "cli/terminal.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct AssembleArgs {
  std::string layout, outDir, tclip, previous, depfile, model = "cone", lookup = "plane";
  double lookupOffset = 0.0;
  bool noDirection = false, diagnostics = false, gltf = false, glb = false, json = false, quiet = false;
  int threads = 0;
};

int runAssemble(const AssembleArgs& a, const Context& ctx) {
  setThreads(a.threads);
  Terminal term(a.quiet);
  AssembleOptions o;
  o.model = a.noDirection || a.model == "simple" ? OcclusionModel::Simple : OcclusionModel::Cone;
  o.lookup = a.lookup == "plain" ? GridLookup::Plain : GridLookup::Plane;
  o.lookupOffset = a.lookupOffset;
  o.diagnostics = a.diagnostics;
  o.tclipFile = fs::u8path(a.tclip);
  o.gltf = a.gltf;
  o.glb = a.glb;
  o.previous = fs::u8path(a.previous);
  o.depfile = fs::u8path(a.depfile);
  o.commandLine = ctx.commandLine;
  nlohmann::json m = assembleLevel(fs::u8path(a.layout), fs::u8path(a.outDir), o, term.progress("assemble"),
                                   [&](const std::string& l) { term.warn(l); });
  term.endProgress();
  const auto& t = m["totals"];
  char line[512];
  std::snprintf(line, sizeof line,
                "assembled %zu instances (%zu composited; %zu maps written, the others keep their block's map), %.3g "
                "texel-neighbour evaluations in %.2f s (%.3g /s), model %s, lookup %s",
                t["instances"].get<size_t>(), t["composited"].get<size_t>(), t["written"].get<size_t>(),
                t["evaluations"].get<double>(),
                m["compositeSeconds"].get<double>(), m["evaluationsPerSecond"].get<double>(),
                m["model"].get<std::string>().c_str(), m["lookup"].get<std::string>().c_str());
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
            "Per texel of instance i: V = V_self * prod over neighbours j whose grid box holds the texel of (1 - AO_j).\n"
            "Model (--model): cone, AO_j = T_clip(n.d, A) (the occluded set as a cone about the average occluded\n"
            "direction d, clipped by the receiver's tangent plane), or simple, AO_j = A.\n"
            "Lookup (--lookup): plane gives no weight to the trilinear grid corners behind the receiver's tangent plane\n"
            "(they hold the occlusion of the half-space the receiver cannot see, which drew dark lines along flush seams\n"
            "and wall feet), except those whose occluded direction points into the receiver's half-space (d.n >= 1/2: a\n"
            "panel thinner than a cell between the texel and the corners in front), and interpolates A and A*d over the\n"
            "others; where no corner is left (rounding at a cell face) it falls back to plain, counted as planeFallbacks\n"
            "in the manifest. A neighbour whose block box (its grid box less D) lies wholly behind the texel's tangent\n"
            "plane casts nothing there, without a lookup (counted as behindPlane). plain is the thesis's trilinear lookup of\n"
            "A and d. The manifest and level.gltf (asset.extras.aobake) record the model and lookup.\n\n"
            "Incremental (--previous MANIFEST, usually DIR/manifest.json): an earlier run's manifest records each instance's\n"
            "matrix and grid box and each block's content hash; when its settings match, only the instances that a move,\n"
            "addition, removal or rebaked block can reach are composited and written again, the others keep that run's\n"
            "maps (bit-identical to a full run). Otherwise, or when the file does not exist, everything is assembled.\n\n"
            "Example:\n  aobake assemble samples/layouts/dungeon.json -o out/dungeon --glb\n"
            "  aobake assemble samples/layouts/dungeon.json -o out/dungeon --previous out/dungeon/manifest.json\n");
  c->add_option("layout", a->layout, "Layout file (JSON)")->required();
  c->add_option("-o,--output", a->outDir, "Output folder")->required();
  c->add_option("--model", a->model, "Occlusion model: cone (T_clip of the average occluded direction) or simple (A)")
      ->check(CLI::IsMember({"cone", "simple"}))
      ->default_val("cone");
  c->add_flag("--no-direction", a->noDirection, "The same as --model simple");
  c->add_option("--lookup", a->lookup, "Grid lookup: plane (tangent-plane-aware) or plain (trilinear, the thesis)")
      ->check(CLI::IsMember({"plane", "plain"}))
      ->default_val("plane");
  c->add_option("--lookup-offset", a->lookupOffset,
                "Plane lookup: take the trilinear weights this far along the normal, in grid point spacings (0..1)")
      ->check(CLI::Range(0.0, 1.0))
      ->default_val(0.0);
  c->add_option("--tclip", a->tclip, "A T_clip table from 'aobake tclip', read bilinearly as a shader would (default: the closed form)");
  c->add_flag("--diagnostics", a->diagnostics,
              "Also write INSTANCE.lookup.exr per written map: per texel, the neighbours whose lookup was 'facing' "
              "(within one grid cell of their solid) and the neighbours that occluded it");
  c->add_option("--previous", a->previous,
                "An earlier run's manifest.json: composite only the instances whose neighbourhood changed since");
  c->add_option("--depfile", a->depfile,
                "Write a Makefile-syntax dependency file: DIR/manifest.json depends on the layout and every report, map and "
                "grid it read (for Ninja deps = gcc, Make, CMake DEPFILE)");
  c->add_flag("--gltf", a->gltf, "Also write level.gltf: the level with each instance's map as its occlusionTexture");
  c->add_flag("--glb", a->glb, "Also write level.glb: the same level as one file with every map embedded");
  c->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->default_val(0);
  c->add_flag("--json", a->json, "Print the manifest as JSON on stdout");
  c->add_flag("-q,--quiet", a->quiet, "Print errors only");
  return [a](const Context& ctx) { return runAssemble(*a, ctx); };
}

}  // namespace aobake::cli
