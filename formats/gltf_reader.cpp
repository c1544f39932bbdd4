// glTF reader: see gltf_reader.h. Accessors are decoded here (not by tinygltf), with every offset and
// index checked, because the bake must never read out of bounds on a broken file.
#include "formats/gltf_reader.h"
#include "formats/glb_container.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "bake/runtime/errors.h"
#include "formats/file_util.h"
#include "formats/tinygltf.h"

namespace fs = std::filesystem;

namespace aobake {
namespace {

struct OmTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Normal);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<OmTraits>;

// Extensions that change how geometry must be decoded and that aobake does not decode.
const std::set<std::string> kCompression = {"KHR_draco_mesh_compression", "EXT_meshopt_compression"};
// Required extensions that aobake decodes or that do not affect geometry (besides KHR_materials_*).
const std::set<std::string> kUnderstood = {
    "KHR_mesh_quantization", "KHR_texture_transform", "EXT_mesh_gpu_instancing",
    "KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif", "KHR_lights_punctual",
    "KHR_materials_pbrSpecularGlossiness"};

}  // namespace

bool knownNonGeometryExtension(const std::string& name) {
  return kUnderstood.count(name) > 0 || name.rfind("KHR_materials_", 0) == 0;
}

namespace {

// Node visits per load. A valid file visits each node once; a file whose nodes share children (invalid
// glTF, but loaded as written) could otherwise make the walk exponential in its depth.
constexpr size_t kMaxNodeVisits = size_t(1) << 20;
// JSON nesting tinygltf may see: it converts extras and extensions recursively, so a file of a million
// nested brackets would overflow the stack. Real glTF nests a dozen levels.
constexpr int kMaxJsonDepth = 64;

class Reader {
 public:
  Reader(const std::vector<uint8_t>& bytes, const std::string& name, const fs::path& baseDir,
         const GltfLoadOptions& opt, GltfLoadResult& out, FilesHasher& hasher)
      : bytes_(bytes), name_(name), baseDir_(baseDir), opt_(opt), out_(out), hasher_(hasher) {}

  void run();

 private:
  // Message prefix naming file, mesh and primitive.
  std::string where(int mesh, int prim) const {
    std::ostringstream s;
    s << name_ << ": mesh " << mesh;
    if (mesh >= 0 && mesh < int(model_.meshes.size()) && !model_.meshes[mesh].name.empty())
      s << " \"" << model_.meshes[mesh].name << "\"";
    if (prim >= 0) s << " primitive " << prim;
    return s.str();
  }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(msg); }

  // Reads accessor `index` as `comps` doubles per element (normalized integers mapped per the spec).
  std::vector<double> readAccessor(int index, int wantComps, const std::string& ctx) const {
    return readAccessorAs<double>(index, wantComps, ctx);
  }
  // The same into T; for indices (T = uint32_t, unnormalized unsigned integers, which convert exactly).
  template <class T>
  std::vector<T> readAccessorAs(int index, int wantComps, const std::string& ctx) const;
  std::vector<uint32_t> readIndices(int index, size_t vertexCount, const std::string& ctx) const;
  void visitNode(int node, const glm::dmat4& parent, int depth);
  void addMeshInstance(int node, int mesh, const glm::dmat4& world);
  void addPrimitive(int node, int mesh, int prim, const glm::dmat4& world);
  void applyMorphTargets(int node, int mesh, int prim, std::vector<double>& pos, std::vector<double>& nrm) const;
  bool isSkinned(int node, const tinygltf::Primitive& p) const;
  double skinVertices(int node, int mesh, int prim, const glm::dmat4& world, std::vector<double>& pos,
                      std::vector<double>& nrm);
  glm::dmat4 globalTransform(int node) const;
  glm::dmat3 uvTransform(const tinygltf::Primitive& p, int mesh, int prim) const;
  void checkRequiredExtensions(std::string_view json) const;

  const std::vector<uint8_t>& bytes_;
  std::string name_;
  fs::path baseDir_;
  GltfLoadOptions opt_;
  GltfLoadResult& out_;
  FilesHasher& hasher_;
  tinygltf::Model model_;
  bool missingUv_ = false;
  size_t nodeVisits_ = 0;
  size_t trianglesSeen_ = 0;  // including degenerate ones: what the triangle limit counts
  std::vector<int> parent_;   // each node's parent (-1 for roots): joints' global transforms
  std::vector<std::vector<glm::dmat4>> jointMatrices_;  // per skin, computed on first use
};

int componentSize(int type) { return gltfComponentSize(type); }

int typeComponents(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT4: return 16;  // inverse bind matrices; a MAT4's columns never need padding
    default: return 0;
  }
}

// One component at p, converted to double; normalized integers per glTF 2.0 section 3.11.
double readComponent(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v; std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v; std::memcpy(&v, p, 1);
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v; std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v; std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v; std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v; std::memcpy(&v, p, 4);
      return v;
    }
  }
  return 0.0;
}

