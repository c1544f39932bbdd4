// level.gltf (formats/level_gltf): a level of three hand-made blocks (a .glb from writeGlb; a .gltf with
// an external .bin, interleaved and sparse accessors, a textured material with KHR_texture_transform,
// an animation and a camera; a .gltf with an embedded buffer, an embedded image, TEXCOORD_1 as the AO
// set, EXT_mesh_gpu_instancing and a punctual light) placed by rotated, mirrored, sheared and far
// (1e6) transforms. The output's JSON is checked member by member, and the Khronos glTF validator
// (scripts/install_validator.sh; skipped when not installed) must report no errors. Also: the Khronos
// sample models as blocks, the failures (missing map, bad block, missing UV set) and the many-images
// warning.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bake/runtime/errors.h"
#include "cli_runner.h"
#include "formats/file_util.h"
#include "formats/gltf_writer.h"
#include "formats/level_gltf.h"
#include "formats/png_io.h"
#include "formats/tinygltf.h"
#include "gltf_fixtures.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace aobake;
using namespace aobake::test;

namespace {

// A glTF buffer under construction: views 4-byte aligned, lengths multiples of 4 (so the level's
// .bin size is the sum of the used views' lengths).
struct BufferBuilder {
  std::vector<uint8_t> bytes;
  json views = json::array();
  template <class T>
  int view(const std::vector<T>& v, int stride = 0, int target = 0) {
    size_t off = bytes.size(), len = v.size() * sizeof(T);
    bytes.insert(bytes.end(), reinterpret_cast<const uint8_t*>(v.data()), reinterpret_cast<const uint8_t*>(v.data()) + len);
    while (bytes.size() % 4) bytes.push_back(0);
    json j = {{"buffer", 0}, {"byteOffset", off}, {"byteLength", len}};
    if (stride) j["byteStride"] = stride;
    if (target) j["target"] = target;
    views.push_back(j);
    return int(views.size()) - 1;
  }
  size_t padded(int v) const { return (views[v]["byteLength"].get<size_t>() + 3) / 4 * 4; }
};

// prefix + i (built with += : GCC 12 warns falsely, -Wrestrict, on "literal" + std::to_string()).
std::string numbered(const char* prefix, int i) {
  std::string s = prefix;
  s += std::to_string(i);
  return s;
}

void writeJsonFile(const fs::path& p, const json& j) { writeText(p, j.dump(1)); }

std::vector<uint8_t> fileBytes(const fs::path& p) {
  std::string s = readAll(p);
  return std::vector<uint8_t>(s.begin(), s.end());
}

json glbJson(const fs::path& p) {
  std::string s = readAll(p);
  uint32_t len = 0;
  std::memcpy(&len, s.data() + 12, 4);
  return json::parse(s.substr(20, len));
}

std::string percentDecoded(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i)
    if (s[i] == '%' && i + 2 < s.size()) out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16)), i += 2;
    else out += s[i];
  return out;
}

// The block files of the main test, with what the test needs to know about them.
struct Blocks {
  fs::path dir;
  std::vector<LevelGltfBlock> list;
  size_t usedBinBytes = 0;               // bytes of the bufferViews the level must carry
  std::vector<float> instancingTranslations;
  std::vector<uint8_t> embeddedPng;
};

// Block 0 "crate": two quads with a material each, a .glb as the bake's tests make them.
void makeCrate(Blocks& b) {
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {1, 0, 0}, {0, 0, -1}, {0.02f, 0.02f, 0.48f, 0.98f});
  addQuad(m, {0, 0, -1}, {1, 0, 0}, {0, 1, 0}, {0.52f, 0.02f, 0.98f, 0.98f});
  writeGlb(b.dir / "crate.glb", m);
  b.list.push_back({"crate", b.dir / "crate.glb", 0});
  b.usedBinBytes += glbJson(b.dir / "crate.glb")["buffers"][0]["byteLength"].get<size_t>();
}

// Block 1 "wall": .gltf + "wall data.bin". Interleaved POSITION/NORMAL, a second primitive with a
// sparse POSITION and no material, a textured material (baseColor with KHR_texture_transform, an
// occlusionTexture to be replaced), an animation and a camera (dropped: their data must not reach the
// level's .bin), a two-node hierarchy.
void makeWall(Blocks& b) {
  BufferBuilder buf;
  std::vector<float> interleaved = {0, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 1, 2, 2, 0, 0, 0, 1, 0, 2, 0, 0, 0, 1};
  int vInter = buf.view(interleaved, 24, 34962);
  int vUv = buf.view(std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0}, 0, 34962);
  int vIdx = buf.view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, 0, 34963);
  int vSparseIdx = buf.view(std::vector<uint16_t>{2, 0});
  int vSparseVal = buf.view(std::vector<float>{2, 2, 0.5f});
  int vTime = buf.view(std::vector<float>{0, 1});
  int vAnim = buf.view(std::vector<float>{0, 1, 0, 0, 2, 0});
  for (int v : {vInter, vUv, vIdx, vSparseIdx, vSparseVal}) b.usedBinBytes += buf.padded(v);
  std::ofstream(b.dir / "wall data.bin", std::ios::binary).write((const char*)buf.bytes.data(), std::streamsize(buf.bytes.size()));
  fs::create_directories(b.dir / "tex");
  writePng8Rgb(b.dir / "tex" / "brick 1.png", 2, 2, std::vector<uint8_t>(12, 200));

  json j;
  j["asset"] = {{"version", "2.0"}};
  j["extensionsUsed"] = {"KHR_texture_transform", "KHR_materials_emissive_strength"};
  j["scene"] = 0;
  j["scenes"] = {{{"nodes", {0}}}};
  j["nodes"] = {{{"name", "wall-root"}, {"translation", {0, 1, 0}}, {"camera", 0}, {"children", {1}}},
                {{"name", "wall-panel"}, {"rotation", {0, std::sin(M_PI / 8), 0, std::cos(M_PI / 8)}}, {"mesh", 0}}};
  j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}};
  j["meshes"] = {{{"name", "panel"},
                  {"primitives",
                   {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}}, {"indices", 3}, {"material", 0}},
                    {{"attributes", {{"POSITION", 4}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}}, {"indices", 3}}}}}};
  j["materials"] = {{{"name", "brick"},
                     {"pbrMetallicRoughness",
                      {{"baseColorTexture",
                        {{"index", 0}, {"texCoord", 0},
                         {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0}}, {"scale", {2, 2}}}}}}}},
                       {"metallicFactor", 0.0}}},
                     {"occlusionTexture", {{"index", 0}, {"strength", 0.5}}},
                     {"emissiveFactor", {1, 0.5, 0}},
                     {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 2.0}}}}},
                     {"alphaMode", "MASK"},
                     {"alphaCutoff", 0.3},
                     {"doubleSided", true}}};
  j["textures"] = {{{"sampler", 0}, {"source", 0}}};
  j["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}}};
  j["images"] = {{{"uri", "tex/brick%201.png"}}};
  j["accessors"] = {
      {{"bufferView", vInter}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {2, 2, 0}}},
      {{"bufferView", vInter}, {"byteOffset", 12}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
      {{"bufferView", vUv}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
      {{"bufferView", vIdx}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
      {{"bufferView", vInter}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {2, 2, 0.5}},
       {"sparse", {{"count", 1}, {"indices", {{"bufferView", vSparseIdx}, {"componentType", 5123}}}, {"values", {{"bufferView", vSparseVal}}}}}},
      {{"bufferView", vTime}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0}}, {"max", {1}}},
      {{"bufferView", vAnim}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}};
  j["animations"] = {{{"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}},
                      {"samplers", {{{"input", 5}, {"output", 6}}}}}};
  j["bufferViews"] = buf.views;
  j["buffers"] = {{{"uri", "wall%20data.bin"}, {"byteLength", buf.bytes.size()}}};
  writeJsonFile(b.dir / "wall.gltf", j);
  b.list.push_back({"wall", b.dir / "wall.gltf", 0});
}

