// Assembly (DESIGN.md 4): composited maps against an independent quadrature of the truth, invariance
// under moving, rotating and mirroring the level, bad layouts, determinism.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/runtime/errors.h"
#include "bake/pipeline/level_assembly.h"
#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "bake/runtime/tclip.h"
#include "formats/gltf_writer.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

namespace {

// The floor: a 4 x 4 m upward quad, y = 0, UV u <-> z, v <-> x over the whole square.
// The wall: a closed slab 4 m wide (x), 2 m high, 0.2 m thick, centred on its own origin in x and z.
struct Kit {
  fs::path dir, baked;
};

Kit bakeKit(const std::string& name, float D = 2.0f, int gridPoints = 32) {
  Kit k;
  k.dir = scratchDir(name);
  k.baked = k.dir / "baked";
  BlockMesh floor;
  addQuad(floor, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, {0, 0, 1, 1});
  writeGlb(k.dir / "floor.glb", floor);
  BlockMesh wall;
  addBox(wall, {-2, 0, -0.1f}, {2, 2, 0.1f}, false);
  writeGlb(k.dir / "wall.glb", wall);
  BakeOptions o;
  o.resolution = 64;
  o.samples = 64;
  o.distance = D;
  o.gridPoints = gridPoints;
  o.gridSamples = 1024;
  bakeBlockFile(k.dir / "floor.glb", k.baked, o);
  bakeBlockFile(k.dir / "wall.glb", k.baked, o);
  return k;
}

json instance(const std::string& name, const std::string& block, const glm::dmat4& m) {
  std::vector<double> v(16);
  std::memcpy(v.data(), &m[0][0], 16 * sizeof(double));
  return {{"name", name}, {"block", block}, {"matrix", v}};
}

fs::path writeLayout(const Kit& k, const std::string& file, const json& instances) {
  json j = {{"version", 1},
            {"blocks", {{"floor", "baked/floor.bake.json"}, {"wall", "baked/wall.bake.json"}}},
            {"instances", instances}};
  writeText(k.dir / file, j.dump(1));
  return k.dir / file;
}

glm::dmat4 translate(double x, double y, double z) { return glm::translate(glm::dmat4(1.0), glm::dvec3(x, y, z)); }
glm::dmat4 rotateY(double deg) { return glm::rotate(glm::dmat4(1.0), glm::radians(deg), glm::dvec3(0, 1, 0)); }
glm::dmat4 scale(double x, double y, double z) { return glm::scale(glm::dmat4(1.0), glm::dvec3(x, y, z)); }

// Cosine-weighted occlusion of the box [lo, hi] seen from p (normal +y) within distance D, by midpoint
// quadrature over the cosine-weighted hemisphere (r = sqrt(u), phi = 2 pi v): independent of Embree.
// Whether the ray from p along dir meets the box [lo, hi] within distance D (slabs).
bool rayMeetsBox(glm::dvec3 p, glm::dvec3 dir, glm::dvec3 lo, glm::dvec3 hi, double D) {
  double t0 = 0, t1 = D;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(dir[k]) < 1e-15) {
      if (p[k] < lo[k] || p[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - p[k]) / dir[k], tb = (hi[k] - p[k]) / dir[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

double boxOcclusion(glm::dvec3 p, glm::dvec3 lo, glm::dvec3 hi, double D, int n = 256) {
  int hits = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      double u = (a + 0.5) / n, v = (b + 0.5) / n;
      double r = std::sqrt(u), phi = 2 * M_PI * v;
      hits += rayMeetsBox(p, glm::dvec3(r * std::cos(phi), std::sqrt(1 - u), r * std::sin(phi)), lo, hi, D);
    }
  return double(hits) / (double(n) * n);
}

// The cone model at p itself, without a grid (DESIGN.md 2): A and d of the box [lo, hi] within D over
// the full sphere (a spherical Fibonacci lattice of n directions), then 1 - T_clip(n . d, A) for the
// normal +y. What the assembly would give with exact grid values at every receiver.
double coneModelV(glm::dvec3 p, glm::dvec3 lo, glm::dvec3 hi, double D, int n = 16384) {
  int hits = 0;
  glm::dvec3 sum(0.0);
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z), phi = M_PI * (1 + std::sqrt(5.0)) * (i + 0.5);
    const glm::dvec3 dir(r * std::cos(phi), z, r * std::sin(phi));
    if (rayMeetsBox(p, dir, lo, hi, D)) ++hits, sum += dir;
  }
  const double A = double(hits) / n, len = glm::length(sum);
  return 1.0 - tclip(len > 0 ? sum.y / len : 0.0, A);
}

struct FloorMap {
  std::vector<float> V;
  std::vector<glm::vec3> pos;
  std::vector<uint8_t> covered;
};

FloorMap floorMap(const Kit& k, const fs::path& outDir, const std::string& instanceName) {
  FloorMap f;
  json m = json::parse(readAll(outDir / "manifest.json"));
  std::string map;
  for (const auto& e : m["instances"])
    if (e["name"] == instanceName) map = e["map"];
  EXPECT_FALSE(map.empty());
  f.V = readExr(outDir / map).planes[0];
  ExrImage p = readExr(k.baked / "floor.position.exr");
  for (size_t i = 0; i < f.V.size(); ++i) {
    f.pos.push_back({(*p.plane("R"))[i], (*p.plane("G"))[i], (*p.plane("B"))[i]});
    f.covered.push_back((*p.plane("A"))[i] > 0.5f);
  }
  return f;
}

fs::path assemble(const Kit& k, const fs::path& layout, const std::string& out, bool simple = false) {
  AssembleOptions o;
  o.model = simple ? OcclusionModel::Simple : OcclusionModel::Cone;
  assembleLevel(layout, k.dir / out, o);
  return k.dir / out;
}

}  // namespace

