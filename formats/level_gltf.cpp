// level.gltf writer: see level_gltf.h. Each block file used by an instance is read once, twice over:
// with tinygltf for its buffers' bytes (GLB BIN chunk, data URIs, external files with percent-decoded
// names) and with nlohmann::json for its structure, which is copied object by object so that every
// property and extension survives, with its indices remapped into the level. Block resources (accessors,
// bufferViews, images, textures, samplers) are copied on first use only, so the level holds no unused
// objects (the validator lists those) and its .bin no animation or skin data. Per instance, only what
// must differ is copied: nodes (one parent each), meshes (their primitives name the materials) and
// materials (their occlusionTexture is the instance's map).
#include "formats/level_gltf.h"
#include "formats/glb_container.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include <glm/gtc/quaternion.hpp>

#include "bake/runtime/errors.h"
#include "formats/file_util.h"
#include "formats/gltf_writer.h"
#include "formats/tinygltf.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {
namespace {

// glTF sampler enums (glTF 2.0 spec, 5.26): the AO maps' sampler.
constexpr int kLinear = 9729, kLinearMipmapLinear = 9987, kClampToEdge = 33071;

// DESIGN.md section 4: three.js (r187) in Chromium fails to load more than about 1300 separate image
// files of one glTF; warn well before that.
constexpr size_t kManyImageFiles = 1000;

// Skins are not copied: a skinned mesh is placed by its node. The bake placed it by its joints (its rest
// pose), which is the same place when the file's rest pose is its bind pose, as exporters write it.
constexpr const char* kDroppedSkins = "skins (skinned meshes placed by their node, not their joints)";

// Relative tolerance on |ci . cj| / (|ci| |cj|) for the columns of a transform's linear part to count as
// orthogonal, i.e. the matrix as TRS-decomposable: below float32 resolution (6e-8 is its epsilon),
// which is what viewers compose transforms in. Anything above is written as two exact TRS nodes.
constexpr double kOrthogonalTolerance = 1e-7;

// Node hierarchies are copied recursively; a deeper one is refused rather than overflowing the stack.
constexpr int kMaxNodeDepth = 1000;

// RFC 3986 section 3.1: scheme = ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ), followed by ':'.
bool hasScheme(const std::string& uri) {
  if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (size_t i = 1; i < uri.size(); ++i) {
    char c = uri[i];
    if (c == ':') return true;
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.') return false;
  }
  return false;
}

fs::path absoluteNormal(const fs::path& p) {
  fs::path a = fs::absolute(p).lexically_normal();
  if (a.filename().empty() && a.has_parent_path() && a != a.root_path()) a = a.parent_path();  // "dir/" -> "dir"
  return a;
}

// "png", "jpeg" or "" from the file's signature (PNG spec 5.2; JPEG SOI marker + next marker's 0xFF).
std::string imageKind(const unsigned char* b, size_t n) {
  const unsigned char png[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (n >= 8 && std::memcmp(b, png, 8) == 0) return "png";
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "jpeg";
  return "";
}

std::string imageKind(const fs::path& file) {
  std::ifstream f(file, std::ios::binary);
  unsigned char b[8] = {};
  f.read(reinterpret_cast<char*>(b), 8);
  return imageKind(b, size_t(f.gcount()));
}


const json* member(const json& o, const char* key) {
  if (!o.is_object()) return nullptr;
  auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}

int integerOr(const json& o, const char* key, int fallback) {
  const json* v = member(o, key);
  return v && v->is_number_integer() ? v->get<int>() : fallback;
}

// The KHR_texture_transform the bake applied to TEXCOORD_uvSet of this material: the same search as
// the reader's (formats/gltf_reader.cpp, Reader::uvTransform): the first of occlusion, baseColor,
// normal, emissive, metallicRoughness texture whose effective texCoord (the extension's texCoord
// override, else the textureInfo's) is uvSet.
std::optional<json> uvTransformFor(const json& material, int uvSet) {
  auto probe = [&](const json* info) -> std::optional<json> {
    if (!info || !member(*info, "index")) return std::nullopt;
    const json* ext = member(*info, "extensions");
    const json* t = ext ? member(*ext, "KHR_texture_transform") : nullptr;
    if (!t || !t->is_object()) return std::nullopt;
    int tc = integerOr(*t, "texCoord", integerOr(*info, "texCoord", 0));
    if (tc != uvSet) return std::nullopt;
    return *t;
  };
  const json* pbr = member(material, "pbrMetallicRoughness");
  const json* candidates[] = {member(material, "occlusionTexture"), pbr ? member(*pbr, "baseColorTexture") : nullptr,
                              member(material, "normalTexture"), member(material, "emissiveTexture"),
                              pbr ? member(*pbr, "metallicRoughnessTexture") : nullptr};
  for (const json* info : candidates)
    if (auto t = probe(info)) return t;
  return std::nullopt;
}

// Every extension name used in the JSON (an "extensions" object's keys), outside extras (user data).
void collectExtensions(const json& j, std::set<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "extras") continue;
      if (it.key() == "extensions" && it->is_object())
        for (auto e = it->begin(); e != it->end(); ++e) out.insert(e.key());
      collectExtensions(*it, out);
    }
  } else if (j.is_array()) {
    for (const auto& e : j) collectExtensions(e, out);
  }
}

json matrixJson(const glm::dmat4& m) {
  json a = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a.push_back(m[c][r]);  // column-major, as glTF
  return a;
}

json quatJson(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }  // glTF order: x, y, z, w