// Block 2 "pillar": .gltf with its buffer in a data URI, TEXCOORD_0 and TEXCOORD_1 (the AO set), a PNG
// in a bufferView, a material whose occlusionTexture reads TEXCOORD_1 through KHR_texture_transform,
// a node drawn twice by EXT_mesh_gpu_instancing, and a child node holding a punctual light.
void makePillar(Blocks& b) {
  writePng8Rgb(b.dir / "stone.tmp.png", 2, 2, std::vector<uint8_t>(12, 120));
  b.embeddedPng = fileBytes(b.dir / "stone.tmp.png");
  fs::remove(b.dir / "stone.tmp.png");
  b.instancingTranslations = {-0.5f, 0, 0, 0.5f, 0, 0};
  BufferBuilder buf;
  int vPos = buf.view(std::vector<float>{0, 0, 0, 0.25f, 0, 0, 0.25f, 2, 0, 0, 2, 0}, 0, 34962);
  int vNrm = buf.view(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, 0, 34962);
  int vUv0 = buf.view(std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0}, 0, 34962);
  int vUv1 = buf.view(std::vector<float>{0.1f, 0.9f, 0.9f, 0.9f, 0.9f, 0.1f, 0.1f, 0.1f}, 0, 34962);
  int vIdx = buf.view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, 0, 34963);
  int vInst = buf.view(b.instancingTranslations);
  int vImg = buf.view(b.embeddedPng);
  for (int v : {vPos, vNrm, vUv0, vUv1, vIdx, vInst, vImg}) b.usedBinBytes += buf.padded(v);

  json j;
  j["asset"] = {{"version", "2.0"}};
  j["extensionsUsed"] = {"KHR_texture_transform", "EXT_mesh_gpu_instancing", "KHR_lights_punctual"};
  j["extensions"] = {{"KHR_lights_punctual", {{"lights", {{{"type", "point"}, {"intensity", 10.0}}}}}}};
  j["scene"] = 0;
  j["scenes"] = {{{"nodes", {0}}}};
  j["nodes"] = {{{"name", "pillar"}, {"mesh", 0}, {"children", {1}},
                 {"extensions", {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", 5}}}}}}}},
                {{"name", "lamp"}, {"translation", {0, 3, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}};
  j["meshes"] = {{{"name", "column"},
                  {"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}, {"TEXCOORD_1", 3}}},
                                   {"indices", 4}, {"material", 0}}}}}};
  j["materials"] = {{{"name", "stone"},
                     {"pbrMetallicRoughness",
                      {{"baseColorTexture",
                        {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"rotation", 0.3}}}}}}},
                       {"metallicFactor", 0.0}}},
                     {"occlusionTexture",
                      {{"index", 0}, {"texCoord", 1},
                       {"extensions", {{"KHR_texture_transform", {{"offset", {0.25, 0.25}}, {"scale", {0.5, 0.5}}}}}}}}}};
  j["textures"] = {{{"source", 0}}};
  j["images"] = {{{"bufferView", vImg}, {"mimeType", "image/png"}}};
  j["accessors"] = {
      {{"bufferView", vPos}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {0.25, 2, 0}}},
      {{"bufferView", vNrm}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
      {{"bufferView", vUv0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
      {{"bufferView", vUv1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
      {{"bufferView", vIdx}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
      {{"bufferView", vInst}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}};
  j["bufferViews"] = buf.views;
  j["buffers"] = {{{"uri", "data:application/octet-stream;base64," + base64(buf.bytes)}, {"byteLength", buf.bytes.size()}}};
  writeJsonFile(b.dir / "pillar.gltf", j);
  b.list.push_back({"pillar", b.dir / "pillar.gltf", 1});
}

void writeMap(const fs::path& p, float v = 0.75f) {
  fs::create_directories(p.parent_path());
  writePng16Grey(p, 4, 4, std::vector<float>(16, v));
}

glm::dmat4 rotateY(double degrees) { return glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::dvec3(0, 1, 0)); }

// A node's local transform from its matrix or TRS members.
glm::dmat4 localTransform(const json& n) {
  glm::dmat4 m(1.0);
  if (n.contains("matrix")) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = n["matrix"][c * 4 + r].get<double>();
    return m;
  }
  if (n.contains("translation")) m = glm::translate(m, glm::dvec3(n["translation"][0], n["translation"][1], n["translation"][2]));
  if (n.contains("rotation")) {
    const json& q = n["rotation"];
    m = m * glm::mat4_cast(glm::dquat(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>()));
  }
  if (n.contains("scale")) m = glm::scale(m, glm::dvec3(n["scale"][0], n["scale"][1], n["scale"][2]));
  return m;
}

// The meshes of node n and its descendants.
void meshesBelow(const json& doc, int n, std::vector<int>& out) {
  const json& node = doc["nodes"][n];
  if (node.contains("mesh")) out.push_back(node["mesh"].get<int>());
  if (node.contains("children"))
    for (const auto& c : node["children"]) meshesBelow(doc, c.get<int>(), out);
}

// Floats of accessor a read from the level's .bin (tightly packed or strided).
std::vector<float> accessorFloats(const json& doc, const std::vector<uint8_t>& bin, int a, int comps) {
  const json& acc = doc["accessors"][a];
  const json& view = doc["bufferViews"][acc["bufferView"].get<int>()];
  size_t stride = view.value("byteStride", size_t(comps * 4));
  size_t base = view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0));
  std::vector<float> out;
  for (size_t i = 0; i < acc["count"].get<size_t>(); ++i)
    for (int k = 0; k < comps; ++k) {
      float f;
      std::memcpy(&f, bin.data() + base + i * stride + 4 * k, 4);
      out.push_back(f);
    }
  return out;
}

