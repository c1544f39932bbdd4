// Lightmap UVs (bake/uv_unwrap.h, formats/gltf_uv_writer.h) and the UV-usability measures
// (bake/uv_quality.h): on the Kenney starter-kit pieces (skipped when ../shared/assets is absent) and on
// generated blocks (box, L-shaped wall, arch, cylinder, sphere, staircase, a wall with a window), the new
// set has no overlapping texels, no zero-area UV triangle, >= 2G+1 texels between charts, >= 50 %
// utilization on the box-like pieces, byte-identical output from two runs, and the original attributes
// and materials untouched; an unwrapped block bakes the analytic cases of the map bake.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>

#include <nlohmann/json.hpp>

#include "bake/trace/ao_bake.h"
#include "bake/runtime/errors.h"
#include "bake/trace/gutter.h"
#include "bake/trace/ray_scene.h"
#include "bake/trace/texel_raster.h"
#include "bake/trace/uv_quality.h"
#include "bake/uv/uv_unwrap.h"
#include "cli_runner.h"
#include "formats/file_util.h"
#include "formats/gltf_reader.h"
#include "formats/gltf_uv_writer.h"
#include "formats/gltf_writer.h"
#include "gltf_fixtures.h"
#include "mesh_builders.h"

using namespace aobake;
using namespace aobake::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ---------------------------------------------------------------------------------------------------
// Builders (block space, +y up, counter-clockwise = front).

// Ear clipping of a simple counter-clockwise polygon.
std::vector<glm::uvec3> triangulate(const std::vector<glm::vec2>& poly) {
  std::vector<uint32_t> idx(poly.size());
  std::iota(idx.begin(), idx.end(), 0u);
  std::vector<glm::uvec3> out;
  auto cross = [](glm::vec2 a, glm::vec2 b, glm::vec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); };
  while (idx.size() > 3) {
    bool cut = false;
    for (size_t i = 0; i < idx.size() && !cut; ++i) {
      uint32_t a = idx[(i + idx.size() - 1) % idx.size()], b = idx[i], c = idx[(i + 1) % idx.size()];
      if (cross(poly[a], poly[b], poly[c]) <= 0) continue;
      bool inside = false;
      for (uint32_t p : idx) {
        if (p == a || p == b || p == c) continue;
        if (cross(poly[a], poly[b], poly[p]) >= 0 && cross(poly[b], poly[c], poly[p]) >= 0 &&
            cross(poly[c], poly[a], poly[p]) >= 0)
          inside = true;
      }
      if (inside) continue;
      out.emplace_back(a, b, c);
      idx.erase(idx.begin() + long(i));
      cut = true;
    }
    if (!cut) break;  // not simple: give up (the builders only pass simple polygons)
  }
  if (idx.size() == 3) out.emplace_back(idx[0], idx[1], idx[2]);
  return out;
}

// A flat polygon face: 2D points p map to origin + p.x * U + p.y * V (front = cross(U, V)).
void addPolygon(BlockMesh& m, const std::vector<glm::vec2>& poly, glm::vec3 origin, glm::vec3 U, glm::vec3 V,
                bool flip = false) {
  uint32_t src = addSource(m);
  glm::vec3 n = glm::normalize(glm::cross(U, V)) * (flip ? -1.0f : 1.0f);
  uint32_t base = uint32_t(m.positions.size());
  for (const auto& p : poly) {
    m.positions.push_back(origin + p.x * U + p.y * V);
    m.normals.push_back(n);
    m.uvs.emplace_back(0, 0);
  }
  for (auto t : triangulate(poly)) {
    if (flip) std::swap(t.y, t.z);
    m.triangles.push_back(t + glm::uvec3(base));
    m.triSource.push_back(src);
  }
}

// A prism: the counter-clockwise polygon (in the U, V plane) extruded by `depth` along W = cross(U, V).
// Hard edges (flat faces, own vertices), as modular kits model them.
void addPrism(BlockMesh& m, const std::vector<glm::vec2>& poly, glm::vec3 origin, glm::vec3 U, glm::vec3 V, float depth) {
  glm::vec3 W = glm::normalize(glm::cross(U, V)) * depth;
  addPolygon(m, poly, origin + W, U, V);          // faces +W
  addPolygon(m, poly, origin, U, V, /*flip=*/true);  // faces -W
  for (size_t i = 0; i < poly.size(); ++i) {
    glm::vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    glm::vec3 A = origin + a.x * U + a.y * V, B = origin + b.x * U + b.y * V;
    addQuad(m, A, B - A, W);
  }
}

std::vector<glm::vec2> archOutline(float halfWidth, float height, float r, int seg) {
  std::vector<glm::vec2> p = {{-halfWidth, 0}, {-r, 0}};
  for (int i = 1; i < seg; ++i) {
    float th = float(M_PI) * (1.0f - float(i) / seg);
    p.emplace_back(r * std::cos(th), r * std::sin(th));
  }
  p.insert(p.end(), {{r, 0}, {halfWidth, 0}, {halfWidth, height}, {-halfWidth, height}});
  return p;
}

// A closed cylinder around +y: smooth side (shared vertices), flat caps.
void addCylinder(BlockMesh& m, glm::vec3 c, float r, float h, int seg) {
  uint32_t src = addSource(m);
  uint32_t base = uint32_t(m.positions.size());
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i < seg; ++i) {
      float ph = 2.0f * float(M_PI) * i / seg;
      glm::vec3 n(std::cos(ph), 0, -std::sin(ph));
      m.positions.push_back(c + r * n + glm::vec3(0, j * h, 0));
      m.normals.push_back(n);
      m.uvs.emplace_back(0, 0);
    }
  for (int i = 0; i < seg; ++i) {
    uint32_t a = base + i, b = base + (i + 1) % seg, cc = a + seg, d = b + seg;
    m.triangles.emplace_back(a, b, d), m.triSource.push_back(src);
    m.triangles.emplace_back(a, d, cc), m.triSource.push_back(src);
  }
  std::vector<glm::vec2> disk;
  for (int i = 0; i < seg; ++i) {
    float ph = 2.0f * float(M_PI) * i / seg;
    disk.emplace_back(r * std::cos(ph), r * std::sin(ph));
  }
  addPolygon(m, disk, c + glm::vec3(0, h, 0), {1, 0, 0}, {0, 0, -1});       // top, faces +y
  addPolygon(m, disk, c, {1, 0, 0}, {0, 0, -1}, /*flip=*/true);            // bottom, faces -y
}

