// Map bake: see ao_bake.h. Covered texels are processed in fixed chunks by TBB; every texel's rays
// depend only on its index and the seed, so the result is bit-identical for any thread count.
#include "bake/ao_bake.h"

#include <algorithm>
#include <chrono>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <glm/gtc/matrix_inverse.hpp>

#include "bake/ray_origin.h"

namespace aobake {

AoBakeResult bakeAo(const BlockScene& scene, const TexelMap& texels, const AoBakeOptions& opt,
                    const ProgressFn& progress) {
  AoTarget t;
  t.scene = scene.handle();
  t.originScale = scene.scale();
  t.isBackface = [&scene](const Hit& h, const glm::vec3& dir) { return scene.isBackface(h.prim, dir); };
  return bakeAo(t, texels, opt, progress);
}

namespace {

// A texel sample carried into the target's space: positions by the transform (in double), normals by its
// inverse transpose.
TexelSample toTarget(const TexelSample& s, const glm::dmat4& m, const glm::dmat3& nm) {
  TexelSample o = s;
  o.p = glm::vec3(glm::dvec3(m * glm::dvec4(glm::dvec3(s.p), 1.0)));
  o.n = glm::vec3(glm::normalize(nm * glm::dvec3(s.n)));
  o.ng = glm::vec3(glm::normalize(nm * glm::dvec3(s.ng)));
  return o;
}

}  // namespace

AoBakeResult bakeAo(const AoTarget& target, const TexelMap& texels, const AoBakeOptions& opt,
                    const ProgressFn& progress) {
  auto t0 = std::chrono::steady_clock::now();
  const size_t N = texels.texels();
  AoBakeResult r;
  r.visibility.assign(N, 1.0f);
  r.stdError.assign(N, 0.0f);
  r.rays.assign(N, 0);
  r.inside.assign(N, 0);

  std::vector<uint32_t> coveredList;
  coveredList.reserve(texels.coveredTexels);
  for (size_t i = 0; i < N; ++i)
    if (texels.covered[i]) coveredList.push_back(uint32_t(i));

  const bool adaptive = opt.targetError > 0;
  const uint32_t fixedN = uint32_t(std::max(1, opt.samples));
  const uint32_t cap = uint32_t(std::max(1, opt.maxSamples));
  const uint32_t batch = std::min(cap, uint32_t(std::max(1, opt.batch)));
  const float tfar = opt.distance > 0 ? opt.distance : 0.0f;
  const float scale = target.originScale;
  const float contact = opt.contactDistance > 0 ? opt.contactDistance : 0.0f;
  RTCScene rs = target.scene;
  const glm::dmat3 normalMatrix = glm::inverseTranspose(glm::dmat3(target.toScene));
  std::vector<uint8_t> capped(N, 0);

  ProgressTracker tracker(progress, "rays", coveredList.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, coveredList.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t k = range.begin(); k != range.end(); ++k) {
      const uint32_t texel = coveredList[k];
      const uint32_t sb = texels.sampleBegin[texel], sn = texels.sampleBegin[texel + 1] - sb;
      const uint32_t seed = aoTexelSeed(texel, opt.seed);
      uint32_t n = 0, hits = 0, back = 0;
      auto cast = [&](uint32_t count) {
        for (uint32_t c = 0; c < count; ++c, ++n) {
          const TexelSample& s0 = texels.samples[sb + n % sn];
          const TexelSample s = target.identity ? s0 : toTarget(s0, target.toScene, normalMatrix);
          glm::vec3 dir = aoRayDirection(s, n, seed);
          glm::vec3 org = offsetRayOrigin(s.p, s.ng, scale);
          Hit h = traceRay(rs, ctx, org, dir, tfar);
          if (h.hit) {
            ++hits;
            back += h.t < contact || target.isBackface(h, dir);
          }
        }
      };
      if (!adaptive) {
        cast(fixedN);
      } else {
        cast(batch);
        while (n < cap && aoStandardError(hits, n) > opt.targetError) cast(std::min(batch, cap - n));
        if (aoStandardError(hits, n) > opt.targetError) capped[texel] = 1;
      }
      r.visibility[texel] = 1.0f - float(double(hits) / double(n));
      r.stdError[texel] = float(aoStandardError(hits, n));
      r.rays[texel] = n;
      r.inside[texel] = double(back) > opt.insideThreshold * double(n) ? 1 : 0;
    }
    tracker.add(range.size());
  });
  checkEmbree("tracing the block's rays");

  double sum2 = 0;
  for (uint32_t texel : coveredList) {
    r.raysCast += r.rays[texel];
    double e = r.stdError[texel];
    sum2 += e * e;
    r.maxError = std::max(r.maxError, e);
    r.cappedTexels += capped[texel];
    r.insideTexels += r.inside[texel];
  }
  r.rmsError = coveredList.empty() ? 0.0 : std::sqrt(sum2 / double(coveredList.size()));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace aobake
