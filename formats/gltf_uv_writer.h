// Writes a copy of a glTF block (.gltf or .glb in) as a .glb with one more TEXCOORD set, leaving
// everything else as it was: the original JSON (through nlohmann::ordered_json, key order kept) and the
// original buffer bytes; new bufferViews and accessors are appended after them. The file is not
// re-encoded through tinygltf's writer, so materials, nodes, extensions and extras are untouched.
//
// Per primitive the caller gives the new UV of every triangle corner, for the triangles the glTF reader
// produced (formats/gltf_reader.h: strips and fans expanded, zero-area triangles skipped, the winding of
// mirrored instances flipped back), each with the index the reader recorded for it among the primitive's
// triangles (BlockMesh::triInPrimitive). Where the primitive's vertices are split (below), each triangle
// is placed by that index, and one whose vertices are not that triangle's is an error; otherwise only
// the vertex indices are used.
//   - When every vertex of the primitive gets one UV, only TEXCOORD_N is added (an accessor of float VEC2
//     with one element per vertex; vertices no kept triangle uses get (0, 0)).
//   - When a vertex needs several UVs (it lies on a chart seam), the primitive's vertices are split: the
//     original vertices keep their indices (with the UV of their first corner) and the extra copies are
//     appended; every attribute of the primitive (and of its morph targets) gets a new accessor holding
//     the original elements' bytes per new vertex (same componentType, type, normalized, min and max), and
//     new indices (unsigned short, or unsigned int past 65535 vertices) replace the old ones; strips and
//     fans become TRIANGLES (mode 4). Zero-area triangles the reader skipped are kept.
// Buffers: all buffers (the GLB's BIN chunk, data URIs, external files) are concatenated into the
// output's single BIN chunk (each starting on a 16-byte boundary) and the bufferViews re-pointed; a file
// with a single GLB buffer keeps its offsets. Relative image URIs are rewritten to stay valid from the
// output's folder (the images themselves are not copied).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace aobake {

struct PrimitiveUvTriangle {
  uint32_t index = 0;  // which of the primitive's triangles (BlockMesh::triInPrimitive, the reader's record)
  uint32_t v[3];     // the primitive's own vertex indices, in the order the reader's BlockMesh has them
  glm::vec2 uv[3];   // the new UV of each corner
};

struct PrimitiveUvs {
  int mesh = -1, primitive = -1;
  std::vector<PrimitiveUvTriangle> triangles;  // any order; each triangle at most once
};

struct GltfUvWriteStats {
  int uvSet = -1;
  size_t primitives = 0;        // primitives that got the new set
  size_t splitPrimitives = 0;   // of which had their vertices split
  size_t addedVertices = 0;     // vertex copies added by the splits
  std::vector<std::string> warnings;
};

// The parsed input; throws InputError (file and element named) when it cannot be read.
class GltfUvWriter {
 public:
  explicit GltfUvWriter(const std::filesystem::path& in, bool allowExternal = false);
  ~GltfUvWriter();
  GltfUvWriter(const GltfUvWriter&) = delete;
  GltfUvWriter& operator=(const GltfUvWriter&) = delete;

  // Vertices (POSITION count) of mesh m primitive p; -1 when it does not exist.
  long vertexCount(int mesh, int primitive) const;
  // The lowest n such that none of the given primitives has TEXCOORD_n.
  int firstFreeUvSet(const std::vector<std::pair<int, int>>& primitives) const;

  // Writes the copy to outGlb (atomically) with the UVs as TEXCOORD_uvSet on the given primitives.
  // uvSet < 0: firstFreeUvSet of those primitives. A set that a primitive already has is replaced,
  // unless a texture of its material reads it (InputError); a set beyond the first free one is refused
  // (glTF requires consecutive TEXCOORD_n).
  GltfUvWriteStats write(const std::filesystem::path& outGlb, const std::vector<PrimitiveUvs>& uvs, int uvSet) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aobake