// A square wall (2 x 2, 0.25 thick) with a square window (0.8 x 0.8) through it.
void addWallWithWindow(BlockMesh& m) {
  const float o = 1.0f, in = 0.4f, d = 0.25f;
  glm::vec2 O[4] = {{-o, -o}, {o, -o}, {o, o}, {-o, o}}, I[4] = {{-in, -in}, {in, -in}, {in, in}, {-in, in}};
  for (int side = 0; side < 2; ++side) {
    uint32_t src = addSource(m);
    float z = side ? 0.0f : d;
    glm::vec3 n(0, 0, side ? -1.0f : 1.0f);
    uint32_t base = uint32_t(m.positions.size());
    for (int i = 0; i < 4; ++i) m.positions.emplace_back(O[i].x, O[i].y + o, z), m.normals.push_back(n), m.uvs.emplace_back(0, 0);
    for (int i = 0; i < 4; ++i) m.positions.emplace_back(I[i].x, I[i].y + o, z), m.normals.push_back(n), m.uvs.emplace_back(0, 0);
    for (uint32_t i = 0; i < 4; ++i) {
      uint32_t j = (i + 1) % 4;
      glm::uvec3 t1(base + i, base + j, base + 4 + j), t2(base + i, base + 4 + j, base + 4 + i);
      if (side) std::swap(t1.y, t1.z), std::swap(t2.y, t2.z);
      m.triangles.push_back(t1), m.triSource.push_back(src);
      m.triangles.push_back(t2), m.triSource.push_back(src);
    }
  }
  const glm::vec3 W(0, 0, d);
  for (int i = 0; i < 4; ++i) {
    glm::vec2 a = O[i], b = O[(i + 1) % 4];
    glm::vec3 A(a.x, a.y + o, 0), B(b.x, b.y + o, 0);
    addQuad(m, A, B - A, W);  // outer sides face out
    glm::vec2 c = I[(i + 1) % 4], e = I[i];
    glm::vec3 C(c.x, c.y + o, 0), E(e.x, e.y + o, 0);
    addQuad(m, C, E - C, W);  // window reveals face into the hole
  }
}

std::vector<glm::vec2> stairProfile(int n, float d, float h) {
  std::vector<glm::vec2> p = {{0, 0}, {n * d, 0}};
  for (int k = n; k >= 1; --k) p.emplace_back(k * d, k * h), p.emplace_back((k - 1) * d, k * h);
  return p;  // ends at (0, h)
}

struct Generated {
  std::string name;
  BlockMesh mesh;
  bool boxLike;
  bool withUv;
};

std::vector<Generated> generatedBlocks() {
  std::vector<Generated> out;
  {
    Generated g{"box", {}, true, true};
    addBox(g.mesh, {-1, 0, -1}, {1, 2, 1}, false);  // with the builder's UVs: the new set is TEXCOORD_1
    out.push_back(std::move(g));
  }
  {
    Generated g{"lwall", {}, true, false};
    // L-shaped footprint (in x, z; counter-clockwise seen from +y) 2.5 m high.
    std::vector<glm::vec2> L = {{0, 0}, {3, 0}, {3, 0.25f}, {0.25f, 0.25f}, {0.25f, 2}, {0, 2}};
    // U = x, V = -z so that cross(U, V) = +y.
    std::vector<glm::vec2> plan;
    for (auto p : L) plan.emplace_back(p.x, p.y);
    addPrism(g.mesh, plan, {0, 0, 0}, {1, 0, 0}, {0, 0, -1}, 2.5f);
    out.push_back(std::move(g));
  }
  {
    Generated g{"arch", {}, true, false};
    addPrism(g.mesh, archOutline(1.5f, 2.5f, 1.0f, 16), {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.5f);
    out.push_back(std::move(g));
  }
  {
    Generated g{"cylinder", {}, false, false};
    addCylinder(g.mesh, {0, 0, 0}, 0.5f, 2.0f, 32);
    out.push_back(std::move(g));
  }
  {
    Generated g{"sphere", {}, false, true};
    addSphere(g.mesh, {0, 1, 0}, 1.0f, 48, 24);
    out.push_back(std::move(g));
  }
  {
    Generated g{"stairs", {}, true, false};
    // Profile in (z, y), extruded along -x (U = z, V = y).
    addPrism(g.mesh, stairProfile(5, 0.3f, 0.2f), {1, 0, 0}, {0, 0, 1}, {0, 1, 0}, 2.0f);
    out.push_back(std::move(g));
  }
  {
    Generated g{"window", {}, true, false};
    addWallWithWindow(g.mesh);
    out.push_back(std::move(g));
  }
  for (auto& g : out)
    if (!g.withUv) g.mesh.uvs.clear();
  return out;
}

// ---------------------------------------------------------------------------------------------------
// Checks.

json glbJson(const fs::path& p) {
  std::vector<uint8_t> b = readFileBytes(p);
  uint32_t len;
  std::memcpy(&len, b.data() + 12, 4);
  return json::parse(std::string(reinterpret_cast<const char*>(b.data()) + 20, len));
}

struct LayoutCheck {
  size_t charts = 0;
  int minGap = INT32_MAX;  // Chebyshev texels between covered texels of different charts (up to 4G)
  double utilization = 0;
};

// The new set of `m` at R x R: no overlap, no zero-area triangle, charts >= 2G+1 texels apart.
LayoutCheck checkLayout(const BlockMesh& m, int R, int G, const std::string& what) {
  LayoutCheck out;
  TexelRasterOptions ro;
  ro.width = ro.height = R;
  TexelMap all = rasterizeTexels(m, ro);
  EXPECT_EQ(all.overlapTexels, 0u) << what;
  EXPECT_EQ(all.zeroAreaUvTriangles, 0u) << what;
  EXPECT_EQ(all.outsideUvTriangles, 0u) << what;
  out.utilization = double(all.coveredTexels) / double(all.texels());
  size_t nearEdge = 0;  // covered texels closer than G to the map's edge
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x)
      if (all.covered[size_t(y) * R + x] && (x < G || y < G || x >= R - G || y >= R - G)) ++nearEdge;
  EXPECT_EQ(nearEdge, 0u) << what;
  // Charts: triangles joined by an exactly shared UV value.
  std::vector<uint32_t> parent(m.triangles.size());
  std::iota(parent.begin(), parent.end(), 0u);
  std::function<uint32_t(uint32_t)> find = [&](uint32_t x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  std::map<std::pair<float, float>, uint32_t> owner;
  for (uint32_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      glm::vec2 u = m.uvs[m.triangles[t][k]];
      auto [it, fresh] = owner.try_emplace({u.x, u.y}, t);
      if (!fresh) parent[find(t)] = find(it->second);
    }
  std::map<uint32_t, std::vector<uint32_t>> charts;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) charts[find(t)].push_back(t);
  out.charts = charts.size();
  std::vector<int32_t> label(size_t(R) * R, -1);
  int32_t id = 0;
  for (const auto& [root, tris] : charts) {
    BlockMesh c = m;
    c.triangles.clear(), c.triSource.clear();
    for (uint32_t t : tris) c.triangles.push_back(m.triangles[t]), c.triSource.push_back(m.triSource[t]);
    TexelMap tm = rasterizeTexels(c, ro);
    for (size_t i = 0; i < tm.covered.size(); ++i)
      if (tm.covered[i]) {
        EXPECT_EQ(label[i], -1) << what << ": texel " << i << " covered by two charts";
        label[i] = id;
      }
    ++id;
  }
  const int W = 4 * G;
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      int32_t a = label[size_t(y) * R + x];
      if (a < 0) continue;
      for (int dy = -W; dy <= W; ++dy)
        for (int dx = -W; dx <= W; ++dx) {
          int X = x + dx, Y = y + dy;
          if (X < 0 || Y < 0 || X >= R || Y >= R) continue;
          int32_t b = label[size_t(Y) * R + X];
          if (b >= 0 && b != a) out.minGap = std::min(out.minGap, std::max(std::abs(dx), std::abs(dy)));
        }
    }
  EXPECT_GE(out.minGap, 2 * G + 1) << what;
  return out;
}

