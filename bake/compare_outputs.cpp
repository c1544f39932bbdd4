#include "bake/compare_outputs.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "bake/errors.h"
#include "bake/map_compare.h"
#include "formats/baked_block.h"
#include "formats/bake_report.h"
#include "formats/exr_io.h"
#include "formats/file_util.h"
#include "formats/heatmap.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {
namespace {

std::vector<float> readMap(const fs::path& file, int& w, int& h) {
  AoMap m = readAoMap(file);
  w = m.width, h = m.height;
  return std::move(m.visibility);
}

std::vector<uint8_t> readMask(const fs::path& file, int w, int h) {
  ExrImage img = readExr(file);
  const std::vector<float>* A = img.plane("A");
  if (!A || !img.plane("R")) throw InputError(pathString(file) + ": not a position or normal map (no coverage channel A)");
  if (img.width != w || img.height != h) throw InputError(pathString(file) + ": the coverage map's size differs from the maps'");
  std::vector<uint8_t> m(A->size());
  for (size_t i = 0; i < m.size(); ++i) m[i] = (*A)[i] > 0.5f;
  return m;
}

// Leaves out the texels the truth B finds (nearly) fully occluded, when asked.
void hideDark(std::vector<uint8_t>& mask, const std::vector<float>& B, double below) {
  if (!(below > 0)) return;
  if (mask.empty()) mask.assign(B.size(), 1);
  for (size_t i = 0; i < B.size(); ++i)
    if (B[i] < below) mask[i] = 0;
}

bool isManifest(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".json";
}

HeatTile tile(const std::vector<float>& a, const std::vector<float>& b, const std::vector<uint8_t>& mask, int w, int h,
              const std::string& label) {
  HeatTile t;
  t.width = w, t.height = h, t.mask = mask, t.label = label;
  t.absDiff.resize(a.size());
  for (size_t i = 0; i < a.size(); ++i) t.absDiff[i] = std::fabs(a[i] - b[i]);
  return t;
}

}  // namespace

json compareOutputs(const fs::path& a, const fs::path& b, const CompareOptions& opt) {
  json out;
  out["a"] = pathString(a);
  out["b"] = pathString(b);
  if (opt.hiddenBelow > 0) out["hiddenBelow"] = opt.hiddenBelow;
  std::vector<HeatTile> tiles;
  if (isManifest(a) != isManifest(b)) throw InputError("compare: give two maps or two manifests, not one of each");
  if (!isManifest(a)) {
    int wa, ha, wb, hb;
    std::vector<float> A = readMap(a, wa, ha), B = readMap(b, wb, hb);
    if (wa != wb || ha != hb)
      throw InputError(pathString(b) + ": " + std::to_string(wb) + " x " + std::to_string(hb) + " but " + pathString(a) +
                       " is " + std::to_string(wa) + " x " + std::to_string(ha));
    fs::path maskFile = opt.mask;
    if (maskFile.empty()) {
      std::string name = pathString(a.filename());
      const std::string suffix = ".ao.exr";
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        fs::path sibling = a.parent_path() / fs::u8path(name.substr(0, name.size() - suffix.size()) + ".position.exr");
        std::error_code ec;
        if (fs::is_regular_file(sibling, ec)) maskFile = sibling;
      }
    }
    std::vector<uint8_t> mask;
    if (!maskFile.empty()) mask = readMask(maskFile, wa, ha);
    hideDark(mask, B, opt.hiddenBelow);
    out["mask"] = maskFile.empty() ? "none (all texels)" : pathString(maskFile);
    MapComparison c;
    c.add(A.data(), B.data(), mask.empty() ? nullptr : mask.data(), A.size());
    out["overall"] = c.stats().toJson();
    if (!opt.heatmap.empty()) tiles.push_back(tile(A, B, mask, wa, ha, pathString(a.filename())));
  } else {
    json ma = readJsonFile(a), mb = readJsonFile(b);
    const fs::path da = a.parent_path(), db = b.parent_path();
    std::map<std::string, json> inB;
    try {
      for (const auto& e : mb.at("instances")) inB[e.at("name").get<std::string>()] = e;
      // Coverage masks per block, from the block's position map (listed in its NAME.bake.json).
      std::map<std::string, std::vector<uint8_t>> masks;
      MapComparison all;
      json per = json::array();
      size_t missing = 0;
      for (const auto& e : ma.at("instances")) {
        const std::string name = e.at("name").get<std::string>();
        auto it = inB.find(name);
        if (it == inB.end()) {
          ++missing;
          continue;
        }
        int wa, ha, wb, hb;
        std::vector<float> A = readMap(da / fs::u8path(e.at("map").get<std::string>()), wa, ha);
        std::vector<float> B = readMap(db / fs::u8path(it->second.at("map").get<std::string>()), wb, hb);
        if (wa != wb || ha != hb) throw InputError(pathString(b) + ": instance \"" + name + "\" has a map of another size");
        const std::string block = e.at("block").get<std::string>();
        if (!masks.count(block)) {
          fs::path report = da / fs::u8path(ma.at("blocks").at(block).get<std::string>());
          json r = readJsonFile(report);
          masks[block] = readMask(report.parent_path() / fs::u8path(r.at("outputs").at("position").get<std::string>()), wa, ha);
        }
        std::vector<uint8_t> mask = masks[block];
        hideDark(mask, B, opt.hiddenBelow);
        MapComparison c;
        c.add(A.data(), B.data(), mask.data(), A.size());
        all.add(A.data(), B.data(), mask.data(), A.size());
        json s = c.stats().toJson();
        s["name"] = name;
        s["block"] = block;
        per.push_back(s);
        if (!opt.heatmap.empty()) tiles.push_back(tile(A, B, mask, wa, ha, name));
      }
      out["instances"] = per;
      out["overall"] = all.stats().toJson();
      out["unmatched"] = missing;
      if (per.empty()) throw InputError(pathString(a) + " and " + pathString(b) + " have no instance in common");
    } catch (const json::exception& e) {
      throw InputError("compare: not an aobake manifest (" + std::string(e.what()) + ")");
    }
  }
  if (!opt.heatmap.empty()) {
    writeHeatmap(opt.heatmap, tiles, opt.heatScale, "|A - B| over covered texels", tiles.size() > 1 ? 160 : 512);
    out["heatmap"] = pathString(opt.heatmap);
  }
  return out;
}

}  // namespace aobake
