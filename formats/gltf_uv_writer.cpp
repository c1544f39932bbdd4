// The copy of a block with a new TEXCOORD set: see gltf_uv_writer.h.
#include "formats/gltf_uv_writer.h"
#include "formats/glb_container.h"

#include <algorithm>
#include <cctype>
#include <functional>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "bake/runtime/errors.h"
#include "formats/gltf_reader.h"
#include "formats/file_util.h"
#include "formats/gltf_writer.h"

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace aobake {
namespace {

int componentSize(int type) { return gltfComponentSize(type); }

int typeComponents(const std::string& t) {
  if (t == "SCALAR") return 1;
  if (t == "VEC2") return 2;
  if (t == "VEC3") return 3;
  if (t == "VEC4") return 4;
  return 0;  // matrices are never vertex attributes we can copy element by element
}

std::vector<uint8_t> base64Decode(const std::string& s, bool& ok) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
  };
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  ok = true;
  for (char c : s) {
    if (c == '=') break;
    if (c == '\n' || c == '\r' || c == ' ') continue;
    int v = val(c);
    if (v < 0) { ok = false; return {}; }
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t((acc >> bits) & 0xFF));
    }
  }
  return out;
}

size_t alignUp(size_t v, size_t a) { return (v + a - 1) / a * a; }

}  // namespace

struct GltfUvWriter::Impl {
  fs::path in;
  std::string name;
  ojson j;
  std::vector<std::vector<uint8_t>> buffers;

  [[noreturn]] void fail(const std::string& what) const { throw InputError(name + ": " + what); }

  std::string where(int mesh, int prim) const {
    std::string s = "mesh " + std::to_string(mesh);
    const auto& m = j["meshes"][size_t(mesh)];
    if (m.contains("name") && m["name"].is_string()) s += " \"" + m["name"].get<std::string>() + "\"";
    return s + " primitive " + std::to_string(prim);
  }

  const ojson* primitive(int mesh, int prim) const {
    if (!j.contains("meshes") || !j["meshes"].is_array() || mesh < 0 || size_t(mesh) >= j["meshes"].size()) return nullptr;
    const auto& m = j["meshes"][size_t(mesh)];
    if (!m.contains("primitives") || !m["primitives"].is_array() || prim < 0 || size_t(prim) >= m["primitives"].size())
      return nullptr;
    return &m["primitives"][size_t(prim)];
  }

  const ojson& accessor(int index, const std::string& ctx) const {
    if (!j.contains("accessors") || index < 0 || size_t(index) >= j["accessors"].size())
      fail(ctx + ": accessor " + std::to_string(index) + " does not exist");
    return j["accessors"][size_t(index)];
  }