json glbJsonOrText(const fs::path& p) {
  std::vector<uint8_t> b = readFileBytes(p);
  if (b.size() >= 4 && std::memcmp(b.data(), "glTF", 4) == 0) return glbJson(p);
  return json::parse(std::string(b.begin(), b.end()));
}

// The Khronos validator's summary of `file` (tests/validate_gltf.js), or null when it is not installed
// (scripts/install_validator.sh).
json validate(const fs::path& file) {
  fs::path src = AOBAKE_SOURCE_DIR;
  if (!fs::is_directory(src / "build" / "npm" / "node_modules" / "gltf-validator")) return nullptr;
  if (std::system("command -v node >/dev/null 2>&1") != 0) return nullptr;
  fs::path out = file.parent_path() / (file.stem().string() + ".validation.json");
  std::string cmd = "node '" + (src / "tests" / "validate_gltf.js").string() + "' '" + file.string() + "' > '" +
                    out.string() + "'";
  int status = std::system(cmd.c_str());
  json r = json::parse(readAll(out), nullptr, false);
  EXPECT_FALSE(r.is_discarded()) << "validate_gltf.js status " << status;
  return r.is_discarded() ? json(nullptr) : r;
}

void expectValid(const fs::path& file) {
  json r = validate(file);
  if (r.is_null()) {
    std::printf("note: the glTF validator is not installed (scripts/install_validator.sh); %s not validated\n",
                file.filename().string().c_str());
    return;
  }
  std::string issues;
  for (const auto& m : r["issues"])
    if (m["severity"].get<int>() <= 1) issues += " " + m["code"].get<std::string>() + " at " + m["pointer"].get<std::string>();
  EXPECT_EQ(r["numErrors"], 0) << file << ":" << issues;
  EXPECT_EQ(r["numWarnings"], 0) << file << ":" << issues;
}

bool sameBytes(const fs::path& a, const fs::path& b) { return readFileBytes(a) == readFileBytes(b); }

// Every corner of the original keeps its position, normal and (when it had one) TEXCOORD_0.
void expectOriginalKept(const fs::path& in, const fs::path& out, bool hadUv) {
  GltfLoadOptions lo;
  lo.uvSet = hadUv ? 0 : -1;
  lo.requireUv = hadUv;
  GltfLoadResult a = loadGltf(in, lo), b = loadGltf(out, lo);
  ASSERT_EQ(a.mesh.triangles.size(), b.mesh.triangles.size());
  for (size_t t = 0; t < a.mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t va = a.mesh.triangles[t][k], vb = b.mesh.triangles[t][k];
      ASSERT_EQ(a.mesh.positions[va], b.mesh.positions[vb]) << "triangle " << t;
      ASSERT_EQ(a.mesh.normals[va], b.mesh.normals[vb]) << "triangle " << t;
      if (hadUv) {
        ASSERT_EQ(a.mesh.uvs[va], b.mesh.uvs[vb]) << "triangle " << t;
      }
    }
}

// Unwraps `in` twice, checks everything, returns the report.
UnwrapReport unwrapAndCheck(const fs::path& in, const fs::path& dir, const std::string& name, bool hadUv, bool boxLike,
                            bool validateOutput = true, int R = 512) {
  UnwrapOptions opt;
  opt.resolution = R;
  const fs::path out = dir / (name + ".unwrapped.glb"), again = dir / (name + ".again.glb");
  UnwrapResult r = unwrapGltf(in, out, opt);
  UnwrapResult r2 = unwrapGltf(in, again, opt);
  EXPECT_TRUE(sameBytes(out, again)) << name << ": two runs differ";
  EXPECT_EQ(r.uvSet, hadUv ? 1 : 0) << name;
  EXPECT_EQ(r.report.overlapTexels, 0u) << name;
  EXPECT_EQ(r.report.zeroAreaUvTriangles, 0u) << name;
  GltfLoadOptions lo;
  lo.uvSet = r.uvSet;
  BlockMesh m = loadGltf(out, lo).mesh;
  LayoutCheck c = checkLayout(m, R, defaultGutter(R), name);
  EXPECT_NEAR(c.utilization, r.report.utilization, 1e-12) << name;
  if (boxLike) {
    EXPECT_GE(c.utilization, 0.5) << name;
  }
  expectOriginalKept(in, out, hadUv);
  // Materials, nodes, scenes and extensions are untouched.
  json a = glbJsonOrText(in), b = glbJson(out);
  for (const char* key : {"materials", "nodes", "scenes", "scene", "extensionsUsed", "extensionsRequired", "textures",
                          "samplers", "asset"})
    EXPECT_EQ(a.value(key, json()), b.value(key, json())) << name << ": " << key;
  if (validateOutput) expectValid(out);
  return r.report;
}

}  // namespace


