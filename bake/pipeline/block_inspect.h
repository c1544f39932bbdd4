// What a glTF building block holds, for `aobake inspect BLOCK.glb`: its geometry as the bake will see it
// (triangles, vertices, bounds, primitives with their materials and sidedness, computed normals,
// skipped and degenerate elements, the reader's warnings) and, for every UV set it has, whether that
// set can carry an AO map (bake/uv_quality.h, measured at the given resolution), so a user knows before
// baking whether the block bakes as it is, with `--uv N`, or needs `--unwrap`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aobake {

struct BlockInspectOptions {
  int resolution = 512;        // the map resolution the UV sets are measured at (the bake's default)
  bool allowExternal = false;  // as `aobake bake --allow-external`
  std::vector<std::string> ignoreExtensions;  // as `aobake bake --ignore-extension`
};

// Throws InputError (the reader's messages) when the file cannot be loaded as a block.
nlohmann::json inspectBlock(const std::filesystem::path& file, const BlockInspectOptions& opt = {});

}  // namespace aobake
