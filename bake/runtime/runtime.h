// The run-time assembly an engine embeds (the C API in aobake_runtime.h wraps this class): blocks, the
// instances of a level, and their composited AO maps (DESIGN.md 4), kept up to date incrementally.
//
// A block is what `aobake bake` wrote for it (its own AO map, position and normal maps, coverage, and
// its AO grid), read from its NAME.bake.json or handed in from memory. Instances place blocks in the
// level with 4x4 matrices (double precision). composite() writes an instance's map into a caller's
// buffer: the same floats `aobake assemble` writes for the same layout and options.
//
// Incremental updates: each change (add, move, remove an instance) marks dirty every instance whose map
// it can change: the instance itself, and every instance whose texels lie within the changed instance's
// world grid box (old and new place) grown by the largest grid cell of any block (grid points of a
// neighbour that fall in the changed instance's solid drop out of lookups, DESIGN.md 4). dirty() lists
// them; compositing an instance clears its mark. What compositing derives from the level is kept
// between calls: per block at load (BlockPrep, GridFrame), and per instance the owner tables (which
// neighbour's solid each of its grid points lies in), dropped for every instance whose grid box a change
// overlaps (all of them on a removal). So a call after a small change only does the lookups.
//
// Not thread-safe: one call at a time per Runtime (its compositing itself runs in parallel through the
// ParallelFor hook, or TBB). Distinct Runtime objects are independent.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bake/runtime/baked_block.h"
#include "bake/runtime/compositor.h"

namespace aobake {

// A block handed in from memory (arrays W*H, row-major, row 0 = top = v 0, as the map files hold them).
// Everything is copied.
struct BlockData {
  std::string name;
  int width = 0, height = 0;
  const float* visibility = nullptr;  // the block's own map V (W*H)
  const float* position = nullptr;    // block-space positions, xyz per texel (3*W*H)
  const float* normal = nullptr;      // block-space unit normals, xyz per texel (3*W*H)
  const uint8_t* covered = nullptr;   // 1 where the texel is covered (W*H)
  const uint8_t* surface = nullptr;   // 1 where covered or gutter (W*H); null: from the normals (non-zero)
  float distance = 1.0f;              // the ray distance D of the bake
  bool hasGrid = false;
  AoGrid grid;                        // when hasGrid
};

class Runtime {
 public:
  CompositeOptions options;  // model, lookup, offset, T_clip table, parallel hook (`only` and diagnostics are set per call)

  // Reads NAME.bake.json and the maps and grid it lists; returns the block's id. `name` empty: the report's.
  int loadBlock(const std::filesystem::path& report, const std::string& name = "");
  int addBlock(const BlockData& data);
  // A block read already (readBakedBlock; its grid required for it to cast on others): moved in.
  int addBlock(BakedBlock&& block);
  size_t blockCount() const { return blocks_.size(); }
  const BakedBlock& block(int id) const;
  // The id of the block of that name, or -1.
  int findBlock(const std::string& name) const;

  // Instances: ids stay valid until removed (removed ids are not reused).
  int addInstance(int block, const glm::dmat4& transform, const std::string& name = "");
  void moveInstance(int instance, const glm::dmat4& transform);
  void removeInstance(int instance);
  bool hasInstance(int instance) const;
  size_t instanceSlots() const { return instances_.size(); }
  int instanceBlock(int instance) const;
  const glm::dmat4& instanceTransform(int instance) const;
  const std::string& instanceName(int instance) const;
  int findInstance(const std::string& name) const;

  // Reads a layout file: loads the blocks it uses (those of a name already loaded are reused) and adds
  // its instances in order; returns their ids.
  std::vector<int> loadLayout(const std::filesystem::path& layout);

  // Instances whose map may have changed since they were last composited (ascending).
  std::vector<int> dirty() const;
  // Clears every mark: for a level restored with maps that are current (e.g. from a cache or an earlier
  // run's manifest, as `aobake assemble --previous` does).
  void markClean();
  // Marks every instance whose texels lie within this world box grown by the largest grid cell: what a
  // change there can reach (a removed instance of a block that is no longer loaded, given its old box).
  void markRegion(const Box3& world);
  // The instance's world grid box (empty when its block has no grid: it casts on nothing).
  Box3 gridBox(int instance) const;

  // Composites these instances; sink(id, V) gets each map (W*H floats of its block, valid during the
  // call), ascending by id. Clears their dirty marks.
  struct Result {
    int instance;
    const std::vector<float>* visibility;
    size_t changedTexels;
    uint64_t evaluations;         // texel-neighbour evaluations
    std::vector<int> neighbours;  // instances whose grid changed at least one texel
  };
  void composite(const std::vector<int>& instances, const std::function<void(const Result&)>& sink,
                 const ProgressFn& progress = {});

 private:
  struct Instance {
    int block = -1;
    glm::dmat4 transform{1.0};
    std::string name;
    bool alive = false;
    bool dirty = false;
  };
  void markAround(const Instance& changed);
  // Marks the instances whose texels lie within this world box grown by the largest grid cell, and with
  // `owners` drops the owner tables of the grids that overlap it.
  void touchRegion(const Box3& world, bool owners);
  void checkInstance(int instance) const;
  std::vector<BakedBlock> blocks_;
  std::vector<std::unique_ptr<GridFrame>> frames_;  // per block with a grid: its lookup frame, made at load
  std::vector<std::unique_ptr<BlockPrep>> preps_;  // per block: what the compositor derives from it, made at load
  // The compositor's view of block b (its arrays, grid, frame and prep: the prep once made).
  CompositeBlock compositeBlock(size_t b) const;
  std::vector<Instance> instances_;
  double maxCell_ = 0.0;           // the largest grid point spacing of any block's grid
  OwnerCache owners_;              // the compositor's owner tables, by dense index (live instances in id order)
  size_t alive_ = 0;               // live instances
};

}  // namespace aobake
