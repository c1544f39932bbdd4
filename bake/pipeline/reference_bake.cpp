// Reference bake: see reference_bake.h.
#include "bake/pipeline/reference_bake.h"
#include "bake/trace/ray_scene.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include <glm/gtc/matrix_transform.hpp>

#include "bake/trace/ao_bake.h"
#include "bake/runtime/compositor.h"
#include "bake/trace/contact_probe.h"
#include "bake/runtime/errors.h"
#include "bake/trace/gutter.h"
#include "bake/pipeline/level_assembly.h"
#include "bake/trace/level_scene.h"
#include "bake/pipeline/memory_budget.h"
#include "bake/trace/texel_raster.h"
#include "formats/bake_report.h"
#include "bake/runtime/baked_block.h"
#include "bake/runtime/exr_io.h"
#include "formats/file_util.h"
#include "formats/gltf_reader.h"
#include "bake/runtime/layout.h"
#include "formats/png_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {

namespace {

struct RefBlock {
  BakedBlock baked;
  BlockMesh mesh;
  TexelMap texels;
  std::unique_ptr<BlockScene> scene;
  glm::dmat4 fromFrame{1.0};  // the mesh's frame (the block bake's, rayFrameOrigin) -> block space
  int gutter = 0;
  int samples = 256;         // the block's fixed sample count, or
  double targetError = 0.0;  // its adaptive target (> 0) and cap
  int maxSamples = 16384;
  uint64_t seed = 0;
  bool ignoreBackfaces = false;
};

}  // namespace

namespace {
// What level.gltf's asset.extras.aobake says about reference maps.
json referenceAbout(const json& m) {
  return {{"maps", "reference"}, {"contactFraction", m["contactFraction"]}, {"distance", m["distance"]}};
}
}  // namespace

