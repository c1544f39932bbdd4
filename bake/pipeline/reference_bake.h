// `aobake reference`: the ground truth the assembly approximates (DESIGN.md 5). The whole level is one
// Embree scene (bake/level_scene.h); every instance's texels (the same texel points its block's maps were
// baked from: the block's texels are rasterized again from its glTF with the recorded parameters) are
// traced against everything with the same ray distance, sampler and seed as the block bake. Writes
// INSTANCE.ao.exr / .ao.png for every instance and a manifest in the form of `assemble`'s.
//
// Hidden texels (DESIGN.md 5): a texel is hidden when it is in contact with another instance (the probe
// of bake/contact_probe.h finds a neighbour's surface within the contact distance along its normal) or
// enclosed (more than half of its rays hit a back face or hit nearer than the contact distance). The
// contact distance is `contactFraction` of D, or of the receiver block's size when D is unbounded.
// Hidden texels get V = 0 (no light reaches a face pressed against a neighbour; a literal ray tracer
// would call a chair's foot on a floor open, V ~ 1, since its offset ray origins start beyond the floor)
// and INSTANCE.hidden.exr (channel Y: 1 = hidden, 0 = visible or not covered) marks them, so that
// `aobake compare` can leave them out of its visible figures. The manifest counts them per instance
// (hiddenTexels = contactTexels + enclosedTexels - both) and in its totals.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/shard.h"

namespace aobake {

struct ReferenceOptions {
  int samples = 0;            // rays per texel; 0 (and no targetError) = each block's own bake setting,
                              // fixed or adaptive (its target error and cap)
  double targetError = 0.0;   // > 0: adaptive to this standard error instead
  int maxSamples = 16384;
  double contactFraction = 0.01;  // contact distance as a fraction of D (or of the block size, D = inf);
                                  // 0 = no hidden texels (the literal AO of every texel)
  bool gltf = false;          // also write level.gltf (+ level.bin) with the reference maps
  bool glb = false;           // also write level.glb (maps embedded)
  std::string isa;            // --isa: Embree's instruction set (BakeOptions::isa)
  // --shard I/N: trace only the instances k with k mod N = I (layout order) and write their maps and
  // manifest.shard-I-of-N.json instead of manifest.json (no level glTF); mergeReferenceShards joins them.
  Shard shard;
  std::string commandLine;
};

nlohmann::json referenceLevel(const std::filesystem::path& layout, const std::filesystem::path& outDir,
                              const ReferenceOptions& opt, const ProgressFn& progress = {}, const LogFn& log = {});

// `aobake reference LAYOUT -o DIR --merge`: joins the N shard manifests in DIR (all of 0..N-1, of this
// layout, with the same settings) into manifest.json (and level.gltf / .glb with opt.gltf / glb), equal
// to one run's but for its timings, and removes them. Throws InputError naming what is missing or differs.
nlohmann::json mergeReferenceShards(const std::filesystem::path& layout, const std::filesystem::path& outDir,
                                    const ReferenceOptions& opt, const LogFn& log = {});

// The name a shard's manifest has: manifest.shard-I-of-N.json.
std::string shardManifestName(const Shard& s);

}  // namespace aobake