// The validator's summary of `file` (tests/validate_gltf.js), or a null json when it is not installed.
json validate(const fs::path& file) {
  fs::path src = AOBAKE_SOURCE_DIR;
  if (!fs::is_directory(src / "build" / "npm" / "node_modules" / "gltf-validator")) return nullptr;
  if (std::system("command -v node >/dev/null 2>&1") != 0) return nullptr;
  fs::path out = file.parent_path().parent_path() / (file.stem().string() + ".validation.json");
  std::string cmd = "node '" + (src / "tests" / "validate_gltf.js").string() + "' '" + file.string() + "' > '" +
                    out.string() + "'";
  int status = std::system(cmd.c_str());
  std::string text = readAll(out);
  EXPECT_NE(text, "") << "validate_gltf.js printed nothing (status " << status << ")";
  json r = json::parse(text, nullptr, false);
  EXPECT_FALSE(r.is_discarded()) << text;
  return r;
}

// Without the validator a check is skipped, except under CI=true (what .ci/run sets), where it fails:
// CI installs the validator, so a missing one there is a broken setup, not a machine without npm.
bool underCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

#define SKIP_WITHOUT_VALIDATOR(report)                                                                       \
  if ((report).is_null()) {                                                                                  \
    if (underCi()) FAIL() << "CI=true and the glTF validator is not installed (scripts/install_validator.sh)"; \
    GTEST_SKIP() << "the glTF validator is not installed: run scripts/install_validator.sh (npm gltf-validator " \
                    "into build/npm)";                                                                          \
  }

std::string issuesText(const json& r) {
  std::string s;
  for (const auto& m : r["issues"])
    s += "  " + m["code"].get<std::string>() + " (severity " + std::to_string(m["severity"].get<int>()) + ") at " +
         m.value("pointer", "") + ": " + m["message"].get<std::string>() + "\n";
  return s;
}

