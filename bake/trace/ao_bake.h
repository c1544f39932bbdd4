// The AO estimate of a block's texels (DESIGN.md 3.2): cosine-weighted low-discrepancy rays from each
// texel's sample points, V = 1 - (fraction of rays that hit geometry within the ray distance D).
//
// Error: a texel's N rays are one Owen-scrambled Sobol sequence, whose two halves (rays [0, N/2) and
// [N/2, N), each a (0, m-1, 2)-net when N = 2^m) give means m1 and m2. For an integrand whose scrambled-net
// variance falls as N^-2a, E[((m1 - m2)/2)^2] = (2^2a - 1) Var(V); the visibility of a texel is an
// indicator function with piecewise smooth boundaries, for which a = 3/4 (Owen 1997), so the estimate is
// |m1 - m2| / 2 / sqrt(2^1.5 - 1). Measured: its RMS over a block is 0.9-1.05 of the measured RMS at 16
// to 4096 samples (docs/evaluation.md section 1), where the binomial bound sqrt(p(1-p)/N) used before
// overstated it 3 to 13 times; and the rays stay one sequence, so the bake keeps all of QMC's gain. A
// texel's own estimate is a single difference (noisy: it is right in mean square over many texels), so
// --target-error stops on its mean over the 5 x 5 texels around, and counts double in each pass (the
// halves stay nets).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bake/runtime/progress.h"
#include "bake/trace/ray_scene.h"
#include "bake/trace/sampler.h"
#include "bake/trace/texel_raster.h"

namespace aobake {

struct AoBakeOptions {
  int samples = 256;           // rays per texel with a fixed count (ignored when targetError > 0)
  double targetError = 0.0;    // > 0: sample in batches until the estimated standard error <= this
  int maxSamples = 16384;      // cap per texel for targetError (counts are batch x 2^k up to it); texels
                               // reaching it above the target are counted
  int batch = 64;              // the first batch for targetError (then each pass doubles a texel's count)
  float distance = 1.0f;       // ray distance D in metres; INFINITY = unbounded
  uint64_t seed = 0;           // user seed; per-texel seeds are hashed from (texel, seed)
  double insideThreshold = 0.5;  // texels whose rays hit back faces more often than this are "inside"
  float contactDistance = 0.0f;  // > 0: a hit nearer than this counts towards "inside" like a back face
                                 // (the reference's enclosed texels, DESIGN.md 5); 0 = back faces only
  int insideProbes = 16;         // the first this many rays of a texel find their closest hit (which tells
                                 // a back face); "inside" is decided on them, the rest are occlusion rays
  int insideScreenProbes = 4;    // ... but only the first this many where none of these hits a back face
                                 // (or a contact): such a texel is not inside, and its other probes are
                                 // occlusion rays (a Sobol sequence's first 4 points stratify its square)
};

struct AoBakeResult {
  std::vector<float> visibility;   // W*H: V = 1 - AO for covered texels, 1 elsewhere
  std::vector<float> stdError;     // W*H: estimated standard error (0 where not covered)
  std::vector<uint32_t> rays;      // W*H: rays cast per texel
  std::vector<uint8_t> inside;     // W*H: 1 where most of the probe rays hit back faces (or, with
                                   // contactDistance, hit back faces or nearer than it): inside geometry
  uint64_t raysCast = 0;
  uint64_t probeRays = 0;          // of raysCast, those that found their closest hit (the inside flag's)
  double seconds = 0;
  double rmsError = 0, maxError = 0;  // over covered texels, of the estimated standard error
  size_t cappedTexels = 0;         // targetError: texels that reached maxSamples above the target
  size_t insideTexels = 0;
};

// The half-split estimate of a texel's standard error (see the file comment) from its n rays and the
// hits among the first floor(n/2) and among the rest.
constexpr double kHalfSplitScale = 1.3522000795;  // sqrt(2^1.5 - 1)
inline double aoHalfSplitError(uint64_t firstHalfHits, uint64_t hits, uint64_t n) {
  if (n < 2) return 0.5;
  const uint64_t n1 = n / 2;
  const double m1 = double(firstHalfHits) / double(n1), m2 = double(hits - firstHalfHits) / double(n - n1);
  return std::fabs(m1 - m2) / 2.0 / kHalfSplitScale;
}

// The binomial standard-error bound, with the Agresti-Coull adjustment (h + 2)/(N + 4): an upper bound
// for Monte Carlo sampling (tests size their references' noise with it).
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
// geometric plane if below it. Unit length to a few float roundings, not renormalized: l is a unit
// vector, (t, b, n) an orthonormal basis of unit n and the reflection about unit ng keeps lengths, so a
// hit distance is off by a few 1e-7 of itself (Embree needs no unit direction); the division and square
// root of a normalization were a tenth of a direction's cost (2.75 -> 2.44 ns).
inline glm::vec3 aoRayDirection(const AoRayFrame& f, uint32_t i, uint32_t seed) {
  glm::vec3 l = cosineHemisphere(sobol2D(i, seed));
  glm::vec3 d = f.t * l.x + f.b * l.y + f.n * l.z;
  const float dn = glm::dot(d, f.ng);
  d -= (dn <= 0.0f ? 2.0f * dn : 0.0f) * f.ng;  // discard nothing: reflect into the upper half-space
  return d;
}

inline glm::vec3 aoRayDirection(const TexelSample& s, uint32_t i, uint32_t seed) {
  return aoRayDirection(aoRayFrame(s), i, seed);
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
