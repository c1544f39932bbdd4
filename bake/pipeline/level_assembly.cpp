// Level assembly: see level_assembly.h.
#include "bake/pipeline/level_assembly.h"

#include <chrono>
#include <cmath>
#include <set>

#include "bake/runtime/errors.h"
#include "bake/pipeline/memory_budget.h"
#include "formats/bake_report.h"
#include "bake/runtime/baked_block.h"
#include "bake/runtime/exr_io.h"
#include "formats/file_util.h"
#include "bake/runtime/layout.h"
#include "formats/level_gltf.h"
#include "formats/png_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {

std::string instanceFileStem(const std::string& name) {
  std::string s;
  for (unsigned char c : name) s += (c < 32 || c == '/' || c == '\\' || c == ':' || c == '*' || c == '?' || c == '"' ||
                                     c == '<' || c == '>' || c == '|') ? '_' : char(c);
  if (s.empty() || s[0] == '.') s = "_" + s;
  return s;
}

std::vector<std::string> instanceFileStems(const Layout& layout) {
  std::vector<std::string> stems(layout.instances.size());
  std::set<std::string> used;
  for (size_t i = 0; i < stems.size(); ++i) {
    std::string s = instanceFileStem(layout.instances[i].name), base = s;
    for (int k = 2; !used.insert(s).second; ++k) s = base + "~" + std::to_string(k);
    stems[i] = s;
  }
  return stems;
}

