// Map bake: see ao_bake.h. Covered texels are processed in fixed chunks by TBB, in Z order; every texel's rays
// depend only on its index and the seed, so the result is bit-identical for any thread count.
#include "bake/trace/ao_bake.h"

#include <algorithm>
#include <chrono>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <glm/gtc/matrix_inverse.hpp>

#include "bake/trace/direction_batch.h"
#include "bake/trace/ray_origin.h"

namespace aobake {

AoBakeResult bakeAo(const BlockScene& scene, const TexelMap& texels, const AoBakeOptions& opt,
                    const ProgressFn& progress) {
  AoTarget t;
  t.scene = scene.handle();
  t.originScale = scene.scale();
  t.isBackface = [&scene](const Hit& h, const glm::vec3& dir) { return scene.isBackface(h.prim, dir); };
  return bakeAo(t, texels, opt, progress);
}

std::string aoEstimatorName(const AoBakeOptions& opt) {
  std::string s = "half-split: |m1 - m2| / 2 / sqrt(2^1.5 - 1) of the means of the two halves of the texel's scrambled "
                  "Sobol sequence";
  if (opt.targetError > 0) s += "; --target-error stops on its mean square over the 5 x 5 texels around";
  return s;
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

// The even bits of v, packed: one coordinate of a Morton (Z-order) code.
uint32_t evenBits(uint64_t v) {
  v &= 0x5555555555555555ull;
  v = (v | (v >> 1)) & 0x3333333333333333ull;
  v = (v | (v >> 2)) & 0x0F0F0F0F0F0F0F0Full;
  v = (v | (v >> 4)) & 0x00FF00FF00FF00FFull;
  v = (v | (v >> 8)) & 0x0000FFFF0000FFFFull;
  v = (v | (v >> 16)) & 0x00000000FFFFFFFFull;
  return uint32_t(v);
}

// The covered texels in Morton (Z) order, a fixed order whatever the threads: a stream's 16 texels are a
// 4 x 4 block rather than a sixteenth of a row, so their rays start closer together and share more of the
// BVH in the caches (the heightfield at 256 x 256: the trace 1 to 2 % faster, the maps identical).
std::vector<uint32_t> coveredInZOrder(const TexelMap& texels) {
  std::vector<uint32_t> list;
  list.reserve(texels.coveredTexels);
  const uint32_t W = uint32_t(texels.width), H = uint32_t(texels.height);
  uint64_t side = 1;
  while (side < W || side < H) side <<= 1;
  for (uint64_t m = 0; m < side * side; ++m) {
    const uint32_t x = evenBits(m), y = evenBits(m >> 1);
    if (x < W && y < H && texels.covered[size_t(y) * W + x]) list.push_back(y * W + x);
  }
  return list;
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

  const std::vector<uint32_t> coveredList = coveredInZOrder(texels);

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
  const uint32_t screen = std::min(probes, uint32_t(std::max(1, opt.insideScreenProbes)));
  // Per covered texel (by its place in coveredList), kept across the adaptive passes.
  const size_t C = coveredList.size();
  ProgressTracker tracker(progress, "rays", C);
  std::vector<uint32_t> rays(C, 0), hits(C, 0), firstHalf(C, 0), back(C, 0), probed(C, 0);
  auto estimate = [&](size_t k) { return aoHalfSplitError(firstHalf[k], hits[k], rays[k]); };

  // Casts `count[w]` more rays for each texel of `work` (indices into coveredList), continuing its
  // sequence. Rays go to Embree as streams (rtcOccluded1M / rtcIntersect1M) of a few texels at a time,
  // which Embree regroups into packets: faster than single rays or hand-made packets of 16 (measured,
  // docs/benchmarks.md). A texel's first `screen` rays find their closest hit, which tells a back face (or a
  // hit nearer than the contact distance) for the inside flag; when one of them does, its rays up to
  // `probes` find theirs too (cast after the first ones); all the others are occlusion rays.
  struct RayRef {
    uint32_t w;
    bool firstHalf;  // among the first half of the texel's rays after this pass
  };
  // A texel's occlusion rays in its stream: [begin, mid) among the first half of its rays, [mid, end) not.
  struct Span {
    uint32_t begin, mid, end;
  };
  // An RTCRay that a vector's resize leaves uninitialized: every field is written before Embree reads it.
  struct OcclusionRay : RTCRay {
    OcclusionRay() {}
  };
  static_assert(sizeof(OcclusionRay) == sizeof(RTCRay), "Embree reads the stream with RTCRay's stride");
  const size_t streamTexels = 16;  // texels per stream (measured: 1 -> 0.99, 4 -> 1.03, 16 -> 1.05 of the plain loop)
  auto castPass = [&](const std::vector<uint32_t>& work, const std::vector<uint32_t>& count, bool report) {
    // Streams of fixed texels (work items [16 g, 16 g + 16)), whatever the threads: Embree traces a ray in
    // a packet or alone depending on its stream, so a stream's content must not depend on the split.
    const size_t streams = (work.size() + streamTexels - 1) / streamTexels;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, streams, 4), [&](const tbb::blocked_range<size_t>& range) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      std::vector<AoRayFrame> frames;
      std::vector<glm::vec3> origins;
      std::vector<RTCRayHit> probeRays;
      std::vector<OcclusionRay> occlusionRays;
      std::vector<RayRef> probeRefs;
      std::vector<Span> spans;  // per texel of the stream
      struct StreamTexel {
        uint32_t f0, sn, seed;  // its first sample point's frame, its sample points, its sequence's seed
      };
      std::vector<StreamTexel> streamTexel;  // per texel of the stream
      std::vector<float> dx, dy, dz;
      auto setRay = [&](RTCRay& ray, const glm::vec3& org, const glm::vec3& dir) {
        ray.org_x = org.x, ray.org_y = org.y, ray.org_z = org.z;
        ray.dir_x = dir.x, ray.dir_y = dir.y, ray.dir_z = dir.z;
        ray.tnear = 0.0f, ray.tfar = tfar, ray.time = 0.0f;
        ray.mask = 0xFFFFFFFFu, ray.id = 0, ray.flags = 0;
      };
      auto addProbe = [&](const glm::vec3& org, const glm::vec3& dir, RayRef ref) {
        probeRays.emplace_back();
        setRay(probeRays.back().ray, org, dir);
        probeRefs.push_back(ref);
      };
      // Closest hits of probeRays[from, end): hits, and back faces (or contacts) towards the inside flag.
      auto castProbes = [&](size_t from) {
        if (from == probeRays.size()) return;
        for (size_t r2 = from; r2 < probeRays.size(); ++r2)
          probeRays[r2].hit.geomID = probeRays[r2].hit.primID = probeRays[r2].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1M(rs, &ctx, probeRays.data() + from, unsigned(probeRays.size() - from), sizeof(RTCRayHit));
        for (size_t r2 = from; r2 < probeRays.size(); ++r2) {
          const RTCRayHit& rh = probeRays[r2];
          const uint32_t k = work[probeRefs[r2].w];
          ++probed[k];
          if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
          Hit hit;
          hit.hit = true, hit.prim = rh.hit.primID, hit.inst = rh.hit.instID[0], hit.t = rh.ray.tfar;
          ++hits[k], firstHalf[k] += probeRefs[r2].firstHalf;
          back[k] += hit.t < contact || target.isBackface(hit, glm::vec3(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z));
        }
      };
      for (size_t g = range.begin(); g != range.end(); ++g) {
        const size_t w0 = g * streamTexels, w1 = std::min(work.size(), w0 + streamTexels);
        frames.clear(), origins.clear(), streamTexel.clear();
        probeRays.clear(), occlusionRays.clear(), probeRefs.clear(), spans.clear();
        // A pass takes a texel from n rays to at least 2n (or from 0), so its rays before the pass are the
        // first half's and the new ones below end/2 are too.
        for (size_t w = w0; w < w1; ++w) {
          const uint32_t k = work[w], texel = coveredList[k];
          const uint32_t sb = texels.sampleBegin[texel], sn = texels.sampleBegin[texel + 1] - sb;
          const uint32_t seed = aoTexelSeed(texel, opt.seed);
          // Per sample point, once per texel: its frame and ray origin in the target's space.
          const uint32_t f0 = uint32_t(frames.size());
          streamTexel.push_back({f0, sn, seed});
          for (uint32_t j = 0; j < sn; ++j) {
            const TexelSample& s0 = texels.samples[sb + j];
            const TexelSample sp = target.identity ? s0 : toTarget(s0, target.toScene, normalMatrix);
            frames.push_back(aoRayFrame(sp));
            origins.push_back(offsetRayOrigin(sp.p, sp.ng, scale));
          }
          const uint32_t n = rays[k], end = n + count[w], half = end / 2;
          firstHalf[k] = hits[k];
          for (uint32_t i = n; i < std::min(end, screen); ++i) {  // the first probes
            const uint32_t j = f0 + (sn == 1 ? 0 : i % sn);
            addProbe(origins[j], aoRayDirection(frames[j], i, seed), {uint32_t(w), i < half});
          }
        }
        castProbes(0);
        // The texels' other rays: the rest of the probes where a first one found a back face (or a contact),
        // occlusion rays otherwise.
        const size_t more = probeRays.size();
        for (size_t w = w0; w < w1; ++w) {
          const uint32_t k = work[w];
          const StreamTexel& st = streamTexel[w - w0];
          const uint32_t f0 = st.f0, sn = st.sn, seed = st.seed;  // (clang 14 cannot capture structured bindings)
          const uint32_t end = rays[k] + count[w], half = end / 2;
          uint32_t n = std::max(rays[k], screen);
          if (sn == 1 && n < end) {  // one sample point: its directions a vector at a time
            dx.resize(end - n), dy.resize(end - n), dz.resize(end - n);
            aoRayDirections(frames[f0], n, end - n, seed, dx.data(), dy.data(), dz.data());
          }
          // Ray i's sample point (no division per ray for the usual single point) and direction.
          auto point = [&](uint32_t i) { return f0 + (sn == 1 ? 0 : i % sn); };
          auto direction = [&](uint32_t i) {
            return sn == 1 ? glm::vec3(dx[i - n], dy[i - n], dz[i - n]) : aoRayDirection(frames[point(i)], i, seed);
          };
          uint32_t i = n;
          for (const uint32_t probeEnd = std::min(end, back[k] > 0 ? probes : 0); i < probeEnd; ++i)
            addProbe(origins[point(i)], direction(i), {uint32_t(w), i < half});
          // Rays [i, end) are occlusion rays, in order: the first half's are those below half.
          const uint32_t o = uint32_t(occlusionRays.size()), i0 = std::min(i, end);
          spans.push_back({o, o + (std::max(half, i0) - i0), o + (end - i0)});
          occlusionRays.resize(spans.back().end);
          for (; i < end; ++i) setRay(occlusionRays[o + (i - i0)], origins[point(i)], direction(i));
        }
        castProbes(more);
        if (!occlusionRays.empty())
          rtcOccluded1M(rs, &ctx, occlusionRays.data(), unsigned(occlusionRays.size()), sizeof(OcclusionRay));
        for (size_t w = w0; w < w1; ++w) {
          const Span& sp = spans[w - w0];
          uint32_t first = 0, second = 0;  // Embree sets tfar to -inf on a hit
          for (uint32_t q = sp.begin; q < sp.mid; ++q) first += occlusionRays[q].tfar < 0.0f;
          for (uint32_t q = sp.mid; q < sp.end; ++q) second += occlusionRays[q].tfar < 0.0f;
          const uint32_t k = work[w];
          hits[k] += first + second, firstHalf[k] += first;
        }
        for (size_t w = w0; w < w1; ++w) rays[work[w]] += count[w];
      }
      if (report) tracker.add(std::min(work.size(), range.end() * streamTexels) - range.begin() * streamTexels);
    });
  };

  std::vector<uint32_t> work(C), count(C);
  for (size_t k = 0; k < C; ++k) work[k] = uint32_t(k);
  if (!adaptive) {
    count.assign(C, fixedN);
    castPass(work, count, true);
  } else {
    // Adaptive: every texel casts a first batch; then, in passes, the texels whose pooled estimate is
    // above the target double their count (so the halves of their sequence stay nets), while that stays
    // within the cap. Pooled: a texel's own estimate is a single difference, too noisy to stop on (it
    // would stop early wherever it happens to come out low), so it is averaged over the covered texels of
    // the 5 x 5 window around.
    count.assign(C, batch);
    castPass(work, count, true);
    const int W = texels.width, H = texels.height, R = 2;
    std::vector<int32_t> slot(N, -1);
    for (size_t k = 0; k < C; ++k) slot[coveredList[k]] = int32_t(k);
    std::vector<double> est2(C), pooled(C);
    for (;;) {
      // Pooled: the error constant c = e^2 n^(3/2) of each texel (e its own estimate after n rays)
      // averaged over the window, over the texel's own n^(3/2); so more rays at a texel always lower its
      // pooled estimate, whatever its neighbours' counts.
      for (size_t k = 0; k < C; ++k) {
        const double e = estimate(k);
        est2[k] = e * e * std::pow(double(rays[k]), 1.5);
      }
      tbb::parallel_for(size_t(0), C, [&](size_t k) {
        const int x = int(coveredList[k] % uint32_t(W)), y = int(coveredList[k] / uint32_t(W));
        double sum = 0;
        int m = 0;
        for (int yy = std::max(0, y - R); yy <= std::min(H - 1, y + R); ++yy)
          for (int xx = std::max(0, x - R); xx <= std::min(W - 1, x + R); ++xx) {
            const int32_t s2 = slot[size_t(yy) * W + xx];
            if (s2 >= 0) sum += est2[size_t(s2)], ++m;
          }
        pooled[k] = std::sqrt(sum / m / std::pow(double(rays[k]), 1.5));
      });
      work.clear(), count.clear();
      const double E = opt.targetError;
      for (size_t k = 0; k < C; ++k) {
        if (pooled[k] <= E || uint64_t(rays[k]) * 2 > cap) continue;
        work.push_back(uint32_t(k)), count.push_back(rays[k]);
      }
      if (work.empty()) break;
      castPass(work, count, false);
    }
    for (size_t k = 0; k < C; ++k) capped[coveredList[k]] = pooled[k] > opt.targetError;
  }
  for (size_t k = 0; k < C; ++k) {
    const uint32_t texel = coveredList[k];
    r.visibility[texel] = 1.0f - float(double(hits[k]) / double(rays[k]));
    r.stdError[texel] = float(estimate(k));
    r.rays[texel] = rays[k];
    r.inside[texel] = probed[k] > 0 && double(back[k]) > opt.insideThreshold * double(probed[k]) ? 1 : 0;
    r.probeRays += probed[k];
  }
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
