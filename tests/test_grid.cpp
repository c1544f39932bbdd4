// AO grids (DESIGN.md 3.4 and 8): analytic fields, interior fill, border renormalization and its failure,
// file round trips, determinism.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <tbb/global_control.h>

#include "bake/runtime/errors.h"
#include "bake/trace/grid_bake.h"
#include "cli_runner.h"
#include "bake/runtime/grid_file.h"
#include "formats/gltf_writer.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;

namespace {
// The grid of a mesh (single-sided faces) with these settings.
GridBakeResult bakeMeshGrid(const BlockMesh& m, int points, int samples, float distance) {
  BlockScene scene(m, false);
  GridBakeOptions o;
  o.points = points;
  o.samples = samples;
  o.distance = distance;
  return bakeGrid(scene, o);
}

// The index j of the grid plane y = v, or -1 when none lies within 1e-6 of it.
int gridPlaneY(const AoGrid& g, double v) {
  for (int j = 0; j < g.res.y; ++j)
    if (std::fabs(g.position(0, j, 0).y - v) < 1e-6) return j;
  return -1;
}
}  // namespace

TEST(GridResolution, LongestAxisGetsThePointsOthersInProportion) {
  EXPECT_EQ(gridResolution({4, 2, 1}, 33), glm::ivec3(33, 17, 9));
  EXPECT_EQ(gridResolution({10, 0.01f, 10}, 32), glm::ivec3(32, 2, 32));  // at least 2
  EXPECT_EQ(gridResolution({1, 1, 1}, 2), glm::ivec3(2, 2, 2));
}

// A sphere of radius R seen from distance r covers a cap of the sphere of directions with
// cos(half-angle) = sqrt(1 - R^2/r^2): A = (1 - sqrt(1 - R^2/r^2))/2, and d points at the centre.
TEST(GridBake, SphereMatchesTheSolidAngleOfItsCap) {
  const float R = 1.0f;
  BlockMesh m;
  addSphere(m, {0, 0, 0}, R, 128, 64);
  BlockScene scene(m, false);
  GridBakeOptions o;
  o.points = 17;
  o.samples = 4096;  // enough hits at the far corners (A ~ 0.016) for the direction to settle within 2 degrees
  o.distance = INFINITY;
  o.margin = 1.0f;
  GridBakeResult r = bakeGrid(scene, o);
  const AoGrid& g = r.grid;
  int checked = 0;
  double worst = 0, worstAngle = 0;
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        glm::dvec3 p = g.position(i, j, k);
        double dist = glm::length(p);
        size_t idx = g.index(i, j, k);
        if (dist < 1.05 * R) continue;
        double exact = (1.0 - std::sqrt(1.0 - (R * R) / (dist * dist))) / 2.0;
        double se = std::sqrt(exact * (1 - exact) / o.samples);
        double dev = std::fabs(r.rawA[idx] - exact);
        worst = std::max(worst, dev / se);
        EXPECT_LE(dev, 4 * se) << "r = " << dist << " A = " << r.rawA[idx] << " exact " << exact;
        glm::dvec3 toCentre = -p / dist;
        double angle = std::acos(std::clamp(glm::dot(glm::dvec3(r.rawD[idx]), toCentre), -1.0, 1.0)) * 180.0 / M_PI;
        worstAngle = std::max(worstAngle, angle);
        EXPECT_LE(angle, 2.0) << "r = " << dist;
        ++checked;
      }
  EXPECT_GT(checked, 3000);
  std::printf("sphere grid: %d points, worst |A - exact| %.2f standard errors, worst direction %.3f degrees, Am %.4f\n",
              checked, worst, worstAngle, g.Am);
  // Points inside the sphere are interior and were filled.
  EXPECT_GT(r.interiorFilled, 0u);
  // With D = inf the border sees the sphere: Am > 0, and after renormalization the border is 0.
  EXPECT_GT(g.Am, 0.0f);
  EXPECT_EQ(g.A[g.index(0, 0, 0)], 0.0f);
}

