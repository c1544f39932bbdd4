// UV-space rasterization (DESIGN.md 3.1) and the gutter (3.3).
#include <gtest/gtest.h>

#include "bake/trace/gutter.h"
#include "bake/trace/texel_raster.h"
#include "mesh_builders.h"

using namespace aobake;
using namespace aobake::test;

TEST(TexelRaster, QuadCoversItsUvRectangleExactly) {
  BlockMesh m;
  // UV rectangle [0.25, 0.75] x [0.125, 0.5] on a 16 x 16 map: texels 4..11 x 2..7.
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0.25f, 0.125f, 0.75f, 0.5f});
  TexelMap t = rasterizeTexels(m, {16, 16, 1});
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      bool inside = x >= 4 && x <= 11 && y >= 2 && y <= 7;
      EXPECT_EQ(t.covered[y * 16 + x], inside ? 1 : 0) << x << "," << y;
    }
  EXPECT_EQ(t.coveredTexels, 8u * 6u);
  EXPECT_EQ(t.overlapTexels, 0u);
  // Position of texel (4, 2): the texel centre's UV maps linearly onto the quad.
  glm::vec3 p = t.position[2 * 16 + 4];
  EXPECT_NEAR(p.z, (4.5f / 16 - 0.25f) / 0.5f, 1e-5);
  EXPECT_NEAR(p.x, (2.5f / 16 - 0.125f) / 0.375f, 1e-5);
  EXPECT_NEAR(t.normal[2 * 16 + 4].y, 1.0f, 1e-6);
}

TEST(TexelRaster, ConservativeCoverageTakesTheNearestSurfacePoint) {
  BlockMesh m;
  // Edges off the texel grid: texels the quad only partly covers are covered, with points on the quad.
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0.3f, 0.3f, 0.7f, 0.7f});
  TexelMap t = rasterizeTexels(m, {10, 10, 1});
  // u in [0.3, 0.7] touches texels 3..6 (texel 6 is [0.6,0.7]); centre of texel 3 (0.35) is inside.
  // Make the edge texels' centres outside: with a 0.3 edge and W = 10 texel 2 is [0.2, 0.3]: not touched
  // (only its boundary), texel 3 is inside.
  EXPECT_EQ(t.coveredTexels, 16u);
  TexelMap t2 = rasterizeTexels(m, {8, 8, 1});  // edges at 2.4 and 5.6 texels
  EXPECT_EQ(t2.coveredTexels, 16u);             // texels 2..5
  // Texel 2's centre (u = 2.5/8 = 0.3125) is inside; the row/column beyond is none. Check a corner texel
  // whose centre is inside; and one at 5 (centre 5.5/8 = 0.6875 inside). All points lie on the quad.
  for (size_t i = 0; i < t2.texels(); ++i) {
    if (!t2.covered[i]) continue;
    EXPECT_GE(t2.position[i].x, 0.0f);
    EXPECT_LE(t2.position[i].x, 1.0f);
    EXPECT_GE(t2.position[i].z, 0.0f);
    EXPECT_LE(t2.position[i].z, 1.0f);
  }
  TexelMap t3 = rasterizeTexels(m, {20, 20, 1});  // edges at 6 and 14: exactly on texel boundaries
  EXPECT_EQ(t3.coveredTexels, 64u);
  BlockMesh thin;
  addQuad(thin, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0.41f, 0.41f, 0.44f, 0.44f});  // inside one texel, centre outside
  TexelMap t4 = rasterizeTexels(thin, {10, 10, 1});
  ASSERT_EQ(t4.coveredTexels, 1u);
  size_t i = 4 * 10 + 4;
  ASSERT_EQ(t4.covered[i], 1);
  // The centre (0.45, 0.45) is outside; the nearest point of the quad is its corner (1, 1) in quad space.
  EXPECT_NEAR(t4.position[i].z, 1.0f, 1e-3);
  EXPECT_NEAR(t4.position[i].x, 1.0f, 1e-3);
}

TEST(TexelRaster, OverlappingIslandsAreCounted) {
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0.0f, 0.0f, 0.5f, 0.5f});
  addQuad(m, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {0.25f, 0.25f, 0.75f, 0.75f});  // overlaps a 0.25 x 0.25 square
  TexelMap t = rasterizeTexels(m, {16, 16, 1});
  EXPECT_EQ(t.overlapTexels, 16u);  // 4 x 4 texels
  // The lower-numbered triangle wins: texel (5,5) bakes from the first quad (y = 0).
  EXPECT_NEAR(t.position[5 * 16 + 5].y, 0.0f, 1e-6);
  // Adjacent triangles of one quad share an edge through texel centres: not an overlap.
  BlockMesh q;
  addQuad(q, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 1, 1}, 4, 4);
  EXPECT_EQ(rasterizeTexels(q, {16, 16, 1}).overlapTexels, 0u);
}

