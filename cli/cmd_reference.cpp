// `aobake reference LAYOUT -o DIR`: the whole level ray-traced (bake/reference_bake.h).
#include <cstdio>
#include <filesystem>

#include "bake/runtime/errors.h"
#include "bake/runtime/file_io.h"
#include "bake/pipeline/reference_bake.h"
#include "cli/commands.h"
#include "cli/terminal.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct ReferenceArgs {
  std::string layout, outDir, shard;
  int threads = 0;
  bool json = false, quiet = false, merge = false;
  ReferenceOptions opt;
};

int runReference(ReferenceArgs& a, const Context& ctx) {
  setThreads(a.threads);
  Terminal term(a.quiet);
  a.opt.commandLine = ctx.commandLine;
  if (!a.shard.empty()) a.opt.shard = parseShard(a.shard);
  if (a.merge) {
    nlohmann::json m = mergeReferenceShards(fs::u8path(a.layout), fs::u8path(a.outDir), a.opt,
                                            [&](const std::string& l) { term.warn(l); });
    term.info("reference: merged the manifests of " + std::to_string(m["totals"]["instances"].get<size_t>()) +
              " instances into " + pathString(fs::u8path(a.outDir) / "manifest.json"));
    if (a.json) std::printf("%s\n", m.dump(2).c_str());
    return 0;
  }
  nlohmann::json m = referenceLevel(fs::u8path(a.layout), fs::u8path(a.outDir), a.opt, term.progress("reference"),
                                    [&](const std::string& l) { term.warn(l); });
  term.endProgress();
  char line[256];
  std::snprintf(line, sizeof line, "reference: %zu instances, %.3g rays in %.2f s (%.3g rays/s), %zu hidden texels (%zu in contact, %zu enclosed)",
                m["totals"]["instances"].get<size_t>(), m["totals"]["rays"].get<double>(), m["seconds"].get<double>(),
                m["raysPerSecond"].get<double>(), m["totals"]["hiddenTexels"].get<size_t>(),
                m["totals"]["contactTexels"].get<size_t>(), m["totals"]["enclosedTexels"].get<size_t>());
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
            "Hidden texels: a texel in contact with another instance (a probe from just behind it along its normal finds a\n"
            "neighbour's surface within the contact distance: a chair's foot on a floor, a wall's end pressed on another) or\n"
            "enclosed (most of its rays hit back faces or hit within the contact distance) is hidden: no camera sees it. Its V\n"
            "is 0 and INSTANCE.hidden.exr (Y = 1) marks it; the manifest counts hidden, contact and enclosed texels, and\n"
            "'aobake compare' leaves hidden texels out of its visible figures. The contact distance is --contact times D\n"
            "(times the block's size when D is unbounded); --contact 0 keeps the literal AO of every texel.\n\n"
            "Shards (a farm): N processes run '--shard I/N' into the same DIR, then '--merge' writes manifest.json; the maps\n"
            "are byte-identical to one run's and the manifest differs only in its timings.\n\n"
            "Example:\n  aobake reference samples/layouts/room.json -o out/room_reference --samples 512\n");
  c->add_option("layout", a->layout, "Layout file (JSON)")->required();
  c->add_option("-o,--output", a->outDir, "Output folder")->required();
  auto* s = c->add_option("--samples", a->opt.samples, "Rays per texel (default: each block's bake setting)");
  c->add_option("--target-error", a->opt.targetError, "Sample adaptively to this standard error per texel")->excludes(s);
  c->add_option("--max-samples", a->opt.maxSamples, "Cap on rays per texel with --target-error")->default_val(16384);
  c->add_option("--contact", a->opt.contactFraction,
                "Contact distance for hidden texels, as a fraction of D (0 = no hidden texels)")
      ->check(CLI::Range(0.0, 0.5))
      ->default_val(0.01);
  c->add_flag("--gltf", a->opt.gltf, "Also write level.gltf: the level with each instance's reference map as its occlusionTexture");
  c->add_flag("--glb", a->opt.glb, "Also write level.glb: the same as one file with every map embedded");
  auto* shard = c->add_option("--shard", a->shard,
                               "I/N: trace only the instances k with k mod N = I (layout order) and write "
                               "manifest.shard-I-of-N.json; join the N shards with --merge");
  c->add_flag("--merge", a->merge, "Join the shard manifests in DIR into manifest.json (with --gltf / --glb the level)")
      ->excludes(shard);
  c->add_option("--isa", a->opt.isa, "Pin the instruction set of Embree's kernels (sse2, sse4.2, avx, avx2, avx512)")
      ->check(CLI::IsMember({"sse2", "sse4.2", "avx", "avx2", "avx512"}));
  c->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->default_val(0);
  c->add_flag("--json", a->json, "Print the manifest as JSON on stdout");
  c->add_flag("-q,--quiet", a->quiet, "Print errors only");
  return [a](const Context& ctx) { return runReference(*a, ctx); };
}

}  // namespace aobake::cli