// With a finite D a sphere of radius R seen from distance r occludes the directions whose ray meets it
// within D: all of its cap when D >= sqrt(r^2 - R^2), else the directions within phi of the centre with
// cos phi = (r^2 + D^2 - R^2) / (2 r D) (the triangle centre, point, hit): A = (1 - cos phi) / 2, and 0
// beyond r = R + D. The points farther than D from the sphere's box cast no ray (a fifth of them here);
// every other point, out to the edge of the reach, matches the formula.
TEST(GridBake, SphereWithFiniteDistanceMatchesItsTruncatedCap) {
  const double R = 0.5, D = 0.5;
  BlockMesh m;
  addSphere(m, {0, 0, 0}, float(R), 128, 64);
  const int samples = 1024;
  GridBakeResult r = bakeMeshGrid(m, 31, samples, float(D));  // points on the axes out to 0.87 D from the sphere
  const AoGrid& g = r.grid;
  int checked = 0, reachFar = 0;
  double worst = 0;
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        const glm::dvec3 p = g.position(i, j, k);
        const double dist = glm::length(p);
        if (dist < 1.05 * R) continue;
        double exact = 0.0;
        if (dist < R + D) {
          const double c = dist * dist - R * R <= D * D ? std::sqrt(1.0 - R * R / (dist * dist))
                                                        : (dist * dist + D * D - R * R) / (2.0 * dist * D);
          exact = (1.0 - c) / 2.0;
        }
        const size_t idx = g.index(i, j, k);
        const double se = std::max(std::sqrt(exact * (1 - exact) / samples), 1.0 / samples);
        const double dev = std::fabs(r.rawA[idx] - exact);
        worst = std::max(worst, dev / se);
        EXPECT_LE(dev, 4 * se) << "r = " << dist << " A = " << r.rawA[idx] << " exact " << exact;
        reachFar += dist > R + 0.75 * D && exact > 0;
        ++checked;
      }
  EXPECT_GT(checked, 20000);
  EXPECT_GT(reachFar, 500);  // the last quarter of the reach, where the box's far points begin
  // The points that cast no ray are those farther than D from the box [-R, R]^3, counted here apart (the
  // margin against rounding puts the few within 1e-4 of D on either side).
  size_t beyond = 0, beyondOrAt = 0;
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        const glm::dvec3 p = g.position(i, j, k);
        const double boxDist = glm::length(p - glm::clamp(p, glm::dvec3(-R), glm::dvec3(R)));
        beyond += boxDist > D * (1 + 1e-4), beyondOrAt += boxDist > D * (1 - 1e-4);
      }
  EXPECT_GT(beyond, g.points() / 5);
  EXPECT_GE(r.farPoints, beyond);
  EXPECT_LE(r.farPoints, beyondOrAt);
  std::printf("finite-D sphere grid: %d points checked, worst |A - exact| %.2f standard errors, %zu of %zu points cast no ray\n",
              checked, worst, r.farPoints, g.points());
}

// beyondReach: a point is beyond the block's reach only when farther than D from its box, off a face,
// an edge or a corner, near the origin and far from it (where the float positions round to 1e-3).
TEST(GridBake, BeyondReachIsFartherThanDFromTheBox) {
  for (const double offset : {0.0, 1e4}) {
    Box3 box;
    box.lo = glm::vec3(glm::dvec3(offset) + glm::dvec3(-1, -0.5, -0.25));
    box.hi = glm::vec3(glm::dvec3(offset) + glm::dvec3(1, 0.5, 0.25));
    const float D = 0.75f;
    const glm::dvec3 lo(box.lo), hi(box.hi);
    const glm::dvec3 dirs[3] = {{1, 0, 0}, glm::normalize(glm::dvec3(1, 1, 0)), glm::normalize(glm::dvec3(-1, 1, -1))};
    for (const glm::dvec3& u : dirs) {
      // From the box's point on that side (a face centre, an edge's middle, a corner) outwards along u.
      glm::dvec3 base = 0.5 * (lo + hi);
      for (int a = 0; a < 3; ++a)
        if (u[a] != 0) base[a] = u[a] > 0 ? hi[a] : lo[a];
      // Within: to float rounding (positions at 1e4 are 1e-3 apart). Beyond: past the margin, 1e-5 of D
      // plus the largest coordinate (0.1 at 1e4).
      const double in = offset > 0 ? 1e-2 : 1e-4, out = offset > 0 ? 0.2 : 1e-4;
      EXPECT_FALSE(beyondReach(glm::vec3(base + (D * (1 - in)) * u), box, D)) << offset;
      EXPECT_FALSE(beyondReach(glm::vec3(base + (0.5 * D) * u), box, D)) << offset;
      EXPECT_TRUE(beyondReach(glm::vec3(base + (D * (1 + out)) * u), box, D)) << offset;
      EXPECT_TRUE(beyondReach(glm::vec3(base + (3.0 * D) * u), box, D)) << offset;
    }
    EXPECT_FALSE(beyondReach(glm::vec3(glm::dvec3(offset) + glm::dvec3(0, 0, 100)), box, INFINITY));
    EXPECT_FALSE(beyondReach(box.lo, box, D));  // on the box
  }
}