TEST(Assembly, LoneInstanceKeepsItsBlocksMap) {
  Kit k = bakeKit("asm-lone", 2.0f, 8);
  fs::path layout = writeLayout(k, "lone.json", json::array({instance("f", "floor", glm::dmat4(1.0))}));
  fs::path out = assemble(k, layout, "out");
  json m = json::parse(readAll(out / "manifest.json"));
  ASSERT_EQ(m["instances"].size(), 1u);
  EXPECT_EQ(m["instances"][0]["written"], false);
  EXPECT_EQ(m["instances"][0]["map"], "../baked/floor.ao.exr");
  EXPECT_EQ(m["totals"]["written"], 0);
  EXPECT_FALSE(fs::exists(out / "f.ao.exr"));
  EXPECT_FALSE(fs::exists(out / "f.ao.png"));
}

TEST(Assembly, FloorAgainstWallMatchesQuadratureOfTheTruth) {
  const double D = 2.0;
  Kit k = bakeKit("asm-floor-wall", float(D), 32);
  fs::path layout = writeLayout(k, "level.json", json::array({instance("floor", "floor", glm::dmat4(1.0)),
                                                              instance("wall", "wall", translate(0, 0, -2.1))}));
  FloorMap dir = floorMap(k, assemble(k, layout, "directional"), "floor");
  FloorMap simple = floorMap(k, assemble(k, layout, "simple", true), "floor");
  double s2d = 0, s2s = 0, s2m = 0, maxd = 0, maxs = 0;
  size_t n = 0;
  for (size_t i = 0; i < dir.V.size(); ++i) {
    if (!dir.covered[i]) continue;
    glm::dvec3 p(dir.pos[i]);
    double truth = 1.0 - boxOcclusion(p, {-2, 0, -2.2}, {2, 2, -2.0}, D);
    double ed = dir.V[i] - truth, es = simple.V[i] - truth;
    s2d += ed * ed, s2s += es * es, maxd = std::max(maxd, std::fabs(ed)), maxs = std::max(maxs, std::fabs(es));
    if (i % 4 == 0) s2m += 4 * std::pow(coneModelV(p + glm::dvec3(0, 1e-6, 0), {-2, 0, -2.2}, {2, 2, -2.0}, D) - truth, 2);
    ++n;
  }
  double rmsd = std::sqrt(s2d / n), rmss = std::sqrt(s2s / n), rmsm = std::sqrt(s2m / n);
  std::printf("floor against wall, %zu texels: directional RMS %.4f max %.4f; simple RMS %.4f max %.4f; the cone model "
              "at the exact points (no grid) RMS %.4f\n", n, rmsd, maxd, rmss, maxs, rmsm);
  // Measured RMS 0.0135, max 0.085 (cone, plane; the plain lookup gives the same here: within one cell of
  // the wall the floor faces its interior points, beyond it the lighter sample is the plain one). Most of
  // it is the cone model's: a systematic darkening of 0.01 to 0.04 between 0.1 and 1 m from the wall. The
  // cone model evaluated at the texels themselves with exact A and d, without any grid, has RMS 0.0126
  // (every fourth texel): above the issue's 0.008, which no lookup can reach with this model. The grid
  // adds about sqrt(0.0135^2 - 0.0126^2) = 0.005. The quadrature's own error (256 x 256 midpoint) is
  // below 1e-3, the floor's own map is exactly 1.
  EXPECT_LE(rmsd, 0.016);
  EXPECT_LE(maxd, 0.1);
  EXPECT_GT(rmss, 2 * rmsd);
  EXPECT_NEAR(rmsm, 0.0126, 0.001);  // the model's own error (a property of T_clip's cone, not of the grid)
  EXPECT_LE(rmsd, rmsm + 0.002);
}