  // Element bytes of an accessor, dense (count * elemSize), sparse substitution applied.
  std::vector<uint8_t> rawElements(int index, size_t& elemSize, size_t& count, const std::string& ctx) const {
    const ojson& a = accessor(index, ctx);
    const int ct = a.value("componentType", 0);
    const int cs = componentSize(ct);
    const int nc = typeComponents(a.value("type", std::string()));
    if (cs == 0 || nc == 0)
      fail(ctx + ": accessor " + std::to_string(index) + " has a type that cannot be copied per vertex");
    elemSize = size_t(cs) * nc;
    count = a.value("count", size_t(0));
    std::vector<uint8_t> out(count * elemSize, 0);
    auto viewBytes = [&](int view, size_t offset, size_t stride, size_t n, size_t esize) -> const uint8_t* {
      if (!j.contains("bufferViews") || view < 0 || size_t(view) >= j["bufferViews"].size())
        fail(ctx + ": bufferView " + std::to_string(view) + " does not exist");
      const ojson& v = j["bufferViews"][size_t(view)];
      int b = v.value("buffer", -1);
      if (b < 0 || size_t(b) >= buffers.size()) fail(ctx + ": buffer " + std::to_string(b) + " does not exist");
      size_t vo = v.value("byteOffset", size_t(0)), vl = v.value("byteLength", size_t(0));
      if (vo > buffers[b].size() || vl > buffers[b].size() - vo) fail(ctx + ": bufferView " + std::to_string(view) + " runs past its buffer");
      if (n > 0 && offset + stride * (n - 1) + esize > vl) fail(ctx + ": accessor data runs past bufferView " + std::to_string(view));
      return buffers[b].data() + vo + offset;
    };
    if (a.contains("bufferView")) {
      int view = a["bufferView"].get<int>();
      size_t stride = elemSize;
      if (view >= 0 && j.contains("bufferViews") && size_t(view) < j["bufferViews"].size())
        stride = j["bufferViews"][size_t(view)].value("byteStride", size_t(0));
      if (stride == 0) stride = elemSize;
      const uint8_t* base = viewBytes(view, a.value("byteOffset", size_t(0)), stride, count, elemSize);
      for (size_t i = 0; i < count; ++i) std::memcpy(out.data() + i * elemSize, base + i * stride, elemSize);
    }
    if (a.contains("sparse")) {
      const ojson& sp = a["sparse"];
      size_t n = sp.value("count", size_t(0));
      const ojson& si = sp["indices"];
      const ojson& sv = sp["values"];
      int ict = si.value("componentType", 0), isz = componentSize(ict);
      if (isz == 0 || ict == 5126) fail(ctx + ": sparse indices have an invalid componentType");
      const uint8_t* ib = viewBytes(si.value("bufferView", -1), si.value("byteOffset", size_t(0)), isz, n, isz);
      const uint8_t* vb = viewBytes(sv.value("bufferView", -1), sv.value("byteOffset", size_t(0)), elemSize, n, elemSize);
      for (size_t k = 0; k < n; ++k) {
        uint32_t idx = 0;
        if (isz == 1) idx = ib[k];
        else if (isz == 2) { uint16_t v; std::memcpy(&v, ib + 2 * k, 2); idx = v; }
        else std::memcpy(&idx, ib + 4 * k, 4);
        if (idx >= count) fail(ctx + ": sparse index out of range");
        std::memcpy(out.data() + size_t(idx) * elemSize, vb + k * elemSize, elemSize);
      }
    }
    return out;
  }

  std::vector<uint32_t> indices(int index, const std::string& ctx) const {
    size_t es, n;
    std::vector<uint8_t> raw = rawElements(index, es, n, ctx + ": indices");
    int ct = accessor(index, ctx)["componentType"].get<int>();
    std::vector<uint32_t> out(n);
    for (size_t i = 0; i < n; ++i) {
      if (ct == 5121) out[i] = raw[i];
      else if (ct == 5123) { uint16_t v; std::memcpy(&v, raw.data() + 2 * i, 2); out[i] = v; }
      else if (ct == 5125) std::memcpy(&out[i], raw.data() + 4 * i, 4);
      else fail(ctx + ": indices are not of an unsigned integer type");
    }
    return out;
  }

  // The primitive's triangles as the reader expands them (file winding).
  std::vector<uint32_t> triangles(const ojson& p, size_t nv, const std::string& ctx) const {
    std::vector<uint32_t> idx;
    if (p.contains("indices")) idx = indices(p["indices"].get<int>(), ctx);
    else {
      idx.resize(nv);
      for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
    }
    for (uint32_t v : idx)
      if (v >= nv) fail(ctx + ": index " + std::to_string(v) + " is out of range");
    const int mode = p.value("mode", 4);
    if (mode < 4 || mode > 6) fail(ctx + ": mode " + std::to_string(mode) + " has no triangles");
    return expandTriangles(mode, std::move(idx));  // the reader's expansion: the same triangles in the same order
  }

  // Does a texture of the primitive's material read TEXCOORD_set?
  bool materialReads(const ojson& p, int set) const {
    if (!p.contains("material") || !j.contains("materials")) return false;
    int m = p["material"].get<int>();
    if (m < 0 || size_t(m) >= j["materials"].size()) return false;
    bool found = false;
    std::function<void(const ojson&, const std::string&)> walk = [&](const ojson& o, const std::string& key) {
      if (o.is_object()) {
        if (key.size() >= 7 && key.compare(key.size() - 7, 7, "Texture") == 0 && o.contains("index")) {
          int tc = o.value("texCoord", 0);
          if (o.contains("extensions") && o["extensions"].contains("KHR_texture_transform")) {
            const ojson& t = o["extensions"]["KHR_texture_transform"];
            if (t.contains("texCoord")) tc = t["texCoord"].get<int>();
          }
          if (tc == set) found = true;
        }
        for (auto it = o.begin(); it != o.end(); ++it) walk(it.value(), it.key());
      } else if (o.is_array()) {
        for (const auto& e : o) walk(e, key);
      }
    };
    walk(j["materials"][size_t(m)], "");
    return found;
  }
};

