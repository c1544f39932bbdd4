// Bake farms and build systems (README "Baking on a farm"): shards of `bake` and `reference` run as
// separate processes give the outputs of one run byte for byte (reports and manifests: all but their
// timings); a merge refuses an incomplete set of shards; Embree's instruction set does not change a
// single map value; depfiles name every input, with paths escaped as Make and Ninja read them.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "bake/runtime/exr_io.h"
#include "formats/gltf_writer.h"
#include "cli_runner.h"
#include "bench_blocks.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

namespace {

const fs::path kSource = AOBAKE_SOURCE_DIR;
const char* const kKit[] = {"barrel", "crate", "floor", "pillar", "table", "wall", "wall_door"};

std::string kitArgs() {
  std::string s;
  for (const char* b : kKit) s += q(kSource / "samples" / "kit" / (std::string(b) + ".glb")) + " ";
  return s;
}
const std::string kBakeOptions = " --resolution 32 --samples 16 --grid 8 --grid-samples 64 -q";

// A report or manifest without what depends on the clock.
json untimed(json j) {
  if (j.is_object()) {
    for (const char* k : {"seconds", "phases", "raysPerSecond", "traceSeconds", "probeSeconds"}) j.erase(k);
    for (auto& [k, v] : j.items()) v = untimed(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = untimed(v);
  }
  return j;
}

// Every file of `a` is in `b` with the same bytes (JSON: the same content but for timings), and no more.
void expectSameFolder(const fs::path& a, const fs::path& b) {
  std::set<std::string> na, nb;
  for (const auto& e : fs::directory_iterator(a)) na.insert(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(b)) nb.insert(e.path().filename().string());
  EXPECT_EQ(na, nb);
  size_t maps = 0;
  for (const std::string& f : na) {
    if (!nb.count(f)) continue;
    const std::string x = readAll(a / f), y = readAll(b / f);
    if (f.size() > 5 && f.substr(f.size() - 5) == ".json") {
      EXPECT_EQ(untimed(json::parse(x)), untimed(json::parse(y))) << f;
    } else {
      EXPECT_TRUE(x == y) << f << " differs";
      ++maps;
    }
  }
  EXPECT_GT(maps, 10u);
}

}  // namespace

TEST(Farm, BakeShardsAreByteIdenticalToOneRun) {
  const fs::path d = scratchDir("farm-bake"), out = d / "out";
  ASSERT_EQ(runAobake("bake " + kitArgs() + "-o " + q(out) + kBakeOptions + " --json").code, 0);
  fs::rename(out, d / "one");
  // Three shards as three processes: each bakes its share (by sorted block name) into the same folder.
  std::set<std::string> baked;
  for (int i = 0; i < 3; ++i) {
    RunResult r = runAobake("bake " + kitArgs() + "-o " + q(out) + kBakeOptions + " --json --shard " + std::to_string(i) + "/3");
    ASSERT_EQ(r.code, 0) << r.err;
    for (const auto& e : json::parse(r.out)) EXPECT_TRUE(baked.insert(e["block"].get<std::string>()).second) << e["block"];
  }
  EXPECT_EQ(baked.size(), std::size(kKit));  // each block exactly once
  expectSameFolder(d / "one", out);
  // Shard 1/3 of the sorted names barrel, crate, floor, pillar, table, wall, wall_door: crate and table.
  RunResult r = runAobake("bake " + kitArgs() + "-o " + q(d / "s1") + kBakeOptions + " --json --shard 1/3");
  ASSERT_EQ(r.code, 0) << r.err;
  json s1 = json::parse(r.out);
  ASSERT_EQ(s1.size(), 2u);
  EXPECT_EQ(s1[0]["block"], "crate");
  EXPECT_EQ(s1[1]["block"], "table");
  for (const char* bad : {"3/3", "1", "-1/2", "a/b", "0/0"})
    EXPECT_EQ(runAobake("bake " + kitArgs() + "-o " + q(d / "bad") + " --shard " + bad).code, 2) << bad;
}

TEST(Farm, ReferenceShardsMergeToOneRun) {
  const fs::path d = scratchDir("farm-reference");
  ASSERT_EQ(runAobake("bake " + kitArgs() + "-o " + q(d / "kit") + kBakeOptions).code, 0);
  // The first instances of the sample room whose blocks the kit has: floor tiles, walls, a crate, a table.
  json room = json::parse(readAll(kSource / "samples" / "layouts" / "room.json"));
  json layout = {{"version", 1}, {"blocks", json::object()}, {"instances", json::array()}};
  for (const auto& e : room["instances"]) {
    const std::string b = e["block"];
    if (layout["instances"].size() >= 8 || !fs::exists(d / "kit" / (b + ".bake.json"))) continue;
    layout["blocks"][b] = "kit/" + b + ".bake.json";
    layout["instances"].push_back(e);
  }
  ASSERT_GE(layout["instances"].size(), 5u);
  writeText(d / "level.json", layout.dump(1));
  const std::string ref = "reference " + q(d / "level.json") + " -o " + q(d / "out") + " --samples 16 -q --gltf";
  ASSERT_EQ(runAobake(ref).code, 0);
  fs::rename(d / "out", d / "one");
  for (int i = 0; i < 3; ++i) {
    RunResult r = runAobake(ref + " --shard " + std::to_string(i) + "/3");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d / "out" / ("manifest.shard-" + std::to_string(i) + "-of-3.json")));
    EXPECT_FALSE(fs::exists(d / "out" / "manifest.json"));
  }
  // Merging without one shard names the missing one and writes nothing.
  fs::rename(d / "out" / "manifest.shard-2-of-3.json", d / "shard2.json");
  RunResult m = runAobake(ref + " --merge");
  EXPECT_EQ(m.code, 3);
  EXPECT_NE(m.err.find("manifest.shard-2-of-3.json missing"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(d / "out" / "manifest.json"));
  fs::rename(d / "shard2.json", d / "out" / "manifest.shard-2-of-3.json");
  m = runAobake(ref + " --merge");
  ASSERT_EQ(m.code, 0) << m.err;
  // The shard manifests are gone; the folder is one run's (level.gltf included), byte for byte.
  expectSameFolder(d / "one", d / "out");
  // --merge and --shard exclude each other; shards of another layout are refused, naming the file.
  EXPECT_EQ(runAobake(ref + " --merge --shard 0/3").code, 2);
  fs::copy_file(d / "level.json", d / "other.json");
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(runAobake(ref + " --shard " + std::to_string(i) + "/2").code, 0);
  RunResult o = runAobake("reference " + q(d / "other.json") + " -o " + q(d / "out") + " --samples 16 -q --merge");
  EXPECT_EQ(o.code, 3);
  EXPECT_NE(o.err.find("a shard of"), std::string::npos) << o.err;
}

