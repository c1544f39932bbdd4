// Low-discrepancy sampling for the bakes: Owen-scrambled 2D Sobol points (the hash-based nested uniform
// scramble of Burley 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4)), mapped to the
// cosine-weighted hemisphere (map bake, DESIGN.md 3.2) or the uniform sphere (grids, DESIGN.md 3.4).
// Burley shuffles the index with a nested scramble of it too; here the index is XORed with a random
// number instead. Either puts a sequence's first 2^m points in one random aligned block of 2^m Sobol
// points (a net), and the XOR is a digital shift of both dimensions, which the scramble after it
// absorbs; what it adds is that the hash's seeds never meet index 0 unshifted (the hash maps 0 to a
// value close to a plain function of its seed). It costs one XOR where the shuffle cost a hash and two
// bit reversals: a direction takes 2.75 ns instead of 3.42 (one core, in batches of 188), and the
// heightfield's trace at 192 samples is 0.6 % shorter (median of 9), with the same RMS error (0.010370
// against 0.010379, mean of 8 seeds, standard error 0.000015).
// The three seeds of a sequence are independent hashes (mix64) of its seed; the weak hash_combine of
// Burley's listing is enough behind his shuffle, but with a plain XOR it leaves point 0's coordinates
// correlated (chi-square 1.3e7 on 256 cells for 255 degrees of freedom; 251 with mix64).
//
// Every texel or grid point derives its own seed from a hash of (its index, the user's seed), never
// from the thread that happens to run it, so bakes are bit-identical for any thread count. A point's
// sample i is the i-th point of its own scrambled sequence, so adaptive batches extend the same
// sequence and stay stratified.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace aobake {

inline uint32_t reverseBits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// A 64-bit mix (splitmix64 finalizer): seeds from indices.
inline uint64_t mix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

inline uint32_t seedFor(uint64_t pointIndex, uint64_t userSeed, uint64_t stream) {
  return uint32_t(mix64(mix64(pointIndex ^ (stream << 48)) ^ mix64(userSeed + 0x51ED270Bu)));
}

