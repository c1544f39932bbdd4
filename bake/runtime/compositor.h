// The compositor (DESIGN.md 2 and 4): per-instance AO maps for an assembled level from the blocks' own
// maps and the neighbours' AO grids. For instance i, texel t (covered and gutter alike) with block-space
// position p and normal n, and every neighbour j != i whose grid box contains the texel's point:
//   q = inverse(T_j) * T_i * p               (composed in double precision: levels sit far from the origin)
//   A_j, d_j = lookup of j's grid at q: `plain` is the thesis's trilinear lookup of A and d
//              (AoGrid::sample); `plane` (default) also takes the tangent-plane-aware sample
//              (AoGrid::samplePlane: no weight for the corners behind the receiver's tangent plane
//              unless their occluded direction points into its half-space, A and A*d interpolated)
//   AO_j = T_clip(n_w . d_w, A_j)            (cone; n_w = normalize(inverse-transpose(T_i) n),
//                                             d_w = normalize(linear(T_j) d_j)), or AO_j = A_j (simple);
//          with `plane`, AO_j = min(AO_j(plane sample), AO_j(plain sample)): leaving out the corners
//          behind the plane may only remove occlusion (the half-space the receiver cannot see), never
//          add the bias of extrapolating from the corners in front; where the receiver faces the
//          neighbour's solid nearer than one grid cell (a corner in front is an interior point) the
//          plain sample alone (samplePlane's Facing case); and where j's block box (AoGrid::blockBox)
//          lies wholly behind the receiver's tangent plane, AO_j = 0 without a lookup
//   V_new = V_self * prod_j (1 - AO_j)        (exact only for independent occluders)
// Candidates come from an AABB tree over the instances' world grid boxes, so the cost grows with
// texels x nearby neighbours, not with instances squared. Tiles of texels run in parallel (the caller's ParallelFor hook, or TBB); every texel's
// product runs over its neighbours in index order, so results are bit-identical for any thread count.
// No Embree dependency: an engine can link this (with ao_grid and tclip) to composite at load time.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "bake/runtime/ao_grid.h"
#include "bake/runtime/parallel.h"
#include "bake/runtime/progress.h"