namespace {

const fs::path kKenney = fs::path(AOBAKE_SHARED_DIR) / "assets" / "kenney-starter-kit-fps" / "models";

std::vector<fs::path> kenneyPieces() {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(kKenney, ec)) return out;
  for (const auto& e : fs::directory_iterator(kKenney))
    if (e.path().extension() == ".glb") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

void printFigures(const std::string& name, const UnwrapReport& r) {
  std::printf("%-22s charts %4zu (%3zu planar, %3zu LSCM, %3zu splits)  utilization %5.1f%%  stretch mean %.4f max %.4f"
              "  %.3f s\n",
              name.c_str(), r.charts, r.planarCharts, r.lscmCharts, r.splits, 100 * r.utilization, r.meanStretch,
              r.maxStretch, r.seconds);
}

// A block as .glb with (withUv) or without UVs.
fs::path writeBlock(const fs::path& dir, const std::string& name, const BlockMesh& m) {
  fs::path p = dir / (name + ".glb");
  writeGlb(p, m);
  return p;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Detection (bake/uv_quality.h).

TEST(UvQuality, KenneyPaletteUvsAreRefused) {
  auto pieces = kenneyPieces();
  if (pieces.empty()) GTEST_SKIP() << kKenney << " is absent";
  for (const auto& p : pieces) {
    GltfLoadResult l = loadGltf(p);
    TexelRasterOptions ro;
    TexelMap tm = rasterizeTexels(l.mesh, ro);
    UvQuality q = measureUvQuality(l.mesh, tm, 0);
    std::string why = uvUnusableReason(q);
    std::printf("%s: zero-area %.3f, overlap %.3f, outside %.3f: %s\n", p.filename().string().c_str(), q.zeroAreaFraction,
                q.overlapFraction, q.outsideFraction, why.c_str());
    EXPECT_DOUBLE_EQ(q.zeroAreaFraction, 1.0) << p;
    EXPECT_NE(why.find("TEXCOORD_0"), std::string::npos) << why;
    EXPECT_NE(why.find("zero area"), std::string::npos) << why;
    EXPECT_NE(why.find("100%"), std::string::npos) << why;
    EXPECT_NE(why.find("limit 50%"), std::string::npos) << why;
    EXPECT_NE(why.find("--unwrap"), std::string::npos) << why;
    EXPECT_NE(why.find("--allow-overlap"), std::string::npos) << why;
  }
}

TEST(UvQuality, GoodTilingAndOutOfRangeSets) {
  TexelRasterOptions ro;
  ro.width = ro.height = 128;
  {
    BlockMesh m;
    addBox(m, {0, 0, 0}, {1, 1, 1}, false);
    UvQuality q = measureUvQuality(m, rasterizeTexels(m, ro), 0);
    EXPECT_EQ(uvUnusableReason(q), "");
    EXPECT_EQ(q.zeroAreaFraction, 0.0);
    EXPECT_EQ(q.overlapFraction, 0.0);
  }
  {
    // A tiling atlas: every face of a box on the same UV square (so the faces share every UV value,
    // which TexelMap::overlapTexels does not count).
    BlockMesh m;
    addBox(m, {0, 0, 0}, {1, 1, 1}, false);
    for (auto& u : m.uvs)
      u = glm::vec2(std::fmod(u.x * 3.0f, 1.0f) > 0.5f ? 0.9f : 0.1f, std::fmod(u.y * 2.0f, 1.0f) > 0.5f ? 0.9f : 0.1f);
    UvQuality q = measureUvQuality(m, rasterizeTexels(m, ro), 1);
    EXPECT_EQ(q.rasterOverlapTexels, 0u);
    std::string why = uvUnusableReason(q);
    EXPECT_GT(q.overlapFraction, 0.5);
    EXPECT_NE(why.find("TEXCOORD_1"), std::string::npos) << why;
    EXPECT_NE(why.find("more than one triangle"), std::string::npos) << why;
    EXPECT_NE(why.find("--unwrap"), std::string::npos) << why;
  }
  {
    // Repeating UVs: a quad mapped over [0, 4]^2.
    BlockMesh m;
    addQuad(m, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 4, 4}, 4, 4);
    UvQuality q = measureUvQuality(m, rasterizeTexels(m, ro), 0);
    std::string why = uvUnusableReason(q);
    EXPECT_GT(q.outsideFraction, 0.5);
    EXPECT_NE(why.find("outside [-0.01, 1.01]"), std::string::npos) << why;
    EXPECT_NE(why.find("--unwrap"), std::string::npos) << why;
  }
  {
    // A tiling atlas of many quads, each on the whole [0,1] square: counted on a coarser grid, quickly.
    BlockMesh m;
    for (int i = 0; i < 1000; ++i) addQuad(m, {float(i % 40), 0, float(i / 40)}, {0, 0, 1}, {1, 0, 0}, {0, 0, 1, 1});
    ro.width = ro.height = 256;
    BlockMesh one = m;  // the TexelMap of one quad: the claims are what is measured here (rasterizing all
    one.triangles.resize(2), one.triSource.resize(2);  // 2000 full-map triangles takes seconds)
    TexelMap tm = rasterizeTexels(one, ro);
    auto t0 = std::chrono::steady_clock::now();
    UvQuality q = measureUvQuality(m, tm, 0);
    double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(q.claimResolution, 256);
    EXPECT_GE(q.claimResolution, 64);
    EXPECT_GT(q.overlapFraction, 0.99);
    EXPECT_LT(sec, 2.0);
    std::printf("tiling: claims on %d x %d in %.3f s\n", q.claimResolution, q.claimResolution, sec);
    std::string why = uvUnusableReason(q);
    EXPECT_NE(why.find("more than one triangle"), std::string::npos) << why;
    ro.width = ro.height = 128;
  }
  {
    UvQualityThresholds th;
    UvQuality q;
    q.triangles = 10, q.zeroAreaTriangles = 5, q.zeroAreaFraction = 0.5, q.coveredTexels = q.claimedTexels = 100;
    EXPECT_EQ(uvUnusableReason(q, th), "") << "the limits are inclusive";
  }
}

// ---------------------------------------------------------------------------------------------------
// Unwrap.

TEST(Unwrap, GeneratedBlocks) {
  fs::path dir = scratchDir("unwrap-generated");
  for (auto& g : generatedBlocks()) {
    SCOPED_TRACE(g.name);
    fs::path in = writeBlock(dir, g.name, g.mesh);
    UnwrapReport r = unwrapAndCheck(in, dir, g.name, g.withUv, g.boxLike);
    printFigures(g.name, r);
    // Charts are scaled to their 3D area and packed at one scale, so a triangle's stretch is its stretch in
    // its chart: at most maxChartStretch (2; planar charts 1), up to float rounding of the stored UVs.
    EXPECT_LE(r.maxStretch, UnwrapOptions{}.maxChartStretch * (1 + 1e-3)) << g.name;
    if (g.name == "box" || g.name == "lwall" || g.name == "stairs" || g.name == "window") {
      EXPECT_EQ(r.lscmCharts, 0u) << g.name << ": hard-surface pieces are all planar";
      EXPECT_NEAR(r.meanStretch, 1.0, 1e-3) << g.name;
    }
    if (g.name == "box") {
      EXPECT_EQ(r.charts, 6u);
    }
    if (g.name == "cylinder" || g.name == "sphere") {
      EXPECT_GT(r.lscmCharts, 0u);
    }
  }
}

TEST(Unwrap, KenneyPieces) {
  auto pieces = kenneyPieces();
  if (pieces.empty()) GTEST_SKIP() << kKenney << " is absent";
  fs::path dir = scratchDir("unwrap-kenney");
  for (const auto& p : pieces) {
    const std::string name = p.stem().string();
    SCOPED_TRACE(name);
    UnwrapReport r = unwrapAndCheck(p, dir, name, /*hadUv=*/true, /*boxLike=*/name != "grass");
    printFigures(name, r);
    // The texture's relative URI still names the file from the copy's folder.
    json j = glbJson(dir / (name + ".unwrapped.glb"));
    for (const auto& img : j["images"]) {
      std::string uri = img["uri"].get<std::string>();
      EXPECT_TRUE(fs::exists(dir / fs::u8path(uri))) << uri;
    }
    // The bake can now use the new set: it passes the detection.
    GltfLoadOptions lo;
    lo.uvSet = 1;
    GltfLoadResult l = loadGltf(dir / (name + ".unwrapped.glb"), lo);
    TexelRasterOptions ro;
    UvQuality q = measureUvQuality(l.mesh, rasterizeTexels(l.mesh, ro), 1);
    EXPECT_EQ(uvUnusableReason(q), "");
  }
}

TEST(Unwrap, OpenFlatFaceBakesToOne) {
  fs::path dir = scratchDir("unwrap-flat");
  BlockMesh m;
  addQuad(m, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0}, {}, 4, 4);  // faces +y
  m.uvs.clear();
  fs::path in = writeBlock(dir, "flat", m), out = dir / "flat.unwrapped.glb";
  UnwrapOptions opt;
  opt.resolution = 64;
  UnwrapResult r = unwrapGltf(in, out, opt);
  EXPECT_EQ(r.uvSet, 0);
  EXPECT_EQ(r.report.charts, 1u);
  GltfLoadOptions lo;
  lo.uvSet = r.uvSet;
  BlockMesh b = loadGltf(out, lo).mesh;
  TexelRasterOptions ro;
  ro.width = ro.height = 64;
  TexelMap tm = rasterizeTexels(b, ro);
  BlockScene scene(b, false);
  AoBakeOptions ao;
  ao.samples = 256;
  ao.distance = INFINITY;
  AoBakeResult res = bakeAo(scene, tm, ao);
  size_t covered = 0;
  for (size_t i = 0; i < tm.texels(); ++i) {
    if (!tm.covered[i]) continue;
    ++covered;
    ASSERT_EQ(res.visibility[i], 1.0f) << "texel " << i;
  }
  EXPECT_GT(double(covered) / tm.texels(), 0.5);
}