template <class T>
std::vector<T> Reader::readAccessorAs(int index, int wantComps, const std::string& ctx) const {
  if (index < 0 || index >= int(model_.accessors.size()))
    fail(ctx + ": accessor " + std::to_string(index) + " does not exist");
  const auto& acc = model_.accessors[index];
  const std::string actx = ctx + " (accessor " + std::to_string(index) + ")";
  const int csize = componentSize(acc.componentType);
  const int comps = typeComponents(acc.type);
  if (csize == 0) fail(actx + ": unknown componentType " + std::to_string(acc.componentType));
  if (comps != wantComps)
    fail(actx + ": has " + std::to_string(comps) + " components per element, expected " +
         std::to_string(wantComps));
  const size_t elemSize = size_t(csize) * comps;
  if (acc.count > (size_t(1) << 31)) fail(actx + ": count " + std::to_string(acc.count) + " is too large");
  // Elements backed by a bufferView are checked against its bytes below, before the output is allocated;
  // an accessor without one (zeros, perhaps made sparse) has nothing to check its count against.
  if (acc.bufferView < 0 && acc.count > opt_.maxVertices)
    fail(actx + ": count " + std::to_string(acc.count) + " without a bufferView exceeds the limit of " +
         std::to_string(opt_.maxVertices) + " elements");

  // Checks that `count` elements of `stride` bytes from byte `offset` of buffer view `viewIndex` exist.
  auto viewData = [&](int viewIndex, size_t offset, size_t stride, size_t esize, size_t count,
                      const std::string& what) -> const unsigned char* {
    if (viewIndex < 0 || viewIndex >= int(model_.bufferViews.size()))
      fail(actx + ": " + what + "bufferView " + std::to_string(viewIndex) + " does not exist");
    const auto& view = model_.bufferViews[viewIndex];
    if (view.buffer < 0 || view.buffer >= int(model_.buffers.size()))
      fail(actx + ": bufferView " + std::to_string(viewIndex) + " names buffer " +
           std::to_string(view.buffer) + ", which does not exist");
    const auto& buf = model_.buffers[view.buffer].data;
    if (view.byteOffset > buf.size() || view.byteLength > buf.size() - view.byteOffset)
      fail(actx + ": bufferView " + std::to_string(viewIndex) + " (bytes " +
           std::to_string(view.byteOffset) + ".." + std::to_string(view.byteOffset + view.byteLength) +
           ") runs past the end of buffer " + std::to_string(view.buffer) + " (" +
           std::to_string(buf.size()) + " bytes)");
    if (count > 0) {
      size_t need = offset + stride * (count - 1) + esize;
      if (offset > view.byteLength || stride > view.byteLength || need > view.byteLength)
        fail(actx + ": " + what + "data (" + std::to_string(count) + " elements) runs past the end of bufferView " +
             std::to_string(viewIndex) + " (" + std::to_string(view.byteLength) + " bytes)");
    }
    return buf.data() + view.byteOffset + offset;
  };

  const unsigned char* base = nullptr;
  size_t stride = 0;
  if (acc.bufferView >= 0) {
    if (acc.bufferView >= int(model_.bufferViews.size()))
      fail(actx + ": bufferView " + std::to_string(acc.bufferView) + " does not exist");
    const auto& view = model_.bufferViews[acc.bufferView];
    stride = view.byteStride ? view.byteStride : elemSize;
    if (stride < elemSize) fail(actx + ": byteStride " + std::to_string(stride) + " is smaller than an element");
    base = viewData(acc.bufferView, acc.byteOffset, stride, elemSize, acc.count, "");
  }
  const unsigned char *ib = nullptr, *vb = nullptr;
  int isize = 0;
  const auto& sp = acc.sparse;
  if (sp.isSparse) {
    if (sp.count < 0 || size_t(sp.count) > acc.count)
      fail(actx + ": sparse count " + std::to_string(sp.count) + " exceeds the accessor's count");
    isize = componentSize(sp.indices.componentType);
    if (isize == 0 || sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
        sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE || sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT)
      fail(actx + ": sparse indices have an invalid componentType");
    if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) fail(actx + ": negative sparse byteOffset");
    ib = viewData(sp.indices.bufferView, size_t(sp.indices.byteOffset), isize, isize, size_t(sp.count),
                  "sparse indices ");
    vb = viewData(sp.values.bufferView, size_t(sp.values.byteOffset), elemSize, elemSize, size_t(sp.count),
                  "sparse values ");
  }

  std::vector<T> out(acc.count * comps, T(0));
  if (base)
    for (size_t i = 0; i < acc.count; ++i)
      for (int c = 0; c < comps; ++c)
        out[i * comps + c] = T(readComponent(base + i * stride + size_t(c) * csize, acc.componentType, acc.normalized));
  if (sp.isSparse) {
    for (int k = 0; k < sp.count; ++k) {
      double di = readComponent(ib + size_t(k) * isize, sp.indices.componentType, false);
      if (di >= double(acc.count))
        fail(actx + ": sparse index " + std::to_string(uint64_t(di)) + " is out of range (count " +
             std::to_string(acc.count) + ")");
      size_t i = size_t(di);
      for (int c = 0; c < comps; ++c)
        out[i * comps + c] = T(readComponent(vb + size_t(k) * elemSize + size_t(c) * csize, acc.componentType, acc.normalized));
    }
  }
  return out;
}

std::vector<uint32_t> Reader::readIndices(int index, size_t vertexCount, const std::string& ctx) const {
  if (index < 0 || index >= int(model_.accessors.size()))
    fail(ctx + ": indices accessor " + std::to_string(index) + " does not exist");
  const auto& acc = model_.accessors[index];
  if (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    fail(ctx + ": indices accessor " + std::to_string(index) + " has componentType " +
         std::to_string(acc.componentType) + ", expected an unsigned integer type");
  // Unsigned integers of at most 32 bits, not normalized (glTF forbids that for indices): exact in uint32_t.
  std::vector<uint32_t> idx = readAccessorAs<uint32_t>(index, 1, ctx + ": indices");
  for (size_t i = 0; i < idx.size(); ++i)
    if (idx[i] >= vertexCount)
      fail(ctx + ": index " + std::to_string(idx[i]) + " at position " + std::to_string(i) + " is out of range (" +
           std::to_string(vertexCount) + " vertices)");
  return idx;
}

glm::dmat4 localTransform(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    std::memcpy(glm::value_ptr(m), n.matrix.data(), 16 * sizeof(double));  // column-major, as glTF
    return m;
  }
  glm::dmat4 m(1.0);
  if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF: x, y, z, w
    double len = glm::length(q);
    if (len > 0 && std::isfinite(len)) m = m * glm::mat4_cast(q / len);
  }
  if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  return m;
}

// An index held in a tinygltf::Value (extension members, which tinygltf keeps as generic values): -1
// unless it is a non-negative integer in int's range. Value::GetNumberAsInt converts any double to int,
// 1e300 included, which is undefined behaviour (UBSan: "outside the range of representable values").
int valueIndex(const tinygltf::Value& v) {
  if (v.IsInt()) return std::max(v.GetNumberAsInt(), -1);
  if (v.IsReal()) {
    const double d = v.GetNumberAsDouble();
    if (d >= 0 && d <= double(INT_MAX) && d == std::floor(d)) return int(d);
  }
  return -1;
}

