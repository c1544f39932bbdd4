// `aobake bake IN... -o DIR`: bake every input block's maps (bake/block_bake.h).
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <set>

#include <nlohmann/json.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/shard.h"
#include "bake/runtime/errors.h"
#include "cli/commands.h"
#include "cli/terminal.h"
#include "formats/depfile.h"
#include "formats/file_util.h"
#include "bake/runtime/layout.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct BakeArgs {
  std::vector<std::string> inputs;
  std::string outDir, layout, shard, depfile;
  std::string distance = "1.0";
  int threads = 0;
  bool json = false, quiet = false, noGrid = false, noDirection = false;
  BakeOptions opt;
};

int runBake(BakeArgs& a, const Context& ctx) {
  setThreads(a.threads);
  a.opt.distance = parseDistance(a.distance);
  a.opt.commandLine = ctx.commandLine;
  a.opt.grid = !a.noGrid;
  a.opt.gridDirection = !a.noDirection;
  Terminal term(a.quiet);
  {
    std::vector<fs::path> args;
    for (const auto& in : a.inputs) args.push_back(fs::u8path(in));
    a.inputs.clear();
    for (const auto& p : expandBlockInputs(args)) a.inputs.push_back(pathString(p));
  }
  if (!a.layout.empty()) {
    // Only the blocks the layout uses: a layout names each block by its NAME.bake.json.
    Layout layout = readLayout(fs::u8path(a.layout));
    std::set<std::string> wanted;
    for (const auto& name : layout.blockNames) {
      std::string f = pathString(layout.blocks.at(name).filename());
      const std::string suffix = ".bake.json";
      if (f.size() > suffix.size() && f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0)
        f = f.substr(0, f.size() - suffix.size());
      wanted.insert(f);
    }
    std::vector<std::string> keep;
    std::set<std::string> found;
    for (const auto& in : a.inputs) {
      std::string n = blockName(fs::u8path(in));
      if (wanted.count(n)) keep.push_back(in), found.insert(n);
    }
    for (const auto& w : wanted)
      if (!found.count(w)) term.warn("warning: " + a.layout + " uses block \"" + w + "\", which no input provides");
    term.info(a.layout + ": baking " + std::to_string(keep.size()) + " of " + std::to_string(a.inputs.size()) +
              " inputs (the blocks the layout uses)");
    a.inputs = keep;
  }
  std::set<std::string> names;
  for (const auto& in : a.inputs) {
    std::string n = blockName(fs::u8path(in));
    if (!names.insert(n).second)
      throw UsageError("two inputs have the block name \"" + n + "\"; their outputs would collide in " + a.outDir);
  }
  if (!a.shard.empty()) {
    // This process's share: the inputs sorted by block name, every N-th from I.
    const Shard sh = parseShard(a.shard);
    std::vector<std::string> sorted = a.inputs, mine;
    std::sort(sorted.begin(), sorted.end(), [](const std::string& x, const std::string& y) {
      return blockName(fs::u8path(x)) < blockName(fs::u8path(y));
    });
    for (size_t k = 0; k < sorted.size(); ++k)
      if (sh.takes(k)) mine.push_back(sorted[k]);
    term.info("shard " + sh.name() + ": baking " + std::to_string(mine.size()) + " of " + std::to_string(sorted.size()) + " blocks");
    a.inputs = mine;
  }
  nlohmann::json all = nlohmann::json::array();
  int code = 0;
  std::vector<DepfileRule> deps;
  for (const auto& in : a.inputs) {
    const fs::path input = fs::u8path(in);
    try {
      BlockBakeResult r = bakeBlockFile(input, fs::u8path(a.outDir), a.opt, term.progress(blockName(input)),
                                        [&](const std::string& l) { term.warn(l); });
      term.endProgress();
      if (r.skipped) {
        term.info(r.name + ": up to date (use --force to bake again)");
      } else {
        const auto& ao = r.report["ao"];
        char line[512];
        std::snprintf(line, sizeof line, "%s: %d x %d, %zu texels covered, %.3g rays in %.2f s (%.3g rays/s), est. error RMS %.4f max %.4f",
                      r.name.c_str(), a.opt.resolution, a.opt.resolution, r.report["texels"]["covered"].get<size_t>(),
                      ao["raysCast"].get<double>(), ao["seconds"].get<double>(), ao["raysPerSecond"].get<double>(),
                      ao["rmsError"].get<double>(), ao["maxError"].get<double>());
        term.info(line);
      }
      if (!a.depfile.empty()) {
        deps.push_back({r.reportFile, r.inputs});
        // Up to date by content, though an input's time changed: the outputs become newer than it, as
        // the build system that ran this expects.
        if (r.skipped) touchFiles(r.outputs);
      }
      nlohmann::json entry = r.report;
      entry["status"] = r.skipped ? "up-to-date" : "baked";
      all.push_back(entry);
    } catch (const InterruptedError&) {
      term.endProgress();
      throw;
    } catch (const Error& e) {
      term.endProgress();
      term.error(e.what());
      all.push_back({{"block", blockName(input)}, {"input", in}, {"status", "failed"}, {"error", e.what()},
                     {"exitCode", int(e.code)}});
      if (code == 0) code = int(e.code);
    }
  }
  if (!a.depfile.empty()) writeDepfile(fs::u8path(a.depfile), deps);
  if (a.json) std::printf("%s\n", all.dump(2).c_str());
  return code;
}

}  // namespace