// Symmetric 3x3 eigen-decomposition by cyclic Jacobi rotations (Golub & Van Loan, 8.5):
// a = v * diag(w) * transpose(v), v orthonormal.
void symmetricEigen(const glm::dmat3& a, glm::dmat3& v, glm::dvec3& w) {
  glm::dmat3 A = a;
  v = glm::dmat3(1.0);
  const std::pair<int, int> pairs[] = {{0, 1}, {0, 2}, {1, 2}};
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = A[1][0] * A[1][0] + A[2][0] * A[2][0] + A[2][1] * A[2][1];
    double diag = A[0][0] * A[0][0] + A[1][1] * A[1][1] + A[2][2] * A[2][2];
    if (off <= 1e-36 * diag) break;  // off-diagonal below 1e-18 relative: converged to double precision
    for (auto [p, q] : pairs) {
      double apq = A[q][p];
      if (apq == 0) continue;
      double theta = (A[q][q] - A[p][p]) / (2 * apq);
      double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
      double c = 1 / std::sqrt(t * t + 1), s = t * c;
      glm::dmat3 J(1.0);  // glm is column-major: J[col][row]
      J[p][p] = c, J[q][q] = c, J[q][p] = s, J[p][q] = -s;
      A = glm::transpose(J) * A * J;
      v = v * J;
    }
  }
  w = glm::dvec3(A[0][0], A[1][1], A[2][2]);
}

// The nodes an instance transform becomes: `outer` (the instance's node) and, for a transform with
// shear, `inner` (its only child). glTF node matrices must decompose into T * R * S (spec 3.5.3; the
// validator's NODE_MATRIX_NON_TRS), which a sheared matrix does not; any affine M = T * A, and with the
// singular value decomposition A = U * S * V^T (U, V rotations after moving reflections into S) it is
// the product of the TRS nodes {T, U, S} and {V^T}.
struct InstanceNodes {
  json outer = json::object();
  std::optional<json> inner;
};

InstanceNodes instanceNodes(const glm::dmat4& m) {
  InstanceNodes out;
  if (m == glm::dmat4(1.0)) return out;  // identity: no transform members (validator: NODE_MATRIX_DEFAULT)
  glm::dmat3 a(m);
  double worst = 0;
  for (auto [i, j] : {std::pair{0, 1}, {0, 2}, {1, 2}})
    worst = std::max(worst, std::abs(glm::dot(a[i], a[j])) / (glm::length(a[i]) * glm::length(a[j])));
  if (worst <= kOrthogonalTolerance) {
    out.outer["matrix"] = matrixJson(m);
    return out;
  }
  glm::dmat3 V;
  glm::dvec3 w;
  symmetricEigen(glm::transpose(a) * a, V, w);  // A^T A = V S^2 V^T
  if (glm::determinant(V) < 0) V[2] = -V[2];
  glm::dvec3 s = glm::sqrt(glm::max(w, glm::dvec3(0.0)));
  glm::dmat3 U;
  for (int k = 0; k < 3; ++k) U[k] = a * V[k] / s[k];  // A V = U S
  if (glm::determinant(U) < 0) U[2] = -U[2], s[2] = -s[2];  // the reflection goes into the scale
  out.outer["translation"] = {m[3][0], m[3][1], m[3][2]};
  out.outer["rotation"] = quatJson(glm::normalize(glm::quat_cast(U)));
  out.outer["scale"] = {s.x, s.y, s.z};
  out.inner = json{{"rotation", quatJson(glm::normalize(glm::quat_cast(glm::transpose(V))))}};
  return out;
}

// What an accessor is read as, for bufferView.target (spec 3.6.2.1: ARRAY_BUFFER for vertex
// attributes, ELEMENT_ARRAY_BUFFER for indices).
constexpr int kVertexData = 1, kIndexData = 2, kOtherData = 4;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// An image whose file is referred to or embedded depending on the target (.gltf or .glb): resolved by
// Level::resolveImages once per target, so that blocks are imported once for both.
struct PendingImage {
  int image = -1;       // index into Level::images
  fs::path file;        // absolute, normalized
  std::string where;    // for warnings: "FILE: image I"
};

// The level being assembled: the glTF arrays in output order and the bytes of its one buffer. Everything
// but the images in `pending` is the same for a .gltf and a .glb target.
struct Level {
  fs::path outDir;  // absolute, normalized (set per target)
  bool embed = false;  // a .glb: image files go into the buffer (set per target)
  json accessors = json::array(), bufferViews = json::array(), images = json::array(), samplers = json::array(),
       textures = json::array(), materials = json::array(), meshes = json::array(), nodes = json::array();
  std::vector<uint8_t> bin;
  std::set<std::string> declaredUsed;   // extensions that have no JSON object (KHR_mesh_quantization)
  std::set<std::string> blockRequired;  // the blocks' extensionsRequired
  std::vector<std::string> warnings;
  std::map<fs::path, int> fileImages;   // absolute file -> image: a kit's shared texture is one image
  std::vector<int> accessorRoles;       // per accessor: kVertexData | kIndexData | kOtherData
  size_t externalImageFiles = 0;        // image files referenced by URI (not embedded)
  std::vector<PendingImage> pending;

  void setViewTargets();
  void resolveImages(const fs::path& target);

  // Appends `bytes` to the buffer (4-byte aligned) as a bufferView of their own; returns its index.
  int embedBytes(const std::vector<uint8_t>& bytes) {
    while (bin.size() % 4) bin.push_back(0);
    bufferViews.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}});
    bin.insert(bin.end(), bytes.begin(), bytes.end());
    return int(bufferViews.size()) - 1;
  }

  // The URI of an image file. A file outside the output folder (a block's texture, the map of an instance
  // no neighbour changes) is copied into its textures/ folder, one copy per distinct content, so that the
  // folder can be moved or sent as it is; a missing file (warned) is referred to where it was.
  std::map<std::string, std::string> copyOf;          // content hash -> URI of its copy
  std::vector<std::pair<fs::path, std::vector<uint8_t>>> copies;  // copy (relative to outDir), its bytes
  std::string uriFor(const fs::path& file) {
    const fs::path abs = absoluteNormal(file), rel = abs.lexically_relative(outDir);
    std::error_code ec;
    if ((!rel.empty() && *rel.begin() != "..") || !fs::is_regular_file(abs, ec)) return fileUriReference(rel);
    std::vector<uint8_t> bytes = readFileBytes(abs);
    const std::string h = hashBytes(bytes.data(), bytes.size());
    if (auto it = copyOf.find(h); it != copyOf.end()) return it->second;
    const fs::path copy = fs::path("textures") / fs::u8path(h.substr(0, 8) + "-" + pathString(abs.filename()));
    copies.push_back({copy, std::move(bytes)});
    return copyOf[h] = fileUriReference(copy);
  }
};