// A number for a message; never converted to an integer type (a file's 1e300 would be undefined behaviour).
std::string formatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool finiteMat(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

void Reader::visitNode(int node, const glm::dmat4& parent, int depth) {
  if (node < 0 || node >= int(model_.nodes.size()))
    fail(name_ + ": node " + std::to_string(node) + " does not exist");
  if (depth > 256) fail(name_ + ": node " + std::to_string(node) + ": node hierarchy deeper than 256 (a cycle?)");
  if (++nodeVisits_ > kMaxNodeVisits)
    fail(name_ + ": node " + std::to_string(node) + ": more than " + std::to_string(kMaxNodeVisits) +
         " node visits (nodes shared by several parents? glTF nodes form trees)");
  const auto& n = model_.nodes[node];
  glm::dmat4 world = parent * localTransform(n);
  if (!finiteMat(world)) fail(name_ + ": node " + std::to_string(node) + ": transform is not finite");
  if (n.mesh >= 0) {
    if (n.mesh >= int(model_.meshes.size()))
      fail(name_ + ": node " + std::to_string(node) + " names mesh " + std::to_string(n.mesh) + ", which does not exist");
    auto inst = n.extensions.find("EXT_mesh_gpu_instancing");
    if (inst != n.extensions.end() && inst->second.Has("attributes")) {
      const auto& attrs = inst->second.Get("attributes");
      const std::string ctx = name_ + ": node " + std::to_string(node) + " EXT_mesh_gpu_instancing";
      std::vector<double> t, r, s;
      size_t count = 0;
      auto get = [&](const char* key, int comps, std::vector<double>& v) {
        if (attrs.Has(key)) {
          const int index = valueIndex(attrs.Get(key));
          if (index < 0) fail(ctx + " " + key + ": not an accessor index");
          v = readAccessor(index, comps, ctx + " " + key);
          count = std::max(count, v.size() / comps);
        }
      };
      get("TRANSLATION", 3, t);
      get("ROTATION", 4, r);
      get("SCALE", 3, s);
      for (size_t i = 0; i < count; ++i) {
        glm::dmat4 m(1.0);
        if (t.size() >= 3 * (i + 1)) m = glm::translate(m, glm::dvec3(t[3 * i], t[3 * i + 1], t[3 * i + 2]));
        if (r.size() >= 4 * (i + 1)) {
          glm::dquat q(r[4 * i + 3], r[4 * i], r[4 * i + 1], r[4 * i + 2]);
          double len = glm::length(q);
          if (len > 0 && std::isfinite(len)) m = m * glm::mat4_cast(q / len);
        }
        if (s.size() >= 3 * (i + 1)) m = glm::scale(m, glm::dvec3(s[3 * i], s[3 * i + 1], s[3 * i + 2]));
        // Instance transforms apply in the node's local space, before the node's world transform.
        addMeshInstance(node, n.mesh, world * m);
      }
    } else {
      addMeshInstance(node, n.mesh, world);
    }
  }
  for (int child : n.children) visitNode(child, world, depth + 1);
}

void Reader::addMeshInstance(int node, int mesh, const glm::dmat4& world) {
  ++out_.nodeInstances;
  const auto& m = model_.meshes[mesh];
  for (int p = 0; p < int(m.primitives.size()); ++p) addPrimitive(node, mesh, p, world);
}

// KHR_texture_transform of the texture that reads the baked UV set: the AO map must use the same
// texture coordinates as the material (glTF Duck/glTF-Quantized stores integer UVs scaled this way).
glm::dmat3 Reader::uvTransform(const tinygltf::Primitive& p, int, int) const {
  if (p.material < 0 || p.material >= int(model_.materials.size())) return glm::dmat3(1.0);
  const auto& mat = model_.materials[p.material];
  auto fromExt = [&](const tinygltf::ExtensionMap& ext, int texCoord, glm::dmat3& out) {
    auto it = ext.find("KHR_texture_transform");
    if (it == ext.end()) return false;
    const auto& v = it->second;
    int tc = texCoord;
    if (v.Has("texCoord")) tc = valueIndex(v.Get("texCoord"));
    if (tc != opt_.uvSet) return false;
    double ox = 0, oy = 0, rot = 0, sx = 1, sy = 1;
    if (v.Has("offset") && v.Get("offset").ArrayLen() == 2) {
      ox = v.Get("offset").Get(0).GetNumberAsDouble();
      oy = v.Get("offset").Get(1).GetNumberAsDouble();
    }
    if (v.Has("rotation")) rot = v.Get("rotation").GetNumberAsDouble();
    if (v.Has("scale") && v.Get("scale").ArrayLen() == 2) {
      sx = v.Get("scale").Get(0).GetNumberAsDouble();
      sy = v.Get("scale").Get(1).GetNumberAsDouble();
    }
    // The extension's matrix: T * R * S, with R = [[cos, sin], [-sin, cos]] (column-major below).
    glm::dmat3 T(1, 0, 0, 0, 1, 0, ox, oy, 1);
    glm::dmat3 R(std::cos(rot), -std::sin(rot), 0, std::sin(rot), std::cos(rot), 0, 0, 0, 1);
    glm::dmat3 S(sx, 0, 0, 0, sy, 0, 0, 0, 1);
    out = T * R * S;
    return true;
  };
  glm::dmat3 t(1.0);
  if (mat.occlusionTexture.index >= 0 && fromExt(mat.occlusionTexture.extensions, mat.occlusionTexture.texCoord, t)) return t;
  if (mat.pbrMetallicRoughness.baseColorTexture.index >= 0 &&
      fromExt(mat.pbrMetallicRoughness.baseColorTexture.extensions, mat.pbrMetallicRoughness.baseColorTexture.texCoord, t))
    return t;
  if (mat.normalTexture.index >= 0 && fromExt(mat.normalTexture.extensions, mat.normalTexture.texCoord, t)) return t;
  if (mat.emissiveTexture.index >= 0 && fromExt(mat.emissiveTexture.extensions, mat.emissiveTexture.texCoord, t)) return t;
  if (mat.pbrMetallicRoughness.metallicRoughnessTexture.index >= 0 &&
      fromExt(mat.pbrMetallicRoughness.metallicRoughnessTexture.extensions,
              mat.pbrMetallicRoughness.metallicRoughnessTexture.texCoord, t))
    return t;
  return glm::dmat3(1.0);
}

// Angle-weighted vertex normals through OpenMesh. The primitive's vertices are used as the file gives
// them (no welding), so the file's splits at hard edges are kept. Faces OpenMesh cannot add
// (non-manifold) get their own copies of their vertices.
std::vector<glm::dvec3> computeNormals(const std::vector<glm::dvec3>& pos, const std::vector<uint32_t>& tris,
                                       size_t& nonManifoldFaces) {
  OmMesh om;
  std::vector<OmMesh::VertexHandle> vh(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) vh[i] = om.add_vertex(OmMesh::Point(pos[i].x, pos[i].y, pos[i].z));
  std::vector<OmMesh::FaceHandle> faceOf(tris.size() / 3);
  for (size_t f = 0; f * 3 + 2 < tris.size(); ++f) {
    uint32_t a = tris[3 * f], b = tris[3 * f + 1], c = tris[3 * f + 2];
    if (a == b || b == c || a == c) continue;
    OmMesh::FaceHandle fh = om.add_face(vh[a], vh[b], vh[c]);
    if (!fh.is_valid()) {
      ++nonManifoldFaces;
      OmMesh::VertexHandle d[3];
      for (int k = 0; k < 3; ++k) {
        uint32_t v = tris[3 * f + k];
        d[k] = om.add_vertex(om.point(vh[v]));
      }
      fh = om.add_face(d[0], d[1], d[2]);
    }
    faceOf[f] = fh;
  }
  om.update_face_normals();
  // Angle-weighted normal (Thürmer & Wüthrich 1998): sum over incident faces of sector angle x face normal.
  std::vector<glm::dvec3> n(pos.size(), glm::dvec3(0.0));
  for (size_t i = 0; i < pos.size(); ++i) {
    OpenMesh::Vec3d acc(0, 0, 0);
    for (auto heh : om.vih_range(vh[i])) {
      if (om.is_boundary(heh)) continue;
      acc += om.calc_sector_angle(heh) * om.normal(om.face_handle(heh));
    }
    n[i] = glm::dvec3(acc[0], acc[1], acc[2]);
  }
  // Vertices duplicated for non-manifold faces contribute their face's normal to the original vertex.
  for (size_t f = 0; f < faceOf.size(); ++f) {
    if (!faceOf[f].is_valid()) continue;
    for (auto fv : om.fv_range(faceOf[f])) {
      if (fv.idx() < int(pos.size())) continue;
      for (int k = 0; k < 3; ++k) {
        uint32_t v = tris[3 * f + k];
        if ((om.point(fv) - om.point(vh[v])).sqrnorm() == 0) {
          auto fn = om.normal(faceOf[f]);
          n[v] += glm::dvec3(fn[0], fn[1], fn[2]) * (M_PI / 3);
          break;
        }
      }
    }
  }
  return n;
}

// Morph targets at the weights a viewer shows without animation (glTF 2.0 section 3.7.2.2): the node's
// weights, else the mesh's, else zero. POSITION and NORMAL displacements are added (normals are
// normalized later); TANGENT and TEXCOORD targets do not matter to AO.
void Reader::applyMorphTargets(int node, int mesh, int prim, std::vector<double>& pos, std::vector<double>& nrm) const {
  const auto& p = model_.meshes[mesh].primitives[prim];
  if (p.targets.empty()) return;
  const auto& nodeWeights = model_.nodes[node].weights;
  const auto& w = nodeWeights.empty() ? model_.meshes[mesh].weights : nodeWeights;
  const std::string ctx = where(mesh, prim);
  for (size_t t = 0; t < p.targets.size(); ++t) {
    const double wt = t < w.size() ? w[t] : 0.0;
    if (wt == 0.0) continue;
    const std::string tctx = ctx + ": morph target " + std::to_string(t);
    if (!std::isfinite(wt)) fail(tctx + ": weight is not finite");
    for (auto [key, values] : {std::pair<const char*, std::vector<double>*>{"POSITION", &pos}, {"NORMAL", &nrm}}) {
      auto it = p.targets[t].find(key);
      if (it == p.targets[t].end() || values->empty()) continue;
      const std::vector<double> d = readAccessor(it->second, 3, tctx + " " + key);
      if (d.size() != values->size())
        fail(tctx + " " + key + " has " + std::to_string(d.size() / 3) + " elements, POSITION has " +
             std::to_string(pos.size() / 3));
      for (size_t i = 0; i < d.size(); ++i) (*values)[i] += wt * d[i];
    }
  }
  for (size_t i = 0; i < pos.size(); ++i)
    if (!std::isfinite(pos[i])) fail(ctx + ": POSITION of vertex " + std::to_string(i / 3) + " is not finite after morphing");
}

// The product of local transforms from the root down to `node` (through parent_, whatever the scene).
glm::dmat4 Reader::globalTransform(int node) const {
  glm::dmat4 m(1.0);
  int depth = 0;
  for (int n = node; n >= 0; n = parent_[n]) {
    if (++depth > 256) fail(name_ + ": node " + std::to_string(node) + ": node hierarchy deeper than 256 (a cycle?)");
    m = localTransform(model_.nodes[n]) * m;
  }
  return m;
}

bool Reader::isSkinned(int node, const tinygltf::Primitive& p) const {
  const int skin = model_.nodes[node].skin;
  if (skin < 0) return false;
  if (skin >= int(model_.skins.size()))
    fail(name_ + ": node " + std::to_string(node) + " names skin " + std::to_string(skin) + ", which does not exist");
  return p.attributes.count("JOINTS_0") && p.attributes.count("WEIGHTS_0");
}

// Skinning in the rest pose (glTF 2.0 section 3.7.3): the vertices of a skinned mesh are placed by the
// blend, by WEIGHTS_n, of its joints' global transforms times their inverse bind matrices, and the
// transform of the node that holds the mesh is ignored. Transforms positions and normals in place (a
// vertex of zero total weight takes `world`); returns the sum of the blended matrices' determinants,
// negative where the skin mirrors the mesh.
double Reader::skinVertices(int node, int mesh, int prim, const glm::dmat4& world, std::vector<double>& pos,
                            std::vector<double>& nrm) {
  const int si = model_.nodes[node].skin;
  const auto& skin = model_.skins[si];
  const auto& p = model_.meshes[mesh].primitives[prim];
  const std::string sctx = name_ + ": skin " + std::to_string(si);
  if (jointMatrices_.size() != model_.skins.size()) jointMatrices_.resize(model_.skins.size());
  std::vector<glm::dmat4>& J = jointMatrices_[si];
  if (J.empty() && !skin.joints.empty()) {
    std::vector<double> ibm;
    if (skin.inverseBindMatrices >= 0) {
      ibm = readAccessor(skin.inverseBindMatrices, 16, sctx + " inverseBindMatrices");
      if (ibm.size() < 16 * skin.joints.size())
        fail(sctx + ": inverseBindMatrices has " + std::to_string(ibm.size() / 16) + " matrices for " +
             std::to_string(skin.joints.size()) + " joints");
    }
    J.resize(skin.joints.size());
    for (size_t j = 0; j < J.size(); ++j) {
      const int joint = skin.joints[j];
      if (joint < 0 || joint >= int(model_.nodes.size()))
        fail(sctx + ": joint " + std::to_string(j) + " names node " + std::to_string(joint) + ", which does not exist");
      glm::dmat4 bind(1.0);
      for (int c = 0; !ibm.empty() && c < 16; ++c) bind[c / 4][c % 4] = ibm[16 * j + c];  // column-major
      J[j] = globalTransform(joint) * bind;
      if (!finiteMat(J[j])) fail(sctx + ": joint " + std::to_string(j) + ": transform is not finite");
    }
  }
  const std::string ctx = where(mesh, prim);
  const size_t nv = pos.size() / 3;
  std::vector<glm::dmat4> blend(nv, glm::dmat4(0.0));
  std::vector<double> total(nv, 0.0);
  for (int set = 0;; ++set) {
    const std::string jk = "JOINTS_" + std::to_string(set), wk = "WEIGHTS_" + std::to_string(set);
    auto jIt = p.attributes.find(jk), wIt = p.attributes.find(wk);
    if (jIt == p.attributes.end() || wIt == p.attributes.end()) break;
    const std::vector<double> jv = readAccessor(jIt->second, 4, ctx + ": " + jk);
    const std::vector<double> wv = readAccessor(wIt->second, 4, ctx + ": " + wk);
    if (jv.size() != pos.size() / 3 * 4 || wv.size() != jv.size())
      fail(ctx + ": " + jk + " and " + wk + " have " + std::to_string(jv.size() / 4) + " and " +
           std::to_string(wv.size() / 4) + " elements, POSITION has " + std::to_string(nv));
    for (size_t i = 0; i < jv.size(); ++i) {
      const double w = wv[i];
      if (w == 0.0) continue;
      if (!std::isfinite(w) || w < 0)
        fail(ctx + ": " + wk + " of vertex " + std::to_string(i / 4) + " is negative or not finite");
      const double j = jv[i];
      if (!(j >= 0 && j < double(J.size())))
        fail(ctx + ": " + jk + " of vertex " + std::to_string(i / 4) + " names joint " + formatNumber(j) +
             " (the skin has " + std::to_string(J.size()) + ")");
      blend[i / 4] += w * J[size_t(j)];
      total[i / 4] += w;
    }
  }
  size_t unweighted = 0;
  double detSum = 0;
  for (size_t i = 0; i < nv; ++i) {
    // Weights should sum to 1; exporters round them, so the blend is normalized.
    glm::dmat4 m = total[i] > 0 ? blend[i] / total[i] : world;
    if (!(total[i] > 0)) ++unweighted;
    const glm::dvec4 q = m * glm::dvec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0);
    pos[3 * i] = q.x, pos[3 * i + 1] = q.y, pos[3 * i + 2] = q.z;
    const glm::dmat3 lin(m);
    const double det = glm::determinant(lin);
    detSum += det;
    if (!nrm.empty()) {
      // The inverse transpose up to a positive factor: the cofactor matrix times the determinant's sign,
      // finite even where the blend is singular (a zero normal there is recomputed from the geometry).
      const glm::dmat3 cof(glm::cross(lin[1], lin[2]), glm::cross(lin[2], lin[0]), glm::cross(lin[0], lin[1]));
      const glm::dvec3 n = double((det > 0) - (det < 0)) * cof * glm::dvec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
      nrm[3 * i] = n.x, nrm[3 * i + 1] = n.y, nrm[3 * i + 2] = n.z;
    }
  }
  if (unweighted)
    out_.warnings.push_back(ctx + ": " + std::to_string(unweighted) + " skinned vertices have no joint weight; "
                            "placed by their node's transform");
  return detSum;
}