TEST(Unwrap, FloorAtTheFootOfALongWall) {
  // As tests/test_map_bake.cpp: V(x) = (1 + x / sqrt(x^2 + h^2)) / 2, D = infinity, on the unwrapped block.
  const float h = 1.0f, L = 100.0f * h, X = 4.0f;
  fs::path dir = scratchDir("unwrap-wall");
  BlockMesh m;
  addQuad(m, {0, 0, -0.25f}, {0, 0, 0.5f}, {X, 0, 0});  // floor strip, faces +y
  addQuad(m, {0, 0, -L / 2}, {0, h, 0}, {0, 0, L});     // wall, faces +x
  m.uvs.clear();
  fs::path in = writeBlock(dir, "wall", m), out = dir / "wall.unwrapped.glb";
  UnwrapOptions opt;
  opt.resolution = 2048;
  UnwrapResult r = unwrapGltf(in, out, opt);
  printFigures("floor+wall", r.report);
  GltfLoadOptions lo;
  lo.uvSet = r.uvSet;
  BlockMesh b = loadGltf(out, lo).mesh;
  // Rasterize the floor only (the wall's texels are not checked); the rays see the whole block.
  BlockMesh floor = b;
  floor.triangles.clear(), floor.triSource.clear();
  for (size_t t = 0; t < b.triangles.size(); ++t)
    if (b.positions[b.triangles[t].x].y == 0 && b.positions[b.triangles[t].y].y == 0 && b.positions[b.triangles[t].z].y == 0)
      floor.triangles.push_back(b.triangles[t]), floor.triSource.push_back(b.triSource[t]);
  ASSERT_EQ(floor.triangles.size(), 2u);
  TexelRasterOptions ro;
  ro.width = ro.height = 2048;
  TexelMap tm = rasterizeTexels(floor, ro);
  BlockScene scene(b, false);
  const int samples = 4096;
  AoBakeOptions ao;
  ao.samples = samples;
  ao.distance = INFINITY;
  AoBakeResult res = bakeAo(scene, tm, ao);
  int checked = 0;
  double worst = 0;
  std::set<int> distances;
  for (size_t i = 0; i < tm.texels(); ++i) {
    if (!tm.covered[i] || tm.normal[i].y < 0.9f) continue;
    glm::vec3 p = tm.position[i];
    if (p.x < 0.1f || p.x > 3.9f || std::fabs(p.z) > 0.2f) continue;
    double exact = 0.5 * (1.0 + p.x / std::sqrt(p.x * p.x + h * h));
    double se = std::sqrt(exact * (1 - exact) / samples);
    double dev = std::fabs(res.visibility[i] - exact);
    worst = std::max(worst, dev / se);
    EXPECT_LE(dev, 4 * se) << "x = " << p.x << " V = " << res.visibility[i] << " exact " << exact;
    distances.insert(int(p.x * 10));
    ++checked;
  }
  EXPECT_GE(distances.size(), 8u);
  EXPECT_GE(checked, 8 * 4);
  std::printf("unwrapped wall: %d floor texels, worst deviation %.2f standard errors\n", checked, worst);
}