TEST(GridBake, SlabWithFiniteDistanceIsZeroBeyondD) {
  BlockMesh m;
  addBox(m, {-2, 0, -2}, {2, 0.2f, 2}, false);
  GridBakeOptions o;
  o.samples = 256;
  o.distance = 0.75f;
  GridBakeResult r = bakeMeshGrid(m, 24, o.samples, o.distance);
  const AoGrid& g = r.grid;
  EXPECT_EQ(g.Am, 0.0f);
  EXPECT_FLOAT_EQ(g.bounds.lo.y, -0.75f);
  EXPECT_FLOAT_EQ(g.bounds.hi.x, 2.75f);
  int far = 0, near = 0;
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        glm::dvec3 p = g.position(i, j, k);
        glm::dvec3 q = glm::clamp(p, glm::dvec3(-2, 0, -2), glm::dvec3(2, 0.2, 2));
        double dist = glm::length(p - q);
        float a = g.A[g.index(i, j, k)];
        if (dist > o.distance * 1.0001) {
          EXPECT_EQ(a, 0.0f) << "point at distance " << dist;
          ++far;
        } else if (dist > 0 && dist < 0.5 * o.distance) {
          EXPECT_GT(a, 0.0f);
          ++near;
        }
      }
  EXPECT_GT(far, 100);
  EXPECT_GT(near, 100);
}

// The fill against a known interior: the grid points inside a solid cube are exactly the interior ones,
// the first wave's points (next to an open point) take the mean of their open face neighbours' traced A
// (then renormalized like every point), and no filled point keeps a direction.
TEST(GridBake, InteriorFillIsTheMeanOfTheOpenNeighbours) {
  BlockMesh m;
  addBox(m, {-1, -1, -1}, {1, 1, 1}, false);  // a solid cube: points inside see only back faces
  BlockScene scene(m, false);
  GridBakeOptions o;
  o.points = 32;
  o.samples = 128;
  o.distance = 4.0f;  // beyond the cube's diagonal: every ray from inside hits
  GridBakeResult r = bakeGrid(scene, o);
  const AoGrid& g = r.grid;
  size_t inside = 0, firstWave = 0;
  const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        const size_t idx = g.index(i, j, k);
        const glm::dvec3 p(g.position(i, j, k));
        const double e = std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
        ASSERT_GT(std::fabs(e - 1.0), 1e-3);  // no point on a face: inside or out is clear
        EXPECT_EQ(r.interior[idx], e < 1.0 ? 1 : 0) << "point (" << i << "," << j << "," << k << ")";
        if (!r.interior[idx]) continue;
        ++inside;
        EXPECT_EQ(g.d[idx], glm::vec3(0.0f));
        double sum = 0;
        int open = 0;
        for (const auto& d : off) {
          const int a = i + d[0], b = j + d[1], c = k + d[2];
          if (a < 0 || b < 0 || c < 0 || a >= g.res.x || b >= g.res.y || c >= g.res.z) continue;
          const size_t nb = g.index(a, b, c);
          if (!r.interior[nb]) sum += r.rawA[nb], ++open;
        }
        if (open == 0) continue;
        ++firstWave;
        const double mean = sum / open;
        const double expected = std::max((mean - g.Am) / (1.0 - g.Am), 0.0);
        EXPECT_NEAR(g.A[idx], expected, 1e-6) << "point (" << i << "," << j << "," << k << ")";
      }
  EXPECT_GT(firstWave, 50u);
  EXPECT_EQ(r.interiorFilled, inside);
  EXPECT_GT(inside, firstWave);  // deeper points came from later waves
}

