// glTF input: the Khronos conformance set in ../shared/assets/khronos (skipped when absent), and
// hand-made files for the cases the set does not cover.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "bake/runtime/errors.h"
#include "formats/file_util.h"
#include "formats/gltf_reader.h"
#include "formats/gltf_writer.h"
#include "gltf_fixtures.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;

namespace {

fs::path khronos(const std::string& rel) { return fs::path(AOBAKE_SHARED_DIR) / "assets" / "khronos" / fs::u8path(rel); }

#define SKIP_WITHOUT_SHARED()                                                                 \
  if (!fs::is_directory(fs::path(AOBAKE_SHARED_DIR) / "assets" / "khronos"))                \
  GTEST_SKIP() << "../shared/assets is absent"

GltfLoadResult load(const fs::path& p, int uv) {
  GltfLoadOptions o;
  o.uvSet = uv;
  o.requireUv = uv >= 0;
  return loadGltf(p, o);
}

std::string loadError(const fs::path& p, int uv) {
  try {
    load(p, uv);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Every triangle's winding (counter-clockwise = front) agrees with its shading normals.
size_t windingAgreement(const BlockMesh& m) {
  size_t agree = 0;
  for (const auto& t : m.triangles) {
    glm::vec3 n = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
    agree += glm::dot(n, m.normals[t.x] + m.normals[t.y] + m.normals[t.z]) > 0;
  }
  return agree;
}

}  // namespace

TEST(KhronosConformance, BoxesWithoutUvsLoadAsGeometryAndFailAsBakeInput) {
  SKIP_WITHOUT_SHARED();
  for (const char* f : {"Box/glTF/Box.gltf", "Box/glTF-Binary/Box.glb", "Box/glTF-Embedded/Box.gltf",
                        "BoxInterleaved/glTF/BoxInterleaved.gltf", "BoxInterleaved/glTF-Binary/BoxInterleaved.glb"}) {
    SCOPED_TRACE(f);
    GltfLoadResult r = load(khronos(f), -1);
    EXPECT_EQ(r.mesh.triangles.size(), 12u);
    EXPECT_EQ(windingAgreement(r.mesh), 12u);
    Box3 b = bounds(r.mesh);
    EXPECT_FLOAT_EQ(b.lo.x, -0.5f);
    EXPECT_FLOAT_EQ(b.hi.z, 0.5f);
    std::string e = loadError(khronos(f), 0);
    EXPECT_NE(e.find("mesh 0 \"Mesh\" primitive 0: TEXCOORD_0 missing"), std::string::npos) << e;
    EXPECT_NE(e.find(fs::path(f).filename().string()), std::string::npos) << e;
  }
}

TEST(KhronosConformance, SceneGraphs) {
  SKIP_WITHOUT_SHARED();
  // One mesh placed by two nodes.
  GltfLoadResult sm = load(khronos("SimpleMeshes/glTF/SimpleMeshes.gltf"), -1);
  EXPECT_EQ(sm.nodeInstances, 2u);
  EXPECT_EQ(sm.mesh.triangles.size(), 2u);
  EXPECT_FLOAT_EQ(bounds(sm.mesh).hi.x, 2.0f);
  // 13 rotated nodes.
  GltfLoadResult ot = load(khronos("OrientationTest/glTF/OrientationTest.gltf"), -1);
  EXPECT_EQ(ot.nodeInstances, 13u);
  EXPECT_EQ(windingAgreement(ot.mesh), ot.mesh.triangles.size());
  // EXT_mesh_gpu_instancing: 125 instances of one mesh.
  GltfLoadResult si = load(khronos("SimpleInstancing/glTF/SimpleInstancing.gltf"), -1);
  EXPECT_EQ(si.nodeInstances, 125u);
  EXPECT_EQ(si.mesh.triangles.size(), 125u * 12u);
  // Only the default scene.
  GltfLoadResult ms = load(khronos("MultipleScenes/glTF/MultipleScenes.gltf"), -1);
  EXPECT_EQ(ms.mesh.triangles.size(), 2u);
  // Negative determinants: winding flipped back so front faces stay front.
  for (const char* f : {"NegativeScaleTest/glTF/NegativeScaleTest.gltf", "NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb"}) {
    GltfLoadResult ns = load(khronos(f), -1);
    EXPECT_EQ(ns.nodeInstances, 11u);
    EXPECT_EQ(windingAgreement(ns.mesh), ns.mesh.triangles.size()) << f;
  }
}

TEST(KhronosConformance, MissingNormalsAreComputed) {
  SKIP_WITHOUT_SHARED();
  for (const char* f : {"Triangle/glTF/Triangle.gltf", "TriangleWithoutIndices/glTF/TriangleWithoutIndices.gltf"}) {
    GltfLoadResult r = load(khronos(f), -1);
    ASSERT_EQ(r.mesh.triangles.size(), 1u) << f;
    EXPECT_EQ(r.computedNormals, 1u);
    for (const auto& n : r.mesh.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6) << f;  // CCW triangle in the z = 0 plane
  }
  // Sparse POSITION: three vertices displaced upward; bounds from the accessor's max.
  GltfLoadResult sp = load(khronos("SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf"), -1);
  EXPECT_EQ(sp.mesh.triangles.size(), 12u);
  Box3 b = bounds(sp.mesh);
  EXPECT_FLOAT_EQ(b.hi.x, 6.0f);
  EXPECT_FLOAT_EQ(b.hi.y, 4.0f);
  EXPECT_EQ(sp.computedNormals, 1u);
  // Non-uniform scale with one primitive lacking normals.
  GltfLoadResult tl = load(khronos("TextureLinearInterpolationTest/glTF/TextureLinearInterpolationTest.gltf"), -1);
  EXPECT_EQ(tl.computedNormals, 1u);
  EXPECT_EQ(windingAgreement(tl.mesh), tl.mesh.triangles.size());
  for (const auto& n : tl.mesh.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5);
}

TEST(KhronosConformance, PrimitiveModes) {
  SKIP_WITHOUT_SHARED();
  GltfLoadResult r = load(khronos("MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf"), -1);
  EXPECT_EQ(r.skippedPrimitives, 4u);  // POINTS, LINES, LINE_LOOP, LINE_STRIP
  EXPECT_EQ(r.mesh.triangles.size(), 16u);
  bool warnedLoop = false;
  for (const auto& w : r.warnings) warnedLoop |= w.find("LINE_LOOP") != std::string::npos;
  EXPECT_TRUE(warnedLoop);
  EXPECT_EQ(windingAgreement(r.mesh), r.mesh.triangles.size());
}

TEST(KhronosConformance, UvSets) {
  SKIP_WITHOUT_SHARED();
  GltfLoadResult uv0 = load(khronos("MultiUVTest/glTF/MultiUVTest.gltf"), 0);
  GltfLoadResult uv1 = load(khronos("MultiUVTest/glTF/MultiUVTest.gltf"), 1);
  ASSERT_EQ(uv0.mesh.uvs.size(), uv1.mesh.uvs.size());
  bool differ = false;
  for (size_t i = 0; i < uv0.mesh.uvs.size(); ++i) differ |= uv0.mesh.uvs[i] != uv1.mesh.uvs[i];
  EXPECT_TRUE(differ);
  std::string e = loadError(khronos("BoxTextured/glTF/BoxTextured.gltf"), 1);
  EXPECT_NE(e.find("TEXCOORD_1 missing (it has TEXCOORD_0"), std::string::npos) << e;
  GltfLoadResult bt = load(khronos("BoxTextured/glTF-Binary/BoxTextured.glb"), 0);
  float umax = 0;
  for (const auto& u : bt.mesh.uvs) umax = std::max(umax, u.x);
  EXPECT_GT(umax, 1.0f);  // UVs outside [0,1]: loads; the bake warns
  // TextureCoordinateTest: textured planes have UVs, the back plane has none.
  EXPECT_NE(loadError(khronos("TextureCoordinateTest/glTF/TextureCoordinateTest.gltf"), 0).find("\"BackPlaneMesh\""),
            std::string::npos);
}

TEST(KhronosConformance, ContainersUrisAndNames) {
  SKIP_WITHOUT_SHARED();
  GltfLoadResult spaces = load(khronos("Box With Spaces/glTF/Box With Spaces.gltf"), 0);
  EXPECT_EQ(spaces.mesh.triangles.size(), 12u);
  EXPECT_GE(spaces.files.size(), 2u);  // the .gltf and its percent-encoded .bin
  GltfLoadResult uni = load(khronos("Unicode❤♻Test/glTF/Unicode❤♻Test.gltf"), 0);
  EXPECT_EQ(uni.mesh.triangles.size(), 2u);
  EXPECT_EQ(uni.mesh.sources[0].meshName, "Unicode❤♻Mesh");
  GltfLoadResult two = load(khronos("TwoSidedPlane/glTF/TwoSidedPlane.gltf"), 0);
  EXPECT_TRUE(two.mesh.doubleSided(0));
  EXPECT_TRUE(two.mesh.doubleSided(1));
  GltfLoadResult vc = load(khronos("VertexColorTest/glTF/VertexColorTest.gltf"), 0);
  EXPECT_EQ(windingAgreement(vc.mesh), vc.mesh.triangles.size());
}

TEST(KhronosConformance, DuckVariants) {
  SKIP_WITHOUT_SHARED();
  GltfLoadResult text = load(khronos("Duck/glTF/Duck.gltf"), 0);
  GltfLoadResult bin = load(khronos("Duck/glTF-Binary/Duck.glb"), 0);
  GltfLoadResult quant = load(khronos("Duck/glTF-Quantized/Duck.gltf"), 0);
  ASSERT_EQ(text.mesh.triangles.size(), 4212u);
  ASSERT_EQ(bin.mesh.positions.size(), text.mesh.positions.size());
  ASSERT_EQ(quant.mesh.positions.size(), text.mesh.positions.size());
  // KHR_mesh_quantization: integer positions dequantized by the node transform, integer UVs by
  // KHR_texture_transform: equal to the float version within the quantization step.
  // The quantized file orders its vertices differently: match each vertex to the nearest one in
  // (position, UV) space.
  double dp = 0, du = 0;
  for (size_t i = 0; i < quant.mesh.positions.size(); ++i) {
    double best = INFINITY;
    size_t bj = 0;
    for (size_t j = 0; j < text.mesh.positions.size(); ++j) {
      glm::vec3 d = quant.mesh.positions[i] - text.mesh.positions[j];
      glm::vec2 e = quant.mesh.uvs[i] - text.mesh.uvs[j];
      double dd = glm::dot(d, d) + glm::dot(e, e);
      if (dd < best) best = dd, bj = j;
    }
    dp = std::max(dp, double(glm::length(quant.mesh.positions[i] - text.mesh.positions[bj])));
    du = std::max(du, double(glm::length(quant.mesh.uvs[i] - text.mesh.uvs[bj])));
  }
  EXPECT_LT(dp, 2e-3);
  EXPECT_LT(du, 2e-3);
  for (const char* f : {"Duck/glTF-Draco/Duck.gltf", "Box/glTF-Draco/Box.gltf"}) {
    std::string e = loadError(khronos(f), 0);
    EXPECT_NE(e.find("KHR_draco_mesh_compression"), std::string::npos) << e;
    EXPECT_NE(e.find("without mesh compression"), std::string::npos) << e;  // the way out
  }
}

// Hand-made files: the loader's own checks.
TEST(GltfReader, BrokenFilesNameTheFileAndElement) {
  fs::path d = scratchDir("gltf-broken");
  for (const auto& c : brokenGltfCases(d)) {
    SCOPED_TRACE(c.name);
    std::string e = loadError(c.path, 0);
    ASSERT_FALSE(e.empty()) << "loaded without error";
    EXPECT_NE(e.find(c.path.filename().string()), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << e;
  }
}

TEST(GltfReader, RequiredExtensionsLoadOnlyWhenKnownOrIgnored) {
  // glTF 2.0 section 3.12: a loader must not load an asset whose required extensions it does not support.
  fs::path d = scratchDir("gltf-required");
  QuadData q;
  auto requiring = [&](const std::string& file, const std::vector<std::string>& exts) {
    nlohmann::json j = quadGltf(q);
    j["extensionsUsed"] = exts;
    j["extensionsRequired"] = exts;
    writeJson(d / file, j);
    return d / file;
  };
  // Material, texture and light extensions leave geometry alone: they load without a word, including a
  // KHR_materials_ extension newer than this list.
  const fs::path known = requiring("known.gltf", {"KHR_materials_clearcoat", "KHR_materials_future_thing",
                                                  "KHR_texture_basisu", "EXT_texture_webp", "KHR_lights_punctual"});
  GltfLoadResult k = loadGltf(known);
  EXPECT_EQ(k.mesh.triangles.size(), 2u);
  EXPECT_TRUE(k.warnings.empty());
  // An unknown one is refused, naming it and the way out; ignored, it loads with a warning.
  const fs::path unknown = requiring("unknown.gltf", {"KHR_materials_clearcoat", "EXT_made_up_geometry"});
  const std::string e = loadError(unknown, 0);
  EXPECT_NE(e.find("unknown.gltf: requires extension EXT_made_up_geometry"), std::string::npos) << e;
  EXPECT_NE(e.find("--ignore-extension EXT_made_up_geometry"), std::string::npos) << e;
  GltfLoadOptions o;
  o.ignoreExtensions = {"EXT_made_up_geometry"};
  GltfLoadResult r = loadGltf(unknown, o);
  EXPECT_EQ(r.mesh.triangles.size(), 2u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("EXT_made_up_geometry, ignored as asked"), std::string::npos) << r.warnings[0];
  // Ignoring another extension does not help; compression is refused even when ignored (its data is not there).
  o.ignoreExtensions = {"EXT_other"};
  EXPECT_THROW(loadGltf(unknown, o), InputError);
  o.ignoreExtensions = {"KHR_draco_mesh_compression"};
  EXPECT_THROW(loadGltf(requiring("draco.gltf", {"KHR_draco_mesh_compression"}), o), InputError);
  EXPECT_TRUE(knownNonGeometryExtension("KHR_materials_sheen"));
  EXPECT_FALSE(knownNonGeometryExtension("KHR_draco_mesh_compression"));
  EXPECT_FALSE(knownNonGeometryExtension("EXT_made_up_geometry"));
}

TEST(GltfReader, DegenerateTrianglesAreSkippedAndCounted) {
  fs::path d = scratchDir("gltf-degenerate");
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0});
  // A zero-area triangle (three collinear points) and one with a repeated index.
  uint32_t b = uint32_t(m.positions.size());
  for (glm::vec3 p : {glm::vec3(0, 1, 0), glm::vec3(1, 1, 0), glm::vec3(2, 1, 0)}) {
    m.positions.push_back(p);
    m.normals.push_back({0, 1, 0});
    m.uvs.push_back({0.5f, 0.5f});
  }
  m.triangles.push_back({b, b + 1, b + 2});
  m.triSource.push_back(0);
  m.triangles.push_back({b, b, b + 1});
  m.triSource.push_back(0);
  writeGlb(d / "degenerate.glb", m);
  GltfLoadResult r = load(d / "degenerate.glb", 0);
  EXPECT_EQ(r.mesh.triangles.size(), 2u);
  EXPECT_EQ(r.degenerateTriangles, 2u);
}

TEST(GltfReader, ExternalBuffersOutsideTheFolderAreRefused) {
  fs::path d = scratchDir("gltf-external");
  fs::create_directories(d / "sub");
  writeGltfWithExternalBuffer(d / "sub" / "block.gltf", "../outside.bin", d / "outside.bin");
  std::string e = loadError(d / "sub" / "block.gltf", 0);
  EXPECT_NE(e.find("--allow-external"), std::string::npos) << e;
  GltfLoadOptions o;
  o.allowExternal = true;
  const GltfLoadResult r = loadGltf(d / "sub" / "block.gltf", o);
  EXPECT_EQ(r.mesh.triangles.size(), 2u);
  // The load hashes the bytes it read, the .gltf and its buffer, as hashFiles does reading them again.
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_EQ(r.filesHash, hashFiles(r.files));
  EXPECT_NE(r.filesHash, hashFiles({r.files[0]}));
}

TEST(GltfReader, TheLoadHashesTheBytesItRead) {
  const fs::path d = scratchDir("gltf-hash");
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1, 1});
  writeGlb(d / "q.glb", m);
  const GltfLoadResult r = loadGltf(d / "q.glb");
  ASSERT_EQ(r.files.size(), 1u);
  EXPECT_EQ(r.filesHash, hashFiles(r.files));
  const std::vector<uint8_t> bytes = readFileBytes(d / "q.glb");
  EXPECT_EQ(loadGltfFromMemory(bytes, "q.glb", d, {}).filesHash, hashFiles({}));  // no files read
}

