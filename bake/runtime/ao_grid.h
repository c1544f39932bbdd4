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

#include "bake/runtime/block_mesh.h"

namespace aobake {

// One lookup's result: occlusion A and unit average occluded direction d (zero when unknown).
struct GridSample {
  float A = 0.0f;
  glm::vec3 d{0.0f};
};

enum class PlaneLookup { Outside, Plane, Facing, NoCornerInFront };

struct AoGrid;

// A grid prepared for many tangent-plane-aware lookups (the compositor makes one per block grid): its
// per-axis constants (box in double, points per metre, spacing, strides) and its points packed for the
// corner sums. It copies what it needs (8 floats per grid point): valid while the grid is unchanged.
struct GridFrame {
  explicit GridFrame(const AoGrid& g);
  // Per grid point i, floats 8i..8i+7: (A, dx, dy, dz) and (A dx, A dy, A dz, 1 if i is an interior
  // point (A > 0 with no direction, DESIGN.md 3.4) else 0); d = 0 for a grid without directions.
  std::vector<float> packed;
  double lo[3], hi[3];  // the box
  double scale[3];      // (res - 1) / extent (0 on an axis with one point or no extent)
  double h[3];          // spacing, metres
  double last[3];       // res - 1 (0 as above)
  int lastCell[3];      // res - 2, the highest cell's lower corner (0 as above)
  size_t stride[3];     // index step along each axis
  bool multi[3];        // the axis has more than one point and an extent
  double tolerance;     // -1e-6 of the smallest spacing: how far behind the plane a corner still counts
  // AoGrid::blockBox() as centre and half extents (block space); hasBlockBox false when it has none.
  bool hasBlockBox;
  double blockCentre[3], blockHalf[3];
};

// What a run of plane lookups in one grid can reuse between receivers that fall in one grid cell with one
// normal (the texels of a flat face, which lie many to a cell): the cell's corners in the packed points,
// which of them lie inside a third instance (`owner`), which point into the receiver's half-space, and the
// corners' coordinates. A lookup given one (samplePlane) reuses it when its frame, owner table, receiver
// number, cell and normal are the ones it holds, and refills it otherwise, so the results are the same
// bit for bit as without it. Not shared between threads (one per thread, or per loop body).
struct PlaneLookupCache {
  const GridFrame* frame = nullptr;
  const uint8_t* owner = nullptr;
  uint8_t self = 0;
  int cell[3] = {-1, -1, -1};
  double n[3] = {0.0, 0.0, 0.0};
  const float* corner[8] = {};  // packed point of corner k (bit a of k = +1 along axis a)
  double cornerAt[3][2] = {};   // per axis the corners' coordinate (block space)
  uint8_t kept = 0;             // bit k: corner k is not inside a third instance
  uint8_t towards = 0;          // bit k: corner k's occluded direction has d . n >= 1/2
};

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
  // would filter it: A interpolated, d interpolated then normalized (the thesis's lookup, `plain`).
  // False (A = 0) outside the box.
  bool sample(const glm::dvec3& p, float& A, glm::vec3& d) const;
  // Tangent-plane-aware lookup (`plane`, DESIGN.md 4) for a receiver at block-space point p with unit
  // normal n (in this grid's block space). `plain` gets sample(p). `plane` gets the trilinear corners
  // taken at p + offset * n (offset in metres of block space, the point clamped into the box), with no
  // weight for the corners behind the receiver's tangent plane through p ((corner - p) . n < 0, with a
  // tolerance of 1e-6 cell) whose occluded direction does not point into the receiver's half-space
  // (d . n < 1/2; a corner behind with d . n >= 1/2 sees what lies in front of the receiver, e.g. a
  // panel thinner than a cell whose other corners lie on its far side) and the others renormalized; A
  // and A*d are interpolated with those weights (so nearly empty corners do not steer the direction)
  // and d is normalized. Corners behind the plane
  // carry the neighbour's occlusion of the half-space the receiver cannot see: blending them in draws
  // dark lines along flush seams and wall feet. Along an axis of one point a corner sits at p.
  // `owner` (optional, one byte per grid point): 0 where the point lies in no other instance's solid,
  // else the caller's number (1..255) for the instance it lies in (the compositor finds them, DESIGN.md
  // 4); corners inside an instance other than `self` (the receiver's number, 0 if it has none) are left
  // out of both samples, since their values are the inside of a third block
  // (a wall's grid points under the floor it stands on), not space the receiver sees. When that leaves
  // no corner, the lookup is made without `owner`.
  // Returns which case applied; only with Plane is `plane` set:
  // - Outside: p is outside the box (both samples A = 0);
  // - Facing: a corner in front of the plane is an interior point of the neighbour (A > 0 with no
  //   direction: filled, DESIGN.md 3.4): the receiver faces the neighbour's solid nearer than one grid
  //   cell (a crate 2 cm from a wall), where the corners behind the plane are the only ones that hold
  //   the occlusion of the side it faces. Use `plain`;
  // - NoCornerInFront: no corner with weight lies in front of the plane. With p in the box and an offset
  //   >= 0 this cannot happen (p, or p moved along n, is a weighted mean of the corners with weight, so
  //   one of them lies on or in front of any plane through p; a zero normal keeps every corner); only a
  //   negative offset, which the assembly refuses, gets there. Use `plain`: finite, as dark as the
  //   neighbour is there.
  PlaneLookup samplePlane(const glm::dvec3& p, const glm::dvec3& n, double offset, GridSample& plane,
                          GridSample& plain, const uint8_t* owner = nullptr, uint8_t self = 0) const;
  // The overload above makes a GridFrame on every call (it packs every grid point: O(points)), so it
  // suits one-off lookups; callers that look up often make the frame once and pass it here.
  // `cache` (optional) carries what a lookup in the same cell with the same normal can reuse (see
  // PlaneLookupCache); without one the lookup uses one of its own (every lookup a miss), so there is one
  // corner pass for a point, cached or not.
  PlaneLookup samplePlane(const GridFrame& frame, const glm::dvec3& p, const glm::dvec3& n, double offset,
                          GridSample& plane, GridSample& plain, const uint8_t* owner = nullptr, uint8_t self = 0,
                          PlaneLookupCache* cache = nullptr) const;
  // The block's box, where its geometry lies: the grid box shrunk by the ray distance D on every side
  // (DESIGN.md 3.4 grows the block's box by D), grown by a relative 1e-6 against rounding. False (b
  // unset) with an unbounded D (the margin is not recorded) or when the box would be empty.
  bool blockBox(Box3& b) const;
  // The smallest spacing between grid points along an axis with more than one point (metres of block
  // space; 0 when every axis has one point).
  double minSpacing() const;
};

// Grid resolution for a box: `points` along the longest axis, the other axes in proportion (>= 2).
glm::ivec3 gridResolution(const glm::vec3& size, int points);

}  // namespace aobake