// A wall thicker than a cell: its inner layer is interior and carries no direction, while the open points
// beside it keep theirs, pointing into the wall from either side (not their meaningless mean).
TEST(GridBake, ThinWallKeepsTheOpenSidesDirections) {
  BlockMesh m;
  addBox(m, {-0.15f, 0, -1}, {0.15f, 2, 1}, false);
  BlockScene scene(m, false);
  GridBakeOptions o;
  o.points = 24;
  o.samples = 512;
  o.distance = 1.0f;
  GridBakeResult r = bakeGrid(scene, o);
  const AoGrid& g = r.grid;
  size_t checkedInside = 0, checkedBeside = 0;
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i) {
        const glm::dvec3 p(g.position(i, j, k));
        if (std::fabs(p.z) > 0.7 || p.y < 0.3 || p.y > 1.7) continue;  // away from the wall's edges
        const size_t idx = g.index(i, j, k);
        if (std::fabs(p.x) < 0.14) {
          EXPECT_TRUE(r.interior[idx]);
          EXPECT_EQ(g.d[idx], glm::vec3(0.0f));
          ++checkedInside;
        } else if (std::fabs(p.x) > 0.16 && std::fabs(p.x) < 0.4) {
          EXPECT_FALSE(r.interior[idx]);
          const double towardsWall = -std::copysign(1.0, p.x) * g.d[idx].x;
          EXPECT_GT(towardsWall, 0.95) << "point at x = " << p.x;
          ++checkedBeside;
        }
      }
  EXPECT_GT(checkedInside, 10u);
  EXPECT_GT(checkedBeside, 20u);
}