json referenceLevel(const fs::path& layoutFile, const fs::path& outDir, const ReferenceOptions& opt,
                    const ProgressFn& progress, const LogFn& log) {
  auto t0 = std::chrono::steady_clock::now();
  setEmbreeIsa(opt.isa);
  Layout layout = readLayout(layoutFile);
  const std::string lname = pathString(layoutFile);
  if (opt.samples < 0 || opt.targetError < 0) throw InputError("--samples and --target-error must be positive");
  if (!(opt.contactFraction >= 0 && opt.contactFraction <= 0.5))
    throw InputError("--contact must lie in [0, 0.5] (a fraction of the ray distance), got " + std::to_string(opt.contactFraction));

  std::vector<RefBlock> blocks(layout.blockNames.size());
  const std::vector<std::string> uses = blockUses(layout);
  size_t need = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const std::string& who = uses[b];
    RefBlock& R = blocks[b];
    try {
      R.baked = readBakedBlock(layout.blocks.at(layout.blockNames[b]), false, layout.blockNames[b]);
      const json& p = R.baked.json.at("parameters");
      R.gutter = p.at("gutter").get<int>();
      R.seed = p.at("seed").get<uint64_t>();
      R.ignoreBackfaces = p.at("ignoreBackfaces").get<bool>();
      if (p.contains("targetError")) {
        R.targetError = p.at("targetError").get<double>();
        R.maxSamples = p.at("maxSamples").get<int>();
      } else {
        R.samples = p.at("samples").get<int>();
      }
      int ss = p.at("supersample").get<int>();
      GltfLoadOptions lo = recordedLoadOptions(R.baked.json);
      lo.uvSet = R.baked.uvSet;
      GltfLoadResult loaded = loadGltf(R.baked.input, lo);
      if (hashFiles(loaded.files) != R.baked.json.at("inputHash").get<std::string>())
        throw InputError(pathString(R.baked.input) + " changed since the block was baked; bake it again");
      // Texels and rays in the block bake's frame and scene flags (ray_scene.h), so a lone block's
      // reference is its bake.
      const glm::dvec3 frame = rayFrameOrigin(bounds(loaded.mesh));
      R.mesh = meshInFrame(std::move(loaded.mesh), frame);
      R.fromFrame = glm::translate(glm::dmat4(1.0), frame);
      TexelRasterOptions ro;
      ro.width = R.baked.width, ro.height = R.baked.height, ro.supersample = ss;
      need += texelMapBytesEstimate(R.mesh, ro) + R.mesh.triangles.size() * 160;
      checkMemory(need, lname + ": the reference bake");
      R.texels = rasterizeTexels(R.mesh, ro);
      R.scene = std::make_unique<BlockScene>(R.mesh, R.ignoreBackfaces, /*robust=*/false);
    } catch (const InputError& e) {
      throw InputError(who + ": " + e.what());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(who + ": " + pathString(layout.blocks.at(layout.blockNames[b])) + ": " + e.what());
    }
    if (b > 0) requireSameDistance(blocks[0].baked, R.baked, who);
  }
  const float D = blocks.empty() ? 1.0f : blocks[0].baked.distance;

  // Level space: the world shifted to a level origin (float precision far from the world origin).
  std::vector<Box3> worldBoxes;
  for (const auto& inst : layout.instances)
    worldBoxes.push_back(transformBox(blocks[inst.blockIndex].scene->bounds(), inst.transform * blocks[inst.blockIndex].fromFrame));
  const glm::dvec3 origin = levelOrigin(worldBoxes);
  std::vector<glm::dmat4> toLevel;
  std::vector<int> instBlock;
  for (const auto& inst : layout.instances) {
    glm::dmat4 m = inst.transform * blocks[inst.blockIndex].fromFrame;
    m[3] -= glm::dvec4(origin, 0.0);
    toLevel.push_back(m);
    instBlock.push_back(inst.blockIndex);
  }
  std::vector<const BlockScene*> scenes;
  for (const auto& b : blocks) scenes.push_back(b.scene.get());
  LevelScene level(scenes, instBlock, toLevel);
  std::vector<const BlockScene*> instanceScenes;
  for (int b : instBlock) instanceScenes.push_back(blocks[size_t(b)].scene.get());
  const ContactProbe probe(instanceScenes, toLevel);

  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (ec) throw OutputError(pathString(outDir) + ": cannot create the output folder: " + ec.message());
  removeStaleTemporaries(outDir);
  const std::vector<std::string> stems = instanceFileStems(layout);

  json instances = json::array();
  std::vector<fs::path> pngs(layout.instances.size());
  uint64_t rays = 0;
  size_t hiddenTotal = 0, contactTotal = 0, enclosedTotal = 0;
  double traceSeconds = 0, probeSeconds = 0;
  size_t traced = 0;
  for (size_t i = 0; i < layout.instances.size(); ++i) {
    if (!opt.shard.takes(i)) continue;
    ++traced;
    const LayoutInstance& li = layout.instances[i];
    RefBlock& B = blocks[li.blockIndex];
    AoTarget target;
    target.scene = level.handle();
    target.toScene = toLevel[i];
    target.identity = toLevel[i] == glm::dmat4(1.0);
    double maxScale = 0;
    for (int c = 0; c < 3; ++c) maxScale = std::max(maxScale, glm::length(glm::dvec3(toLevel[i][c])));
    target.originScale = float(B.scene->scale() * maxScale);
    target.isBackface = [&level](const Hit& h, const glm::vec3& dir) { return level.isBackface(h, dir); };
    AoBakeOptions ao;
    // The block's own sampling (fixed or adaptive) unless the command gives one: the same sampler and
    // seed as the block bake, so a lone block's reference is its bake.
    if (opt.samples > 0 || opt.targetError > 0) {
      ao.samples = opt.samples > 0 ? opt.samples : B.samples;
      ao.targetError = opt.targetError;
      ao.maxSamples = opt.maxSamples;
    } else {
      ao.samples = B.samples;
      ao.targetError = B.targetError;
      ao.maxSamples = B.maxSamples;
    }
    ao.distance = D;
    ao.seed = B.seed;
    // Contact distance in level-space metres: a fraction of D, or of the block's size when D is unbounded.
    const double contact = opt.contactFraction * (std::isfinite(D) ? double(D) : double(target.originScale));
    ao.contactDistance = float(contact);
    AoBakeResult r = bakeAo(target, B.texels, ao, progress);
    rays += r.raysCast;
    traceSeconds += r.seconds;
    const auto p0 = std::chrono::steady_clock::now();
    const std::vector<uint8_t> inContact = probe.contacts(i, B.texels, contact);
    probeSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count();
    std::vector<float> V = r.visibility;
    std::vector<float> hidden(V.size(), 0.0f);
    size_t nHidden = 0, nContact = 0, nEnclosed = 0;
    if (contact > 0)
      for (size_t t = 0; t < V.size(); ++t) {
        if (!B.texels.covered[t]) continue;
        nContact += inContact[t];
        nEnclosed += r.inside[t];
        if (inContact[t] || r.inside[t]) hidden[t] = 1.0f, V[t] = 0.0f, ++nHidden;
      }
    hiddenTotal += nHidden, contactTotal += nContact, enclosedTotal += nEnclosed;
    applyGutter(V, gutterSources(B.texels.covered, B.texels.width, B.texels.height, B.gutter));
    float minV = 1;
    for (size_t t = 0; t < V.size(); ++t)
      if (B.texels.covered[t] && hidden[t] == 0.0f) minV = std::min(minV, V[t]);
    std::vector<ExrAttribute> attrs = {{"aobake:instance", li.name}, {"aobake:block", li.block},
                                       {"aobake:distance", D}, {"aobake:seed", std::to_string(ao.seed)}};
    if (ao.targetError > 0) attrs.push_back({"aobake:targetError", float(ao.targetError)});
    else attrs.push_back({"aobake:samples", ao.samples});
    const auto [exr, png] = writeInstanceMap(outDir, stems[i], B.texels.width, B.texels.height, std::move(V),
                                             "reference visibility V = 1 - AO of an instance traced against the whole level",
                                             opt.commandLine, attrs);
    pngs[i] = png;
    ExrImage mask;
    mask.width = B.texels.width, mask.height = B.texels.height;
    mask.channels = {"Y"};
    mask.planes = {std::move(hidden)};
    mask.set("aobake:version", std::string(AOBAKE_VERSION));
    mask.set("aobake:command", opt.commandLine);
    mask.set("aobake:content", std::string("hidden texels of the reference: Y = 1 where the texel is in contact with another "
                                           "instance or enclosed (its V is 0), 0 where visible or not covered"));
    mask.set("aobake:instance", li.name);
    mask.set("aobake:contactDistance", float(contact));
    const fs::path maskFile = outDir / fs::u8path(stems[i] + ".hidden.exr");
    writeExr(maskFile, mask);
    instances.push_back({{"name", li.name},
                         {"block", li.block},
                         {"map", relativePathString(exr, outDir)},
                         {"mapPng", relativePathString(png, outDir)},
                         {"written", true},
                         {"minV", minV},
                         {"hidden", relativePathString(maskFile, outDir)},
                         {"hiddenTexels", nHidden},
                         {"contactTexels", nContact},
                         {"enclosedTexels", nEnclosed},
                         {"rays", r.raysCast},
                         {"seconds", r.seconds},
                         {"rmsError", r.rmsError},
                         {"maxError", r.maxError},
                         {"cappedTexels", r.cappedTexels}});
    if (r.cappedTexels && log)
      log("warning: " + li.name + ": " + std::to_string(r.cappedTexels) + " texels reached --max-samples above the target error");
  }
  json m;
  m["version"] = 1;
  m["aobake"] = AOBAKE_VERSION;
  m["layout"] = relativePathString(layoutFile, outDir);
  m["command"] = opt.commandLine;
  m["kind"] = "reference";
  m["distance"] = distanceToJson(D);
  m["levelOrigin"] = {origin.x, origin.y, origin.z};
  json bl;
  for (const auto& b : blocks) bl[b.baked.name] = relativePathString(b.baked.report, outDir);
  m["blocks"] = bl;
  m["instances"] = std::move(instances);
  m["contactFraction"] = opt.contactFraction;
  m["totals"] = {{"instances", layout.instances.size()}, {"written", traced}, {"rays", rays},
                 {"hiddenTexels", hiddenTotal}, {"contactTexels", contactTotal}, {"enclosedTexels", enclosedTotal}};
  m["traceSeconds"] = traceSeconds;
  m["probeSeconds"] = probeSeconds;
  m["raysPerSecond"] = traceSeconds > 0 ? double(rays) / traceSeconds : 0.0;
  if (!opt.shard.whole()) {
    // A share of the level: its own manifest, joined by mergeReferenceShards.
    m["shard"] = {{"index", opt.shard.index}, {"count", opt.shard.count}};
    m["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeTextAtomically(outDir / shardManifestName(opt.shard), m.dump(2) + "\n");
    return m;
  }
  std::vector<const BakedBlock*> baked(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) baked[b] = &blocks[b].baked;
  writeLevelManifest(m, outDir, layout, baked, pngs, opt.gltf, opt.glb, referenceAbout(m), log, t0);
  return m;
}

