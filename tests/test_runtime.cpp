// The run-time library through its C API (aobake_runtime.h): errors as status codes with messages,
// blocks from files and from memory giving the same maps, a caller's task hook giving the same maps as
// the default loop, incremental dirty marks after moves and removals, and the owner tables the Runtime
// keeps between calls giving the maps of a fresh level.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <string>
#include <vector>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/runtime/aobake_runtime.h"
#include "bake/runtime/aobake_runtime.hpp"
#include "bake/runtime/runtime.h"
#include "formats/gltf_writer.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;

namespace {

// A floor and a wall, baked small into a folder of the running test's own (ctest runs each test as
// its own process, in parallel).
const fs::path& kit() {
  static const fs::path dir = [] {
    const fs::path d = scratchDir(std::string("runtime-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    BlockMesh floor, wall;
    addQuad(floor, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, {0, 0, 1, 1});
    addBox(wall, {-2, 0, -0.1f}, {2, 2, 0.1f}, false);
    writeGlb(d / "floor.glb", floor);
    writeGlb(d / "wall.glb", wall);
    BakeOptions o;
    o.resolution = 32, o.samples = 16, o.distance = 1.0f, o.gridPoints = 16, o.gridSamples = 256;
    bakeBlockFile(d / "floor.glb", d, o);
    bakeBlockFile(d / "wall.glb", d, o);
    return d;
  }();
  return dir;
}

std::array<double, 16> translation(double x, double y, double z) {
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1};
}

std::vector<float> composite(aobake_runtime* rt, int instance) {
  int block = -1, w = 0, h = 0;
  EXPECT_EQ(aobake_runtime_instance_block(rt, instance, &block), AOBAKE_OK);
  EXPECT_EQ(aobake_runtime_block_size(rt, block, &w, &h), AOBAKE_OK);
  std::vector<float> v(size_t(w) * size_t(h), -1.0f);
  float* out = v.data();
  EXPECT_EQ(aobake_runtime_composite(rt, &instance, 1, &out), AOBAKE_OK) << aobake_runtime_last_error(rt);
  return v;
}

std::vector<int> dirty(aobake_runtime* rt) {
  size_t n = 0;
  EXPECT_EQ(aobake_runtime_dirty(rt, nullptr, 0, &n), AOBAKE_OK);
  std::vector<int> ids(n);
  EXPECT_EQ(aobake_runtime_dirty(rt, ids.data(), n, &n), AOBAKE_OK);
  return ids;
}

// A floor with a wall at its edge; returns the runtime and sets the ids.
aobake_runtime* level(int& floor, int& wall) {
  aobake_runtime* rt = nullptr;
  EXPECT_EQ(aobake_runtime_create(&rt), AOBAKE_OK);
  int fb = -1, wb = -1;
  EXPECT_EQ(aobake_runtime_load_block(rt, (kit() / "floor.bake.json").c_str(), nullptr, &fb), AOBAKE_OK)
      << aobake_runtime_last_error(rt);
  EXPECT_EQ(aobake_runtime_load_block(rt, (kit() / "wall.bake.json").c_str(), nullptr, &wb), AOBAKE_OK);
  EXPECT_EQ(aobake_runtime_add_instance(rt, fb, translation(0, 0, 0).data(), "floor", &floor), AOBAKE_OK);
  EXPECT_EQ(aobake_runtime_add_instance(rt, wb, translation(0, 0, -2.1).data(), "wall", &wall), AOBAKE_OK);
  return rt;
}

}  // namespace

TEST(RuntimeC, ErrorsAreStatusesWithMessages) {
  EXPECT_EQ(aobake_runtime_create(nullptr), AOBAKE_ERROR_ARGUMENT);
  EXPECT_EQ(aobake_runtime_set_model(nullptr, AOBAKE_MODEL_CONE), AOBAKE_ERROR_ARGUMENT);
  aobake_runtime* rt = nullptr;
  ASSERT_EQ(aobake_runtime_create(&rt), AOBAKE_OK);
  EXPECT_STREQ(aobake_runtime_last_error(rt), "");
  size_t n = 7;
  EXPECT_EQ(aobake_runtime_load_layout(rt, "/nonexistent/level.json", nullptr, 0, &n), AOBAKE_ERROR_INPUT);
  EXPECT_NE(std::string(aobake_runtime_last_error(rt)).find("/nonexistent/level.json"), std::string::npos)
      << aobake_runtime_last_error(rt);
  EXPECT_EQ(aobake_runtime_move_instance(rt, 3, translation(0, 0, 0).data()), AOBAKE_ERROR_ARGUMENT);
  EXPECT_NE(std::string(aobake_runtime_last_error(rt)).find("no instance 3"), std::string::npos);
  EXPECT_EQ(aobake_runtime_set_lookup(rt, AOBAKE_LOOKUP_PLANE, 2.0), AOBAKE_ERROR_ARGUMENT);
  EXPECT_EQ(aobake_runtime_add_instance(rt, 0, translation(0, 0, 0).data(), nullptr, nullptr), AOBAKE_ERROR_ARGUMENT);
  int b = -1;
  ASSERT_EQ(aobake_runtime_load_block(rt, (kit() / "floor.bake.json").c_str(), nullptr, &b), AOBAKE_OK);
  double flat[16] = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // y squashed to 0
  EXPECT_EQ(aobake_runtime_add_instance(rt, b, flat, nullptr, nullptr), AOBAKE_ERROR_INPUT);
  EXPECT_NE(std::string(aobake_runtime_last_error(rt)).find("the transform is singular"), std::string::npos)
      << aobake_runtime_last_error(rt);
  aobake_block_desc d{};
  d.name = "empty";
  EXPECT_EQ(aobake_runtime_add_block(rt, &d, nullptr), AOBAKE_ERROR_INPUT);
  EXPECT_NE(std::string(aobake_runtime_last_error(rt)).find("block \"empty\""), std::string::npos);
  aobake_runtime_destroy(rt);
  aobake_runtime_destroy(nullptr);
}

TEST(RuntimeC, WallDarkensTheFloorAndTaskHookGivesTheSameMap) {
  int floor = -1, wall = -1;
  aobake_runtime* rt = level(floor, wall);
  const std::vector<float> v = composite(rt, floor);
  float minV = 1.0f;
  for (float x : v) minV = std::min(minV, x);
  // The floor texel nearest the wall (6.25 cm from its face): V = 0.540 by quadrature of the 4 x 2 m wall
  // within D = 1. Measured 0.486: the cone's known over-darkening at a wall's foot (+0.04 at the exact
  // point, analysis/angular_models.py) plus the 256-ray grid's noise (standard error of A 0.027).
  std::printf("floor by the wall: min V %.4f (quadrature 0.540)\n", minV);
  EXPECT_NEAR(minV, 0.540, 0.07);
  // A serial hook that counts its calls: the same floats as the default (TBB) loop.
  static std::atomic<int> calls{0};
  auto hook = [](void*, size_t n, size_t grain, aobake_range_fn body, void* ctx) {
    ++calls;
    for (size_t b = 0; b < n; b += grain) body(ctx, b, std::min(n, b + grain));
  };
  ASSERT_EQ(aobake_runtime_set_task_hook(rt, hook, nullptr), AOBAKE_OK);
  const std::vector<float> h = composite(rt, floor);
  EXPECT_GT(calls.load(), 0);
  const int twice[2] = {floor, floor};
  std::vector<float> scratch(v.size());
  float* outs[2] = {scratch.data(), scratch.data()};
  EXPECT_EQ(aobake_runtime_composite(rt, twice, 2, outs), AOBAKE_ERROR_ARGUMENT);
  EXPECT_NE(std::string(aobake_runtime_last_error(rt)).find("listed twice"), std::string::npos);
  EXPECT_EQ(std::memcmp(v.data(), h.data(), v.size() * sizeof(float)), 0);
  aobake_runtime_destroy(rt);
}

TEST(RuntimeC, BlockFromMemoryGivesTheSameMapAsFromFiles) {
  int floor = -1, wall = -1;
  aobake_runtime* rt = level(floor, wall);
  const std::vector<float> fromFiles = composite(rt, floor);
  // The wall block handed in as arrays (read back through the C++ side of the same files).
  Runtime cpp;
  const BakedBlock& B = cpp.block(cpp.loadBlock(kit() / "wall.bake.json"));
  std::vector<float> pos, nrm, gd;
  for (size_t t = 0; t < B.position.size(); ++t)
    for (int a = 0; a < 3; ++a) pos.push_back(B.position[t][a]), nrm.push_back(B.normal[t][a]);
  for (const glm::vec3& d : B.grid.d)
    for (int a = 0; a < 3; ++a) gd.push_back(d[a]);
  aobake_block_desc d{};
  d.name = "wall-from-memory";
  d.width = B.width, d.height = B.height;
  d.visibility = B.visibility.data(), d.position = pos.data(), d.normal = nrm.data();
  d.covered = B.covered.data(), d.surface = B.surface.data(), d.distance = B.distance;
  for (int a = 0; a < 3; ++a) d.grid_res[a] = B.grid.res[a], d.grid_min[a] = B.grid.bounds.lo[a], d.grid_max[a] = B.grid.bounds.hi[a];
  d.grid_A = B.grid.A.data(), d.grid_d = gd.data();
  int mb = -1, mi = -1;
  ASSERT_EQ(aobake_runtime_add_block(rt, &d, &mb), AOBAKE_OK) << aobake_runtime_last_error(rt);
  ASSERT_EQ(aobake_runtime_remove_instance(rt, wall), AOBAKE_OK);
  ASSERT_EQ(aobake_runtime_add_instance(rt, mb, translation(0, 0, -2.1).data(), "wall2", &mi), AOBAKE_OK);
  const std::vector<float> fromMemory = composite(rt, floor);
  EXPECT_EQ(std::memcmp(fromFiles.data(), fromMemory.data(), fromFiles.size() * sizeof(float)), 0);
  aobake_runtime_destroy(rt);
}

TEST(RuntimeC, MovesAndRemovalsMarkExactlyWhatTheyReach) {
  int floor = -1, wall = -1;
  aobake_runtime* rt = level(floor, wall);
  EXPECT_EQ(dirty(rt), (std::vector<int>{floor, wall}));
  size_t n = 0;
  ASSERT_EQ(aobake_runtime_composite_dirty(rt, [](void*, int, const float*, int, int) {}, nullptr, &n), AOBAKE_OK);
  EXPECT_EQ(n, 2u);
  EXPECT_TRUE(dirty(rt).empty());
  const std::vector<float> near = composite(rt, floor);
  // Far away: both maps change (the wall's leaves the floor, the wall itself moved).
  ASSERT_EQ(aobake_runtime_move_instance(rt, wall, translation(1000, 0, 0).data()), AOBAKE_OK);
  EXPECT_EQ(dirty(rt), (std::vector<int>{floor, wall}));
  const std::vector<float> alone = composite(rt, floor);
  EXPECT_EQ(dirty(rt), (std::vector<int>{wall}));
  for (float x : alone) EXPECT_FLOAT_EQ(x, 1.0f);  // a plane alone is unoccluded
  // Moving it further away reaches nobody but itself.
  ASSERT_EQ(aobake_runtime_composite_dirty(rt, [](void*, int, const float*, int, int) {}, nullptr, nullptr), AOBAKE_OK);
  ASSERT_EQ(aobake_runtime_move_instance(rt, wall, translation(2000, 0, 0).data()), AOBAKE_OK);
  EXPECT_EQ(dirty(rt), (std::vector<int>{wall}));
  // Back: the floor's map is the first one again, bit for bit.
  ASSERT_EQ(aobake_runtime_move_instance(rt, wall, translation(0, 0, -2.1).data()), AOBAKE_OK);
  const std::vector<float> back = composite(rt, floor);
  EXPECT_EQ(std::memcmp(near.data(), back.data(), near.size() * sizeof(float)), 0);
  // Removing the wall marks the floor; the wall's id is gone.
  ASSERT_EQ(aobake_runtime_remove_instance(rt, wall), AOBAKE_OK);
  EXPECT_EQ(dirty(rt), (std::vector<int>{floor}));
  // mark_clean clears the marks (a level restored with current maps).
  ASSERT_EQ(aobake_runtime_mark_clean(rt), AOBAKE_OK);
  EXPECT_TRUE(dirty(rt).empty());
  EXPECT_EQ(aobake_runtime_mark_clean(nullptr), AOBAKE_ERROR_ARGUMENT);
  int b = -1;
  EXPECT_EQ(aobake_runtime_instance_block(rt, wall, &b), AOBAKE_ERROR_ARGUMENT);
  aobake_runtime_destroy(rt);
}

TEST(RuntimeCpp, LevelWrapsTheCApi) {
  aobake::Level level;
  const int fb = level.loadBlock((kit() / "floor.bake.json").string());
  const int wb = level.loadBlock((kit() / "wall.bake.json").string());
  const int f = level.addInstance(fb, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, "floor");
  level.addInstance(wb, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -2.1, 1});
  EXPECT_EQ(level.instanceName(1), "wall-1");
  std::vector<float> floorMap;
  auto keep = [&](int id, const float* v, int w, int h) {
    if (id == f) floorMap.assign(v, v + size_t(w) * size_t(h));
  };
  EXPECT_EQ(level.compositeDirty(keep), 2u);  // an lvalue callable
  EXPECT_TRUE(level.dirty().empty());
  const std::vector<float> again = level.composite(f);
  ASSERT_EQ(again.size(), floorMap.size());
  EXPECT_EQ(std::memcmp(again.data(), floorMap.data(), again.size() * sizeof(float)), 0);
  try {
    level.moveInstance(7, {});
    ADD_FAILURE() << "no exception";
  } catch (const aobake::runtime_error& e) {
    EXPECT_EQ(e.status(), AOBAKE_ERROR_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("no instance 7"), std::string::npos);
  }
}

