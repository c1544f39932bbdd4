// An AO grid (DESIGN.md 2 and 3.4): the 3D field through which a block casts occlusion on its
// neighbours. Each grid point stores A, the fraction of the full sphere of directions whose rays hit the
// block within the ray distance D (no cosine), and d, the unit average occluded direction in block space
// (zero where A = 0, and at interior points filled from their neighbours: no direction there; a lookup
// normalizes the weighted sum of the corners' directions, so such corners drop out). Grid points include the box corners: point (i, j, k) sits at
// min + (i/(nx-1), j/(ny-1), k/(nz-1)) * (max - min) (an axis with one point sits at min).
// This part has no Embree dependency: engines link it (with the compositor) to read grids at load time.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bake/block_mesh.h"

namespace aobake {

struct AoGrid {
  glm::ivec3 res{0};            // points along x, y, z (>= 1 each)
  Box3 bounds;                  // block space, metres
  float distance = 1.0f;        // the ray distance D it was baked with (INFINITY = unbounded)
  float Am = 0.0f;              // border occlusion removed by renormalization (DESIGN.md 3.4)
  int raysPerPoint = 0;
  bool hasDirection = true;
  std::vector<float> A;         // res.x*res.y*res.z, index i + nx*(j + ny*k)
  std::vector<glm::vec3> d;     // same size when hasDirection, else empty

  size_t points() const { return size_t(res.x) * size_t(res.y) * size_t(res.z); }
  size_t index(int i, int j, int k) const { return size_t(i) + size_t(res.x) * (size_t(j) + size_t(res.y) * size_t(k)); }
  glm::dvec3 position(int i, int j, int k) const;
  // Block space to [0,1]^3 over the bounds (the file's aobake:modelToGrid), column-major.
  glm::dmat4 modelToGrid() const;
  bool contains(const glm::dvec3& p) const;
  // Trilinear lookup at block-space point p, as a volume texture with texel centres on the grid points
  // would filter it: A interpolated, d interpolated then normalized. False (A = 0) outside the box.
  bool sample(const glm::dvec3& p, float& A, glm::vec3& d) const;
};

// Grid resolution for a box: `points` along the longest axis, the other axes in proportion (>= 2).
glm::ivec3 gridResolution(const glm::vec3& size, int points);

}  // namespace aobake
