#include "bake/runtime/ao_grid.h"
#include "bake/runtime/float_lanes.h"

#include <algorithm>
#include <cmath>

namespace aobake {

glm::ivec3 gridResolution(const glm::vec3& size, int points) {
  float m = std::max(size.x, std::max(size.y, size.z));
  glm::ivec3 r;
  for (int a = 0; a < 3; ++a)
    r[a] = m > 0 ? std::max(2, int(std::lround(double(points - 1) * size[a] / m)) + 1) : 2;
  return r;
}

glm::dvec3 AoGrid::position(int i, int j, int k) const {
  glm::dvec3 lo(bounds.lo), hi(bounds.hi), f(0.0);
  const int idx[3] = {i, j, k};
  for (int a = 0; a < 3; ++a) f[a] = res[a] > 1 ? double(idx[a]) / double(res[a] - 1) : 0.0;
  return lo + f * (hi - lo);
}

glm::dmat4 AoGrid::modelToGrid() const {
  glm::dvec3 lo(bounds.lo), s(bounds.hi - bounds.lo);
  glm::dmat4 m(1.0);
  for (int a = 0; a < 3; ++a) {
    double inv = s[a] > 0 ? 1.0 / s[a] : 0.0;
    m[a][a] = inv;
    m[3][a] = -lo[a] * inv;
  }
  return m;
}

bool AoGrid::contains(const glm::dvec3& p) const {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= double(bounds.lo[a]) && p[a] <= double(bounds.hi[a]))) return false;
  return true;
}