TEST(GridBake, TooTightAGridFailsWithTheMarginThatWouldDo) {
  // A closed room seen from inside: with the grid shrunk inside the room, every border point is fully
  // occluded (Am = 1).
  BlockMesh m;
  addBox(m, {-2, 0, -2}, {2, 3, 2}, /*inward=*/true);
  BlockScene scene(m, false);
  GridBakeOptions o;
  o.points = 8;
  o.samples = 64;
  o.distance = INFINITY;
  o.margin = -0.1f;
  try {
    bakeGrid(scene, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::string w = e.what();
    EXPECT_NE(w.find("Am = 1"), std::string::npos) << w;
    EXPECT_NE(w.find("--grid-margin"), std::string::npos) << w;
  }
}

TEST(GridCli, TooTightGridExitsThreeAndWritesNothing) {
  fs::path d = scratchDir("grid-tight");
  BlockMesh m;
  addBox(m, {-2, 0, -2}, {2, 3, 2}, true);
  writeGlb(d / "room.glb", m);
  RunResult r = runAobake("bake " + q(d / "room.glb") + " -o " + q(d / "out") +
                          " --resolution 16 --samples 8 --distance inf --grid 8 --grid-samples 64 --grid-margin -0.1");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("room.glb"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--grid-margin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out" / "room.grid.exr"));
  EXPECT_FALSE(fs::exists(d / "out" / "room.ao.exr"));
}

TEST(GridFile, RoundTripsBitExactlyWithItsMetadata) {
  fs::path d = scratchDir("grid-roundtrip");
  BlockMesh m;
  addBox(m, {-1, 0, -0.5f}, {1, 2, 0.5f}, false);
  BlockScene scene(m, false);
  GridBakeOptions o;
  o.points = 12;
  o.samples = 128;
  o.distance = INFINITY;
  o.margin = 0.5f;
  AoGrid g = bakeGrid(scene, o).grid;
  writeGridFile(d / "box.grid.exr", g, {{"aobake:block", std::string("box")}});
  GridFile back = readGridFile(d / "box.grid.exr");
  EXPECT_EQ(back.grid.res, g.res);
  EXPECT_EQ(back.grid.bounds.lo, g.bounds.lo);
  EXPECT_EQ(back.grid.bounds.hi, g.bounds.hi);
  EXPECT_TRUE(std::isinf(back.grid.distance));
  EXPECT_EQ(back.grid.Am, g.Am);
  EXPECT_EQ(back.grid.raysPerPoint, 128);
  EXPECT_TRUE(back.grid.hasDirection);
  ASSERT_EQ(back.grid.A.size(), g.A.size());
  EXPECT_EQ(0, std::memcmp(back.grid.A.data(), g.A.data(), g.A.size() * 4));
  EXPECT_EQ(0, std::memcmp(back.grid.d.data(), g.d.data(), g.d.size() * 12));
  // The file's layout: pixel (i + k*nx, j) holds point (i, j, k).
  ExrImage img = readExr(d / "box.grid.exr");
  EXPECT_EQ(img.width, g.res.x * g.res.z);
  EXPECT_EQ(img.height, g.res.y);
  int i = 3, j = 5, k = 2;
  EXPECT_EQ((*img.plane("A"))[size_t(j) * img.width + i + k * g.res.x], g.A[g.index(i, j, k)]);
  glm::mat4 m2g = std::get<glm::mat4>(img.attribute("aobake:modelToGrid")->value);
  glm::vec4 hi = m2g * glm::vec4(g.bounds.hi, 1.0f), lo = m2g * glm::vec4(g.bounds.lo, 1.0f);
  EXPECT_NEAR(hi.x, 1.0f, 1e-6);
  EXPECT_NEAR(hi.z, 1.0f, 1e-6);
  EXPECT_NEAR(lo.y, 0.0f, 1e-6);
  // Other tools read the typed attributes.
  if (std::system("command -v iinfo >/dev/null 2>&1") == 0) {
    std::string cmd = "iinfo -v '" + (d / "box.grid.exr").string() + "' > '" + (d / "iinfo.txt").string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::string text = readAll(d / "iinfo.txt");
    for (const char* key : {"aobake:resolution: 12", "aobake:distance: inf", "aobake:Am:", "aobake:raysPerPoint: 128",
                            "aobake:modelToGrid:", "aobake:boundsMin:", "aobake:boundsMax:"})
      EXPECT_NE(text.find(key), std::string::npos) << key << "\n" << text;
  }
}

TEST(GridFile, BrokenGridsAreRefused) {
  fs::path d = scratchDir("grid-broken");
  AoGrid g;
  g.res = {2, 2, 2};
  g.bounds.lo = glm::vec3(0), g.bounds.hi = glm::vec3(1);
  g.raysPerPoint = 4;
  g.A.assign(8, 0.25f);
  g.d.assign(8, glm::vec3(0, 1, 0));
  writeGridFile(d / "ok.grid.exr", g);
  EXPECT_NO_THROW(readGridFile(d / "ok.grid.exr"));
  ExrImage img = readExr(d / "ok.grid.exr");
  img.set("aobake:resolution", glm::ivec3(3, 2, 2));
  writeExr(d / "badres.grid.exr", img);
  EXPECT_THROW(readGridFile(d / "badres.grid.exr"), InputError);
  ExrImage noAttr;
  noAttr.width = noAttr.height = 2;
  noAttr.channels = {"A"};
  noAttr.planes = {std::vector<float>(4, 0)};
  writeExr(d / "plain.exr", noAttr);
  try {
    readGridFile(d / "plain.exr");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("aobake:resolution missing"), std::string::npos);
  }
  writeText(d / "garbage.grid.exr", "not an exr");
  EXPECT_THROW(readGridFile(d / "garbage.grid.exr"), InputError);
}

TEST(GridBake, BitIdenticalForOneAndTwoThreads) {
  BlockMesh m;
  addBox(m, {-1, 0, -1}, {1, 2, 1}, false);
  addQuad(m, {-3, 0, -3}, {0, 0, 6}, {6, 0, 0});
  BlockScene scene(m, false);
  GridBakeOptions o;
  o.points = 14;
  o.samples = 96;
  o.distance = 1.5f;
  AoGrid a, b;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    a = bakeGrid(scene, o).grid;
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    b = bakeGrid(scene, o).grid;
  }
  EXPECT_EQ(0, std::memcmp(a.A.data(), b.A.data(), a.A.size() * 4));
  EXPECT_EQ(0, std::memcmp(a.d.data(), b.d.data(), a.d.size() * 12));
}

TEST(AoGridSample, TrilinearIsExactForALinearField) {
  AoGrid g;
  g.res = {3, 4, 5};
  g.bounds.lo = glm::vec3(-1, 0, 2), g.bounds.hi = glm::vec3(1, 3, 6);
  g.A.resize(g.points());
  g.d.assign(g.points(), glm::vec3(0, 0, 1));
  auto field = [](glm::dvec3 p) { return 0.1 + 0.05 * p.x + 0.02 * p.y + 0.03 * (p.z - 2); };
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i) g.A[g.index(i, j, k)] = float(field(g.position(i, j, k)));
  for (glm::dvec3 p : {glm::dvec3(0.3, 1.7, 4.2), glm::dvec3(-1, 0, 2), glm::dvec3(1, 3, 6), glm::dvec3(0.99, 0.01, 5.5)}) {
    float A;
    glm::vec3 d;
    ASSERT_TRUE(g.sample(p, A, d));
    EXPECT_NEAR(A, field(p), 1e-6);
    EXPECT_NEAR(d.z, 1.0f, 1e-6);
  }
  float A;
  glm::vec3 d;
  EXPECT_FALSE(g.sample(glm::dvec3(1.01, 1, 3), A, d));
  EXPECT_EQ(A, 0.0f);
}