// Views without a target get the one their accessors imply, when they are all vertex data or all
// indices (the validator hints BUFFER_VIEW_TARGET_MISSING otherwise; GPU loaders use it to pick buffer
// kinds). Views also holding sparse parts, instancing attributes or images are left without.
void Level::setViewTargets() {
  std::vector<int> roles(bufferViews.size(), 0);
  for (size_t a = 0; a < accessors.size(); ++a) {
    const json& acc = accessors[a];
    if (const json* v = member(acc, "bufferView")) roles[v->get<size_t>()] |= accessorRoles[a];
    if (const json* sparse = member(acc, "sparse"))
      for (const char* part : {"indices", "values"}) roles[(*sparse)[part]["bufferView"].get<size_t>()] |= kOtherData;
  }
  for (const auto& im : images)
    if (const json* v = member(im, "bufferView")) roles[v->get<size_t>()] |= kOtherData;
  for (size_t v = 0; v < bufferViews.size(); ++v) {
    if (bufferViews[v].contains("target")) continue;
    if (roles[v] == kVertexData) bufferViews[v]["target"] = kArrayBuffer;
    else if (roles[v] == kIndexData) bufferViews[v]["target"] = kElementArrayBuffer;
  }
}

// Per target: a .glb embeds every image file of a known type (a bufferView image needs a mimeType), a
// .gltf refers to each (copies of those outside its folder go into textures/, Level::uriFor).
void Level::resolveImages(const fs::path& target) {
  outDir = absoluteNormal(target).parent_path();
  embed = isGlbTarget(target);
  for (const PendingImage& pi : pending) {
    json& out = images[size_t(pi.image)];
    std::error_code ec;
    const bool exists = fs::is_regular_file(pi.file, ec);
    if (embed && exists) {
      std::vector<uint8_t> bytes = readFileBytes(pi.file);
      std::string mime = out.value("mimeType", "");  // an AO map's is known; else found from the bytes
      if (mime.empty() && !imageKind(bytes.data(), bytes.size()).empty()) mime = "image/" + imageKind(bytes.data(), bytes.size());
      if (!mime.empty()) {
        out["bufferView"] = embedBytes(bytes);
        out["mimeType"] = mime;
        continue;
      }
      warnings.push_back(pi.where + " " + pathString(pi.file) + " is of no known image type; the level refers to it instead of embedding it");
    }
    out["uri"] = uriFor(pi.file);
    ++externalImageFiles;
  }
}

// A block's content ready to be stamped out per instance. Node, mesh and material indices inside are
// indices into these vectors; accessor, texture etc. indices are already the level's.
struct BlockTemplate {
  struct Node {
    json j = json::object();        // every member but mesh and children
    int mesh = -1;                  // index into meshes
    std::vector<int> children;      // indices into nodes
  };
  struct Mesh {
    json j;                         // primitives without their "material"
    std::vector<int> slots;         // per primitive: index into materials
  };
  std::vector<Node> nodes;
  std::vector<int> roots;
  std::vector<Mesh> meshes;
  std::vector<json> materials;      // occlusionTexture.index is set per instance
};

class BlockImporter {
 public:
  BlockImporter(const LevelGltfBlock& block, Level& level)
      : block_(block), level_(level), name_(pathString(block.gltf)) {}

  BlockTemplate run();

 private:
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(name_ + ": " + msg); }
  void load();
  size_t count(const char* array) const;
  const json& element(const char* array, int i) const;
  int index(const json& obj, const char* key, const char* array, const std::string& where) const;
  int accessor(int i, int role);
  int bufferView(int i);
  int image(int i);
  int sampler(int i);
  int texture(int i);
  int mesh(int i);
  int materialSlot(int material);
  int copyNode(int i, std::vector<char>& onPath, int depth);  // index into t_.nodes, -1 when left out
  void remapTextureInfos(json& j, const std::string& where);
  void drop(const std::string& what) { dropped_.insert(what); }

  const LevelGltfBlock& block_;
  Level& level_;
  std::string name_;  // the file, for messages
  json j_;
  tinygltf::Model model_;
  std::map<int, int> accessors_, views_, images_, samplers_, textures_, meshes_, slots_;
  BlockTemplate t_;
  std::set<std::string> dropped_;
};

