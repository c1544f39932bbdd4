// A baked block as later stages read it back: its NAME.bake.json and the outputs it lists (AO map,
// position and normal maps, grid). Used by the assembly and the reference bake.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "bake/runtime/ao_grid.h"

namespace aobake {

struct BakedBlock {
  std::string name;
  std::filesystem::path report;   // NAME.bake.json
  nlohmann::json json;            // its content
  std::filesystem::path input;    // the glTF the maps were baked from (resolved)
  int uvSet = 0;
  float distance = 1.0f;
  std::filesystem::path aoExr, aoPng;  // the block's own map
  int width = 0, height = 0;
  std::vector<float> visibility;
  std::vector<glm::vec3> position, normal;
  std::vector<uint8_t> covered;   // coverage channel = 1
  std::vector<uint8_t> surface;   // covered or gutter (the normal map holds a unit normal)
  bool hasGrid = false;
  AoGrid grid;
};

// Reads NAME.bake.json and its outputs. `name` is the block's name in the layout that uses it (which its
// instances and the manifests use); empty: the name the report records (its file stem). Throws InputError
// naming the file.
BakedBlock readBakedBlock(const std::filesystem::path& report, bool needGrid, const std::string& name = "");

// Throws InputError when `other` was baked with another ray distance D than `first`: grids and maps of
// different D neither composite nor trace as one level (assemble and reference). `where` names `other`'s
// first use in the layout.
void requireSameDistance(const BakedBlock& first, const BakedBlock& other, const std::string& where);

// An AO map file (a block's NAME.ao.exr or an instance's map): its visibility plane, channel Y.
struct AoMap {
  int width = 0, height = 0;
  std::vector<float> visibility;
};

// Throws InputError naming the file when it has no channel Y or a texel that is not finite.
AoMap readAoMap(const std::filesystem::path& file);

// Bytes readBakedBlock will hold for a report (from its recorded resolution and grid), for the memory check.
size_t bakedBlockBytes(const nlohmann::json& report);

}  // namespace aobake