namespace {

// The cell of a lookup at p: its lowest corner and the fractions along each axis.
struct Cell {
  int i0[3];
  double t[3];
};

Cell cellAt(const AoGrid& g, const glm::dvec3& p) {
  Cell c;
  for (int a = 0; a < 3; ++a) {
    double ext = double(g.bounds.hi[a]) - double(g.bounds.lo[a]);
    double u = (g.res[a] > 1 && ext > 0) ? (p[a] - double(g.bounds.lo[a])) / ext * double(g.res[a] - 1) : 0.0;
    u = std::clamp(u, 0.0, double(std::max(0, g.res[a] - 1)));
    int f = std::min(int(std::floor(u)), std::max(0, g.res[a] - 2));
    c.i0[a] = f;
    c.t[a] = g.res[a] > 1 ? u - f : 0.0;
  }
  return c;
}

// Corner k (bit a of k = +1 along axis a) of a cell: its grid index and trilinear weight.
size_t cornerIndex(const AoGrid& g, const Cell& c, int k, double& w, int ii[3]) {
  w = 1.0;
  for (int a = 0; a < 3; ++a) {
    int bit = (k >> a) & 1;
    ii[a] = std::min(c.i0[a] + bit, g.res[a] - 1);
    w *= bit ? c.t[a] : 1.0 - c.t[a];
  }
  return g.index(ii[0], ii[1], ii[2]);
}

// One pass over the 8 corners of a cell for the tangent-plane-aware lookup: the plain sample's sums
// (trilinear weights at x) and the plane sample's (weights at y, only the corners on or in front of the
// receiver's tangent plane through p with normal n). x and y must lie in one cell (false otherwise: the
// caller makes one pass for each). Corners inside a third instance (owner, see samplePlane) are skipped.
struct CornerSums {  // every field is set by a pass (no initializers: two are made per lookup)
  float allA, allW, planeW, frontA, frontW;  // float, as they were summed
  glm::vec3 allD, frontD;
  bool facing;  // an interior corner (filled, no direction) with weight in front of the plane
};

using F4 = FloatLanes;

// The corner loops unrolled (8 corners: every index and weight known at compile time).
#if defined(__clang__)
#define AOBAKE_UNROLL_8 _Pragma("clang loop unroll(full)")
#elif defined(__GNUC__)
#define AOBAKE_UNROLL_8 _Pragma("GCC unroll 8")
#else
#define AOBAKE_UNROLL_8
#endif

// A pass's sums into s. allW and planeW only matter with owners (without, the weights sum to 1 and are
// not divided by). An interior point (filled, no direction) in front (front[3] > 0): the receiver faces the
// neighbour's solid nearer than a grid cell, where only the plain lookup keeps the occlusion of the side it
// faces.
inline void storeSums(const F4& all, const F4& front, float allW, float planeW, float frontW, float frontA, CornerSums& s) {
  s.allA = all[0], s.frontA = frontA, s.frontW = frontW;
  s.allW = allW, s.planeW = planeW;
  s.allD = glm::vec3(all[1], all[2], all[3]);
  s.frontD = glm::vec3(front[0], front[1], front[2]);
  s.facing = front[3] > 0.0f;
}

// The pass for two points x != y (an offset lookup's plain and plane samples) when they share a cell
// (false otherwise), per owner case. One point goes through cornerSumsCached.
template <bool kOwner>
bool cornerSumsFor(const GridFrame& F, const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& p,
                   const glm::dvec3& n, const uint8_t* owner, uint8_t self, CornerSums& s) {
  // Per axis: the two corners' weights, grid index offsets and offsets from p along n (a one-point axis
  // has one corner, which sits at p).
  double wx[3][2], wy[3][2], da[3][2];
  size_t off[3][2];
  for (int a = 0; a < 3; ++a) {
    if (F.multi[a]) {
      // u >= 0 after the clamp, so the conversion to int is the floor.
      const double ux = std::clamp((x[a] - F.lo[a]) * F.scale[a], 0.0, F.last[a]);
      const double uy = std::clamp((y[a] - F.lo[a]) * F.scale[a], 0.0, F.last[a]);
      const int f = std::min(int(uy), F.lastCell[a]);
      if (std::min(int(ux), F.lastCell[a]) != f) return false;
      wx[a][0] = 1.0 - (ux - f), wx[a][1] = ux - f;
      wy[a][0] = 1.0 - (uy - f), wy[a][1] = uy - f;
      off[a][0] = size_t(f) * F.stride[a], off[a][1] = off[a][0] + F.stride[a];
      da[a][0] = (F.lo[a] + double(f) * F.h[a] - p[a]) * n[a], da[a][1] = (F.lo[a] + double(f + 1) * F.h[a] - p[a]) * n[a];
    } else {
      wx[a][0] = wy[a][0] = 1.0, wx[a][1] = wy[a][1] = 0.0;
      off[a][0] = off[a][1] = 0;
      da[a][0] = da[a][1] = 0.0;
    }
  }
  // Corner k = b0 + 2 b1 + 4 b2 (bit a = +1 along axis a), in that order. Its test against the
  // receiver's tangent plane runs in double (exact to the tolerance), its weights and sums in float: the
  // lanes of one vector hold A and d (or A d and the interior flag) of a packed point, so a corner is
  // two multiply-adds; the order is fixed, so the result is the same for any thread count. A corner
  // left out (inside a third instance; behind the plane, for the plane sample, unless its direction
  // points towards the receiver) has weight 0.
  const float* P = F.packed.data();
  const float nf[3] = {float(n[0]), float(n[1]), float(n[2])};
  // The x and y axes' four corner pairs first (l = b0 + 2 b1): weights, offsets along n, indices.
  // The weights go to float here (the z axis's too), so each corner's is one float product.
  float wXY[4], vXY[4], wZ[2] = {float(wx[2][0]), float(wx[2][1])}, vZ[2] = {float(wy[2][0]), float(wy[2][1])};
  double daXY[4];
  size_t offXY[4];
  for (int l = 0; l < 4; ++l) {
    const int b0 = l & 1, b1 = l >> 1;
    wXY[l] = float(wx[0][b0] * wx[1][b1]), vXY[l] = float(wy[0][b0] * wy[1][b1]);
    daXY[l] = da[0][b0] + da[1][b1], offXY[l] = off[0][b0] + off[1][b1];
  }
  F4 all{}, front{};
  float allW = 0.0f, planeW = 0.0f, frontW = 0.0f, frontA = 0.0f;
  AOBAKE_UNROLL_8
  for (int k = 0; k < 8; ++k) {
    const int l = k & 3, b2 = k >> 2;
    const size_t idx = offXY[l] + off[2][b2];
    float w = wXY[l] * wZ[b2], v = vXY[l] * vZ[b2];
    if constexpr (kOwner) {
      const uint8_t o = owner[idx];
      if (o != 0 && o != self) w = v = 0.0f;  // inside a third instance
      allW += w, planeW += v;
    }
    const float* q = P + 8 * idx;
    // Behind the plane, a corner still counts when its occluded direction points into the receiver's
    // half-space (within 60 degrees of n): what it sees lies in front of the receiver.
    float vf = v;
    if (!(daXY[l] + da[2][b2] >= F.tolerance)) {
      const float towards = q[1] * nf[0] + q[2] * nf[1] + q[3] * nf[2];
      if (!(towards >= 0.5f)) vf = 0.0f;
    }
    all = all + loadLanes<F4>(q) * w;
    front = front + loadLanes<F4>(q + 4) * vf;
    frontW += vf, frontA += vf * q[0];
  }
  storeSums(all, front, allW, planeW, frontW, frontA, s);
  return true;
}

// The pass for one point x (its plain and plane samples, with the plane through p), corners in the order
// above, with what the cell and normal share kept in `cache` (refilled on a miss: the same values either way).
template <bool kOwner, bool kAllMulti>
[[gnu::always_inline]] inline void cornerSumsCached(const GridFrame& F, const glm::dvec3& x, const glm::dvec3& p, const glm::dvec3& n,
                      const uint8_t* owner, uint8_t self, PlaneLookupCache& cache, CornerSums& s) {
  double w[3][2], u[3];
  int f[3];
  for (int a = 0; a < 3; ++a) {
    if (kAllMulti || F.multi[a]) {
      u[a] = std::clamp((x[a] - F.lo[a]) * F.scale[a], 0.0, F.last[a]);
      f[a] = std::min(int(u[a]), F.lastCell[a]);
    } else {
      u[a] = 0.0, f[a] = 0;
    }
  }
  if (cache.frame != &F || cache.owner != owner || cache.self != self || cache.cell[0] != f[0] || cache.cell[1] != f[1] ||
      cache.cell[2] != f[2] || !(cache.n[0] == n[0] && cache.n[1] == n[1] && cache.n[2] == n[2])) {
    cache.frame = &F, cache.owner = owner, cache.self = self;
    size_t off[3][2];
    for (int a = 0; a < 3; ++a) {
      cache.cell[a] = f[a], cache.n[a] = n[a];
      if (kAllMulti || F.multi[a]) {
        off[a][0] = size_t(f[a]) * F.stride[a], off[a][1] = off[a][0] + F.stride[a];
        cache.cornerAt[a][0] = F.lo[a] + double(f[a]) * F.h[a], cache.cornerAt[a][1] = F.lo[a] + double(f[a] + 1) * F.h[a];
      } else {
        off[a][0] = off[a][1] = 0;
        cache.cornerAt[a][0] = cache.cornerAt[a][1] = 0.0;
      }
    }
    const float nf[3] = {float(n[0]), float(n[1]), float(n[2])};
    cache.kept = cache.towards = 0;
    for (int k = 0; k < 8; ++k) {
      const size_t idx = off[0][k & 1] + off[1][(k >> 1) & 1] + off[2][k >> 2];
      const float* q = F.packed.data() + 8 * idx;
      cache.corner[k] = q;
      if (!kOwner || owner[idx] == 0 || owner[idx] == self) cache.kept |= uint8_t(1u << k);
      if (q[1] * nf[0] + q[2] * nf[1] + q[3] * nf[2] >= 0.5f) cache.towards |= uint8_t(1u << k);
    }
  }
  double da[3][2];
  for (int a = 0; a < 3; ++a) {
    if (kAllMulti || F.multi[a]) {
      w[a][0] = 1.0 - (u[a] - f[a]), w[a][1] = u[a] - f[a];
      da[a][0] = (cache.cornerAt[a][0] - p[a]) * n[a], da[a][1] = (cache.cornerAt[a][1] - p[a]) * n[a];
    } else {
      w[a][0] = 1.0, w[a][1] = 0.0;
      da[a][0] = da[a][1] = 0.0;
    }
  }
  float wXY[4], wZ[2] = {float(w[2][0]), float(w[2][1])};
  double daXY[4];
  for (int l = 0; l < 4; ++l) {
    const int b0 = l & 1, b1 = l >> 1;
    wXY[l] = float(w[0][b0] * w[1][b1]);
    daXY[l] = da[0][b0] + da[1][b1];
  }
  F4 all{}, front{};
  float allW = 0.0f, frontW = 0.0f, frontA = 0.0f;
  const unsigned kept = cache.kept, towards = cache.towards;
  AOBAKE_UNROLL_8
  for (int k = 0; k < 8; ++k) {
    const int l = k & 3, b2 = k >> 2;
    float w1 = wXY[l] * wZ[b2];
    if constexpr (kOwner) {
      if (!((kept >> k) & 1u)) w1 = 0.0f;  // inside a third instance
      allW += w1;
    }
    const float* q = cache.corner[k];
    float vf = w1;
    if (!(daXY[l] + da[2][b2] >= F.tolerance) && !((towards >> k) & 1u)) vf = 0.0f;
    all = all + loadLanes<F4>(q) * w1;
    front = front + loadLanes<F4>(q + 4) * vf;
    frontW += vf, frontA += vf * q[0];
  }
  storeSums(all, front, allW, allW, frontW, frontA, s);
}

// A sum of corner directions made unit, in float (the sums were made in float), or 0 when it is
// shorter than 1e-12.
glm::vec3 unitOrZero(const glm::vec3& v) {
  const float l2 = glm::dot(v, v);
  return l2 > 1e-24f ? v * (1.0f / std::sqrt(l2)) : glm::vec3(0.0f);
}

// cornerSumsCached for grid F and `owner`. Grids have at least two points along every axis
// (gridResolution), so that case has no branches.
[[gnu::always_inline]] inline void cornerSumsAt(const GridFrame& F, const glm::dvec3& x, const glm::dvec3& p, const glm::dvec3& n,
                                               const uint8_t* owner, uint8_t self, PlaneLookupCache& cache, CornerSums& s) {
  const bool allMulti = F.multi[0] && F.multi[1] && F.multi[2];
  if (owner) allMulti ? cornerSumsCached<true, true>(F, x, p, n, owner, self, cache, s)
                      : cornerSumsCached<true, false>(F, x, p, n, owner, self, cache, s);
  else allMulti ? cornerSumsCached<false, true>(F, x, p, n, owner, self, cache, s)
                : cornerSumsCached<false, false>(F, x, p, n, owner, self, cache, s);
}

// The same, out of line: for the offset lookups' two passes when the points lie in two cells (rare).
[[gnu::noinline]] void cornerSumsApart(const GridFrame& F, const glm::dvec3& x, const glm::dvec3& p, const glm::dvec3& n,
                                       const uint8_t* owner, uint8_t self, PlaneLookupCache& cache, CornerSums& s) {
  cornerSumsAt(F, x, p, n, owner, self, cache, s);
}

}  // namespace

