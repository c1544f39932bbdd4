// Texels in UV space (DESIGN.md 3.1): which texels of a W x H map a block's triangles cover, and the
// surface point, shading normal and geometric normal each texel bakes from.
//
// Texel (x, y) covers u in [x/W, (x+1)/W], v in [y/H, (y+1)/H] (glTF's UV origin is top-left, so row 0
// of the image is v = 0). With K x K supersampling a texel has K^2 sub-sample points; those inside a
// triangle are "covered" and carry that triangle's barycentric interpolation. A texel that a triangle
// touches but none of whose sub-samples lies inside any triangle (chart borders) takes the point of the
// nearest touching triangle closest to the texel centre (conservative coverage), so border texels hold
// surface values, not extrapolations. Where two triangles contain the same sub-sample (overlapping or
// mirrored UV islands) the lower-numbered triangle wins and the texel is counted as overlapping.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bake/runtime/block_mesh.h"

namespace aobake {

struct TexelRasterOptions {
  int width = 512;       // texels
  int height = 512;      // texels
  int supersample = 1;   // K: K x K sub-samples per texel (1 = texel centre only)
};

// One point a texel bakes from.
struct TexelSample {
  glm::vec3 p;       // block-space position on the surface
  glm::vec3 n;       // unit shading normal (interpolated vertex normals)
  glm::vec3 ng;      // unit geometric normal of the triangle, turned to the side of n
  uint32_t tri;      // triangle index in the BlockMesh
};

struct TexelMap {
  int width = 0, height = 0, supersample = 1;
  std::vector<uint8_t> covered;         // W*H: 1 where a triangle touches the texel
  std::vector<uint32_t> sampleBegin;    // W*H+1: samples of texel t are [sampleBegin[t], sampleBegin[t+1])
  std::vector<TexelSample> samples;
  std::vector<glm::vec3> position;      // W*H: mean sample position (covered texels), else 0
  std::vector<glm::vec3> normal;        // W*H: normalized mean shading normal (covered texels), else 0

  size_t coveredTexels = 0;
  size_t overlapTexels = 0;        // texels with a sub-sample inside two triangles that share no UV vertex
  size_t zeroAreaUvTriangles = 0;  // triangles with no area in UV space (not rasterized; still occluders)
  size_t outsideUvTriangles = 0;   // triangles with a UV outside [0,1] (only the part inside is baked)
  glm::vec2 uvMin{0}, uvMax{0};    // range of the UVs used by triangles

  size_t texels() const { return size_t(width) * size_t(height); }
};

// The bytes rasterizeTexels will hold for a map of this size (for the memory check before a bake).
size_t texelMapBytesEstimate(const BlockMesh& mesh, const TexelRasterOptions& opt);

TexelMap rasterizeTexels(const BlockMesh& mesh, const TexelRasterOptions& opt);

}  // namespace aobake
