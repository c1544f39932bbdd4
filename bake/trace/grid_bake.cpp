// Grid bake: see grid_bake.h. Points are traced in fixed chunks by TBB; each point's rays depend only on
// its index and the seed, and the fill runs in deterministic waves, so grids are bit-identical for any
// thread count.
#include "bake/trace/grid_bake.h"

#include "bake/trace/direction_batch.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "bake/runtime/errors.h"
#include "bake/trace/sampler.h"

namespace aobake {

Box3 gridBounds(const Box3& block, float distance, float margin) {
  float grow = std::isfinite(distance) ? distance : margin * std::max(block.maxExtent(), 1e-30f);
  Box3 b;
  b.lo = block.lo - glm::vec3(grow);
  b.hi = block.hi + glm::vec3(grow);
  return b;
}

namespace {

struct PointTrace {
  uint32_t hits = 0, back = 0, probed = 0;
  glm::dvec3 dirSum{0.0};
  float surface = INFINITY;  // the smallest distance from the point to the plane of a probe ray's hit
  glm::vec3 surfaceNormal{0.0f};  // that hit triangle's normal
};

// A grid point's rays, 16 at a time. The first `probes` find their closest hit (which tells a back face:
// the point is inside the block's solid); the rest are occlusion rays.
PointTrace tracePoint(const BlockScene& scene, RTCIntersectContext& ctx, RayPacket16& packet, const glm::vec3& p,
                      uint32_t seed, int samples, float tfar, int probes) {
  PointTrace t;
  const uint32_t total = uint32_t(samples), nProbes = uint32_t(std::max(0, probes));
  for (uint32_t k = 0; k < total;) {
    const bool probe = k < nProbes;
    const uint32_t m = std::min({16u, total - k, probe ? nProbes - k : 16u});
    gridRayDirections(k, m, seed, packet.rh.ray.dir_x, packet.rh.ray.dir_y, packet.rh.ray.dir_z);
    packet.fill(p, m, tfar);
    if (probe) {
      packet.intersect(scene.handle(), ctx);
      for (uint32_t q = 0; q < m; ++q) {
        const Hit h = packet.hit(q);
        if (!h.hit) continue;
        ++t.hits;
        t.back += scene.isBackface(h.prim, packet.dir(q));
        const float dist = h.t * std::fabs(glm::dot(packet.dir(q), scene.triNormal(h.prim)));
        if (dist < t.surface) t.surface = dist, t.surfaceNormal = scene.triNormal(h.prim);
        t.dirSum += glm::dvec3(packet.dir(q));
      }
      t.probed += m;
    } else {
      packet.occluded(scene.handle(), ctx);
      for (uint32_t q = 0; q < m; ++q)
        if (packet.occluded(q)) ++t.hits, t.dirSum += glm::dvec3(packet.dir(q));
    }
    k += m;
  }
  return t;
}

// A point nearer than kOnSurface cells to the plane of a probe ray's hit lies on that face; it is traced
// again kSurfaceStep cells in front of it (far above float rounding of the positions, far below a cell).
constexpr double kOnSurface = 1e-4, kSurfaceStep = 1e-3;

// Most of the probe rays hit back faces, or every ray hits: the point lies inside the block's solid.
bool isInterior(const PointTrace& t, int samples) {
  return (t.probed > 0 && 2 * t.back > t.probed) || t.hits == uint32_t(samples);
}

bool isBorder(const glm::ivec3& r, int i, int j, int k) {
  return i == 0 || j == 0 || k == 0 || i == r.x - 1 || j == r.y - 1 || k == r.z - 1;
}

// Estimated Am of a grid with margin m: a coarse probe of its border (6 faces x 5 x 5 points).
double probeBorder(const BlockScene& scene, const GridBakeOptions& opt, float margin) {
  Box3 b = gridBounds(scene.bounds(), opt.distance, margin);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RayPacket16 packet;
  double am = 0;
  const int n = 5, samples = 256;
  uint32_t counter = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int u = 0; u < n; ++u)
        for (int v = 0; v < n; ++v) {
          glm::vec3 f;
          f[axis] = float(side);
          f[(axis + 1) % 3] = float(u) / (n - 1);
          f[(axis + 2) % 3] = float(v) / (n - 1);
          glm::vec3 p = b.lo + f * (b.hi - b.lo);
          PointTrace t = tracePoint(scene, ctx, packet, p, seedFor(counter++, opt.seed, 3), samples, opt.distance, 0);
          am = std::max(am, double(t.hits) / samples);
        }
  return am;
}

}  // namespace

