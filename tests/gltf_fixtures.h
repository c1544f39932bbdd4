// Hand-made glTF files for loader tests: a unit quad as .gltf with its buffer in a data URI or a .bin
// file, and broken variants of it, each with the text its error message must contain.
#pragma once

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/gltf_writer.h"
#include "mesh_builders.h"

namespace aobake::test {

inline std::string base64(const std::vector<uint8_t>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t v = (in[i] << 16) | (in[i + 1] << 8) | in[i + 2];
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    uint32_t v = in[i] << 16;
    out += t[v >> 18], out += t[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    uint32_t v = (in[i] << 16) | (in[i + 1] << 8);
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += '=';
  }
  return out;
}

// The quad's binary data: 4 positions, 4 normals, 4 UVs (float), 6 uint16 indices.
struct QuadData {
  std::vector<float> pos = {0, 0, 0, 1, 0, 0, 1, 0, -1, 0, 0, -1};
  std::vector<float> nrm = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
  std::vector<float> uv = {0.1f, 0.1f, 0.9f, 0.1f, 0.9f, 0.9f, 0.1f, 0.9f};
  std::vector<uint16_t> idx = {0, 1, 2, 0, 2, 3};
  std::vector<uint8_t> bytes() const {
    std::vector<uint8_t> b;
    auto add = [&](const void* p, size_t n) { b.insert(b.end(), (const uint8_t*)p, (const uint8_t*)p + n); };
    add(pos.data(), 48), add(nrm.data(), 48), add(uv.data(), 32), add(idx.data(), 12);
    return b;
  }
};

// The quad's glTF JSON, with buffer 0 at `uri` (a data URI when empty).
inline nlohmann::json quadGltf(const QuadData& q, const std::string& uri = "") {
  using nlohmann::json;
  std::vector<uint8_t> b = q.bytes();
  json j;
  j["asset"] = {{"version", "2.0"}};
  j["scene"] = 0;
  j["scenes"] = {{{"nodes", {0}}}};
  j["nodes"] = {{{"mesh", 0}}};
  json prim = {{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}}, {"indices", 3}};
  json mesh = {{"name", "Quad"}, {"primitives", json::array({prim})}};
  j["meshes"] = json::array({mesh});
  j["accessors"] = {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
                     {"min", {0, 0, -1}}, {"max", {1, 0, 0}}},
                    {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
                    {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
                    {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}};
  j["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 32}},
                      {{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 12}}};
  j["buffers"] = {{{"byteLength", b.size()},
                   {"uri", uri.empty() ? "data:application/octet-stream;base64," + base64(b) : uri}}};
  return j;
}

inline void writeJson(const std::filesystem::path& p, const nlohmann::json& j) { writeText(p, j.dump(1)); }

inline void writeGltfWithExternalBuffer(const std::filesystem::path& gltf, const std::string& uri,
                                        const std::filesystem::path& bin) {
  QuadData q;
  std::vector<uint8_t> b = q.bytes();
  std::ofstream(bin, std::ios::binary).write((const char*)b.data(), std::streamsize(b.size()));
  writeJson(gltf, quadGltf(q, uri));
}

struct BrokenCase {
  std::string name;
  std::filesystem::path path;
  std::string expect;  // a substring of the error message (besides the file name)
};

// Writes the broken variants into `dir`.
inline std::vector<BrokenCase> brokenGltfCases(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  using nlohmann::json;
  std::vector<BrokenCase> out;
  auto add = [&](const std::string& name, const std::string& file, const json& j, const std::string& expect) {
    writeJson(dir / file, j);
    out.push_back({name, dir / file, expect});
  };
  QuadData q;
  {  // truncated .glb
    BlockMesh m;
    addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0});
    writeGlb(dir / "full.glb", m);
    std::ifstream f(dir / "full.glb", std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(f)), {});
    std::ofstream(dir / "truncated.glb", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
    out.push_back({"truncated glb", dir / "truncated.glb", "truncated.glb: "});
    fs::remove(dir / "full.glb");
  }
  writeText(dir / "invalid-json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");
  out.push_back({"invalid JSON", dir / "invalid-json.gltf", "JSON"});
  {
    QuadData b = q;
    b.idx[4] = 7;
    add("index out of range", "index-range.gltf", quadGltf(b), "mesh 0 \"Quad\" primitive 0: index 7 at position 4 is out of range (4 vertices)");
  }
  add("missing .bin", "missing-bin.gltf", quadGltf(q, "missing.bin"), "missing.bin");
  {
    QuadData b = q;
    b.pos[7] = std::nanf("");
    add("NaN position", "nan.gltf", quadGltf(b), "mesh 0 \"Quad\" primitive 0: POSITION of vertex 2 is not finite");
  }
  {
    QuadData b = q;
    b.pos[0] = INFINITY;
    add("Inf position", "inf.gltf", quadGltf(b), "POSITION of vertex 0 is not finite");
  }
  {
    json j = quadGltf(q);
    j["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_0");
    add("missing UVs", "no-uv.gltf", j, "mesh 0 \"Quad\" primitive 0: TEXCOORD_0 missing");
  }
  {
    json j = quadGltf(q);
    j["accessors"][0]["count"] = 40;
    add("accessor past its view", "accessor-overrun.gltf", j, "runs past the end of bufferView 0");
  }
  {
    json j = quadGltf(q);
    j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9;
    add("missing accessor", "no-accessor.gltf", j, "accessor 9 does not exist");
  }
  {
    json j = quadGltf(q);
    j["accessors"][1]["type"] = "VEC2";
    add("wrong attribute type", "normal-vec2.gltf", j, "NORMAL (accessor 1): has 2 components per element, expected 3");
  }
  {
    json j = quadGltf(q);
    j["accessors"][3]["componentType"] = 5126;
    add("float indices", "float-indices.gltf", j, "expected an unsigned integer type");
  }
  {
    json j = quadGltf(q);
    j["nodes"] = {{{"mesh", 0}, {"children", {0}}}};
    add("node cycle", "cycle.gltf", j, "node 0");
  }
  {
    json j = quadGltf(q);
    j["extensionsUsed"] = {"EXT_meshopt_compression"};
    j["extensionsRequired"] = {"EXT_meshopt_compression"};
    add("meshopt required", "meshopt.gltf", j, "requires EXT_meshopt_compression");
  }
  {
    json j = quadGltf(q);
    j["extensionsUsed"] = {"EXT_made_up_geometry"};
    j["extensionsRequired"] = {"EXT_made_up_geometry"};
    add("unknown required extension", "required-unknown.gltf", j,
        "requires extension EXT_made_up_geometry, which aobake does not know (glTF loaders must refuse such a file); "
        "if it does not change the geometry, bake anyway with --ignore-extension EXT_made_up_geometry");
  }
  {
    json j = quadGltf(q);
    j["meshes"][0]["primitives"][0]["mode"] = 1;
    add("only lines", "lines.gltf", j, "no triangles");
  }
  {
    json j = quadGltf(q);
    j["asset"]["version"] = "1.0";
    add("glTF 1.0", "version1.gltf", j, "2.x");
  }
  {
    json j = quadGltf(q);
    j["nodes"][0]["mesh"] = 4;
    add("missing mesh", "no-mesh.gltf", j, "mesh 4");
  }
  writeText(dir / "empty.gltf", "");
  out.push_back({"empty file", dir / "empty.gltf", "empty"});
  return out;
}

}  // namespace aobake::test
