// The stiff and extreme cases of DESIGN.md section 6 that no other test file covers, each a named test
// that ends in a finite documented result or a clear error. README "Stiff and extreme cases" maps every
// case to its test.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "bake/trace/ao_bake.h"
#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/compare_outputs.h"
#include "bake/pipeline/level_assembly.h"
#include "bake/pipeline/reference_bake.h"
#include "bake/trace/texel_raster.h"
#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "formats/gltf_reader.h"
#include "formats/gltf_writer.h"
#include "bake/runtime/grid_file.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

namespace {

void expectFiniteMap(const fs::path& exr) {
  ExrImage img = readExr(exr);
  for (float v : img.planes[0]) {
    ASSERT_TRUE(std::isfinite(v)) << exr;
    ASSERT_GE(v, 0.0f) << exr;
    ASSERT_LE(v, 1.0f) << exr;
  }
}

// Floor (4 x 4 quad) and wall (closed slab) blocks scaled by s, baked with D = 2 s.
struct Pair {
  fs::path dir;
};

Pair bakePair(const std::string& name, float s, int gridPoints = 12) {
  Pair p{scratchDir(name)};
  BlockMesh floor, wall;
  addQuad(floor, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, {0, 0, 1, 1});
  addBox(wall, {-2, 0, -0.1f}, {2, 2, 0.1f}, false);
  transformMesh(floor, s);
  transformMesh(wall, s);
  writeGlb(p.dir / "floor.glb", floor);
  writeGlb(p.dir / "wall.glb", wall);
  BakeOptions o;
  o.resolution = 32, o.samples = 64, o.distance = 2.0f * s, o.gridPoints = gridPoints, o.gridSamples = 256;
  bakeBlockFile(p.dir / "floor.glb", p.dir / "baked", o);
  bakeBlockFile(p.dir / "wall.glb", p.dir / "baked", o);
  return p;
}

fs::path layout(const Pair& p, const std::string& file, const json& instances) {
  writeText(p.dir / file, json({{"version", 1},
                                {"blocks", {{"floor", "baked/floor.bake.json"}, {"wall", "baked/wall.bake.json"}}},
                                {"instances", instances}}).dump());
  return p.dir / file;
}

std::vector<float> instanceMap(const fs::path& manifestDir, const std::string& name) {
  json m = json::parse(readAll(manifestDir / "manifest.json"));
  for (const auto& e : m["instances"])
    if (e["name"] == name) return readExr(manifestDir / e["map"].get<std::string>()).planes[0];
  ADD_FAILURE() << "no instance " << name;
  return {};
}

}  // namespace

TEST(Stiff, TinyAndHugeBlocksAssembleLikeUnitOnes) {
  // The same floor-and-wall level at 1 m, 1e-4 m and 1e4 m (D scaled alike) gives the same maps.
  std::vector<std::vector<float>> maps;
  for (float s : {1.0f, 1e-4f, 1e4f}) {
    Pair p = bakePair("stiff-scale-" + std::to_string(int(std::log10(s))), s);
    fs::path l = layout(p, "level.json", json::array({{{"name", "floor"}, {"block", "floor"}},
                                                      {{"name", "wall"}, {"block", "wall"}, {"translation", {0, 0, -2.1 * s}}}}));
    assembleLevel(l, p.dir / "out", {});
    maps.push_back(instanceMap(p.dir / "out", "floor"));
    expectFiniteMap(p.dir / "baked" / "wall.ao.exr");
  }
  double worst = 0, darkest = 1;
  for (size_t k = 1; k < maps.size(); ++k)
    for (size_t i = 0; i < maps[0].size(); ++i) worst = std::max(worst, double(std::fabs(maps[k][i] - maps[0][i])));
  for (float v : maps[0]) darkest = std::min(darkest, double(v));
  EXPECT_LT(darkest, 0.7);     // the wall reaches the floor
  EXPECT_LE(worst, 2.0 / 64);  // a ray or two per texel may flip at grazing angles; nothing else changes
}