TEST(Assembly, FarAwayLevelEqualsTheUnmovedOne) {
  Kit k = bakeKit("asm-far", 2.0f, 16);
  const glm::dmat4 far = translate(1e6, 0, 1e6);
  fs::path a = writeLayout(k, "near.json", json::array({instance("floor", "floor", glm::dmat4(1.0)),
                                                        instance("wall", "wall", translate(0.7, 0, -2.1))}));
  fs::path b = writeLayout(k, "far.json", json::array({instance("floor", "floor", far),
                                                       instance("wall", "wall", far * translate(0.7, 0, -2.1))}));
  FloorMap na = floorMap(k, assemble(k, a, "near"), "floor"), fa = floorMap(k, assemble(k, b, "far"), "floor");
  double worst = 0;
  for (size_t i = 0; i < na.V.size(); ++i) worst = std::max(worst, double(std::fabs(na.V[i] - fa.V[i])));
  EXPECT_LE(worst, 1e-5);
  float minV = 1;
  for (float v : na.V) minV = std::min(minV, v);
  EXPECT_LT(minV, 0.8f);  // the wall does reach the floor
}

TEST(Assembly, RotatedAndMirroredLevelsGiveTheRotatedAndMirroredResult) {
  Kit k = bakeKit("asm-rot", 2.0f, 16);
  const glm::dmat4 wallAt = translate(0.7, 0, -2.1);  // off-centre in x: the plain map is not symmetric
  fs::path plainL = writeLayout(k, "plain.json", json::array({instance("floor", "floor", glm::dmat4(1.0)),
                                                              instance("wall", "wall", wallAt)}));
  FloorMap plain = floorMap(k, assemble(k, plainL, "plain"), "floor");
  auto lookup = [&](glm::dvec3 p) -> float {  // the plain map at the floor texel at block position p
    for (size_t i = 0; i < plain.pos.size(); ++i)
      if (plain.covered[i] && glm::length(glm::dvec3(plain.pos[i]) - p) < 1e-4) return plain.V[i];
    ADD_FAILURE() << "no texel at " << p.x << "," << p.z;
    return -1;
  };
  // The whole level rotated, or mirrored (negative scale): relative placement unchanged, same maps.
  for (const auto& [name, M] : {std::pair{"rotated", rotateY(90) * translate(3, 1, -5)}, std::pair{"mirrored", scale(-1, 1, 1)},
                                std::pair{"mirrored-rotated", rotateY(37) * scale(1, 1, -1)}}) {
    SCOPED_TRACE(name);
    fs::path l = writeLayout(k, std::string(name) + ".json",
                             json::array({instance("floor", "floor", M), instance("wall", "wall", M * wallAt)}));
    FloorMap f = floorMap(k, assemble(k, l, name), "floor");
    double worst = 0;
    for (size_t i = 0; i < f.V.size(); ++i) worst = std::max(worst, double(std::fabs(f.V[i] - plain.V[i])));
    EXPECT_LE(worst, 1e-5);
  }
  // Only the floor rotated by 90 degrees about its centre: its texel at block position p sits where the plain
  // floor's texel R p sits, and gets that texel's value.
  {
    const glm::dmat4 R = rotateY(90);
    fs::path l = writeLayout(k, "floor-rotated.json", json::array({instance("floor", "floor", R), instance("wall", "wall", wallAt)}));
    FloorMap f = floorMap(k, assemble(k, l, "floor-rotated"), "floor");
    double worst = 0;
    for (size_t i = 0; i < f.V.size(); ++i)
      if (f.covered[i]) worst = std::max(worst, double(std::fabs(f.V[i] - lookup(glm::dvec3(R * glm::dvec4(glm::dvec3(f.pos[i]), 1))))));
    EXPECT_LE(worst, 1e-4);
  }
  // Only the floor mirrored in x: its texel at block position (x, z) sits at world (-x, z).
  {
    const glm::dmat4 S = scale(-1, 1, 1);
    fs::path l = writeLayout(k, "floor-mirrored.json", json::array({instance("floor", "floor", S), instance("wall", "wall", wallAt)}));
    FloorMap f = floorMap(k, assemble(k, l, "floor-mirrored"), "floor");
    double worst = 0;
    for (size_t i = 0; i < f.V.size(); ++i)
      if (f.covered[i]) worst = std::max(worst, double(std::fabs(f.V[i] - lookup(glm::dvec3(-f.pos[i].x, f.pos[i].y, f.pos[i].z)))));
    EXPECT_LE(worst, 1e-4);
  }
}