void Reader::addPrimitive(int node, int mesh, int prim, const glm::dmat4& nodeWorld) {
  const auto& p = model_.meshes[mesh].primitives[prim];
  const std::string ctx = where(mesh, prim);
  // A skinned mesh is placed by its joints, not by its node.
  const bool skinned = isSkinned(node, p);
  const glm::dmat4 world = skinned ? glm::dmat4(1.0) : nodeWorld;
  for (const auto& [ext, _] : p.extensions)
    if (kCompression.count(ext))
      fail(ctx + ": uses " + ext + ", which aobake does not decode; re-export the block without mesh "
                 "compression (e.g. Blender's glTF exporter with Compression off)");
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP ||
      mode == TINYGLTF_MODE_LINE_STRIP) {
    ++out_.skippedPrimitives;
    const char* names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
    out_.warnings.push_back(ctx + ": mode " + names[mode] + " has no surface; skipped");
    return;
  }
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
    fail(ctx + ": unknown primitive mode " + std::to_string(mode));

  auto posIt = p.attributes.find("POSITION");
  if (posIt == p.attributes.end()) fail(ctx + ": POSITION missing");
  // A singular placement is skipped before anything is decoded: a file may place a mesh many times.
  const glm::dmat3 lin(world);
  const double det = glm::determinant(lin);
  if (!(std::fabs(det) > 0.0)) {
    out_.warnings.push_back(ctx + ": node " + std::to_string(node) + " has a singular transform; skipped");
    return;
  }
  std::vector<double> pos = readAccessor(posIt->second, 3, ctx + ": POSITION");
  const size_t nv = pos.size() / 3;
  if (nv > opt_.maxVertices - std::min(opt_.maxVertices, out_.mesh.positions.size()))
    fail(ctx + ": the block would have more than " + std::to_string(opt_.maxVertices) + " vertices");
  for (size_t i = 0; i < pos.size(); ++i)
    if (!std::isfinite(pos[i])) fail(ctx + ": POSITION of vertex " + std::to_string(i / 3) + " is not finite");

  std::vector<double> nrm;
  auto nIt = p.attributes.find("NORMAL");
  if (nIt != p.attributes.end()) {
    nrm = readAccessor(nIt->second, 3, ctx + ": NORMAL");
    if (nrm.size() != pos.size()) fail(ctx + ": NORMAL has " + std::to_string(nrm.size() / 3) +
                                       " elements, POSITION has " + std::to_string(nv));
  }
  applyMorphTargets(node, mesh, prim, pos, nrm);
  const double skinDet = skinned ? skinVertices(node, mesh, prim, nodeWorld, pos, nrm) : 1.0;

  std::vector<double> uv;
  if (opt_.uvSet >= 0) {
    const std::string key = "TEXCOORD_" + std::to_string(opt_.uvSet);
    auto uIt = p.attributes.find(key);
    if (uIt == p.attributes.end()) {
      if (opt_.requireUv) {
        std::string have;
        for (const auto& [k, _] : p.attributes)
          if (k.rfind("TEXCOORD_", 0) == 0) have += (have.empty() ? "" : ", ") + k;
        fail(ctx + ": " + key + " missing" + (have.empty() ? " (the primitive has no UVs; use --unwrap to generate them)"
                                                           : " (it has " + have + "; choose one with --uv)"));
      }
    } else {
      uv = readAccessor(uIt->second, 2, ctx + ": " + key);
      if (uv.size() / 2 != nv) fail(ctx + ": " + key + " has " + std::to_string(uv.size() / 2) +
                                    " elements, POSITION has " + std::to_string(nv));
      glm::dmat3 t = uvTransform(p, mesh, prim);
      for (size_t i = 0; i < nv; ++i) {
        glm::dvec3 q = t * glm::dvec3(uv[2 * i], uv[2 * i + 1], 1.0);
        uv[2 * i] = q.x;
        uv[2 * i + 1] = q.y;
        if (!std::isfinite(q.x) || !std::isfinite(q.y))
          fail(ctx + ": " + key + " of vertex " + std::to_string(i) + " is not finite");
      }
    }
  }

  std::vector<uint32_t> idx;
  if (p.indices >= 0) idx = readIndices(p.indices, nv, ctx);
  else {
    idx.resize(nv);
    for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
  }
  if (mode == TINYGLTF_MODE_TRIANGLES && idx.size() % 3)
    out_.warnings.push_back(ctx + ": " + std::to_string(idx.size()) +
                            " indices is not a multiple of 3; the last ones are ignored");
  std::vector<uint32_t> tris = expandTriangles(mode, std::move(idx));
  trianglesSeen_ += tris.size() / 3;
  if (trianglesSeen_ > opt_.maxTriangles)
    fail(ctx + ": the block would have more than " + std::to_string(opt_.maxTriangles) + " triangles");

  // Transform into block space.
  const glm::dmat3 nmat = glm::inverseTranspose(lin);
  std::vector<glm::dvec3> wp(nv);
  for (size_t i = 0; i < nv; ++i) {
    wp[i] = glm::dvec3(world * glm::dvec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0));
    if (!std::isfinite(wp[i].x) || !std::isfinite(wp[i].y) || !std::isfinite(wp[i].z) ||
        std::fabs(wp[i].x) > 3e38 || std::fabs(wp[i].y) > 3e38 || std::fabs(wp[i].z) > 3e38)
      fail(ctx + ": POSITION of vertex " + std::to_string(i) + " is not finite after the node transform");
  }
  std::vector<double>().swap(pos);  // the decoded arrays go as soon as they are used: a large block's peak
  // A negative determinant mirrors the primitive; glTF then defines front faces as clockwise, so the
  // winding is flipped to keep block space counter-clockwise.
  if (det < 0 || skinDet < 0)
    for (size_t f = 0; f * 3 + 2 < tris.size(); ++f) std::swap(tris[3 * f + 1], tris[3 * f + 2]);

  std::vector<glm::dvec3> wn(nv);
  const bool hasNormals = !nrm.empty();
  bool needComputed = !hasNormals;
  if (hasNormals) {
    size_t bad = 0;
    for (size_t i = 0; i < nv; ++i) {
      glm::dvec3 n = nmat * glm::dvec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
      double len = glm::length(n);
      if (!(len > 1e-30) || !std::isfinite(len)) { ++bad; wn[i] = glm::dvec3(0); }
      else wn[i] = n / len;
    }
    std::vector<double>().swap(nrm);
    if (bad) {
      out_.warnings.push_back(ctx + ": " + std::to_string(bad) + " NORMAL values are zero or not finite; "
                              "computed from the geometry there");
      needComputed = true;
    }
  }
  if (needComputed) {
    size_t nonManifold = 0;
    std::vector<glm::dvec3> cn = computeNormals(wp, tris, nonManifold);
    for (size_t i = 0; i < nv; ++i) {
      if (hasNormals && wn[i] != glm::dvec3(0)) continue;
      double len = glm::length(cn[i]);
      wn[i] = len > 0 ? cn[i] / len : glm::dvec3(0);
    }
    if (!hasNormals) ++out_.computedNormals;
    if (nonManifold)
      out_.warnings.push_back(ctx + ": " + std::to_string(nonManifold) + " non-manifold faces (normals computed per face there)");
  }

  // Append, skipping triangles with zero area in 3D.
  BlockMesh& bm = out_.mesh;
  const uint32_t base = uint32_t(bm.positions.size());
  PrimitiveSource src;
  src.node = node;
  src.mesh = mesh;
  src.primitive = prim;
  src.meshName = model_.meshes[mesh].name;
  src.material = p.material;
  if (p.material >= int(model_.materials.size())) fail(ctx + ": material " + std::to_string(p.material) + " does not exist");
  src.doubleSided = p.material >= 0 && model_.materials[p.material].doubleSided;
  const uint32_t srcIndex = uint32_t(bm.sources.size());
  bm.sources.push_back(src);
  // Room for this primitive: exact for the first, at least doubling after (many small primitives stay
  // amortized), so that a large block is not copied as its arrays grow.
  auto grow = [](auto& v, size_t extra) {
    if (v.capacity() - v.size() < extra) v.reserve(std::max(v.size() + extra, 2 * v.capacity()));
  };
  grow(bm.positions, nv), grow(bm.normals, nv);
  if (!uv.empty() || opt_.uvSet >= 0) grow(bm.uvs, nv);
  grow(bm.triangles, tris.size() / 3), grow(bm.triSource, tris.size() / 3), grow(bm.triInPrimitive, tris.size() / 3);
  for (size_t i = 0; i < nv; ++i) {
    bm.positions.emplace_back(glm::vec3(wp[i]));
    glm::vec3 n(wn[i]);
    bm.normals.push_back(n);
    if (!uv.empty()) bm.uvs.emplace_back(float(uv[2 * i]), float(uv[2 * i + 1]));
    else if (opt_.uvSet >= 0) bm.uvs.emplace_back(0.0f, 0.0f), missingUv_ = true;
  }
  size_t degenerate = 0;
  for (size_t f = 0; f * 3 + 2 < tris.size(); ++f) {
    glm::uvec3 t(tris[3 * f], tris[3 * f + 1], tris[3 * f + 2]);
    // Area in float block space: what the ray tracer will see.
    glm::vec3 a = bm.positions[base + t.x], b = bm.positions[base + t.y], c = bm.positions[base + t.z];
    glm::vec3 cr = glm::cross(b - a, c - a);
    if (t.x == t.y || t.y == t.z || t.x == t.z || !(glm::dot(cr, cr) > 0.0f)) { ++degenerate; continue; }
    bm.triangles.push_back(t + glm::uvec3(base));
    bm.triSource.push_back(srcIndex);
    bm.triInPrimitive.push_back(uint32_t(f));
  }
  // Vertices whose normals could not be computed (only on degenerate triangles) get any unit vector.
  for (size_t i = base; i < bm.normals.size(); ++i)
    if (!(glm::dot(bm.normals[i], bm.normals[i]) > 0.5f)) bm.normals[i] = glm::vec3(0, 1, 0);
  if (degenerate) {
    out_.degenerateTriangles += degenerate;
    out_.warnings.push_back(ctx + ": " + std::to_string(degenerate) + " degenerate (zero-area) triangles skipped");
  }
}