GltfUvWriter::GltfUvWriter(const fs::path& in, bool allowExternal) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.in = in;
  I.name = pathString(in);
  std::vector<uint8_t> bytes;
  try {
    bytes = readFileBytes(in);
  } catch (const std::exception& e) {
    throw InputError(I.name + ": cannot read: " + e.what());
  }
  {
    std::vector<uint8_t> bin;
    const bool glb = isGlb(bytes.data(), bytes.size());
    std::string text;
    if (glb) {
      const GlbChunks c = splitGlb(bytes.data(), bytes.size(), I.name);
      text.assign(c.json);
      if (c.bin) bin.assign(c.bin, c.bin + c.binSize);
    } else {
      text.assign(bytes.begin(), bytes.end());
    }
    try {
      I.j = ojson::parse(text);
    } catch (const std::exception& e) {
      I.fail(std::string("invalid JSON: ") + e.what());
    }
    if (!I.j.is_object()) I.fail("invalid glTF: the JSON is not an object");
    const fs::path dir = in.parent_path().empty() ? fs::path(".") : in.parent_path();
    if (I.j.contains("buffers")) {
      for (size_t b = 0; b < I.j["buffers"].size(); ++b) {
        const ojson& buf = I.j["buffers"][b];
        size_t len = buf.value("byteLength", size_t(0));
        std::vector<uint8_t> data;
        if (!buf.contains("uri")) {
          if (!glb || b != 0) I.fail("buffer " + std::to_string(b) + " has no uri");
          data = bin;
        } else {
          std::string uri = buf["uri"].get<std::string>();
          if (uri.rfind("data:", 0) == 0) {
            auto comma = uri.find(',');
            bool ok = comma != std::string::npos && uri.substr(0, comma).find(";base64") != std::string::npos;
            if (ok) data = base64Decode(uri.substr(comma + 1), ok);
            if (!ok) I.fail("buffer " + std::to_string(b) + ": the data URI is not base64");
          } else {
            fs::path p = dir / fs::u8path(percentDecode(uri));
            if (!allowExternal && !isInsideFolder(dir, p))
              I.fail("buffer " + std::to_string(b) + ": " + uri + " is outside the asset's folder (use --allow-external)");
            try {
              data = readFileBytes(p);
            } catch (const std::exception& e) {
              I.fail("buffer " + std::to_string(b) + ": cannot read " + uri + ": " + e.what());
            }
          }
        }
        if (data.size() < len) I.fail("buffer " + std::to_string(b) + " is shorter than its byteLength");
        data.resize(len);
        I.buffers.push_back(std::move(data));
      }
    }
  }
}

GltfUvWriter::~GltfUvWriter() = default;

long GltfUvWriter::vertexCount(int mesh, int prim) const {
  const ojson* p = impl_->primitive(mesh, prim);
  if (!p || !p->contains("attributes") || !(*p)["attributes"].contains("POSITION")) return -1;
  int a = (*p)["attributes"]["POSITION"].get<int>();
  if (!impl_->j.contains("accessors") || a < 0 || size_t(a) >= impl_->j["accessors"].size()) return -1;
  return long(impl_->j["accessors"][size_t(a)].value("count", size_t(0)));
}

int GltfUvWriter::firstFreeUvSet(const std::vector<std::pair<int, int>>& prims) const {
  for (int n = 0;; ++n) {
    bool used = false;
    for (auto [m, p] : prims) {
      const ojson* pr = impl_->primitive(m, p);
      if (pr && pr->contains("attributes") && (*pr)["attributes"].contains("TEXCOORD_" + std::to_string(n))) used = true;
    }
    if (!used) return n;
  }
}