void writeLevelManifest(json& m, const fs::path& outDir, const Layout& layout, const std::vector<const BakedBlock*>& blocks,
                        const std::vector<fs::path>& pngMaps, bool gltf, bool glb, const json& about, const LogFn& log,
                        std::chrono::steady_clock::time_point start) {
  auto finish = [&] {
    m["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    writeTextAtomically(outDir / "manifest.json", m.dump(2) + "\n");
  };
  if (!gltf && !glb) return finish();
  std::vector<LevelGltfBlock> gb(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) gb[b] = {blocks[b]->name, blocks[b]->input, blocks[b]->uvSet};
  std::vector<LevelGltfInstance> gi(layout.instances.size());
  for (size_t i = 0; i < gi.size(); ++i)
    gi[i] = {layout.instances[i].name, layout.instances[i].blockIndex, layout.instances[i].transform, pngMaps.at(i)};
  for (const char* file : {"level.gltf", "level.glb"}) {
    const bool isGlb = isGlbTarget(file);
    if (!(isGlb ? glb : gltf)) continue;
    LevelGltfReport gr = writeLevelGltf(outDir / file, gb, gi, about);
    for (const auto& w : gr.warnings)
      if (log) log("warning: " + w);
    m[isGlb ? "glb" : "gltf"] = {{"file", file}, {"nodes", gr.nodes}, {"materials", gr.materials},
                                 {"images", gr.images}, {"copiedImages", gr.copiedImages}, {"warnings", gr.warnings}};
  }
  finish();
}

std::vector<size_t> firstInstanceOfBlocks(const Layout& layout) {
  std::vector<size_t> first(layout.blockNames.size(), SIZE_MAX);
  for (size_t i = 0; i < layout.instances.size(); ++i)
    if (first[layout.instances[i].blockIndex] == SIZE_MAX) first[layout.instances[i].blockIndex] = i;
  return first;
}

std::pair<fs::path, fs::path> writeInstanceMap(const fs::path& dir, const std::string& stem, int width, int height,
                                               std::vector<float> visibility, const std::string& content,
                                               const std::string& commandLine, const std::vector<ExrAttribute>& attributes) {
  ExrImage img;
  img.width = width, img.height = height;
  img.channels = {"Y"};
  img.planes = {std::move(visibility)};
  img.set("aobake:version", std::string(AOBAKE_VERSION));
  img.set("aobake:command", commandLine);
  img.set("aobake:content", content);
  for (const auto& a : attributes) img.set(a.name, a.value);
  const fs::path exr = dir / fs::u8path(stem + ".ao.exr"), png = dir / fs::u8path(stem + ".ao.png");
  writeExr(exr, img);
  writePng16Grey(png, width, height, img.planes[0]);
  return {exr, png};
}

std::vector<float> readTclipTable(const fs::path& file, int& size) {
  ExrImage img = readExr(file);
  if (img.width != img.height || img.width < 2 || img.planes.size() != 1)
    throw InputError(pathString(file) + ": not a T_clip table (expected a square single-channel EXR from aobake tclip)");
  for (float v : img.planes[0])
    if (!std::isfinite(v) || v < 0 || v > 1) throw InputError(pathString(file) + ": T_clip table values must lie in [0, 1]");
  size = img.width;
  return img.planes[0];
}

json assembleLevel(const fs::path& layoutFile, const fs::path& outDir, const AssembleOptions& opt,
                   const ProgressFn& progress, const LogFn& log) {
  auto t0 = std::chrono::steady_clock::now();
  Layout layout = readLayout(layoutFile);
  const std::string lname = pathString(layoutFile);

  // Read every block the layout uses (and only those), naming the first instance that uses each.
  std::vector<BakedBlock> blocks(layout.blockNames.size());
  const std::vector<size_t> firstUse = firstInstanceOfBlocks(layout);
  size_t need = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const auto& inst = layout.instances[firstUse[b]];
    const std::string who = lname + ": " + describeInstance(firstUse[b], inst.name) + ", block \"" + inst.block + "\"";
    fs::path report = layout.blocks.at(layout.blockNames[b]);
    std::error_code ec;
    if (!fs::is_regular_file(report, ec)) throw InputError(who + ": " + pathString(report) + " not found (bake the block first)");
    try {
      need += bakedBlockBytes(readJsonFile(report));
      checkMemory(need, lname + ": reading the layout's blocks");
      blocks[b] = readBakedBlock(report, true, layout.blockNames[b]);
    } catch (const InputError& e) {
      throw InputError(who + ": " + e.what());
    }
  }
  // All blocks must agree on D: grids and maps baked with different ray distances do not composite.
  for (size_t b = 1; b < blocks.size(); ++b) {
    const auto& inst = layout.instances[firstUse[b]];
    requireSameDistance(blocks[0], blocks[b], lname + ": " + describeInstance(firstUse[b], inst.name) + ", block \"" + inst.block + "\"");
  }
  std::vector<float> table;
  int tableSize = 0;
  if (!opt.tclipFile.empty()) table = readTclipTable(opt.tclipFile, tableSize);

  const std::vector<std::string> stems = instanceFileStems(layout);

  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (ec) throw OutputError(pathString(outDir) + ": cannot create the output folder: " + ec.message());
  removeStaleTemporaries(outDir);

  std::vector<CompositeBlock> cblocks(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) {
    const BakedBlock& B = blocks[b];
    cblocks[b] = {B.width, B.height, B.visibility.data(), B.position.data(), B.normal.data(), B.surface.data(),
                  B.covered.data(), B.hasGrid ? &B.grid : nullptr};
  }
  std::vector<CompositeInstance> cinst(layout.instances.size());
  for (size_t i = 0; i < cinst.size(); ++i) cinst[i] = {layout.instances[i].blockIndex, layout.instances[i].transform};
  CompositeOptions co;
  co.model = opt.model;
  co.lookup = opt.lookup;
  co.lookupOffset = opt.lookupOffset;
  co.diagnostics = opt.diagnostics;
  if (!std::isfinite(opt.lookupOffset) || opt.lookupOffset < 0 || opt.lookupOffset > 1)
    throw InputError("--lookup-offset must lie in [0, 1] (grid point spacings), got " + std::to_string(opt.lookupOffset));
  if (!table.empty()) co.tclipTable = &table, co.tclipSize = tableSize;

  json instances = json::array();
  uint64_t evaluations = 0;
  uint64_t fallbacks = 0, facing = 0;
  size_t written = 0, changed = 0;
  auto ta = std::chrono::steady_clock::now();
  double writeSeconds = 0;
  std::vector<fs::path> maps(cinst.size());
  const std::string model = occlusionModelName(opt.model), lookup = gridLookupName(opt.lookup);
  compositeLevel(cblocks, cinst, co, [&](InstanceComposite&& r) {
    const LayoutInstance& li = layout.instances[r.instance];
    const BakedBlock& B = blocks[li.blockIndex];
    const bool write = r.changedTexels > 0;
    json e;
    e["name"] = li.name;
    e["block"] = li.block;
    e["written"] = write;
    json nb = json::array();
    for (uint32_t j : r.neighbours) nb.push_back(layout.instances[j].name);
    e["neighbours"] = nb;
    e["changedTexels"] = r.changedTexels;
    e["minV"] = r.minV;
    e["evaluations"] = r.evaluations;
    fs::path exr = outDir / fs::u8path(stems[r.instance] + ".ao.exr");
    fs::path png = outDir / fs::u8path(stems[r.instance] + ".ao.png");
    if (write) {
      auto w0 = std::chrono::steady_clock::now();
      std::tie(exr, png) = writeInstanceMap(
          outDir, stems[r.instance], B.width, B.height, std::move(r.visibility),
          "visibility V = 1 - AO of an assembled instance (1 = unoccluded)", opt.commandLine,
          {{"aobake:instance", li.name}, {"aobake:block", li.block}, {"aobake:model", model}, {"aobake:lookup", lookup},
           {"aobake:lookupOffset", float(opt.lookupOffset)},
           {"aobake:tclip", opt.tclipFile.empty() ? std::string("closed form") : pathString(opt.tclipFile)},
           {"aobake:distance", B.distance}, {"aobake:uvSet", B.uvSet}});
      writeSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      maps[r.instance] = png;
      if (opt.diagnostics) {
        ExrImage d;
        d.width = B.width, d.height = B.height;
        d.channels = {"facing", "occluders"};
        d.planes = {std::vector<float>(r.facing.begin(), r.facing.end()),
                    std::vector<float>(r.occluders.begin(), r.occluders.end())};
        d.set("aobake:version", std::string(AOBAKE_VERSION));
        d.set("aobake:command", opt.commandLine);
        d.set("aobake:content", std::string("assembly diagnostics per texel: facing = neighbours whose plane lookup found the "
                                            "texel within one grid cell of their solid (plain sample used); occluders = "
                                            "neighbours that occluded it"));
        d.set("aobake:instance", li.name);
        const fs::path file = outDir / fs::u8path(stems[r.instance] + ".lookup.exr");
        writeExr(file, d);
        e["diagnostics"] = relativePathString(file, outDir);
      }
      e["map"] = relativePathString(exr, outDir);
      e["mapPng"] = relativePathString(png, outDir);
      ++written;
    } else {
      // Nothing reaches it: point at the block's own map (no copy), and drop a stale map of an earlier run.
      fs::remove(exr, ec);
      fs::remove(png, ec);
      maps[r.instance] = B.aoPng;
      e["map"] = relativePathString(B.aoExr, outDir);
      e["mapPng"] = relativePathString(B.aoPng, outDir);
    }
    if (opt.lookup == GridLookup::Plane) e["facingLookups"] = r.facingLookups, e["planeFallbacks"] = r.planeFallbacks;
    evaluations += r.evaluations;
    fallbacks += r.planeFallbacks;
    facing += r.facingLookups;
    changed += r.changedTexels;
    instances.push_back(std::move(e));
  }, progress);
  double assembleSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count();
  double computeSeconds = assembleSeconds - writeSeconds;

  json m;
  m["version"] = 1;
  m["aobake"] = AOBAKE_VERSION;
  m["layout"] = relativePathString(layoutFile, outDir);
  m["command"] = opt.commandLine;
  m["model"] = model;
  m["lookup"] = lookup;
  m["lookupOffset"] = opt.lookupOffset;
  m["tclip"] = opt.tclipFile.empty() ? "closed form" : relativePathString(opt.tclipFile, outDir);
  m["distance"] = distanceToJson(blocks.empty() ? 1.0f : blocks[0].distance);
  json bl;
  for (const auto& b : blocks) bl[b.name] = relativePathString(b.report, outDir);
  m["blocks"] = bl;
  m["instances"] = std::move(instances);
  m["totals"] = {{"instances", layout.instances.size()},
                 {"written", written},
                 {"changedTexels", changed},
                 {"evaluations", evaluations},
                 {"facingLookups", facing},
                 {"planeFallbacks", fallbacks},
                 {"blocksRead", blocks.size()}};
  m["compositeSeconds"] = computeSeconds;
  m["writeSeconds"] = writeSeconds;
  m["evaluationsPerSecond"] = computeSeconds > 0 ? double(evaluations) / computeSeconds : 0.0;

  std::vector<const BakedBlock*> used(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) used[b] = &blocks[b];
  const json about = {{"maps", "assembled"}, {"model", model}, {"lookup", lookup}, {"lookupOffset", opt.lookupOffset},
                      {"tclip", m["tclip"]}, {"distance", m["distance"]}};
  writeLevelManifest(m, outDir, layout, used, maps, opt.gltf, opt.glb, about, log, t0);
  return m;
}

}  // namespace aobake