// Compression extensions are refused before tinygltf parses the file: their accessors have no
// bufferView, which tinygltf would report as a less helpful "invalid bufferView". The same parse limits
// the JSON's nesting, which tinygltf walks recursively.
void Reader::checkRequiredExtensions(std::string_view text) const {
  nlohmann::json j;
  try {
    auto depthGuard = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
      if (depth > kMaxJsonDepth)
        fail(name_ + ": invalid glTF: JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
      return true;
    };
    j = nlohmann::json::parse(text.begin(), text.end(), depthGuard);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
    std::string what = e.what();
    auto at = what.find("parse error");
    fail(name_ + ": invalid JSON: " + (at == std::string::npos ? what : what.substr(at)));
  }
  if (!j.is_object()) fail(name_ + ": invalid glTF: the JSON is not an object");
  auto it = j.find("extensionsRequired");
  if (it == j.end() || !it->is_array()) return;
  for (const auto& e : *it)
    if (e.is_string() && kCompression.count(e.get<std::string>()))
      fail(name_ + ": requires " + e.get<std::string>() + ", which aobake does not decode; re-export the block "
                   "without mesh compression (e.g. Blender's glTF exporter with Compression off)");
}

void Reader::run() {
  TinygltfFiles ctx;
  ctx.baseDir = baseDir_.empty() ? fs::path(".") : baseDir_;
  ctx.allowExternal = opt_.allowExternal;
  ctx.files = &out_.files;
  ctx.hasher = &hasher_;
  if (bytes_.empty()) fail(name_ + ": the file is empty");
  const bool glb = isGlb(bytes_.data(), bytes_.size());
  // The JSON text: a GLB's container is checked before tinygltf sees it (glb_container.h: tinygltf reads
  // past a BIN chunk that overruns).
  const std::string_view text = glb ? splitGlb(bytes_.data(), bytes_.size(), name_).json
                                    : std::string_view(reinterpret_cast<const char*>(bytes_.data()), bytes_.size());
  if (!glb) {
    // A glTF JSON is an object; anything else (a GLB with a broken magic, an image) gets a clearer
    // message than the JSON parser's "invalid literal".
    size_t i = bytes_.size() >= 3 && std::memcmp(bytes_.data(), "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
    while (i < bytes_.size() && (bytes_[i] == ' ' || bytes_[i] == '\t' || bytes_[i] == '\r' || bytes_[i] == '\n')) ++i;
    if (i == bytes_.size() || bytes_[i] != '{')
      fail(name_ + ": neither a GLB file (it does not begin with \"glTF\") nor glTF JSON (it does not begin with '{')");
  }
  checkRequiredExtensions(text);
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltfFsCallbacks(ctx));
  loader.SetImageLoader(&tinygltfNoImage, nullptr);
  std::string err, warn;
  bool ok;
  const std::string baseDir = pathString(ctx.baseDir);
  if (glb) {
    ok = loader.LoadBinaryFromMemory(&model_, &err, &warn, bytes_.data(), unsigned(bytes_.size()), baseDir);
  } else {
    ok = loader.LoadASCIIFromString(&model_, &err, &warn, reinterpret_cast<const char*>(bytes_.data()),
                                    unsigned(bytes_.size()), baseDir);
  }
  auto clean = [](std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (auto& ch : s) if (ch == '\n') ch = ';';
    return s;
  };
  // tinygltf 2.7 reports a skin without inverseBindMatrices as an error, though glTF makes them optional
  // (identity matrices) and tinygltf loads the skin anyway (inverseBindMatrices = -1): not an error here.
  for (const std::string bogus = "'inverseBindMatrices' property is missing in Skin.\n";;) {
    const size_t at = err.find(bogus);
    if (at == std::string::npos) break;
    err.erase(at, bogus.size());
  }
  if (!ok || !err.empty()) {
    std::string msg = clean(err.empty() ? warn : err);
    if (!ctx.refused.empty())
      msg += " (" + ctx.refused + " is outside the asset's folder; use --allow-external to read it)";
    fail(name_ + ": " + (msg.empty() ? "not a valid glTF file" : msg));
  }
  if (!warn.empty()) out_.warnings.push_back(name_ + ": " + clean(warn));
  if (model_.asset.version.rfind("2", 0) != 0)
    fail(name_ + ": asset.version is \"" + model_.asset.version + "\"; only glTF 2.x is supported");
  for (const auto& ext : model_.extensionsRequired) {
    if (kCompression.count(ext))
      fail(name_ + ": requires " + ext + ", which aobake does not decode; re-export the block without mesh "
                   "compression (e.g. Blender's glTF exporter with Compression off)");
    if (knownNonGeometryExtension(ext)) continue;
    if (std::find(opt_.ignoreExtensions.begin(), opt_.ignoreExtensions.end(), ext) != opt_.ignoreExtensions.end()) {
      out_.warnings.push_back(name_ + ": requires extension " + ext + ", ignored as asked (--ignore-extension)");
      continue;
    }
    fail(name_ + ": requires extension " + ext + ", which aobake does not know (glTF loaders must refuse such "
                 "a file); if it does not change the geometry, bake anyway with --ignore-extension " + ext);
  }

  int scene = model_.defaultScene;
  if (scene >= int(model_.scenes.size())) fail(name_ + ": scene " + std::to_string(scene) + " does not exist");
  std::vector<int> roots;
  if (scene < 0 && !model_.scenes.empty()) scene = 0;
  if (scene >= 0) roots = model_.scenes[scene].nodes;
  else {
    // No scene at all: use every root node (a node that is nobody's child).
    std::vector<bool> isChild(model_.nodes.size(), false);
    for (const auto& n : model_.nodes)
      for (int c : n.children)
        if (c >= 0 && c < int(isChild.size())) isChild[c] = true;
    for (int i = 0; i < int(model_.nodes.size()); ++i)
      if (!isChild[i]) roots.push_back(i);
    if (!roots.empty()) out_.warnings.push_back(name_ + ": no scene; using all root nodes");
  }
  parent_.assign(model_.nodes.size(), -1);
  for (int i = 0; i < int(model_.nodes.size()); ++i)
    for (int c : model_.nodes[i].children)
      if (c >= 0 && c < int(parent_.size()) && c != i && parent_[c] < 0) parent_[c] = i;
  for (int r : roots) visitNode(r, glm::dmat4(1.0), 0);
  if (out_.mesh.triangles.empty()) fail(name_ + ": the default scene has no triangles");
  for (const auto& img : model_.images) {
    if (img.uri.empty() || img.uri.rfind("data:", 0) == 0) continue;
    const fs::path f = ctx.baseDir / fs::u8path(percentDecode(img.uri));
    std::error_code ec;
    if (fs::is_regular_file(f, ec) && (opt_.allowExternal || isInsideFolder(ctx.baseDir, f))) out_.images.push_back(f);
  }
  // A block is UV-mapped everywhere or not at all: without requireUv, one primitive lacking the set
  // means the block has no usable UVs (the unwrapper then makes a new set for all of it).
  if (missingUv_) out_.mesh.uvs.clear();
}

}  // namespace

