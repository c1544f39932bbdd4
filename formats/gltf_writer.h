// A minimal glTF 2.0 binary (.glb) writer for BlockMesh: one mesh with a primitive per source
// (material), POSITION (with min/max), NORMAL, TEXCOORD_n when the mesh has UVs, uint32 indices. Used by
// the tests and sample generators to make blocks, and by the unwrapper's checks. Atomic write.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bake/runtime/block_mesh.h"

namespace aobake {

struct GlbWriteOptions {
  int uvSet = 0;                 // the TEXCOORD_n name the UVs are written as
  std::string generator = "aobake";
};

void writeGlb(const std::filesystem::path& target, const BlockMesh& mesh, const GlbWriteOptions& opt = {});

// The bytes of a GLB container holding `json` and `bin` (padded as the spec requires).
std::vector<uint8_t> makeGlb(const std::string& json, const std::vector<uint8_t>& bin);

}  // namespace aobake