// README "Grids": a filled interior point carries no direction (d = 0) and drops out of the lookup's
// normalized sum of directions, while its A still counts: next to a thin wall the direction comes from the
// open side alone, whatever the interior points' weights. Both lookups (plain and plane) obey it.
TEST(AoGridSample, ZeroDirectionDropsOutOfTheLookup) {
  AoGrid g;
  g.res = {2, 2, 2};
  g.bounds.lo = glm::vec3(0), g.bounds.hi = glm::vec3(1);
  g.hasDirection = true;
  g.A.assign(8, 0.0f);
  g.d.assign(8, glm::vec3(0.0f));
  const glm::vec3 open = glm::normalize(glm::vec3(-1, 0.2f, 0));
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {
      g.A[g.index(0, j, k)] = 0.8f;  // interior (filled): A, no direction
      g.A[g.index(1, j, k)] = 0.3f;  // open, occluded towards -x
      g.d[g.index(1, j, k)] = open;
    }
  for (double x : {0.1, 0.5, 0.9}) {
    const glm::dvec3 p(x, 0.4, 0.6);
    float A;
    glm::vec3 d;
    ASSERT_TRUE(g.sample(p, A, d));
    EXPECT_NEAR(A, 0.8 * (1 - x) + 0.3 * x, 1e-6);
    EXPECT_NEAR(glm::length(d - open), 0.0f, 1e-6) << "x = " << x;  // the open side's direction, not shortened
    GridSample plane, plain;
    // The receiver faces +y: every corner lies in front of or on its plane except the lower layer.
    const PlaneLookup how = g.samplePlane(glm::dvec3(x, 0.0, 0.6), glm::dvec3(0, 1, 0), 0.0, plane, plain);
    EXPECT_NEAR(glm::length(plain.d - open), 0.0f, 1e-6);
    if (how == PlaneLookup::Plane) {
      EXPECT_NEAR(glm::length(plane.d - open), 0.0f, 1e-6);
    }
  }
  // With every corner interior there is no direction at all: d stays zero rather than some default.
  for (auto& v : g.d) v = glm::vec3(0.0f);
  float A;
  glm::vec3 d(7.0f);
  ASSERT_TRUE(g.sample(glm::dvec3(0.5), A, d));
  EXPECT_EQ(d, glm::vec3(0.0f));
}

TEST(AoGridSample, OnePointThickAxis) {
  AoGrid g;
  g.res = {2, 1, 2};
  g.bounds.lo = glm::vec3(0, 1, 0), g.bounds.hi = glm::vec3(1, 1, 1);
  g.A = {0.0f, 1.0f, 0.0f, 1.0f};
  g.hasDirection = false;
  float A;
  glm::vec3 d;
  ASSERT_TRUE(g.sample(glm::dvec3(0.25, 1, 0.5), A, d));
  EXPECT_FLOAT_EQ(A, 0.25f);
  EXPECT_FALSE(g.sample(glm::dvec3(0.25, 1.1, 0.5), A, d));
}