class LevelGltf : public ::testing::Test {
 protected:
  void SetUp() override {
    // A folder per test: ctest runs the tests of this file in parallel processes.
    root = scratchDir(std::string("level-gltf-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    blocks.dir = root / "blocks";
    fs::create_directories(blocks.dir);
    makeCrate(blocks), makeWall(blocks), makePillar(blocks);
    out = root / "level out";
    target = out / "level.gltf";
    // The blocks' own maps beside the blocks, the instances' own maps in the output folder.
    for (const char* n : {"crate", "wall", "pillar"}) writeMap(blocks.dir / (std::string(n) + ".ao.png"));
    for (const char* n : {"c1.png", "w0 ao.png", "säule #1.png"}) writeMap(out / "maps" / fs::u8path(n), 0.5f);

    glm::dmat4 shear(1.0);
    shear[1][0] = 0.5;  // x += 0.5 y
    shear[3] = glm::dvec4(-4, 0, 2, 1);
    instances = {
        {"c0", 0, glm::dmat4(1.0), blocks.dir / "crate.ao.png"},
        {"c1", 0, glm::translate(glm::dmat4(1.0), glm::dvec3(1000000.123456789, 0, -999999.9375)) * rotateY(90), out / "maps" / "c1.png"},
        {"w0", 1, glm::translate(glm::dmat4(1.0), glm::dvec3(3, 0, 0)) * glm::scale(glm::dmat4(1.0), glm::dvec3(-1, 1, 1)),
         out / "maps" / "w0 ao.png"},
        {"w1", 1, glm::translate(glm::dmat4(1.0), glm::dvec3(1e6, 0, 5)) * rotateY(45) * glm::scale(glm::dmat4(1.0), glm::dvec3(2)),
         blocks.dir / "wall.ao.png"},
        {"p0", 2, glm::translate(glm::dmat4(1.0), glm::dvec3(1e6, 2, 1e6)), out / "maps" / fs::u8path("säule #1.png")},
        {"p1", 2, shear, blocks.dir / "pillar.ao.png"},
    };
    // Maps outside the output folder are copies in its textures/ folder ("" here: checked by content).
    expectedUri = {"", "maps/c1.png", "maps/w0%20ao.png", "", "maps/s%C3%A4ule%20%231.png", ""};
  }

  fs::path root, out, target;
  Blocks blocks;
  std::vector<LevelGltfInstance> instances;
  std::vector<std::string> expectedUri;
};

TEST_F(LevelGltf, WritesEveryInstanceWithItsOwnMaterialsAndMap) {
  LevelGltfReport rep = writeLevelGltf(target, blocks.list, instances);
  ASSERT_TRUE(fs::is_regular_file(target));
  const json doc = json::parse(readAll(target));
  const std::vector<uint8_t> bin = fileBytes(out / "level.bin");

  // Counts: instance nodes (+1 for the sheared one) and per instance the block's nodes (crate 1, wall 2,
  // pillar 1: its light's node is left out, empty); one mesh per instance; materials: crate 2,
  // wall 2 (brick + the default for the primitive without one), pillar 1; images: 6 maps, the wall's
  // brick, the pillar's embedded PNG.
  EXPECT_EQ(rep.nodes, 6u + 1u + 2 * 1 + 2 * 2 + 2 * 1);
  EXPECT_EQ(rep.meshes, 6u);
  EXPECT_EQ(rep.materials, 2u * 2 + 2 * 2 + 2 * 1);
  EXPECT_EQ(rep.images, 8u);
  EXPECT_EQ(doc["nodes"].size(), rep.nodes);
  EXPECT_EQ(doc["meshes"].size(), rep.meshes);
  EXPECT_EQ(doc["materials"].size(), rep.materials);
  EXPECT_EQ(doc["images"].size(), rep.images);
  EXPECT_EQ(doc["asset"]["version"], "2.0");

  // Dropped parts are reported per block.
  std::string warnings;
  for (const auto& w : rep.warnings) warnings += w + "\n";
  EXPECT_NE(warnings.find("wall.gltf: dropped animations, cameras"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("pillar.gltf: dropped KHR_lights_punctual lights"), std::string::npos) << warnings;
  EXPECT_EQ(rep.warnings.size(), 2u) << warnings;

  // The scene: one node per instance, named after it, placed by its transform.
  const json& scene = doc["scenes"][doc["scene"].get<int>()];
  ASSERT_EQ(scene["nodes"].size(), instances.size());
  std::set<int> materialsSeen;
  for (size_t i = 0; i < instances.size(); ++i) {
    SCOPED_TRACE(instances[i].name);
    const int n = scene["nodes"][i].get<int>();
    const json& node = doc["nodes"][n];
    EXPECT_EQ(node["name"], instances[i].name);
    const glm::dmat4& t = instances[i].transform;
    if (i == 0) {  // identity: no transform members
      EXPECT_FALSE(node.contains("matrix") || node.contains("translation") || node.contains("rotation") || node.contains("scale"));
    } else if (instances[i].name != "p1") {  // written exactly as given, column-major
      ASSERT_TRUE(node.contains("matrix"));
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_EQ(node["matrix"][c * 4 + r].get<double>(), t[c][r]) << c << "," << r;
    } else {  // shear: two TRS nodes whose product is the transform
      EXPECT_FALSE(node.contains("matrix"));
      ASSERT_EQ(node["children"].size(), 1u);
      const json& inner = doc["nodes"][node["children"][0].get<int>()];
      EXPECT_EQ(inner["name"], "p1/shear");
      glm::dmat4 m = localTransform(node) * localTransform(inner);
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[c][r], t[c][r], 1e-14) << c << "," << r;
    }
    // Every primitive below the instance uses a material of its own whose occlusionTexture is the
    // instance's map on the block's AO UV set.
    std::vector<int> meshes;
    meshesBelow(doc, n, meshes);
    ASSERT_EQ(meshes.size(), 1u);
    const int uvSet = blocks.list[instances[i].block].uvSet;
    for (const auto& prim : doc["meshes"][meshes[0]]["primitives"]) {
      ASSERT_TRUE(prim.contains("material"));
      const int mi = prim["material"].get<int>();
      EXPECT_TRUE(materialsSeen.insert(mi).second) << "material " << mi << " is shared";
      const json& mat = doc["materials"][mi];
      EXPECT_EQ(mat["name"].get<std::string>().rfind(instances[i].name + "/", 0), 0u) << mat["name"];
      ASSERT_TRUE(mat.contains("occlusionTexture"));
      EXPECT_EQ(mat["occlusionTexture"]["texCoord"], uvSet);
      EXPECT_FALSE(mat["occlusionTexture"].contains("strength"));
      const json& tex = doc["textures"][mat["occlusionTexture"]["index"].get<int>()];
      const json& img = doc["images"][tex["source"].get<int>()];
      EXPECT_EQ(img["mimeType"], "image/png");
      const fs::path file = out / fs::u8path(percentDecoded(img["uri"]));
      if (!expectedUri[i].empty()) {
        EXPECT_EQ(img["uri"], expectedUri[i]);
        EXPECT_TRUE(fs::equivalent(file, instances[i].map));
      } else {
        EXPECT_EQ(img["uri"].get<std::string>().rfind("textures/", 0), 0u) << img["uri"];
        EXPECT_EQ(readAll(file), readAll(instances[i].map)) << img["uri"];  // a copy of the block's map
      }
      const json& sampler = doc["samplers"][tex["sampler"].get<int>()];
      EXPECT_EQ(sampler["wrapS"], 33071);
      EXPECT_EQ(sampler["minFilter"], 9987);
    }
  }

  // The node hierarchy below an instance is the block's, with its transforms.
  {
    const json& w1 = doc["nodes"][scene["nodes"][3].get<int>()];
    ASSERT_EQ(w1["children"].size(), 1u);
    const json& wallRoot = doc["nodes"][w1["children"][0].get<int>()];
    EXPECT_EQ(wallRoot["name"], "wall-root");
    EXPECT_EQ(wallRoot["translation"], json({0, 1, 0}));
    EXPECT_FALSE(wallRoot.contains("camera"));
    const json& panel = doc["nodes"][wallRoot["children"][0].get<int>()];
    EXPECT_EQ(panel["name"], "wall-panel");
    EXPECT_DOUBLE_EQ(panel["rotation"][1].get<double>(), std::sin(M_PI / 8));
  }

  // Materials keep every other property; the wall's KHR_texture_transform (on the baseColorTexture,
  // which reads TEXCOORD_0 = the AO set) is copied onto the occlusionTexture; the primitive without a
  // material gets the default material with the map.
  {
    const json& mesh = doc["meshes"][doc["nodes"][doc["nodes"][doc["nodes"][scene["nodes"][2].get<int>()]["children"][0].get<int>()]
                                                       ["children"][0].get<int>()]["mesh"].get<int>()];
    ASSERT_EQ(mesh["primitives"].size(), 2u);
    const json& brick = doc["materials"][mesh["primitives"][0]["material"].get<int>()];
    EXPECT_EQ(brick["name"], "w0/brick");
    EXPECT_EQ(brick["alphaMode"], "MASK");
    EXPECT_EQ(brick["alphaCutoff"], 0.3);
    EXPECT_EQ(brick["doubleSided"], true);
    EXPECT_EQ(brick["emissiveFactor"], json({1, 0.5, 0}));
    EXPECT_EQ(brick["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"], 2.0);
    const json& base = brick["pbrMetallicRoughness"]["baseColorTexture"];
    const json transform = {{"offset", {0.5, 0}}, {"scale", {2, 2}}};
    EXPECT_EQ(base["extensions"]["KHR_texture_transform"], transform);
    EXPECT_EQ(brick["occlusionTexture"]["extensions"]["KHR_texture_transform"], transform);
    const json& baseImg = doc["images"][doc["textures"][base["index"].get<int>()]["source"].get<int>()];
    EXPECT_EQ(baseImg["uri"].get<std::string>().rfind("textures/", 0), 0u) << baseImg["uri"];
    EXPECT_NE(baseImg["uri"].get<std::string>().find("brick%201.png"), std::string::npos) << baseImg["uri"];
    EXPECT_EQ(readAll(out / fs::u8path(percentDecoded(baseImg["uri"]))), readAll(blocks.dir / "tex" / "brick 1.png"));
    EXPECT_EQ(doc["samplers"][doc["textures"][base["index"].get<int>()]["sampler"].get<int>()]["magFilter"], 9728);
    const json& def = doc["materials"][mesh["primitives"][1]["material"].get<int>()];
    EXPECT_EQ(def["name"], "w0/default");
    EXPECT_FALSE(def.contains("pbrMetallicRoughness"));
    EXPECT_EQ(doc["images"][doc["textures"][def["occlusionTexture"]["index"].get<int>()]["source"].get<int>()]["uri"],
              "maps/w0%20ao.png");
    EXPECT_FALSE(def["occlusionTexture"].contains("extensions"));
    // The sparse accessor is carried with its parts.
    const json& sparse = doc["accessors"][mesh["primitives"][1]["attributes"]["POSITION"].get<int>()];
    ASSERT_TRUE(sparse.contains("sparse"));
    EXPECT_EQ(sparse["sparse"]["count"], 1);
    EXPECT_EQ(sparse["max"], json({2, 2, 0.5}));
    for (const char* part : {"indices", "values"})
      EXPECT_LT(sparse["sparse"][part]["bufferView"].get<size_t>(), doc["bufferViews"].size());
  }

  // The pillar: the transform that its occlusionTexture applied to TEXCOORD_1 (preferred over the
  // baseColorTexture's, which reads TEXCOORD_0), EXT_mesh_gpu_instancing with its accessor remapped,
  // the embedded image copied.
  {
    const json& p0 = doc["nodes"][scene["nodes"][4].get<int>()];
    const json& pillar = doc["nodes"][p0["children"][0].get<int>()];
    EXPECT_EQ(pillar["name"], "pillar");
    EXPECT_FALSE(pillar.contains("children"));  // the lamp's node, empty without its light
    const int inst = pillar["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["TRANSLATION"].get<int>();
    EXPECT_EQ(accessorFloats(doc, bin, inst, 3), blocks.instancingTranslations);
    const json& stone = doc["materials"][doc["meshes"][pillar["mesh"].get<int>()]["primitives"][0]["material"].get<int>()];
    EXPECT_EQ(stone["occlusionTexture"]["texCoord"], 1);
    EXPECT_EQ(stone["occlusionTexture"]["extensions"]["KHR_texture_transform"],
              json({{"offset", {0.25, 0.25}}, {"scale", {0.5, 0.5}}}));
    EXPECT_EQ(stone["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"]["rotation"], 0.3);
    const json& img = doc["images"][doc["textures"][stone["pbrMetallicRoughness"]["baseColorTexture"]["index"].get<int>()]["source"].get<int>()];
    ASSERT_TRUE(img.contains("bufferView"));
    EXPECT_EQ(img["mimeType"], "image/png");
    const json& view = doc["bufferViews"][img["bufferView"].get<int>()];
    std::vector<uint8_t> png(bin.begin() + view["byteOffset"].get<size_t>(),
                             bin.begin() + view["byteOffset"].get<size_t>() + view["byteLength"].get<size_t>());
    EXPECT_EQ(png, blocks.embeddedPng);
  }

  // Geometry is shared: instances of one block use the same accessors; the bytes are the block's.
  {
    auto position = [&](size_t i) {
      std::vector<int> meshes;
      meshesBelow(doc, scene["nodes"][i].get<int>(), meshes);
      return doc["meshes"][meshes[0]]["primitives"][0]["attributes"]["POSITION"].get<int>();
    };
    EXPECT_EQ(position(0), position(1));
    EXPECT_EQ(position(2), position(3));
    EXPECT_EQ(position(4), position(5));
    EXPECT_NE(position(0), position(2));
    EXPECT_EQ(accessorFloats(doc, bin, position(2), 3), std::vector<float>({0, 0, 0, 2, 0, 0, 2, 2, 0, 0, 2, 0}));
  }

  // The buffer holds the used views of every block once (not the wall's animation data).
  ASSERT_EQ(doc["buffers"].size(), 1u);
  EXPECT_EQ(doc["buffers"][0]["uri"], "level.bin");
  EXPECT_EQ(doc["buffers"][0]["byteLength"].get<size_t>(), bin.size());
  EXPECT_EQ(bin.size(), blocks.usedBinBytes);
  EXPECT_EQ(doc["bufferViews"].size(), 4u * 2 + 5 + 7);  // crate: 4 per primitive; wall 5 used of 7; pillar 7

  // Every image file the level names exists.
  for (const auto& img : doc["images"])
    if (img.contains("uri")) {
      EXPECT_TRUE(fs::is_regular_file(out / fs::u8path(percentDecoded(img["uri"])))) << img["uri"];
    }

  // Extensions: what the level uses, nothing it dropped.
  std::set<std::string> used(doc["extensionsUsed"].begin(), doc["extensionsUsed"].end());
  EXPECT_EQ(used, std::set<std::string>({"EXT_mesh_gpu_instancing", "KHR_materials_emissive_strength", "KHR_texture_transform"}));
  EXPECT_FALSE(doc.contains("extensionsRequired"));
  EXPECT_FALSE(doc.contains("animations") || doc.contains("cameras") || doc.contains("extensions"));

  // No temporary files are left.
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_TRUE(e.path().filename() == "level.gltf" || e.path().filename() == "level.bin" || e.path().filename() == "maps" ||
                e.path().filename() == "textures")
        << e.path();
  // The copies: one per distinct content, nothing else.
  std::set<std::string> copies;
  for (const auto& e : fs::directory_iterator(out / "textures")) copies.insert(readAll(e.path()));
  size_t copyFiles = size_t(std::distance(fs::directory_iterator(out / "textures"), fs::directory_iterator()));
  EXPECT_EQ(copies.size(), copyFiles);

  const json v = validate(target);
  SKIP_WITHOUT_VALIDATOR(v);
  std::printf("glTF validator %s on the test level: %d errors, %d warnings, %d infos, %d hints\n%s",
              v["validatorVersion"].get<std::string>().c_str(), v["numErrors"].get<int>(), v["numWarnings"].get<int>(),
              v["numInfos"].get<int>(), v["numHints"].get<int>(), issuesText(v).c_str());
  EXPECT_EQ(v["numErrors"], 0) << issuesText(v);
  EXPECT_EQ(v["numWarnings"], 0) << issuesText(v);
}

TEST_F(LevelGltf, FarTranslationsKeepTheirPrecision) {
  // 1e6 + 2^-20: representable in double (spacing at 1e6 is 1.2e-10), lost in float32 (0.0625).
  const double x = 1e6 + std::ldexp(1.0, -20);
  instances = {{"far", 0, glm::translate(glm::dmat4(1.0), glm::dvec3(x, -x, 3 * x)), blocks.dir / "crate.ao.png"}};
  writeLevelGltf(target, blocks.list, instances);
  const json doc = json::parse(readAll(target));
  EXPECT_EQ(doc["nodes"][0]["matrix"][12].get<double>(), x);
  EXPECT_EQ(doc["nodes"][0]["matrix"][13].get<double>(), -x);
  EXPECT_EQ(doc["nodes"][0]["matrix"][14].get<double>(), 3 * x);
}

TEST_F(LevelGltf, ShearedAndMirroredTransformsBecomeExactTrsNodes) {
  // Shear matrices with and without reflection, scale and far translation.
  std::vector<glm::dmat4> ms;
  for (int k = 0; k < 6; ++k) {
    glm::dmat4 m(1.0);
    m[0] = glm::dvec4(1.5 + 0.1 * k, 0.2, -0.3 * k, 0);
    m[1] = glm::dvec4(0.4, (k % 2 ? -1.0 : 1.0) * (0.9 + k), 0.1, 0);
    m[2] = glm::dvec4(-0.2 * k, 0.3, 2.0, 0);
    m[3] = glm::dvec4(1e6 * k, 7, -1e6, 1);
    ms.push_back(m);
  }
  instances.clear();
  for (size_t k = 0; k < ms.size(); ++k) instances.push_back({numbered("s", int(k)), 0, ms[k], blocks.dir / "crate.ao.png"});
  writeLevelGltf(target, blocks.list, instances);
  const json doc = json::parse(readAll(target));
  for (size_t k = 0; k < ms.size(); ++k) {
    const json& outer = doc["nodes"][doc["scenes"][0]["nodes"][k].get<int>()];
    const json& inner = doc["nodes"][outer["children"][0].get<int>()];
    EXPECT_EQ(inner["children"].size(), 1u);
    for (const json* n : {&outer, &inner}) {
      EXPECT_FALSE(n->contains("matrix"));
      if (n->contains("rotation")) {
        double len = 0;
        for (const auto& c : (*n)["rotation"]) len += c.get<double>() * c.get<double>();
        EXPECT_NEAR(len, 1.0, 1e-15);
      }
    }
    glm::dmat4 m = localTransform(outer) * localTransform(inner);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[c][r], ms[k][c][r], 1e-13 * (c == 3 ? 1e6 : 1.0)) << k << ": " << c << "," << r;
  }
  const json v = validate(target);
  SKIP_WITHOUT_VALIDATOR(v);
  EXPECT_EQ(v["numErrors"], 0) << issuesText(v);
}

TEST_F(LevelGltf, MissingMapIsAnInputErrorNamingInstanceAndFile) {
  instances[3].map = out / "maps" / "gone.png";
  try {
    writeLevelGltf(target, blocks.list, instances);
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("instance 3 \"w1\""), std::string::npos) << what;
    EXPECT_NE(what.find(pathString(out / "maps" / "gone.png")), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_FALSE(fs::exists(out / "level.bin"));
}

TEST_F(LevelGltf, MapThatIsNoImageIsAnInputError) {
  writeText(out / "maps" / "not.png", "EXR?");
  instances[1].map = out / "maps" / "not.png";
  try {
    writeLevelGltf(target, blocks.list, instances);
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("instance 1 \"c1\""), std::string::npos) << what;
    EXPECT_NE(what.find("not a PNG or JPEG"), std::string::npos) << what;
  }
}

TEST_F(LevelGltf, BadBlocksAndInstancesAreInputErrors) {
  auto error = [&](std::vector<LevelGltfBlock> b, std::vector<LevelGltfInstance> in) -> std::string {
    try {
      writeLevelGltf(target, b, in);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  {  // a block file that is missing
    auto b = blocks.list;
    b[1].gltf = blocks.dir / "nowhere.gltf";
    std::string what = error(b, instances);
    EXPECT_NE(what.find("nowhere.gltf"), std::string::npos) << what;
    EXPECT_NE(what.find("does not exist"), std::string::npos) << what;
  }
  {  // the AO UV set missing from a primitive
    auto b = blocks.list;
    b[1].uvSet = 1;
    std::string what = error(b, instances);
    EXPECT_NE(what.find("wall.gltf: mesh 0 \"panel\" primitive 0: TEXCOORD_1 missing"), std::string::npos) << what;
  }
  {  // an index out of range in a block
    json j = json::parse(readAll(blocks.dir / "wall.gltf"));
    j["meshes"][0]["primitives"][0]["indices"] = 42;
    writeJsonFile(blocks.dir / "broken.gltf", j);
    auto b = blocks.list;
    b[1].gltf = blocks.dir / "broken.gltf";
    std::string what = error(b, instances);
    EXPECT_NE(what.find("broken.gltf"), std::string::npos) << what;
    EXPECT_NE(what.find("indices"), std::string::npos) << what;
  }
  {  // an instance's block index
    auto in = instances;
    in[2].block = 7;
    std::string what = error(blocks.list, in);
    EXPECT_NE(what.find("instance 2 \"w0\": block 7 does not exist"), std::string::npos) << what;
  }
  {  // singular, projective and non-finite transforms
    auto in = instances;
    in[1].transform = glm::scale(glm::dmat4(1.0), glm::dvec3(1, 0, 1));
    EXPECT_NE(error(blocks.list, in).find("instance 1 \"c1\": the transform is singular"), std::string::npos);
    in[1].transform = glm::dmat4(1.0);
    in[1].transform[0][3] = 0.5;
    EXPECT_NE(error(blocks.list, in).find("not affine"), std::string::npos);
    in[1].transform = glm::dmat4(1.0);
    in[1].transform[3][0] = NAN;
    EXPECT_NE(error(blocks.list, in).find("not finite"), std::string::npos);
  }
}

TEST_F(LevelGltf, UnwritableTargetIsAnOutputError) {
  writeText(root / "file", "x");
  EXPECT_THROW(writeLevelGltf(root / "file" / "level.gltf", blocks.list, instances), OutputError);
}

TEST_F(LevelGltf, ManySeparateMapFilesAreWarnedAbout) {
  // 1001 instances with a map file each: past the warning threshold (three.js fails at about 1300).
  fs::create_directories(out / "many");
  instances.clear();
  for (int i = 0; i < 1001; ++i) {
    fs::path map = out / "many" / (numbered("m", i) + ".png");
    fs::copy_file(blocks.dir / "crate.ao.png", map);
    instances.push_back({numbered("i", i), 0, glm::translate(glm::dmat4(1.0), glm::dvec3(i, 0, 0)), map});
  }
  LevelGltfReport rep = writeLevelGltf(target, blocks.list, instances);
  ASSERT_EQ(rep.warnings.size(), 1u);
  EXPECT_NE(rep.warnings[0].find("1001 separate image files"), std::string::npos) << rep.warnings[0];
  EXPECT_NE(rep.warnings[0].find("1300"), std::string::npos) << rep.warnings[0];
  EXPECT_NE(rep.warnings[0].find(".glb"), std::string::npos) << rep.warnings[0];
  // 1000 is still quiet; a shared map counts once.
  instances.pop_back();
  EXPECT_TRUE(writeLevelGltf(target, blocks.list, instances).warnings.empty());
  instances.push_back(instances[0]);
  instances.back().name = "again";
  EXPECT_TRUE(writeLevelGltf(target, blocks.list, instances).warnings.empty());
  // A .glb embeds them: no warning however many.
  instances.push_back({"one-more", 0, glm::dmat4(1.0), out / "many" / "extra.png"});
  fs::copy_file(blocks.dir / "crate.ao.png", out / "many" / "extra.png");
  EXPECT_FALSE(writeLevelGltf(target, blocks.list, instances).warnings.empty());
  EXPECT_TRUE(writeLevelGltf(out / "level.glb", blocks.list, instances).warnings.empty());
}

// level.glb: one file, its BIN chunk holding the geometry, every map and every block image file; no URI
// left but data: ones. The validator reads it without errors or warnings.
TEST_F(LevelGltf, GlbEmbedsEveryMapAndImage) {
  const fs::path glb = out / "level.glb";
  ASSERT_TRUE(isGlbTarget(glb) && isGlbTarget(out / "LEVEL.GLB") && !isGlbTarget(target));
  LevelGltfReport rep = writeLevelGltf(glb, blocks.list, instances);
  const std::vector<uint8_t> bytes = fileBytes(glb);
  ASSERT_GE(bytes.size(), 28u);
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  ASSERT_EQ(u32(0), 0x46546C67u);  // "glTF"
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), bytes.size());
  const uint32_t jsonLength = u32(12);
  ASSERT_EQ(u32(16), 0x4E4F534Au);  // "JSON"
  const json doc = json::parse(std::string(bytes.begin() + 20, bytes.begin() + 20 + jsonLength));
  const size_t binAt = 20 + jsonLength;
  ASSERT_EQ(u32(binAt + 4), 0x004E4942u);  // "BIN\0"
  const uint32_t binLength = u32(binAt);
  EXPECT_EQ(binAt + 8 + binLength, bytes.size());
  ASSERT_EQ(doc["buffers"].size(), 1u);
  EXPECT_FALSE(doc["buffers"][0].contains("uri"));
  EXPECT_LE(doc["buffers"][0]["byteLength"].get<size_t>(), binLength);
  EXPECT_FALSE(fs::exists(out / "level.bin"));

  // Every image is a bufferView; a map's image (named after its file) holds that file's bytes, and each of
  // the six map files is there once.
  std::map<fs::path, size_t> mapImages;
  for (const auto& img : doc["images"]) {
    ASSERT_TRUE(img.contains("bufferView")) << img.dump();
    EXPECT_FALSE(img.contains("uri"));
    EXPECT_TRUE(img["mimeType"] == "image/png" || img["mimeType"] == "image/jpeg") << img.dump();
    const json& view = doc["bufferViews"][img["bufferView"].get<int>()];
    EXPECT_FALSE(view.contains("target"));
    const size_t at = binAt + 8 + view.value("byteOffset", size_t(0));
    const std::vector<uint8_t> embedded(bytes.begin() + at, bytes.begin() + at + view["byteLength"].get<size_t>());
    for (const auto& inst : instances)
      if (img.value("name", "") == pathString(inst.map.filename())) {
        EXPECT_EQ(embedded, fileBytes(inst.map)) << inst.map;
        ++mapImages[inst.map];
        break;
      }
  }
  EXPECT_EQ(mapImages.size(), 6u);
  for (const auto& [file, n] : mapImages) EXPECT_EQ(n, 1u) << file;
  EXPECT_EQ(rep.images, doc["images"].size());
  // The same level otherwise: as many nodes, meshes and materials as level.gltf.
  LevelGltfReport plain = writeLevelGltf(target, blocks.list, instances);
  EXPECT_EQ(rep.nodes, plain.nodes);
  EXPECT_EQ(rep.materials, plain.materials);
  EXPECT_EQ(rep.images, plain.images);

  const json v = validate(glb);
  SKIP_WITHOUT_VALIDATOR(v);
  EXPECT_EQ(v["numErrors"], 0) << issuesText(v);
  EXPECT_EQ(v["numWarnings"], 0) << issuesText(v);
}

TEST_F(LevelGltf, BothTargetsInOneCallEqualSeparateCalls) {
  // assemble --gltf --glb: the blocks are read once for both files, which equal what one call per file writes.
  const fs::path glb = out / "level.glb";
  const std::vector<LevelGltfReport> both = writeLevelGltfs({target, glb}, blocks.list, instances);
  ASSERT_EQ(both.size(), 2u);
  const std::vector<uint8_t> gltfBytes = fileBytes(target), binBytes = fileBytes(out / "level.bin"), glbBytes = fileBytes(glb);
  fs::remove(target), fs::remove(out / "level.bin"), fs::remove(glb);
  const LevelGltfReport one = writeLevelGltf(target, blocks.list, instances), other = writeLevelGltf(glb, blocks.list, instances);
  EXPECT_EQ(fileBytes(target), gltfBytes);
  EXPECT_EQ(fileBytes(out / "level.bin"), binBytes);
  EXPECT_EQ(fileBytes(glb), glbBytes);
  EXPECT_EQ(both[0].warnings, one.warnings);
  EXPECT_EQ(both[1].warnings, other.warnings);
  EXPECT_EQ(both[0].copiedImages, one.copiedImages);
  EXPECT_GT(one.copiedImages, 0u);  // the .gltf copies outside maps and textures, the .glb embeds them
  EXPECT_EQ(other.copiedImages, 0u);
  EXPECT_EQ(both[1].images, other.images);
}

TEST_F(LevelGltf, BlocksSharingATextureFileShareItsImage) {
  // Two blocks made from the same file (a kit's shared texture, as far as the level can tell).
  blocks.list.push_back({"wall-again", blocks.dir / "wall.gltf", 0});
  instances.push_back({"w2", 3, glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, 9)), blocks.dir / "wall.ao.png"});
  LevelGltfReport rep = writeLevelGltf(target, blocks.list, instances);
  const json doc = json::parse(readAll(target));
  size_t bricks = 0;
  for (const auto& img : doc["images"]) bricks += img.value("uri", "").find("brick%201.png") != std::string::npos;
  EXPECT_EQ(bricks, 1u);
  EXPECT_EQ(rep.images, 8u);
}

