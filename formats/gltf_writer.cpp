#include "formats/gltf_writer.h"

#include <cstring>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "bake/runtime/errors.h"
#include "formats/file_util.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {

std::vector<uint8_t> makeGlb(const std::string& jsonText, const std::vector<uint8_t>& bin) {
  std::string j = jsonText;
  while (j.size() % 4) j += ' ';
  const size_t binPadded = (bin.size() + 3) / 4 * 4;
  // GLB lengths are 32-bit (glTF 2.0 section 4.4): header, chunk headers and padded chunks must fit.
  const uint64_t total = 12 + 8 + uint64_t(j.size()) + (bin.empty() ? 0 : 8 + uint64_t(binPadded));
  if (total > 0xFFFFFFFFu) throw OutputError("a GLB of " + std::to_string(total >> 20) + " MiB exceeds the format's 4 GiB");
  std::vector<uint8_t> out;
  out.reserve(size_t(total));
  auto u32 = [&](uint32_t v) {
    uint8_t x[4];
    std::memcpy(x, &v, 4);
    out.insert(out.end(), x, x + 4);
  };
  u32(0x46546C67u), u32(2), u32(uint32_t(total));
  u32(uint32_t(j.size())), u32(0x4E4F534Au);
  out.insert(out.end(), j.begin(), j.end());
  if (!bin.empty()) {
    u32(uint32_t(binPadded)), u32(0x004E4942u);
    out.insert(out.end(), bin.begin(), bin.end());
    out.resize(out.size() + binPadded - bin.size(), 0);
  }
  return out;
}

void writeGlb(const fs::path& target, const BlockMesh& m, const GlbWriteOptions& opt) {
  std::vector<uint8_t> bin;
  json views = json::array(), accessors = json::array(), prims = json::array(), materials = json::array();
  auto addView = [&](const void* data, size_t bytes, int target) {
    while (bin.size() % 4) bin.push_back(0);
    size_t off = bin.size();
    bin.insert(bin.end(), (const uint8_t*)data, (const uint8_t*)data + bytes);
    views.push_back({{"buffer", 0}, {"byteOffset", off}, {"byteLength", bytes}, {"target", target}});
    return int(views.size()) - 1;
  };
  // Group triangles by source; each source becomes a primitive with its own vertices.
  std::map<uint32_t, std::vector<uint32_t>> bySource;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) bySource[m.triSource.empty() ? 0 : m.triSource[t]].push_back(t);
  for (const auto& [src, tris] : bySource) {
    std::map<uint32_t, uint32_t> remap;
    std::vector<float> pos, nrm, uv;
    std::vector<uint32_t> idx;
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (uint32_t t : tris)
      for (int k = 0; k < 3; ++k) {
        uint32_t v = m.triangles[t][k];
        auto [it, fresh] = remap.try_emplace(v, uint32_t(remap.size()));
        if (fresh) {
          glm::vec3 p = m.positions[v];
          lo = glm::min(lo, p), hi = glm::max(hi, p);
          pos.insert(pos.end(), {p.x, p.y, p.z});
          glm::vec3 n = m.normals.empty() ? glm::vec3(0, 1, 0) : m.normals[v];
          nrm.insert(nrm.end(), {n.x, n.y, n.z});
          if (m.hasUv()) uv.insert(uv.end(), {m.uvs[v].x, m.uvs[v].y});
        }
        idx.push_back(it->second);
      }
    const size_t nv = remap.size();
    json attrs;
    accessors.push_back({{"bufferView", addView(pos.data(), pos.size() * 4, 34962)}, {"componentType", 5126},
                         {"count", nv}, {"type", "VEC3"}, {"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}});
    attrs["POSITION"] = accessors.size() - 1;
    accessors.push_back({{"bufferView", addView(nrm.data(), nrm.size() * 4, 34962)}, {"componentType", 5126},
                         {"count", nv}, {"type", "VEC3"}});
    attrs["NORMAL"] = accessors.size() - 1;
    if (m.hasUv()) {
      accessors.push_back({{"bufferView", addView(uv.data(), uv.size() * 4, 34962)}, {"componentType", 5126},
                           {"count", nv}, {"type", "VEC2"}});
      attrs["TEXCOORD_" + std::to_string(opt.uvSet)] = accessors.size() - 1;
    }
    accessors.push_back({{"bufferView", addView(idx.data(), idx.size() * 4, 34963)}, {"componentType", 5125},
                         {"count", idx.size()}, {"type", "SCALAR"}});
    bool ds = src < m.sources.size() && m.sources[src].doubleSided;
    materials.push_back({{"name", "material" + std::to_string(materials.size())},
                         {"doubleSided", ds},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}});
    prims.push_back({{"attributes", attrs}, {"indices", accessors.size() - 1}, {"material", materials.size() - 1}, {"mode", 4}});
  }
  json j;
  j["asset"] = {{"version", "2.0"}, {"generator", opt.generator}};
  j["scene"] = 0;
  j["scenes"] = {{{"nodes", {0}}}};
  j["nodes"] = {{{"mesh", 0}, {"name", "block"}}};
  j["meshes"] = {{{"name", "block"}, {"primitives", prims}}};
  j["materials"] = materials;
  j["accessors"] = accessors;
  j["bufferViews"] = views;
  while (bin.size() % 4) bin.push_back(0);
  j["buffers"] = {{{"byteLength", bin.size()}}};
  std::vector<uint8_t> glb = makeGlb(j.dump(), bin);
  writeBytesAtomically(target, glb.data(), glb.size());
}

}  // namespace aobake
