// The run-time assembly: see runtime.h.
#include "bake/runtime/runtime.h"

#include <algorithm>
#include <cmath>

#include "bake/runtime/errors.h"
#include "bake/runtime/file_io.h"
#include "bake/runtime/layout.h"

namespace fs = std::filesystem;

namespace aobake {

int Runtime::addBlock(BakedBlock&& b) {
  if (findBlock(b.name) >= 0) throw InputError("block \"" + b.name + "\" is loaded already");
  if (!blocks_.empty()) requireSameDistance(blocks_[0], b, "block \"" + b.name + "\"");
  if (b.hasGrid) {
    const AoGrid& g = b.grid;
    for (int a = 0; a < 3; ++a)
      if (g.res[a] > 1) maxCell_ = std::max(maxCell_, (double(g.bounds.hi[a]) - double(g.bounds.lo[a])) / double(g.res[a] - 1));
  }
  blocks_.push_back(std::move(b));
  frames_.push_back(blocks_.back().hasGrid ? std::make_unique<GridFrame>(blocks_.back().grid) : nullptr);
  preps_.push_back(std::make_unique<BlockPrep>(compositeBlock(blocks_.size() - 1)));
  return int(blocks_.size() - 1);
}

int Runtime::loadBlock(const fs::path& report, const std::string& name) {
  return addBlock(readBakedBlock(report, true, name));
}

int Runtime::addBlock(const BlockData& d) {
  if (d.name.empty()) throw InputError("a block needs a name");
  if (d.width <= 0 || d.height <= 0 || d.width > 16384 || d.height > 16384)
    throw InputError("block \"" + d.name + "\": map size " + std::to_string(d.width) + " x " + std::to_string(d.height) +
                     " (1 to 16384 each)");
  if (!d.visibility || !d.position || !d.normal || !d.covered)
    throw InputError("block \"" + d.name + "\": visibility, position, normal and coverage are required");
  if (!(d.distance > 0) || std::isnan(d.distance)) throw InputError("block \"" + d.name + "\": distance must be positive");
  BakedBlock b;
  b.name = d.name;
  b.width = d.width, b.height = d.height;
  b.distance = d.distance;
  const size_t N = size_t(d.width) * size_t(d.height);
  b.visibility.assign(d.visibility, d.visibility + N);
  b.position.resize(N), b.normal.resize(N), b.covered.resize(N), b.surface.resize(N);
  for (size_t t = 0; t < N; ++t) {
    b.position[t] = {d.position[3 * t], d.position[3 * t + 1], d.position[3 * t + 2]};
    b.normal[t] = {d.normal[3 * t], d.normal[3 * t + 1], d.normal[3 * t + 2]};
    b.covered[t] = d.covered[t] != 0;
    b.surface[t] = d.surface ? d.surface[t] != 0 : b.normal[t] != glm::vec3(0.0f);
    if (!std::isfinite(b.visibility[t]) || !std::isfinite(b.position[t].x) || !std::isfinite(b.position[t].y) ||
        !std::isfinite(b.position[t].z) || !std::isfinite(b.normal[t].x) || !std::isfinite(b.normal[t].y) ||
        !std::isfinite(b.normal[t].z))
      throw InputError("block \"" + d.name + "\": texel " + std::to_string(t) + " is not finite");
  }
  b.hasGrid = d.hasGrid;
  if (d.hasGrid) {
    const AoGrid& g = d.grid;
    if (g.res.x < 1 || g.res.y < 1 || g.res.z < 1 || g.A.size() != g.points() ||
        (g.hasDirection && g.d.size() != g.points()) || g.bounds.empty())
      throw InputError("block \"" + d.name + "\": the grid's sizes do not match its resolution");
    for (size_t n = 0; n < g.points(); ++n)
      if (!(g.A[n] >= 0.0f && g.A[n] <= 1.0f) ||
          (g.hasDirection && !(std::isfinite(g.d[n].x) && std::isfinite(g.d[n].y) && std::isfinite(g.d[n].z))))
        throw InputError("block \"" + d.name + "\": grid point " + std::to_string(n) + " is not a finite occlusion in [0, 1]");
    b.grid = g;
  }
  return addBlock(std::move(b));
}

const BakedBlock& Runtime::block(int id) const {
  if (id < 0 || size_t(id) >= blocks_.size()) throw std::out_of_range("no block " + std::to_string(id));
  return blocks_[size_t(id)];
}

int Runtime::findBlock(const std::string& name) const {
  for (size_t b = 0; b < blocks_.size(); ++b)
    if (blocks_[b].name == name) return int(b);
  return -1;
}

void Runtime::checkInstance(int instance) const {
  if (!hasInstance(instance)) throw std::out_of_range("no instance " + std::to_string(instance));
}

bool Runtime::hasInstance(int instance) const {
  return instance >= 0 && size_t(instance) < instances_.size() && instances_[size_t(instance)].alive;
}

int Runtime::instanceBlock(int instance) const {
  checkInstance(instance);
  return instances_[size_t(instance)].block;
}

const glm::dmat4& Runtime::instanceTransform(int instance) const {
  checkInstance(instance);
  return instances_[size_t(instance)].transform;
}

const std::string& Runtime::instanceName(int instance) const {
  checkInstance(instance);
  return instances_[size_t(instance)].name;
}

int Runtime::findInstance(const std::string& name) const {
  for (size_t i = 0; i < instances_.size(); ++i)
    if (instances_[i].alive && instances_[i].name == name) return int(i);
  return -1;
}

void Runtime::markAround(const Instance& changed) {
  const BakedBlock& B = blocks_[size_t(changed.block)];
  if (B.hasGrid) touchRegion(transformBox(B.grid.bounds, changed.transform), true);  // else it casts nothing
}

void Runtime::markRegion(const Box3& world) { touchRegion(world, false); }

void Runtime::touchRegion(const Box3& world, bool owners) {
  if (world.empty()) return;
  Box3 region = world;
  const float grow = float(maxCell_);
  region.lo -= glm::vec3(grow), region.hi += glm::vec3(grow);
  size_t dense = 0;  // the instance's place among the live ones, which the owner tables go by
  for (Instance& o : instances_) {
    if (!o.alive) continue;
    if (!o.dirty && region.overlaps(transformBox(preps_[size_t(o.block)]->texelBounds, o.transform))) o.dirty = true;
    // The owner tables a change here can alter: those of the grids that overlap it (the compositor looks
    // for a grid's owners among the instances whose grid boxes overlap it).
    const BakedBlock& C = blocks_[size_t(o.block)];
    if (owners && dense < owners_.tables.size() && owners_.tables[dense] && C.hasGrid &&
        region.overlaps(transformBox(C.grid.bounds, o.transform)))
      owners_.tables[dense] = nullptr;
    ++dense;
  }
}

void Runtime::markClean() {
  for (Instance& o : instances_) o.dirty = false;
}

Box3 Runtime::gridBox(int instance) const {
  checkInstance(instance);
  const Instance& in = instances_[size_t(instance)];
  const BakedBlock& B = blocks_[size_t(in.block)];
  return B.hasGrid ? transformBox(B.grid.bounds, in.transform) : Box3{};
}

int Runtime::addInstance(int block, const glm::dmat4& transform, const std::string& name) {
  if (block < 0 || size_t(block) >= blocks_.size()) throw InputError("no block " + std::to_string(block));
  checkTransform(transform, "instance of block \"" + blocks_[size_t(block)].name + "\"");
  Instance in;
  in.block = block;
  in.transform = transform;
  in.name = name.empty() ? blocks_[size_t(block)].name + "-" + std::to_string(instances_.size()) : name;
  if (findInstance(in.name) >= 0) throw InputError("instance name \"" + in.name + "\" is taken");
  in.alive = true;
  in.dirty = true;
  instances_.push_back(in);
  // Its owner table, at the end of the dense order (kept only while the tables match the live instances).
  ++alive_;
  if (owners_.tables.size() + 1 == alive_) owners_.tables.push_back(nullptr);
  markAround(instances_.back());
  return int(instances_.size() - 1);
}

void Runtime::moveInstance(int instance, const glm::dmat4& transform) {
  checkInstance(instance);
  checkTransform(transform, "instance \"" + instances_[size_t(instance)].name + "\"");
  Instance& in = instances_[size_t(instance)];
  if (in.transform == transform) return;
  markAround(in);  // where it was
  in.transform = transform;
  in.dirty = true;
  markAround(in);  // where it is
}

void Runtime::removeInstance(int instance) {
  checkInstance(instance);
  Instance& in = instances_[size_t(instance)];
  markAround(in);
  in.alive = false;
  in.dirty = false;
  --alive_;
  owners_.tables.clear();  // the instances after it shift in the dense order that the tables refer to
}

std::vector<int> Runtime::loadLayout(const fs::path& file) {
  const Layout layout = readLayout(file);
  std::vector<int> blockOf(layout.blockNames.size());
  for (size_t b = 0; b < layout.blockNames.size(); ++b) {
    const std::string& name = layout.blockNames[b];
    int id = findBlock(name);
    if (id < 0) {
      try {
        id = loadBlock(layout.blocks.at(name), name);
      } catch (const InputError& e) {
        throw InputError(pathString(file) + ": block \"" + name + "\": " + e.what());
      }
    }
    blockOf[b] = id;
  }
  std::vector<int> ids;
  for (size_t i = 0; i < layout.instances.size(); ++i) {
    const LayoutInstance& li = layout.instances[i];
    try {
      ids.push_back(addInstance(blockOf[size_t(li.blockIndex)], li.transform, li.name));
    } catch (const InputError& e) {
      throw InputError(pathString(file) + ": " + describeInstance(i, li.name) + ": " + e.what());
    }
  }
  return ids;
}

std::vector<int> Runtime::dirty() const {
  std::vector<int> out;
  for (size_t i = 0; i < instances_.size(); ++i)
    if (instances_[i].alive && instances_[i].dirty) out.push_back(int(i));
  return out;
}

CompositeBlock Runtime::compositeBlock(size_t b) const {
  const BakedBlock& B = blocks_[b];
  return {B.width, B.height, B.visibility.data(), B.position.data(), B.normal.data(), B.surface.data(), B.covered.data(),
          B.hasGrid ? &B.grid : nullptr, frames_[b].get(), b < preps_.size() ? preps_[b].get() : nullptr};
}

void Runtime::composite(const std::vector<int>& which, const std::function<void(const Result&)>& sink,
                        const ProgressFn& progress) {
  for (int i : which) checkInstance(i);
  std::vector<CompositeBlock> cblocks(blocks_.size());
  for (size_t b = 0; b < blocks_.size(); ++b) cblocks[b] = compositeBlock(b);
  // The live instances, densely and in id order (so each product runs over its neighbours in the order
  // a layout of the same instances gives: the maps equal `aobake assemble`'s).
  std::vector<CompositeInstance> cinst;
  std::vector<int> idOf;
  std::vector<size_t> denseOf(instances_.size(), SIZE_MAX);
  for (size_t i = 0; i < instances_.size(); ++i)
    if (instances_[i].alive) {
      denseOf[i] = cinst.size();
      cinst.push_back({instances_[i].block, instances_[i].transform});
      idOf.push_back(int(i));
    }
  std::vector<size_t> only;
  for (int i : which) only.push_back(denseOf[size_t(i)]);
  CompositeOptions co = options;
  co.only = &only;
  co.ownerCache = &owners_;
  co.diagnostics = false;
  compositeLevel(cblocks, cinst, co, [&](InstanceComposite&& r) {
    Result res;
    res.instance = idOf[r.instance];
    res.visibility = &r.visibility;
    res.changedTexels = r.changedTexels;
    res.evaluations = r.evaluations;
    for (uint32_t j : r.neighbours) res.neighbours.push_back(idOf[j]);
    instances_[size_t(res.instance)].dirty = false;
    sink(res);
  }, progress);
}

}  // namespace aobake