// level.gltf's folder can be moved or sent: nothing it names lies outside it (block textures and the maps
// of unchanged instances are copies inside), and the moved level still loads with its images and validates.
TEST_F(LevelGltf, MovedFolderStillLoadsAndValidates) {
  LevelGltfReport rep = writeLevelGltf(target, blocks.list, instances);
  EXPECT_GE(rep.copiedImages, 2u);  // the brick texture and the blocks' own maps
  const fs::path moved = root / "moved" / "elsewhere";
  fs::remove_all(root / "moved");
  fs::create_directories(moved.parent_path());
  fs::rename(out, moved);
  const json doc = json::parse(readAll(moved / "level.gltf"));
  for (const auto& img : doc["images"]) {
    const std::string uri = img.value("uri", "");
    EXPECT_EQ(uri.find(".."), std::string::npos) << uri;
    if (!uri.empty()) {
      EXPECT_TRUE(fs::is_regular_file(moved / fs::u8path(percentDecoded(uri)))) << uri;
    }
  }
  // It loads from its new place (tinygltf reads level.bin there), and every image file is a PNG.
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                           void*) { return true; },
                        nullptr);  // aobake's tinygltf decodes no images; the files are checked below
  std::string err, warn;
  EXPECT_TRUE(loader.LoadASCIIFromFile(&model, &err, &warn, pathString(moved / "level.gltf"))) << err;
  EXPECT_EQ(model.images.size(), doc["images"].size());
  for (const auto& im : model.images) {
    if (im.uri.empty()) continue;
    EXPECT_EQ(readAll(moved / fs::u8path(percentDecoded(im.uri))).substr(0, 4), "\x89PNG") << im.uri;
  }
  const json v = validate(moved / "level.gltf");
  SKIP_WITHOUT_VALIDATOR(v);
  EXPECT_EQ(v["numErrors"], 0) << issuesText(v);
}