TEST(Stiff, TwoPointGridsBakeAndComposite) {
  // A 2 x 2 x 2 grid has only border points; with a finite D they lie D away from the block and hold
  // A = 0: the grid casts nothing, and the floor keeps its block's map (documented, finite).
  Pair p = bakePair("stiff-2point", 1.0f, /*gridPoints=*/2);
  GridFile g = readGridFile(p.dir / "baked" / "wall.grid.exr");
  EXPECT_EQ(g.grid.res, glm::ivec3(2, 2, 2));
  for (float a : g.grid.A) EXPECT_EQ(a, 0.0f);
  fs::path l = layout(p, "level.json", json::array({{{"name", "floor"}, {"block", "floor"}},
                                                    {{"name", "wall"}, {"block", "wall"}, {"translation", {0, 0, -2.1}}}}));
  json m = assembleLevel(l, p.dir / "out", {});
  EXPECT_EQ(m["instances"][0]["written"], false);
  EXPECT_EQ(instanceMap(p.dir / "out", "floor"), readExr(p.dir / "baked" / "floor.ao.exr").planes[0]);
}

TEST(Stiff, TwoInstancesInTheSamePlace) {
  // Each sees the other's grid fully. The simple model treats them as independent occluders and darkens
  // both; the cone model with plain lookups finds the other's occlusion behind every face and nearly leaves
  // them alone; with plane lookups (the default) every corner in front of a face sees the other wall's
  // occlusion only behind the face (T_clip = 0), so nothing changes and each keeps its block's map.
  // The results stay finite and in [0, 1], and the reference does not care.
  Pair p = bakePair("stiff-same-place", 1.0f);
  fs::path l = layout(p, "level.json", json::array({{{"name", "w1"}, {"block", "wall"}}, {{"name", "w2"}, {"block", "wall"}}}));
  json m = assembleLevel(l, p.dir / "out", {});
  EXPECT_EQ(m["totals"]["written"], 0);
  EXPECT_EQ(m["totals"]["changedTexels"], 0);
  const std::vector<float> own = readExr(p.dir / "baked" / "wall.ao.exr").planes[0];
  auto darkest = [&](const fs::path& map) {
    expectFiniteMap(map);
    const std::vector<float> v = readExr(map).planes[0];
    EXPECT_EQ(own.size(), v.size());
    float d = 0;
    for (size_t t = 0; t < std::min(own.size(), v.size()); ++t) d = std::max(d, own[t] - v[t]);
    return d;
  };
  AssembleOptions simple, plain;
  simple.model = OcclusionModel::Simple;
  plain.lookup = GridLookup::Plain;
  assembleLevel(l, p.dir / "simple", simple);
  assembleLevel(l, p.dir / "plain", plain);
  const float dPlain = darkest(p.dir / "plain" / "w1.ao.exr"), dSimple = darkest(p.dir / "simple" / "w1.ao.exr");
  std::printf("two walls in one place: the other darkens w1 by at most 0 (cone, plane), %.4f (cone, plain), %.4f (simple)\n",
              dPlain, dSimple);
  // Measured 0.028 and 0.287 (fixed seeds, so deterministic); the bounds only keep the behaviours apart.
  EXPECT_GT(dSimple, 0.2f);  // simple: A (up to about 1/2) next to the wall's faces, whatever their side
  EXPECT_LT(dPlain, 0.1f);   // cone: the other's occluded cone lies behind each face
  EXPECT_GT(dPlain, 0.0f);   // but the plain lookup blends in corners behind the faces
  referenceLevel(l, p.dir / "ref", {});
  expectFiniteMap(p.dir / "ref" / "w1.ao.exr");
}