// Burley's improved Laine-Karras permutation, operating on bit-reversed values.
inline uint32_t laineKarras(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

inline uint32_t nestedUniformScramble(uint32_t x, uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

// The first two Sobol dimensions are van der Corput (reverseBits(i)) and the (x+1) polynomial dimension,
// reverseBits(supersetParity(i)). The latter's generator matrix is Pascal's triangle mod 2 (direction
// numbers v_k = v_(k-1) ^ (v_(k-1) >> 1)), so by Lucas's theorem bit j from the top of the point is the
// parity of the index's bits k whose position is a superset of j's (k & j == j): a superset sum over the
// five bits of a bit position, five shift-and-xor steps instead of a loop over the index's bits
// (tests/test_sampler.cpp checks it against that loop).
inline uint32_t supersetParity(uint32_t i) {
  i ^= (i >> 1) & 0x55555555u;
  i ^= (i >> 2) & 0x33333333u;
  i ^= (i >> 4) & 0x0F0F0F0Fu;
  i ^= (i >> 8) & 0x00FF00FFu;
  return i ^ (i >> 16);
}

// Sample i in [0,1)^2 of the sequence with this seed: the index XORed with a random number, then each
// dimension's point scrambled by a nested uniform scramble (with the bit reversals that cancel left
// out). The seeds' hashes do not depend on i: a loop over a sequence computes them once.
inline uint32_t sobolSeed(uint32_t seed, uint32_t k) { return uint32_t(mix64((uint64_t(k) << 32) | seed)); }

inline glm::vec2 sobol2D(uint32_t i, uint32_t seed) {
  const uint32_t idx = i ^ sobolSeed(seed, 0);
  uint32_t x = reverseBits(laineKarras(idx, sobolSeed(seed, 1)));                  // scramble(van der Corput(idx))
  uint32_t y = reverseBits(laineKarras(supersetParity(idx), sobolSeed(seed, 2)));  // scramble(second dimension(idx))
  // 24 bits so the float is exact and strictly below 1; converted as int32 (the same value), which the
  // vector units convert directly where unsigned would not (direction_batch.cpp).
  return glm::vec2(float(int32_t(x >> 8)) * 0x1p-24f, float(int32_t(y >> 8)) * 0x1p-24f);
}

// Orthonormal basis around unit n (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
inline void orthonormalBasis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
  float sign = std::copysign(1.0f, n.z);
  float a = -1.0f / (sign + n.z);
  float c = n.x * n.y * a;
  t = glm::vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = glm::vec3(c, sign + n.y * n.y * a, -n.y);
}

// sin and cos of t in [0, pi/4]: Taylor polynomials (truncation below 2e-11, a few float roundings).
inline void sinCosToQuarterPi(float t, float& sn, float& cs) {
  const float t2 = t * t;
  sn = t * (1.0f + t2 * (-1.0f / 6.0f + t2 * (1.0f / 120.0f + t2 * (-1.0f / 5040.0f + t2 * (1.0f / 362880.0f)))));
  cs = 1.0f + t2 * (-0.5f + t2 * (1.0f / 24.0f + t2 * (-1.0f / 720.0f + t2 * (1.0f / 40320.0f + t2 * (-1.0f / 3628800.0f)))));
}

// sin and cos of 2 pi v for v in [0, 1): v's octant, then the polynomials on [0, pi/4], the octant's swap
// and signs as selects. Plain float multiplies and adds in a fixed order, so a scalar call and a
// vectorized loop (direction_batch.h) give the same bits.
inline void sinCos2Pi(float v, float& s, float& c) {
  const float v8 = v * 8.0f;
  const int o = int(v8);          // 0..7: v8 <= 8 - 2^-21
  const float f = v8 - float(o);  // exact
  const float g = (o & 1) ? 1.0f - f : f;
  float sn, cs;
  sinCosToQuarterPi(g * 0.785398163397448309616f, sn, cs);
  // Octant o covers [o, o + 1) pi/4: o = 1, 2, 5, 6 swap sin and cos; cos < 0 for o = 2..5, sin < 0 for o = 4..7.
  const bool swap = ((o + 1) & 2) != 0;
  const float x = swap ? sn : cs, y = swap ? cs : sn;
  c = (o >= 2 && o <= 5) ? -x : x;
  s = o >= 4 ? -y : y;
}

// Cosine-weighted direction about +Z (Malley's method: a uniform point of the unit disk, lifted to the
// hemisphere): pdf = cos(theta)/pi. The disk point is Shirley and Chiu's concentric map of the square
// (1997), which keeps the square's strata compact where the polar map (r = sqrt(u), angle 2 pi v) draws
// them into long thin wedges. The RMS error against a high-sample bake, means of 6 to 8 seeds: stairs.glb
// at 128 x 128, D = 1: 0.02336 against 0.02997 at 16 samples, 0.00926 against 0.01048 at 64, 0.00340
// against 0.00367 at 256; the heightfield at 256 x 256, 192 samples: 0.010317 against 0.010370. Written
// per octant of the square it needs one division and one square root where the polar map needs two
// square roots: a direction costs the same (2.49 against 2.48 ns).
inline glm::vec3 cosineHemisphere(glm::vec2 u) {
  const float a = 2.0f * u.x - 1.0f, b = 2.0f * u.y - 1.0f;  // exact: u is a multiple of 2^-24
  const float A = std::fabs(a), B = std::fabs(b);
  const float r = std::max(A, B), m = std::min(A, B);
  // The disk point's angle from the square's nearer axis, pi/4 (m / r) (0 at the centre).
  float sn, cs;
  sinCosToQuarterPi(0.785398163397448309616f * (m / (r > 0.0f ? r : 1.0f)), sn, cs);
  const bool xMajor = A >= B;
  const float x = std::copysign(r * (xMajor ? cs : sn), a), y = std::copysign(r * (xMajor ? sn : cs), b);
  return glm::vec3(x, y, std::sqrt(std::max(0.0f, 1.0f - r * r)));
}

// Uniform direction on the unit sphere: pdf = 1/(4 pi).
inline glm::vec3 uniformSphere(glm::vec2 u) {
  float z = 1.0f - 2.0f * u.x;
  float r = std::sqrt(std::max(0.0f, 1.0f - z * z)), s, c;
  sinCos2Pi(u.y, s, c);
  return glm::vec3(r * c, r * s, z);
}

}  // namespace aobake
