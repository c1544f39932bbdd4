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

// One pass over the 8 corners of a cell for the tangent-plane-aware lookup: the plain sample's sums
// (trilinear weights at x) and the plane sample's (weights at y, only the corners on or in front of the
// receiver's tangent plane through p with normal n). x and y must lie in one cell (false otherwise: the
// caller makes one pass for each). Corners inside a third instance (owner, see samplePlane) are skipped.
struct CornerSums {
  double allA = 0.0, allW = 0.0, planeW = 0.0, frontA = 0.0, frontW = 0.0;
  glm::dvec3 allD{0.0}, frontD{0.0};
  bool facing = false;  // an interior corner (filled, no direction) with weight in front of the plane
};

bool cornerSums(const AoGrid& g, const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& p, const glm::dvec3& n,
                const uint8_t* owner, uint8_t self, CornerSums& s) {
  // Per axis: the two corners' weights, grid index offsets and offsets from p along n (a one-point axis
  // has one corner, which sits at p). Without an offset (x = y) the plane sample's weights are the plain's.
  const bool same = x == y;
  double wx[3][2], wy[3][2], da[3][2];
  size_t off[3][2];
  double hmin = 0.0;
  const size_t stride[3] = {1, size_t(g.res.x), size_t(g.res.x) * size_t(g.res.y)};
  for (int a = 0; a < 3; ++a) {
    const double lo = double(g.bounds.lo[a]), ext = double(g.bounds.hi[a]) - lo;
    if (g.res[a] > 1 && ext > 0) {
      const double h = ext / double(g.res[a] - 1), last = double(g.res[a] - 1);
      const double ux = std::clamp((x[a] - lo) / ext * last, 0.0, last);
      const double uy = same ? ux : std::clamp((y[a] - lo) / ext * last, 0.0, last);
      const int f = std::min(int(std::floor(uy)), g.res[a] - 2);
      if (!same && std::min(int(std::floor(ux)), g.res[a] - 2) != f) return false;
      wx[a][0] = 1.0 - (ux - f), wx[a][1] = ux - f;
      wy[a][0] = 1.0 - (uy - f), wy[a][1] = uy - f;
      off[a][0] = size_t(f) * stride[a], off[a][1] = size_t(f + 1) * stride[a];
      da[a][0] = (lo + double(f) * h - p[a]) * n[a], da[a][1] = (lo + double(f + 1) * h - p[a]) * n[a];
      hmin = hmin == 0.0 ? h : std::min(hmin, h);
    } else {
      wx[a][0] = wy[a][0] = 1.0, wx[a][1] = wy[a][1] = 0.0;
      off[a][0] = off[a][1] = 0;
      da[a][0] = da[a][1] = 0.0;
    }
  }
  const double tolerance = -1e-6 * hmin;
  const float* A = g.A.data();
  const glm::vec3* D = g.hasDirection ? g.d.data() : nullptr;
  bool facing = false;
  // No branches on the data: a corner left out (inside a third instance; behind the receiver's tangent
  // plane, for the plane sample) has its terms multiplied by 0, which adds +0.0 to the sums.
  for (int k = 0; k < 8; ++k) {
    const int b0 = k & 1, b1 = (k >> 1) & 1, b2 = (k >> 2) & 1;
    const size_t idx = off[0][b0] + off[1][b1] + off[2][b2];
    const bool kept = !owner || owner[idx] == 0 || owner[idx] == self;  // else inside a third instance
    const double w = kept ? wx[0][b0] * wx[1][b1] * wx[2][b2] : 0.0;
    const double v = same ? w : kept ? wy[0][b0] * wy[1][b1] * wy[2][b2] : 0.0;
    const double a = double(A[idx]);
    const glm::dvec3 dk = D ? glm::dvec3(D[idx]) : glm::dvec3(0.0);
    s.allA += w * a, s.allW += w, s.allD += w * dk;
    s.planeW += v;
    const double vf = da[0][b0] + da[1][b1] + da[2][b2] >= tolerance ? v : 0.0;
    // An interior point (filled, no direction) in front: the receiver faces the neighbour's solid
    // nearer than a grid cell, where only the plain lookup keeps the occlusion of the side it faces.
    facing |= vf > 0.0 && D && a > 0.0 && dk == glm::dvec3(0.0);
    s.frontW += vf;
    s.frontA += vf * a;
    s.frontD += (vf * a) * dk;
  }
  s.facing = facing;
  return true;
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
  glm::dvec3 q = p;
  if (offset != 0.0 && std::isfinite(offset))
    for (int a = 0; a < 3; ++a) q[a] = std::clamp(p[a] + offset * n[a], double(bounds.lo[a]), double(bounds.hi[a]));
  // The plain sample at p and the plane sample at q: one pass when they share a cell (always without an
  // offset, and for most lookups with one below a cell), else one pass each.
  CornerSums at, other;
  const CornerSums* atQ = &at;
  if (!cornerSums(*this, p, q, p, n, owner, self, at)) {
    cornerSums(*this, p, p, p, n, owner, self, at);
    cornerSums(*this, q, q, p, n, owner, self, other);
    atQ = &other;
  }
  if (owner && (!(at.allW > 0.0) || !(atQ->planeW > 0.0))) return samplePlane(p, n, offset, plane, plain);
  plain.A = float(owner ? at.allA / at.allW : at.allA);
  double len = glm::length(at.allD);
  if (hasDirection && len > 1e-12) plain.d = glm::vec3(at.allD / len);
  if (atQ->facing) return PlaneLookup::Facing;
  if (!(atQ->frontW > 0.0)) return PlaneLookup::NoCornerInFront;
  plane.A = float(atQ->frontA / atQ->frontW);
  len = glm::length(atQ->frontD);
  if (hasDirection && len > 1e-12) plane.d = glm::vec3(atQ->frontD / len);
  return PlaneLookup::Plane;
}

}  // namespace aobake
