// One block's whole bake, from its glTF file to its outputs in a folder (the work of `aobake bake` per
// input): load, rasterize texels, trace AO, fill the gutter, write NAME.ao.exr, NAME.ao.png,
// NAME.position.exr, NAME.normal.exr, optionally NAME.error.exr, and NAME.bake.json (README "Outputs").
// Skips the block when its outputs are up to date (same input hash and parameters) unless forced.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake/runtime/progress.h"
#include "bake/trace/uv_quality.h"

namespace aobake {

struct BakeOptions {
  int resolution = 512;        // map width and height in texels (1..16384)
  int samples = 256;           // rays per texel (fixed count)
  double targetError = 0.0;    // > 0: adaptive sampling to this standard error instead of `samples`
  int maxSamples = 16384;      // cap per texel for targetError
  float distance = 1.0f;       // ray distance D in metres; INFINITY = unbounded (the thesis's rays)
  int gutter = -1;             // gutter width in texels; -1 = defaultGutter(resolution)
  int supersample = 1;         // K: K x K sub-samples per texel
  int uvSet = 0;               // TEXCOORD_n the maps are laid out on
  bool ignoreBackfaces = false;  // back faces of single-sided materials let rays through
  bool errorMap = false;       // also write NAME.error.exr
  uint64_t seed = 0;           // sampling seed
  bool force = false;          // bake even when the outputs are up to date
  bool allowExternal = false;  // accept glTF buffer URIs outside the asset's folder
  std::vector<std::string> ignoreExtensions;  // required glTF extensions to load anyway (--ignore-extension)
  bool unwrap = false;         // bake on a copy with generated lightmap UVs (NAME.unwrapped.glb, bake/uv_unwrap.h)
  bool allowOverlap = false;   // bake a UV set that the quality check refuses (bake/uv_quality.h)
  // AO grid (DESIGN.md 3.4)
  bool grid = true;            // write NAME.grid.exr
  int gridPoints = 32;         // points along the grid box's longest axis
  int gridSamples = 1024;      // full-sphere rays per grid point
  bool gridDirection = true;   // store the average occluded direction (X, Y, Z)
  float gridMargin = 0.5f;     // with distance = inf: box growth per side, relative to the block's size
  // --isa: the instruction set Embree's kernels use (bake/trace/ray_scene.h setEmbreeIsa); "" = the best
  // the CPU has. Recorded in the report; not part of the up-to-date key, as maps measured bit-identical
  // across sse2, sse4.2, avx, avx2 and avx512 (tests/test_farm.cpp checks it on the machine it runs on).
  std::string isa;
  std::string commandLine;     // recorded in every output's header
};

// Messages for the user (warnings), built whole and handed over once; may be called from any thread.
using LogFn = std::function<void(const std::string& line)>;

struct BlockBakeResult {
  std::string name;            // the block's name (its file stem)
  bool skipped = false;        // outputs were up to date
  nlohmann::json report;       // the content of NAME.bake.json
  std::filesystem::path reportFile;             // DIR/NAME.bake.json
  std::vector<std::filesystem::path> inputs;    // the files the block was read from (glTF, buffers, images)
  std::vector<std::filesystem::path> outputs;   // every file the bake wrote (or found up to date), report last
};

// The parameters that determine a block's outputs (also what the up-to-date check compares).
nlohmann::json bakeParameters(const BakeOptions& opt);

// Estimated peak memory of a bake in bytes (texels, samples, maps, the Embree scene).
size_t estimateBakeBytes(size_t triangles, size_t vertices, const BakeOptions& opt);

// A UV set's measures as NAME.bake.json records them ("uvQuality") and `aobake inspect` prints them.
nlohmann::json uvQualityJson(const UvQuality& q);

// The block name of an input file: its stem (wall.glb -> wall).
std::string blockName(const std::filesystem::path& input);

// The block files named by the command line: a file as it is; a folder as the .gltf and .glb files
// directly inside it (sorted by name; not its subfolders, and not the NAME.unwrapped.glb copies a bake
// with --unwrap writes). Throws InputError for a folder without any.
std::vector<std::filesystem::path> expandBlockInputs(const std::vector<std::filesystem::path>& args);

// Throws InputError (bad input or parameters), OutputError, InterruptedError.
BlockBakeResult bakeBlockFile(const std::filesystem::path& input, const std::filesystem::path& outDir,
                              const BakeOptions& opt, const ProgressFn& progress = {}, const LogFn& log = {});

}  // namespace aobake
