// Baking a block's AO grid (DESIGN.md 3.4) on its Embree scene.
//
// Extent: the block's bounding box grown by D on every side when D is finite (beyond D the block casts
// nothing, so the border is 0); with D = infinity grown by `margin` times the box's largest extent.
// Each grid point casts `samples` rays uniformly over the full sphere (Owen-scrambled Sobol, seeded per
// point): A = hit fraction, d = normalized sum of the hit directions.
// A point that lies on one of the block's faces (a face on a grid plane: a floor slab's top at y = 0; its
// first 16 rays find a hit whose plane passes within 1e-4 cells of it) is found interior (its rays start
// on the surface, or float rounding put it just inside). When 1e-3 cells behind the face is inside the
// solid (16 probe rays), it is traced again from 1e-3 cells in front of the face (along its normal): it
// holds the open side's occlusion, as receivers flush with the face beside the block need, instead of
// the mean of its neighbours. A point on a sheet (a quad, open on both sides) takes the mean A of the two
// sides (traced 1e-3 cells in front of and behind it) and no direction.
// A point farther than D from the block's bounding box (the grid box's corners and edges) casts no ray:
// every ray of length D misses, so A = 0 and no direction, as tracing would give.
// Interior points (most of their first 16 rays hit back faces, or every ray hits) are replaced by the mean of their
// non-interior face neighbours, in waves until none is left, so trilinear filtering at the surface does
// not over-darken; their direction is zero (no direction), so lookups next to a surface take d from
// the open side. Border renormalization: Am = max A over the border points, A' = max((A-Am)/(1-Am), 0)
// (the thesis's fix for the grid's finite extent with unbounded rays). When Am is within 1e-3 of 1 the
// division is ill-conditioned: the bake fails with a message naming a margin that would do.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "bake/runtime/ao_grid.h"
#include "bake/runtime/progress.h"
#include "bake/trace/ray_scene.h"
#include "bake/trace/sampler.h"

namespace aobake {

struct GridBakeOptions {
  int points = 32;            // grid points along the box's longest axis (>= 2)
  int samples = 1024;         // full-sphere rays per grid point
  float distance = 1.0f;      // ray distance D in metres; INFINITY = unbounded
  float margin = 0.5f;        // with D = inf: growth per side, relative to the largest box extent
  bool direction = true;      // store the average occluded direction
  uint64_t seed = 0;
  double amLimit = 1e-3;      // fail when 1 - Am < amLimit
  int insideProbes = 16;      // the first this many rays of a point find their closest hit: the point is
                              // interior when more than half of them hit back faces (or all rays hit)
};

struct GridBakeResult {
  AoGrid grid;                    // final: interior filled, renormalized
  std::vector<float> rawA;        // hit fractions as traced (before fill and renormalization)
  std::vector<glm::vec3> rawD;    // average hit directions as traced (when the grid has direction)
  std::vector<uint8_t> interior;  // points found interior
  std::vector<uint8_t> onSurface; // 1: the point lay on a solid's face and was traced from just in front
                                  // of it; 2: on a sheet, traced on both sides
  size_t interiorFilled = 0;
  size_t surfacePoints = 0;       // points with onSurface 1
  size_t sheetPoints = 0;         // points with onSurface 2
  size_t farPoints = 0;           // points beyond the block's reach (beyondReach): A = 0 without a ray

  uint64_t rays = 0;
  double seconds = 0;
};

// The grid's box for a block with these bounds (see the file comment).
Box3 gridBounds(const Box3& block, float distance, float margin);

// Throws InputError when Am -> 1 (message names a margin that would do), InterruptedError.
GridBakeResult bakeGrid(const BlockScene& scene, const GridBakeOptions& opt, const ProgressFn& progress = {});

// Ray direction k of grid point `point`: uniform on the sphere (shared with the benchmark's raw loop).
inline glm::vec3 gridRayDirection(uint32_t k, uint32_t seed) { return uniformSphere(sobol2D(k, seed)); }
inline uint32_t gridPointSeed(size_t point, uint64_t userSeed) { return seedFor(point, userSeed, 2); }

// Whether p lies farther than D from the box of the block's triangles, so that every ray of length D from
// it misses them (shared with the benchmark's plain loop). The margin, 1e-5 of D plus the box's largest
// coordinate, covers the rounding of the float positions and unit directions many times over; false
// for an unbounded D.
inline bool beyondReach(const glm::vec3& p, const Box3& block, float D) {
  if (!std::isfinite(D) || block.empty()) return false;
  double d2 = 0.0, big = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = block.lo[a], hi = block.hi[a], x = p[a];
    const double e = x < lo ? lo - x : x > hi ? x - hi : 0.0;
    d2 += e * e;
    big = std::max({big, std::fabs(lo), std::fabs(hi)});
  }
  const double reach = double(D) + 1e-5 * (double(D) + big);
  return d2 > reach * reach;
}

}  // namespace aobake