// Morph targets are kept with their weights (the bake applied them, and a viewer must show the same
// shape): the fuzz seed quad-morph.gltf, whose node weights override its mesh's.
TEST(LevelGltfMorph, TargetsAndWeightsAreKept) {
  const fs::path block = fs::path(AOBAKE_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "gltf" / "quad-morph.gltf";
  const fs::path dir = scratchDir("level-gltf-morph");
  writeMap(dir / "maps" / "ao.png");
  std::vector<LevelGltfInstance> instances = {{"a", 0, glm::dmat4(1.0), dir / "maps" / "ao.png"},
                                              {"b", 0, glm::translate(glm::dmat4(1.0), glm::dvec3(2, 0, 0)), dir / "maps" / "ao.png"}};
  LevelGltfReport rep = writeLevelGltf(dir / "out" / "level.gltf", {{"quad", block, 0}}, instances);
  for (const auto& w : rep.warnings) EXPECT_EQ(w.find("morph"), std::string::npos) << w;
  const json doc = json::parse(readAll(dir / "out" / "level.gltf"));
  ASSERT_EQ(doc["meshes"].size(), 2u);
  for (const auto& mesh : doc["meshes"]) {
    EXPECT_EQ(mesh["weights"], json::array({0.5, 0}));
    ASSERT_EQ(mesh["primitives"][0]["targets"].size(), 2u);
    EXPECT_TRUE(mesh["primitives"][0]["targets"][1].contains("NORMAL"));
  }
  size_t weighted = 0;
  for (const auto& node : doc["nodes"])
    if (node.contains("weights")) {
      EXPECT_EQ(node["weights"], json::array({0.25, 1}));
      EXPECT_TRUE(node.contains("mesh"));
      ++weighted;
    }
  EXPECT_EQ(weighted, 2u);
  const json v = validate(dir / "out" / "level.gltf");
  SKIP_WITHOUT_VALIDATOR(v);
  EXPECT_EQ(v["numErrors"], 0) << issuesText(v);
  EXPECT_EQ(v["numWarnings"], 0) << issuesText(v);
}

TEST(LevelGltfUri, PercentEncodesAsRfc3986Requires) {
  EXPECT_EQ(fileUriReference("maps/a-b_c.d~e.png"), "maps/a-b_c.d~e.png");
  EXPECT_EQ(fileUriReference("../x y/säule #1?.png"), "../x%20y/s%C3%A4ule%20%231%3F.png");
  EXPECT_EQ(fileUriReference(fs::u8path("Unicode❤♻Texture.png")), "Unicode%E2%9D%A4%E2%99%BBTexture.png");
  EXPECT_EQ(fileUriReference("a%b:c.png"), "a%25b%3Ac.png");
}

// The Khronos sample models that have UVs as blocks (external images with spaces and Unicode names,
// .glb, embedded .gltf, TEXCOORD_1, vertex colours): the level must validate without errors.
TEST(LevelGltfKhronos, SampleModelsAsBlocksValidate) {
  const fs::path k = fs::path(AOBAKE_SHARED_DIR) / "assets" / "khronos";
  if (!fs::is_directory(k)) GTEST_SKIP() << "../shared/assets is absent";
  std::vector<LevelGltfBlock> blocks = {
      {"spaces", k / "Box With Spaces/glTF/Box With Spaces.gltf", 0},
      {"textured", k / "BoxTextured/glTF/BoxTextured.gltf", 0},
      {"duck", k / "Duck/glTF/Duck.gltf", 0},
      {"multiuv", k / "MultiUVTest/glTF/MultiUVTest.gltf", 1},
      {"twosided", k / "TwoSidedPlane/glTF/TwoSidedPlane.gltf", 0},
      {"unicode", k / fs::u8path("Unicode❤♻Test/glTF/Unicode❤♻Test.gltf"), 0},
      {"colours", k / "VertexColorTest/glTF/VertexColorTest.gltf", 0},
  };
  if (fs::exists(k / "BoxTextured/glTF-Binary/BoxTextured.glb"))
    blocks.push_back({"textured-glb", k / "BoxTextured/glTF-Binary/BoxTextured.glb", 0});
  // KHR_mesh_quantization (required) with KHR_texture_transform on the AO set.
  if (fs::exists(k / "Duck/glTF-Quantized/Duck.gltf")) blocks.push_back({"quantized", k / "Duck/glTF-Quantized/Duck.gltf", 0});
  const fs::path dir = scratchDir("level-gltf-khronos");
  writeMap(dir / "maps" / "ao.png");
  std::vector<LevelGltfInstance> instances;
  for (size_t b = 0; b < blocks.size(); ++b)
    for (int copy = 0; copy < 2; ++copy)
      instances.push_back({blocks[b].name + "-" + std::to_string(copy), int(b),
                           glm::translate(glm::dmat4(1.0), glm::dvec3(3.0 * b, 0, 3.0 * copy + 1e6)) * rotateY(30.0 * copy),
                           dir / "maps" / "ao.png"});
  LevelGltfReport rep = writeLevelGltf(dir / "out" / "level.gltf", blocks, instances);
  const json doc = json::parse(readAll(dir / "out" / "level.gltf"));
  EXPECT_EQ(doc["scenes"][0]["nodes"].size(), instances.size());
  for (const auto& img : doc["images"])
    if (img.contains("uri") && img["uri"].get<std::string>().rfind("data:", 0) != 0) {
      EXPECT_TRUE(fs::is_regular_file(dir / "out" / fs::u8path(percentDecoded(img["uri"])))) << img["uri"];
    }
  if (fs::exists(k / "Duck/glTF-Quantized/Duck.gltf")) {
    std::set<std::string> required(doc["extensionsRequired"].begin(), doc["extensionsRequired"].end());
    EXPECT_EQ(required, std::set<std::string>({"KHR_mesh_quantization"}));
    std::vector<int> meshes;
    meshesBelow(doc, doc["scenes"][0]["nodes"][2 * (blocks.size() - 1)].get<int>(), meshes);
    ASSERT_FALSE(meshes.empty());
    const json& duck = doc["materials"][doc["meshes"][meshes[0]]["primitives"][0]["material"].get<int>()];
    EXPECT_TRUE(duck["occlusionTexture"]["extensions"].contains("KHR_texture_transform")) << duck.dump();
  }
  // Draco-compressed blocks are refused (their geometry is not in plain accessors).
  if (fs::exists(k / "Duck/glTF-Draco/Duck.gltf")) {
    std::vector<LevelGltfBlock> draco = {{"draco", k / "Duck/glTF-Draco/Duck.gltf", 0}};
    try {
      writeLevelGltf(dir / "draco" / "level.gltf", draco, {{"d", 0, glm::dmat4(1.0), dir / "maps" / "ao.png"}});
      ADD_FAILURE() << "Draco accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("KHR_draco_mesh_compression"), std::string::npos) << e.what();
    }
  }
  const json v = validate(dir / "out" / "level.gltf");
  SKIP_WITHOUT_VALIDATOR(v);
  std::printf("glTF validator %s on the Khronos level: %d errors, %d warnings, %d infos, %d hints\n%s",
              v["validatorVersion"].get<std::string>().c_str(), v["numErrors"].get<int>(), v["numWarnings"].get<int>(),
              v["numInfos"].get<int>(), v["numHints"].get<int>(), issuesText(v).c_str());
  EXPECT_EQ(v["numErrors"], 0) << issuesText(v);
  // The same level as one .glb (the models' external textures embedded, with spaces and Unicode in
  // their names): as valid, and nothing left to fetch but data: URIs.
  writeLevelGltf(dir / "out" / "level.glb", blocks, instances);
  const json g = validate(dir / "out" / "level.glb");
  std::printf("the same as level.glb: %d errors, %d warnings\n%s", g["numErrors"].get<int>(), g["numWarnings"].get<int>(),
              issuesText(g).c_str());
  EXPECT_EQ(g["numErrors"], 0) << issuesText(g);
  EXPECT_LE(g["numWarnings"].get<int>(), v["numWarnings"].get<int>()) << issuesText(g);
}

}  // namespace
