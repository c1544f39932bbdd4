// Benchmark: the map bake's ray throughput against a bare Embree loop casting the same rays (same
// texel points, same directions, rtcIntersect1, TBB over texels) in the same run.
//   bench_map_bake [--resolution 1024] [--samples 256] [--grid 230]
// The block is a bumpy heightfield terrain tile of 2 x grid^2 triangles (grid 230: 105800) with a
// planar, non-overlapping UV layout. Prints both rays/s figures and the ratio baker/raw.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "bake/ao_bake.h"
#include "bake/ray_origin.h"
#include "bake/texel_raster.h"
#include "bench_blocks.h"

using namespace aobake;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

int main(int argc, char** argv) {
  int res = 1024, samples = 256, grid = 230;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--resolution")) res = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--samples")) samples = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--grid")) grid = std::atoi(argv[i + 1]);
  }
  BlockMesh mesh = terrain(grid);
  TexelRasterOptions ro;
  ro.width = ro.height = res;
  TexelMap texels = rasterizeTexels(mesh, ro);
  BlockScene scene(mesh, false);
  const float D = 1.0f;
  std::printf("block: %zu triangles, map %d x %d, %zu covered texels, %d samples, D = %g, %d threads\n",
              mesh.triangles.size(), res, res, texels.coveredTexels, samples, D, tbb::this_task_arena::max_concurrency());

  // Raw: the same rays, nothing else.
  std::vector<uint32_t> covered;
  for (size_t i = 0; i < texels.texels(); ++i)
    if (texels.covered[i]) covered.push_back(uint32_t(i));
  const float scale = scene.scale();
  double t0 = now();
  tbb::enumerable_thread_specific<uint64_t> hitsTls(0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, covered.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    uint64_t& hits = hitsTls.local();
    for (size_t k = r.begin(); k != r.end(); ++k) {
      uint32_t t = covered[k];
      uint32_t sb = texels.sampleBegin[t], sn = texels.sampleBegin[t + 1] - sb;
      uint32_t seed = aoTexelSeed(t, 0);
      for (int n = 0; n < samples; ++n) {
        const TexelSample& s = texels.samples[sb + uint32_t(n) % sn];
        glm::vec3 dir = aoRayDirection(s, uint32_t(n), seed);
        hits += traceRay(scene.handle(), ctx, offsetRayOrigin(s.p, s.ng, scale), dir, D).hit;
      }
    }
  });
  double rawSeconds = now() - t0;
  uint64_t rawHits = 0;
  for (uint64_t h : hitsTls) rawHits += h;
  const double rays = double(covered.size()) * samples;

  AoBakeOptions o;
  o.samples = samples;
  o.distance = D;
  t0 = now();
  AoBakeResult r = bakeAo(scene, texels, o);
  double bakeSeconds = now() - t0;
  uint64_t bakeHits = 0;
  for (uint32_t t : covered) bakeHits += uint64_t(std::lround((1.0 - r.visibility[t]) * samples));

  double rawRate = rays / rawSeconds, bakeRate = double(r.raysCast) / bakeSeconds;
  std::printf("raw Embree loop: %.0f rays in %.2f s: %.3g rays/s (hits %llu)\n", rays, rawSeconds, rawRate,
              (unsigned long long)rawHits);
  std::printf("aobake bakeAo:   %.0f rays in %.2f s: %.3g rays/s (hits %llu)\n", double(r.raysCast), bakeSeconds,
              bakeRate, (unsigned long long)bakeHits);
  std::printf("ratio baker/raw: %.3f\n", bakeRate / rawRate);
  return 0;
}
