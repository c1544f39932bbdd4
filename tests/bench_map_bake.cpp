// Benchmark: the map bake against a plain Embree AO loop written here, in the same run.
//   bench_map_bake [--resolution 512] [--samples 64] [--n 320] [--distance 0.5] [--repeat 3] [--json]
// The block is the heightfield of bench_blocks.h (2 x n^2 triangles; n = 320: 204,800) with UV = (u, v).
// The plain loop builds its own Embree scene (default scene flags and build quality, no filter) and casts,
// for every covered texel, the same rays as the baker (same origins: the texel's sample points pushed off
// the surface by ray_origin.h; same cosine-weighted Sobol directions of its scramblings; same count) with rtcOccluded1,
// TBB over texels. It shares no code with the baker's loop: it is the limit the baker is measured against.
// Each side runs --repeat times, alternating; the best time of each is reported (the VM's noise is
// one-sided). Prints both rays/s figures, their hits and the ratio baker/plain.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "bake/trace/ao_bake.h"
#include "bake/trace/ray_origin.h"
#include "bake/trace/texel_raster.h"
#include "bench_blocks.h"

using namespace aobake;

int main(int argc, char** argv) {
  BenchArgs args;
  args.extra = 512, args.samples = 64;
  if (!parseBenchArgs(argc, argv, "bench_map_bake", "resolution", args)) return 2;
  const int res = args.extra, samples = args.samples, n = args.n, repeat = args.repeat;
  const float D = args.distance;
  const bool json = args.json;
  const BlockMesh mesh = heightfield(n);
  TexelRasterOptions ro;
  ro.width = ro.height = res;
  const TexelMap texels = rasterizeTexels(mesh, ro);
  BlockScene scene(mesh, false, /*robust=*/false);  // as the map bake's (block_bake.cpp)
  const RTCScene plain = plainEmbreeScene(mesh);
  std::vector<uint32_t> covered;
  for (size_t i = 0; i < texels.texels(); ++i)
    if (texels.covered[i]) covered.push_back(uint32_t(i));
  const float scale = scene.scale();

  auto runPlain = [&]() {
    tbb::enumerable_thread_specific<uint64_t> hitsTls(0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, covered.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      uint64_t& hits = hitsTls.local();
      std::vector<AoRayFrame> frames;
      std::vector<glm::vec3> origins;
      for (size_t k = r.begin(); k != r.end(); ++k) {
        const uint32_t t = covered[k];
        const uint32_t sb = texels.sampleBegin[t], sn = texels.sampleBegin[t + 1] - sb;
        const uint32_t seed = aoTexelSeed(t, 0);
        frames.resize(sn), origins.resize(sn);
        for (uint32_t j = 0; j < sn; ++j) {
          frames[j] = aoRayFrame(texels.samples[sb + j]);
          origins[j] = offsetRayOrigin(texels.samples[sb + j].p, texels.samples[sb + j].ng, scale);
        }
        for (int s = 0; s < samples; ++s) {
          const glm::vec3 dir = aoRayDirection(frames[uint32_t(s) % sn], uint32_t(s), seed);
          const glm::vec3& org = origins[uint32_t(s) % sn];
          hits += rayOccluded(plain, ctx, org, dir, D);
        }
      }
    });
    uint64_t h = 0;
    for (uint64_t v : hitsTls) h += v;
    return h;
  };

  AoBakeOptions o;
  o.samples = samples;
  o.distance = D;
  double plainBest = 1e300, bakeBest = 1e300;
  uint64_t plainHits = 0, bakeHits = 0, bakeRays = 0;
  for (int r = 0; r < repeat; ++r) {
    double t0 = benchNow();
    plainHits = runPlain();
    plainBest = std::min(plainBest, benchNow() - t0);
    t0 = benchNow();
    AoBakeResult b = bakeAo(scene, texels, o);
    bakeBest = std::min(bakeBest, benchNow() - t0);
    bakeRays = b.raysCast;
    bakeHits = 0;
    for (uint32_t t : covered) bakeHits += uint64_t(std::lround((1.0 - b.visibility[t]) * b.rays[t]));
  }
  rtcReleaseScene(plain);
  const double rays = double(covered.size()) * samples;
  const double plainRate = rays / plainBest, bakeRate = double(bakeRays) / bakeBest;
  const int threads = tbb::this_task_arena::max_concurrency();
  if (json) {
    std::printf("{\"bench\": \"map\", \"triangles\": %zu, \"resolution\": %d, \"coveredTexels\": %zu, \"samples\": %d, "
                "\"distance\": %g, \"threads\": %d, \"repeat\": %d, \"plain\": {\"rays\": %.0f, \"seconds\": %.4f, "
                "\"raysPerSecond\": %.6g, \"hits\": %llu}, \"baker\": {\"rays\": %llu, \"seconds\": %.4f, "
                "\"raysPerSecond\": %.6g, \"hits\": %llu}, \"ratio\": %.4f}\n",
                mesh.triangles.size(), res, covered.size(), samples, double(D), threads, repeat, rays, plainBest,
                plainRate, (unsigned long long)plainHits, (unsigned long long)bakeRays, bakeBest, bakeRate,
                (unsigned long long)bakeHits, bakeRate / plainRate);
    return 0;
  }
  std::printf("block: %zu triangles, map %d x %d, %zu covered texels, %d samples, D = %g, %d threads, best of %d\n",
              mesh.triangles.size(), res, res, covered.size(), samples, double(D), threads, repeat);
  std::printf("plain Embree loop: %.0f rays in %.3f s: %.3g rays/s (hits %llu)\n", rays, plainBest, plainRate,
              (unsigned long long)plainHits);
  std::printf("aobake bakeAo:     %.0f rays in %.3f s: %.3g rays/s (hits %llu)\n", double(bakeRays), bakeBest, bakeRate,
              (unsigned long long)bakeHits);
  std::printf("ratio baker/plain: %.3f\n", bakeRate / plainRate);
  return 0;
}
