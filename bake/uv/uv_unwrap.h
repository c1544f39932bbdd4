// Lightmap UVs for blocks whose own UVs cannot carry an AO map (palette or tiling UVs, or none):
// a unique, non-overlapping layout in [0,1]^2 with uniform texel density and a gutter-safe gap between
// charts, written as a new TEXCOORD set into a copy of the block (`aobake unwrap`, `aobake bake --unwrap`).
//
// The method:
//   1. Weld the block's vertices by position (tolerance weldTolerance x the block's largest extent); faces
//      are neighbours across an edge shared by exactly two faces with opposite directions (consistently
//      oriented, manifold).
//   2. Charts by region growing: seeds in order of decreasing area; a chart takes a neighbouring face when
//      its normal is within chartAngleDegrees of the chart's area-weighted average normal (a priority
//      queue visits the most similar faces first).
//   3. Each chart: planar (every normal within planarToleranceDegrees of the average) -> projected onto its
//      plane (no distortion, holes allowed); otherwise it must be a topological disk (Euler characteristic 1,
//      after splitting its vertices into fans so that bow-ties do not count) and is flattened with LSCM
//      (CGAL, bake/uv_lscm.h). A chart is split in two (at the area median along its principal axis, then
//      into connected pieces) when it is not a disk, when CGAL fails, when a UV triangle is flipped or
//      (nearly) degenerate, when its boundary crosses itself in UV (the check for self-overlap), or when its
//      area stretch max(s, 1/s) exceeds maxChartStretch. A single triangle is always a valid chart.
//   4. Charts are scaled to their 3D area (uniform texel density), rotated to their minimum-area bounding
//      rectangle, and packed into the R x R map at one global scale (texels per metre): each chart's
//      footprint is rasterized conservatively at that scale (every texel its triangles touch, which is a
//      superset of what bake/texel_raster.h covers) and dilated by G texels (Chebyshev); charts go one by
//      one into a skyline with per-column footprint profiles, trying 4 quarter turns and every x. Dilated
//      footprints never overlap and stay inside the map, so covered texels of two charts are >= 2G+1
//      texels apart (Chebyshev) and >= G from the map's edge. The global scale is the largest that fits:
//      from the area bound down in 10 % steps, then bisection to 0.05 %. Four heuristics are tried (charts
//      by decreasing area or by decreasing shorter side; place where the top edge is lowest, or where
//      the bottom edge is lowest) and the one reaching the largest scale wins. Charts sit at whole-texel
//      offsets. Everything is deterministic (no threads, no hash-order dependence): the same input gives
//      byte-identical output.
//   5. The UVs go into the glTF copy per original primitive vertex (formats/gltf_uv_writer.h); vertices on
//      chart seams are split there.
//
// Mesh instances: a glTF mesh used by several nodes (or EXT_mesh_gpu_instancing instances) has one set of
// vertex data, so only its FIRST occurrence in the block is unwrapped; the later occurrences share those
// UVs (their texels overlap the first's in the AO map, which then holds the first occurrence's AO).
// UnwrapReport::repeatedInstances counts them and a warning names them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bake/runtime/block_mesh.h"
#include "formats/gltf_reader.h"

namespace aobake {

struct UnwrapOptions {
  int resolution = 512;                 // map width = height the layout is made for (texels)
  int gutter = -1;                      // G texels; -1 = defaultGutter(resolution) (bake/gutter.h)
  int uvOut = -1;                       // TEXCOORD_n to write; -1 = the first free set
  double chartAngleDegrees = 40.0;      // region growing: max angle to the chart's average normal
  double planarToleranceDegrees = 2.0;  // charts within this of their average normal are projected
  double maxChartStretch = 2.0;         // LSCM charts with a larger max(s, 1/s) are split
  double weldTolerance = 1e-6;          // vertex welding, relative to the block's largest extent
  bool allowExternal = false;           // glTF buffers outside the asset's folder
  std::vector<std::string> ignoreExtensions;  // required glTF extensions to load anyway
};

struct UnwrapReport {
  int resolution = 0, gutter = 0, uvSet = -1;
  size_t triangles = 0;           // triangles unwrapped
  size_t charts = 0, planarCharts = 0, lscmCharts = 0;
  size_t splits = 0;              // charts split (not a disk, self-overlap, flips, stretch, CGAL failure)
  double texelsPerMetre = 0;      // the packing's global scale
  size_t coveredTexels = 0;       // rasterized with bake/texel_raster.h at resolution x resolution
  double utilization = 0;         // coveredTexels / resolution^2
  size_t overlapTexels = 0;       // from the same rasterization (0 for a valid layout)
  size_t zeroAreaUvTriangles = 0; // idem (0 for a valid layout)
  double meanStretch = 0;         // area-weighted mean over triangles of max(s, 1/s)
  double maxStretch = 0;          // max over triangles; s = (UV area / 3D area) / (total UV / total 3D)
  size_t repeatedInstances = 0;   // primitive instances beyond a primitive's first occurrence (share its UVs)
  size_t splitPrimitives = 0;     // glTF primitives whose vertices were split at chart seams
  size_t addedVertices = 0;       // vertex copies those splits added
  double seconds = 0;             // wall time: unwrapGltf's whole run (load, charts, packing, measuring,
                                  // writing); unwrapMesh's own part in MeshUnwrap::report
  std::vector<std::string> warnings;
};

// The layout of a BlockMesh (no files).
struct MeshUnwrap {
  std::vector<glm::vec2> cornerUv;  // 3 per triangle of the mesh: the new UV of each corner (0 when excluded)
  std::vector<int32_t> chartOf;     // per triangle: its chart, -1 when excluded
  UnwrapReport report;              // everything but the file figures (uvSet, primitive splits, warnings)
};

// Unwraps the triangles t of `mesh` with include[t] != 0 (all when include is empty). Throws InputError
// when there is nothing to unwrap or the charts cannot be packed at this resolution and gutter.
MeshUnwrap unwrapMesh(const BlockMesh& mesh, const UnwrapOptions& opt, const std::vector<uint8_t>& include = {});

// The mesh with its UVs replaced by the unwrap's (vertices split per corner, excluded triangles dropped),
// e.g. to rasterize the new layout with rasterizeTexels.
BlockMesh meshWithUnwrap(const BlockMesh& mesh, const MeshUnwrap& u);

struct UnwrapResult {
  int uvSet = -1;                // TEXCOORD_n written
  std::filesystem::path output;
  UnwrapReport report;
};

// Reads the block `in` (.gltf or .glb), unwraps it and writes the copy with the new set to outGlb (a .glb,
// written atomically; it may be `in` itself). Throws InputError (exit 3) for an unreadable block, a
// refused --uv-out or a layout that does not fit, OutputError (exit 4) when the copy cannot be written.
UnwrapResult unwrapGltf(const std::filesystem::path& in, const std::filesystem::path& outGlb, const UnwrapOptions& opt);
// The same for a block the caller has read already with unwrapLoadOptions(opt) (`aobake bake --unwrap`
// reads it once, for its up-to-date check and the unwrap).
UnwrapResult unwrapGltf(const std::filesystem::path& in, const GltfLoadResult& loaded, const std::filesystem::path& outGlb,
                        const UnwrapOptions& opt);
// How unwrapGltf reads a block: no UV set required, opt's external-file and extension settings.
GltfLoadOptions unwrapLoadOptions(const UnwrapOptions& opt);

// The report as JSON text (one object) and as the lines `aobake unwrap` prints.
std::string unwrapReportJson(const UnwrapReport& r);
std::string unwrapReportText(const UnwrapReport& r);

}  // namespace aobake