void BlockImporter::load() {
  std::error_code ec;
  if (!fs::is_regular_file(block_.gltf, ec)) fail("block \"" + block_.name + "\": the file does not exist");
  std::vector<uint8_t> bytes;
  try {
    bytes = readFileBytes(block_.gltf);
  } catch (const std::exception& e) {
    fail("block \"" + block_.name + "\": " + e.what());
  }
  const bool glb = isGlb(bytes.data(), bytes.size());
  // The JSON: the whole .gltf, or the JSON chunk of a .glb.
  const char* text = reinterpret_cast<const char*>(bytes.data());
  size_t length = bytes.size();
  if (glb) {
    const GlbChunks c = splitGlb(bytes.data(), bytes.size(), name_);
    text = c.json.data(), length = c.json.size();
  }
  try {
    j_ = json::parse(text, text + length);
  } catch (const json::parse_error& e) {
    fail(std::string("invalid JSON: ") + e.what());
  }
  if (!j_.is_object()) fail("invalid glTF: the JSON is not an object");
  if (const json* req = member(j_, "extensionsRequired"); req && req->is_array())
    for (const auto& e : *req) {
      if (!e.is_string()) continue;
      std::string ext = e.get<std::string>();
      if (ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression")
        fail("requires " + ext + ", whose compressed data level.gltf cannot carry; re-export the block without mesh "
             "compression");
      level_.blockRequired.insert(ext);
    }
  if (const json* used = member(j_, "extensionsUsed"); used && used->is_array())
    for (const auto& e : *used)
      if (e == "KHR_mesh_quantization") level_.declaredUsed.insert("KHR_mesh_quantization");

  // The buffers' bytes through tinygltf, which also checks the file's structure.
  tinygltf::TinyGLTF loader;
  // Files outside the block's folder are read: the blocks were accepted when they were baked.
  TinygltfFiles files;
  files.allowExternal = true;
  loader.SetFsCallbacks(tinygltfFsCallbacks(files));
  loader.SetImageLoader(&tinygltfNoImage, nullptr);  // images are copied, not decoded
  std::string err, warn;
  fs::path dir = block_.gltf.parent_path().empty() ? fs::path(".") : block_.gltf.parent_path();
  files.baseDir = dir;
  bool ok = glb ? loader.LoadBinaryFromMemory(&model_, &err, &warn, bytes.data(), unsigned(bytes.size()), pathString(dir))
                : loader.LoadASCIIFromString(&model_, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                             unsigned(bytes.size()), pathString(dir));
  if (!ok || !err.empty()) {
    std::string msg = err.empty() ? warn : err;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    std::replace(msg.begin(), msg.end(), '\n', ';');
    fail(msg.empty() ? "not a valid glTF file" : msg);
  }
  if (model_.buffers.size() != count("buffers")) fail("tinygltf read " + std::to_string(model_.buffers.size()) + " buffers of " + std::to_string(count("buffers")));
}

size_t BlockImporter::count(const char* array) const {
  const json* a = member(j_, array);
  return a && a->is_array() ? a->size() : 0;
}

const json& BlockImporter::element(const char* array, int i) const {
  const json& e = j_.at(array).at(size_t(i));
  if (!e.is_object()) fail(std::string(array) + " " + std::to_string(i) + " is not an object");
  return e;
}

// obj[key] as an index into the block's `array` (checked); -1 when absent.
int BlockImporter::index(const json& obj, const char* key, const char* array, const std::string& where) const {
  const json* v = member(obj, key);
  if (!v) return -1;
  size_t n = count(array);
  if (!v->is_number_integer() || v->get<int64_t>() < 0 || uint64_t(v->get<int64_t>()) >= n)
    fail(where + ": " + key + " " + v->dump() + " is not an index into " + array + " (" + std::to_string(n) + ")");
  return int(v->get<int64_t>());
}

int BlockImporter::bufferView(int i) {
  if (auto it = views_.find(i); it != views_.end()) return it->second;
  const json& v = element("bufferViews", i);
  const std::string where = "bufferView " + std::to_string(i);
  int b = index(v, "buffer", "buffers", where);
  if (b < 0) fail(where + ": buffer missing");
  const json* off = member(v, "byteOffset");
  const json* len = member(v, "byteLength");
  if ((off && !off->is_number_unsigned()) || !len || !len->is_number_unsigned())
    fail(where + ": byteOffset or byteLength missing or not a non-negative integer");
  const uint64_t o = off ? off->get<uint64_t>() : 0, n = len->get<uint64_t>();
  const auto& data = model_.buffers[b].data;  // tinygltf keeps the file's buffer order
  if (o > data.size() || n > data.size() - o)
    fail(where + ": bytes " + std::to_string(o) + ".." + std::to_string(o + n) + " lie outside buffer " + std::to_string(b) +
         " (" + std::to_string(data.size()) + " bytes)");
  // Keep the view's offset modulo 4, so that every accessor's offset into the buffer stays a multiple
  // of its component size (spec 3.6.2.4) whatever the view's own alignment was.
  auto& bin = level_.bin;
  while (bin.size() % 4 != o % 4) bin.push_back(0);
  json out = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", n}};
  bin.insert(bin.end(), data.begin() + o, data.begin() + o + n);
  for (const char* k : {"byteStride", "target", "name", "extras"})
    if (const json* m = member(v, k)) out[k] = *m;
  if (member(v, "extensions")) drop("bufferView extensions");
  level_.bufferViews.push_back(std::move(out));
  return views_[i] = int(level_.bufferViews.size()) - 1;
}

int BlockImporter::accessor(int i, int role) {
  if (auto it = accessors_.find(i); it != accessors_.end()) {
    level_.accessorRoles[it->second] |= role;
    return it->second;
  }
  const json& a = element("accessors", i);
  const std::string where = "accessor " + std::to_string(i);
  json out = a;  // componentType, normalized, count, type, byteOffset, min, max, sparse, name, extras
  if (out.erase("extensions")) drop("accessor extensions");
  if (int v = index(a, "bufferView", "bufferViews", where); v >= 0) out["bufferView"] = bufferView(v);
  if (const json* sparse = member(a, "sparse")) {
    for (const char* part : {"indices", "values"}) {
      const json* p = member(*sparse, part);
      int v = p ? index(*p, "bufferView", "bufferViews", where + " sparse " + part) : -1;
      if (v < 0) fail(where + ": sparse " + part + " has no bufferView");
      out["sparse"][part]["bufferView"] = bufferView(v);
    }
  }
  level_.accessors.push_back(std::move(out));
  level_.accessorRoles.push_back(role);
  return accessors_[i] = int(level_.accessors.size()) - 1;
}

int BlockImporter::image(int i) {
  if (auto it = images_.find(i); it != images_.end()) return it->second;
  const json& im = element("images", i);
  const std::string where = "image " + std::to_string(i);
  json out = json::object();
  for (const char* k : {"name", "mimeType", "extras"})
    if (const json* m = member(im, k)) out[k] = *m;
  if (member(im, "extensions")) drop("image extensions");
  if (const json* uri = member(im, "uri")) {
    if (!uri->is_string()) fail(where + ": uri is not a string");
    std::string u = uri->get<std::string>();
    if (u.rfind("data:", 0) == 0) {
      out["uri"] = u;  // embedded: kept as it is
    } else if (hasScheme(u) && u.rfind("file:", 0) != 0) {
      out["uri"] = u;  // http: and the like: not ours to rewrite
    } else {
      // A file: relative to the block's folder (spec 2.8: relative URIs resolve against the glTF's
      // location), re-expressed relative to the output folder.
      if (u.rfind("file://", 0) == 0) u = u.substr(7);
      else if (u.rfind("file:", 0) == 0) u = u.substr(5);
      fs::path p = fs::u8path(percentDecode(u));
      if (p.is_relative()) p = block_.gltf.parent_path() / p;
      p = absoluteNormal(p);
      if (auto it = level_.fileImages.find(p); it != level_.fileImages.end()) return images_[i] = it->second;
      std::error_code ec;
      if (!fs::is_regular_file(p, ec))
        level_.warnings.push_back(name_ + ": " + where + " " + pathString(p) + " does not exist; the level refers to it anyway");
      level_.pending.push_back({int(level_.images.size()), p, name_ + ": " + where});
      level_.fileImages[p] = int(level_.images.size());
    }
  } else {
    int v = index(im, "bufferView", "bufferViews", where);
    if (v < 0) fail(where + ": neither uri nor bufferView");
    out["bufferView"] = bufferView(v);
  }
  level_.images.push_back(std::move(out));
  return images_[i] = int(level_.images.size()) - 1;
}

int BlockImporter::sampler(int i) {
  if (auto it = samplers_.find(i); it != samplers_.end()) return it->second;
  level_.samplers.push_back(element("samplers", i));  // filters and wraps only: nothing to remap
  return samplers_[i] = int(level_.samplers.size()) - 1;
}

int BlockImporter::texture(int i) {
  if (auto it = textures_.find(i); it != textures_.end()) return it->second;
  const json& t = element("textures", i);
  const std::string where = "texture " + std::to_string(i);
  json out = t;
  if (int s = index(t, "sampler", "samplers", where); s >= 0) out["sampler"] = sampler(s);
  if (int s = index(t, "source", "images", where); s >= 0) out["source"] = image(s);
  // Image-format extensions (KHR_texture_basisu, EXT_texture_webp, EXT_texture_avif, MSFT_texture_dds)
  // name their image in "source".
  if (json* ext = out.contains("extensions") ? &out["extensions"] : nullptr; ext && ext->is_object())
    for (auto it = ext->begin(); it != ext->end(); ++it)
      if (int s = index(*it, "source", "images", where + " " + it.key()); s >= 0) (*it)["source"] = image(s);
  level_.textures.push_back(std::move(out));
  return textures_[i] = int(level_.textures.size()) - 1;
}

// Texture references in a material: every textureInfo of the core spec and of the KHR_materials_*
// extensions is a member named "...Texture" holding an "index" (baseColorTexture, normalTexture,
// clearcoatTexture, sheenColorTexture, specularGlossinessTexture, ...).
void BlockImporter::remapTextureInfos(json& j, const std::string& where) {
  if (!j.is_object()) return;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "extras" || !it->is_object()) continue;
    const std::string& k = it.key();
    if (k.size() > 7 && k.compare(k.size() - 7, 7, "Texture") == 0 && it->contains("index")) {
      int t = index(*it, "index", "textures", where + " " + k);
      (*it)["index"] = texture(t);
    }
    remapTextureInfos(*it, where);
  }
}

