// The assembled level as one glTF 2.0 file (`level.gltf` + `level.bin`, or `level.glb`) that any
// viewer opens: every instance's block geometry placed by its transform, each instance with its own
// material copies whose occlusionTexture is the instance's AO map (DESIGN.md section 4, "optionally a
// glTF of the level").
//
// What is carried from a block file: the default scene's node hierarchy (node transforms kept, copied
// per instance because a glTF node has one parent), EXT_mesh_gpu_instancing (accessors remapped), the
// meshes' triangle primitives with their morph targets and weights (the bake applied the default
// weights, as viewers do), materials (every property and extension kept; texture references
// remapped), textures, samplers and images (external URIs rewritten relative to the output folder,
// bufferView images copied, data URIs kept), and the accessors and bufferViews those need, whose bytes
// go once per block into the level's .bin (shared by all instances of the block). What is dropped, with
// a warning in the report: animations, skins (and JOINTS_n/WEIGHTS_n), cameras,
// KHR_lights_punctual lights, KHR_materials_variants, POINTS/LINES primitives (not baked either); nodes
// left with nothing to draw (a camera's, a light's) are left out without a warning.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "formats/file_util.h"  // fileUriReference

namespace aobake {

struct LevelGltfBlock {
  std::string name;                 // block name
  std::filesystem::path gltf;       // the block's glTF/GLB file (what it was baked from)
  int uvSet = 0;                    // TEXCOORD_n its AO maps are laid out on
};

struct LevelGltfInstance {
  std::string name;                 // unique instance name
  int block = 0;                    // index into blocks
  glm::dmat4 transform{1.0};        // block space -> world (column-major, glTF conventions)
  std::filesystem::path map;        // this instance's AO map (a PNG file: its own, or its block's own when
                                    // nothing changed it); relative paths are relative to the working folder
};

struct LevelGltfReport {
  size_t nodes = 0, meshes = 0, materials = 0, images = 0;  // counts in the written glTF
  size_t copiedImages = 0;  // image files copied into textures/ (they lay outside the output folder)
  std::vector<std::string> warnings;                        // what was dropped, viewer limits
};

// Writes target (level.gltf) and a binary buffer next to it (target stem + ".bin"), each atomically
// (temporary name, then rename; the .bin first, so a finished .gltf never points at a missing buffer).
// Image files outside the output folder (block textures, the maps of instances no neighbour changes) are
// copied into its textures/ folder, one copy per distinct content (named by the first 8 hex digits of
// its hash and the file's name), so the folder can be moved or sent.
// A target ending in ".glb" is instead one self-contained GLB whose BIN chunk holds the geometry, every
// AO map and every block image file of a known type (PNG, JPEG, or a file with a mimeType), so that a
// viewer loads one file however many instances there are (DESIGN.md section 4: three.js stops at about
// 1300 separate image files); data: and http: images stay as they are. The output folder is created
// when missing.
//
// Per instance: a node named after the instance whose `matrix` is the transform, written with full
// double precision (omitted when it is the identity); a transform with shear, which a glTF node matrix
// must not have, becomes two TRS nodes whose product is the transform (the outer one named after the
// instance, the inner one "NAME/shear"). Its children are copies of the block's scene roots. Material
// copies are named "INSTANCE/MATERIAL"; their occlusionTexture is {index: the map's texture, texCoord:
// uvSet}, with the KHR_texture_transform the bake applied to that UV set (the one on the block's
// occlusionTexture, else baseColor, normal, emissive, metallicRoughness texture reading that set),
// sampled with linear mipmapped filtering and clamp-to-edge wrapping (the maps' charts end in a gutter,
// not at a seam of a tiling texture). Map images are shared by the instances that use the same file.
//
// Throws InputError: a block file that cannot be read or is broken (file and element named), a block
// triangle primitive without TEXCOORD_uvSet, an instance whose block index, transform (non-finite,
// singular, not affine) or map (missing, not a PNG or JPEG file) is unusable (instance index, name and
// file named). Throws OutputError when an output cannot be written.
//
// `aobakeExtras` (an object, may be empty) is written as asset.extras.aobake: how the maps were made
// (assembled with which model and lookup, or the reference), so the file explains itself.
LevelGltfReport writeLevelGltf(const std::filesystem::path& target, const std::vector<LevelGltfBlock>& blocks,
                               const std::vector<LevelGltfInstance>& instances,
                               const nlohmann::json& aobakeExtras = nlohmann::json::object());

// The same level written to several targets (level.gltf and level.glb together), reading and importing
// every block once; one report per target, in order. A failure leaves the targets already written.
std::vector<LevelGltfReport> writeLevelGltfs(const std::vector<std::filesystem::path>& targets,
                                             const std::vector<LevelGltfBlock>& blocks,
                                             const std::vector<LevelGltfInstance>& instances,
                                             const nlohmann::json& aobakeExtras = nlohmann::json::object());

// Whether writeLevelGltf writes `target` as a GLB (its extension is .glb, any case).
bool isGlbTarget(const std::filesystem::path& target);


}  // namespace aobake
