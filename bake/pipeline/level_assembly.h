// `aobake assemble`: a layout's instances composited from their blocks' maps and neighbours' grids
// (bake/compositor.h), written as INSTANCE.ao.exr / .ao.png for every instance some grid changes, a
// manifest.json (DESIGN.md 8) and optionally level.gltf. Everything is read and checked before anything
// is written, so a bad layout leaves the output folder untouched.
#pragma once

#include <chrono>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/runtime/compositor.h"
#include "bake/runtime/baked_block.h"
#include "bake/runtime/exr_io.h"
#include "bake/runtime/layout.h"

namespace aobake {

struct AssembleOptions {
  OcclusionModel model = OcclusionModel::Cone;  // --model: cone (T_clip) or simple (AO_j = A_j)
  GridLookup lookup = GridLookup::Plane;         // --lookup: plane (tangent-plane-aware) or plain (trilinear)
  double lookupOffset = 0.0;                     // --lookup-offset, in the neighbour grid's point spacings
  bool diagnostics = false;  // --diagnostics: INSTANCE.lookup.exr per written map (facing, occluders per texel)
  std::filesystem::path tclipFile;  // a table from `aobake tclip` read bilinearly; empty = the closed form
  bool gltf = false;                // also write level.gltf (+ level.bin)
  bool glb = false;                 // also write level.glb (maps embedded)
  // --previous: an earlier run's manifest.json. When its settings match, only the instances whose
  // neighbourhood changed since (moved, added, removed, or a block rebaked: Runtime's dirty marks) are
  // composited; the others keep that run's maps (copied when it wrote them to another folder). The
  // maps equal a full run's bit for bit. Settings that differ, or a manifest without the record of
  // matrices and block hashes, assemble everything (the manifest says why).
  std::filesystem::path previous;
  // --depfile: a Makefile-syntax dependency file, DIR/manifest.json depending on the layout, every
  // block's report, maps and grid, the T_clip table, and with gltf/glb the blocks' glTF files.
  std::filesystem::path depfile;
  std::string commandLine;
};

// Returns the manifest (also written to DIR/manifest.json). Throws InputError, OutputError, InterruptedError.
nlohmann::json assembleLevel(const std::filesystem::path& layout, const std::filesystem::path& outDir,
                             const AssembleOptions& opt, const ProgressFn& progress = {}, const LogFn& log = {});

// A file-name-safe stem for an instance's outputs.
std::string instanceFileStem(const std::string& name);

// The output stems of a layout's instances: file-name-safe and unique (NAME, NAME~2, ...).
std::vector<std::string> instanceFileStems(const Layout& layout);

// Finishes a manifest `m` (assemble's or reference's): writes level.gltf (+ level.bin, with `gltf`) and
// level.glb (with `glb`) in outDir (the layout's instances with blocks[instance.blockIndex]'s geometry and
// pngMaps[instance] as their occlusionTexture, formats/level_gltf.h, with `about` as asset.extras.aobake),
// logging the writer's warnings, adds their "gltf" and "glb" members and "seconds" since `start`, and
// writes outDir/manifest.json atomically.
void writeLevelManifest(nlohmann::json& m, const std::filesystem::path& outDir, const Layout& layout,
                        const std::vector<const BakedBlock*>& blocks, const std::vector<std::filesystem::path>& pngMaps,
                        bool gltf, bool glb, const nlohmann::json& about, const LogFn& log,
                        std::chrono::steady_clock::time_point start);

// For every block of a layout, how messages name it: by the first instance that uses it,
// "LAYOUT: instance 3 \"w0\", block \"wall\"".
std::vector<std::string> blockUses(const Layout& layout);

// Writes an instance's map as STEM.ao.exr (with the common header, `content` and `attributes`) and
// STEM.ao.png in `dir`; returns {exr, png}.
std::pair<std::filesystem::path, std::filesystem::path> writeInstanceMap(
    const std::filesystem::path& dir, const std::string& stem, int width, int height, std::vector<float> visibility,
    const std::string& content, const std::string& commandLine, const std::vector<ExrAttribute>& attributes);

// Reads a T_clip table written by `aobake tclip` (square, one channel, finite values in [0,1]).
std::vector<float> readTclipTable(const std::filesystem::path& file, int& size);

}  // namespace aobake