int BlockImporter::materialSlot(int material) {
  if (auto it = slots_.find(material); it != slots_.end()) return it->second;
  json out;
  std::optional<json> transform;
  if (material < 0) {
    out = {{"name", "default"}};  // the spec's default material (5.19), plus the map
  } else {
    const json& src = element("materials", material);
    transform = uvTransformFor(src, block_.uvSet);
    out = src;
    out.erase("occlusionTexture");  // replaced by the instance's map
    remapTextureInfos(out, "material " + std::to_string(material));
    if (!out.contains("name") || !out["name"].is_string()) out["name"] = "material" + std::to_string(material);
  }
  json occlusion = {{"index", -1}, {"texCoord", block_.uvSet}};
  if (transform) occlusion["extensions"]["KHR_texture_transform"] = *transform;
  out["occlusionTexture"] = std::move(occlusion);
  t_.materials.push_back(std::move(out));
  return slots_[material] = int(t_.materials.size()) - 1;
}

// The template mesh for block mesh i: its triangle primitives with accessors remapped; -1 when it has
// none (POINTS and LINES are not baked, so they get no AO map either).
int BlockImporter::mesh(int i) {
  if (auto it = meshes_.find(i); it != meshes_.end()) return it->second;
  const json& m = element("meshes", i);
  std::string where = "mesh " + std::to_string(i);
  if (const json* n = member(m, "name"); n && n->is_string()) where += " \"" + n->get<std::string>() + "\"";
  const json* prims = member(m, "primitives");
  if (!prims || !prims->is_array()) fail(where + ": primitives missing");
  BlockTemplate::Mesh out;
  json outPrims = json::array();
  const std::string uv = "TEXCOORD_" + std::to_string(block_.uvSet);
  for (size_t p = 0; p < prims->size(); ++p) {
    const json& prim = (*prims)[p];
    const std::string pw = where + " primitive " + std::to_string(p);
    if (!prim.is_object()) fail(pw + ": not an object");
    int mode = integerOr(prim, "mode", 4);
    if (mode < 4) {  // POINTS, LINES, LINE_LOOP, LINE_STRIP
      drop("POINTS and LINES primitives");
      continue;
    }
    const json* attrs = member(prim, "attributes");
    if (!attrs || !attrs->is_object()) fail(pw + ": attributes missing");
    if (!attrs->contains(uv)) fail(pw + ": " + uv + " missing (the block's AO maps are laid out on it)");
    json q = {{"attributes", json::object()}};
    for (auto it = attrs->begin(); it != attrs->end(); ++it) {
      const std::string& k = it.key();
      if (k.rfind("JOINTS_", 0) == 0 || k.rfind("WEIGHTS_", 0) == 0) {
        drop(kDroppedSkins);
        continue;
      }
      q["attributes"][k] = accessor(index(*attrs, k.c_str(), "accessors", pw + " attribute"), kVertexData);
    }
    if (int a = index(prim, "indices", "accessors", pw); a >= 0) q["indices"] = accessor(a, kIndexData);
    if (mode != 4) q["mode"] = mode;
    // Morph targets stay (the bake applied them at their default weights, and so do viewers).
    if (const json* targets = member(prim, "targets")) {
      if (!targets->is_array()) fail(pw + ": targets is not an array");
      json outTargets = json::array();
      for (size_t t = 0; t < targets->size(); ++t) {
        const json& target = (*targets)[t];
        if (!target.is_object()) fail(pw + ": morph target " + std::to_string(t) + " is not an object");
        json o = json::object();
        for (auto it = target.begin(); it != target.end(); ++it)
          o[it.key()] = accessor(index(target, it.key().c_str(), "accessors", pw + " morph target " + std::to_string(t)), kVertexData);
        outTargets.push_back(std::move(o));
      }
      q["targets"] = std::move(outTargets);
    }
    if (const json* ext = member(prim, "extensions"); ext && ext->is_object())
      for (auto it = ext->begin(); it != ext->end(); ++it) drop("primitive extension " + it.key());
    if (const json* x = member(prim, "extras")) q["extras"] = *x;
    out.slots.push_back(materialSlot(index(prim, "material", "materials", pw)));
    outPrims.push_back(std::move(q));
  }
  int result = -1;
  if (!outPrims.empty()) {
    out.j = json::object();
    for (const char* k : {"name", "extras"})
      if (const json* v = member(m, k)) out.j[k] = *v;
    if (const json* w = member(m, "weights"); w && outPrims[0].contains("targets")) out.j["weights"] = *w;
    out.j["primitives"] = std::move(outPrims);
    t_.meshes.push_back(std::move(out));
    result = int(t_.meshes.size()) - 1;
  }
  return meshes_[i] = result;
}

