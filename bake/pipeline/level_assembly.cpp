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
#include "formats/depfile.h"
#include "formats/file_util.h"
#include "bake/runtime/layout.h"
#include "bake/runtime/parallel.h"
#include "bake/runtime/runtime.h"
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
  std::vector<std::string> files;
  if (gltf) files.push_back("level.gltf");
  if (glb) files.push_back("level.glb");
  std::vector<fs::path> targets;
  for (const auto& f : files) targets.push_back(outDir / f);
  const std::vector<LevelGltfReport> reports = writeLevelGltfs(targets, gb, gi, about);  // blocks read once for both
  std::set<std::string> logged;  // the blocks' warnings are in both reports: logged once
  for (size_t k = 0; k < files.size(); ++k) {
    const LevelGltfReport& gr = reports[k];
    for (const auto& w : gr.warnings)
      if (log && logged.insert(w).second) log("warning: " + w);
    m[isGlbTarget(files[k]) ? "glb" : "gltf"] = {{"file", files[k]}, {"nodes", gr.nodes}, {"materials", gr.materials},
                                                {"images", gr.images}, {"copiedImages", gr.copiedImages}, {"warnings", gr.warnings}};
  }
  finish();
}

std::vector<std::string> blockUses(const Layout& layout) {
  std::vector<std::string> who(layout.blockNames.size());
  for (size_t i = layout.instances.size(); i-- > 0;) {  // the first use wins
    const LayoutInstance& li = layout.instances[i];
    who[size_t(li.blockIndex)] = pathString(layout.file) + ": " + describeInstance(i, li.name) + ", block \"" + li.block + "\"";
  }
  return who;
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


namespace {

// What decides a block's part in an assembly: the bytes of every output its report lists (maps, grid)
// and the report's D, UV set and input (the level glTF's geometry). Not the report's timings: a rebake
// with the same result keeps its instances' maps.
std::string blockHash(const BakedBlock& B) {
  std::vector<fs::path> files;
  const fs::path dir = B.report.parent_path();
  if (B.json.contains("outputs") && B.json["outputs"].is_object())
    for (const auto& [k, v] : B.json["outputs"].items())
      if (v.is_string()) files.push_back(dir / fs::u8path(v.get<std::string>()));
  std::string text = hashFiles(files) + json{{"distance", distanceToJson(B.distance)}, {"uvSet", B.uvSet},
                                             {"input", pathString(B.input)}}.dump();
  return hashBytes(text.data(), text.size());
}

json matrixJson(const glm::dmat4& m) {  // 16 numbers, column-major (a layout's "matrix"); doubles round-trip
  json a = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a.push_back(m[c][r]);
  return a;
}

glm::dmat4 matrixFromJson(const json& a) {
  if (!a.is_array() || a.size() != 16) throw std::invalid_argument("\"matrix\" is not 16 numbers");
  glm::dmat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = a.at(size_t(4 * c + r)).get<double>();
  return m;
}

json boxJson(const Box3& b) {
  if (b.empty()) return nullptr;
  return json::array({{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}});
}

Box3 boxFromJson(const json& a) {
  Box3 b;
  if (a.is_null()) return b;
  for (int k = 0; k < 3; ++k) b.lo[k] = a.at(0).at(size_t(k)).get<float>(), b.hi[k] = a.at(1).at(size_t(k)).get<float>();
  return b;
}

// What --previous found: per layout instance, whether it must be composited, and else its entry in the
// previous manifest.
struct IncrementalPlan {
  bool used = false;
  std::string reason;                // why the previous manifest was not used
  std::vector<char> dirty;           // per layout instance
  std::vector<json> previousEntry;   // per clean instance: its previous entry
  std::vector<json> removedEntries;  // previous instances the layout no longer has
  fs::path previousDir;
};

// Restores the previous level in a Runtime (instances of blocks whose bytes are unchanged), marks it
// clean and replays the changes (moves, additions, removals, rebaked blocks by their old grid boxes):
// what the Runtime marks is what the changes can reach.
IncrementalPlan planFromPrevious(const fs::path& file, const json& key, const Layout& layout, Runtime& rt,
                                 const std::vector<std::string>& hashes, const std::vector<std::string>& stems) {
  IncrementalPlan p;
  const size_t n = layout.instances.size();
  p.dirty.assign(n, 1);
  p.previousEntry.resize(n);
  p.previousDir = file.parent_path();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return p.reason = "there is no " + pathString(file) + " yet", p;
  json pm;
  try {
    pm = readJsonFile(file);
  } catch (const InputError& e) {
    return p.reason = e.what(), p;
  }
  if (!pm.is_object() || !pm.contains("incremental") || !pm.contains("instances") || !pm["instances"].is_array())
    return p.reason = "it records no instance matrices and block hashes (not a manifest of aobake assemble 0.9 or later)", p;
  const json& inc = pm["incremental"];
  if (!inc.is_object() || !inc.contains("key") || !inc.contains("blockHashes") || !inc["blockHashes"].is_object())
    return p.reason = "its \"incremental\" record is malformed", p;
  if (inc["key"] != key) {
    std::string what;
    for (const auto& [k, v] : key.items())
      if (!inc["key"].contains(k) || inc["key"][k] != v) {
        if (!what.empty()) what += ", ";
        what += k;
      }
    return p.reason = "its settings differ (" + (what.empty() ? std::string("unknown") : what) + ")", p;
  }
  std::map<std::string, size_t> newIndex;
  for (size_t i = 0; i < n; ++i) newIndex[layout.instances[i].name] = i;
  try {
    // Instances that stay must keep their order: each texel's product runs over neighbours in layout order.
    size_t last = 0;
    bool any = false;
    for (const json& e : pm["instances"]) {
      auto it = newIndex.find(e.at("name").get<std::string>());
      if (it == newIndex.end()) continue;
      if (any && it->second < last) return p.reason = "the instances that stay are in another order", p;
      last = it->second, any = true;
    }
    std::vector<Box3> gone;
    std::map<std::string, const json*> byName;
    for (const json& e : pm["instances"]) {
      const std::string name = e.at("name").get<std::string>(), block = e.at("block").get<std::string>();
      const glm::dmat4 T = matrixFromJson(e.at("matrix"));
      checkTransform(T, "instance \"" + name + "\"");
      byName[name] = &e;
      const int b = rt.findBlock(block);
      const json& h = inc["blockHashes"];
      if (b >= 0 && h.contains(block) && h[block] == hashes[size_t(b)])
        rt.addInstance(b, T, name);
      else
        gone.push_back(boxFromJson(e.at("gridBox")));  // rebaked or no longer used: what it cast is gone
      if (!newIndex.count(name)) p.removedEntries.push_back(e);
    }
    rt.markClean();
    for (const Box3& g : gone) rt.markRegion(g);
    std::vector<int> ids(n);
    for (size_t i = 0; i < n; ++i) {
      const LayoutInstance& li = layout.instances[i];
      int id = rt.findInstance(li.name);
      if (id >= 0 && rt.instanceBlock(id) != li.blockIndex) rt.removeInstance(id), id = -1;
      if (id >= 0)
        rt.moveInstance(id, li.transform);
      else
        id = rt.addInstance(li.blockIndex, li.transform, li.name);
      ids[i] = id;
    }
    for (const auto& [name, e] : byName)
      if (!newIndex.count(name))
        if (int id = rt.findInstance(name); id >= 0) rt.removeInstance(id);
    const std::vector<int> d = rt.dirty();
    const std::set<int> dirty(d.begin(), d.end());
    for (size_t i = 0; i < n; ++i) {
      if (dirty.count(ids[i])) continue;
      const json& e = *byName.at(layout.instances[i].name);
      // A map that was written must still be there, under the name this layout gives it.
      if (e.at("written").get<bool>()) {
        bool ok = e.at("map").get<std::string>() == relativePathString(p.previousDir / fs::u8path(stems[i] + ".ao.exr"), p.previousDir);
        for (const char* k : {"map", "mapPng", "diagnostics"})
          if (e.contains(k)) ok = ok && fs::is_regular_file(p.previousDir / fs::u8path(e[k].get<std::string>()), ec);
        if (!ok) continue;
      }
      p.dirty[i] = 0;
      p.previousEntry[i] = e;
    }
  } catch (const std::exception& e) {  // json type errors, a bad matrix: the manifest is not what we wrote
    p.dirty.assign(n, 1);
    p.removedEntries.clear();
    return p.reason = std::string("it is malformed: ") + e.what(), p;
  }
  p.used = true;
  return p;
}

// Copies src over dst atomically (a reused map of a previous run in another folder).
void copyAtomically(const fs::path& src, const fs::path& dst) {
  writeAtomically(dst, [&](const fs::path& tmp) {
    std::error_code ec;
    fs::copy_file(src, tmp, fs::copy_options::overwrite_existing, ec);
    if (ec) throw OutputError(pathString(dst) + ": cannot copy " + pathString(src) + ": " + ec.message());
  });
}

}  // namespace

json assembleLevel(const fs::path& layoutFile, const fs::path& outDir, const AssembleOptions& opt,
                   const ProgressFn& progress, const LogFn& log) {
  auto t0 = std::chrono::steady_clock::now();
  if (!std::isfinite(opt.lookupOffset) || opt.lookupOffset < 0 || opt.lookupOffset > 1)
    throw InputError("--lookup-offset must lie in [0, 1] (grid point spacings), got " + std::to_string(opt.lookupOffset));
  Layout layout = readLayout(layoutFile);
  const std::string lname = pathString(layoutFile);

  // Read every block the layout uses (and only those), naming the first instance that uses each.
  std::vector<BakedBlock> blocks(layout.blockNames.size());
  const std::vector<std::string> uses = blockUses(layout);
  size_t need = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const std::string& who = uses[b];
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
  for (size_t b = 1; b < blocks.size(); ++b) requireSameDistance(blocks[0], blocks[b], uses[b]);
  std::vector<float> table;
  int tableSize = 0;
  if (!opt.tclipFile.empty()) table = readTclipTable(opt.tclipFile, tableSize);

  const std::vector<std::string> stems = instanceFileStems(layout);

  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (ec) throw OutputError(pathString(outDir) + ": cannot create the output folder: " + ec.message());
  removeStaleTemporaries(outDir);

  const std::string model = occlusionModelName(opt.model), lookup = gridLookupName(opt.lookup);
  const float distance = blocks.empty() ? 1.0f : blocks[0].distance;
  // What a previous run's maps depend on besides the blocks and the instances (--previous).
  const json key = {{"aobake", AOBAKE_VERSION},
                    {"model", model},
                    {"lookup", lookup},
                    {"lookupOffset", opt.lookupOffset},
                    {"tclip", table.empty() ? std::string("closed form") : hashBytes(table.data(), table.size() * sizeof(float))},
                    {"diagnostics", opt.diagnostics},
                    {"distance", distanceToJson(distance)}};
  std::vector<std::string> hashes(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) hashes[b] = blockHash(blocks[b]);

  // The blocks move into a Runtime, which tracks what a change since a previous run reaches.
  Runtime rt;
  for (auto& b : blocks) rt.addBlock(std::move(b));
  blocks.clear();
  auto blockOf = [&](size_t b) -> const BakedBlock& { return rt.block(int(b)); };
  const size_t nBlocks = rt.blockCount(), nInst = layout.instances.size();

  IncrementalPlan plan;
  plan.dirty.assign(nInst, 1);
  if (!opt.previous.empty()) {
    plan = planFromPrevious(opt.previous, key, layout, rt, hashes, stems);
    if (!plan.used && log) log("--previous " + pathString(opt.previous) + ": assembling every instance: " + plan.reason);
  }
  std::vector<size_t> todo;
  for (size_t i = 0; i < nInst; ++i)
    if (plan.dirty[i]) todo.push_back(i);

  std::vector<CompositeBlock> cblocks(nBlocks);
  for (size_t b = 0; b < nBlocks; ++b) {
    const BakedBlock& B = blockOf(b);
    cblocks[b] = {B.width, B.height, B.visibility.data(), B.position.data(), B.normal.data(), B.surface.data(),
                  B.covered.data(), B.hasGrid ? &B.grid : nullptr};
  }
  std::vector<CompositeInstance> cinst(nInst);
  for (size_t i = 0; i < nInst; ++i) cinst[i] = {layout.instances[i].blockIndex, layout.instances[i].transform};
  CompositeOptions co;
  co.model = opt.model;
  co.lookup = opt.lookup;
  co.lookupOffset = opt.lookupOffset;
  co.diagnostics = opt.diagnostics;
  if (!table.empty()) co.tclipTable = &table, co.tclipSize = tableSize;
  if (plan.used) co.only = &todo;

  std::vector<json> entries(nInst);
  uint64_t evaluations = 0;
  auto ta = std::chrono::steady_clock::now();
  double writeSeconds = 0;
  std::vector<fs::path> maps(nInst);
  auto place = [&](size_t i, json& e) {  // what --previous compares next time
    const LayoutInstance& li = layout.instances[i];
    const BakedBlock& B = blockOf(size_t(li.blockIndex));
    e["matrix"] = matrixJson(li.transform);
    e["gridBox"] = boxJson(B.hasGrid ? transformBox(B.grid.bounds, li.transform) : Box3{});
  };
  // The maps are written in batches on all threads: the sink queues each written instance's files, and
  // every kWriteBatchTexels texels (and at the end) the queue is written in parallel (EXR and PNG
  // compression and the files' fsync dominate a level of small maps). Memory stays at one batch of maps.
  struct PendingWrite {
    size_t instance;
    std::vector<float> visibility;
    std::vector<uint8_t> facing, occluders;
  };
  constexpr size_t kWriteBatchTexels = size_t(1) << 20;
  std::vector<PendingWrite> pending;
  size_t pendingTexels = 0;
  auto writeMaps = [&](PendingWrite& w) {
    const LayoutInstance& li = layout.instances[w.instance];
    const BakedBlock& B = blockOf(size_t(li.blockIndex));
    writeInstanceMap(outDir, stems[w.instance], B.width, B.height, std::move(w.visibility),
                     "visibility V = 1 - AO of an assembled instance (1 = unoccluded)", opt.commandLine,
                     {{"aobake:instance", li.name}, {"aobake:block", li.block}, {"aobake:model", model}, {"aobake:lookup", lookup},
                      {"aobake:lookupOffset", float(opt.lookupOffset)},
                      {"aobake:tclip", opt.tclipFile.empty() ? std::string("closed form") : pathString(opt.tclipFile)},
                      {"aobake:distance", B.distance}, {"aobake:uvSet", B.uvSet}});
    if (!opt.diagnostics) return;
    ExrImage d;
    d.width = B.width, d.height = B.height;
    d.channels = {"facing", "occluders"};
    d.planes = {std::vector<float>(w.facing.begin(), w.facing.end()), std::vector<float>(w.occluders.begin(), w.occluders.end())};
    d.set("aobake:version", std::string(AOBAKE_VERSION));
    d.set("aobake:command", opt.commandLine);
    d.set("aobake:content", std::string("assembly diagnostics per texel: facing = neighbours whose plane lookup found the "
                                        "texel within one grid cell of their solid (plain sample used); occluders = "
                                        "neighbours that occluded it"));
    d.set("aobake:instance", li.name);
    writeExr(outDir / fs::u8path(stems[w.instance] + ".lookup.exr"), d);
  };
  auto flush = [&]() {
    if (pending.empty()) return;
    auto w0 = std::chrono::steady_clock::now();
    parallelFor({}, pending.size(), 1, [&](size_t b, size_t e) {
      for (size_t k = b; k < e; ++k) writeMaps(pending[k]);
    });
    writeSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    pending.clear();
    pendingTexels = 0;
  };
  compositeLevel(cblocks, cinst, co, [&](InstanceComposite&& r) {
    const LayoutInstance& li = layout.instances[r.instance];
    const BakedBlock& B = blockOf(size_t(li.blockIndex));
    const bool write = r.changedTexels > 0;
    json& e = entries[r.instance];
    e["name"] = li.name;
    e["block"] = li.block;
    e["written"] = write;
    json nb = json::array();
    for (uint32_t j : r.neighbours) nb.push_back(layout.instances[j].name);
    e["neighbours"] = nb;
    e["changedTexels"] = r.changedTexels;
    e["minV"] = r.minV;
    e["evaluations"] = r.evaluations;
    const fs::path exr = outDir / fs::u8path(stems[r.instance] + ".ao.exr"), png = outDir / fs::u8path(stems[r.instance] + ".ao.png");
    std::error_code ec;
    if (write) {
      maps[r.instance] = png;
      if (opt.diagnostics) e["diagnostics"] = relativePathString(outDir / fs::u8path(stems[r.instance] + ".lookup.exr"), outDir);
      e["map"] = relativePathString(exr, outDir);
      e["mapPng"] = relativePathString(png, outDir);
      pendingTexels += r.visibility.size();
      pending.push_back({r.instance, std::move(r.visibility), std::move(r.facing), std::move(r.occluders)});
      if (pendingTexels >= kWriteBatchTexels) flush();
    } else {
      // Nothing reaches it: point at the block's own map (no copy), and drop a stale map of an earlier run.
      fs::remove(exr, ec);
      fs::remove(png, ec);
      fs::remove(outDir / fs::u8path(stems[r.instance] + ".lookup.exr"), ec);
      maps[r.instance] = B.aoPng;
      e["map"] = relativePathString(B.aoExr, outDir);
      e["mapPng"] = relativePathString(B.aoPng, outDir);
    }
    if (opt.lookup == GridLookup::Plane)
      e["facingLookups"] = r.facingLookups, e["planeFallbacks"] = r.planeFallbacks, e["behindPlane"] = r.behindPlane;
    place(r.instance, e);
    evaluations += r.evaluations;
  }, progress);
  flush();
  double assembleSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count();
  double computeSeconds = assembleSeconds - writeSeconds;

  // The instances --previous found clean keep that run's entries and maps (copied from another folder).
  const bool sameFolder = plan.used && fs::equivalent(plan.previousDir, outDir, ec);
  for (size_t i = 0; i < nInst; ++i) {
    if (plan.dirty[i]) continue;
    json e = plan.previousEntry[i];
    const BakedBlock& B = blockOf(size_t(layout.instances[i].blockIndex));
    if (e["written"].get<bool>()) {
      for (const char* k : {"map", "mapPng", "diagnostics"}) {
        if (!e.contains(k)) continue;
        const fs::path src = plan.previousDir / fs::u8path(e[k].get<std::string>()), dst = outDir / src.filename();
        if (!sameFolder) copyAtomically(src, dst);
        e[k] = relativePathString(dst, outDir);
      }
      maps[i] = outDir / fs::u8path(e["mapPng"].get<std::string>());
    } else {
      e["map"] = relativePathString(B.aoExr, outDir);
      e["mapPng"] = relativePathString(B.aoPng, outDir);
      maps[i] = B.aoPng;
    }
    e["reused"] = true;
    place(i, e);
    entries[i] = std::move(e);
  }
  // Maps of instances the layout no longer has (none of this layout's file names).
  if (sameFolder) {
    std::set<std::string> keep;
    for (const json& e : entries)
      for (const char* k : {"map", "mapPng", "diagnostics"})
        if (e.contains(k)) keep.insert(e[k].get<std::string>());
    for (const json& e : plan.removedEntries)
      if (e.value("written", false))
        for (const char* k : {"map", "mapPng", "diagnostics"})
          if (e.contains(k) && e[k].is_string() && !keep.count(e[k].get<std::string>()))
            fs::remove(outDir / fs::u8path(e[k].get<std::string>()), ec);
  }

  json instances = json::array();
  uint64_t fallbacks = 0, facing = 0, behind = 0;
  size_t written = 0, changed = 0;
  for (json& e : entries) {
    written += e["written"].get<bool>();
    changed += e["changedTexels"].get<size_t>();
    facing += e.value("facingLookups", uint64_t(0));
    fallbacks += e.value("planeFallbacks", uint64_t(0));
    behind += e.value("behindPlane", uint64_t(0));
    instances.push_back(std::move(e));
  }

  json m;
  m["version"] = 1;
  m["aobake"] = AOBAKE_VERSION;
  m["layout"] = relativePathString(layoutFile, outDir);
  m["command"] = opt.commandLine;
  m["model"] = model;
  m["lookup"] = lookup;
  m["lookupOffset"] = opt.lookupOffset;
  m["tclip"] = opt.tclipFile.empty() ? "closed form" : relativePathString(opt.tclipFile, outDir);
  m["distance"] = distanceToJson(distance);
  json bl, bh;
  for (size_t b = 0; b < nBlocks; ++b) {
    bl[blockOf(b).name] = relativePathString(blockOf(b).report, outDir);
    bh[blockOf(b).name] = hashes[b];
  }
  m["blocks"] = bl;
  m["incremental"] = {{"key", key}, {"blockHashes", bh}};
  if (!opt.previous.empty())
    m["previous"] = {{"manifest", relativePathString(opt.previous, outDir)}, {"used", plan.used}, {"reason", plan.reason},
                     {"composited", todo.size()}, {"reused", nInst - todo.size()}};
  m["instances"] = std::move(instances);
  m["totals"] = {{"instances", nInst},
                 {"composited", todo.size()},
                 {"written", written},
                 {"changedTexels", changed},
                 {"evaluations", evaluations},
                 {"facingLookups", facing},
                 {"planeFallbacks", fallbacks},
                 {"behindPlane", behind},
                 {"blocksRead", nBlocks}};
  m["compositeSeconds"] = computeSeconds;
  m["writeSeconds"] = writeSeconds;
  m["evaluationsPerSecond"] = computeSeconds > 0 ? double(evaluations) / computeSeconds : 0.0;

  std::vector<const BakedBlock*> used(nBlocks);
  for (size_t b = 0; b < nBlocks; ++b) used[b] = &blockOf(b);
  const json about = {{"maps", "assembled"}, {"model", model}, {"lookup", lookup}, {"lookupOffset", opt.lookupOffset},
                      {"tclip", m["tclip"]}, {"distance", m["distance"]}};
  writeLevelManifest(m, outDir, layout, used, maps, opt.gltf, opt.glb, about, log, t0);
  if (!opt.depfile.empty()) {
    std::vector<fs::path> in{layoutFile};
    for (const BakedBlock* B : used) {
      in.push_back(B->report);
      if (B->json.contains("outputs") && B->json["outputs"].is_object())
        for (const auto& [k, v] : B->json["outputs"].items())
          if (v.is_string()) in.push_back(B->report.parent_path() / fs::u8path(v.get<std::string>()));
      if (opt.gltf || opt.glb) in.push_back(B->input);
    }
    if (!opt.tclipFile.empty()) in.push_back(opt.tclipFile);
    writeDepfile(opt.depfile, {{outDir / "manifest.json", in}});
  }
  return m;
}

}  // namespace aobake