TEST(Farm, MapsAreBitIdenticalAcrossEmbreeInstructionSets) {
  __builtin_cpu_init();
  std::vector<std::string> isas = {"sse2", "sse4.2"};
  if (__builtin_cpu_supports("avx2")) isas.push_back("avx2");
  if (__builtin_cpu_supports("avx512f")) isas.push_back("avx512");
  const fs::path d = scratchDir("farm-isa");
  // A 204,800-triangle heightfield (many grazing rays) and two kit blocks, maps and grids.
  BlockMesh hf = heightfield(320);
  writeGlb(d / "hf.glb", hf);
  const std::string in = q(d / "hf.glb") + " " + q(kSource / "samples" / "kit" / "arch.glb") + " " +
                         q(kSource / "samples" / "kit" / "table.glb");
  for (const std::string& isa : isas)
    ASSERT_EQ(runAobake("bake " + in + " -o " + q(d / isa) + " --resolution 64 --samples 32 --grid 10 --grid-samples 128 -q --isa " + isa).code, 0) << isa;
  EXPECT_EQ(json::parse(readAll(d / "sse2" / "hf.bake.json"))["isa"], "sse2");
  size_t values = 0;
  for (const std::string& isa : isas) {
    if (isa == "sse2") continue;
    for (const char* b : {"hf", "arch", "table"})
      for (const char* kind : {".ao.exr", ".grid.exr", ".position.exr", ".normal.exr"}) {
        const std::string f = std::string(b) + kind;
        const ExrImage x = readExr(d / "sse2" / f), y = readExr(d / isa / f);
        ASSERT_EQ(x.planes.size(), y.planes.size()) << f;
        for (size_t c = 0; c < x.planes.size(); ++c) {
          ASSERT_EQ(x.planes[c].size(), y.planes[c].size());
          EXPECT_EQ(0, std::memcmp(x.planes[c].data(), y.planes[c].data(), x.planes[c].size() * 4)) << isa << " " << f;
          values += x.planes[c].size();
        }
        EXPECT_EQ(readAll(d / "sse2" / (std::string(b) + ".ao.png")), readAll(d / isa / (std::string(b) + ".ao.png")));
      }
  }
  EXPECT_GT(values, 100000u);
  EXPECT_EQ(runAobake("bake " + in + " -o " + q(d / "bad") + " --isa neon").code, 2);
}