TEST(Stiff, ReceiverBehindAThinWall) {
  // A floor lies behind a wall (the wall's back face looks at nothing on the floor's side, the floor is in
  // the wall's grid box but faces away from the occluded directions' cone). With plain lookups the
  // directional variant casts little occlusion there, the simple one casts A. With plane lookups (the
  // default) the wall's block box lies wholly behind the floor's tangent plane, so it casts nothing with
  // either model: the floor keeps its own map, bit for bit (the simple model would cast A without that
  // test; the cone is 0 there anyway, its cones lying below the floor's horizon).
  Pair p = bakePair("stiff-behind", 1.0f);
  // The floor stands upright behind the wall (normal -z), 0.3 m behind its back face.
  glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 2, -0.4)) *
                 glm::rotate(glm::dmat4(1.0), glm::radians(-90.0), glm::dvec3(1, 0, 0));
  std::vector<double> mv(16);
  std::memcpy(mv.data(), &m[0][0], 16 * 8);
  fs::path l = layout(p, "level.json", json::array({{{"name", "floor"}, {"block", "floor"}, {"matrix", mv}},
                                                    {{"name", "wall"}, {"block", "wall"}}}));
  AssembleOptions plainDir, plainSimple;
  plainDir.lookup = plainSimple.lookup = GridLookup::Plain;
  plainSimple.model = OcclusionModel::Simple;
  assembleLevel(l, p.dir / "dir", plainDir);
  assembleLevel(l, p.dir / "simple", plainSimple);
  assembleLevel(l, p.dir / "plane", {});
  AssembleOptions planeSimple;
  planeSimple.model = OcclusionModel::Simple;
  assembleLevel(l, p.dir / "plane-simple", planeSimple);
  referenceLevel(l, p.dir / "ref", {});
  auto mean = [](const std::vector<float>& v) {
    double s = 0;
    for (float x : v) s += x;
    return s / v.size();
  };
  double d = mean(instanceMap(p.dir / "dir", "floor")), s = mean(instanceMap(p.dir / "simple", "floor")),
         r = mean(instanceMap(p.dir / "ref", "floor"));
  std::printf("behind a thin wall: mean V directional %.4f simple %.4f reference %.4f\n", d, s, r);
  EXPECT_GT(r, 0.99);                            // the floor faces away from the wall: nothing occludes it
  EXPECT_LT(std::fabs(d - r), std::fabs(s - r));  // the direction keeps the wall's shadow on its own side
  EXPECT_GT(d, 0.9);
  const std::vector<float> self = readExr(p.dir / "baked" / "floor.ao.exr").planes[0];
  for (const char* dir : {"plane", "plane-simple"}) {
    const std::vector<float> plane = instanceMap(p.dir / dir, "floor");
    ASSERT_EQ(plane.size(), self.size()) << dir;
    EXPECT_EQ(plane, self) << dir;
  }
}

// Non-uniform scale stretches a grid, and the solid-angle fractions it stores are then only approximately
// those of the stretched block: the error grows (RMS 0.069 here against 0.014 for the unscaled floor and wall
// of Assembly.FloorAgainstWallMatchesQuadratureOfTheTruth) but stays finite and bounded.
TEST(Stiff, NonUniformAndNegativeScaleStayCloseToTheReference) {
  Pair p = bakePair("stiff-scale-xyz", 1.0f, 16);
  fs::path l = layout(p, "level.json", json::array({{{"name", "floor"}, {"block", "floor"}, {"scale", {1.5, 1, -0.75}}},
                                                    {{"name", "wall"}, {"block", "wall"}, {"translation", {0, 0, -1.701}},
                                                     {"scale", {-1, 0.6, 2}}}}));
  assembleLevel(l, p.dir / "asm", {});
  referenceLevel(l, p.dir / "ref", {});
  json c = compareOutputs(p.dir / "asm" / "manifest.json", p.dir / "ref" / "manifest.json", {});
  std::printf("non-uniform and negative scale: RMS %.4f max %.4f\n", c["overall"]["rms"].get<double>(),
              c["overall"]["maxAbs"].get<double>());
  // Measured 0.0850 with the default seeds; the reference's own estimated RMS is 0.010-0.011, which another
  // seed could move the measured figure by about half of: 0.091 leaves that margin and no more. Most of it
  // is the wall's bottom texel row, which lies exactly in the floor quad's plane at its edge: the reference
  // sees the quad edge-on there (V = 1), the floor's grid points on the quad hold the limit from either
  // side (A = 1/2). Without that row the wall's RMS is 0.039 (0.070 before those points took both sides).
  EXPECT_LT(c["overall"]["rms"].get<double>(), 0.091);
  expectFiniteMap(p.dir / "asm" / "floor.ao.exr");
  expectFiniteMap(p.dir / "asm" / "wall.ao.exr");
}