TEST(Assembly, BadLayoutsExitThreeNameTheInstanceAndWriteNothing) {
  Kit k = bakeKit("asm-bad", 2.0f, 8);
  // A block baked with another distance.
  BakeOptions o;
  o.resolution = 16, o.samples = 8, o.distance = 1.0f, o.gridPoints = 4, o.gridSamples = 16;
  bakeBlockFile(k.dir / "wall.glb", k.dir / "other", o);
  json blocks = {{"floor", "baked/floor.bake.json"}, {"wall", "baked/wall.bake.json"},
                 {"wall1", "other/wall.bake.json"}, {"ghost", "baked/ghost.bake.json"}};
  auto write = [&](const std::string& file, const json& instances) {
    writeText(k.dir / file, json({{"version", 1}, {"blocks", blocks}, {"instances", instances}}).dump());
    return k.dir / file;
  };
  json ok = {{"name", "f0"}, {"block", "floor"}};
  struct Case {
    std::string name;
    fs::path layout;
    std::string expect;
  };
  std::vector<Case> cases = {
      {"unknown block", write("unknown.json", {ok, {{"name", "x1"}, {"block", "nope"}}}), "instance 1 \"x1\": unknown block \"nope\""},
      {"singular matrix", write("singular.json", {ok, {{"name", "s1"}, {"block", "wall"}, {"scale", {1, 0, 1}}}}), "instance 1 \"s1\": the transform is singular"},
      {"non-finite matrix", write("nonfinite.json", {ok, {{"name", "n1"}, {"block", "wall"}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1e308, 1e308, 0, 1}}}}), "instance 1 \"n1\": the transform is not finite"},
      {"missing baked files", write("missing.json", {ok, {{"name", "g1"}, {"block", "ghost"}}}), "instance 1 \"g1\", block \"ghost\""},
      {"different D", write("distance.json", {ok, {{"name", "w1"}, {"block", "wall1"}}}), "instance 1 \"w1\", block \"wall1\": baked with --distance 1"},
      {"duplicate names", write("dup.json", {ok, ok}), "instance 1 \"f0\": the name is used by an earlier instance"},
      {"matrix and TRS", write("both.json", {{{"name", "b0"}, {"block", "floor"}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}, {"scale", {1, 1, 1}}}}), "instance 0 \"b0\": \"matrix\" excludes"},
      {"bad quaternion", write("quat.json", {{{"name", "q0"}, {"block", "floor"}, {"rotation", {0, 0, 0, 2}}}}), "instance 0 \"q0\": \"rotation\" is not a unit quaternion"},
  };
  writeText(k.dir / "invalid.json", "{\"version\": 1, \"blocks\": {");
  cases.push_back({"invalid JSON", k.dir / "invalid.json", "invalid JSON"});
  // JSON cannot hold NaN or infinity (the parser refuses 1e999 as invalid JSON); what overflows the float
  // math of the bake is refused as not finite.
  writeText(k.dir / "inf.json", "{\"version\":1,\"blocks\":{\"floor\":\"baked/floor.bake.json\"},\"instances\":[{\"name\":\"i0\",\"block\":\"floor\",\"translation\":[1e999,0,0]}]}");
  cases.push_back({"overflowing number", k.dir / "inf.json", "invalid JSON"});
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    fs::path out = k.dir / ("out-" + c.layout.stem().string());
    RunResult r = runAobake("assemble " + q(c.layout) + " -o " + q(out) + " -q");
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.layout.filename().string()), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "something was written";
    if (std::string(c.name) == "different D") {  // the reference refuses it with the same message
      RunResult ref = runAobake("reference " + q(c.layout) + " -o " + q(out) + " -q --samples 4");
      EXPECT_EQ(ref.code, 3) << ref.err;
      EXPECT_NE(ref.err.find(c.expect), std::string::npos) << ref.err;
    }
  }
}

