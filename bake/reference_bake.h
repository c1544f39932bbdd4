// `aobake reference`: the ground truth the assembly approximates (DESIGN.md 5). The whole level is one
// Embree scene (bake/level_scene.h); every instance's texels (the same texel points its block's maps were
// baked from: the block's texels are rasterized again from its glTF with the recorded parameters) are
// traced against everything with the same ray distance, sampler and seed as the block bake. Writes
// INSTANCE.ao.exr / .ao.png for every instance and a manifest in the form of `assemble`'s.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "bake/block_bake.h"

namespace aobake {

struct ReferenceOptions {
  int samples = 0;            // rays per texel; 0 = each block's own bake setting (default 256 if adaptive)
  double targetError = 0.0;   // > 0: adaptive to this standard error instead
  int maxSamples = 16384;
  bool gltf = false;          // also write level.gltf (+ level.bin) with the reference maps
  bool glb = false;           // also write level.glb (maps embedded)
  std::string commandLine;
};

nlohmann::json referenceLevel(const std::filesystem::path& layout, const std::filesystem::path& outDir,
                              const ReferenceOptions& opt, const ProgressFn& progress = {}, const LogFn& log = {});

}  // namespace aobake
