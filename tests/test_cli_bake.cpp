// `aobake bake` end to end: exit codes, messages, nothing lost on failure, determinism across thread
// counts, up-to-date skipping, the outputs' channels and headers.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "formats/gltf_writer.h"
#include "formats/png_io.h"
#include "gltf_fixtures.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;

namespace {

void writeCornerBlock(const fs::path& p) { writeGlb(p, cornerBlock()); }

size_t countFiles(const fs::path& d) {
  size_t n = 0;
  for (auto& e : fs::directory_iterator(d)) n += e.is_regular_file();
  return n;
}

}  // namespace

TEST(CliBake, BrokenInputsExitThreeWithOneMessageAndReplaceNothing) {
  fs::path d = scratchDir("cli-broken");
  fs::path out = d / "out";
  fs::create_directories(out);
  for (const auto& c : brokenGltfCases(d)) {
    SCOPED_TRACE(c.name);
    // A good output from an earlier run must survive the failed one.
    std::string stem = c.path.stem().string();
    writeText(out / (stem + ".ao.exr"), "GOOD");
    size_t before = countFiles(out);
    RunResult r = runAobake("bake " + q(c.path) + " -o " + q(out) + " -q");
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.path.filename().string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_EQ(readAll(out / (stem + ".ao.exr")), "GOOD");
    EXPECT_EQ(countFiles(out), before);
  }
}