// Bake reports and manifests are read with the layout's nesting limit: a report of a million nested
// brackets is refused (exit 3) instead of recursing through it.
TEST(Assembly, DeeplyNestedBakeReportIsRefused) {
  fs::path d = scratchDir("asm-deep-report");
  writeText(d / "deep.bake.json", std::string(1000000, '[') + std::string(1000000, ']'));
  writeText(d / "level.json", "{\"version\":1,\"blocks\":{\"deep\":\"deep.bake.json\"},\"instances\":[{\"name\":\"i0\",\"block\":\"deep\"}]}");
  RunResult r = runAobake("assemble " + q(d / "level.json") + " -o " + q(d / "out") + " -q");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("deep.bake.json: invalid JSON: nested deeper than 64 levels"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(Assembly, BitIdenticalForOneAndTwoThreads) {
  Kit k = bakeKit("asm-threads", 2.0f, 12);
  fs::path layout = writeLayout(k, "level.json", json::array({instance("floor", "floor", glm::dmat4(1.0)),
                                                              instance("wall", "wall", translate(0.3, 0, -2.1)),
                                                              instance("wall2", "wall", translate(2.1, 0, 0) * rotateY(90))}));
  for (int t : {1, 2})
    ASSERT_EQ(runAobake("assemble " + q(layout) + " -o " + q(k.dir / ("t" + std::to_string(t))) + " -q --threads " + std::to_string(t)).code, 0);
  json m = json::parse(readAll(k.dir / "t1" / "manifest.json"));
  size_t compared = 0;
  for (const auto& e : m["instances"]) {
    if (!e["written"].get<bool>()) continue;
    std::string f = e["map"];
    ExrImage a = readExr(k.dir / "t1" / f), b = readExr(k.dir / "t2" / f);
    EXPECT_EQ(0, std::memcmp(a.planes[0].data(), b.planes[0].data(), a.planes[0].size() * 4)) << f;
    EXPECT_EQ(readAll(k.dir / "t1" / (e["name"].get<std::string>() + ".ao.png")),
              readAll(k.dir / "t2" / (e["name"].get<std::string>() + ".ao.png")));
    ++compared;
  }
  EXPECT_GE(compared, 2u);
}

// --previous: after a move, only the instances the moved one's grid reaches (old and new place) are
// composited; every map equals a fresh full assembly's bit for bit, the others are not rewritten.
TEST(Assembly, PreviousManifestRecompositesOnlyWhatAChangeReaches) {
  Kit k = bakeKit("asm-previous", 2.0f, 12);
  auto level = [&](const std::string& file, const glm::dmat4& wallB, bool withWallB = true) {
    json in = json::array({instance("floorA", "floor", glm::dmat4(1.0)), instance("wallA", "wall", translate(0, 0, -2.1)),
                           instance("floorB", "floor", translate(100, 0, 0))});
    if (withWallB) in.push_back(instance("wallB", "wall", wallB));
    return writeLayout(k, file, in);
  };
  const fs::path l1 = level("l1.json", translate(100, 0, -2.1)), l2 = level("l2.json", translate(100.05, 0, -2.1)),
                 l3 = level("l3.json", glm::dmat4(1.0), false);
  const fs::path out = k.dir / "out", prev = out / "manifest.json";
  ASSERT_EQ(runAobake("assemble " + q(l1) + " -o " + q(out) + " -q").code, 0);
  json m1 = json::parse(readAll(prev));
  EXPECT_EQ(m1["totals"]["composited"], 4);
  const std::string floorA1 = readAll(out / "floorA.ao.exr"), wallA1 = readAll(out / "wallA.ao.exr");
  const std::string floorB1 = readAll(out / "floorB.ao.exr");

  // A no-op: nothing composited, nothing rewritten.
  RunResult r = runAobake("assemble " + q(l1) + " -o " + q(out) + " --previous " + q(prev) + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["previous"]["used"], true);
  EXPECT_EQ(json::parse(r.out)["totals"]["composited"], 0);

  // Move wallB by 5 cm: floorB and wallB change, floorA and wallA (100 m away) keep their maps.
  r = runAobake("assemble " + q(l2) + " -o " + q(out) + " --previous " + q(prev) + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  json m2 = json::parse(r.out);
  EXPECT_EQ(m2["previous"]["composited"], 2);
  EXPECT_EQ(m2["previous"]["reused"], 2);
  EXPECT_EQ(m2["instances"][0]["reused"], true);
  EXPECT_EQ(m2["instances"][1]["reused"], true);
  EXPECT_FALSE(m2["instances"][2].contains("reused"));
  EXPECT_FALSE(m2["instances"][3].contains("reused"));
  EXPECT_NE(readAll(out / "floorB.ao.exr"), floorB1);
  ASSERT_EQ(runAobake("assemble " + q(l2) + " -o " + q(k.dir / "fresh2") + " -q").code, 0);
  for (const char* f : {"floorA.ao.exr", "wallA.ao.exr", "floorB.ao.exr", "wallB.ao.exr"}) {
    ExrImage a = readExr(out / f), b = readExr(k.dir / "fresh2" / f);
    ASSERT_EQ(a.planes[0].size(), b.planes[0].size()) << f;
    EXPECT_EQ(0, std::memcmp(a.planes[0].data(), b.planes[0].data(), a.planes[0].size() * 4)) << f;
  }
  EXPECT_EQ(readAll(out / "floorA.ao.exr"), floorA1);  // not rewritten (its header still names the first command)
  EXPECT_EQ(readAll(out / "wallA.ao.exr"), wallA1);

  // Into another folder: the reused maps are copied there.
  r = runAobake("assemble " + q(l2) + " -o " + q(k.dir / "other") + " --previous " + q(prev) + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["previous"]["composited"], 0);
  EXPECT_EQ(readAll(k.dir / "other" / "floorA.ao.exr"), floorA1);
  EXPECT_EQ(readAll(k.dir / "other" / "wallB.ao.exr"), readAll(out / "wallB.ao.exr"));

  // Remove wallB: floorB is composited again; nothing reaches it now, so it points at its block's map
  // and its stale map and wallB's are gone.
  r = runAobake("assemble " + q(l3) + " -o " + q(out) + " --previous " + q(prev) + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  json m3 = json::parse(r.out);
  EXPECT_EQ(m3["previous"]["composited"], 1);
  EXPECT_EQ(m3["instances"][2]["written"], false);
  EXPECT_FALSE(fs::exists(out / "floorB.ao.exr"));
  EXPECT_FALSE(fs::exists(out / "wallB.ao.exr"));
  EXPECT_TRUE(fs::exists(out / "floorA.ao.exr"));

  // A deleted map is written again.
  fs::remove(out / "wallA.ao.exr");
  r = runAobake("assemble " + q(l3) + " -o " + q(out) + " --previous " + q(prev) + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["previous"]["composited"], 1);
  EXPECT_EQ(readExr(out / "wallA.ao.exr").planes[0], readExr(k.dir / "fresh2" / "wallA.ao.exr").planes[0]);

  // Other settings, or no manifest yet: everything is assembled, and the manifest says why.
  r = runAobake("assemble " + q(l3) + " -o " + q(out) + " --model simple --previous " + q(prev) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  json m4 = json::parse(r.out);
  EXPECT_EQ(m4["previous"]["used"], false);
  EXPECT_NE(m4["previous"]["reason"].get<std::string>().find("model"), std::string::npos);
  EXPECT_NE(r.err.find("assembling every instance"), std::string::npos) << r.err;
  EXPECT_EQ(m4["totals"]["composited"], 3);
  r = runAobake("assemble " + q(l3) + " -o " + q(k.dir / "new") + " --previous " + q(k.dir / "new" / "manifest.json") + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["previous"]["used"], false);
  EXPECT_EQ(json::parse(r.out)["totals"]["composited"], 3);
}

TEST(Assembly, ManifestNamesNeighboursAndCounts) {
  Kit k = bakeKit("asm-manifest", 2.0f, 12);
  fs::path layout = writeLayout(k, "level.json", json::array({instance("floor", "floor", glm::dmat4(1.0)),
                                                              instance("wall", "wall", translate(0, 0, -2.1)),
                                                              instance("far-floor", "floor", translate(100, 0, 0))}));
  RunResult r = runAobake("assemble " + q(layout) + " -o " + q(k.dir / "out") + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  json m = json::parse(r.out);
  EXPECT_EQ(m["instances"][0]["neighbours"], json::array({"wall"}));
  EXPECT_GT(m["instances"][0]["changedTexels"].get<size_t>(), 100u);
  EXPECT_LT(m["instances"][0]["minV"].get<double>(), 0.7);
  EXPECT_EQ(m["instances"][1]["neighbours"], json::array({"floor"}));  // the floor's grid reaches the wall's base
  EXPECT_EQ(m["instances"][2]["written"], false);
  EXPECT_EQ(m["instances"][2]["map"], "../baked/floor.ao.exr");
  EXPECT_GT(m["evaluationsPerSecond"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(k.dir / "out" / "floor.ao.png"));
  // The manifest and the maps' headers say how they were made (the defaults: cone model, plane lookup).
  EXPECT_EQ(m["model"], "cone");
  EXPECT_EQ(m["lookup"], "plane");
  EXPECT_EQ(m["lookupOffset"], 0.0);
  EXPECT_TRUE(m["instances"][0].contains("facingLookups"));
  uint64_t behind = 0;
  for (const json& e : m["instances"]) behind += e.value("behindPlane", uint64_t(0));
  EXPECT_TRUE(m["instances"][0].contains("behindPlane"));
  EXPECT_EQ(m["totals"]["behindPlane"].get<uint64_t>(), behind);
  EXPECT_LE(behind, m["totals"]["evaluations"].get<uint64_t>());
  ExrImage floorMap = readExr(k.dir / "out" / "floor.ao.exr");
  ASSERT_NE(floorMap.attribute("aobake:lookup"), nullptr);
  EXPECT_EQ(std::get<std::string>(floorMap.attribute("aobake:lookup")->value), "plane");
  EXPECT_EQ(std::get<std::string>(floorMap.attribute("aobake:model")->value), "cone");
  // --model simple --lookup plain is recorded as such, and gives other maps.
  RunResult s = runAobake("assemble " + q(layout) + " -o " + q(k.dir / "simple") + " --model simple --lookup plain --json -q");
  ASSERT_EQ(s.code, 0) << s.err;
  json ms = json::parse(s.out);
  EXPECT_EQ(ms["model"], "simple");
  EXPECT_EQ(ms["lookup"], "plain");
  EXPECT_FALSE(ms["instances"][0].contains("facingLookups"));
  EXPECT_NE(readExr(k.dir / "simple" / "floor.ao.exr").planes[0], floorMap.planes[0]);
  // Unknown names and offsets outside [0, 1] are usage errors.
  EXPECT_EQ(runAobake("assemble " + q(layout) + " -o " + q(k.dir / "bad") + " --lookup bilinear").code, 2);
  EXPECT_EQ(runAobake("assemble " + q(layout) + " -o " + q(k.dir / "bad") + " --model sh").code, 2);
  EXPECT_EQ(runAobake("assemble " + q(layout) + " -o " + q(k.dir / "bad") + " --lookup-offset 2").code, 2);
  // --diagnostics: a lookup map per written instance. The floor texels next to the wall lie within one
  // grid cell of the wall's solid, so some of their lookups are facing.
  RunResult d = runAobake("assemble " + q(layout) + " -o " + q(k.dir / "diag") + " --diagnostics --json -q");
  ASSERT_EQ(d.code, 0) << d.err;
  json md = json::parse(d.out);
  ASSERT_TRUE(md["instances"][0].contains("diagnostics"));
  ExrImage diag = readExr(k.dir / "diag" / md["instances"][0]["diagnostics"].get<std::string>());
  ASSERT_NE(diag.plane("facing"), nullptr);
  ASSERT_NE(diag.plane("occluders"), nullptr);
  double facing = 0, occluded = 0;
  for (float v : *diag.plane("facing")) facing += v;
  for (float v : *diag.plane("occluders")) occluded += v;
  EXPECT_EQ(size_t(facing), md["instances"][0]["facingLookups"].get<size_t>());
  EXPECT_GT(facing, 0.0);
  EXPECT_GE(occluded, double(md["instances"][0]["changedTexels"].get<size_t>()));  // one occluder per changed texel
  EXPECT_EQ(readExr(k.dir / "diag" / "floor.ao.exr").planes[0], floorMap.planes[0]);  // diagnostics change nothing
}

TEST(Assembly, TclipTableGivesNearlyTheClosedForm) {
  Kit k = bakeKit("asm-table", 2.0f, 12);
  fs::path layout = writeLayout(k, "level.json", json::array({instance("floor", "floor", glm::dmat4(1.0)),
                                                              instance("wall", "wall", translate(0, 0, -2.1))}));
  ASSERT_EQ(runAobake("tclip -o " + q(k.dir / "t.exr") + " --size 64").code, 0);
  AssembleOptions o;
  o.tclipFile = k.dir / "t.exr";
  assembleLevel(layout, k.dir / "table", o);
  FloorMap closed = floorMap(k, assemble(k, layout, "closed"), "floor");
  FloorMap table = floorMap(k, k.dir / "table", "floor");
  double worst = 0;
  for (size_t i = 0; i < closed.V.size(); ++i) worst = std::max(worst, double(std::fabs(closed.V[i] - table.V[i])));
  EXPECT_GT(worst, 0.0);   // it is a different evaluation
  EXPECT_LT(worst, 3e-3);  // within the table's bilinear error (1.4e-3) per neighbour
}

TEST(Assembly, LevelGltfFromTheCommandLinePassesTheValidator) {
  Kit k = bakeKit("asm-gltf", 2.0f, 8);
  fs::path layout = writeLayout(k, "level.json", json::array({instance("floor", "floor", glm::dmat4(1.0)),
                                                              instance("wall", "wall", translate(0, 0, -2.1)),
                                                              instance("mirrored", "wall", translate(0, 0, 2.1) * scale(-1, 1, 1)),
                                                              instance("far", "floor", translate(1e6, 0, 0))}));
  RunResult r = runAobake("assemble " + q(layout) + " -o " + q(k.dir / "out") + " --gltf --glb --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  json m = json::parse(r.out);
  EXPECT_EQ(m["gltf"]["file"], "level.gltf");
  EXPECT_EQ(m["glb"]["file"], "level.glb");
  EXPECT_EQ(m["glb"]["materials"], m["gltf"]["materials"]);
  ASSERT_TRUE(fs::is_regular_file(k.dir / "out" / "level.glb"));
  json g = json::parse(readAll(k.dir / "out" / "level.gltf"));
  // Every instance has its own material whose occlusionTexture is its map (the far floor: its block's own).
  std::set<std::string> uris;
  for (const auto& img : g["images"]) uris.insert(img["uri"].get<std::string>());
  EXPECT_TRUE(uris.count("floor.ao.png"));
  // The far floor's map is its block's own, outside the folder: a copy in textures/ with the same bytes.
  std::string farUri;
  for (const auto& u : uris)
    if (u.rfind("textures/", 0) == 0 && u.find("floor.ao.png") != std::string::npos) farUri = u;
  ASSERT_NE(farUri, "");
  EXPECT_EQ(readAll(k.dir / "out" / farUri), readAll(k.dir / "baked" / "floor.ao.png"));
  EXPECT_EQ(m["gltf"]["copiedImages"], 1);
  EXPECT_GE(g["materials"].size(), 4u);
  EXPECT_EQ(g["asset"]["extras"]["aobake"]["maps"], "assembled");
  EXPECT_EQ(g["asset"]["extras"]["aobake"]["model"], "cone");
  EXPECT_EQ(g["asset"]["extras"]["aobake"]["lookup"], "plane");
  fs::path validator = fs::path(AOBAKE_SOURCE_DIR) / "build" / "npm" / "node_modules" / "gltf-validator";
  if (!fs::is_directory(validator) || std::system("command -v node >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "the glTF validator is not installed (scripts/install_validator.sh)";
  for (const char* file : {"level.gltf", "level.glb"}) {
    SCOPED_TRACE(file);
    std::string cmd = "node '" + (fs::path(AOBAKE_SOURCE_DIR) / "tests" / "validate_gltf.js").string() + "' '" +
                      (k.dir / "out" / file).string() + "' > '" + (k.dir / "validation.json").string() + "'";
    int status = std::system(cmd.c_str());
    json v = json::parse(readAll(k.dir / "validation.json"));
    EXPECT_EQ(WEXITSTATUS(status), 0) << v.dump(1);
    EXPECT_EQ(v["numErrors"], 0) << v.dump(1);
  }
}

TEST(Assembly, BakeWithALayoutBakesOnlyTheBlocksItUses) {
  fs::path d = scratchDir("asm-bake-layout");
  BlockMesh a, b;
  addQuad(a, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0});
  addBox(b, {-1, 0, -1}, {1, 1, 1}, false);
  writeGlb(d / "floor.glb", a);
  writeGlb(d / "crate.glb", b);
  writeText(d / "level.json", json({{"version", 1}, {"blocks", {{"floor", "baked/floor.bake.json"}}},
                                    {"instances", {{{"block", "floor"}}}}}).dump());
  RunResult r = runAobake("bake " + q(d / "floor.glb") + " " + q(d / "crate.glb") + " -o " + q(d / "baked") +
                          " --layout " + q(d / "level.json") + " --resolution 16 --samples 8 --grid 4 --grid-samples 16");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("baking 1 of 2 inputs"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(d / "baked" / "floor.bake.json"));
  EXPECT_FALSE(fs::exists(d / "baked" / "crate.bake.json"));
}

// A layout names its blocks as it likes ("ground" for floor.bake.json): the manifests key their blocks by
// those names, so compare and preview read them (they once looked the instances' block names up among
// the file stems).
TEST(Assembly, LayoutBlockNamesNeedNotBeFileStems) {
  Kit k = bakeKit("asm-block-names", 2.0f, 8);
  json j = {{"version", 1},
            {"blocks", {{"ground", "baked/floor.bake.json"}, {"w", "baked/wall.bake.json"}}},
            {"instances", json::array({{{"name", "floor"}, {"block", "ground"}},
                                       {{"name", "wall"}, {"block", "w"}, {"translation", {0, 0, -2.1}}}})}};
  writeText(k.dir / "named.json", j.dump());
  RunResult a = runAobake("assemble " + q(k.dir / "named.json") + " -o " + q(k.dir / "asm") + " -q");
  ASSERT_EQ(a.code, 0) << a.err;
  RunResult r = runAobake("reference " + q(k.dir / "named.json") + " -o " + q(k.dir / "ref") + " --samples 16 --glb -q");
  ASSERT_EQ(r.code, 0) << r.err;
  // The reference's level.glb: the same level with the reference maps (what a viewer shows beside the assembly).
  EXPECT_EQ(json::parse(readAll(k.dir / "ref" / "manifest.json"))["glb"]["file"], "level.glb");
  EXPECT_GT(fs::file_size(k.dir / "ref" / "level.glb"), fs::file_size(k.dir / "ref" / "floor.ao.png"));
  for (const char* dir : {"asm", "ref"}) {
    json m = json::parse(readAll(k.dir / dir / "manifest.json"));
    EXPECT_TRUE(m["blocks"].contains("ground") && m["blocks"].contains("w")) << m["blocks"].dump();
    EXPECT_EQ(m["blocks"].size(), 2u);
  }
  RunResult c = runAobake("compare " + q(k.dir / "asm" / "manifest.json") + " " + q(k.dir / "ref" / "manifest.json") + " --json");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_GT(json::parse(c.out)["overall"]["texels"].get<size_t>(), 0u);
  RunResult p = runAobake("preview " + q(k.dir / "asm" / "manifest.json") + " -o " + q(k.dir / "p.png") + " --size 64x48");
  EXPECT_EQ(p.code, 0) << p.err;
}