GridFrame::GridFrame(const AoGrid& g) {
  double hmin = 0.0;
  for (int a = 0; a < 3; ++a) {
    lo[a] = double(g.bounds.lo[a]), hi[a] = double(g.bounds.hi[a]);
    const double ext = hi[a] - lo[a];
    stride[a] = a == 0 ? 1 : a == 1 ? size_t(g.res.x) : size_t(g.res.x) * size_t(g.res.y);
    multi[a] = g.res[a] > 1 && ext > 0;
    last[a] = multi[a] ? double(g.res[a] - 1) : 0.0;
    lastCell[a] = multi[a] ? g.res[a] - 2 : 0;
    scale[a] = multi[a] ? last[a] / ext : 0.0;
    h[a] = multi[a] ? ext / last[a] : 0.0;
    if (multi[a]) hmin = hmin == 0.0 ? h[a] : std::min(hmin, h[a]);
  }
  tolerance = -1e-6 * hmin;
  Box3 box;
  hasBlockBox = g.blockBox(box);
  for (int a = 0; a < 3; ++a) {
    blockCentre[a] = hasBlockBox ? 0.5 * (double(box.lo[a]) + double(box.hi[a])) : 0.0;
    blockHalf[a] = hasBlockBox ? 0.5 * (double(box.hi[a]) - double(box.lo[a])) : 0.0;
  }
  packed.resize(8 * g.points());
  for (size_t i = 0; i < g.points(); ++i) {
    const float A = g.A[i];
    const glm::vec3 d = g.hasDirection ? g.d[i] : glm::vec3(0.0f);
    const bool interior = g.hasDirection && A > 0.0f && d == glm::vec3(0.0f);
    float* q = &packed[8 * i];
    q[0] = A, q[1] = d.x, q[2] = d.y, q[3] = d.z;
    q[4] = A * d.x, q[5] = A * d.y, q[6] = A * d.z, q[7] = interior ? 1.0f : 0.0f;
  }
}

