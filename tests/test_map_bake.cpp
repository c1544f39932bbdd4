// Map bake against analytic cases (DESIGN.md 3.2): a plane is unoccluded, a floor at the foot of a long
// wall has V = (1 + x/sqrt(x^2+h^2))/2, a closed box is fully occluded; adaptive sampling meets its
// target; supersampling and thread count do not change what they should not.
#include <gtest/gtest.h>

#include <cstring>

#include <tbb/global_control.h>

#include "bake/trace/ao_bake.h"
#include "bake/trace/ray_scene.h"
#include "bake/trace/texel_raster.h"
#include "mesh_builders.h"

using namespace aobake;
using namespace aobake::test;

namespace {

struct Baked {
  TexelMap texels;
  AoBakeResult ao;
};

Baked bake(const BlockMesh& m, int res, int samples, float distance, double targetError = 0, int ss = 1,
           uint64_t seed = 0) {
  Baked b;
  TexelRasterOptions ro;
  ro.width = ro.height = res;
  ro.supersample = ss;
  b.texels = rasterizeTexels(m, ro);
  BlockScene scene(m, false);
  AoBakeOptions o;
  o.samples = samples;
  o.targetError = targetError;
  o.distance = distance;
  o.seed = seed;
  b.ao = bakeAo(scene, b.texels, o);
  return b;
}

void expectAllOne(const Baked& b) {
  size_t covered = 0;
  for (size_t i = 0; i < b.texels.texels(); ++i) {
    if (!b.texels.covered[i]) continue;
    ++covered;
    ASSERT_EQ(b.ao.visibility[i], 1.0f) << "texel " << i % b.texels.width << "," << i / b.texels.width;
  }
  EXPECT_GT(covered, 0u);
}

}  // namespace

TEST(MapBake, FlatQuadIsUnoccluded) {
  BlockMesh m;
  addQuad(m, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0});  // faces +y
  expectAllOne(bake(m, 64, 256, INFINITY));
}

TEST(MapBake, FlatQuadOfManyCoplanarTrianglesIsUnoccluded) {
  BlockMesh m;
  addQuad(m, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0}, {}, 37, 23);  // 1702 coplanar triangles, edges off the texel grid
  expectAllOne(bake(m, 128, 128, INFINITY));
}

TEST(MapBake, FlatQuadIsUnoccludedAtTinyAndHugeScales) {
  for (float scale : {1e-4f, 1e4f}) {
    for (glm::vec3 offset : {glm::vec3(0), glm::vec3(3, 5, -7)}) {
      BlockMesh m;
      addQuad(m, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0}, {}, 16, 16);
      transformMesh(m, scale, offset * scale);
      SCOPED_TRACE("scale " + std::to_string(scale));
      expectAllOne(bake(m, 64, 64, 1.0f * scale));
    }
  }
}

// Floor (y = 0, facing +y) in front of a wall (x = 0, facing +x) of height h and length 100 h, D = inf.
// For a floor point at distance x from an infinite wall, the wall covers the directions above the line
// from the point to the wall's top edge: AO = (1 - x/sqrt(x^2+h^2))/2, so V = (1 + x/sqrt(x^2+h^2))/2.
TEST(MapBake, FloorAtTheFootOfALongWall) {
  const float h = 1.0f, L = 100.0f * h, X = 4.0f;
  BlockMesh m;
  addQuad(m, {0, 0, -0.25f}, {0, 0, 0.5f}, {X, 0, 0}, {0, 0, 1, 0.5f});          // floor strip, faces +y
  addQuad(m, {0, 0, -L / 2}, {0, h, 0}, {0, 0, L}, {0, 0.5f, 1, 1});             // wall, faces +x
  const int samples = 4096;
  Baked b = bake(m, 64, samples, INFINITY);
  int checked = 0;
  double worstSigmas = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      size_t i = size_t(y) * 64 + x;
      if (!b.texels.covered[i] || b.texels.normal[i].y < 0.9f) continue;
      glm::vec3 p = b.texels.position[i];
      if (p.x < 0.1f || p.x > 3.9f || std::fabs(p.z) > 0.2f) continue;
      double exact = 0.5 * (1.0 + p.x / std::sqrt(p.x * p.x + h * h));
      double se = std::sqrt(exact * (1 - exact) / samples);
      double dev = std::fabs(b.ao.visibility[i] - exact);
      worstSigmas = std::max(worstSigmas, dev / se);
      EXPECT_LE(dev, 4 * se) << "x = " << p.x << " V = " << b.ao.visibility[i] << " exact " << exact;
      ++checked;
    }
  EXPECT_GE(checked, 8 * 4);  // >= 8 distances (several texel rows each)
  std::printf("wall: %d texels, worst deviation %.2f standard errors\n", checked, worstSigmas);
}

