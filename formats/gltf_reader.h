// glTF 2.0 input (.gltf and .glb, through tinygltf): flattens the default scene of a building block into
// one BlockMesh in block space. Handles matrix/TRS node transforms (and EXT_mesh_gpu_instancing),
// TRIANGLES/TRIANGLE_STRIP/TRIANGLE_FAN (POINTS and LINES are skipped with a warning), indexed and
// non-indexed primitives, interleaved buffer views, sparse accessors, normalized integer attributes
// (KHR_mesh_quantization), KHR_texture_transform on the baked UV set, data URIs and percent-encoded or
// Unicode file names. Morph targets are applied at their default weights and skinned meshes are placed
// in their rest pose (the joints' transforms), as a viewer shows the file without animation. Missing
// normals are computed with OpenMesh (angle-weighted, keeping the file's vertex splits). Every error names
// the file, mesh and primitive and is thrown as InputError.
//
// Required extensions: those the reader decodes (KHR_mesh_quantization, KHR_texture_transform,
// EXT_mesh_gpu_instancing) and those known not to change geometry (knownNonGeometryExtension: material,
// texture and light extensions) load; Draco and meshopt compression are refused with the way out; any
// other required extension is refused (exit 3) naming it and --ignore-extension, unless ignored.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bake/runtime/block_mesh.h"

namespace aobake {

struct GltfLoadOptions {
  int uvSet = 0;               // TEXCOORD_n read into BlockMesh::uvs; -1 reads none
  bool requireUv = true;       // a primitive without TEXCOORD_n is an error (else: the block has no UVs)
  bool allowExternal = false;  // accept buffer URIs that are absolute or leave the asset's folder
  // Required extensions (glTF's extensionsRequired) to load anyway, as if they were absent
  // (--ignore-extension). Without it, an asset requiring an extension the reader neither decodes nor
  // knows to leave geometry alone is refused, as glTF 2.0 asks of loaders (section 3.12).
  std::vector<std::string> ignoreExtensions;
  // Limits on the flattened block, checked before its arrays are allocated, so that a broken or hostile
  // file (an accessor count of 2^31 over a 12-byte buffer, a mesh instanced a million times) fails with
  // InputError instead of exhausting memory. The defaults are far beyond any building block; fuzzers
  // lower them to keep each input fast.
  size_t maxVertices = size_t(1) << 26;   // vertices of all placed primitives together
  size_t maxTriangles = size_t(1) << 27;  // triangles (before degenerate ones are skipped)
};

struct GltfLoadResult {
  BlockMesh mesh;
  std::vector<std::string> warnings;
  size_t degenerateTriangles = 0;   // zero-area triangles in 3D: skipped
  size_t skippedPrimitives = 0;     // POINTS / LINES primitives
  size_t computedNormals = 0;       // primitives whose normals were computed
  size_t nodeInstances = 0;         // mesh instances placed (nodes x GPU instances)
  std::vector<std::filesystem::path> files;  // the glTF file and every external buffer it read
  std::string filesHash;  // hashFiles(files) of the bytes this load read and decoded (no second read)
  // The external image files the asset refers to that exist (not read: the bake needs geometry only;
  // a level glTF copies them), for dependency files.
  std::vector<std::filesystem::path> images;
};

// Whether a required extension leaves geometry as the reader reads it: KHR_materials_* (any material
// extension), KHR_texture_basisu, EXT_texture_webp, EXT_texture_avif, KHR_lights_punctual, and the ones
// the reader decodes itself.
bool knownNonGeometryExtension(const std::string& name);

// Throws InputError with "FILE: mesh M "NAME" primitive P: what" style messages.
GltfLoadResult loadGltf(const std::filesystem::path& file, const GltfLoadOptions& options = {});

// The same from a file's bytes (what loadGltf calls after reading the file; fuzzers and tests call it
// without a file). `name` is the file as messages name it; external buffer URIs resolve against baseDir
// and, without allowExternal, must stay inside it. GltfLoadResult::files lists the external buffers
// read (loadGltf puts the glTF file itself first). Only InputError escapes for bad input.
GltfLoadResult loadGltfFromMemory(const std::vector<uint8_t>& bytes, const std::string& name,
                                  const std::filesystem::path& baseDir, const GltfLoadOptions& options = {});

// A triangle primitive's indices as triangles, three per triangle in file winding (glTF 2.0 section
// 3.7.2.1): mode 4 (TRIANGLES; indices past the last multiple of 3 are ignored), 5 (TRIANGLE_STRIP, every
// other triangle flipped to keep the winding) or 6 (TRIANGLE_FAN). Other modes give none. Shared by the
// reader and the UV writer, so both see the same triangles in the same order. A triangle list is moved
// through, not copied.
std::vector<uint32_t> expandTriangles(int mode, std::vector<uint32_t> indices);

// Bytes of one component of an accessor's componentType (glTF 2.0 section 3.6.2.2: 5120..5126), 0 for
// an unknown type. Shared by the reader and the UV writer.
int gltfComponentSize(int componentType);

}  // namespace aobake
