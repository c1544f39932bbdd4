// A block's bake from file to outputs: see block_bake.h.
#include "bake/pipeline/block_bake.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "bake/trace/ao_bake.h"
#include "bake/runtime/errors.h"
#include "bake/trace/grid_bake.h"
#include "bake/trace/gutter.h"
#include "bake/pipeline/memory_budget.h"
#include "bake/trace/ray_scene.h"
#include "bake/trace/texel_raster.h"
#include "bake/trace/uv_quality.h"
#include "bake/uv/uv_unwrap.h"
#include "formats/bake_report.h"
#include "bake/runtime/exr_io.h"
#include "formats/file_util.h"
#include "formats/gltf_reader.h"
#include "bake/runtime/grid_file.h"
#include "formats/png_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {

std::string blockName(const fs::path& input) { return pathString(input.stem()); }

json uvQualityJson(const UvQuality& q) {
  return {{"zeroAreaFraction", q.zeroAreaFraction},
          {"overlapFraction", q.overlapFraction},
          {"outsideFraction", q.outsideFraction},
          {"min", {q.min.x, q.min.y}},
          {"max", {q.max.x, q.max.y}}};
}

std::vector<fs::path> expandBlockInputs(const std::vector<fs::path>& args) {
  std::vector<fs::path> out;
  for (const fs::path& a : args) {
    std::error_code ec;
    if (!fs::is_directory(a, ec)) {
      out.push_back(a);  // a file, or nothing: the bake of that input reports it
      continue;
    }
    std::vector<fs::path> found;
    for (fs::directory_iterator it(a, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path& p = it->path();
      std::string name = pathString(p.filename());
      std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
      auto endsWith = [&](const std::string& s) {
        return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
      };
      std::error_code fe;
      if (!(endsWith(".gltf") || endsWith(".glb")) || endsWith(".unwrapped.glb") || !fs::is_regular_file(p, fe)) continue;
      found.push_back(p);
    }
    if (ec) throw InputError(pathString(a) + ": cannot list the folder: " + ec.message());
    if (found.empty()) throw InputError(pathString(a) + ": a folder without .gltf or .glb files");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

json bakeParameters(const BakeOptions& o) {
  json p;
  p["resolution"] = o.resolution;
  if (o.targetError > 0) {
    p["targetError"] = o.targetError;
    p["maxSamples"] = o.maxSamples;
  } else {
    p["samples"] = o.samples;
  }
  p["distance"] = distanceToJson(o.distance);
  // The error estimate: a bake reported with another one is not up to date.
  p["estimator"] = "half-split";
  // Recorded only when used, so that reports of bakes without them keep their up-to-date key.
  if (o.allowExternal) p["allowExternal"] = true;
  if (!o.ignoreExtensions.empty()) {
    std::vector<std::string> ignored = o.ignoreExtensions;
    std::sort(ignored.begin(), ignored.end());
    ignored.erase(std::unique(ignored.begin(), ignored.end()), ignored.end());
    p["ignoreExtensions"] = ignored;
  }
  p["gutter"] = o.gutter < 0 ? defaultGutter(o.resolution) : o.gutter;
  p["supersample"] = o.supersample;
  p["uvSet"] = o.uvSet;
  p["ignoreBackfaces"] = o.ignoreBackfaces;
  p["errorMap"] = o.errorMap;
  p["seed"] = o.seed;
  p["unwrap"] = o.unwrap;
  p["allowOverlap"] = o.allowOverlap;
  if (o.grid) {
    p["grid"] = {{"points", o.gridPoints}, {"samples", o.gridSamples}, {"direction", o.gridDirection}};
    if (std::isinf(o.distance)) p["grid"]["margin"] = o.gridMargin;
  } else {
    p["grid"] = false;
  }
  p["aobakeVersion"] = AOBAKE_VERSION;
  return p;
}

size_t estimateBakeBytes(size_t triangles, size_t vertices, const BakeOptions& o) {
  size_t texels = size_t(o.resolution) * size_t(o.resolution);
  size_t k2 = size_t(o.supersample) * size_t(o.supersample);
  size_t raster = texels * (1 + 4 + 12 + 12) + texels * k2 * sizeof(TexelSample);
  size_t ao = texels * (4 + 4 + 4 + 1 + 1 + 4);  // visibility, error, rays, inside, capped, covered list
  size_t gutter = texels * (4 + 8 + 4 + 4 + 1);   // sources and the distance transform's planes
  size_t exr = texels * 4 * 4 * 2;                // the largest image (RGBA float) and its plane copies
  // Embree BVH and our per-triangle arrays, for the map's scene and the grid's (robust traversal), and
  // the mesh copied into the map's frame.
  size_t scene = (triangles * 120 + vertices * 40) * (o.grid ? 2 : 1) + triangles * 16 + vertices * 32;
  size_t grid = o.grid ? size_t(o.gridPoints) * o.gridPoints * o.gridPoints * (4 + 4 + 12 + 1 + 1 + 40) : 0;
  return raster + ao + gutter + exr + scene + grid;
}

namespace {

void validate(const BakeOptions& o) {
  if (o.resolution < 1 || o.resolution > 16384)
    throw InputError("--resolution " + std::to_string(o.resolution) + " is outside 1..16384");
  if (o.samples < 1 || o.samples > (1 << 24)) throw InputError("--samples " + std::to_string(o.samples) + " is outside 1..16777216");
  if (o.targetError < 0 || !std::isfinite(o.targetError)) throw InputError("--target-error must be a positive number");
  if (o.maxSamples < 1 || o.maxSamples > (1 << 24)) throw InputError("--max-samples must be in 1..16777216");
  if (!(o.distance > 0)) throw InputError("--distance must be > 0 (or inf)");
  if (o.supersample < 1 || o.supersample > 16) throw InputError("--ss must be in 1..16");
  if (o.gutter < -1 || o.gutter > 4096) throw InputError("--gutter must be in 0..4096");
  if (o.uvSet < 0 || o.uvSet > 31) throw InputError("--uv must be in 0..31");
  if (o.grid) {
    if (o.gridPoints < 2 || o.gridPoints > 1024) throw InputError("--grid must be in 2..1024");
    if (o.gridSamples < 1 || o.gridSamples > (1 << 24)) throw InputError("--grid-samples must be in 1..16777216");
    // Negative margins shrink the grid inside the block's box (its border then lies in the geometry).
    if (!(o.gridMargin > -0.45f) || !std::isfinite(o.gridMargin)) throw InputError("--grid-margin must be > -0.45");
  }
}

// The common header of every EXR a bake writes.
void addCommonAttributes(ExrImage& img, const BakeOptions& o, const std::string& name, const std::string& inputHash) {
  img.set("aobake:version", std::string(AOBAKE_VERSION));
  img.set("aobake:command", o.commandLine);
  img.set("aobake:block", name);
  img.set("aobake:inputHash", inputHash);
  img.set("aobake:mapResolution", o.resolution);
  if (o.targetError > 0) {
    img.set("aobake:targetError", float(o.targetError));
    img.set("aobake:maxSamples", o.maxSamples);
  } else {
    img.set("aobake:samples", o.samples);
  }
  img.set("aobake:distance", o.distance);
  img.set("aobake:gutter", o.gutter < 0 ? defaultGutter(o.resolution) : o.gutter);
  img.set("aobake:supersample", o.supersample);
  img.set("aobake:uvSet", o.uvSet);
  img.set("aobake:ignoreBackfaces", int(o.ignoreBackfaces));
  img.set("aobake:seed", std::to_string(o.seed));
}

bool upToDate(const fs::path& jsonPath, const fs::path& outDir, const std::string& sourceHash, const json& params) {
  std::error_code ec;
  if (!fs::is_regular_file(jsonPath, ec)) return false;
  try {
    json old = json::parse(std::ifstream(jsonPath));
    if (old.value("sourceHash", "") != sourceHash || old.value("parameters", json()) != params) return false;
    for (const auto& [key, file] : old.at("outputs").items())
      if (!fs::is_regular_file(outDir / fs::u8path(file.get<std::string>()), ec)) return false;
    return true;
  } catch (...) {
    return false;
  }
}

// Runs the jobs (each with its size: the bytes it writes before compression) on the worker threads, the
// largest first, each thread taking the next when it is done. A parallel_for's split in halves gave one
// thread both of a bake's RGBA maps (the heightfield at 256 x 256: a write phase of 0.045 s against 0.036).
void runLargestFirst(std::vector<std::pair<size_t, std::function<void()>>>& jobs) {
  std::stable_sort(jobs.begin(), jobs.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::atomic<size_t> next{0};
  const size_t workers = std::min(jobs.size(), size_t(std::max(1, tbb::this_task_arena::max_concurrency())));
  // A job that throws cancels the loop (no further job starts) and TBB rethrows its exception here.
  tbb::parallel_for(size_t(0), workers, [&](size_t) {
    for (size_t i; !tbb::is_current_task_group_canceling() && (i = next++) < jobs.size();) jobs[i].second();
  });
}

}  // namespace

BlockBakeResult bakeBlockFile(const fs::path& input, const fs::path& outDir, const BakeOptions& o,
                              const ProgressFn& progress, const LogFn& log) {
  auto t0 = std::chrono::steady_clock::now();
  // Seconds per phase, for the report: each lap() closes the phase that ran since the previous one.
  json phases = json::object();
  auto lastLap = t0;
  auto lap = [&](const char* phase) {
    const auto now = std::chrono::steady_clock::now();
    phases[phase] = phases.value(phase, 0.0) + std::chrono::duration<double>(now - lastLap).count();
    lastLap = now;
  };
  validate(o);
  setEmbreeIsa(o.isa);
  BlockBakeResult res;
  res.name = blockName(input);
  const std::string& name = res.name;
  auto warn = [&](const std::string& w, json& list) {
    list.push_back(w);
    if (log) log("warning: " + w);
  };

  // The block as given (with --unwrap its UVs are not needed: a new set is made).
  UnwrapOptions uo;
  uo.resolution = o.resolution;
  uo.gutter = o.gutter;
  uo.allowExternal = o.allowExternal;
  uo.ignoreExtensions = o.ignoreExtensions;
  GltfLoadOptions lo;
  if (o.unwrap) {
    lo = unwrapLoadOptions(uo);  // read once, for the up-to-date check and the unwrap
  } else {
    lo.uvSet = o.uvSet;
    lo.allowExternal = o.allowExternal;
    lo.ignoreExtensions = o.ignoreExtensions;
  }
  GltfLoadResult loaded = loadGltf(input, lo);
  const std::string sourceHash = loaded.filesHash;  // hashFiles(loaded.files), of the bytes loaded
  const json params = bakeParameters(o);
  lap("load");
  const fs::path jsonPath = outDir / fs::u8path(name + ".bake.json");

  res.reportFile = jsonPath;
  res.inputs = loaded.files;
  res.inputs.insert(res.inputs.end(), loaded.images.begin(), loaded.images.end());
  auto listOutputs = [&] {
    for (const auto& [key, file] : res.report.at("outputs").items()) res.outputs.push_back(outDir / fs::u8path(file.get<std::string>()));
    if (res.report.contains("unwrap")) res.outputs.push_back(outDir / fs::u8path(name + ".unwrapped.glb"));
    res.outputs.push_back(jsonPath);
  };
  if (!o.force && upToDate(jsonPath, outDir, sourceHash, params)) {
    res.skipped = true;
    res.report = json::parse(std::ifstream(jsonPath));
    listOutputs();
    return res;
  }

  // With --unwrap the maps belong to a copy of the block that carries generated lightmap UVs; the report
  // records that file and UV set, so the assembly, the reference and level.gltf use the same.
  fs::path bakeInput = input;
  BakeOptions eff = o;
  json unwrapReport;
  if (o.unwrap) {
    std::error_code ec;
    fs::create_directories(outDir, ec);
    if (ec) throw OutputError(pathString(outDir) + ": cannot create the output folder: " + ec.message());
    UnwrapResult ur = unwrapGltf(input, loaded, outDir / fs::u8path(name + ".unwrapped.glb"), uo);
    bakeInput = ur.output;
    eff.uvSet = ur.uvSet;
    unwrapReport = json::parse(unwrapReportJson(ur.report));
    GltfLoadOptions ul;
    ul.uvSet = ur.uvSet;
    ul.allowExternal = true;  // the copy sits in the output folder; its source was checked above
    ul.ignoreExtensions = o.ignoreExtensions;
    loaded = loadGltf(bakeInput, ul);
    lap("unwrap");
  }
  const BlockMesh& mesh = loaded.mesh;
  const std::string inputHash = o.unwrap ? loaded.filesHash : sourceHash;
  checkMemory(estimateBakeBytes(mesh.triangles.size(), mesh.positions.size(), o), pathString(input) + ": the bake at " +
                                                                               std::to_string(o.resolution) + "x" +
                                                                               std::to_string(o.resolution));
  json warnings = json::array();
  for (const auto& w : loaded.warnings) warn(w, warnings);

  // Texels.
  TexelRasterOptions ro;
  ro.width = ro.height = o.resolution;
  ro.supersample = o.supersample;
  const auto rasterStart = lastLap;
  if (progress && !progress("texels", 0.0)) throw InterruptedError();
  // The map's texels and rays in a frame near the block (ray_scene.h, rayFrameOrigin); its position map
  // goes back to block space.
  const glm::dvec3 frame = rayFrameOrigin(bounds(mesh));
  std::optional<BlockMesh> moved;
  if (frame != glm::dvec3(0.0)) moved = meshInFrame(mesh, frame);
  const BlockMesh& local = moved ? *moved : mesh;
  // The texels, the UV set's claims and the BVH are made at once: each begins with a serial loop over the
  // triangles (the raster's binning, the claims, Embree's buffers and its build's first levels), and
  // together they keep the cores busy (heightfield at 256 x 256: raster + BVH 48.8 -> 39.9 ms, median of
  // 10). The report gives the raster's and the BVH's own seconds, which overlap. The map's rays without
  // robust traversal, the grid's with it (ray_scene.cpp): two scenes when both are baked.
  TexelMap texels;
  UvClaims claims;
  std::unique_ptr<BlockScene> mapScene, gridScene;
  double rasterSeconds = 0, bvhSeconds = 0;
  auto secondsOf = [](const auto& fn) {
    const auto start = std::chrono::steady_clock::now();
    fn();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const auto invokeStart = std::chrono::steady_clock::now();
  tbb::parallel_invoke([&] { rasterSeconds = secondsOf([&] { texels = rasterizeTexels(local, ro); }); },
                       [&] { claims = countUvClaims(local, ro.width, ro.height); },
                       [&] {
                         bvhSeconds = secondsOf([&] {
                           mapScene = std::make_unique<BlockScene>(local, o.ignoreBackfaces, /*robust=*/false);
                           if (o.grid) gridScene = std::make_unique<BlockScene>(mesh, o.ignoreBackfaces, /*robust=*/true);
                         });
                       });
  const BlockScene& scene = *mapScene;
  const auto checksStart = std::chrono::steady_clock::now();
  if (interruptFlag()) throw InterruptedError();
  const std::string uvName = "TEXCOORD_" + std::to_string(eff.uvSet);
  // A UV set made for colour (palette lookups, tiling atlases) cannot carry an AO map.
  const UvQuality quality = measureUvQuality(local, texels, eff.uvSet, claims);
  const std::string unusable = uvUnusableReason(quality);
  if (!unusable.empty()) {
    // Generated UVs are clean except where a mesh placed by several nodes shares its charts (warned by the unwrap).
    if (!o.allowOverlap && !o.unwrap) throw InputError(pathString(input) + ": " + unusable);
    warn(pathString(input) + ": " + unusable + (o.allowOverlap ? "; baking anyway (--allow-overlap)" : "; baking the generated set anyway"),
         warnings);
  }
  if (texels.coveredTexels == 0)
    throw InputError(pathString(input) + ": " + uvName + " covers no texel of the map (all UV triangles have zero "
                                                         "area or lie outside [0,1]); use --unwrap to generate UVs");
  if (texels.overlapTexels)
    warn(pathString(input) + ": " + std::to_string(texels.overlapTexels) + " texels are claimed by overlapping " + uvName +
             " triangles (mirrored or stacked UV islands); they bake from the lower-numbered triangle",
         warnings);
  if (texels.outsideUvTriangles) {
    char range[160];
    std::snprintf(range, sizeof range, "u %.4g..%.4g, v %.4g..%.4g", texels.uvMin.x, texels.uvMax.x, texels.uvMin.y,
                  texels.uvMax.y);
    warn(pathString(input) + ": " + std::to_string(texels.outsideUvTriangles) + " triangles have " + uvName +
             " outside [0,1] (" + range + "); only the part inside [0,1] is baked",
         warnings);
  }
  if (texels.zeroAreaUvTriangles)
    warn(pathString(input) + ": " + std::to_string(texels.zeroAreaUvTriangles) + " triangles have zero area in " + uvName +
             " (they occlude but get no texels)",
         warnings);

  lastLap = std::chrono::steady_clock::now();
  // The raster's phase also holds what came before the three tasks (moving the mesh into the ray frame)
  // and the UV checks after them.
  phases["raster"] = std::chrono::duration<double>(invokeStart - rasterStart).count() + rasterSeconds +
                     std::chrono::duration<double>(lastLap - checksStart).count();
  phases["bvh"] = bvhSeconds;

  // Rays.
  AoBakeOptions ao;
  ao.samples = o.samples;
  ao.targetError = o.targetError;
  ao.maxSamples = o.maxSamples;
  ao.distance = o.distance;
  ao.seed = o.seed;
  AoBakeResult baked = bakeAo(scene, texels, ao, progress);
  lap("trace");
  if (baked.insideTexels)
    warn(pathString(input) + ": " + std::to_string(baked.insideTexels) +
             " texels are inside geometry (most of their rays hit back faces)", warnings);
  if (baked.cappedTexels)
    warn(pathString(input) + ": " + std::to_string(baked.cappedTexels) + " texels reached --max-samples " +
             std::to_string(o.maxSamples) + " above the target error", warnings);

  // Grid: traced before anything is written, so a grid that cannot be made leaves the outputs untouched.
  GridBakeResult grid;
  if (o.grid) {
    GridBakeOptions go;
    go.points = o.gridPoints;
    go.samples = o.gridSamples;
    go.distance = o.distance;
    go.margin = o.gridMargin;
    go.direction = o.gridDirection;
    go.seed = o.seed;
    try {
      grid = bakeGrid(*gridScene, go, progress);
    } catch (const InputError& e) {
      throw InputError(pathString(input) + ": " + e.what());
    }
    lap("grid");
  }

  // Gutter, applied to every map so assembled maps inherit it.
  const int G = o.gutter < 0 ? defaultGutter(o.resolution) : o.gutter;
  std::vector<int32_t> src = gutterSources(texels.covered, o.resolution, o.resolution, G);
  std::vector<float> V = baked.visibility;
  std::vector<glm::vec3> P = texels.position, Nm = texels.normal;
  if (frame != glm::dvec3(0.0))
    for (size_t i = 0; i < P.size(); ++i)
      if (texels.covered[i]) P[i] = glm::vec3(glm::dvec3(P[i]) + frame);
  applyGutter(V, src);
  applyGutter(P, src);
  applyGutter(Nm, src);
  std::vector<float> err = baked.stdError;
  applyGutter(err, src);
  lap("gutter");

  // Outputs.
  std::error_code ec;
  fs::create_directories(outDir, ec);
  removeStaleTemporaries(outDir);
  if (ec) throw OutputError(pathString(outDir) + ": cannot create the output folder: " + ec.message());
  const int W = o.resolution, H = o.resolution;
  const size_t N = size_t(W) * H;
  json outputs;
  auto rgbaImage = [&](const std::vector<glm::vec3>& v, const char* what) {
    ExrImage img;
    img.width = W, img.height = H;
    img.channels = {"R", "G", "B", "A"};
    img.planes.assign(4, std::vector<float>(N));
    for (size_t i = 0; i < N; ++i) {
      img.planes[0][i] = v[i].x, img.planes[1][i] = v[i].y, img.planes[2][i] = v[i].z;
      img.planes[3][i] = texels.covered[i] ? 1.0f : 0.0f;
    }
    addCommonAttributes(img, eff, name, inputHash);
    img.set("aobake:content", std::string(what));
    return img;
  };
  // The files are written concurrently (each to a temporary name, then renamed): for small bakes the
  // writing is the largest phase after the rays.
  std::vector<std::pair<size_t, std::function<void()>>> writes;
  ExrImage aoImg;
  aoImg.width = W, aoImg.height = H;
  aoImg.channels = {"Y"};
  aoImg.planes = {V};
  addCommonAttributes(aoImg, eff, name, inputHash);
  aoImg.set("aobake:content", std::string("visibility V = 1 - AO (1 = unoccluded)"));
  writes.push_back({N * 4, [&] { writeExr(outDir / fs::u8path(name + ".ao.exr"), aoImg); }});
  outputs["ao"] = name + ".ao.exr";
  writes.push_back({N * 2, [&] { writePng16Grey(outDir / fs::u8path(name + ".ao.png"), W, H, V); }});
  outputs["aoPng"] = name + ".ao.png";
  // With --unwrap the maps are laid out on the UV copy: it is an output too (an up-to-date bake needs it).
  if (o.unwrap) outputs["unwrapped"] = name + ".unwrapped.glb";
  const ExrImage posImg = rgbaImage(P, "block-space position (m); A = coverage");
  writes.push_back({N * 16, [&] { writeExr(outDir / fs::u8path(name + ".position.exr"), posImg); }});
  outputs["position"] = name + ".position.exr";
  const ExrImage nrmImg = rgbaImage(Nm, "block-space unit shading normal; A = coverage");
  writes.push_back({N * 16, [&] { writeExr(outDir / fs::u8path(name + ".normal.exr"), nrmImg); }});
  outputs["normal"] = name + ".normal.exr";
  ExrImage errImg;
  if (o.errorMap) {
    errImg.width = W, errImg.height = H;
    errImg.channels = {"Y", "rays", "inside"};
    errImg.planes.assign(3, std::vector<float>(N, 0.0f));
    errImg.planes[0] = err;
    for (size_t i = 0; i < N; ++i) errImg.planes[1][i] = float(baked.rays[i]), errImg.planes[2][i] = float(baked.inside[i]);
    addCommonAttributes(errImg, eff, name, inputHash);
    errImg.set("aobake:estimator", aoEstimatorName(ao));
    errImg.set("aobake:content", std::string("Y = estimated standard error of V; rays = rays cast; inside = 1 where most of the probe rays (the first 4 rays, or the first 16 where one of those 4 does) hit back faces"));
    writes.push_back({N * 12, [&] { writeExr(outDir / fs::u8path(name + ".error.exr"), errImg); }});
    outputs["error"] = name + ".error.exr";
  }
  ExrImage gridCommon;
  if (o.grid) {
    addCommonAttributes(gridCommon, eff, name, inputHash);
    gridCommon.set("aobake:gridPoints", o.gridPoints);
    if (std::isinf(o.distance)) gridCommon.set("aobake:gridMargin", o.gridMargin);
    const AoGrid& g = grid.grid;
    const size_t gridBytes = size_t(g.res.x) * g.res.y * g.res.z * (g.hasDirection ? 16 : 4);
    writes.push_back({gridBytes, [&] { writeGridFile(outDir / fs::u8path(name + ".grid.exr"), grid.grid, gridCommon.attributes); }});
    outputs["grid"] = name + ".grid.exr";
  }
  runLargestFirst(writes);

  // The report, written last: it is the record that the outputs above are complete.
  double minV = 1, sumV = 0;
  for (size_t i = 0; i < N; ++i)
    if (texels.covered[i]) minV = std::min(minV, double(baked.visibility[i])), sumV += baked.visibility[i];
  Box3 bb = bounds(mesh);
  json rep;
  rep["version"] = 1;
  rep["aobake"] = AOBAKE_VERSION;
  rep["block"] = name;
  rep["input"] = relativePathString(bakeInput, outDir);  // the file the maps belong to (the copy with --unwrap)
  rep["inputHash"] = inputHash;
  rep["source"] = relativePathString(input, outDir);
  rep["sourceHash"] = sourceHash;
  rep["uvSet"] = eff.uvSet;
  if (o.unwrap) rep["unwrap"] = unwrapReport;
  rep["uvQuality"] = uvQualityJson(quality);
  rep["command"] = o.commandLine;
  rep["parameters"] = params;
  rep["isa"] = o.isa.empty() ? "auto" : o.isa;  // not in the key: maps are bit-identical across ISAs (README)
  rep["outputs"] = outputs;
  rep["mesh"] = {{"triangles", mesh.triangles.size()},
                 {"vertices", mesh.positions.size()},
                 {"degenerateTriangles", loaded.degenerateTriangles},
                 {"skippedPrimitives", loaded.skippedPrimitives},
                 {"computedNormals", loaded.computedNormals},
                 {"bounds", {{"min", {bb.lo.x, bb.lo.y, bb.lo.z}}, {"max", {bb.hi.x, bb.hi.y, bb.hi.z}}}}};
  rep["texels"] = {{"resolution", o.resolution},
                   {"covered", texels.coveredTexels},
                   {"coverage", double(texels.coveredTexels) / double(N)},
                   {"overlapTexels", texels.overlapTexels},
                   {"zeroAreaUvTriangles", texels.zeroAreaUvTriangles},
                   {"outsideUvTriangles", texels.outsideUvTriangles},
                   {"uvMin", {texels.uvMin.x, texels.uvMin.y}},
                   {"uvMax", {texels.uvMax.x, texels.uvMax.y}},
                   {"gutter", G}};
  rep["ao"] = {{"raysCast", baked.raysCast},
               {"probeRays", baked.probeRays},
               {"seconds", baked.seconds},
               {"raysPerSecond", baked.seconds > 0 ? double(baked.raysCast) / baked.seconds : 0.0},
               {"rmsError", baked.rmsError},
               {"estimator", aoEstimatorName(ao)},
               {"maxError", baked.maxError},
               {"cappedTexels", baked.cappedTexels},
               {"insideTexels", baked.insideTexels},
               {"meanV", texels.coveredTexels ? sumV / double(texels.coveredTexels) : 1.0},
               {"minV", minV}};
  if (o.grid) {
    const AoGrid& g = grid.grid;
    rep["grid"] = {{"resolution", {g.res.x, g.res.y, g.res.z}},
                   {"bounds", {{"min", {g.bounds.lo.x, g.bounds.lo.y, g.bounds.lo.z}}, {"max", {g.bounds.hi.x, g.bounds.hi.y, g.bounds.hi.z}}}},
                   {"direction", g.hasDirection},
                   {"raysPerPoint", g.raysPerPoint},
                   {"rays", grid.rays},
                   {"seconds", grid.seconds},
                   {"raysPerSecond", grid.seconds > 0 ? double(grid.rays) / grid.seconds : 0.0},
                   {"Am", g.Am},
                   {"interiorFilled", grid.interiorFilled},
                   {"surfacePoints", grid.surfacePoints},
                   {"sheetPoints", grid.sheetPoints},
                   {"farPoints", grid.farPoints}};
  }
  rep["warnings"] = warnings;
  lap("write");  // the maps; the report itself is not timed
  rep["phases"] = phases;
  rep["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeTextAtomically(jsonPath, rep.dump(2) + "\n");
  res.report = std::move(rep);
  listOutputs();
  return res;
}

}  // namespace aobake