bool AoGrid::blockBox(Box3& b) const {
  if (!std::isfinite(distance) || !(distance >= 0.0f)) return false;
  // Grown back by a relative 1e-6 against the rounding of the float box: never smaller than the block's.
  for (int a = 0; a < 3; ++a) {
    const float slack = 1e-6f * (distance + std::max(std::fabs(bounds.lo[a]), std::fabs(bounds.hi[a])));
    const float lo = bounds.lo[a] + distance - slack, hi = bounds.hi[a] - distance + slack;
    if (!(lo <= hi)) return false;
    b.lo[a] = lo, b.hi[a] = hi;
  }
  return true;
}

double AoGrid::minSpacing() const {
  double h = 0.0;
  for (int a = 0; a < 3; ++a)
    if (res[a] > 1) {
      double s = (double(bounds.hi[a]) - double(bounds.lo[a])) / double(res[a] - 1);
      if (s > 0 && (h == 0.0 || s < h)) h = s;
    }
  return h;
}

bool AoGrid::sample(const glm::dvec3& p, float& outA, glm::vec3& outD) const {
  outA = 0.0f;
  outD = glm::vec3(0.0f);
  if (points() == 0 || !contains(p)) return false;
  const Cell cell = cellAt(*this, p);
  double acc = 0.0;
  glm::dvec3 dacc(0.0);
  for (int c = 0; c < 8; ++c) {
    int ii[3];
    double w;
    const size_t idx = cornerIndex(*this, cell, c, w, ii);
    if (w == 0.0) continue;
    acc += w * double(A[idx]);
    if (hasDirection) dacc += w * glm::dvec3(d[idx]);
  }
  outA = float(acc);
  double len = glm::length(dacc);
  if (hasDirection && len > 1e-12) outD = glm::vec3(dacc / len);
  return true;
}