// The Runtime keeps the owner tables (which neighbour's solid each grid point lies in) across calls and
// drops those a change can reach. After moves, additions and removals that put walls' grid points into
// each other's solids, every map of the kept level equals that of a fresh level of the same instances,
// bit for bit (a table kept when it should have been dropped changes the floor by the walls' feet).
TEST(RuntimeCpp, KeptOwnerTablesGiveTheMapsOfAFreshLevel) {
  Runtime rt;
  const int fb = rt.loadBlock(kit() / "floor.bake.json"), wb = rt.loadBlock(kit() / "wall.bake.json");
  auto at = [](double x, double y, double z) { return glm::translate(glm::dmat4(1.0), glm::dvec3(x, y, z)); };
  rt.addInstance(fb, at(0, 0, 0), "floor-a");
  rt.addInstance(fb, at(4, 0, 0), "floor-b");
  const int w0 = rt.addInstance(wb, at(0, 0, -2.1), "wall-a");
  const int w1 = rt.addInstance(wb, at(0, 0, -0.8), "wall-b");
  // Far from the rest, so no change below drops their tables; they only shift in the order when an
  // instance before them is removed.
  rt.addInstance(fb, at(100, 0, 0), "floor-far");
  rt.addInstance(wb, at(100, 0, -1.9), "wall-far");
  auto maps = [](Runtime& r) {
    std::vector<int> ids;
    for (int i = 0; i < int(r.instanceSlots()); ++i)
      if (r.hasInstance(i)) ids.push_back(i);
    std::vector<std::vector<float>> out;
    r.composite(ids, [&](const Runtime::Result& res) { out.push_back(*res.visibility); });
    return out;
  };
  auto fresh = [&] {
    Runtime f;
    f.loadBlock(kit() / "floor.bake.json"), f.loadBlock(kit() / "wall.bake.json");
    for (int i = 0; i < int(rt.instanceSlots()); ++i)
      if (rt.hasInstance(i)) f.addInstance(rt.instanceBlock(i), rt.instanceTransform(i), rt.instanceName(i));
    return maps(f);
  };
  auto same = [&](const char* step) {
    rt.composite(rt.dirty(), [](const Runtime::Result&) {});
    const auto kept = maps(rt), made = fresh();
    ASSERT_EQ(kept.size(), made.size()) << step;
    size_t differing = 0;
    for (size_t i = 0; i < kept.size(); ++i)
      differing += kept[i].size() != made[i].size() ||
                   std::memcmp(kept[i].data(), made[i].data(), kept[i].size() * sizeof(float)) != 0;
    EXPECT_EQ(differing, 0u) << step;
  };
  same("first composite");
  rt.moveInstance(w1, at(0.5, 0, -2.02));  // into wall-a: each holds grid points of the other
  same("a wall moved into the other");
  const int w2 = rt.addInstance(wb, glm::rotate(at(1.0, 0, -1.0), glm::half_pi<double>(), glm::dvec3(0, 1, 0)), "wall-c");
  same("a crossing wall added");
  rt.moveInstance(w2, at(1.0, 0, -1.6));
  same("the crossing wall turned and moved");
  rt.removeInstance(w0);
  same("the first wall removed");
  rt.moveInstance(w1, at(0, 0, -2.1));
  same("the second wall moved back");
  // A removal and an addition before the next composite: as many instances as before, but those after
  // the removed one shift in the order the tables refer to.
  rt.removeInstance(rt.findInstance("floor-a"));
  rt.addInstance(fb, at(0, 0, 0), "floor-a2");
  same("a floor removed and one added");
}