GltfUvWriteStats GltfUvWriter::write(const fs::path& outGlb, const std::vector<PrimitiveUvs>& uvs, int uvSet) const {
  const Impl& I = *impl_;
  GltfUvWriteStats stats;
  std::vector<std::pair<int, int>> prims;
  for (const auto& u : uvs) prims.emplace_back(u.mesh, u.primitive);
  const int firstFree = firstFreeUvSet(prims);
  if (uvSet < 0) uvSet = firstFree;
  if (uvSet > firstFree)
    I.fail("TEXCOORD_" + std::to_string(uvSet) + " cannot be written: glTF requires consecutive TEXCOORD sets and the "
           "first free one is TEXCOORD_" + std::to_string(firstFree));
  stats.uvSet = uvSet;
  const std::string key = "TEXCOORD_" + std::to_string(uvSet);

  ojson j = I.j;
  // One BIN buffer: the input's buffers concatenated (each on a 16-byte boundary).
  std::vector<uint8_t> bin;
  std::vector<size_t> base;
  for (const auto& b : I.buffers) {
    bin.resize(alignUp(bin.size(), 16), 0);
    base.push_back(bin.size());
    bin.insert(bin.end(), b.begin(), b.end());
  }
  if (j.contains("bufferViews"))
    for (auto& v : j["bufferViews"]) {
      int b = v.value("buffer", 0);
      if (b < 0 || size_t(b) >= base.size()) continue;
      if (b != 0 || base[b] != 0) {
        v["buffer"] = 0;
        v["byteOffset"] = v.value("byteOffset", size_t(0)) + base[b];
      }
    }
  if (!j.contains("accessors")) j["accessors"] = ojson::array();
  if (!j.contains("bufferViews")) j["bufferViews"] = ojson::array();

  auto addView = [&](const void* data, size_t bytes, size_t stride, int target) {
    bin.resize(alignUp(bin.size(), 4), 0);
    ojson v = ojson::object();
    v["buffer"] = 0;
    v["byteOffset"] = bin.size();
    v["byteLength"] = bytes;
    if (stride) v["byteStride"] = stride;
    v["target"] = target;
    bin.insert(bin.end(), (const uint8_t*)data, (const uint8_t*)data + bytes);
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size()) - 1;
  };
  auto addUvAccessor = [&](const std::vector<glm::vec2>& uv) {
    int view = addView(uv.data(), uv.size() * sizeof(glm::vec2), 0, 34962);
    ojson a = ojson::object();
    a["bufferView"] = view;
    a["componentType"] = 5126;
    a["count"] = uv.size();
    a["type"] = "VEC2";
    j["accessors"].push_back(a);
    return int(j["accessors"].size()) - 1;
  };
  // A copy of accessor `index` holding element origin[i] for every new vertex i.
  auto copyAccessor = [&](int index, const std::vector<uint32_t>& origin, size_t nv, const std::string& ctx) {
    size_t es, count;
    std::vector<uint8_t> raw = I.rawElements(index, es, count, ctx);
    if (count != nv)
      I.fail(ctx + ": accessor " + std::to_string(index) + " has " + std::to_string(count) + " elements, POSITION has " +
             std::to_string(nv));
    const size_t stride = alignUp(es, 4);
    std::vector<uint8_t> data(origin.size() * stride, 0);
    for (size_t i = 0; i < origin.size(); ++i) std::memcpy(data.data() + i * stride, raw.data() + size_t(origin[i]) * es, es);
    int view = addView(data.data(), data.size(), stride != es ? stride : 0, 34962);
    ojson a = I.j["accessors"][size_t(index)];
    a.erase("bufferView");
    a.erase("byteOffset");
    a.erase("sparse");
    ojson b = ojson::object();
    b["bufferView"] = view;
    for (auto it = a.begin(); it != a.end(); ++it) b[it.key()] = it.value();
    b["count"] = origin.size();
    j["accessors"].push_back(b);
    return int(j["accessors"].size()) - 1;
  };

  for (const auto& pu : uvs) {
    const ojson* src = I.primitive(pu.mesh, pu.primitive);
    const std::string ctx = I.where(pu.mesh, pu.primitive);
    if (!src) I.fail(ctx + " does not exist");
    long nvl = vertexCount(pu.mesh, pu.primitive);
    if (nvl < 0) I.fail(ctx + ": POSITION missing");
    const size_t nv = size_t(nvl);
    const ojson& attrs = (*src)["attributes"];
    if (attrs.contains(key)) {
      if (I.materialReads(*src, uvSet))
        I.fail(ctx + ": " + key + " is read by a texture of its material; write the new UVs to another set (--uv-out)");
      stats.warnings.push_back(I.name + ": " + ctx + ": " + key + " replaced by the new UVs");
    }
    for (int k = 0; k < uvSet; ++k)
      if (!attrs.contains("TEXCOORD_" + std::to_string(k))) {
        stats.warnings.push_back(I.name + ": " + ctx + ": has no TEXCOORD_" + std::to_string(k) + ", so its sets are not "
                                 "consecutive (the other primitives need " + key + ")");
        break;
      }

    // One UV per vertex, or a split? Decided from the reader's triangles alone.
    auto bits = [](glm::vec2 u) {
      uint64_t x, y;
      uint32_t a, b;
      std::memcpy(&a, &u.x, 4), std::memcpy(&b, &u.y, 4);
      x = a, y = b;
      return (x << 32) | y;
    };
    std::vector<glm::vec2> vertexUv(nv, glm::vec2(0));
    std::vector<uint8_t> has(nv, 0);
    bool split = false;
    for (const auto& t : pu.triangles)
      for (int q = 0; q < 3; ++q) {
        const uint32_t v = t.v[q];
        if (v >= nv)
          throw Error(ExitCode::Failure, I.name + ": " + ctx + ": unwrapped triangle " + std::to_string(t.index) +
                                             " names vertex " + std::to_string(v) + " of " + std::to_string(nv));
        if (!has[v]) has[v] = 1, vertexUv[v] = t.uv[q];
        else if (bits(vertexUv[v]) != bits(t.uv[q])) split = true;
      }
    ojson& dst = j["meshes"][size_t(pu.mesh)]["primitives"][size_t(pu.primitive)];
    ++stats.primitives;
    if (!split) {
      dst["attributes"][key] = addUvAccessor(vertexUv);
      continue;
    }

    // Split: the index buffer is rewritten (strips and fans as TRIANGLES), so the file's triangles are
    // needed; each given triangle is placed by the index the reader recorded, and must be that triangle.
    std::vector<uint32_t> tris = I.triangles(*src, nv, ctx);
    const size_t nt = tris.size() / 3;
    std::vector<glm::vec2> cornerUv(tris.size(), glm::vec2(0));
    std::vector<uint8_t> cornerSet(tris.size(), 0);
    for (const auto& t : pu.triangles) {
      const size_t f = t.index;
      const bool inRange = f < nt && !cornerSet[3 * f];
      const uint32_t a = inRange ? tris[3 * f] : 0, b = inRange ? tris[3 * f + 1] : 0, c = inRange ? tris[3 * f + 2] : 0;
      const bool same = t.v[0] == a && t.v[1] == b && t.v[2] == c, swapped = t.v[0] == a && t.v[1] == c && t.v[2] == b;
      if (!inRange || (!same && !swapped))
        throw Error(ExitCode::Failure, I.name + ": " + ctx + ": unwrapped triangle " + std::to_string(t.index) +
                                           " is not the file's (it has " + std::to_string(nt) + " triangles)");
      for (int q = 0; q < 3; ++q) {
        const uint32_t v = tris[3 * f + q];
        cornerUv[3 * f + q] = t.uv[t.v[0] == v ? 0 : t.v[1] == v ? 1 : 2];
        cornerSet[3 * f + q] = 1;
      }
    }
    // Vertices 0..nv-1 keep their index and the UV of their first corner in file order; copies are appended.
    std::fill(has.begin(), has.end(), 0);
    for (size_t c = 0; c < tris.size(); ++c)
      if (cornerSet[c] && !has[tris[c]]) has[tris[c]] = 1, vertexUv[tris[c]] = cornerUv[c];
    ++stats.splitPrimitives;
    std::vector<uint32_t> origin(nv);
    for (size_t v = 0; v < nv; ++v) origin[v] = uint32_t(v);
    std::vector<glm::vec2> newUv = vertexUv;
    std::map<std::pair<uint32_t, uint64_t>, uint32_t> copies;
    std::vector<uint32_t> newIdx(tris.size());
    for (size_t c = 0; c < tris.size(); ++c) {
      uint32_t v = tris[c];
      if (!cornerSet[c] || bits(vertexUv[v]) == bits(cornerUv[c])) {
        newIdx[c] = v;
        continue;
      }
      auto [it, fresh] = copies.try_emplace({v, bits(cornerUv[c])}, uint32_t(origin.size()));
      if (fresh) origin.push_back(v), newUv.push_back(cornerUv[c]);
      newIdx[c] = it->second;
    }
    stats.addedVertices += origin.size() - nv;
    ojson newAttrs = ojson::object();
    for (auto it = attrs.begin(); it != attrs.end(); ++it) {
      if (it.key() == key) continue;
      newAttrs[it.key()] = copyAccessor(it.value().get<int>(), origin, nv, ctx + ": " + it.key());
    }
    newAttrs[key] = addUvAccessor(newUv);
    dst["attributes"] = newAttrs;
    if (src->contains("targets")) {
      for (size_t t = 0; t < (*src)["targets"].size(); ++t) {
        const ojson& tg = (*src)["targets"][t];
        ojson nt2 = ojson::object();
        for (auto it = tg.begin(); it != tg.end(); ++it)
          nt2[it.key()] = copyAccessor(it.value().get<int>(), origin, nv, ctx + ": target " + std::to_string(t) + " " + it.key());
        dst["targets"][t] = nt2;
      }
    }
    // New indices (the file's winding), TRIANGLES.
    const bool wide = origin.size() > 65535;
    int view;
    if (wide) {
      view = addView(newIdx.data(), newIdx.size() * 4, 0, 34963);
    } else {
      std::vector<uint16_t> s(newIdx.begin(), newIdx.end());
      view = addView(s.data(), s.size() * 2, 0, 34963);
    }
    ojson ia = ojson::object();
    ia["bufferView"] = view;
    ia["componentType"] = wide ? 5125 : 5123;
    ia["count"] = newIdx.size();
    ia["type"] = "SCALAR";
    j["accessors"].push_back(ia);
    dst["indices"] = int(j["accessors"].size()) - 1;
    if (dst.contains("mode")) dst["mode"] = 4;
  }

  // Buffers: the single BIN buffer (keeping buffer 0's other members).
  bin.resize(alignUp(bin.size(), 4), 0);
  ojson buf0 = ojson::object();
  if (j.contains("buffers") && !j["buffers"].empty()) {
    buf0 = j["buffers"][0];
    buf0.erase("uri");
  }
  buf0["byteLength"] = bin.size();
  j["buffers"] = ojson::array({buf0});

  // Relative image URIs, seen from the output's folder.
  if (j.contains("images")) {
    std::error_code ec;
    const fs::path inDir = fs::weakly_canonical(I.in.parent_path().empty() ? fs::path(".") : I.in.parent_path(), ec);
    const fs::path outDir = fs::weakly_canonical(outGlb.parent_path().empty() ? fs::path(".") : outGlb.parent_path(), ec);
    if (inDir != outDir)
      for (auto& img : j["images"]) {
        if (!img.contains("uri") || !img["uri"].is_string()) continue;
        std::string uri = img["uri"].get<std::string>();
        if (uri.rfind("data:", 0) == 0 || uri.find("://") != std::string::npos || uri.empty() || uri[0] == '/') continue;
        fs::path abs = (inDir / fs::u8path(percentDecode(uri))).lexically_normal();
        fs::path rel = abs.lexically_relative(outDir);
        img["uri"] = fileUriReference(rel.empty() ? abs : rel);
      }
  }

  std::string text = j.dump(-1, ' ', false, ojson::error_handler_t::replace);
  std::vector<uint8_t> glb = makeGlb(text, bin);
  writeBytesAtomically(outGlb, glb.data(), glb.size());
  return stats;
}

}  // namespace aobake