namespace aobake {

// A baked block as the compositor reads it (all arrays W*H, row-major, row 0 = top = v 0).
struct CompositeBlock {
  int width = 0, height = 0;
  const float* visibility = nullptr;      // the block's own map V
  const glm::vec3* position = nullptr;    // block-space texel positions (covered and gutter texels)
  const glm::vec3* normal = nullptr;      // block-space unit normals
  const uint8_t* surface = nullptr;       // 1 where the texel holds surface data (covered or gutter)
  const uint8_t* covered = nullptr;       // 1 where covered (for minV)
  const AoGrid* grid = nullptr;           // may be null: the block casts nothing on its neighbours
  const GridFrame* frame = nullptr;       // optional: GridFrame(*grid), kept by a caller that composites
                                          // often (else the plane lookup makes one per call)
  const struct BlockPrep* prep = nullptr; // optional: BlockPrep(*this), likewise (else made per call)
};

// What the compositor derives from a block before any lookup: scans of all its texels and grid points
// (about 0.1 ms for a 128 x 128 block with a 32-point grid). compositeLevel makes one per call for a
// block without it; a caller that composites often (the Runtime) keeps it per block, as it keeps the
// GridFrame. It copies what it needs: valid while the block's arrays are unchanged.
struct BlockPrep {
  explicit BlockPrep(const CompositeBlock& block);
  Box3 texelBounds;             // block space: the box of its surface texels' positions (what can receive)
  std::vector<Box3> tileBoxes;  // per tile of 8 x 8 texels (row-major; empty: no surface texel), its box
  // With a directional grid only (the only grids whose points a block owns, see compositeLevel):
  Box3 interiorBox;             // its grid's interior points (A > 0, no direction), grown by half a cell
  Box3 solidBox;                // when the block is its box (every covered texel on a face of the covered
                                // texels' box, to 1e-4 of its largest extent): that box shrunk by the
                                // same tolerance; else empty
};

struct CompositeInstance {
  int block = 0;
  glm::dmat4 transform{1.0};  // block space -> world
};

// How a neighbour's grid sample becomes occlusion (DESIGN.md 2): `cone` (the occluded set as a cone
// about d, clipped by the receiver's tangent plane: T_clip(n.d, A)) or `simple` (A, no direction).
enum class OcclusionModel { Cone, Simple };
// How the grid is sampled at a receiver's texel (DESIGN.md 4; see AoGrid::sample and samplePlane).
enum class GridLookup { Plain, Plane };

const char* occlusionModelName(OcclusionModel m);  // "cone", "simple"
const char* gridLookupName(GridLookup l);          // "plain", "plane"

// Which other instance's solid each grid point of an instance lies in (see compositeLevel's lookups:
// such points drop out of them): per grid point, 0 = none or s = the instance list[s - 1] (an index into
// the instances of the call).
struct GridOwners {
  std::vector<uint8_t> slot;    // per grid point (empty: no point has an owner)
  std::vector<uint32_t> list;   // instance of slot s at list[s - 1], ascending
  uint8_t slotOf(uint32_t instance) const {
    auto it = std::lower_bound(list.begin(), list.end(), instance);
    return it != list.end() && *it == instance ? uint8_t(it - list.begin() + 1) : uint8_t(0);
  }
};

// Owner tables kept across compositeLevel calls by a caller that composites often (the Runtime): entry j
// (instance index) is instance j's, made by the call that first needed it. Instance j's table depends on
// where j is and on every instance whose world grid box overlaps j's; so the caller resets entry j when
// j, or an instance whose grid box overlaps j's (before or after the change), is added, moved or
// removed, and every entry when instance indices shift. A call resets every entry when the cache's size
// differs from its instance count.
struct OwnerCache {
  std::vector<std::shared_ptr<const GridOwners>> tables;
};

struct CompositeOptions {
  OcclusionModel model = OcclusionModel::Cone;
  GridLookup lookup = GridLookup::Plane;
  // Plane lookup: the trilinear weights are taken this far along the receiver's normal, in units of the
  // neighbour grid's smallest point spacing (0 = at the texel; the tangent plane stays at the texel).
  double lookupOffset = 0.0;
  const std::vector<float>* tclipTable = nullptr;  // Cone: bilinear lookups in this table instead of the closed form
  int tclipSize = 0;
  bool diagnostics = false;  // fill InstanceComposite::facing and ::occluders per texel
  ParallelFor parallel;      // the caller's task hook (empty: TBB when built with it, else serial)
  // Composite only these instances (any order; results come in ascending order). Null: all of them.
  // Each one's result is the same as in a whole-level run: neighbours always come from every instance.
  const std::vector<size_t>* only = nullptr;
  // Plane lookup: owner tables kept across calls (see OwnerCache; null: made per call). Filled in by the call.
  OwnerCache* ownerCache = nullptr;
};

struct InstanceComposite {
  size_t instance = 0;
  std::vector<float> visibility;   // W*H: the composited map (equal to the block's where nothing reached)
  std::vector<uint32_t> neighbours;  // instances whose grid changed at least one texel, ascending
  size_t changedTexels = 0;        // texels whose value differs from the block's own map
  float minV = 1.0f;               // over covered texels
  uint64_t evaluations = 0;        // texel-neighbour evaluations (texel inside a neighbour's grid box)
  uint64_t facingLookups = 0;      // plane lookups in the Facing case (plain sample used)
  uint64_t behindPlane = 0;        // evaluations (plane lookup) with the neighbour's block box wholly behind
                                   // the receiver's tangent plane: AO_j = 0 without a lookup
  uint64_t planeFallbacks = 0;     // plane lookups with no corner in front of the plane (plain sample used)
  // With CompositeOptions::diagnostics, per texel (W*H, counts saturate at 255): the neighbours whose
  // lookup was in the Facing case (the receiver within one grid cell of that neighbour's solid), and the
  // neighbours that occluded it (AO_j > 0).
  std::vector<uint8_t> facing, occluders;
};

// World-space box of a block-space box under a transform.
Box3 transformBox(const Box3& b, const glm::dmat4& m);

// Composites every instance (or CompositeOptions::only) in index order, calling `sink` with each result (then dropped):
// in batches of instances (about 2^20 texels of maps, at most 256 instances) whose tiles run in one parallel loop, so
// memory stays at one batch of maps. `sink` is called from the calling thread, in ascending instance order. Throws
// InterruptedError.
void compositeLevel(const std::vector<CompositeBlock>& blocks, const std::vector<CompositeInstance>& instances,
                    const CompositeOptions& opt, const std::function<void(InstanceComposite&&)>& sink,
                    const ProgressFn& progress = {});

}  // namespace aobake
