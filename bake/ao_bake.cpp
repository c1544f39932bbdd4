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

  const uint32_t probes = uint32_t(std::max(0, opt.insideProbes));
  ProgressTracker tracker(progress, "rays", coveredList.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, coveredList.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    std::vector<AoRayFrame> frames;
    std::vector<glm::vec3> origins;
    RayPacket16 packet;
    for (size_t k = range.begin(); k != range.end(); ++k) {
      const uint32_t texel = coveredList[k];
      const uint32_t sb = texels.sampleBegin[texel], sn = texels.sampleBegin[texel + 1] - sb;
      const uint32_t seed = aoTexelSeed(texel, opt.seed);
      // Per sample point, once per texel: its frame and ray origin in the target's space.
      frames.resize(sn), origins.resize(sn);
      for (uint32_t j = 0; j < sn; ++j) {
        const TexelSample& s0 = texels.samples[sb + j];
        const TexelSample s = target.identity ? s0 : toTarget(s0, target.toScene, normalMatrix);
        frames[j] = aoRayFrame(s);
        origins[j] = offsetRayOrigin(s.p, s.ng, scale);
      }
      uint32_t n = 0, hits = 0, back = 0, probed = 0;
      // Rays [n, n + count) in packets of up to 16. The first `probes` rays find their closest hit, which
      // tells a back face (or a hit nearer than the contact distance); the rest are occlusion rays.
      auto cast = [&](uint32_t count) {
        const uint32_t end = n + count;
        while (n < end) {
          const bool probe = n < probes;
          const uint32_t m = std::min({16u, end - n, probe ? probes - n : 16u});
          packet.clear();
          for (uint32_t q = 0; q < m; ++q) {
            const uint32_t i = n + q, j = sn == 1 ? 0 : i % sn;
            packet.add(origins[j], aoRayDirection(frames[j], i, seed), tfar);
          }
          if (probe) {
            packet.intersect(rs, ctx);
            for (uint32_t q = 0; q < m; ++q) {
              const Hit h = packet.hit(q);
              if (!h.hit) continue;
              ++hits;
              back += h.t < contact || target.isBackface(h, packet.dir(q));
            }
            probed += m;
          } else {
            packet.occluded(rs, ctx);
            for (uint32_t q = 0; q < m; ++q) hits += packet.occluded(q);
          }
          n += m;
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
      r.inside[texel] = probed > 0 && double(back) > opt.insideThreshold * double(probed) ? 1 : 0;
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