namespace {

// Appends `bytes` to the fixture as buffer B (a data URI) with one view and one float accessor of
// `count` elements of `type`; returns the accessor's index.
int addFloatAccessor(nlohmann::json& j, const std::vector<float>& values, size_t count, const std::string& type) {
  std::vector<uint8_t> b(values.size() * 4);
  std::memcpy(b.data(), values.data(), b.size());
  j["buffers"].push_back({{"byteLength", b.size()}, {"uri", "data:application/octet-stream;base64," + base64(b)}});
  j["bufferViews"].push_back({{"buffer", j["buffers"].size() - 1}, {"byteLength", b.size()}});
  j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1}, {"componentType", 5126},
                            {"count", count}, {"type", type}});
  return int(j["accessors"].size()) - 1;
}

}  // namespace

// Morph targets are applied at the default weights: the node's, else the mesh's (glTF 2.0 3.7.2.2).
TEST(GltfReader, MorphTargetsAtTheirDefaultWeights) {
  fs::path d = scratchDir("gltf-morph");
  QuadData q;
  nlohmann::json j = quadGltf(q);
  // Target 0 lifts every vertex by 2 (and tilts nothing); target 1 moves vertex 0 by +1 in x.
  const int lift = addFloatAccessor(j, {0, 2, 0, 0, 2, 0, 0, 2, 0, 0, 2, 0}, 4, "VEC3");
  const int shift = addFloatAccessor(j, {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, 4, "VEC3");
  j["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", lift}}, {{"POSITION", shift}}};
  j["meshes"][0]["weights"] = {0.5, 0.0};
  writeJson(d / "mesh-weights.gltf", j);
  GltfLoadResult r = load(d / "mesh-weights.gltf", 0);
  ASSERT_EQ(r.mesh.positions.size(), 4u);
  for (const auto& p : r.mesh.positions) EXPECT_FLOAT_EQ(p.y, 1.0f);
  EXPECT_FLOAT_EQ(r.mesh.positions[0].x, 0.0f);

  j["nodes"][0]["weights"] = {0.25, 1.0};  // the node's weights win
  writeJson(d / "node-weights.gltf", j);
  r = load(d / "node-weights.gltf", 0);
  for (const auto& p : r.mesh.positions) EXPECT_FLOAT_EQ(p.y, 0.5f);
  EXPECT_FLOAT_EQ(r.mesh.positions[0].x, 1.0f);
  EXPECT_FLOAT_EQ(r.mesh.positions[1].x, 1.0f);  // vertex 1 is at x = 1 already

  // A target whose accessor has another element count than POSITION is an error naming it.
  j["meshes"][0]["primitives"][0]["targets"][1]["POSITION"] = addFloatAccessor(j, {1, 0, 0}, 1, "VEC3");
  writeJson(d / "short-target.gltf", j);
  const std::string e = loadError(d / "short-target.gltf", 0);
  EXPECT_NE(e.find("short-target.gltf: mesh 0 \"Quad\" primitive 0: morph target 1 POSITION has 1 elements"),
            std::string::npos) << e;
}