TEST(Stiff, NonManifoldMeshBakes) {
  // Three fins sharing one edge (an edge with three faces) and no normals: OpenMesh cannot hold it as a
  // manifold; the loader computes normals per face there and the bake is finite.
  fs::path d = scratchDir("stiff-nonmanifold");
  json j = json::parse(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
    "meshes":[{"name":"Fins","primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2}]}]})");
  std::vector<float> pos = {0, 0, 0, 0, 1, 0, 1, 0, 0, -1, 0, 0, 0, 0, 1};
  std::vector<float> uv = {0.5f, 0.1f, 0.5f, 0.9f, 0.9f, 0.1f, 0.1f, 0.1f, 0.5f, 0.5f};
  std::vector<uint16_t> idx = {0, 2, 1, 0, 1, 3, 0, 4, 1, 0, 0, 0};  // the last triangle is degenerate
  std::vector<uint8_t> bin;
  auto add = [&](const void* p, size_t n) { bin.insert(bin.end(), (const uint8_t*)p, (const uint8_t*)p + n); };
  add(pos.data(), 60), add(uv.data(), 40), add(idx.data(), 24);
  j["accessors"] = json::parse(R"([{"bufferView":0,"componentType":5126,"count":5,"type":"VEC3","min":[-1,0,0],"max":[1,1,1]},
    {"bufferView":1,"componentType":5126,"count":5,"type":"VEC2"},{"bufferView":2,"componentType":5123,"count":12,"type":"SCALAR"}])");
  j["bufferViews"] = json::parse(R"([{"buffer":0,"byteOffset":0,"byteLength":60},{"buffer":0,"byteOffset":60,"byteLength":40},
    {"buffer":0,"byteOffset":100,"byteLength":24}])");
  j["buffers"] = {{{"byteLength", bin.size()}}};
  std::vector<uint8_t> glb = makeGlb(j.dump(), bin);
  std::ofstream(d / "fins.glb", std::ios::binary).write((const char*)glb.data(), std::streamsize(glb.size()));
  GltfLoadResult r = loadGltf(d / "fins.glb");
  EXPECT_EQ(r.mesh.triangles.size(), 3u);
  EXPECT_EQ(r.degenerateTriangles, 1u);
  EXPECT_EQ(r.computedNormals, 1u);
  for (const auto& n : r.mesh.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5);
  RunResult b = runAobake("bake " + q(d / "fins.glb") + " -o " + q(d / "out") + " --resolution 16 --samples 64 --grid 4 --grid-samples 16 -q");
  ASSERT_EQ(b.code, 0) << b.err;
  expectFiniteMap(d / "out" / "fins.ao.exr");
  // The two fins in the plane z = 0 face +z, where the third fin (x = 0, z in [0, 1 - y]) stands: their
  // texels next to the shared edge are darkened by it (measured 0.41-0.47 on the side its normals lean to,
  // 0.75-0.78 on the other), the far tips are not (0.97-1).
  ExrImage ao = readExr(d / "out" / "fins.ao.exr"), at = readExr(d / "out" / "fins.position.exr");
  const std::vector<float>&R = *at.plane("R"), &G = *at.plane("G"), &B = *at.plane("B"), &A = *at.plane("A");
  size_t nearEdge = 0, tips = 0;
  for (size_t i = 0; i < ao.planes[0].size(); ++i) {
    if (A[i] <= 0) continue;
    const float x = R[i], y = G[i], z = B[i], v = ao.planes[0][i];
    if (std::fabs(z) > 1e-4f) continue;
    if (std::fabs(x) < 0.1f && y > 0.1f && y < 0.5f) {
      EXPECT_LT(v, 0.85f) << x << "," << y;
      ++nearEdge;
    }
    if (std::fabs(x) > 0.8f) {
      EXPECT_GT(v, 0.95f) << x << "," << y;
      ++tips;
    }
  }
  EXPECT_GT(nearEdge, 2u);
  EXPECT_GT(tips, 2u);
}

