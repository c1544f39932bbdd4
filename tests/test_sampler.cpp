// The bakes' sampler (bake/trace/sampler.h) against its definition: the polynomial sin/cos against
// libm in double over every float the sampler makes, the vectorized direction batches against one at a time, Sobol's second dimension from its
// direction numbers, the scrambled points as the nested uniform scrambles of Burley 2020 with every bit
// reversal written out, and the net property that the error estimate's half-split relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>
#include <utility>

#include "bake/trace/ao_bake.h"
#include "bake/trace/direction_batch.h"
#include "bake/trace/grid_bake.h"
#include "bake/trace/sampler.h"

using namespace aobake;

namespace {

// Sobol's (x + 1) dimension by its definition: the XOR of the direction numbers of the index's set bits.
uint32_t sobol1ByDirectionNumbers(uint32_t i) {
  uint32_t r = 0;
  for (uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
    if (i & 1u) r ^= v;
  return r;
}

// Burley's listing with the index XORed instead of shuffled: shift the index, then scramble each
// dimension, every scramble between reversals.
glm::vec2 sobol2DByDefinition(uint32_t i, uint32_t seed) {
  const uint32_t idx = i ^ uint32_t(mix64(seed));
  const uint32_t x = nestedUniformScramble(reverseBits(idx), uint32_t(mix64((uint64_t(1) << 32) | seed)));
  const uint32_t y = nestedUniformScramble(sobol1ByDirectionNumbers(idx), uint32_t(mix64((uint64_t(2) << 32) | seed)));
  return glm::vec2(float(x >> 8) * 0x1p-24f, float(y >> 8) * 0x1p-24f);
}

}  // namespace

TEST(Sampler, SecondDimensionMatchesItsDirectionNumbers) {
  for (uint32_t i = 0; i < 70000; ++i) ASSERT_EQ(reverseBits(supersetParity(i)), sobol1ByDirectionNumbers(i)) << i;
  uint64_t z = 1;
  for (int k = 0; k < 200000; ++k) {
    z = mix64(z);
    const uint32_t i = uint32_t(z);
    ASSERT_EQ(reverseBits(supersetParity(i)), sobol1ByDirectionNumbers(i)) << i;
  }
  EXPECT_EQ(reverseBits(supersetParity(0xFFFFFFFFu)), sobol1ByDirectionNumbers(0xFFFFFFFFu));
}

TEST(Sampler, ScrambledPointsMatchTheirDefinition) {
  for (uint32_t seed : {0u, 1u, 0xDEADBEEFu, 0x80000000u, 0xFFFFFFFFu})
    for (uint32_t i = 0; i < 5000; ++i) {
      const glm::vec2 a = sobol2D(i, seed), b = sobol2DByDefinition(i, seed);
      ASSERT_EQ(a.x, b.x) << seed << " " << i;
      ASSERT_EQ(a.y, b.y) << seed << " " << i;
    }
}

// Over the texels' seeds, each point of a sequence is uniform in the square (the scramble is a random
// permutation in distribution): a chi-square test on 16 x 16 cells, 255 degrees of freedom (mean 255,
// standard deviation 22.6; the bound is 9 of those above). Point 0 with the three seeds derived by
// Burley's hash_combine instead of independent hashes gives 1.3e7.
TEST(Sampler, EveryPointIsUniformOverTheSeeds) {
  for (uint32_t i : {0u, 1u, 2u, 3u, 100u, 65535u}) {
    std::vector<double> cells(256, 0.0);
    const int n = 1 << 18;
    for (int t = 0; t < n; ++t) {
      const glm::vec2 p = sobol2D(i, aoTexelSeed(size_t(t), 0));
      cells[size_t(p.x * 16.0f) * 16 + size_t(p.y * 16.0f)] += 1;
    }
    double chi2 = 0;
    for (double c : cells) chi2 += (c - n / 256.0) * (c - n / 256.0) / (n / 256.0);
    EXPECT_LT(chi2, 255 + 9 * 22.6) << "point " << i;
  }
}

// The cosine map (sampler.h): a uniform point of the square lands on a uniform point of the unit disk
// lifted to the hemisphere, so independent points (one per texel seed) fill 8 sectors x 4 equal-area
// rings alike (chi-square, 31 degrees of freedom: mean 31, standard deviation 7.9, the bound 9 of those
// above) and z has the cosine-weighted mean 2/3 and variance 1/18 (4 standard errors); and the map is
// continuous, so square strata stay compact on the disk: neighbours 1/256 apart in the square (2/256 on
// its [-1, 1] form) land within sqrt(1 + (pi/4)^2) * 2/256 = 0.00995 of each other (a step along the
// major axis moves the radius by it and the angle by pi/4 of it), plus float roundings; a sine and
// cosine swapped in one octant breaks this at the octant's edge by up to pi/4.
TEST(Sampler, CosineMapIsUniformOnTheDiskAndContinuous) {
  const int n = 1 << 16;
  std::vector<double> cells(32, 0.0);
  double sumZ = 0;
  for (int t = 0; t < n; ++t) {
    const glm::vec3 d = cosineHemisphere(sobol2D(5, aoTexelSeed(size_t(t), 3)));
    const double r2 = double(d.x) * d.x + double(d.y) * d.y, phi = std::atan2(double(d.y), double(d.x)) + M_PI;
    const int ring = std::min(3, int(r2 * 4.0)), sector = std::min(7, int(phi / (2.0 * M_PI) * 8.0));
    cells[size_t(ring * 8 + sector)] += 1;
    sumZ += d.z;
  }
  double chi2 = 0;
  for (double c : cells) chi2 += (c - n / 32.0) * (c - n / 32.0) / (n / 32.0);
  EXPECT_LT(chi2, 31 + 9 * 7.9);
  EXPECT_NEAR(sumZ / n, 2.0 / 3.0, 4 * std::sqrt(1.0 / 18.0 / n));
  double worst = 0;
  for (int i = 0; i < 256; ++i)
    for (int j = 0; j < 256; ++j) {
      const glm::vec3 p = cosineHemisphere({i / 256.0f, j / 256.0f});
      for (const glm::vec2 q : {glm::vec2((i + 1) / 256.0f, j / 256.0f), glm::vec2(i / 256.0f, (j + 1) / 256.0f)}) {
        if (q.x >= 1.0f || q.y >= 1.0f) continue;
        const glm::vec3 e = cosineHemisphere(q);
        worst = std::max(worst, double(glm::length(glm::vec2(e) - glm::vec2(p))));
      }
    }
  std::printf("largest disk step between square neighbours %.4f\n", worst);
  EXPECT_LT(worst, 0.00995 + 1e-5);
}

// Map-bake directions are not renormalized (ao_bake.h): over shading normals up to 80 degrees from the
// geometric one, reflected directions included, their length stays within a few float roundings of 1.
TEST(Sampler, AoDirectionsAreUnitWithoutRenormalizing) {
  uint64_t z = 11;
  auto uniform = [&z] { return float(uint32_t((z = mix64(z)) >> 40)) * 0x1p-24f; };
  double worst = 0;
  for (int k = 0; k < 400; ++k) {
    TexelSample s;
    const float a = uniform() * 6.2831853f, b = uniform() * 1.4f, c = uniform() * 6.2831853f, e = std::acos(1.0f - 2.0f * uniform());
    s.ng = glm::vec3(std::sin(e) * std::cos(c), std::cos(e), std::sin(e) * std::sin(c));
    glm::vec3 t, u;
    orthonormalBasis(s.ng, t, u);
    s.n = glm::normalize(s.ng * std::cos(b) + (t * std::cos(a) + u * std::sin(a)) * std::sin(b));
    const AoRayFrame f = aoRayFrame(s);
    for (uint32_t i = 0; i < 256; ++i) {
      const glm::vec3 d = aoRayDirection(f, i, uint32_t(k));
      worst = std::max(worst, std::fabs(std::sqrt(double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z) - 1.0));
      ASSERT_GE(glm::dot(d, s.ng), 0.0f);
    }
  }
  std::printf("largest |length - 1| %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// The first 2^m points of any scrambled sequence are a (0, m, 2)-net: every elementary interval of area
// 2^-m (2^a by 2^(m-a) cells) holds exactly one point; so do the second 2^m (the half-split's halves).
TEST(Sampler, PrefixesAreNets) {
  for (uint32_t seed : {3u, 77u, 0x12345678u})
    for (uint32_t m : {4u, 7u, 10u})
      for (uint32_t start : {0u, 1u << m}) {
        const uint32_t n = 1u << m;
        for (uint32_t a = 0; a <= m; ++a) {
          std::set<std::pair<uint32_t, uint32_t>> cells;
          for (uint32_t i = start; i < start + n; ++i) {
            const glm::vec2 p = sobol2D(i, seed);
            cells.insert({uint32_t(p.x * float(1u << a)), uint32_t(p.y * float(1u << (m - a)))});
          }
          ASSERT_EQ(cells.size(), n) << "seed " << seed << " m " << m << " a " << a << " start " << start;
        }
      }
}

TEST(Sampler, PointsStayInsideTheUnitSquare) {
  for (uint32_t seed : {0u, 0xFFFFFFFFu})
    for (uint32_t i = 0; i < 100000; ++i) {
      const glm::vec2 p = sobol2D(i, seed);
      ASSERT_GE(p.x, 0.0f);
      ASSERT_LT(p.x, 1.0f);
      ASSERT_GE(p.y, 0.0f);
      ASSERT_LT(p.y, 1.0f);
    }
}

// Every argument the sampler produces (multiples of 2^-24 in [0, 1)): within 1.5e-7 of sin and cos in
// double, and on the unit circle.
TEST(Sampler, SinCosOfEveryArgument) {
  double worst = 0, worstNorm = 0;
  for (uint32_t k = 0; k < (1u << 24); ++k) {
    const float v = float(int32_t(k)) * 0x1p-24f;
    float s, c;
    sinCos2Pi(v, s, c);
    const double a = 2.0 * M_PI * double(v);
    worst = std::max({worst, std::fabs(double(s) - std::sin(a)), std::fabs(double(c) - std::cos(a))});
    worstNorm = std::max(worstNorm, std::fabs(double(s) * s + double(c) * c - 1.0));
  }
  std::printf("sinCos2Pi: worst error %.3g, worst |s^2 + c^2 - 1| %.3g\n", worst, worstNorm);
  EXPECT_LT(worst, 1.5e-7);
  EXPECT_LT(worstNorm, 3e-7);
}

// Every version of the batches that runs here: the CPU's choice, the baseline (the fallback for CPUs
// without AVX2, which this machine would never pick), and AVX2 and AVX-512 where the CPU has them.
const std::vector<DirectionKernel> kKernels = [] {
  std::vector<DirectionKernel> k;
  for (DirectionKernel c : {DirectionKernel::Auto, DirectionKernel::Baseline, DirectionKernel::Avx2, DirectionKernel::Avx512})
    if (directionKernelRuns(c)) k.push_back(c);
  return k;
}();

// The bake's vectorized batches, in every version that runs here, give aoRayDirection's bits, for
// frames whose shading normal leans past the geometric one (reflected directions), runs that start
// anywhere and lengths that leave a partial vector.
TEST(Sampler, DirectionBatchesMatchOneAtATime) {
  const glm::vec3 normals[] = {{0, 0, 1}, {0, 0, -1}, {0, 1, 0}, {0.6f, -0.8f, 0}, {0.3f, 0.9f, -0.3f}};
  const glm::vec3 tilts[] = {{0, 0, 0}, {0.5f, 0, 0}, {0, -0.9f, 0.2f}};
  size_t reflected = 0, checked = 0;
  for (const glm::vec3& n : normals)
    for (const glm::vec3& tilt : tilts) {
      TexelSample s;
      s.n = glm::normalize(n);
      s.ng = glm::normalize(n + tilt);
      const AoRayFrame f = aoRayFrame(s);
      for (uint32_t seed : {1u, 0xC0FFEEu})
        for (uint32_t i0 : {0u, 5u, 16u, 1000u})
          for (uint32_t count : {1u, 7u, 8u, 9u, 300u})
            for (DirectionKernel kernel : kKernels) {
              std::vector<float> x(count), y(count), z(count);
              aoRayDirections(f, i0, count, seed, x.data(), y.data(), z.data(), kernel);
              for (uint32_t k = 0; k < count; ++k) {
                const glm::vec3 d = aoRayDirection(f, i0 + k, seed);
                ASSERT_EQ(x[k], d.x) << k << " kernel " << int(kernel);
                ASSERT_EQ(y[k], d.y) << k << " kernel " << int(kernel);
                ASSERT_EQ(z[k], d.z) << k << " kernel " << int(kernel);
                ASSERT_GT(glm::dot(d, s.ng), 0.0f);
                const glm::vec3 l = cosineHemisphere(sobol2D(i0 + k, seed));
                reflected += glm::dot(f.t * l.x + f.b * l.y + f.n * l.z, s.ng) <= 0.0f;
                ++checked;
              }
            }
    }
  EXPECT_GT(reflected, 100u) << "of " << checked;
}

// The grid's batches likewise (gridRayDirection: the uniform sphere).
TEST(Sampler, GridDirectionBatchesMatchOneAtATime) {
  for (uint32_t seed : {1u, 0xC0FFEEu, 0xFFFFFFFFu})
    for (uint32_t i0 : {0u, 3u, 16u, 4000u})
      for (uint32_t count : {1u, 15u, 16u, 17u, 1024u})
        for (DirectionKernel kernel : kKernels) {
          std::vector<float> x(count), y(count), z(count);
          gridRayDirections(i0, count, seed, x.data(), y.data(), z.data(), kernel);
          for (uint32_t k = 0; k < count; ++k) {
            const glm::vec3 d = gridRayDirection(i0 + k, seed);
            ASSERT_EQ(x[k], d.x) << k << " kernel " << int(kernel);
            ASSERT_EQ(y[k], d.y) << k << " kernel " << int(kernel);
            ASSERT_EQ(z[k], d.z) << k << " kernel " << int(kernel);
            ASSERT_NEAR(glm::length(d), 1.0f, 1e-6f);
          }
        }
}