TEST(MapBake, FloorOfAClosedBoxIsFullyOccluded) {
  BlockMesh m;
  addBox(m, {-1, 0, -1}, {1, 2, 1}, /*inward=*/true);
  Baked b = bake(m, 96, 256, 4.0f);  // D >= the diagonal (3.46)
  size_t checked = 0;
  for (size_t i = 0; i < b.texels.texels(); ++i) {
    if (!b.texels.covered[i]) continue;
    ASSERT_EQ(b.ao.visibility[i], 0.0f) << "texel " << i << " at " << b.texels.position[i].x << ","
                                        << b.texels.position[i].y << "," << b.texels.position[i].z;
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_EQ(b.ao.insideTexels, 0u);  // inward faces: the rays hit front faces
  // No back face among a texel's first 4 probe rays: its other rays are occlusion rays.
  EXPECT_EQ(b.ao.probeRays, 4 * checked);
}

TEST(MapBake, PlaneInsideAClosedOutwardBoxIsFlaggedInside) {
  // A plane inside a box whose faces look outward sees only the box's back faces.
  BlockMesh m;
  addBox(m, {-2, -2, -2}, {2, 2, 2}, /*inward=*/false);
  addQuad(m, {-0.5f, 0, -0.5f}, {0, 0, 1}, {1, 0, 0}, {0.9f, 0.9f, 0.99f, 0.99f});
  Baked b = bake(m, 64, 64, INFINITY);
  // Every ray of the plane's texels hits a back face of the box: all of them are inside, and none of the
  // box's own texels (they look out into empty space).
  size_t plane = 0, planeInside = 0, boxInside = 0, covered = 0;
  for (size_t i = 0; i < b.texels.texels(); ++i) {
    if (!b.texels.covered[i]) continue;
    ++covered;
    const bool onPlane = std::fabs(b.texels.position[i].y) < 1e-4f && std::fabs(b.texels.position[i].x) < 0.6f;
    plane += onPlane;
    (onPlane ? planeInside : boxInside) += b.ao.inside[i];
  }
  std::printf("plane texels %zu, inside %zu; box texels inside %zu\n", plane, planeInside, boxInside);
  EXPECT_GT(plane, 10u);
  EXPECT_EQ(planeInside, plane);
  EXPECT_EQ(boxInside, 0u);
  EXPECT_EQ(b.ao.insideTexels, plane);
  // The plane's first 4 probe rays hit back faces, so all 16 of its probes find their closest hit; the
  // box's rays hit nothing, so only its first 4 do.
  EXPECT_EQ(b.ao.probeRays, 16 * plane + 4 * (covered - plane));
}

// RMS of the estimate and of the error against a 16384-sample bake with another seed (whose own error,
// about 3e-4, is left in the measured figure).
struct EstimateCheck {
  double estimated = 0, measured = 0;
  Baked bake;
};

// A floor (4 x 4 m) at the foot of a 1 m wall, D = 2, at 64 x 64.
const BlockMesh& footOfWall() {
  static const BlockMesh m = [] {
    BlockMesh w;
    addQuad(w, {0, 0, -2}, {0, 0, 4}, {4, 0, 0}, {0, 0, 1, 0.5f});
    addQuad(w, {0, 0, -2}, {0, 1, 0}, {0, 0, 4}, {0, 0.5f, 1, 1});
    return w;
  }();
  return m;
}

EstimateCheck checkEstimate(int samples, double target) {
  const BlockMesh& m = footOfWall();
  const int res = 64;
  static const Baked ref = bake(m, res, 16384, 2.0f, 0, 1, /*seed=*/99);  // once for the tests below
  EstimateCheck c;
  c.bake = bake(m, res, samples, 2.0f, target);
  const Baked& b = c.bake;
  double e2 = 0, s2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < b.texels.texels(); ++i) {
    if (!b.texels.covered[i]) continue;
    const double d = b.ao.visibility[i] - ref.ao.visibility[i];
    e2 += d * d, s2 += double(b.ao.stdError[i]) * b.ao.stdError[i], ++n;
  }
  c.measured = std::sqrt(e2 / double(n));
  c.estimated = std::sqrt(s2 / double(n));
  EXPECT_NEAR(c.estimated, b.ao.rmsError, 1e-6);
  return c;
}

// A floor at the foot of a wall: the estimate's RMS follows the measured error (the half-split estimate),
// at fixed counts and with --target-error, within the issue's [0.8, 1.5] (measured here: 0.99 and 1.00 at
// 16 and 256 samples, 0.90 with --target-error 0.01). The binomial bound gave 3 to 13.
TEST(MapBake, EstimatedErrorMatchesTheMeasuredOne) {
  for (int samples : {16, 256}) {
    const EstimateCheck c = checkEstimate(samples, 0);
    std::printf("%d samples: estimated RMS %.5f, measured %.5f, ratio %.2f\n", samples, c.estimated, c.measured,
                c.estimated / c.measured);
    EXPECT_GE(c.estimated / c.measured, 0.8) << samples;
    EXPECT_LE(c.estimated / c.measured, 1.5) << samples;
  }
}