TEST(TexelRaster, UvsOutsideTheUnitSquareAndZeroAreaAreCounted) {
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {-0.5f, 0.0f, 0.5f, 1.0f});
  addQuad(m, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {0.7f, 0.7f, 0.7f, 0.9f});  // zero width in u
  TexelMap t = rasterizeTexels(m, {8, 8, 1});
  EXPECT_EQ(t.outsideUvTriangles, 2u);
  EXPECT_EQ(t.zeroAreaUvTriangles, 2u);
  EXPECT_EQ(t.coveredTexels, 4u * 8u);
  EXPECT_FLOAT_EQ(t.uvMin.x, -0.5f);
}

TEST(TexelRaster, SupersamplingAveragesCoveredSubsamples) {
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 1, 1});
  TexelMap t1 = rasterizeTexels(m, {8, 8, 1});
  TexelMap t4 = rasterizeTexels(m, {8, 8, 4});
  EXPECT_EQ(t4.samples.size(), 64u * 16u);
  for (size_t i = 0; i < 64; ++i) {
    // The mean of a texel's 4x4 sub-sample points is its centre.
    EXPECT_NEAR(t4.position[i].x, t1.position[i].x, 1e-5);
    EXPECT_NEAR(t4.position[i].z, t1.position[i].z, 1e-5);
    EXPECT_EQ(t4.sampleBegin[i + 1] - t4.sampleBegin[i], 16u);
  }
}

TEST(TexelRaster, OneByOneMap) {
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0.1f, 0.1f, 0.9f, 0.9f});
  TexelMap t = rasterizeTexels(m, {1, 1, 1});
  EXPECT_EQ(t.coveredTexels, 1u);
  EXPECT_NEAR(t.position[0].x, 0.5f, 1e-5);
}

// Brute-force reference: the nearest covered texel by squared distance, and the Chebyshev test.
TEST(Gutter, FillsFromTheNearestCoveredTexelOutToG) {
  const int W = 48, H = 40, G = 4;
  std::vector<uint8_t> cov(W * H, 0);
  // Two charts: a rectangle and a diagonal strip, plus a single texel.
  for (int y = 5; y < 12; ++y)
    for (int x = 6; x < 20; ++x) cov[y * W + x] = 1;
  for (int k = 0; k < 15; ++k) cov[(20 + k) * W + (25 + k)] = 1;
  cov[30 * W + 5] = 1;
  std::vector<int32_t> src = gutterSources(cov, W, H, G);
  std::vector<float> value(W * H, -1.0f);
  for (int i = 0; i < W * H; ++i)
    if (cov[i]) value[i] = float(i);
  applyGutter(value, src);
  int filled = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int i = y * W + x;
      if (cov[i]) {
        EXPECT_EQ(src[i], i);
        continue;
      }
      int best = INT32_MAX, cheb = INT32_MAX;
      for (int j = 0; j < W * H; ++j) {
        if (!cov[j]) continue;
        int dx = j % W - x, dy = j / W - y;
        best = std::min(best, dx * dx + dy * dy);
        cheb = std::min(cheb, std::max(std::abs(dx), std::abs(dy)));
      }
      if (cheb <= G) {
        ASSERT_GE(src[i], 0) << x << "," << y;
        int j = src[i];
        int dx = j % W - x, dy = j / W - y;
        EXPECT_EQ(dx * dx + dy * dy, best) << "texel " << x << "," << y << " is not filled from a nearest covered texel";
        EXPECT_EQ(value[i], float(j));
        ++filled;
      } else {
        EXPECT_EQ(src[i], -1) << x << "," << y;
        EXPECT_EQ(value[i], -1.0f);  // keeps the background
      }
    }
  EXPECT_GT(filled, 100);
}

TEST(Gutter, DefaultCoversTheMipsOfTheResolution) {
  EXPECT_EQ(defaultGutter(1024), 8);
  EXPECT_EQ(defaultGutter(512), 4);
  EXPECT_EQ(defaultGutter(64), 2);
}
