// Benchmark: the grid bake against a plain Embree loop written here, in the same run.
//   bench_grid_bake [--points 32] [--samples 256] [--n 320] [--distance 0.5] [--repeat 3] [--json]
// The block is the heightfield of bench_blocks.h. The plain loop builds its own Embree scene (default
// flags and build quality, no filter) and casts from every grid point within reach of the block (not
// farther than D from its box: the baker casts nothing from the others either) the same full-sphere Sobol
// rays as the baker (same count) with rtcOccluded1, TBB over points. The baker's time includes the interior fill
// and the border renormalization. Best of --repeat alternating runs each; prints both rays/s and the ratio.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "bake/trace/grid_bake.h"
#include "bench_blocks.h"

using namespace aobake;


int main(int argc, char** argv) {
  BenchArgs args;
  args.extra = 32, args.samples = 256;
  if (!parseBenchArgs(argc, argv, "bench_grid_bake", "points", args)) return 2;
  const int points = args.extra, samples = args.samples, n = args.n, repeat = args.repeat;
  const float D = args.distance;
  const bool json = args.json;
  const BlockMesh mesh = heightfield(n);
  BlockScene scene(mesh, false);
  const RTCScene plain = plainEmbreeScene(mesh);

  GridBakeOptions o;
  o.points = points;
  o.samples = samples;
  o.distance = D;
  AoGrid shape;
  shape.bounds = gridBounds(scene.bounds(), o.distance, o.margin);
  shape.res = gridResolution(shape.bounds.size(), points);
  const size_t N = shape.points();

  auto runPlain = [&]() {
    tbb::enumerable_thread_specific<uint64_t> hitsTls(0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 16), [&](const tbb::blocked_range<size_t>& r) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      uint64_t& hits = hitsTls.local();
      for (size_t idx = r.begin(); idx != r.end(); ++idx) {
        const int i = int(idx % size_t(shape.res.x)), j = int((idx / size_t(shape.res.x)) % size_t(shape.res.y)),
                  k = int(idx / (size_t(shape.res.x) * size_t(shape.res.y)));
        const glm::vec3 p(shape.position(i, j, k));
        if (beyondReach(p, scene.bounds(), D)) continue;  // the baker casts no ray from there either
        const uint32_t seed = gridPointSeed(idx, 0);
        for (int s = 0; s < samples; ++s) {
          const glm::vec3 dir = gridRayDirection(uint32_t(s), seed);
          hits += rayOccluded(plain, ctx, p, dir, D);
        }
      }
    });
    uint64_t h = 0;
    for (uint64_t v : hitsTls) h += v;
    return h;
  };

  double plainBest = 1e300, bakeBest = 1e300;
  uint64_t plainHits = 0, bakeHits = 0, bakeRays = 0;
  size_t filled = 0;
  for (int r = 0; r < repeat; ++r) {
    double t0 = benchNow();
    plainHits = runPlain();
    plainBest = std::min(plainBest, benchNow() - t0);
    t0 = benchNow();
    GridBakeResult g = bakeGrid(scene, o);
    bakeBest = std::min(bakeBest, benchNow() - t0);
    bakeRays = g.rays, filled = g.interiorFilled;
    bakeHits = 0;
    for (float a : g.rawA) bakeHits += uint64_t(std::lround(double(a) * samples));
  }
  rtcReleaseScene(plain);
  size_t reached = 0;  // the points within reach of the block (beyondReach), which both cast from
  for (int k = 0; k < shape.res.z; ++k)
    for (int j = 0; j < shape.res.y; ++j)
      for (int i = 0; i < shape.res.x; ++i) reached += !beyondReach(glm::vec3(shape.position(i, j, k)), scene.bounds(), D);
  const double rays = double(reached) * samples;
  const double plainRate = rays / plainBest, bakeRate = double(bakeRays) / bakeBest;
  const int threads = tbb::this_task_arena::max_concurrency();
  if (json) {
    std::printf("{\"bench\": \"grid\", \"triangles\": %zu, \"res\": [%d, %d, %d], \"points\": %zu, \"reached\": %zu, \"samples\": %d, "
                "\"distance\": %g, \"threads\": %d, \"repeat\": %d, \"plain\": {\"rays\": %.0f, \"seconds\": %.4f, "
                "\"raysPerSecond\": %.6g, \"hits\": %llu}, \"baker\": {\"rays\": %llu, \"seconds\": %.4f, "
                "\"raysPerSecond\": %.6g, \"hits\": %llu, \"interiorFilled\": %zu}, \"ratio\": %.4f}\n",
                mesh.triangles.size(), shape.res.x, shape.res.y, shape.res.z, N, reached, samples, double(D), threads, repeat,
                rays, plainBest, plainRate, (unsigned long long)plainHits, (unsigned long long)bakeRays, bakeBest,
                bakeRate, (unsigned long long)bakeHits, filled, bakeRate / plainRate);
    return 0;
  }
  std::printf("block: %zu triangles, grid %d x %d x %d = %zu points (%zu within reach), %d rays per point, D = %g, %d threads, best of %d\n",
              mesh.triangles.size(), shape.res.x, shape.res.y, shape.res.z, N, reached, samples, double(D), threads, repeat);
  std::printf("plain Embree loop: %.0f rays in %.3f s: %.3g rays/s (hits %llu)\n", rays, plainBest, plainRate,
              (unsigned long long)plainHits);
  std::printf("aobake bakeGrid:   %.0f rays in %.3f s: %.3g rays/s (hits %llu, interior filled %zu)\n", double(bakeRays),
              bakeBest, bakeRate, (unsigned long long)bakeHits, filled);
  std::printf("ratio grid/plain: %.3f\n", bakeRate / plainRate);
  return 0;
}