// A map that cannot be put in place (its name is taken by a folder) is an output failure: exit 4, one
// message naming it, no report (the record that the outputs are complete), no temporary file left.
// The maps are written concurrently, the largest first; the failure of one must reach the command.
TEST(CliBake, AMapThatCannotBeWrittenExitsFourWithoutAReport) {
  fs::path d = scratchDir("cli-unwritable-map");
  writeCornerBlock(d / "corner.glb");
  fs::create_directories(d / "out" / "corner.normal.exr");
  RunResult r = runAobake("bake " + q(d / "corner.glb") + " -o " + q(d / "out") +
                          " -q --resolution 32 --samples 16 --no-grid");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("corner.normal.exr"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out" / "corner.bake.json"));
  for (auto& e : fs::directory_iterator(d / "out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(CliBake, IgnoredRequiredExtensionBakesAndIsRecordedForTheReference) {
  fs::path d = scratchDir("cli-ignore-extension");
  nlohmann::json j = quadGltf(QuadData{});
  j["extensionsUsed"] = j["extensionsRequired"] = {"EXT_made_up_geometry"};
  writeJson(d / "odd.gltf", j);
  const std::string common = " -o " + q(d / "baked") + " --resolution 16 --samples 16 --grid 4 --grid-samples 16";
  EXPECT_EQ(runAobake("bake " + q(d / "odd.gltf") + common + " -q").code, 3);
  EXPECT_FALSE(fs::exists(d / "baked" / "odd.bake.json"));
  // Repeatable, one name each: the input after it stays an input.
  RunResult r = runAobake("bake --ignore-extension EXT_made_up_geometry --ignore-extension EXT_other " + q(d / "odd.gltf") +
                          common + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json rep = nlohmann::json::parse(r.out)[0];
  EXPECT_EQ(rep["parameters"]["ignoreExtensions"], nlohmann::json::array({"EXT_made_up_geometry", "EXT_other"}));
  bool warned = false;
  for (const auto& w : rep["warnings"]) warned |= w.get<std::string>().find("ignored as asked") != std::string::npos;
  EXPECT_TRUE(warned) << rep["warnings"].dump();
  // The reference reads the block again with the same choice.
  writeText(d / "level.json", nlohmann::json({{"version", 1}, {"blocks", {{"odd", "baked/odd.bake.json"}}},
                                              {"instances", {{{"block", "odd"}}}}}).dump());
  RunResult ref = runAobake("reference " + q(d / "level.json") + " -o " + q(d / "ref") + " -q");
  EXPECT_EQ(ref.code, 0) << ref.err;
  // inspect refuses the block too, and takes the same option.
  EXPECT_EQ(runAobake("inspect " + q(d / "odd.gltf")).code, 3);
  EXPECT_EQ(runAobake("inspect " + q(d / "odd.gltf") + " --ignore-extension EXT_made_up_geometry").code, 0);
}

TEST(CliBake, UsageErrorsExitTwo) {
  EXPECT_EQ(runAobake("bake").code, 2);
  EXPECT_EQ(runAobake("bake x.glb").code, 2);  // no -o
  EXPECT_EQ(runAobake("bake x.glb -o d --distance -1").code, 2);
  EXPECT_EQ(runAobake("bake x.glb -o d --samples 4 --target-error 0.01").code, 2);
  RunResult unknown = runAobake("frobnicate");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("unknown command \"frobnicate\" (the commands: bake, assemble"), std::string::npos) << unknown.err;
  RunResult h = runAobake("help bake");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("Example:"), std::string::npos);
  EXPECT_NE(h.out.find("--resolution"), std::string::npos);
  RunResult top = runAobake("--help");
  EXPECT_EQ(top.code, 0);
  EXPECT_NE(top.out.find("Exit codes"), std::string::npos);
}

TEST(CliBake, MissingInputFileIsBadInput) {
  fs::path d = scratchDir("cli-missing");
  RunResult r = runAobake("bake " + q(d / "nope.glb") + " -o " + q(d / "out"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("nope.glb"), std::string::npos);
}

TEST(CliBake, PixelsAreBitIdenticalForOneAndTwoThreads) {
  fs::path d = scratchDir("cli-threads");
  writeCornerBlock(d / "corner.glb");
  for (int t : {1, 2}) {
    RunResult r = runAobake("bake " + q(d / "corner.glb") + " -o " + q(d / ("t" + std::to_string(t))) +
                            " --resolution 64 --samples 64 --ss 2 --error-map -q --threads " + std::to_string(t));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  for (const char* f : {"corner.ao.exr", "corner.position.exr", "corner.normal.exr", "corner.error.exr"}) {
    ExrImage a = readExr(d / "t1" / f), b = readExr(d / "t2" / f);
    ASSERT_EQ(a.channels, b.channels) << f;
    for (size_t c = 0; c < a.planes.size(); ++c)
      EXPECT_EQ(0, std::memcmp(a.planes[c].data(), b.planes[c].data(), a.planes[c].size() * 4)) << f << " " << a.channels[c];
    // Headers differ only in the command line.
    for (const auto& at : a.attributes) {
      if (at.name == "aobake:command") continue;
      const ExrAttribute* other = b.attribute(at.name);
      ASSERT_NE(other, nullptr) << at.name;
      EXPECT_EQ(formatExrValue(at.value), formatExrValue(other->value)) << at.name;
    }
  }
  EXPECT_EQ(readAll(d / "t1" / "corner.ao.png"), readAll(d / "t2" / "corner.ao.png"));
}

TEST(CliBake, OutputsHaveTheDocumentedChannelsHeadersAndReport) {
  fs::path d = scratchDir("cli-outputs");
  writeCornerBlock(d / "corner.glb");
  RunResult r = runAobake("bake " + q(d / "corner.glb") + " -o " + q(d / "out") + " --resolution 64 --samples 32 --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["status"], "baked");
  ExrImage ao = readExr(d / "out" / "corner.ao.exr");
  EXPECT_EQ(ao.channels, std::vector<std::string>{"Y"});
  EXPECT_EQ(ao.width, 64);
  ASSERT_NE(ao.attribute("aobake:command"), nullptr);
  EXPECT_NE(std::get<std::string>(ao.attribute("aobake:command")->value).find("--resolution 64"), std::string::npos);
  EXPECT_NE(ao.attribute("aobake:version"), nullptr);
  EXPECT_EQ(std::get<int>(ao.attribute("aobake:samples")->value), 32);
  EXPECT_EQ(std::get<float>(ao.attribute("aobake:distance")->value), 1.0f);
  ExrImage pos = readExr(d / "out" / "corner.position.exr");
  EXPECT_EQ(pos.channels.size(), 4u);
  const auto& A = *pos.plane("A");
  const auto& V = ao.planes[0];
  size_t covered = 0;
  for (size_t i = 0; i < A.size(); ++i) {
    ASSERT_TRUE(std::isfinite(V[i]));
    ASSERT_GE(V[i], 0.0f);
    ASSERT_LE(V[i], 1.0f);
    covered += A[i] == 1.0f;
  }
  // The PNG holds the same map in 16 bits, stored linearly: gAMA 1.0 (100000) before the pixels.
  PngGrey16 png = readPng16Grey(d / "out" / "corner.ao.png");
  ASSERT_EQ(png.width, 64);
  ASSERT_EQ(png.pixels.size(), V.size());
  for (size_t i = 0; i < V.size(); ++i) ASSERT_EQ(png.pixels[i], uint16_t(std::lround(V[i] * 65535.0f))) << i;
  const std::string pngBytes = readAll(d / "out" / "corner.ao.png");
  const size_t gama = pngBytes.find("gAMA");
  ASSERT_NE(gama, std::string::npos);
  EXPECT_EQ(pngBytes.substr(gama + 4, 4), std::string("\x00\x01\x86\xa0", 4));
  EXPECT_LT(gama, pngBytes.find("IDAT"));
  nlohmann::json rep = nlohmann::json::parse(readAll(d / "out" / "corner.bake.json"));
  EXPECT_EQ(rep["texels"]["covered"].get<size_t>(), covered);
  EXPECT_EQ(rep["parameters"]["samples"], 32);
  EXPECT_EQ(rep["ao"]["raysCast"].get<size_t>(), covered * 32);
  EXPECT_EQ(rep["outputs"]["ao"], "corner.ao.exr");
  EXPECT_FALSE(rep["inputHash"].get<std::string>().empty());
  // No temporary files are left behind.
  for (auto& e : fs::directory_iterator(d / "out")) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

TEST(CliBake, UpToDateOutputsAreSkippedUnlessForcedOrChanged) {
  fs::path d = scratchDir("cli-uptodate");
  writeCornerBlock(d / "corner.glb");
  std::string base = "bake " + q(d / "corner.glb") + " -o " + q(d / "out") + " --resolution 32 --samples 16";
  ASSERT_EQ(runAobake(base).code, 0);
  auto t0 = fs::last_write_time(d / "out" / "corner.ao.exr");
  RunResult again = runAobake(base);
  EXPECT_EQ(again.code, 0);
  EXPECT_NE(again.err.find("up to date"), std::string::npos) << again.err;
  EXPECT_EQ(fs::last_write_time(d / "out" / "corner.ao.exr"), t0);
  RunResult changed = runAobake(base + " --seed 3");  // other parameters: baked again
  EXPECT_EQ(changed.err.find("up to date"), std::string::npos) << changed.err;
  RunResult forced = runAobake(base + " --seed 3 --force");
  EXPECT_EQ(forced.err.find("up to date"), std::string::npos) << forced.err;
  // A changed input is baked again.
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0});
  writeGlb(d / "corner.glb", m);
  RunResult edited = runAobake(base + " --seed 3");
  EXPECT_EQ(edited.err.find("up to date"), std::string::npos) << edited.err;
}

TEST(CliBake, OneBadBlockDoesNotStopTheOthers) {
  fs::path d = scratchDir("cli-mixed");
  writeCornerBlock(d / "good.glb");
  writeText(d / "bad.gltf", "{");
  RunResult r = runAobake("bake " + q(d / "bad.gltf") + " " + q(d / "good.glb") + " -o " + q(d / "out") + " --resolution 16 --samples 8 -q");
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(fs::exists(d / "out" / "good.ao.exr"));
  EXPECT_FALSE(fs::exists(d / "out" / "bad.ao.exr"));
}

TEST(CliBake, PaletteUvsFailWithoutUnwrapAndBakeWithIt) {
  fs::path kenney = fs::path(AOBAKE_SHARED_DIR) / "assets" / "kenney-starter-kit-fps" / "models";
  if (!fs::is_directory(kenney)) GTEST_SKIP() << "../shared/assets is absent";
  fs::path d = scratchDir("cli-palette");
  for (const char* piece : {"wall-low.glb", "platform.glb"}) {
    SCOPED_TRACE(piece);
    RunResult r = runAobake("bake " + q(kenney / piece) + " -o " + q(d / "out") + " --resolution 64 --samples 8 --grid 4 --grid-samples 16 -q");
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("TEXCOORD_0 is unusable for an AO map: 100% of its triangles have zero area"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--unwrap"), std::string::npos) << r.err;
    RunResult u = runAobake("bake " + q(kenney / piece) + " -o " + q(d / "out") + " --resolution 64 --samples 8 --grid 4 --grid-samples 16 --unwrap -q");
    ASSERT_EQ(u.code, 0) << u.err;
    std::string stem = fs::path(piece).stem().string();
    nlohmann::json rep = nlohmann::json::parse(readAll(d / "out" / (stem + ".bake.json")));
    EXPECT_EQ(rep["input"], stem + ".unwrapped.glb");  // the maps belong to the copy with lightmap UVs
    EXPECT_GE(rep["uvSet"].get<int>(), 1);
    EXPECT_EQ(rep["texels"]["overlapTexels"], 0);
    // Up to date the second time, although the copy is regenerated only when needed.
    RunResult again = runAobake("bake " + q(kenney / piece) + " -o " + q(d / "out") + " --resolution 64 --samples 8 --grid 4 --grid-samples 16 --unwrap");
    EXPECT_NE(again.err.find("up to date"), std::string::npos) << again.err;
    EXPECT_EQ(rep["outputs"]["unwrapped"], stem + ".unwrapped.glb");
    // Without the copy (which the maps are laid out on) the bake is not up to date.
    fs::remove(d / "out" / (stem + ".unwrapped.glb"));
    RunResult rebake = runAobake("bake " + q(kenney / piece) + " -o " + q(d / "out") + " --resolution 64 --samples 8 --grid 4 --grid-samples 16 --unwrap");
    ASSERT_EQ(rebake.code, 0) << rebake.err;
    EXPECT_EQ(rebake.err.find("up to date"), std::string::npos) << rebake.err;
    EXPECT_TRUE(fs::exists(d / "out" / (stem + ".unwrapped.glb")));
  }
}

// A folder argument bakes the .gltf and .glb files directly inside it, sorted, leaving out subfolders,
// other files and the NAME.unwrapped.glb copies an --unwrap bake writes; a folder without blocks is bad
// input, and so is a folder named as a file (it once failed with "std::bad_alloc").
TEST(CliBake, FoldersBakeTheBlocksInThem) {
  fs::path d = scratchDir("cli-folder");
  fs::create_directories(d / "kit" / "sub");
  writeCornerBlock(d / "kit" / "b.glb");
  writeCornerBlock(d / "kit" / "a.GLB");
  writeCornerBlock(d / "kit" / "a.unwrapped.glb");
  writeCornerBlock(d / "kit" / "sub" / "deep.glb");
  writeText(d / "kit" / "notes.txt", "not a block");
  RunResult r = runAobake("bake " + q(d / "kit") + " -o " + q(d / "out") + " --resolution 16 --samples 8 --no-grid --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 2u) << j.dump(1);
  EXPECT_EQ(j[0]["block"], "a");
  EXPECT_EQ(j[1]["block"], "b");
  EXPECT_FALSE(fs::exists(d / "out" / "deep.ao.exr"));

  fs::create_directories(d / "empty");
  r = runAobake("bake " + q(d / "empty") + " -o " + q(d / "out2"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("a folder without .gltf or .glb files"), std::string::npos) << r.err;
  fs::create_directories(d / "odd.json");
  r = runAobake("assemble " + q(d / "odd.json") + " -o " + q(d / "out3"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("odd.json is a folder, not a file"), std::string::npos) << r.err;
}