PlaneLookup AoGrid::samplePlane(const glm::dvec3& p, const glm::dvec3& n, double offset, GridSample& plane,
                                GridSample& plain, const uint8_t* owner, uint8_t self) const {
  return samplePlane(GridFrame(*this), p, n, offset, plane, plain, owner, self);
}

namespace {
// A lookup for a caller without a cache: with one of its own, whose every lookup misses (out of line, so
// that the common call's frame does not carry it).
[[gnu::noinline]] PlaneLookup samplePlaneOnce(const AoGrid& g, const GridFrame& F, const glm::dvec3& p, const glm::dvec3& n,
                                              double offset, GridSample& plane, GridSample& plain, const uint8_t* owner,
                                              uint8_t self) {
  PlaneLookupCache local;
  return g.samplePlane(F, p, n, offset, plane, plain, owner, self, &local);
}
}  // namespace

PlaneLookup AoGrid::samplePlane(const GridFrame& F, const glm::dvec3& p, const glm::dvec3& n, double offset,
                                GridSample& plane, GridSample& plain, const uint8_t* owner, uint8_t self,
                                PlaneLookupCache* cache) const {
  if (!cache) return samplePlaneOnce(*this, F, p, n, offset, plane, plain, owner, self);
  plane = plain = GridSample{};
  if (F.packed.empty()) return PlaneLookup::Outside;  // no grid points (the frame packs 8 floats per point)
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= F.lo[a] && p[a] <= F.hi[a])) return PlaneLookup::Outside;
  glm::dvec3 q = p;
  if (offset != 0.0 && std::isfinite(offset))
    for (int a = 0; a < 3; ++a) q[a] = std::clamp(p[a] + offset * n[a], F.lo[a], F.hi[a]);
  // The plain sample at p and the plane sample at q: one pass when they share a cell (always without an
  // offset, and for most lookups with one below a cell), else one pass each.
  CornerSums at, other;
  const CornerSums* atQ = &at;
  if (q == p) {
    cornerSumsAt(F, p, p, n, owner, self, *cache, at);
  } else if (!(owner ? cornerSumsFor<true>(F, p, q, p, n, owner, self, at) : cornerSumsFor<false>(F, p, q, p, n, owner, self, at))) {
    cornerSumsApart(F, p, p, n, owner, self, *cache, at);
    cornerSumsApart(F, q, p, n, owner, self, *cache, other);
    atQ = &other;
  }
  if (owner && (!(at.allW > 0.0f) || !(atQ->planeW > 0.0f))) return samplePlane(F, p, n, offset, plane, plain, nullptr, 0, cache);
  // Float quotients: the same bits as the quotient of the float sums in double rounded to float (double
  // has more than twice float's digits, so that double rounding is exact).
  plain.A = owner ? at.allA / at.allW : at.allA;
  if (hasDirection) plain.d = unitOrZero(at.allD);
  if (atQ->facing) return PlaneLookup::Facing;
  if (!(atQ->frontW > 0.0f)) return PlaneLookup::NoCornerInFront;
  plane.A = atQ->frontA / atQ->frontW;
  if (hasDirection) plane.d = unitOrZero(atQ->frontD);
  return PlaneLookup::Plane;
}

}  // namespace aobake