GltfLoadResult loadGltfFromMemory(const std::vector<uint8_t>& bytes, const std::string& name, const fs::path& baseDir,
                                  const GltfLoadOptions& options) {
  GltfLoadResult out;
  FilesHasher hasher;
  Reader(bytes, name, baseDir, options, out, hasher).run();
  out.filesHash = hasher.digest();
  return out;
}

GltfLoadResult loadGltf(const fs::path& file, const GltfLoadOptions& options) {
  const std::string name = pathString(file);
  std::vector<uint8_t> bytes;
  try {
    bytes = readFileBytes(file);
  } catch (const std::exception& e) {
    throw InputError(name + ": cannot read: " + e.what());
  }
  GltfLoadResult out;
  out.files.push_back(file);
  FilesHasher hasher;
  hasher.addFile(bytes.data(), bytes.size());
  Reader(bytes, name, file.parent_path(), options, out, hasher).run();
  out.filesHash = hasher.digest();
  return out;
}

std::vector<uint32_t> expandTriangles(int mode, std::vector<uint32_t> idx) {
  std::vector<uint32_t> tris;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    idx.resize(idx.size() / 3 * 3);
    tris = std::move(idx);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < idx.size(); ++i) {
      const size_t a = i, b = i + 1 + i % 2, c = i + 2 - i % 2;
      tris.insert(tris.end(), {idx[a], idx[b], idx[c]});
    }
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 1; i + 1 < idx.size(); ++i) tris.insert(tris.end(), {idx[i], idx[i + 1], idx[0]});
  }
  return tris;
}

int gltfComponentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

}  // namespace aobake
