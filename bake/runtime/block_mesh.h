// A building block's triangles in block space: what the glTF reader produces and what the texel
// rasterizer and the ray tracer consume. All node transforms are already applied (DESIGN.md 2:
// block space = the glTF scene's root space), winding is counter-clockwise seen from the front in
// block space (mirrored nodes have been flipped back), normals are unit length.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace aobake {

// Where a run of triangles came from, so that every message can name file, mesh and primitive.
struct PrimitiveSource {
  int node = -1;
  int mesh = -1;
  int primitive = -1;
  std::string meshName;
  int material = -1;
  bool doubleSided = false;
};

struct BlockMesh {
  std::vector<glm::vec3> positions;  // block space, metres
  std::vector<glm::vec3> normals;    // block space, unit length (shading normals)
  std::vector<glm::vec2> uvs;        // the chosen UV set (empty when none was requested)
  std::vector<glm::uvec3> triangles; // indices into the vertex arrays, CCW = front
  std::vector<uint32_t> triSource;   // per triangle: index into sources
  // Per triangle: its index among its primitive's triangles as glTF defines them (strips and fans
  // expanded, before zero-area ones are skipped), so that a writer editing the file finds it without
  // expanding again. Filled by the glTF reader; empty for meshes built otherwise.
  std::vector<uint32_t> triInPrimitive;
  std::vector<PrimitiveSource> sources;

  bool hasUv() const { return !uvs.empty(); }
  bool doubleSided(size_t tri) const { return sources[triSource[tri]].doubleSided; }
  glm::vec3 corner(size_t tri, int k) const { return positions[triangles[tri][k]]; }
};

struct Box3 {
  glm::vec3 lo{INFINITY};
  glm::vec3 hi{-INFINITY};
  void extend(const glm::vec3& p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  // Whether the boxes overlap or touch (never for an empty box).
  bool overlaps(const Box3& o) const {
    return lo.x <= o.hi.x && o.lo.x <= hi.x && lo.y <= o.hi.y && o.lo.y <= hi.y && lo.z <= o.hi.z && o.lo.z <= hi.z;
  }
  glm::vec3 size() const { return empty() ? glm::vec3(0) : hi - lo; }
  float maxExtent() const { glm::vec3 s = size(); return glm::max(s.x, glm::max(s.y, s.z)); }
};

inline Box3 bounds(const BlockMesh& m) {
  Box3 b;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) b.extend(m.positions[t[k]]);
  return b;
}

}  // namespace aobake
