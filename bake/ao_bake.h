// The AO estimate of a block's texels (DESIGN.md 3.2): cosine-weighted low-discrepancy rays from each
// texel's sample points, V = 1 - (fraction of rays that hit geometry within the ray distance D).
//
// Error: each texel's rays form K (default 4) groups, each its own independently Owen-scrambled Sobol
// sequence (randomized QMC). The K group means are independent unbiased estimates of V, so the spread of
// the means, sqrt(sum (m_g - m)^2 / (K (K - 1))), estimates the standard error of their mean, the texel's V,
// and follows the sequence's real convergence (about N^-3/4 here) where the binomial bound sqrt(p(1-p)/N)
// overstated it 3 to 13 times. Splitting the rays into K sequences costs some of QMC's gain (measured:
// 1.2 x the rays of K = 2 for the same error, 1.4 x the error of one sequence at the same count).
// With --target-error a texel's own estimate (3 degrees of freedom) is too noisy to stop on, so the stopping
// rule uses its mean square over the 5 x 5 texels around it (docs/evaluation.md section 1).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bake/progress.h"
#include "bake/ray_scene.h"
#include "bake/sampler.h"
#include "bake/texel_raster.h"

namespace aobake {

struct AoBakeOptions {
  int samples = 256;           // rays per texel with a fixed count (ignored when targetError > 0)
  double targetError = 0.0;    // > 0: sample in batches until the estimated standard error <= this
  int maxSamples = 16384;      // cap per texel for targetError; texels reaching it are counted
  int batch = 64;              // rays per batch for targetError (also the minimum count)
  float distance = 1.0f;       // ray distance D in metres; INFINITY = unbounded
  uint64_t seed = 0;           // user seed; per-texel seeds are hashed from (texel, seed)
  double insideThreshold = 0.5;  // texels whose rays hit back faces more often than this are "inside"
  float contactDistance = 0.0f;  // > 0: a hit nearer than this counts towards "inside" like a back face
                                 // (the reference's enclosed texels, DESIGN.md 5); 0 = back faces only
  int estimatorGroups = 4;       // K independent scramblings per texel (2..16) whose spread is the error
                                 // estimate; 1 = one sequence and the binomial bound
  int insideProbes = 16;         // the first this many rays of a texel find their closest hit (which tells
                                 // a back face); "inside" is decided on them, the rest are occlusion rays
};

struct AoBakeResult {
  std::vector<float> visibility;   // W*H: V = 1 - AO for covered texels, 1 elsewhere
  std::vector<float> stdError;     // W*H: estimated standard error (0 where not covered)
  std::vector<uint32_t> rays;      // W*H: rays cast per texel
  std::vector<uint8_t> inside;     // W*H: 1 where most of the probe rays hit back faces (or, with
                                   // contactDistance, hit back faces or nearer than it): inside geometry
  uint64_t raysCast = 0;
  double seconds = 0;
  double rmsError = 0, maxError = 0;  // over covered texels, of the estimated standard error
  size_t cappedTexels = 0;         // targetError: texels that reached maxSamples above the target
  size_t insideTexels = 0;
};

// The randomized-QMC standard error of V from the hit counts of K >= 2 independent groups of n rays in
// all (group g has the rays i with i % K == g): the spread of the group means over sqrt(K(K-1)).
inline double aoGroupError(const uint32_t* groupHits, uint32_t K, uint32_t n) {
  if (K < 2 || n < K) return 0.5;
  uint64_t total = 0;
  for (uint32_t g = 0; g < K; ++g) total += groupHits[g];
  const double mean = double(total) / double(n);
  double ss = 0;
  for (uint32_t g = 0; g < K; ++g) {
    const uint32_t ng = n / K + (g < n % K ? 1u : 0u);
    const double d = double(groupHits[g]) / double(ng) - mean;
    ss += d * d;
  }
  return std::sqrt(ss / (double(K) * double(K - 1)));
}

// The binomial standard-error bound (see the file comment).
inline double aoStandardError(uint64_t hits, uint64_t n) {
  if (n == 0) return 0.5;
  double p = (double(hits) + 2.0) / (double(n) + 4.0);
  return std::sqrt(p * (1.0 - p) / double(n));
}

// The frame a texel sample point's rays are built in: an orthonormal basis (t, b) about its shading
// normal n, and its geometric normal ng.
struct AoRayFrame {
  glm::vec3 t, b, n, ng;
};

inline AoRayFrame aoRayFrame(const TexelSample& s) {
  AoRayFrame f;
  orthonormalBasis(s.n, f.t, f.b);
  f.n = s.n, f.ng = s.ng;
  return f;
}

// Ray direction for sample i of a texel sample point: cosine-weighted about n, reflected above the
// geometric plane if below it.
inline glm::vec3 aoRayDirection(const AoRayFrame& f, uint32_t i, uint32_t seed) {
  glm::vec3 l = cosineHemisphere(sobol2D(i, seed));
  glm::vec3 d = f.t * l.x + f.b * l.y + f.n * l.z;
  float dn = glm::dot(d, f.ng);
  if (dn <= 0.0f) d -= (2.0f * dn) * f.ng;  // discard nothing: reflect into the upper half-space
  return glm::normalize(d);
}

inline glm::vec3 aoRayDirection(const TexelSample& s, uint32_t i, uint32_t seed) {
  return aoRayDirection(aoRayFrame(s), i, seed);
}

// The estimator's groups (randomized QMC): ray i of a texel is point i / K of group i % K's own
// independently scrambled Sobol sequence, so the K group means are independent estimates of V and their
// spread gives its standard error. Group 0 keeps the texel's seed.
constexpr uint32_t kMaxEstimatorGroups = 16;
inline uint32_t aoGroupSeed(uint32_t seed, uint32_t group) { return group == 0 ? seed : hashCombine(seed, 0x85EBCA6Bu * group); }

inline glm::vec3 aoSampleDirection(const AoRayFrame& f, uint32_t i, uint32_t seed, uint32_t groups) {
  return groups <= 1 ? aoRayDirection(f, i, seed) : aoRayDirection(f, i / groups, aoGroupSeed(seed, i % groups));
}

inline uint32_t aoTexelSeed(size_t texel, uint64_t userSeed) { return seedFor(texel, userSeed, 1); }

// What estimates a bake's per-texel error (the report's "estimator", the error map's header).
std::string aoEstimatorName(const AoBakeOptions& opt);

AoBakeResult bakeAo(const BlockScene& scene, const TexelMap& texels, const AoBakeOptions& opt,
                    const ProgressFn& progress = {});

// What the rays of a bake are cast against: a block's own scene, or a whole level (the reference), in
// which the texels sit at `toScene` (block space -> scene space; the identity skips the transform, so a
// lone block's reference reproduces its own bake exactly).
struct AoTarget {
  RTCScene scene = nullptr;
  bool identity = true;
  glm::dmat4 toScene{1.0};
  float originScale = 1.0f;   // the size ray-origin offsets are relative to (ray_origin.h)
  // Whether a hit is on a back face of a single-sided material (for the inside flag).
  std::function<bool(const Hit& hit, const glm::vec3& dir)> isBackface;
};

AoBakeResult bakeAo(const AoTarget& target, const TexelMap& texels, const AoBakeOptions& opt,
                    const ProgressFn& progress = {});

}  // namespace aobake