TEST(Unwrap, GltfStripWithSharedVerticesIsSplit) {
  // A quad folded along its diagonal (90 degrees), as a TRIANGLE_STRIP sharing its 4 vertices, in a .gltf
  // with a data URI: two charts, so the two diagonal vertices need two UVs each.
  fs::path dir = scratchDir("unwrap-strip");
  QuadData q;
  q.pos = {0, 0, 0, 1, 0, 0, 1, 0, -1, 0, 1, 0};  // vertex 3 lifted: triangle (0,2,3) stands up
  q.idx = {1, 2, 0, 3, 0, 0};  // strip (1,2,0), (2,3,0); the last two are unused
  json j = quadGltf(q);
  j["meshes"][0]["primitives"][0]["mode"] = 5;
  j["accessors"][3]["count"] = 4;
  j["accessors"][0]["max"] = {1, 1, 0};
  j["materials"] = {{{"name", "m"}, {"doubleSided", true}}};
  j["meshes"][0]["primitives"][0]["material"] = 0;
  j["extras"] = {{"keep", "me"}};
  writeJson(dir / "fold.gltf", j);
  fs::path out = dir / "out" / "fold.glb";
  fs::create_directories(out.parent_path());
  UnwrapOptions opt;
  opt.resolution = 128;
  UnwrapResult r = unwrapGltf(dir / "fold.gltf", out, opt);
  EXPECT_EQ(r.uvSet, 1);
  EXPECT_EQ(r.report.charts, 2u);
  EXPECT_EQ(r.report.splitPrimitives, 1u);
  EXPECT_EQ(r.report.addedVertices, 2u);
  json o = glbJson(out);
  EXPECT_EQ(o["meshes"][0]["primitives"][0]["mode"], 4);
  EXPECT_EQ(o["materials"], j["materials"]);
  EXPECT_EQ(o["extras"], j["extras"]);
  EXPECT_EQ(o["buffers"].size(), 1u);
  EXPECT_FALSE(o["buffers"][0].contains("uri"));
  const auto& attrs = o["meshes"][0]["primitives"][0]["attributes"];
  for (const char* a : {"POSITION", "NORMAL", "TEXCOORD_0", "TEXCOORD_1"})
    EXPECT_EQ(o["accessors"][attrs[a].get<int>()]["count"], 6) << a;
  EXPECT_EQ(o["accessors"][attrs["POSITION"].get<int>()]["max"], json({1, 1, 0}));
  expectOriginalKept(dir / "fold.gltf", out, true);
  expectValid(out);
  GltfLoadOptions lo;
  lo.uvSet = 1;
  checkLayout(loadGltf(out, lo).mesh, 128, defaultGutter(128), "fold");
}

TEST(Unwrap, WriterPlacesTrianglesByTheReadersRecord) {
  // A fan (0,0,1) (0,1,2) (0,2,3) (0,3,3): the first and last are zero-area, so the reader keeps the
  // fan's triangles 1 and 2 and records those indices; the writer places corner UVs by them, in any order,
  // and refuses an index that names another triangle.
  fs::path dir = scratchDir("unwrap-record");
  QuadData q;
  q.idx = {0, 0, 1, 2, 3, 3};
  json j = quadGltf(q);
  j["meshes"][0]["primitives"][0]["mode"] = 6;
  writeJson(dir / "fan.gltf", j);
  GltfLoadOptions lo;
  lo.uvSet = -1;
  lo.requireUv = false;
  GltfLoadResult r = loadGltf(dir / "fan.gltf", lo);
  ASSERT_EQ(r.mesh.triangles.size(), 2u);
  EXPECT_EQ(r.degenerateTriangles, 2u);
  EXPECT_EQ(r.mesh.triInPrimitive, (std::vector<uint32_t>{1, 2}));
  // Each triangle its own chart: vertices 0 and 2 need two UVs each (a split).
  std::vector<PrimitiveUvTriangle> tris(2);
  for (size_t t = 0; t < 2; ++t) {
    tris[t].index = r.mesh.triInPrimitive[t];
    for (int k = 0; k < 3; ++k) {
      tris[t].v[k] = r.mesh.triangles[t][k];
      tris[t].uv[k] = glm::vec2(0.1f + 0.5f * float(t) + 0.1f * float(k), 0.2f);
    }
  }
  GltfUvWriter w(dir / "fan.gltf");
  auto write = [&](const std::vector<PrimitiveUvTriangle>& given, const char* name) {
    GltfUvWriteStats st = w.write(dir / name, {PrimitiveUvs{0, 0, given}}, -1);
    EXPECT_EQ(st.splitPrimitives, 1u);
    EXPECT_EQ(st.addedVertices, 2u);
    return readFileBytes(dir / name);
  };
  std::vector<uint8_t> forward = write(tris, "forward.glb");
  EXPECT_EQ(write({tris[1], tris[0]}, "reversed.glb"), forward);
  json o = glbJson(dir / "forward.glb");
  EXPECT_EQ(o["meshes"][0]["primitives"][0]["mode"], 4);
  const auto& ia = o["accessors"][o["meshes"][0]["primitives"][0]["indices"].get<int>()];
  EXPECT_EQ(ia["count"], 12);  // all four of the fan's triangles, the zero-area ones kept
  lo.uvSet = 1;
  GltfLoadResult back = loadGltf(dir / "forward.glb", lo);
  ASSERT_EQ(back.mesh.triangles.size(), 2u);
  for (size_t t = 0; t < 2; ++t)
    for (int k = 0; k < 3; ++k) {
      // Corners in the file's winding: the UV given for the same position.
      const glm::vec3 p = back.mesh.positions[back.mesh.triangles[t][k]];
      const int at = int(std::find_if(tris[t].v, tris[t].v + 3, [&](uint32_t v) { return r.mesh.positions[v] == p; }) - tris[t].v);
      ASSERT_LT(at, 3);
      EXPECT_EQ(back.mesh.uvs[back.mesh.triangles[t][k]], tris[t].uv[at]);
    }
  for (uint32_t wrong : {0u, 3u, 4u, 99u}) {
    std::vector<PrimitiveUvTriangle> bad = tris;
    bad[0].index = wrong;
    try {
      w.write(dir / "bad.glb", {PrimitiveUvs{0, 0, bad}}, -1);
      ADD_FAILURE() << "index " << wrong << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code, ExitCode::Failure);
      EXPECT_NE(std::string(e.what()).find("is not the file's"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(dir / "bad.glb"));
}

TEST(Unwrap, ExternalBufferAndUvOutChoices) {
  fs::path dir = scratchDir("unwrap-external");
  writeGltfWithExternalBuffer(dir / "quad.gltf", "quad%20data.bin", dir / "quad data.bin");
  UnwrapOptions opt;
  opt.resolution = 64;
  UnwrapResult r = unwrapGltf(dir / "quad.gltf", dir / "quad1.glb", opt);
  EXPECT_EQ(r.uvSet, 1);
  expectOriginalKept(dir / "quad.gltf", dir / "quad1.glb", true);
  // Replacing a set that no texture reads is allowed (with a warning); a gap is not.
  opt.uvOut = 0;
  r = unwrapGltf(dir / "quad.gltf", dir / "quad0.glb", opt);
  EXPECT_EQ(r.uvSet, 0);
  EXPECT_FALSE(r.report.warnings.empty());
  opt.uvOut = 3;
  try {
    unwrapGltf(dir / "quad.gltf", dir / "quad3.glb", opt);
    ADD_FAILURE() << "a gap in the TEXCOORD sets was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("first free one is TEXCOORD_1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "quad3.glb"));
}

TEST(Unwrap, KenneyUvOutReadByTheMaterialIsRefused) {
  auto pieces = kenneyPieces();
  if (pieces.empty()) GTEST_SKIP() << kKenney << " is absent";
  fs::path dir = scratchDir("unwrap-uvout");
  UnwrapOptions opt;
  opt.uvOut = 0;
  try {
    unwrapGltf(pieces[0], dir / "x.glb", opt);
    ADD_FAILURE() << "TEXCOORD_0 (read by baseColorTexture) was replaced";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("read by a texture"), std::string::npos) << e.what();
  }
}