int BlockImporter::copyNode(int i, std::vector<char>& onPath, int depth) {
  if (onPath[i]) fail("node " + std::to_string(i) + " is its own ancestor");
  if (depth > kMaxNodeDepth) fail("node " + std::to_string(i) + ": the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth));
  onPath[i] = 1;
  const json& n = element("nodes", i);
  const std::string where = "node " + std::to_string(i);
  BlockTemplate::Node out;
  for (const char* k : {"name", "matrix", "translation", "rotation", "scale", "extras"})
    if (const json* v = member(n, k)) out.j[k] = *v;
  if (member(n, "camera")) drop("cameras");
  if (member(n, "skin")) drop(kDroppedSkins);
  if (int m = index(n, "mesh", "meshes", where); m >= 0) out.mesh = mesh(m);
  // A node's morph weights override its mesh's (they need the mesh).
  if (const json* w = member(n, "weights"); w && out.mesh >= 0 && t_.meshes[out.mesh].j["primitives"][0].contains("targets"))
    out.j["weights"] = *w;
  if (const json* ext = member(n, "extensions"); ext && ext->is_object()) {
    for (auto it = ext->begin(); it != ext->end(); ++it) {
      if (it.key() == "EXT_mesh_gpu_instancing" && out.mesh >= 0) {
        json e = *it;
        const json* attrs = member(*it, "attributes");
        if (!attrs || !attrs->is_object()) fail(where + ": EXT_mesh_gpu_instancing without attributes");
        for (auto a = attrs->begin(); a != attrs->end(); ++a)
          e["attributes"][a.key()] =
              accessor(index(*attrs, a.key().c_str(), "accessors", where + " EXT_mesh_gpu_instancing"), kOtherData);
        out.j["extensions"]["EXT_mesh_gpu_instancing"] = std::move(e);
      } else if (it.key() == "KHR_lights_punctual") {
        drop("KHR_lights_punctual lights");
      } else if (it.key() != "EXT_mesh_gpu_instancing") {
        drop("node extension " + it.key());
      }
    }
  }
  const int self = int(t_.nodes.size());
  t_.nodes.push_back(std::move(out));
  if (const json* children = member(n, "children"); children && children->is_array()) {
    for (size_t c = 0; c < children->size(); ++c) {
      const json& v = (*children)[c];
      if (!v.is_number_integer() || v.get<int64_t>() < 0 || uint64_t(v.get<int64_t>()) >= count("nodes"))
        fail(where + ": child " + v.dump() + " is not a node");
      int copy = copyNode(int(v.get<int64_t>()), onPath, depth + 1);
      if (copy >= 0) t_.nodes[self].children.push_back(copy);
    }
  }
  onPath[i] = 0;
  // A node left with nothing to draw (a camera's or a light's, once those are dropped) is left out
  // (the validator lists empty nodes). Its descendants were left out too, so it is the last one added.
  if (t_.nodes[self].mesh < 0 && t_.nodes[self].children.empty()) {
    t_.nodes.pop_back();
    return -1;
  }
  return self;
}

BlockTemplate BlockImporter::run() {
  load();
  // The default scene, else scene 0, else every root node: the reader's choice (gltf_reader.cpp).
  std::vector<int> roots;
  int scene = integerOr(j_, "scene", -1);
  if (scene >= int(count("scenes"))) fail("scene " + std::to_string(scene) + " does not exist");
  if (scene < 0 && count("scenes") > 0) scene = 0;
  if (scene >= 0) {
    const json& s = element("scenes", scene);
    if (const json* nodes = member(s, "nodes"); nodes && nodes->is_array())
      for (const auto& v : *nodes) {
        if (!v.is_number_integer() || v.get<int64_t>() < 0 || uint64_t(v.get<int64_t>()) >= count("nodes"))
          fail("scene " + std::to_string(scene) + ": node " + v.dump() + " does not exist");
        roots.push_back(int(v.get<int64_t>()));
      }
  } else {
    std::vector<char> isChild(count("nodes"), 0);
    for (size_t i = 0; i < count("nodes"); ++i)
      if (const json* c = member(element("nodes", int(i)), "children"); c && c->is_array())
        for (const auto& v : *c)
          if (v.is_number_integer() && v.get<int64_t>() >= 0 && uint64_t(v.get<int64_t>()) < isChild.size()) isChild[v.get<size_t>()] = 1;
    for (size_t i = 0; i < isChild.size(); ++i)
      if (!isChild[i]) roots.push_back(int(i));
  }
  std::vector<char> onPath(count("nodes"), 0);
  for (int r : roots)
    if (int copy = copyNode(r, onPath, 0); copy >= 0) t_.roots.push_back(copy);
  if (t_.meshes.empty()) fail("the default scene has no triangle primitives");

  if (count("animations")) drop("animations");
  if (count("skins")) drop(kDroppedSkins);
  if (count("cameras")) drop("cameras");
  if (const json* ext = member(j_, "extensions"); ext && ext->is_object())
    for (auto it = ext->begin(); it != ext->end(); ++it)
      drop(it.key() == "KHR_lights_punctual" ? "KHR_lights_punctual lights" : it.key());
  if (!dropped_.empty()) {
    std::string list;
    for (const auto& d : dropped_) list += (list.empty() ? "" : ", ") + d;
    level_.warnings.push_back(name_ + ": dropped " + list + " (level.gltf carries the static geometry and materials)");
  }
  return std::move(t_);
}

}  // namespace