GridBakeResult bakeGrid(const BlockScene& scene, const GridBakeOptions& opt, const ProgressFn& progress) {
  auto t0 = std::chrono::steady_clock::now();
  GridBakeResult r;
  AoGrid& g = r.grid;
  g.bounds = gridBounds(scene.bounds(), opt.distance, opt.margin);
  if (g.bounds.empty())
    throw InputError("--grid-margin " + std::to_string(opt.margin) + " shrinks the grid box to nothing");
  g.res = gridResolution(g.bounds.size(), std::max(2, opt.points));
  g.distance = opt.distance;
  g.raysPerPoint = opt.samples;
  g.hasDirection = opt.direction;
  const size_t N = g.points();
  g.A.assign(N, 0.0f);
  if (g.hasDirection) g.d.assign(N, glm::vec3(0.0f));
  r.rawA.assign(N, 0.0f);
  if (g.hasDirection) r.rawD.assign(N, glm::vec3(0.0f));
  r.interior.assign(N, 0);
  const float tfar = opt.distance;
  const int samples = std::max(1, opt.samples);

  double spacing = INFINITY;
  for (int a = 0; a < 3; ++a)
    if (g.res[a] > 1) spacing = std::min(spacing, double(g.bounds.hi[a] - g.bounds.lo[a]) / double(g.res[a] - 1));
  if (!std::isfinite(spacing)) spacing = 0.0;
  r.onSurface.assign(N, 0);
  ProgressTracker tracker(progress, "grid", N);
  std::atomic<size_t> farPoints{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 16), [&](const tbb::blocked_range<size_t>& range) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RayPacket16 packet;
    size_t far = 0;
    for (size_t idx = range.begin(); idx != range.end(); ++idx) {
      int i = int(idx % size_t(g.res.x)), j = int((idx / size_t(g.res.x)) % size_t(g.res.y)),
          k = int(idx / (size_t(g.res.x) * size_t(g.res.y)));
      glm::vec3 p(g.position(i, j, k));
      if (beyondReach(p, scene.bounds(), tfar)) {  // A = 0, no direction, not interior: as set above
        ++far;
        continue;
      }
      PointTrace t = tracePoint(scene, ctx, packet, p, gridPointSeed(idx, opt.seed), samples, tfar, opt.insideProbes);
      // A point on one of the block's faces (a face on a grid plane: a slab's top at y = 0) is found
      // interior (its rays start on the surface, or float rounding put it just inside) and would be
      // filled with its neighbours' mean, though receivers flush with the face beside the block need the
      // open side's value there. When just behind the face is inside the solid (its probe rays say so),
      // the point is traced again from kSurfaceStep cells in front of the face (along its normal). A point
      // on a sheet (a quad: open on both sides) has no one open side: it takes the mean A of both sides
      // and no direction.
      if (t.surface < float(kOnSurface * spacing) && isInterior(t, samples)) {
        const glm::vec3 step = float(kSurfaceStep * spacing) * t.surfaceNormal;
        const uint32_t seed = gridPointSeed(idx, opt.seed);
        const int probes = std::min(samples, std::max(1, opt.insideProbes));
        const bool solid = isInterior(tracePoint(scene, ctx, packet, p - step, seed, probes, tfar, probes), probes);
        t = tracePoint(scene, ctx, packet, p + step, seed, samples, tfar, opt.insideProbes);
        r.onSurface[idx] = solid ? 1 : 2;
        if (!solid) {
          const PointTrace b = tracePoint(scene, ctx, packet, p - step, seed, samples, tfar, opt.insideProbes);
          r.rawA[idx] = g.A[idx] = float(double(t.hits + b.hits) / double(2 * samples));
          r.interior[idx] = 0;  // and d stays zero
          continue;
        }
      }
      float a = float(double(t.hits) / double(samples));
      r.rawA[idx] = a;
      g.A[idx] = a;
      double len = glm::length(t.dirSum);
      if (g.hasDirection && len > 0) g.d[idx] = r.rawD[idx] = glm::vec3(t.dirSum / len);
      r.interior[idx] = isInterior(t, samples) ? 1 : 0;
    }
    farPoints += far;
    tracker.add(range.size());
  });
  checkEmbree("tracing the grid's rays");
  for (uint8_t s : r.onSurface) r.surfacePoints += s == 1, r.sheetPoints += s == 2;
  r.farPoints = farPoints;
  // Points on a face are traced again (and probed behind it), points on a sheet on both sides.
  r.rays = uint64_t(N - r.farPoints + r.surfacePoints + 2 * r.sheetPoints) * uint64_t(samples) +
           uint64_t(r.surfacePoints + r.sheetPoints) * uint64_t(std::min(samples, std::max(1, opt.insideProbes)));

  // Interior fill, in waves: every unknown point with known face neighbours takes the mean of their A;
  // all points of a wave are computed from the previous wave's values. A filled point's d is zero ("no
  // direction"): inside a thin wall the open neighbours' directions point opposite ways and their mean is
  // meaningless (it came out straight up or down), whereas a zero vector drops out of the trilinear
  // lookup's normalized sum, so a receiver next to the wall takes its direction from the open side.
  std::vector<uint8_t> known(N);
  for (size_t i = 0; i < N; ++i) known[i] = !r.interior[i];
  const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (;;) {
    std::vector<std::pair<size_t, float>> wave;
    for (int k = 0; k < g.res.z; ++k)
      for (int j = 0; j < g.res.y; ++j)
        for (int i = 0; i < g.res.x; ++i) {
          size_t idx = g.index(i, j, k);
          if (known[idx]) continue;
          double sa = 0;
          int n = 0;
          for (const auto& o : off) {
            int a = i + o[0], b = j + o[1], c = k + o[2];
            if (a < 0 || b < 0 || c < 0 || a >= g.res.x || b >= g.res.y || c >= g.res.z) continue;
            size_t nb = g.index(a, b, c);
            if (!known[nb]) continue;
            sa += g.A[nb];
            ++n;
          }
          if (n == 0) continue;
          wave.push_back({idx, float(sa / n)});
        }
    if (wave.empty()) break;
    for (const auto& [idx, a] : wave) {
      g.A[idx] = a;
      if (g.hasDirection) g.d[idx] = glm::vec3(0.0f);
      known[idx] = 1;
      ++r.interiorFilled;
    }
  }

  // Border renormalization.
  double am = 0;
  for (int k = 0; k < g.res.z; ++k)
    for (int j = 0; j < g.res.y; ++j)
      for (int i = 0; i < g.res.x; ++i)
        if (isBorder(g.res, i, j, k)) am = std::max(am, double(g.A[g.index(i, j, k)]));
  g.Am = float(am);
  if (1.0 - am < opt.amLimit) {
    char msg[512];
    if (std::isfinite(opt.distance)) {
      std::snprintf(msg, sizeof msg,
                    "the grid's border is almost fully occluded (Am = %.6f, the largest A on the border), so border "
                    "renormalization would divide by 1 - Am = %.2g; the block's geometry reaches the grid box",
                    am, 1.0 - am);
      throw InputError(msg);
    }
    float m = std::max(2.0f * opt.margin, 0.0625f), found = -1;
    double est = 1;
    for (int tries = 0; tries < 10 && found < 0; ++tries, m *= 2) {
      est = probeBorder(scene, opt, m);
      if (est <= 0.5) found = m;
    }
    if (found > 0)
      std::snprintf(msg, sizeof msg,
                    "the grid is too tight: its border is almost fully occluded (Am = %.6f with --grid-margin %g), so "
                    "border renormalization would divide by 1 - Am = %.2g; use --grid-margin %g or more (a probe of "
                    "that border estimates Am = %.2f)",
                    am, double(opt.margin), 1.0 - am, double(found), est);
    else
      std::snprintf(msg, sizeof msg,
                    "the grid is too tight: its border is almost fully occluded (Am = %.6f with --grid-margin %g) and "
                    "no margin up to %g brings it below 0.5; the block may enclose the grid (bake with a finite "
                    "--distance instead)",
                    am, double(opt.margin), double(m / 2));
    throw InputError(msg);
  }
  if (am > 0) {
    const double inv = 1.0 / (1.0 - am);
    for (size_t i = 0; i < N; ++i) {
      g.A[i] = float(std::max((double(g.A[i]) - am) * inv, 0.0));
      if (g.hasDirection && g.A[i] == 0.0f) g.d[i] = glm::vec3(0.0f);
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace aobake