TEST(RuntimeCpp, BatchesGiveTheMapsOfOneInstanceAtATime) {
  // More instances than one batch of the compositor holds (256), in one call whose task hook runs every
  // index on its own and in reverse order (each tile on its own, the last first), against one call per
  // instance with the default loop: the same bits for every instance, the same evaluations and
  // neighbours. A batch that mixed up its instances' tiles or counts would differ.
  Runtime rt;
  const int fb = rt.loadBlock(kit() / "floor.bake.json"), wb = rt.loadBlock(kit() / "wall.bake.json");
  auto at = [](double x, double y, double z) { return glm::translate(glm::dmat4(1.0), glm::dvec3(x, y, z)); };
  std::vector<int> ids;
  for (int k = 0; k < 100; ++k) {
    // Rooms 6 m apart (each alone) of a floor and two walls: a pattern of 3, so batch boundaries (every
    // 256 instances) fall at different places in it.
    const double x = (k % 10) * 6.0, z = (k / 10) * 6.0;
    ids.push_back(rt.addInstance(fb, at(x, 0, z), "floor-" + std::to_string(k)));
    ids.push_back(rt.addInstance(wb, at(x + 0.1 * (k % 4), 0, z - 2.1 + 0.05 * (k % 3)), "wall-" + std::to_string(k)));
    ids.push_back(rt.addInstance(wb, glm::rotate(at(x + 2.1, 0, z + 0.1 * (k % 5)), glm::half_pi<double>(), glm::dvec3(0, 1, 0)),
                                 "side-" + std::to_string(k)));
  }
  struct Map {
    std::vector<float> v;
    uint64_t evaluations = 0;
    std::vector<int> neighbours;
  };
  std::vector<Map> alone(ids.size()), together(ids.size());
  for (int id : ids)
    rt.composite({id}, [&](const Runtime::Result& r) { alone[size_t(r.instance)] = {*r.visibility, r.evaluations, r.neighbours}; });
  rt.options.parallel = [](size_t n, size_t, const RangeBody& body) {
    for (size_t i = n; i-- > 0;) body(i, i + 1);
  };
  int calls = 0;
  rt.composite(ids, [&](const Runtime::Result& r) {
    together[size_t(r.instance)] = {*r.visibility, r.evaluations, r.neighbours};
    ++calls;
  });
  ASSERT_EQ(calls, int(ids.size()));
  size_t differing = 0, reached = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    ASSERT_EQ(alone[i].v.size(), together[i].v.size());
    differing += std::memcmp(alone[i].v.data(), together[i].v.data(), alone[i].v.size() * sizeof(float)) != 0 ||
                 alone[i].evaluations != together[i].evaluations || alone[i].neighbours != together[i].neighbours;
    reached += !together[i].neighbours.empty();
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(reached, ids.size());  // every floor darkened by its walls and every wall by the floor
}
