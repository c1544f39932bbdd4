#include "bake/pipeline/compare_outputs.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "bake/runtime/errors.h"
#include "bake/pipeline/map_compare.h"
#include "bake/runtime/baked_block.h"
#include "formats/bake_report.h"
#include "bake/runtime/exr_io.h"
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

// B's hidden mask (channel Y > 1/2 = hidden), from the reference.
std::vector<uint8_t> readHidden(const fs::path& file, int w, int h) {
  ExrImage img = readExr(file);
  const std::vector<float>* Y = img.plane("Y");
  if (!Y) throw InputError(pathString(file) + ": not a hidden mask (no channel Y)");
  if (img.width != w || img.height != h) throw InputError(pathString(file) + ": the hidden mask's size differs from the maps'");
  std::vector<uint8_t> m(Y->size());
  for (size_t i = 0; i < m.size(); ++i) m[i] = (*Y)[i] > 0.5f;
  return m;
}

// The visible texels: covered, not hidden by B's mask, and B not below `below` (when > 0). Counts what
// each rule left out.
std::vector<uint8_t> visibleTexels(const std::vector<uint8_t>& covered, const std::vector<uint8_t>& hidden,
                                   const std::vector<float>& B, double below, size_t& nHidden, size_t& nBelow) {
  std::vector<uint8_t> v(B.size());
  for (size_t i = 0; i < B.size(); ++i) {
    bool c = covered.empty() || covered[i];
    if (c && !hidden.empty() && hidden[i]) ++nHidden, c = false;
    if (c && below > 0 && B[i] < below) ++nBelow, c = false;
    v[i] = c;
  }
  return v;
}

// A sibling of an `.ao.exr` map with another suffix, if that file exists.
fs::path sibling(const fs::path& map, const std::string& suffix) {
  std::string name = pathString(map.filename());
  const std::string ao = ".ao.exr";
  if (name.size() > ao.size() && name.compare(name.size() - ao.size(), ao.size(), ao) == 0) {
    fs::path s = map.parent_path() / fs::u8path(name.substr(0, name.size() - ao.size()) + suffix);
    std::error_code ec;
    if (fs::is_regular_file(s, ec)) return s;
  }
  return {};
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
    fs::path maskFile = opt.mask.empty() ? sibling(a, ".position.exr") : opt.mask;
    fs::path hiddenFile = opt.hidden.empty() ? sibling(b, ".hidden.exr") : opt.hidden;
    std::vector<uint8_t> covered, hidden;
    if (!maskFile.empty()) covered = readMask(maskFile, wa, ha);
    if (!hiddenFile.empty()) hidden = readHidden(hiddenFile, wa, ha);
    size_t nHidden = 0, nBelow = 0;
    const std::vector<uint8_t> mask = visibleTexels(covered, hidden, B, opt.hiddenBelow, nHidden, nBelow);
    out["mask"] = maskFile.empty() ? "none (all texels)" : pathString(maskFile);
    out["hiddenMask"] = hiddenFile.empty() ? "none" : pathString(hiddenFile);
    MapComparison c, everything;
    c.add(A.data(), B.data(), mask.data(), A.size());
    everything.add(A.data(), B.data(), covered.empty() ? nullptr : covered.data(), A.size());
    out["overall"] = c.stats().toJson();
    out["all"] = everything.stats().toJson();
    out["hiddenTexels"] = nHidden;
    if (opt.hiddenBelow > 0) out["belowTexels"] = nBelow;
    if (!opt.heatmap.empty()) tiles.push_back(tile(A, B, mask, wa, ha, pathString(a.filename())));
  } else {
    json ma = readJsonFile(a), mb = readJsonFile(b);
    const fs::path da = a.parent_path(), db = b.parent_path();
    std::map<std::string, json> inB;
    try {
      for (const auto& e : mb.at("instances")) inB[e.at("name").get<std::string>()] = e;
      // Coverage masks per block, from the block's position map (listed in its NAME.bake.json).
      std::map<std::string, std::vector<uint8_t>> masks;
      MapComparison all, allTexels;
      json per = json::array();
      size_t missing = 0, withMask = 0, hiddenTotal = 0, belowTotal = 0;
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
        const std::vector<uint8_t>& covered = masks[block];
        std::vector<uint8_t> hidden;
        if (it->second.contains("hidden"))
          hidden = readHidden(db / fs::u8path(it->second["hidden"].get<std::string>()), wa, ha), ++withMask;
        size_t nHidden = 0, nBelow = 0;
        const std::vector<uint8_t> mask = visibleTexels(covered, hidden, B, opt.hiddenBelow, nHidden, nBelow);
        hiddenTotal += nHidden, belowTotal += nBelow;
        MapComparison c, everything;
        c.add(A.data(), B.data(), mask.data(), A.size());
        everything.add(A.data(), B.data(), covered.data(), A.size());
        all.add(A.data(), B.data(), mask.data(), A.size());
        allTexels.add(A.data(), B.data(), covered.data(), A.size());
        json s = c.stats().toJson();
        s["name"] = name;
        s["block"] = block;
        s["all"] = everything.stats().toJson();
        s["hiddenTexels"] = nHidden;
        per.push_back(s);
        if (!opt.heatmap.empty()) tiles.push_back(tile(A, B, mask, wa, ha, name));
      }
      out["instances"] = per;
      out["overall"] = all.stats().toJson();
      out["all"] = allTexels.stats().toJson();
      out["hiddenTexels"] = hiddenTotal;
      if (opt.hiddenBelow > 0) out["belowTexels"] = belowTotal;
      out["hiddenMasks"] = withMask;
      out["unmatched"] = missing;
      if (per.empty()) throw InputError(pathString(a) + " and " + pathString(b) + " have no instance in common");
    } catch (const json::exception& e) {
      throw InputError("compare: not an aobake manifest (" + std::string(e.what()) + ")");
    }
  }
  if (!opt.heatmap.empty()) {
    writeHeatmap(opt.heatmap, tiles, opt.heatScale, "|A - B| over visible texels", tiles.size() > 1 ? 160 : 512);
    out["heatmap"] = pathString(opt.heatmap);
  }
  return out;
}

}  // namespace aobake