TEST(Unwrap, MeshUsedByTwoNodesIsUnwrappedOnce) {
  fs::path dir = scratchDir("unwrap-instances");
  QuadData q;
  json j = quadGltf(q);
  j["nodes"] = {{{"mesh", 0}}, {{"mesh", 0}, {"translation", {3, 0, 0}}}};
  j["scenes"][0]["nodes"] = {0, 1};
  writeJson(dir / "two.gltf", j);
  UnwrapOptions opt;
  opt.resolution = 64;
  UnwrapResult r = unwrapGltf(dir / "two.gltf", dir / "two.glb", opt);
  EXPECT_EQ(r.report.repeatedInstances, 1u);
  EXPECT_EQ(r.report.triangles, 2u);
  bool warned = false;
  for (const auto& w : r.report.warnings) warned |= w.find("share the first one's UVs") != std::string::npos;
  EXPECT_TRUE(warned);
  GltfLoadOptions lo;
  lo.uvSet = 1;
  EXPECT_EQ(loadGltf(dir / "two.glb", lo).mesh.triangles.size(), 4u);
}

TEST(Unwrap, CommandLine) {
  fs::path dir = scratchDir("unwrap-cli");
  BlockMesh m;
  addBox(m, {0, 0, 0}, {1, 2, 1}, false);
  fs::path in = writeBlock(dir, "box", m);
  RunResult r = runAobake("unwrap " + q(in) + " -o " + q(dir / "out.glb") + " --json --resolution 256");
  ASSERT_EQ(r.code, 0) << r.err;
  json j = json::parse(r.out);
  EXPECT_EQ(j["uvSet"], 1);
  EXPECT_EQ(j["charts"], 6);
  EXPECT_EQ(j["resolution"], 256);
  EXPECT_EQ(j["gutter"], 2);
  EXPECT_EQ(j["overlapTexels"], 0);
  EXPECT_GT(j["utilization"].get<double>(), 0.5);
  r = runAobake("unwrap " + q(in) + " -o " + q(dir / "out2.glb") + " --resolution 256");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(sameBytes(dir / "out.glb", dir / "out2.glb")) << "two processes wrote different files";
  EXPECT_NE(r.out.find("utilization"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("TEXCOORD_1 written"), std::string::npos) << r.out;
  r = runAobake("unwrap " + q(in) + " -o " + q(dir / "out.gltf"));
  EXPECT_EQ(r.code, 2) << r.err;
  r = runAobake("unwrap " + q(dir / "missing.glb") + " -o " + q(dir / "x.glb"));
  EXPECT_EQ(r.code, 3) << r.err;
  r = runAobake("unwrap " + q(in) + " -o " + q(dir / "x.glb") + " --uv-out 4");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("consecutive"), std::string::npos) << r.err;
}

TEST(Unwrap, SampleKit) {
  // The bundled kit's own UVs pass the detection (so `aobake bake` keeps baking them), and unwrapping
  // them gives valid layouts too.
  fs::path kit = fs::path(AOBAKE_SOURCE_DIR) / "samples" / "kit";
  if (!fs::is_directory(kit)) GTEST_SKIP() << kit << " is absent";
  fs::path dir = scratchDir("unwrap-kit");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kit))
    if (e.path().extension() == ".glb") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    const std::string name = p.stem().string();
    SCOPED_TRACE(name);
    GltfLoadResult l = loadGltf(p);
    TexelRasterOptions ro;
    UvQuality q = measureUvQuality(l.mesh, rasterizeTexels(l.mesh, ro), 0);
    EXPECT_EQ(uvUnusableReason(q), "") << name;
    UnwrapReport r = unwrapAndCheck(p, dir, name, /*hadUv=*/true, /*boxLike=*/false, /*validateOutput=*/false);
    printFigures("kit/" + name, r);
  }
}

namespace {

void addTorus(BlockMesh& m, float R, float r, int seg, int rings) {
  uint32_t src = addSource(m);
  uint32_t base = uint32_t(m.positions.size());
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      float u = 2.0f * float(M_PI) * i / seg, v = 2.0f * float(M_PI) * j / rings;
      glm::vec3 c(R * std::cos(u), 0, -R * std::sin(u));
      glm::vec3 n(std::cos(v) * std::cos(u), std::sin(v), -std::cos(v) * std::sin(u));
      m.positions.push_back(c + r * n + glm::vec3(0, r, 0));
      m.normals.push_back(n);
      m.uvs.emplace_back(0, 0);
    }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < seg; ++i) {
      uint32_t a = base + j * seg + i, b = base + j * seg + (i + 1) % seg, c = base + ((j + 1) % rings) * seg + i,
               d = base + ((j + 1) % rings) * seg + (i + 1) % seg;
      m.triangles.emplace_back(a, b, d), m.triSource.push_back(src);
      m.triangles.emplace_back(a, d, c), m.triSource.push_back(src);
    }
}

// A heightfield with pseudo-random heights (deterministic): rough, many charts and splits.
void addRoughTerrain(BlockMesh& m, int n, float amp) {
  uint32_t src = addSource(m);
  uint32_t base = uint32_t(m.positions.size());
  uint32_t state = 12345;
  auto rnd = [&] { state = state * 1664525u + 1013904223u; return float(state >> 8) / float(1 << 24); };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m.positions.emplace_back(float(i) / n * 2, amp * rnd(), float(j) / n * 2);
      m.normals.emplace_back(0, 1, 0);
      m.uvs.emplace_back(0, 0);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = base + j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.emplace_back(a, c, d), m.triSource.push_back(src);
      m.triangles.emplace_back(a, d, b), m.triSource.push_back(src);
    }
}

}  // namespace

