// Benchmark: grid ray throughput against a bare Embree loop casting the same rays (same grid points,
// same directions, rtcIntersect1, TBB over points) in the same run.
//   bench_grid_bake [--points 32] [--samples 1024] [--grid 230]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "bake/grid_bake.h"
#include "bench_blocks.h"

using namespace aobake;

static double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

int main(int argc, char** argv) {
  int points = 32, samples = 1024, grid = 230;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--points")) points = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--samples")) samples = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--grid")) grid = std::atoi(argv[i + 1]);
  }
  BlockMesh mesh = terrain(grid);
  BlockScene scene(mesh, false);
  GridBakeOptions o;
  o.points = points;
  o.samples = samples;
  o.distance = 1.0f;
  AoGrid shape;
  shape.bounds = gridBounds(scene.bounds(), o.distance, o.margin);
  shape.res = gridResolution(shape.bounds.size(), points);
  const size_t N = shape.points();
  std::printf("block: %zu triangles, grid %d x %d x %d = %zu points, %d rays per point, D = %g, %d threads\n",
              mesh.triangles.size(), shape.res.x, shape.res.y, shape.res.z, N, samples, o.distance,
              tbb::this_task_arena::max_concurrency());
  double t0 = now();
  tbb::enumerable_thread_specific<uint64_t> hitsTls(0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 16), [&](const tbb::blocked_range<size_t>& r) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    uint64_t& hits = hitsTls.local();
    for (size_t idx = r.begin(); idx != r.end(); ++idx) {
      int i = int(idx % size_t(shape.res.x)), j = int((idx / size_t(shape.res.x)) % size_t(shape.res.y)),
          k = int(idx / (size_t(shape.res.x) * size_t(shape.res.y)));
      glm::vec3 p(shape.position(i, j, k));
      uint32_t seed = gridPointSeed(idx, 0);
      for (int s = 0; s < samples; ++s) hits += traceRay(scene.handle(), ctx, p, gridRayDirection(uint32_t(s), seed), o.distance).hit;
    }
  });
  double rawSeconds = now() - t0;
  t0 = now();
  GridBakeResult g = bakeGrid(scene, o);
  double bakeSeconds = now() - t0;
  double rays = double(N) * samples;
  std::printf("raw Embree loop: %.0f rays in %.2f s: %.3g rays/s\n", rays, rawSeconds, rays / rawSeconds);
  std::printf("aobake bakeGrid: %.0f rays in %.2f s: %.3g rays/s (interior filled %zu, Am %.4f)\n", double(g.rays),
              bakeSeconds, double(g.rays) / bakeSeconds, g.interiorFilled, g.grid.Am);
  std::printf("ratio grid/raw: %.3f\n", (double(g.rays) / bakeSeconds) / (rays / rawSeconds));
  return 0;
}