// A block exported far from its origin (a kit piece left where it stood in a level, 1000 times its size
// away): float steps there are 1/16000 of its size, so texel samples on its concave edges rounded off the
// surface and half of their rays leaked (a closed box: 1e-4 to 6e-4 of its rays). The map bake casts in
// a frame near the block (ray_scene.h, rayFrameOrigin): the far box bakes the same map as one at the
// origin, bit for bit, and its position map is the origin's moved.
TEST(Stiff, BlockFarFromTheOriginBakesAsAtTheOrigin) {
  const fs::path dir = scratchDir("far_box");
  BlockMesh nearBox, farBox;
  addBox(nearBox, {-1, -1, -1}, {1, 1, 1}, /*inward=*/true, 8);  // vertices on multiples of 1/4: exact at 1000
  farBox = nearBox;
  transformMesh(farBox, 1.0f, glm::vec3(1000.0f));
  writeGlb(dir / "near.glb", nearBox);
  writeGlb(dir / "far.glb", farBox);
  BakeOptions o;
  o.resolution = 128, o.samples = 256, o.distance = 4.0f, o.grid = false;
  bakeBlockFile(dir / "near.glb", dir / "out", o);
  bakeBlockFile(dir / "far.glb", dir / "out", o);
  const ExrImage nearAo = readExr(dir / "out" / "near.ao.exr"), farAo = readExr(dir / "out" / "far.ao.exr");
  const ExrImage nearPos = readExr(dir / "out" / "near.position.exr"), farPos = readExr(dir / "out" / "far.position.exr");
  size_t covered = 0, open = 0;
  const std::vector<float>& A = *nearPos.plane("A");
  const std::vector<float>* nearXyz[3] = {nearPos.plane("R"), nearPos.plane("G"), nearPos.plane("B")};
  const std::vector<float>* farXyz[3] = {farPos.plane("R"), farPos.plane("G"), farPos.plane("B")};
  for (size_t i = 0; i < A.size(); ++i) {
    ASSERT_EQ(farAo.planes[0][i], nearAo.planes[0][i]) << "texel " << i;
    if (A[i] == 0.0f) continue;
    ++covered;
    open += nearAo.planes[0][i] > 0.0f;  // a ray that left the closed box
    // The frame's origin is (1000, 1000, 1000) and the box in it is the near box, exactly: the far
    // position is the near one moved back in double and rounded once.
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ((*farXyz[k])[i], float(double((*nearXyz[k])[i]) + 1000.0)) << "texel " << i;
  }
  EXPECT_GT(covered, 5000u);
  // Without robust traversal an edge between two triangles can let a ray through (1e-7 of the rays):
  // at most a few texels of 1.7 M rays, each by 1/256.
  EXPECT_LE(open, 3u);
  std::printf("closed box: %zu covered texels, %zu with a leaked ray\n", covered, open);
}

TEST(Stiff, OneByOneMapBakes) {
  fs::path d = scratchDir("stiff-1x1");
  BlockMesh m;
  addBox(m, {-1, 0, -1}, {1, 2, 1}, false);
  writeGlb(d / "box.glb", m);
  RunResult r = runAobake("bake " + q(d / "box.glb") + " -o " + q(d / "out") + " --resolution 1 --samples 8 --grid 2 --grid-samples 8 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  ExrImage img = readExr(d / "out" / "box.ao.exr");
  EXPECT_EQ(img.width, 1);
  expectFiniteMap(d / "out" / "box.ao.exr");
}

TEST(Stiff, HugeMapsAreCheckedUpFront) {
  // 8192 x 8192 needs far more than the 1 GiB allowed here: a clear error, exit 3, before anything is
  // allocated or written. (The limit is set so that the test does not depend on the machine's memory.)
  fs::path d = scratchDir("stiff-8192");
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0});
  writeGlb(d / "quad.glb", m);
  std::string cmd = "AOBAKE_MEMORY_LIMIT=1G '" + std::string(AOBAKE_BINARY) + "' bake " + q(d / "quad.glb") + " -o " +
                    q(d / "out3") + " --resolution 8192 -q 2> " + q(d / "err.txt");
  int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 3);
  std::string err = readAll(d / "err.txt");
  EXPECT_NE(err.find("8192x8192 needs about"), std::string::npos) << err;
  EXPECT_NE(err.find("GiB"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "out3"));
  // A limit aobake cannot read is an error, not a limit of a few bytes.
  cmd = "AOBAKE_MEMORY_LIMIT=2T '" + std::string(AOBAKE_BINARY) + "' bake " + q(d / "quad.glb") + " -o " + q(d / "out5") +
        " --resolution 8 -q 2> " + q(d / "err5.txt");
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 3);
  EXPECT_NE(readAll(d / "err5.txt").find("AOBAKE_MEMORY_LIMIT=2T: expected a number of bytes"), std::string::npos);
  // Beyond the documented cap of 16384.
  EXPECT_EQ(runAobake("bake " + q(d / "quad.glb") + " -o " + q(d / "out4") + " --resolution 20000 -q").code, 3);
}

TEST(Stiff, EmptyLayoutWritesAnEmptyManifest) {
  Pair p = bakePair("stiff-empty", 1.0f, 4);
  fs::path l = layout(p, "empty.json", json::array());
  json m = assembleLevel(l, p.dir / "out", {});
  EXPECT_EQ(m["totals"]["instances"], 0);
  EXPECT_TRUE(fs::exists(p.dir / "out" / "manifest.json"));
}