bool isGlbTarget(const fs::path& target) {
  std::string ext = pathString(target.extension());
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".glb";
}

namespace {
LevelGltfReport writeLevel(Level level, json sceneNodes, const fs::path& target, const json& aobakeExtras);
}

LevelGltfReport writeLevelGltf(const fs::path& target, const std::vector<LevelGltfBlock>& blocks,
                               const std::vector<LevelGltfInstance>& instances, const json& aobakeExtras) {
  return writeLevelGltfs({target}, blocks, instances, aobakeExtras).at(0);
}

std::vector<LevelGltfReport> writeLevelGltfs(const std::vector<fs::path>& targets, const std::vector<LevelGltfBlock>& blocks,
                                             const std::vector<LevelGltfInstance>& instances, const json& aobakeExtras) {
  for (const fs::path& target : targets)
    if (target.filename().empty()) throw OutputError(pathString(target) + ": not a file name");
  Level level;

  // Instances first (cheap checks before any block is read): block index, transform, map file.
  auto where = [&](size_t i) { return "instance " + std::to_string(i) + " \"" + instances[i].name + "\""; };
  std::map<fs::path, std::string> mapKinds;  // absolute map path -> "png" / "jpeg"
  std::vector<char> used(blocks.size(), 0);
  for (size_t i = 0; i < instances.size(); ++i) {
    const auto& inst = instances[i];
    if (inst.block < 0 || size_t(inst.block) >= blocks.size())
      throw InputError(where(i) + ": block " + std::to_string(inst.block) + " does not exist (" + std::to_string(blocks.size()) + " blocks)");
    used[inst.block] = 1;
    const glm::dmat4& m = inst.transform;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(m[c][r])) throw InputError(where(i) + ": the transform is not finite");
    if (m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1)
      throw InputError(where(i) + ": the transform is not affine (its last row is not 0 0 0 1)");
    glm::dmat3 a(m);
    if (!(std::abs(glm::determinant(a)) > 1e-12 * glm::length(a[0]) * glm::length(a[1]) * glm::length(a[2])))
      throw InputError(where(i) + ": the transform is singular");
    if (inst.map.empty()) throw InputError(where(i) + ": no AO map given");
    fs::path abs = absoluteNormal(inst.map);
    if (!mapKinds.count(abs)) {
      std::error_code ec;
      if (!fs::is_regular_file(abs, ec))
        throw InputError(where(i) + ": AO map " + pathString(inst.map) +
                         " does not exist (a viewer would silently show the instance without AO)");
      std::string kind = imageKind(abs);
      if (kind.empty()) throw InputError(where(i) + ": AO map " + pathString(inst.map) + " is not a PNG or JPEG file");
      mapKinds[abs] = kind;
    }
  }

  // Blocks that instances use, each read once.
  std::vector<std::optional<BlockTemplate>> templates(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b)
    if (used[b]) templates[b] = BlockImporter(blocks[b], level).run();

  // The maps: one image and texture per distinct file, with one sampler for all. (A map that is also a
  // block's texture file gets an image of its own: the file is still loaded once by viewers that cache
  // by URI, and the count below stays an upper bound.)
  std::map<fs::path, int> mapTextures;
  int aoSampler = -1;
  auto mapTexture = [&](const fs::path& abs) {
    if (auto it = mapTextures.find(abs); it != mapTextures.end()) return it->second;
    if (aoSampler < 0) {
      level.samplers.push_back({{"magFilter", kLinear}, {"minFilter", kLinearMipmapLinear},
                                {"wrapS", kClampToEdge}, {"wrapT", kClampToEdge}});
      aoSampler = int(level.samplers.size()) - 1;
    }
    level.pending.push_back({int(level.images.size()), abs, ""});
    level.images.push_back({{"mimeType", "image/" + mapKinds.at(abs)}, {"name", pathString(abs.filename())}});
    level.textures.push_back({{"sampler", aoSampler}, {"source", int(level.images.size()) - 1}});
    return mapTextures[abs] = int(level.textures.size()) - 1;
  };

  // Per instance: materials, meshes, nodes.
  json sceneNodes = json::array();
  for (size_t i = 0; i < instances.size(); ++i) {
    const auto& inst = instances[i];
    const BlockTemplate& t = *templates[inst.block];
    const int tex = mapTexture(absoluteNormal(inst.map));
    std::vector<int> materials(t.materials.size());
    for (size_t s = 0; s < t.materials.size(); ++s) {
      json mat = t.materials[s];
      mat["occlusionTexture"]["index"] = tex;
      mat["name"] = inst.name + "/" + mat["name"].get<std::string>();
      level.materials.push_back(std::move(mat));
      materials[s] = int(level.materials.size()) - 1;
    }
    std::vector<int> meshes(t.meshes.size());
    for (size_t m = 0; m < t.meshes.size(); ++m) {
      json mesh = t.meshes[m].j;
      for (size_t p = 0; p < t.meshes[m].slots.size(); ++p) mesh["primitives"][p]["material"] = materials[t.meshes[m].slots[p]];
      level.meshes.push_back(std::move(mesh));
      meshes[m] = int(level.meshes.size()) - 1;
    }
    InstanceNodes top = instanceNodes(inst.transform);
    json outer = std::move(top.outer);
    if (!inst.name.empty()) outer["name"] = inst.name;
    sceneNodes.push_back(level.nodes.size());
    level.nodes.push_back(std::move(outer));
    size_t parent = level.nodes.size() - 1;
    if (top.inner) {
      json inner = std::move(*top.inner);
      inner["name"] = inst.name + "/shear";
      level.nodes[parent]["children"] = json::array({level.nodes.size()});
      level.nodes.push_back(std::move(inner));
      parent = level.nodes.size() - 1;
    }
    const size_t base = level.nodes.size();
    for (const auto& n : t.nodes) {
      json node = n.j;
      if (n.mesh >= 0) node["mesh"] = meshes[n.mesh];
      if (!n.children.empty()) {
        json c = json::array();
        for (int k : n.children) c.push_back(base + k);
        node["children"] = std::move(c);
      }
      level.nodes.push_back(std::move(node));
    }
    json roots = json::array();
    for (int r : t.roots) roots.push_back(base + r);
    if (!roots.empty()) level.nodes[parent]["children"] = std::move(roots);
  }

  std::vector<LevelGltfReport> reports;
  for (size_t k = 0; k < targets.size(); ++k) {
    const bool last = k + 1 == targets.size();
    reports.push_back(last ? writeLevel(std::move(level), std::move(sceneNodes), targets[k], aobakeExtras)
                           : writeLevel(level, sceneNodes, targets[k], aobakeExtras));
  }
  return reports;
}

