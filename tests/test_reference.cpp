// `aobake reference` and `aobake compare` (DESIGN.md 5).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/compare_outputs.h"
#include "bake/pipeline/level_assembly.h"
#include "bake/pipeline/map_compare.h"
#include "bake/pipeline/reference_bake.h"
#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "formats/gltf_writer.h"
#include "formats/png_io.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

namespace {

void writeCorner(const fs::path& p) { writeGlb(p, cornerBlock()); }

void writeLayout(const fs::path& p, const json& instances) {
  writeText(p, json({{"version", 1}, {"blocks", {{"corner", "baked/corner.bake.json"}}}, {"instances", instances}}).dump());
}

}  // namespace

TEST(Reference, LoneBlockEqualsItsOwnBake) {
  // With fixed and with adaptive sampling (the reference takes the block's own: its target error and cap,
  // not a fixed count), a lone block's reference is its bake bit for bit, and nothing in it is hidden.
  for (const double targetError : {0.0, 0.04}) {
    SCOPED_TRACE(targetError > 0 ? "adaptive" : "fixed");
    fs::path d = scratchDir(targetError > 0 ? "ref-lone-adaptive" : "ref-lone");
    writeCorner(d / "corner.glb");
    BakeOptions o;
    o.resolution = 48, o.samples = 64, o.distance = 1.5f, o.seed = 7, o.supersample = 2, o.gridPoints = 8, o.gridSamples = 64;
    o.targetError = targetError, o.maxSamples = 1024;
    bakeBlockFile(d / "corner.glb", d / "baked", o);
    writeLayout(d / "lone.json", json::array({{{"name", "c"}, {"block", "corner"}}}));
    ReferenceOptions ro;
    json m = referenceLevel(d / "lone.json", d / "ref", ro);
    ExrImage own = readExr(d / "baked" / "corner.ao.exr"), ref = readExr(d / "ref" / "c.ao.exr");
    ASSERT_EQ(own.planes[0].size(), ref.planes[0].size());
    EXPECT_EQ(0, std::memcmp(own.planes[0].data(), ref.planes[0].data(), own.planes[0].size() * 4));
    const json bake = json::parse(readAll(d / "baked" / "corner.bake.json"));
    EXPECT_EQ(m["totals"]["rays"].get<uint64_t>(), bake["ao"]["raysCast"].get<uint64_t>());
    EXPECT_EQ(m["totals"]["hiddenTexels"], 0);
    if (targetError > 0) {
      // Adaptive: some texels stopped early, some went on, so the count is neither 64 per sample point
      // nor fixed (the old reference cast 256 per texel here).
      const uint64_t covered = bake["texels"]["covered"].get<uint64_t>();
      EXPECT_NE(m["totals"]["rays"].get<uint64_t>(), 256 * covered);
    }
  }
}

TEST(Reference, NeighboursOccludeAndFarLevelsMatch) {
  fs::path d = scratchDir("ref-pair");
  writeCorner(d / "corner.glb");
  BakeOptions o;
  o.resolution = 32, o.samples = 128, o.distance = 2.0f, o.gridPoints = 8, o.gridSamples = 64;
  bakeBlockFile(d / "corner.glb", d / "baked", o);
  // Two corners facing each other, then the same pair a million metres away.
  writeLayout(d / "pair.json", json::array({{{"name", "a"}, {"block", "corner"}},
                                            {{"name", "b"}, {"block", "corner"}, {"translation", {2.5, 0, 0}},
                                             {"rotation", {0, 1, 0, 0}}}}));
  writeLayout(d / "far.json", json::array({{{"name", "a"}, {"block", "corner"}, {"translation", {1e6, 0, 1e6}}},
                                           {{"name", "b"}, {"block", "corner"}, {"translation", {1e6 + 2.5, 0, 1e6}},
                                            {"rotation", {0, 1, 0, 0}}}}));
  ReferenceOptions ro;
  referenceLevel(d / "pair.json", d / "near", ro);
  json far = referenceLevel(d / "far.json", d / "far", ro);
  EXPECT_NE(far["levelOrigin"][0].get<double>(), 0.0);  // traced relative to a level origin
  ExrImage own = readExr(d / "baked" / "corner.ao.exr"), near = readExr(d / "near" / "a.ao.exr"), f = readExr(d / "far" / "a.ao.exr");
  double darker = 0, worst = 0;
  for (size_t i = 0; i < own.planes[0].size(); ++i) {
    darker = std::max(darker, double(own.planes[0][i] - near.planes[0][i]));
    EXPECT_LE(near.planes[0][i], own.planes[0][i] + 1e-6f);  // a neighbour only adds occlusion
    worst = std::max(worst, double(std::fabs(near.planes[0][i] - f.planes[0][i])));
  }
  EXPECT_GT(darker, 0.1);
  // Far from the origin the rays are the same up to float rounding of the sample points: a handful of
  // rays per texel may flip at grazing edges (1/128 each).
  EXPECT_LE(worst, 3.0 / 128);
}

TEST(Compare, MapWithItselfIsExactlyZero) {
  fs::path d = scratchDir("cmp-self");
  writeCorner(d / "corner.glb");
  BakeOptions o;
  o.resolution = 32, o.samples = 32, o.gridPoints = 4, o.gridSamples = 16;
  bakeBlockFile(d / "corner.glb", d / "baked", o);
  CompareOptions co;
  co.heatmap = d / "heat.png";
  json r = compareOutputs(d / "baked" / "corner.ao.exr", d / "baked" / "corner.ao.exr", co);
  const json& s = r["overall"];
  EXPECT_EQ(s["rms"], 0.0);
  EXPECT_EQ(s["maxAbs"], 0.0);
  EXPECT_EQ(s["p99"], 0.0);
  EXPECT_EQ(s["above0.01"], 0.0);
  EXPECT_GT(s["texels"].get<size_t>(), 100u);
  EXPECT_NE(r["mask"].get<std::string>().find("corner.position.exr"), std::string::npos);  // covered texels only
  PngRgb8 heat = readPng8Rgb(d / "heat.png");
  EXPECT_GT(heat.width, 0);
}

