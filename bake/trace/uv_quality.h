// Is a block's UV set usable for an AO map? An AO map needs a unique, non-overlapping layout inside
// [0,1]^2. Building-block kits often use TEXCOORD_0 for something else: a colour-palette lookup (every
// UV triangle collapsed to a point or a line: zero area), a tiling atlas (nearly every texel claimed by
// several triangles), or coordinates far outside [0,1] (repeating textures). This measures the three from
// a BlockMesh and its TexelMap (bake/texel_raster.h) and says, in one sentence that names the measure, its
// value, its limit and the way out, why a set cannot be used.
//
// Thresholds (UvQualityThresholds; a set is unusable when ANY is exceeded):
//   - zero-area triangles  > 50 % of the block's triangles (palette UVs: 100 %)
//   - overlapping texels   > 10 % of the claimed texels: a texel is claimed by a triangle that contains its
//                            centre (top-left fill rule, so two triangles sharing an edge never both claim
//                            one); overlapping = claimed by two or more (mirrored or stacked islands; a tiling
//                            atlas is far above this). Counted here, not taken from TexelMap::overlapTexels,
//                            which ignores triangles that share a UV value (islands of a tiling atlas often
//                            all map to the same square, so they share every UV value).
//   - out-of-range         > 10 % of the triangles have a UV outside [-0.01, 1.01] (only the part inside
//                            [0,1] would be baked)
//   - no coverage          the set covers no texel at all at the bake's resolution
// A few mirrored islands (common in hand-made kits) stay below these limits: the bake then warns with
// the overlap count as before. `aobake bake --allow-overlap` bakes an unusable set anyway.
#pragma once

#include <cstddef>
#include <string>

#include <glm/glm.hpp>

#include "bake/runtime/block_mesh.h"
#include "bake/trace/texel_raster.h"

namespace aobake {

struct UvQualityThresholds {
  double maxZeroAreaFraction = 0.50;  // of the block's triangles
  double maxOverlapFraction = 0.10;   // of the covered texels
  double maxOutsideFraction = 0.10;   // of the block's triangles, with a UV outside the range below
  double rangeTolerance = 0.01;       // the range is [-tol, 1 + tol]
};

struct UvQuality {
  int uvSet = 0;                  // TEXCOORD_n that was measured (for the message)
  bool present = true;            // false: the block has no such UV set
  size_t triangles = 0;
  size_t zeroAreaTriangles = 0;   // TexelMap::zeroAreaUvTriangles
  double zeroAreaFraction = 0;    // of triangles
  size_t coveredTexels = 0;       // TexelMap::coveredTexels
  size_t rasterOverlapTexels = 0; // TexelMap::overlapTexels (for reference)
  size_t claimedTexels = 0;       // texels whose centre lies in a triangle
  size_t overlapTexels = 0;       // texels whose centre lies in two or more triangles
  double overlapFraction = 0;     // overlapTexels / claimedTexels (0 when nothing is claimed)
  int claimResolution = 0;        // the grid the claims were counted on: the map's, or a coarser one when
                                  // the triangles' bounding boxes would cover more than 6.4e7 texels
  size_t outsideTriangles = 0;    // with a UV outside [-rangeTolerance, 1 + rangeTolerance]
  double outsideFraction = 0;     // of triangles
  glm::vec2 min{0}, max{0};       // range of the UVs used by triangles
  int resolution = 0;             // the TexelMap's width (the overlap measure depends on it)
};

// The part of the measure that needs only the mesh and the map's size: the claims per texel centre and
// the triangles outside the range. The bake counts them while the texels are rasterized.
struct UvClaims {
  size_t claimedTexels = 0, overlapTexels = 0, outsideTriangles = 0;
  int claimResolution = 0;
};
UvClaims countUvClaims(const BlockMesh& mesh, int width, int height, const UvQualityThresholds& thresholds = {});

// Measures mesh.uvs (the set the mesh was loaded with) against the TexelMap rasterized from it, with its
// claims counted by countUvClaims (at the TexelMap's size).
UvQuality measureUvQuality(const BlockMesh& mesh, const TexelMap& texels, int uvSet, const UvClaims& claims);
// The same, counting the claims itself.
UvQuality measureUvQuality(const BlockMesh& mesh, const TexelMap& texels, int uvSet,
                           const UvQualityThresholds& thresholds = {});

// "" when the set is usable; else e.g. "TEXCOORD_0 is unusable for an AO map: 100% of its triangles have
// zero area in UV space (limit 50%); generate lightmap UVs with --unwrap (or bake anyway with
// --allow-overlap)". The first measure that fails is named (zero area, overlap, range, coverage).
std::string uvUnusableReason(const UvQuality& q, const UvQualityThresholds& thresholds = {});

}  // namespace aobake