// A skinned mesh is placed by its joints' global transforms times their inverse bind matrices, blended by
// its weights; the transform of the node holding the mesh is ignored (glTF 2.0 3.7.3).
TEST(GltfReader, SkinnedMeshesInTheirRestPose) {
  fs::path d = scratchDir("gltf-skin");
  QuadData q;
  nlohmann::json j = quadGltf(q);
  j["nodes"][0]["translation"] = {100, 0, 0};  // ignored: the mesh is skinned
  j["nodes"][0]["skin"] = 0;
  j["nodes"].push_back({{"name", "root"}, {"translation", {0, 3, 0}}, {"children", {2}}});
  j["nodes"].push_back({{"name", "tip"}, {"translation", {0, 1, 0}}});  // global (0, 4, 0)
  j["scenes"][0]["nodes"] = {0, 1};
  // Inverse bind matrices: joint 0 identity, joint 1 a translation by (0, -4, 0) (column-major).
  const int ibm = addFloatAccessor(j, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,
                                       1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -4, 0, 1}, 2, "MAT4");
  j["skins"] = {{{"joints", {1, 2}}, {"inverseBindMatrices", ibm}}};
  // Vertices 0 and 1 follow joint 0 (+3 in y); vertex 2 follows joint 1 (identity: 0); vertex 3 is half
  // and half (+1.5), its weights given as 0.25 + 0.25 (normalized).
  const int weights = addFloatAccessor(j, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.25f, 0.25f, 0, 0}, 4, "VEC4");
  // JOINTS_0 is unsigned bytes.
  const std::vector<uint8_t> jb = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0};
  j["buffers"].push_back({{"byteLength", jb.size()}, {"uri", "data:application/octet-stream;base64," + base64(jb)}});
  j["bufferViews"].push_back({{"buffer", j["buffers"].size() - 1}, {"byteLength", jb.size()}});
  j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1}, {"componentType", 5121}, {"count", 4},
                            {"type", "VEC4"}});
  const int joints = int(j["accessors"].size()) - 1;
  auto& attrs = j["meshes"][0]["primitives"][0]["attributes"];
  attrs["JOINTS_0"] = joints;
  attrs["WEIGHTS_0"] = weights;
  writeJson(d / "skinned.gltf", j);
  GltfLoadResult r = load(d / "skinned.gltf", 0);
  ASSERT_EQ(r.mesh.positions.size(), 4u);
  const float expectY[4] = {3.0f, 3.0f, 0.0f, 1.5f};
  for (size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    EXPECT_FLOAT_EQ(r.mesh.positions[i].x, q.pos[3 * i]);
    EXPECT_FLOAT_EQ(r.mesh.positions[i].y, expectY[i]);
    EXPECT_FLOAT_EQ(r.mesh.positions[i].z, q.pos[3 * i + 2]);
    EXPECT_NEAR(r.mesh.normals[i].y, 1.0f, 1e-6f);
  }

  // A mirroring joint flips the winding with the normals, so faces stay front-facing.
  j["nodes"][1]["scale"] = {-1, 1, 1};
  writeJson(d / "mirrored.gltf", j);
  r = load(d / "mirrored.gltf", 0);
  EXPECT_EQ(windingAgreement(r.mesh), r.mesh.triangles.size());
  EXPECT_FLOAT_EQ(r.mesh.positions[1].x, -1.0f);
  EXPECT_NEAR(r.mesh.normals[1].y, 1.0f, 1e-6f);

  // Without inverseBindMatrices (optional in glTF; tinygltf 2.7 reports it as an error, which the reader
  // drops) the bind matrices are identities: vertex 2 follows the mirrored tip, T(0,3,0) S T(0,1,0).
  j["skins"][0].erase("inverseBindMatrices");
  writeJson(d / "no-ibm.gltf", j);
  r = load(d / "no-ibm.gltf", 0);
  EXPECT_FLOAT_EQ(r.mesh.positions[2].x, -1.0f);
  EXPECT_FLOAT_EQ(r.mesh.positions[2].y, 4.0f);

  // A joint index beyond the skin's joints is an error naming the vertex.
  j["skins"][0]["joints"] = {1};
  writeJson(d / "bad-joint.gltf", j);
  const std::string e = loadError(d / "bad-joint.gltf", 0);
  EXPECT_NE(e.find("bad-joint.gltf: mesh 0 \"Quad\" primitive 0: JOINTS_0 of vertex 2 names joint 1 (the skin has 1)"),
            std::string::npos) << e;
}