namespace {
// One target: its images resolved, the document written.
LevelGltfReport writeLevel(Level level, json sceneNodes, const fs::path& target, const json& aobakeExtras) {
  level.resolveImages(target);
  const fs::path binPath = target.parent_path() / fs::u8path(pathString(target.stem()) + ".bin");
  const size_t imageFiles = level.externalImageFiles;
  if (imageFiles > kManyImageFiles)
    level.warnings.push_back(
        pathString(target.filename()) + " references " + std::to_string(imageFiles) +
        " separate image files: three.js (r187) in Chromium fails to load more than about 1300 of one glTF "
        "(net::ERR_INSUFFICIENT_RESOURCES) and then shows instances without AO; level.glb (aobake assemble --glb) "
        "embeds them");

  level.setViewTargets();

  // The document. glTF arrays must not be empty (minItems 1), so empty ones are left out.
  json root;
  root["asset"] = {{"version", "2.0"}, {"generator", "aobake"}};
  if (aobakeExtras.is_object() && !aobakeExtras.empty()) root["asset"]["extras"] = {{"aobake", aobakeExtras}};
  root["scene"] = 0;
  json scene = {{"name", pathString(target.stem())}};
  if (!sceneNodes.empty()) scene["nodes"] = std::move(sceneNodes);
  root["scenes"] = json::array({std::move(scene)});
  auto put = [&](const char* key, json& a) {
    if (!a.empty()) root[key] = std::move(a);
  };
  LevelGltfReport report;
  report.nodes = level.nodes.size(), report.meshes = level.meshes.size();
  report.materials = level.materials.size(), report.images = level.images.size();
  put("nodes", level.nodes), put("meshes", level.meshes), put("materials", level.materials);
  put("textures", level.textures), put("images", level.images), put("samplers", level.samplers);
  put("accessors", level.accessors), put("bufferViews", level.bufferViews);
  while (level.bin.size() % 4) level.bin.push_back(0);  // GLB-style padding; harmless for .gltf
  if (!level.bin.empty()) {
    json buffer = {{"byteLength", level.bin.size()}};
    if (!level.embed) buffer["uri"] = fileUriReference(binPath.filename());  // a GLB's buffer 0 is its BIN chunk
    root["buffers"] = json::array({std::move(buffer)});
  }
  std::set<std::string> usedExt = level.declaredUsed;
  collectExtensions(root, usedExt);
  if (!usedExt.empty()) root["extensionsUsed"] = usedExt;
  json required = json::array();
  for (const auto& e : level.blockRequired)
    if (usedExt.count(e)) required.push_back(e);
  if (!required.empty()) root["extensionsRequired"] = std::move(required);

  // nlohmann writes doubles in their shortest round-trip form: full precision (translations of 1e6
  // keep their millimetres and far below).
  const std::string text = root.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  std::error_code ec;
  fs::create_directories(level.outDir, ec);
  if (ec) throw OutputError(pathString(level.outDir) + ": cannot create the output folder: " + ec.message());
  if (level.embed) {
    std::vector<uint8_t> glb;
    try {
      glb = makeGlb(text, level.bin);
    } catch (const OutputError& e) {
      throw OutputError(pathString(target) + ": " + e.what() + "; write level.gltf (--gltf) instead");
    }
    level.bin = {};  // its bytes are in the GLB now
    writeBytesAtomically(target, glb.data(), glb.size());
  } else {
    // The copies and the .bin first, so that a finished .gltf never points at a missing file.
    if (!level.copies.empty()) {
      fs::create_directories(level.outDir / "textures", ec);
      if (ec) throw OutputError(pathString(level.outDir / "textures") + ": cannot create the folder: " + ec.message());
    }
    for (const auto& [copy, bytes] : level.copies) writeBytesAtomically(level.outDir / copy, bytes.data(), bytes.size());
    writeBytesAtomically(binPath, level.bin.data(), level.bin.size());
    writeTextAtomically(target, text);
  }
  report.copiedImages = level.copies.size();
  report.warnings = std::move(level.warnings);
  return report;
}
}  // namespace

}  // namespace aobake