TEST(Compare, KnownPerturbationGivesKnownFigures) {
  // 100 covered texels: 10 raised by 0.2, 20 lowered by 0.03, the rest equal; 100 uncovered texels differ
  // wildly and must not count.
  fs::path d = scratchDir("cmp-known");
  const int W = 20, H = 10;
  std::vector<float> a(W * H, 0.5f), b = a;
  ExrImage pos;
  pos.width = W, pos.height = H;
  pos.channels = {"R", "G", "B", "A"};
  pos.planes.assign(4, std::vector<float>(W * H, 0.0f));
  for (int i = 0; i < W * H; ++i) {
    bool covered = i % W < 10;
    pos.planes[3][i] = covered ? 1.0f : 0.0f;
    if (!covered) b[i] = 1.0f;
  }
  int k = 0;
  for (int i = 0; i < W * H; ++i) {
    if (i % W >= 10) continue;
    if (k < 10) b[i] = 0.5f - 0.2f;       // A - B = +0.2
    else if (k < 30) b[i] = 0.5f + 0.03f;  // A - B = -0.03
    ++k;
  }
  ExrImage ia, ib;
  ia.width = ib.width = W, ia.height = ib.height = H;
  ia.channels = ib.channels = {"Y"};
  ia.planes = {a}, ib.planes = {b};
  writeExr(d / "x.ao.exr", ia);
  writeExr(d / "y.ao.exr", ib);
  writeExr(d / "x.position.exr", pos);
  json s = compareOutputs(d / "x.ao.exr", d / "y.ao.exr", {})["overall"];
  EXPECT_EQ(s["texels"], 100);
  EXPECT_NEAR(s["rms"].get<double>(), std::sqrt((10 * 0.04 + 20 * 0.0009) / 100.0), 1e-6);
  EXPECT_NEAR(s["mean"].get<double>(), (10 * 0.2 - 20 * 0.03) / 100.0, 1e-6);
  EXPECT_NEAR(s["maxAbs"].get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(s["p99"].get<double>(), 0.2, 1e-6);  // the 99th of 100 sorted values is one of the ten 0.2s
  EXPECT_NEAR(s["above0.01"].get<double>(), 0.30, 1e-9);
  EXPECT_NEAR(s["above0.05"].get<double>(), 0.10, 1e-9);
  EXPECT_NEAR(s["above0.1"].get<double>(), 0.10, 1e-9);
  // --hidden-below 0.4 leaves out the ten texels where the truth B is 0.3: the rest differ by 0.03 or 0.
  CompareOptions hide;
  hide.hiddenBelow = 0.4;
  json h = compareOutputs(d / "x.ao.exr", d / "y.ao.exr", hide)["overall"];
  EXPECT_EQ(h["texels"], 90);
  EXPECT_NEAR(h["rms"].get<double>(), std::sqrt(20 * 0.0009 / 90.0), 1e-6);
  EXPECT_NEAR(h["maxAbs"].get<double>(), 0.03, 1e-6);
}

TEST(Compare, ManifestsPerInstanceAndOverall) {
  fs::path d = scratchDir("cmp-manifests");
  writeCorner(d / "corner.glb");
  BakeOptions o;
  o.resolution = 32, o.samples = 64, o.distance = 2.0f, o.gridPoints = 10, o.gridSamples = 256;
  bakeBlockFile(d / "corner.glb", d / "baked", o);
  // Two corners facing each other across a gap: floors x in [0, 2] and [2.5, 4.5], walls at x = 0 and 4.5.
  writeLayout(d / "pair.json", json::array({{{"name", "a"}, {"block", "corner"}},
                                            {{"name", "b"}, {"block", "corner"}, {"translation", {4.5, 0, 0}},
                                             {"rotation", {0, 1, 0, 0}}}}));
  AssembleOptions ao;
  assembleLevel(d / "pair.json", d / "asm", ao);
  referenceLevel(d / "pair.json", d / "ref", {});
  RunResult r = runAobake("compare " + q(d / "asm" / "manifest.json") + " " + q(d / "ref" / "manifest.json") +
                          " --json --heatmap " + q(d / "heat.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  json j = json::parse(r.out);
  ASSERT_EQ(j["instances"].size(), 2u);
  EXPECT_GT(j["overall"]["rms"].get<double>(), 0.0);
  EXPECT_LT(j["overall"]["rms"].get<double>(), 0.05);
  EXPECT_EQ(j["overall"]["texels"].get<size_t>(), 2 * j["instances"][0]["texels"].get<size_t>());
  RunResult self = runAobake("compare " + q(d / "ref" / "manifest.json") + " " + q(d / "ref" / "manifest.json") + " --json");
  EXPECT_EQ(json::parse(self.out)["overall"]["maxAbs"], 0.0);
  EXPECT_TRUE(fs::exists(d / "heat.png"));
  EXPECT_EQ(runAobake("compare " + q(d / "ref" / "manifest.json") + " " + q(d / "baked" / "corner.ao.exr")).code, 3);
}