TEST(Farm, DepfilesNameEveryInputWithEscapedPaths) {
  const fs::path d = scratchDir("farm-depfile") / "a b#c$d";
  fs::create_directories(d);
  // A .gltf with an external buffer: its depfile rule names both.
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 0, 1, 1});
  writeGlb(d / "quad.glb", m);
  {  // the GLB's JSON chunk as quad.gltf, its BIN chunk as quad.bin
    const std::string glb = readAll(d / "quad.glb");
    uint32_t n = 0, b = 0;
    std::memcpy(&n, glb.data() + 12, 4);
    std::memcpy(&b, glb.data() + 20 + n, 4);
    json doc = json::parse(glb.substr(20, n));
    doc["buffers"][0]["uri"] = "quad.bin";
    doc["images"] = json::array({{{"uri", "tex%201.png"}}});  // an external image ("tex 1.png"), not decoded
    doc["textures"] = json::array({{{"source", 0}}});
    writeText(d / "tex 1.png", "\x89PNG\r\n\x1a\n");
    writeText(d / "quad.gltf", doc.dump());
    writeText(d / "quad.bin", glb.substr(28 + n, b));
  }
  const fs::path dep = d / "bake.d";
  RunResult r = runAobake("bake " + q(d / "quad.gltf") + " -o " + q(d / "out") + " --resolution 16 --samples 8 --grid 4 -q --depfile " + q(dep));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string esc = "a\\ b\\#c$$d";  // the folder "a b#c$d" as Make and Ninja read it
  const std::string text = readAll(dep);
  EXPECT_NE(text.find(esc + "/out/quad.bake.json:"), std::string::npos) << text;
  EXPECT_NE(text.find(esc + "/quad.gltf"), std::string::npos) << text;
  EXPECT_NE(text.find(esc + "/quad.bin"), std::string::npos) << text;
  EXPECT_NE(text.find(esc + "/tex\\ 1.png"), std::string::npos) << text;
  // Up to date: the outputs get the current time (a build system's touched input is then older).
  const auto before = fs::last_write_time(d / "out" / "quad.ao.exr");
  fs::last_write_time(d / "out" / "quad.ao.exr", before - std::chrono::hours(1));
  r = runAobake("bake " + q(d / "quad.gltf") + " -o " + q(d / "out") + " --resolution 16 --samples 8 --grid 4 -q --depfile " + q(dep));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GE(fs::last_write_time(d / "out" / "quad.ao.exr"), before);
  // assemble: the manifest depends on the layout and the report, maps and grid it read.
  writeText(d / "level.json", json({{"version", 1}, {"blocks", {{"quad", "out/quad.bake.json"}}},
                                    {"instances", json::array({{{"name", "q"}, {"block", "quad"}}})}}).dump());
  r = runAobake("assemble " + q(d / "level.json") + " -o " + q(d / "lvl") + " -q --depfile " + q(d / "lvl.d"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string a = readAll(d / "lvl.d");
  EXPECT_NE(a.find(esc + "/lvl/manifest.json:"), std::string::npos) << a;
  for (const char* f : {"/level.json", "/out/quad.bake.json", "/out/quad.ao.exr", "/out/quad.grid.exr", "/out/quad.normal.exr"})
    EXPECT_NE(a.find(esc + f), std::string::npos) << f << "\n" << a;
}
