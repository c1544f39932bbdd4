// Programmatic test blocks: quads with their own UV rectangles, appended to a BlockMesh. A quad is
// corner + s*edgeU + t*edgeV for s, t in [0,1]; its front faces the side of cross(edgeU, edgeV) and its
// UVs map s -> [u0,u1], t -> [v0,v1].
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bake/runtime/block_mesh.h"

namespace aobake::test {

struct UvRect {
  float u0 = 0, v0 = 0, u1 = 1, v1 = 1;
};

inline uint32_t addSource(BlockMesh& m, bool doubleSided = false) {
  PrimitiveSource s;
  s.mesh = 0;
  s.primitive = int(m.sources.size());
  s.meshName = "test";
  s.doubleSided = doubleSided;
  m.sources.push_back(s);
  return uint32_t(m.sources.size() - 1);
}

// Adds a quad split into nx x ny cells (2 triangles each), all coplanar.
inline void addQuad(BlockMesh& m, glm::vec3 corner, glm::vec3 edgeU, glm::vec3 edgeV, UvRect uv = {},
                    int nx = 1, int ny = 1, bool doubleSided = false) {
  uint32_t src = addSource(m, doubleSided);
  glm::vec3 n = glm::normalize(glm::cross(edgeU, edgeV));
  uint32_t base = uint32_t(m.positions.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      float s = float(i) / nx, t = float(j) / ny;
      m.positions.push_back(corner + s * edgeU + t * edgeV);
      m.normals.push_back(n);
      m.uvs.emplace_back(uv.u0 + s * (uv.u1 - uv.u0), uv.v0 + t * (uv.v1 - uv.v0));
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      uint32_t a = base + j * (nx + 1) + i, b = a + 1, c = a + (nx + 1), d = c + 1;
      m.triangles.emplace_back(a, b, d);
      m.triSource.push_back(src);
      m.triangles.emplace_back(a, d, c);
      m.triSource.push_back(src);
    }
}

// An L in one block that occludes itself: a 2 x 2 m floor (y = 0, x in [0, 2]) against a 1 m wall at
// x = 0, each with its own half of the UV square.
inline BlockMesh cornerBlock() {
  BlockMesh m;
  addQuad(m, {0, 0, -1}, {0, 0, 2}, {2, 0, 0}, {0.02f, 0.02f, 0.48f, 0.98f});
  addQuad(m, {0, 0, -1}, {0, 1, 0}, {0, 0, 2}, {0.52f, 0.02f, 0.98f, 0.98f});
  return m;
}

// A closed axis-aligned box [lo, hi]; inward = true makes every face look into the box. Faces get
// the six cells of a 3 x 2 UV grid (with a margin), so no UVs overlap; each face is cells x cells quads.
inline void addBox(BlockMesh& m, glm::vec3 lo, glm::vec3 hi, bool inward, int cells = 1) {
  glm::vec3 s = hi - lo;
  struct F { glm::vec3 c, u, v; };
  // Outward-facing definitions (cross(u, v) points out of the box).
  F faces[6] = {
      {{lo.x, lo.y, lo.z}, {0, 0, s.z}, {0, s.y, 0}},  // -x
      {{hi.x, lo.y, lo.z}, {0, s.y, 0}, {0, 0, s.z}},  // +x
      {{lo.x, lo.y, lo.z}, {s.x, 0, 0}, {0, 0, s.z}},  // -y
      {{lo.x, hi.y, lo.z}, {0, 0, s.z}, {s.x, 0, 0}},  // +y
      {{lo.x, lo.y, lo.z}, {0, s.y, 0}, {s.x, 0, 0}},  // -z
      {{lo.x, lo.y, hi.z}, {s.x, 0, 0}, {0, s.y, 0}},  // +z
  };
  for (int f = 0; f < 6; ++f) {
    float cu = float(f % 3) / 3.0f, cv = float(f / 3) / 2.0f;
    UvRect r{cu + 0.02f, cv + 0.02f, cu + 1.0f / 3 - 0.02f, cv + 0.5f - 0.02f};
    if (inward) addQuad(m, faces[f].c, faces[f].v, faces[f].u, r, cells, cells);
    else addQuad(m, faces[f].c, faces[f].u, faces[f].v, r, cells, cells);
  }
}

// A closed UV sphere (outward), `seg` segments around y and `rings` rings, UVs = (longitude, latitude).
inline void addSphere(BlockMesh& m, glm::vec3 c, float r, int seg, int rings) {
  uint32_t src = addSource(m);
  uint32_t base = uint32_t(m.positions.size());
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= seg; ++i) {
      float th = float(M_PI) * j / rings, ph = 2.0f * float(M_PI) * i / seg;
      glm::vec3 n(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
      m.positions.push_back(c + r * n);
      m.normals.push_back(n);
      m.uvs.emplace_back(float(i) / seg, float(j) / rings);
    }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      uint32_t a = base + j * (seg + 1) + i, b = a + 1, cc = a + seg + 1, d = cc + 1;
      if (j != 0) m.triangles.emplace_back(a, cc, b), m.triSource.push_back(src);
      if (j != rings - 1) m.triangles.emplace_back(b, cc, d), m.triSource.push_back(src);
    }
}

inline void transformMesh(BlockMesh& m, float scale, glm::vec3 offset = glm::vec3(0)) {
  for (auto& p : m.positions) p = p * scale + offset;
}

// A scratch folder for one test, removed first.
inline std::filesystem::path scratchDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("aobake-test-" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void writeText(const std::filesystem::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

}  // namespace aobake::test
