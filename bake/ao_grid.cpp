#include "bake/ao_grid.h"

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

bool AoGrid::sample(const glm::dvec3& p, float& outA, glm::vec3& outD) const {
  outA = 0.0f;
  outD = glm::vec3(0.0f);
  if (points() == 0 || !contains(p)) return false;
  int i0[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    double ext = double(bounds.hi[a]) - double(bounds.lo[a]);
    double u = (res[a] > 1 && ext > 0) ? (p[a] - double(bounds.lo[a])) / ext * double(res[a] - 1) : 0.0;
    u = std::clamp(u, 0.0, double(std::max(0, res[a] - 1)));
    int f = std::min(int(std::floor(u)), std::max(0, res[a] - 2));
    i0[a] = f;
    t[a] = res[a] > 1 ? u - f : 0.0;
  }
  double acc = 0.0;
  glm::dvec3 dacc(0.0);
  for (int c = 0; c < 8; ++c) {
    int ii[3];
    double w = 1.0;
    for (int a = 0; a < 3; ++a) {
      int bit = (c >> a) & 1;
      ii[a] = std::min(i0[a] + bit, res[a] - 1);
      w *= bit ? t[a] : 1.0 - t[a];
    }
    if (w == 0.0) continue;
    size_t idx = index(ii[0], ii[1], ii[2]);
    acc += w * double(A[idx]);
    if (hasDirection) dacc += w * glm::dvec3(d[idx]);
  }
  outA = float(acc);
  double len = glm::length(dacc);
  if (hasDirection && len > 1e-12) outD = glm::vec3(dacc / len);
  return true;
}

}  // namespace aobake