Runner addBakeCommand(CLI::App& app) {
  auto a = std::make_shared<BakeArgs>();
  BakeOptions d;
  CLI::App* c = app.add_subcommand("bake", "Bake AO, position and normal maps of glTF building blocks");
  c->footer(
      "\nOutputs per block NAME (the input's file stem) in DIR: NAME.ao.exr (V = 1 - AO, channel Y),\n"
      "NAME.ao.png (16-bit grey), NAME.position.exr and NAME.normal.exr (block space RGB, coverage in A),\n"
      "NAME.error.exr (with --error-map), NAME.grid.exr (the AO grid, unless --no-grid) and\n"
      "NAME.bake.json (parameters and figures).\n"
      "Blocks whose outputs are up to date (same input hash and parameters) are skipped.\n\n"
      "Example:\n  aobake bake samples/kit/*.glb -o out/kit --resolution 512 --samples 256 --distance 1.0\n");
  c->add_option("inputs", a->inputs, "glTF building blocks (.gltf or .glb), or folders of them")->required();
  c->add_option("-o,--output", a->outDir, "Output folder")->required();
  c->add_option("--resolution", a->opt.resolution, "Map width and height in texels (1..16384)")->default_val(d.resolution);
  auto* samples = c->add_option("--samples", a->opt.samples, "Rays per texel")->default_val(d.samples);
  c->add_option("--target-error", a->opt.targetError,
                "Sample adaptively: a texel's rays double in passes until its estimated standard error (pooled over "
                "the 5 x 5 texels around) is below this (e.g. 0.01)")
      ->excludes(samples);
  c->add_option("--max-samples", a->opt.maxSamples, "Cap on rays per texel with --target-error (counts are 64 x 2^k up to it)")->default_val(d.maxSamples);
  c->add_option("--distance", a->distance, "Ray distance D in metres, or inf (unbounded)")->default_str("1.0");
  c->add_option("--gutter", a->opt.gutter, "Gutter width in texels (default: resolution/128, at least 2)");
  c->add_option("--ss", a->opt.supersample, "Supersampling: K x K sub-samples per texel")->default_val(d.supersample);
  c->add_option("--uv", a->opt.uvSet, "UV set (TEXCOORD_n) the maps are laid out on")->default_val(d.uvSet);
  c->add_flag("--ignore-backfaces", a->opt.ignoreBackfaces, "Let rays pass through back faces of single-sided materials");
  c->add_flag("--error-map", a->opt.errorMap, "Also write NAME.error.exr (standard error, rays, inside flag)");
  c->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->default_val(0);
  c->add_option("--seed", a->opt.seed, "Sampling seed")->default_val(d.seed);
  c->add_flag("--force", a->opt.force, "Bake even when the outputs are up to date");
  c->add_flag("--allow-external", a->opt.allowExternal, "Read glTF buffers outside the asset's folder");
  c->add_option("--ignore-extension", a->opt.ignoreExtensions, "Load a block although it requires this glTF extension (repeatable): for extensions that do not change geometry")
      ->allow_extra_args(false);
  c->add_flag("--unwrap", a->opt.unwrap,
              "Generate lightmap UVs first (a copy NAME.unwrapped.glb in DIR with a new TEXCOORD set) and bake on them");
  c->add_flag("--allow-overlap", a->opt.allowOverlap,
              "Bake a UV set the quality check refuses (overlapping, zero-area or out-of-range UVs)");
  c->add_flag("--no-grid", a->noGrid, "Do not bake the AO grid (NAME.grid.exr)");
  c->add_option("--grid", a->opt.gridPoints, "Grid points along the grid box's longest axis (others in proportion, >= 2)")
      ->default_val(d.gridPoints);
  c->add_option("--grid-samples", a->opt.gridSamples, "Full-sphere rays per grid point")->default_val(d.gridSamples);
  c->add_flag("--no-direction", a->noDirection, "Grids without the average occluded direction (channel A only)");
  c->add_option("--grid-margin", a->opt.gridMargin,
                "With --distance inf: grid box growth per side, relative to the block's largest extent")
      ->default_val(d.gridMargin);
  c->add_option("--depfile", a->depfile,
                "Write a Makefile-syntax dependency file: per block, NAME.bake.json depends on its glTF, buffers and images "
                "(for Ninja deps = gcc, Make, CMake DEPFILE); an up-to-date block's outputs get the current time");
  c->add_option("--shard", a->shard,
                "I/N: bake only this process's share, every N-th block from I in order of block name (a farm's array "
                "task; the N shards' outputs equal one run's)");
  c->add_option("--isa", a->opt.isa,
                "Pin the instruction set of Embree's kernels (sse2, sse4.2, avx, avx2, avx512; default: the best the CPU has). "
                "Maps are bit-identical across them (README, Baking on a farm); recorded in the report")
      ->check(CLI::IsMember({"sse2", "sse4.2", "avx", "avx2", "avx512"}));
  c->add_option("--layout", a->layout, "Bake only the inputs this layout uses (matched by block name)");
  c->add_flag("--json", a->json, "Print the reports as JSON on stdout");
  c->add_flag("-q,--quiet", a->quiet, "Print errors only");
  return [a](const Context& ctx) { return runBake(*a, ctx); };
}

}  // namespace aobake::cli