std::string shardManifestName(const Shard& s) {
  return "manifest.shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count) + ".json";
}

json mergeReferenceShards(const fs::path& layoutFile, const fs::path& outDir, const ReferenceOptions& opt, const LogFn& log) {
  auto t0 = std::chrono::steady_clock::now();
  const Layout layout = readLayout(layoutFile);
  const std::string dname = pathString(outDir);
  // The shard manifests there: one count N, every index 0..N-1.
  std::map<int, fs::path> files;
  int count = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(outDir, ec)) {
    const std::string f = pathString(e.path().filename());
    int i = 0, n = 0;
    char tail = 0;
    if (std::sscanf(f.c_str(), "manifest.shard-%d-of-%d.jso%c", &i, &n, &tail) != 3 || tail != 'n' ||
        f != shardManifestName(Shard{i, n}))
      continue;
    if (count && n != count) throw InputError(dname + ": shard manifests of " + std::to_string(count) + " and of " +
                                              std::to_string(n) + " shards; remove the stale ones");
    count = n;
    files[i] = e.path();
  }
  if (ec) throw InputError(dname + ": cannot list the folder: " + ec.message());
  if (!count) throw InputError(dname + ": no shard manifests (manifest.shard-I-of-N.json) to merge");
  for (int i = 0; i < count; ++i)
    if (!files.count(i)) throw InputError(dname + ": " + shardManifestName(Shard{i, count}) + " missing (shard " +
                                          std::to_string(i) + "/" + std::to_string(count) + " has not finished)");
  std::vector<json> shards;
  for (const auto& [i, f] : files) shards.push_back(readJsonFile(f));
  // Everything but the shard's own part must agree: the same layout, blocks and settings.
  auto common = [](json j) {
    for (const char* k : {"instances", "totals", "traceSeconds", "probeSeconds", "raysPerSecond", "seconds", "shard"}) j.erase(k);
    return j;
  };
  json m = common(shards[0]);
  if (m.value("layout", "") != relativePathString(layoutFile, outDir))
    throw InputError(pathString(files[0]) + ": a shard of " + m.value("layout", std::string("?")) + ", not of " +
                     pathString(layoutFile));
  for (int i = 1; i < count; ++i)
    if (common(shards[size_t(i)]) != m)
      throw InputError(pathString(files[i]) + ": its settings differ from " + pathString(files[0]) + "'s (layout, blocks, "
                       "samples, contact distance or command)");
  const size_t n = layout.instances.size();
  json instances = json::array();
  json totals = {{"instances", n}, {"written", 0}, {"rays", 0}, {"hiddenTexels", 0}, {"contactTexels", 0}, {"enclosedTexels", 0}};
  double trace = 0, probe = 0, seconds = 0;
  std::vector<size_t> next(size_t(count), 0);
  std::vector<fs::path> pngs(n);
  for (size_t k = 0; k < n; ++k) {
    const size_t s = k % size_t(count);
    const json& list = shards[s].at("instances");
    if (next[s] >= list.size() || list[next[s]].at("name") != layout.instances[k].name)
      throw InputError(pathString(files[int(s)]) + ": does not hold instance \"" + layout.instances[k].name +
                       "\" where the layout puts it; the layout changed since the shards ran");
    const json& e = list[next[s]++];
    pngs[k] = outDir / fs::u8path(e.at("mapPng").get<std::string>());
    instances.push_back(e);
  }
  for (size_t s = 0; s < size_t(count); ++s) {
    if (next[s] != shards[s].at("instances").size())
      throw InputError(pathString(files[int(s)]) + ": holds instances the layout does not have");
    const json& t = shards[s].at("totals");
    for (const char* k : {"written", "rays", "hiddenTexels", "contactTexels", "enclosedTexels"})
      totals[k] = totals[k].get<uint64_t>() + t.at(k).get<uint64_t>();
    trace += shards[s].at("traceSeconds").get<double>();
    probe += shards[s].at("probeSeconds").get<double>();
    seconds += shards[s].at("seconds").get<double>();
  }
  m["instances"] = std::move(instances);
  m["totals"] = totals;
  m["traceSeconds"] = trace;
  m["probeSeconds"] = probe;
  m["raysPerSecond"] = trace > 0 ? totals["rays"].get<double>() / trace : 0.0;
  std::vector<BakedBlock> blocks;
  for (const std::string& b : layout.blockNames) blocks.push_back(readBakedBlock(layout.blocks.at(b), false, b));
  std::vector<const BakedBlock*> baked;
  for (const auto& b : blocks) baked.push_back(&b);
  // "seconds": the shards' and the merge's (as if the merge had started when the shards did).
  const auto start = t0 - std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
  writeLevelManifest(m, outDir, layout, baked, pngs, opt.gltf, opt.glb, referenceAbout(m), log, start);
  for (const auto& [i, f] : files) fs::remove(f, ec);
  return m;
}

}  // namespace aobake