// A slab whose top (y = 0) and bottom (y = -0.2) faces lie on grid planes: the points on those faces are
// traced from just in front of the face, so each holds the open side's occlusion: the slab fills the half
// of the sphere behind the face (A = 1/2 within the 0.5 m to the slab's edge, far inside D = 1), d is the
// face's inward normal, and the point is not interior. Traced on the face itself, a point's value is
// neither side's (rays start on the surface).
TEST(GridBake, PointsOnAFaceHoldTheOpenSide) {
  BlockMesh m;
  addBox(m, {-2, -0.2f, -2}, {2, 0, 2}, false);
  GridBakeResult r = bakeMeshGrid(m, 32, 1024, 1.0f);
  const AoGrid& g = r.grid;
  const int top = gridPlaneY(g, 0.0), bottom = gridPlaneY(g, -0.2);
  ASSERT_GE(top, 0) << "the top face is not on a grid plane";
  ASSERT_GE(bottom, 0) << "the bottom face is not on a grid plane";
  size_t checked = 0, flagged = 0;
  double worst = 0;
  for (int j : {top, bottom})
    for (int k = 0; k < g.res.z; ++k)
      for (int i = 0; i < g.res.x; ++i) {
        const glm::dvec3 p = g.position(i, j, k);
        const size_t idx = g.index(i, j, k);
        flagged += r.onSurface[idx];
        if (std::fabs(p.x) > 1.5 || std::fabs(p.z) > 1.5) continue;
        EXPECT_EQ(r.interior[idx], 0) << p.x << "," << p.y << "," << p.z;
        // Sobol points over the sphere: measured within 0.0020 of 1/2 at 1024 rays (the binomial standard
        // error would be 0.0156; a point traced on the face itself is 0.455 off).
        EXPECT_NEAR(r.rawA[idx], 0.5, 0.005) << p.x << "," << p.y << "," << p.z;
        const glm::dvec3 inward(0, j == top ? -1 : 1, 0);
        EXPECT_GT(glm::dot(glm::dvec3(r.rawD[idx]), inward), 0.999) << p.x << "," << p.y << "," << p.z;
        worst = std::max(worst, std::fabs(r.rawA[idx] - 0.5));
        ++checked;
      }
  EXPECT_GT(checked, 2 * 15 * 15u);
  // Retraced: the points on the two faces that were found interior (rounding puts some just outside,
  // whose value is the open side's already), and no others (the side faces x, z = +-2 are not on grid
  // planes).
  size_t onFaces = 0;
  for (int j : {top, bottom})
    for (int k = 0; k < g.res.z; ++k)
      for (int i = 0; i < g.res.x; ++i) {
        const glm::dvec3 p = g.position(i, j, k);
        onFaces += std::fabs(p.x) <= 2 && std::fabs(p.z) <= 2;
      }
  EXPECT_GT(flagged, 0u);  // measured: 400 of the 800 (one face's points lay inside by rounding)
  EXPECT_LE(flagged, onFaces);
  EXPECT_EQ(r.surfacePoints, flagged);  // none off the two faces
  std::printf("slab grid: %zu points on its faces, %zu retraced, worst |A - 1/2| %.4f\n", onFaces, r.surfacePoints, worst);
}

// A sheet (a quad, open on both sides) on a grid plane: its points have no one open side. Each takes the
// mean A of the two sides (from either side the quad fills the half of the sphere behind it within D: A = 1/2 at
// least 0.5 m from its edge) and no direction, and is not interior (not filled).
TEST(GridBake, PointsOnASheetTakeBothSides) {
  BlockMesh m;
  addQuad(m, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, {0, 0, 1, 1});
  GridBakeResult r = bakeMeshGrid(m, 32, 1024, 1.0f);
  const AoGrid& g = r.grid;
  const int plane = gridPlaneY(g, 0.0);
  ASSERT_GE(plane, 0) << "the quad is not on a grid plane";
  EXPECT_EQ(r.surfacePoints, 0u);
  size_t checked = 0;
  double worst = 0;
  for (int k = 0; k < g.res.z; ++k)
    for (int i = 0; i < g.res.x; ++i) {
      const glm::dvec3 p = g.position(i, plane, k);
      const size_t idx = g.index(i, plane, k);
      if (std::fabs(p.x) > 1.5 || std::fabs(p.z) > 1.5) continue;
      EXPECT_EQ(r.onSurface[idx], 2) << p.x << "," << p.z;
      EXPECT_EQ(r.interior[idx], 0) << p.x << "," << p.z;
      EXPECT_NEAR(g.A[idx], 0.5, 0.005) << p.x << "," << p.z;  // as the slab's faces above
      EXPECT_EQ(g.d[idx], glm::vec3(0.0f)) << p.x << "," << p.z;
      worst = std::max(worst, std::fabs(double(g.A[idx]) - 0.5));
      ++checked;
    }
  EXPECT_GT(checked, 15 * 15u);
  std::printf("sheet grid: %zu points on the quad, worst |A - 1/2| %.4f\n", r.sheetPoints, worst);
  EXPECT_GE(r.sheetPoints, checked);
}