TEST(MapBake, TargetErrorIsMetAndMatchesAHighSampleBake) {
  const double target = 0.01;
  const EstimateCheck c = checkEstimate(0, target);
  std::printf("target-error 0.01: estimated RMS %.5f, measured %.5f (ratio %.2f), %llu rays\n", c.estimated, c.measured,
              c.estimated / c.measured, (unsigned long long)c.bake.ao.raysCast);
  EXPECT_LE(c.measured, target);
  EXPECT_GE(c.estimated / c.measured, 0.8);
  EXPECT_LE(c.estimated / c.measured, 1.5);
  // Adaptive sampling spends rays where they matter: the texels far from the wall stop after the first
  // batch, those at its foot double their count at least twice.
  const Baked& b = c.bake;
  uint32_t lo = UINT32_MAX, hi = 0;
  for (size_t i = 0; i < b.texels.texels(); ++i)
    if (b.texels.covered[i]) {
      lo = std::min(lo, b.ao.rays[i]), hi = std::max(hi, b.ao.rays[i]);
    }
  std::printf("rays per texel: %u to %u\n", lo, hi);
  EXPECT_EQ(lo, 64u);
  EXPECT_GE(hi, 4 * lo);
  EXPECT_EQ(b.ao.cappedTexels, 0u);
}

TEST(MapBake, BitIdenticalForOneAndTwoThreads) {
  BlockMesh m;
  addBox(m, {-1, 0, -1}, {1, 2, 1}, false);
  addQuad(m, {-3, 0, -3}, {0, 0, 6}, {6, 0, 0}, {0.0f, 0.0f, 0.01f, 0.01f});
  AoBakeResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = bake(m, 64, 128, 1.5f, 0, 2).ao;
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = bake(m, 64, 128, 1.5f, 0, 2).ao;
  }
  ASSERT_EQ(one.visibility.size(), two.visibility.size());
  EXPECT_EQ(0, std::memcmp(one.visibility.data(), two.visibility.data(), one.visibility.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.stdError.data(), two.stdError.data(), one.stdError.size() * sizeof(float)));
}

// The extremes of the sample count on the long wall (D = inf): with 1 ray a texel is 0 or 1 and the mean
// over the floor's texels is the mean of the exact V within the binomial error of that many rays; with
// 65536 every texel is within 4 binomial standard errors (Sobol does better) and 0.003 of its exact V.
TEST(MapBake, OneSampleAndManySamplesMatchTheWallsFigure) {
  const float h = 1.0f, L = 100.0f * h, X = 4.0f;
  BlockMesh m;
  addQuad(m, {0, 0, -0.25f}, {0, 0, 0.5f}, {X, 0, 0}, {0, 0, 1, 0.5f});
  addQuad(m, {0, 0, -L / 2}, {0, h, 0}, {0, 0, L}, {0, 0.5f, 1, 1});
  for (int samples : {1, 65536}) {
    SCOPED_TRACE(std::to_string(samples) + " samples");
    const int res = samples == 1 ? 128 : 16;
    Baked b = bake(m, res, samples, INFINITY);
    double sumV = 0, sumExact = 0, sumVar = 0;
    size_t n = 0;
    for (size_t i = 0; i < b.texels.texels(); ++i) {
      if (!b.texels.covered[i] || b.texels.normal[i].y < 0.9f) continue;
      const glm::vec3 p = b.texels.position[i];
      if (p.x < 0.05f) continue;
      const double exact = 0.5 * (1.0 + p.x / std::sqrt(p.x * p.x + h * h)), v = b.ao.visibility[i];
      if (samples == 1) {
        EXPECT_TRUE(v == 0.0 || v == 1.0) << v;
      } else {
        EXPECT_LE(std::fabs(v - exact), std::min(0.003, 4 * std::sqrt(exact * (1 - exact) / samples))) << "x = " << p.x;
      }
      sumV += v, sumExact += exact, sumVar += exact * (1 - exact), ++n;
    }
    ASSERT_GT(n, 40u);
    if (samples == 1) {
      const double sigma = std::sqrt(sumVar) / double(n);
      std::printf("1 sample: mean V %.4f over %zu texels, exact %.4f (sigma %.4f)\n", sumV / n, n, sumExact / n, sigma);
      EXPECT_NEAR(sumV / n, sumExact / n, 4 * sigma);
    }
  }
}
