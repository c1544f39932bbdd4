// `aobake inspect FILE`: an output's header attributes and per-channel statistics, or what a glTF block
// holds and whether its UV sets can carry an AO map.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "bake/pipeline/block_inspect.h"
#include "bake/runtime/errors.h"
#include "cli/commands.h"
#include "formats/bake_report.h"
#include "bake/runtime/exr_io.h"
#include "formats/file_util.h"
#include "bake/runtime/grid_file.h"
#include "formats/png_io.h"

namespace fs = std::filesystem;

namespace aobake::cli {
namespace {

struct InspectArgs {
  std::string file;
  bool json = false;
  int resolution = 512;
  bool allowExternal = false;
  std::vector<std::string> ignoreExtensions;
};

void printBlock(const nlohmann::json& b) {
  const auto& lo = b["bounds"]["min"];
  const auto& hi = b["bounds"]["max"];
  std::printf("%zu triangles, %zu vertices in %zu primitives (%zu placed meshes)\n", b["triangles"].get<size_t>(),
              b["vertices"].get<size_t>(), b["primitives"].size(), b["placedMeshes"].get<size_t>());
  std::printf("bounds (%.6g, %.6g, %.6g) .. (%.6g, %.6g, %.6g), size %.6g x %.6g x %.6g\n", lo[0].get<double>(),
              lo[1].get<double>(), lo[2].get<double>(), hi[0].get<double>(), hi[1].get<double>(), hi[2].get<double>(),
              b["size"][0].get<double>(), b["size"][1].get<double>(), b["size"][2].get<double>());
  std::printf("primitives:\n");
  for (const auto& p : b["primitives"]) {
    std::string name = p["meshName"].get<std::string>();
    std::printf("  node %d mesh %d%s primitive %d: %zu triangles, material %d, %s\n", p["node"].get<int>(),
                p["mesh"].get<int>(), name.empty() ? "" : (" \"" + name + "\"").c_str(), p["primitive"].get<int>(),
                p["triangles"].get<size_t>(), p["material"].get<int>(),
                p["doubleSided"].get<bool>() ? "double-sided" : "single-sided");
  }
  if (b["computedNormals"].get<size_t>())
    std::printf("normals computed for %zu primitives\n", b["computedNormals"].get<size_t>());
  std::printf("UV sets (measured at %d x %d):\n", b["uvResolution"].get<int>(), b["uvResolution"].get<int>());
  if (b["uvSets"].empty()) std::printf("  none\n");
  for (const auto& u : b["uvSets"]) {
    std::printf("  TEXCOORD_%d: range (%.3g, %.3g) .. (%.3g, %.3g), %.1f%% zero-area triangles, %.1f%% overlapping texels: %s\n",
                u["set"].get<int>(), u["min"][0].get<double>(), u["min"][1].get<double>(), u["max"][0].get<double>(),
                u["max"][1].get<double>(), 100 * u["zeroAreaFraction"].get<double>(),
                100 * u["overlapFraction"].get<double>(), u["usable"].get<bool>() ? "usable" : "unusable");
    if (!u["usable"].get<bool>()) std::printf("    %s\n", u["reason"].get<std::string>().c_str());
  }
  for (const auto& w : b["warnings"]) std::printf("warning: %s\n", w.get<std::string>().c_str());
  std::printf("-> %s\n", b["advice"].get<std::string>().c_str());
}

struct Stats {
  double min = INFINITY, max = -INFINITY, sum = 0;
  size_t n = 0, nonFinite = 0;
  void add(double v) {
    if (!std::isfinite(v)) { ++nonFinite; return; }
    min = std::min(min, v), max = std::max(max, v), sum += v, ++n;
  }
  nlohmann::json toJson() const {
    return {{"min", n ? min : 0.0}, {"max", n ? max : 0.0}, {"mean", n ? sum / double(n) : 0.0}, {"nonFinite", nonFinite}};
  }
};

int runInspect(const InspectArgs& a) {
  const fs::path file = fs::u8path(a.file);
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(a.file + ": no such file");
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  nlohmann::json out;
  out["file"] = a.file;
  if (ext == ".exr") {
    ExrImage img = readExr(file);
    out["width"] = img.width;
    out["height"] = img.height;
    nlohmann::json attrs;
    for (const auto& at : img.attributes) attrs[at.name] = formatExrValue(at.value);
    out["attributes"] = attrs;
    // Position and normal maps carry coverage in A (a grid's A is its occlusion).
    const std::vector<float>* cov = img.plane("R") ? img.plane("A") : nullptr;
    for (size_t c = 0; c < img.channels.size(); ++c) {
      Stats all, covered;
      for (size_t i = 0; i < img.planes[c].size(); ++i) {
        all.add(img.planes[c][i]);
        if (cov && (*cov)[i] > 0.5f) covered.add(img.planes[c][i]);
      }
      nlohmann::json cs = all.toJson();
      if (cov && img.channels[c] != "A") cs["covered"] = covered.toJson();
      out["channels"][img.channels[c]] = cs;
    }
    if (img.attribute("aobake:resolution")) {
      // An AO grid: its metadata, validated by the grid reader, and per-z-slice statistics.
      GridFile gf = readGridFile(file);
      const AoGrid& g = gf.grid;
      nlohmann::json gj;
      gj["resolution"] = {g.res.x, g.res.y, g.res.z};
      gj["bounds"] = {{"min", {g.bounds.lo.x, g.bounds.lo.y, g.bounds.lo.z}}, {"max", {g.bounds.hi.x, g.bounds.hi.y, g.bounds.hi.z}}};
      gj["distance"] = distanceToJson(g.distance);
      gj["Am"] = g.Am;
      gj["raysPerPoint"] = g.raysPerPoint;
      gj["direction"] = g.hasDirection;
      Stats all;
      size_t occluded = 0;
      for (float v : g.A) all.add(v), occluded += v > 0;
      gj["A"] = all.toJson();
      gj["occludedPoints"] = occluded;
      for (int k = 0; k < g.res.z; ++k) {
        Stats s;
        for (int j = 0; j < g.res.y; ++j)
          for (int i = 0; i < g.res.x; ++i) s.add(g.A[g.index(i, j, k)]);
        gj["slices"].push_back({{"k", k}, {"maxA", s.max}, {"meanA", s.n ? s.sum / double(s.n) : 0.0}});
      }
      out["grid"] = gj;
    }
    if (cov) {
      size_t n = 0;
      for (float v : *cov) n += v > 0.5f;
      out["coveredTexels"] = n;
    }
  } else if (ext == ".png") {
    // aobake's PNGs are 16-bit grey maps or 8-bit RGB pictures; show both views' statistics.
    PngGrey16 img = readPng16Grey(file);
    out["width"] = img.width;
    out["height"] = img.height;
    Stats s;
    for (uint16_t v : img.pixels) s.add(v / 65535.0);
    out["channels"]["Y"] = s.toJson();
  } else if (ext == ".json") {
    out["content"] = readJsonFile(file);
  } else if (ext == ".gltf" || ext == ".glb") {
    BlockInspectOptions bo;
    bo.resolution = a.resolution;
    bo.allowExternal = a.allowExternal;
    bo.ignoreExtensions = a.ignoreExtensions;
    out["block"] = inspectBlock(file, bo);
  } else {
    throw InputError(a.file + ": unknown file type (expected .exr, .png, .json, .gltf or .glb)");
  }
  if (a.json) {
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s", a.file.c_str());
  if (out.contains("width")) std::printf(": %d x %d", out["width"].get<int>(), out["height"].get<int>());
  std::printf("\n");
  if (out.contains("attributes")) {
    std::printf("attributes:\n");
    for (const auto& [k, v] : out["attributes"].items()) std::printf("  %-24s %s\n", k.c_str(), v.get<std::string>().c_str());
  }
  if (out.contains("channels")) {
    std::printf("channels:%s\n", out.contains("coveredTexels") ? "            all texels                         covered texels" : "");
    for (const auto& [k, v] : out["channels"].items()) {
      std::printf("  %-8s min %-10.6g max %-10.6g mean %-10.6g", k.c_str(), v["min"].get<double>(), v["max"].get<double>(),
                  v["mean"].get<double>());
      if (v.contains("covered"))
        std::printf("  min %-10.6g max %-10.6g mean %-10.6g", v["covered"]["min"].get<double>(),
                    v["covered"]["max"].get<double>(), v["covered"]["mean"].get<double>());
      if (v["nonFinite"].get<size_t>()) std::printf("  NON-FINITE: %zu", v["nonFinite"].get<size_t>());
      std::printf("\n");
    }
  }
  if (out.contains("coveredTexels")) std::printf("covered texels: %zu\n", out["coveredTexels"].get<size_t>());
  if (out.contains("grid")) {
    const auto& g = out["grid"];
    std::printf("AO grid: %d x %d x %d points, bounds %s, distance %s, Am %.6g, %d rays per point, %s\n",
                g["resolution"][0].get<int>(), g["resolution"][1].get<int>(), g["resolution"][2].get<int>(),
                g["bounds"].dump().c_str(), g["distance"].dump().c_str(), g["Am"].get<double>(),
                g["raysPerPoint"].get<int>(), g["direction"].get<bool>() ? "with direction" : "without direction");
    std::printf("  A: min %.6g max %.6g mean %.6g, %zu of %zu points occluded\n", g["A"]["min"].get<double>(),
                g["A"]["max"].get<double>(), g["A"]["mean"].get<double>(), g["occludedPoints"].get<size_t>(),
                size_t(g["resolution"][0].get<int>()) * g["resolution"][1].get<int>() * g["resolution"][2].get<int>());
    std::printf("  z slices (k: max A / mean A):");
    for (const auto& sl : g["slices"])
      std::printf(" %d: %.3f/%.3f", sl["k"].get<int>(), sl["maxA"].get<double>(), sl["meanA"].get<double>());
    std::printf("\n");
  }
  if (out.contains("content")) std::printf("%s\n", out["content"].dump(2).c_str());
  if (out.contains("block")) printBlock(out["block"]);
  return 0;
}

}  // namespace

Runner addInspectCommand(CLI::App& app) {
  auto a = std::make_shared<InspectArgs>();
  CLI::App* c = app.add_subcommand("inspect", "Print an output's header and statistics (EXR, PNG, JSON), or a block's contents (glTF)");
  c->footer("\nFor a .gltf/.glb block: its triangles, bounds and primitives as the bake sees them, and whether each UV set\n"
            "can carry an AO map (else: --uv N or --unwrap).\n\n"
            "Examples:\n  aobake inspect out/kit/wall.ao.exr\n  aobake inspect samples/kit/wall.glb\n");
  c->add_option("file", a->file, "The file")->required();
  c->add_flag("--json", a->json, "Print as JSON");
  c->add_option("--resolution", a->resolution, "For a block: the map resolution its UV sets are measured at")
      ->default_val(512)
      ->check(CLI::Range(1, 16384));
  c->add_flag("--allow-external", a->allowExternal, "For a block: read buffers outside its folder");
  c->add_option("--ignore-extension", a->ignoreExtensions, "Load a block although it requires this glTF extension (repeatable): for extensions that do not change geometry")
      ->allow_extra_args(false);
  return [a](const Context&) { return runInspect(*a); };
}

}  // namespace aobake::cli