TEST(Unwrap, HardCases) {
  fs::path dir = scratchDir("unwrap-hard");
  std::vector<std::pair<std::string, BlockMesh>> cases;
  {
    BlockMesh m;
    addTorus(m, 1.0f, 0.3f, 48, 24);
    cases.emplace_back("torus", std::move(m));
  }
  {
    BlockMesh m;
    addRoughTerrain(m, 40, 0.3f);
    cases.emplace_back("rough", std::move(m));
  }
  {
    // Three fins on one edge (non-manifold), a flipped quad glued to a box (inconsistent winding), slivers.
    BlockMesh m;
    addQuad(m, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    addQuad(m, {0, 0, 0}, {1, 0, 0}, {0, 0.7f, 0.7f});
    addQuad(m, {0, 0, 0}, {1, 0, 0}, {0, -0.5f, 0.8f});
    addBox(m, {2, 0, 0}, {3, 1, 1}, false);
    addQuad(m, {2, 1, 0}, {0, 0, 1}, {1, 0, 0.0f});  // the box's top again, opposite winding
    addQuad(m, {4, 0, 0}, {3, 0, 0}, {0, 0.001f, 0}, {}, 30, 1);  // slivers
    cases.emplace_back("nonmanifold", std::move(m));
  }
  {
    // A block far from the origin.
    BlockMesh m;
    addBox(m, {-1, 0, -1}, {1, 2, 1}, false);
    addSphere(m, {0, 3, 0}, 1.0f, 24, 12);
    transformMesh(m, 1.0f, {20000, 0, -35000});
    cases.emplace_back("far", std::move(m));
  }
  for (auto& [name, m] : cases) {
    SCOPED_TRACE(name);
    m.uvs.clear();
    fs::path in = writeBlock(dir, name, m);
    UnwrapReport r = unwrapAndCheck(in, dir, name, /*hadUv=*/false, /*boxLike=*/false, /*validateOutput=*/false);
    printFigures(name, r);
  }
}

TEST(Unwrap, SplitCopiesQuantizedSparseAndMorphTargetAttributes) {
  // The folded strip again, with an int8 normalized NORMAL (KHR_mesh_quantization, 3-byte elements in a
  // 4-byte stride), a sparse TEXCOORD_0 and a morph target: after the split every attribute is copied per
  // new vertex and reads back the same.
  fs::path dir = scratchDir("unwrap-quantized");
  std::vector<uint8_t> bin;
  auto add = [&](const void* p, size_t n) { bin.insert(bin.end(), (const uint8_t*)p, (const uint8_t*)p + n); };
  const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 0, -1, 0, 1, 0};
  const int8_t nrm[16] = {0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 0, 127, 0};
  const float uv[8] = {0.1f, 0.1f, 0.9f, 0.1f, 0.9f, 0.9f, 0.1f, 0.9f};
  const uint16_t idx[4] = {1, 2, 0, 3};
  const uint8_t sparseIdx[4] = {2, 0, 0, 0};
  const float sparseUv[2] = {0.5f, 0.75f};
  const float target[12] = {0, 0.1f, 0, 0, 0.1f, 0, 0, 0.2f, 0, 0, 0.3f, 0};
  add(pos, 48), add(nrm, 16), add(uv, 32), add(idx, 8), add(sparseIdx, 4), add(sparseUv, 8), add(target, 48);
  json j = json::parse(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
    "extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":["KHR_mesh_quantization"],
    "meshes":[{"name":"Fold","weights":[0.0],"primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},
      "indices":3,"mode":5,"targets":[{"POSITION":4}]}]}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,-1],"max":[1,1,0]},
      {"bufferView":1,"componentType":5120,"normalized":true,"count":4,"type":"VEC3"},
      {"bufferView":2,"componentType":5126,"count":4,"type":"VEC2",
       "sparse":{"count":1,"indices":{"bufferView":4,"componentType":5121},"values":{"bufferView":5}}},
      {"bufferView":3,"componentType":5123,"count":4,"type":"SCALAR"},
      {"bufferView":6,"componentType":5126,"count":4,"type":"VEC3","min":[0,0.1,0],"max":[0,0.3,0]}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":16,"byteStride":4},
      {"buffer":0,"byteOffset":64,"byteLength":32},{"buffer":0,"byteOffset":96,"byteLength":8},
      {"buffer":0,"byteOffset":104,"byteLength":1},{"buffer":0,"byteOffset":108,"byteLength":8},
      {"buffer":0,"byteOffset":116,"byteLength":48}]})");
  j["buffers"] = {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
  writeJson(dir / "q.gltf", j);
  UnwrapOptions opt;
  opt.resolution = 128;
  UnwrapResult r = unwrapGltf(dir / "q.gltf", dir / "q.glb", opt);
  EXPECT_EQ(r.report.splitPrimitives, 1u);
  EXPECT_EQ(r.report.addedVertices, 2u);
  expectOriginalKept(dir / "q.gltf", dir / "q.glb", true);
  json o = glbJson(dir / "q.glb");
  const auto& p = o["meshes"][0]["primitives"][0];
  const json& n = o["accessors"][p["attributes"]["NORMAL"].get<int>()];
  EXPECT_EQ(n["componentType"], 5120);
  EXPECT_EQ(n["normalized"], true);
  EXPECT_EQ(o["bufferViews"][n["bufferView"].get<int>()]["byteStride"], 4);
  EXPECT_FALSE(o["accessors"][p["attributes"]["TEXCOORD_0"].get<int>()].contains("sparse"));
  EXPECT_EQ(o["accessors"][p["targets"][0]["POSITION"].get<int>()]["count"], 6);
  EXPECT_EQ(o["meshes"][0]["weights"], j["meshes"][0]["weights"]);
  EXPECT_EQ(o["extensionsRequired"], j["extensionsRequired"]);
  expectValid(dir / "q.glb");
}

// A double-sided shell stored twice, once per winding (as a real kit's room-corner piece is): every edge
// has four triangles. Faces pair across such edges by opposite traversal and closest normal, so each side
// grows charts of its own: a floor and a wall give two charts per side, not one per triangle.
TEST(Unwrap, TwoSidedShellStoredTwiceGrowsChartsPerSide) {
  BlockMesh m;
  addQuad(m, {0, 0, 0}, {0, 0, 4}, {4, 0, 0}, {}, 12, 12, /*doubleSided=*/true);  // floor, faces +y
  addQuad(m, {0, 0, 0}, {0, 3, 0}, {0, 0, 4}, {}, 12, 9, /*doubleSided=*/true);   // wall, faces +x
  const size_t one = m.triangles.size();
  for (size_t t = 0; t < one; ++t) {  // the other winding of the same surface
    const glm::uvec3 tri = m.triangles[t];
    m.triangles.emplace_back(tri.x, tri.z, tri.y);
    m.triSource.push_back(m.triSource[t]);
  }
  UnwrapOptions opt;
  opt.resolution = 256;
  const MeshUnwrap u = unwrapMesh(m, opt);
  std::set<int32_t> charts(u.chartOf.begin(), u.chartOf.end());
  std::printf("two-sided shell: %zu triangles, %zu charts\n", m.triangles.size(), charts.size());
  EXPECT_EQ(charts.size(), 4u);  // floor and wall, each side
  for (size_t t = 0; t < one; ++t) EXPECT_NE(u.chartOf[t], u.chartOf[t + one]) << "a chart holds both sides";
  LayoutCheck c = checkLayout(meshWithUnwrap(m, u), opt.resolution, defaultGutter(opt.resolution), "two-sided shell");
  EXPECT_EQ(c.charts, 4u);
}
