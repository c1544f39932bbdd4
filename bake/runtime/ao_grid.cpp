#include "bake/runtime/ao_grid.h"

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

// The offset plane lookup when p and the offset point q fall in one grid cell (most lookups with offsets
// below a cell): one pass over the 8 corners gives the plain sample (weights at p) and the plane sample
// (weights at q), summed in the same order as the two separate passes, so the results are identical.
// Returns false (nothing set) when the cells differ, or when the owners leave a sample no corner (the
// two-pass lookup then handles it).
bool samplePlaneOneCell(const AoGrid& g, const glm::dvec3& p, const glm::dvec3& n, double offset,
                        GridSample& plane, GridSample& plain, const uint8_t* owner, uint8_t self,
                        PlaneLookup& how) {
  double wp[3][2], wq[3][2], da[3][2];
  size_t off[3][2];
  double hmin = 0.0;
  const size_t stride[3] = {1, size_t(g.res.x), size_t(g.res.x) * size_t(g.res.y)};
  for (int a = 0; a < 3; ++a) {
    const double lo = double(g.bounds.lo[a]), ext = double(g.bounds.hi[a]) - lo;
    if (g.res[a] > 1 && ext > 0) {
      const double h = ext / double(g.res[a] - 1);
      const double qa = std::clamp(p[a] + offset * n[a], lo, double(g.bounds.hi[a]));
      const double up = std::clamp((p[a] - lo) / ext * double(g.res[a] - 1), 0.0, double(g.res[a] - 1));
      const double uq = std::clamp((qa - lo) / ext * double(g.res[a] - 1), 0.0, double(g.res[a] - 1));
      const int fp = std::min(int(std::floor(up)), g.res[a] - 2), f = std::min(int(std::floor(uq)), g.res[a] - 2);
      if (fp != f) return false;
      wp[a][0] = 1.0 - (up - f), wp[a][1] = up - f;
      wq[a][0] = 1.0 - (uq - f), wq[a][1] = uq - f;
      off[a][0] = size_t(f) * stride[a], off[a][1] = size_t(f + 1) * stride[a];
      da[a][0] = (lo + double(f) * h - p[a]) * n[a], da[a][1] = (lo + double(f + 1) * h - p[a]) * n[a];
      hmin = hmin == 0.0 ? h : std::min(hmin, h);
    } else {
      wp[a][0] = wq[a][0] = 1.0, wp[a][1] = wq[a][1] = 0.0;
      off[a][0] = off[a][1] = 0;
      da[a][0] = da[a][1] = 0.0;
    }
  }
  const double tolerance = -1e-6 * hmin;
  double allA = 0.0, allW = 0.0, qW = 0.0, frontW = 0.0, frontA = 0.0;
  glm::dvec3 allD(0.0), frontD(0.0);
  bool facing = false;
  for (int k = 0; k < 8; ++k) {
    const int b0 = k & 1, b1 = (k >> 1) & 1, b2 = (k >> 2) & 1;
    const double w = wp[0][b0] * wp[1][b1] * wp[2][b2], v = wq[0][b0] * wq[1][b1] * wq[2][b2];
    if (!(w > 0.0) && !(v > 0.0)) continue;
    const size_t idx = off[0][b0] + off[1][b1] + off[2][b2];
    if (owner && owner[idx] != 0 && owner[idx] != self) continue;  // inside a third instance
    const double a = double(g.A[idx]);
    const glm::dvec3 dk = g.hasDirection ? glm::dvec3(g.d[idx]) : glm::dvec3(0.0);
    if (w > 0.0) allA += w * a, allW += w, allD += w * dk;
    if (!(v > 0.0)) continue;
    qW += v;
    if (da[0][b0] + da[1][b1] + da[2][b2] < tolerance) continue;  // behind the receiver's tangent plane
    if (g.hasDirection && a > 0.0 && dk == glm::dvec3(0.0)) facing = true;
    frontW += v;
    frontA += v * a;
    frontD += (v * a) * dk;
  }
  if (owner && (!(allW > 0.0) || !(qW > 0.0))) return false;
  plain.A = float(owner ? allA / allW : allA);
  double len = glm::length(allD);
  if (g.hasDirection && len > 1e-12) plain.d = glm::vec3(allD / len);
  if (facing) return how = PlaneLookup::Facing, true;
  if (!(frontW > 0.0)) return how = PlaneLookup::NoCornerInFront, true;
  plane.A = float(frontA / frontW);
  len = glm::length(frontD);
  if (g.hasDirection && len > 1e-12) plane.d = glm::vec3(frontD / len);
  return how = PlaneLookup::Plane, true;
}

}  // namespace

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
  plane = plain = GridSample{};
  if (points() == 0 || !contains(p)) return PlaneLookup::Outside;
  const bool offsetLookup = offset != 0.0 && std::isfinite(offset);
  PlaneLookup how;
  if (offsetLookup && samplePlaneOneCell(*this, p, n, offset, plane, plain, owner, self, how)) return how;
  if (offsetLookup) {  // the plain sample is taken at p itself, with the same corners left out
    GridSample atP;
    samplePlane(p, n, 0.0, atP, plain, owner, self);
  }
  glm::dvec3 q = p;
  if (offsetLookup)
    for (int a = 0; a < 3; ++a) q[a] = std::clamp(p[a] + offset * n[a], double(bounds.lo[a]), double(bounds.hi[a]));
  // Per axis: the two corners' trilinear weights, grid index offsets and offsets from p along n (one
  // pass over the 8 corners gives both samples; a one-point axis has one corner, which sits at p).
  double wa[3][2], da[3][2];
  size_t off[3][2];
  double hmin = 0.0;
  const size_t stride[3] = {1, size_t(res.x), size_t(res.x) * size_t(res.y)};
  for (int a = 0; a < 3; ++a) {
    const double lo = double(bounds.lo[a]), ext = double(bounds.hi[a]) - lo;
    if (res[a] > 1 && ext > 0) {
      const double h = ext / double(res[a] - 1);
      const double u = std::clamp((q[a] - lo) / ext * double(res[a] - 1), 0.0, double(res[a] - 1));
      const int f = std::min(int(std::floor(u)), res[a] - 2);
      const double t = u - f;
      wa[a][0] = 1.0 - t, wa[a][1] = t;
      off[a][0] = size_t(f) * stride[a], off[a][1] = size_t(f + 1) * stride[a];
      da[a][0] = (lo + double(f) * h - p[a]) * n[a], da[a][1] = (lo + double(f + 1) * h - p[a]) * n[a];
      hmin = hmin == 0.0 ? h : std::min(hmin, h);
    } else {
      wa[a][0] = 1.0, wa[a][1] = 0.0;
      off[a][0] = off[a][1] = 0;
      da[a][0] = da[a][1] = 0.0;
    }
  }
  const double tolerance = -1e-6 * hmin;
  double allA = 0.0, allW = 0.0, frontW = 0.0, frontA = 0.0;
  glm::dvec3 allD(0.0), frontD(0.0);
  bool facing = false;
  for (int k = 0; k < 8; ++k) {
    const int b0 = k & 1, b1 = (k >> 1) & 1, b2 = (k >> 2) & 1;
    const double w = wa[0][b0] * wa[1][b1] * wa[2][b2];
    if (!(w > 0.0)) continue;
    const size_t idx = off[0][b0] + off[1][b1] + off[2][b2];
    if (owner && owner[idx] != 0 && owner[idx] != self) continue;  // inside a third instance
    const double a = double(A[idx]);
    const glm::dvec3 dk = hasDirection ? glm::dvec3(d[idx]) : glm::dvec3(0.0);
    allA += w * a;
    allW += w;
    allD += w * dk;
    if (da[0][b0] + da[1][b1] + da[2][b2] < tolerance) continue;  // behind the receiver's tangent plane
    // An interior point (filled, no direction) in front: the receiver faces the neighbour's solid
    // nearer than a grid cell, where only the plain lookup keeps the occlusion of the side it faces.
    if (hasDirection && a > 0.0 && dk == glm::dvec3(0.0)) facing = true;
    frontW += w;
    frontA += w * a;
    frontD += (w * a) * dk;
  }
  if (owner && !(allW > 0.0)) return samplePlane(p, n, offset, plane, plain);
  if (!offsetLookup) {
    plain.A = float(owner ? allA / allW : allA);
    const double len = glm::length(allD);
    if (hasDirection && len > 1e-12) plain.d = glm::vec3(allD / len);
  }
  if (facing) return PlaneLookup::Facing;
  if (!(frontW > 0.0)) return PlaneLookup::NoCornerInFront;
  plane.A = float(frontA / frontW);
  const double len = glm::length(frontD);
  if (hasDirection && len > 1e-12) plane.d = glm::vec3(frontD / len);
  return PlaneLookup::Plane;
}

}  // namespace aobake
