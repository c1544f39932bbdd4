// Seams and contacts against ray-traced truth (issue 12, part 5). Small levels of closed, outward boxes
// (two coplanar walls end to end, an L-corner of walls on a floor slab, a crate on a floor slab, a post
// pressed between two walls, a chair on a floor quad) are assembled with the default settings (cone model,
// plane lookup) and with the plain lookup, and compared with `aobake reference` on the texels its hidden
// mask leaves visible; each reference has enough rays that its own Monte-Carlo error is at most a third
// of the bound asserted. Each reference's hidden texels are checked against an analytic contact test of
// the boxes (every texel certainly pressed against another box is hidden, none clear of every other box
// is). Then AoGrid::samplePlane on hand-made grids (each PlaneLookup case, the weights, the direction
// rules) and compareOutputs's visible and all-texel figures on hand-made maps and masks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <stdexcept>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "bake/trace/ao_bake.h"
#include "bake/runtime/ao_grid.h"
#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/compare_outputs.h"
#include "bake/pipeline/level_assembly.h"
#include "bake/pipeline/reference_bake.h"
#include "cli_runner.h"
#include "bake/runtime/exr_io.h"
#include "bake/runtime/float_lanes.h"
#include "bake/runtime/grid_file.h"
#include "formats/gltf_writer.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

namespace {

constexpr float kD = 1.0f;             // ray distance D (metres)
constexpr double kContact = 0.01 * kD;  // the reference's default contact distance (1 % of D)

struct Box {
  glm::dvec3 lo, hi;
};

// A block made of axis-aligned boxes (block space). A box with no extent along y is an upward quad.
// One box lays its six faces out over the whole UV square (addBox); several boxes each get `regions[b]`.
struct BlockDef {
  std::string name;
  std::vector<Box> boxes;
  std::vector<UvRect> regions;
  int resolution = 128;
  int samples = 256;  // the block's own map: boxes are convex (V = 1 exactly) unless several touch
};

// addBox with the six faces in the 3 x 2 cells of `region`, `margin` (UV units) inside each cell.
void addBoxIn(BlockMesh& m, glm::vec3 lo, glm::vec3 hi, UvRect region, float margin) {
  const glm::vec3 s = hi - lo;
  struct F {
    glm::vec3 c, u, v;
  };
  const F faces[6] = {
      {{lo.x, lo.y, lo.z}, {0, 0, s.z}, {0, s.y, 0}}, {{hi.x, lo.y, lo.z}, {0, s.y, 0}, {0, 0, s.z}},
      {{lo.x, lo.y, lo.z}, {s.x, 0, 0}, {0, 0, s.z}}, {{lo.x, hi.y, lo.z}, {0, 0, s.z}, {s.x, 0, 0}},
      {{lo.x, lo.y, lo.z}, {0, s.y, 0}, {s.x, 0, 0}}, {{lo.x, lo.y, hi.z}, {s.x, 0, 0}, {0, s.y, 0}},
  };
  const float w = region.u1 - region.u0, h = region.v1 - region.v0;
  for (int f = 0; f < 6; ++f) {
    const float cu = region.u0 + w * float(f % 3) / 3.0f, cv = region.v0 + h * float(f / 3) / 2.0f;
    addQuad(m, faces[f].c, faces[f].u, faces[f].v, {cu + margin, cv + margin, cu + w / 3 - margin, cv + h / 2 - margin});
  }
}

BlockMesh meshOf(const BlockDef& b) {
  BlockMesh m;
  for (size_t k = 0; k < b.boxes.size(); ++k) {
    const glm::vec3 lo(b.boxes[k].lo), hi(b.boxes[k].hi);
    const UvRect r = b.regions.empty() ? UvRect{} : b.regions[k];
    if (lo.y == hi.y) addQuad(m, lo, {0, 0, hi.z - lo.z}, {hi.x - lo.x, 0, 0}, r);  // faces +y
    else if (b.boxes.size() == 1) addBox(m, lo, hi, false);
    else addBoxIn(m, lo, hi, r, 2.5f / float(b.resolution));
  }
  return m;
}

// The kit's pieces. Walls run along x from their origin, 0.2 m thick; floors have their top at y = 0.
BlockDef wallDef() { return {"wall", {{{0, 0, -0.1}, {3.8, 3, 0.1}}}, {}}; }
BlockDef slabDef() { return {"slab", {{{-2, -0.2, -2}, {2, 0, 2}}}, {}}; }
BlockDef postDef() { return {"post", {{{-0.1, 0, -0.1}, {0.1, 3, 0.1}}}, {}, 64}; }
BlockDef crateDef() { return {"crate", {{{-0.5, 0, -0.5}, {0.5, 1, 0.5}}}, {}, 64}; }
BlockDef floorQuadDef() { return {"floorquad", {{{-2, 0, -2}, {2, 0, 2}}}, {{0, 0, 1, 1}}}; }
// A seat 0.5 x 0.05 x 0.5 m at 0.45 m on four legs 0.05 x 0.45 x 0.05 m (the legs' tops touch the seat).
BlockDef chairDef() {
  BlockDef c{"chair", {{{-0.25, 0.45, -0.25}, {0.25, 0.5, 0.25}}}, {{0, 0, 0.5f, 1}}, 128, 1024};
  int k = 0;
  for (double x : {-0.25, 0.2})
    for (double z : {-0.25, 0.2}) {
      c.boxes.push_back({{x, 0, z}, {x + 0.05, 0.45, z + 0.05}});
      const float u0 = 0.5f + 0.25f * float(k % 2), v0 = 0.5f * float(k / 2);
      c.regions.push_back({u0, v0, u0 + 0.25f, v0 + 0.5f});
      ++k;
    }
  return c;
}

struct Kit {
  fs::path dir;
  std::map<std::string, BlockDef> blocks;
};

// Bakes the blocks (maps, 32-point grids of 1024 rays per point, D = 1 m) into DIR/baked.
Kit bakeKit(const std::string& name, const std::vector<BlockDef>& defs) {
  Kit k;
  k.dir = scratchDir(name);
  for (const BlockDef& b : defs) {
    k.blocks[b.name] = b;
    writeGlb(k.dir / (b.name + ".glb"), meshOf(b));
    BakeOptions o;
    o.resolution = b.resolution;
    o.samples = b.samples;
    o.distance = kD;
    o.gridPoints = 32;
    o.gridSamples = 1024;
    bakeBlockFile(k.dir / (b.name + ".glb"), k.dir / "baked", o);
  }
  return k;
}

struct Inst {
  std::string name, block;
  glm::dmat4 T{1.0};
};

glm::dmat4 translate(double x, double y, double z) { return glm::translate(glm::dmat4(1.0), glm::dvec3(x, y, z)); }
glm::dmat4 rotateY(double deg) { return glm::rotate(glm::dmat4(1.0), glm::radians(deg), glm::dvec3(0, 1, 0)); }

Box transformed(const Box& b, const glm::dmat4& T) {
  Box o{glm::dvec3(1e300), glm::dvec3(-1e300)};
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z);
    const glm::dvec3 w(T * glm::dvec4(p, 1.0));
    o.lo = glm::min(o.lo, w), o.hi = glm::max(o.hi, w);
  }
  return o;
}

// Grows (by > 0) or shrinks (by < 0) a box; an axis is never shrunk below a point.
Box grown(Box b, double by) {
  for (int a = 0; a < 3; ++a) {
    const double s = by < 0 ? std::max(by, -(b.hi[a] - b.lo[a]) / 2) : by;
    b.lo[a] -= s, b.hi[a] += s;
  }
  return b;
}

bool segmentMeetsBox(glm::dvec3 a, glm::dvec3 b, const Box& box) {
  double t0 = 0, t1 = 1;
  const glm::dvec3 d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(d[k]) < 1e-15) {
      if (a[k] < box.lo[k] || a[k] > box.hi[k]) return false;
      continue;
    }
    double ta = (box.lo[k] - a[k]) / d[k], tb = (box.hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

double distanceToBox(glm::dvec3 p, const Box& b) {
  const glm::dvec3 d = glm::max(glm::max(b.lo - p, p - b.hi), glm::dvec3(0.0));
  return glm::length(d);
}

// The box (index into `boxes`) whose face the texel at p with normal n lies on, or -1.
int faceBox(const std::vector<Box>& boxes, glm::dvec3 p, glm::dvec3 n) {
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(n[k]) > std::fabs(n[a])) a = k;
  if (std::fabs(n[a]) < 0.99) return -1;
  for (size_t b = 0; b < boxes.size(); ++b) {
    const double plane = n[a] > 0 ? boxes[b].hi[a] : boxes[b].lo[a];
    if (std::fabs(p[a] - plane) > 1e-4) continue;
    bool inside = true;
    for (int k = 0; k < 3; ++k)
      if (k != a && (p[k] < boxes[b].lo[k] - 1e-4 || p[k] > boxes[b].hi[k] + 1e-4)) inside = false;
    if (inside) return int(b);
  }
  return -1;
}

// One instance's covered texels, in world space, with the assembled and reference maps.
struct InstanceTexels {
  std::string name, block;
  json ref;                            // its entry in the reference manifest
  std::vector<glm::dvec3> p, n;        // world position and unit normal
  std::vector<float> plane, plain, V;  // assembled (plane, plain lookup) and reference V
  std::vector<uint8_t> hidden;         // the reference's mask
  std::vector<uint8_t> pressed;        // analytic: certainly pressed against another box (in contact)
  std::vector<uint8_t> clear;          // analytic: farther than the contact distance from every other box
  std::vector<size_t> texel;           // index into the W x H maps
  int samples = 0;                     // the reference's rays per texel
};

struct Scene {
  fs::path dir;
  json refManifest;
  std::vector<InstanceTexels> inst;
  json cmpPlane, cmpPlain;  // compareOutputs(assembled manifest, reference manifest)
};

json instanceEntry(const json& manifest, const std::string& name) {
  for (const auto& e : manifest["instances"])
    if (e["name"] == name) return e;
  ADD_FAILURE() << "no instance " << name;
  return {};
}

std::vector<float> mapOf(const fs::path& dir, const json& manifest, const std::string& name, const char* key = "map") {
  return readExr(dir / instanceEntry(manifest, name)[key].get<std::string>()).planes[0];
}

// Writes the layout, assembles it (plane and plain lookups) and ray-traces it with `samples` rays per
// texel, then gathers every instance's covered texels.
Scene runScene(const Kit& k, const std::string& name, const std::vector<Inst>& instances, int samples) {
  Scene s;
  s.dir = k.dir;
  json blocks, list = json::array();
  for (const auto& [b, def] : k.blocks) blocks[b] = "baked/" + b + ".bake.json";
  for (const Inst& i : instances) {
    std::vector<double> m(16);
    std::memcpy(m.data(), &i.T[0][0], sizeof(double) * 16);
    list.push_back({{"name", i.name}, {"block", i.block}, {"matrix", m}});
  }
  const fs::path layout = k.dir / (name + ".json");
  writeText(layout, json({{"version", 1}, {"blocks", blocks}, {"instances", list}}).dump(1));
  const fs::path planeDir = k.dir / (name + "-plane"), plainDir = k.dir / (name + "-plain"), refDir = k.dir / (name + "-ref");
  const json mPlane = assembleLevel(layout, planeDir, AssembleOptions{});
  AssembleOptions plain;
  plain.lookup = GridLookup::Plain;
  const json mPlain = assembleLevel(layout, plainDir, plain);
  ReferenceOptions ro;
  ro.samples = samples;
  s.refManifest = referenceLevel(layout, refDir, ro);
  s.cmpPlane = compareOutputs(planeDir / "manifest.json", refDir / "manifest.json", {});
  s.cmpPlain = compareOutputs(plainDir / "manifest.json", refDir / "manifest.json", {});

  // Every instance's boxes in world space, for the analytic contact test.
  std::vector<std::vector<Box>> world(instances.size());
  for (size_t i = 0; i < instances.size(); ++i)
    for (const Box& b : k.blocks.at(instances[i].block).boxes) world[i].push_back(transformed(b, instances[i].T));

  for (size_t i = 0; i < instances.size(); ++i) {
    const Inst& in = instances[i];
    InstanceTexels t;
    t.name = in.name, t.block = in.block, t.samples = samples;
    t.ref = instanceEntry(s.refManifest, in.name);
    const ExrImage pos = readExr(k.dir / "baked" / (in.block + ".position.exr"));
    const ExrImage nrm = readExr(k.dir / "baked" / (in.block + ".normal.exr"));
    const std::vector<float> vPlane = mapOf(planeDir, mPlane, in.name), vPlain = mapOf(plainDir, mPlain, in.name);
    const std::vector<float> vRef = mapOf(refDir, s.refManifest, in.name);
    const std::vector<float> mask = mapOf(refDir, s.refManifest, in.name, "hidden");
    const glm::dmat3 N = glm::inverseTranspose(glm::dmat3(in.T));
    for (size_t x = 0; x < vRef.size(); ++x) {
      if ((*pos.plane("A"))[x] <= 0.5f) continue;
      const glm::dvec3 p(in.T * glm::dvec4((*pos.plane("R"))[x], (*pos.plane("G"))[x], (*pos.plane("B"))[x], 1.0));
      const glm::dvec3 n = glm::normalize(N * glm::dvec3((*nrm.plane("R"))[x], (*nrm.plane("G"))[x], (*nrm.plane("B"))[x]));
      t.texel.push_back(x);
      t.p.push_back(p), t.n.push_back(n);
      t.plane.push_back(vPlane[x]), t.plain.push_back(vPlain[x]), t.V.push_back(vRef[x]);
      t.hidden.push_back(mask[x] > 0.5f);
      // Pressed: the segment from just behind the texel to half the contact distance along n enters
      // another box shrunk by 1 mm (so edges and corners, where the probe's verdict is a matter of
      // rounding, do not count). Clear: every other box is farther than the contact distance + 1 mm.
      // "Other" includes the instance's own boxes but the one the texel lies on (a chair's leg top
      // pressed against its seat is enclosed).
      const int own = faceBox(world[i], p, n);
      EXPECT_GE(own, 0) << in.name << " texel " << x << " lies on no face of its boxes";
      bool pressed = false, clear = true;
      for (size_t j = 0; j < instances.size(); ++j)
        for (size_t b = 0; b < world[j].size(); ++b) {
          if (j == i && int(b) == own) continue;
          pressed = pressed || segmentMeetsBox(p - 2.5e-4 * n, p + 0.5 * kContact * n, grown(world[j][b], -1e-3));
          clear = clear && distanceToBox(p, world[j][b]) > kContact + 1e-3;
        }
      t.pressed.push_back(pressed), t.clear.push_back(clear);
    }
    s.inst.push_back(std::move(t));
  }
  return s;
}

struct Figures {
  size_t texels = 0;
  double rms = 0, max = 0;
  double noiseRms = 0, noiseMax = 0;  // the reference's standard error sqrt(V (1 - V) / N)
  double agrestiRms = 0;              // the same estimated as the bake does (Agresti-Coull, conservative)
};

// Visible texels (covered, not hidden by the reference's mask), pooled over the instances.
Figures visibleFigures(const Scene& s, bool plain) {
  Figures f;
  double s2 = 0, n2 = 0, a2 = 0;
  for (const InstanceTexels& t : s.inst)
    for (size_t k = 0; k < t.V.size(); ++k) {
      if (t.hidden[k]) continue;
      const double e = double(plain ? t.plain[k] : t.plane[k]) - double(t.V[k]);
      const uint64_t hits = uint64_t(std::llround((1.0 - double(t.V[k])) * t.samples));
      const double v = double(t.V[k]), sigma = std::sqrt(v * (1 - v) / t.samples);
      const double agresti = aoStandardError(hits, uint64_t(t.samples));
      s2 += e * e, n2 += sigma * sigma, a2 += agresti * agresti;
      f.max = std::max(f.max, std::fabs(e)), f.noiseMax = std::max(f.noiseMax, sigma);
      ++f.texels;
    }
  if (f.texels)
    f.rms = std::sqrt(s2 / double(f.texels)), f.noiseRms = std::sqrt(n2 / double(f.texels)),
    f.agrestiRms = std::sqrt(a2 / double(f.texels));
  return f;
}

// The analytic contact test against the reference's mask: every pressed texel is hidden and no clear
// one is. Returns the texels in neither class (edges and corners of contacts) and how many of them are
// hidden.
std::pair<size_t, size_t> expectHiddenIsContact(const Scene& s) {
  size_t between = 0, betweenHidden = 0;
  for (const InstanceTexels& t : s.inst) {
    size_t pressedVisible = 0, clearHidden = 0, hidden = 0;
    for (size_t k = 0; k < t.V.size(); ++k) {
      hidden += t.hidden[k];
      if (t.pressed[k] && !t.hidden[k]) {
        if (++pressedVisible <= 3)
          ADD_FAILURE() << t.name << ": pressed texel at (" << t.p[k].x << ", " << t.p[k].y << ", " << t.p[k].z
                        << ") n (" << t.n[k].x << ", " << t.n[k].y << ", " << t.n[k].z << ") is not hidden";
      } else if (t.clear[k] && t.hidden[k]) {
        if (++clearHidden <= 3)
          ADD_FAILURE() << t.name << ": texel at (" << t.p[k].x << ", " << t.p[k].y << ", " << t.p[k].z << ") n ("
                        << t.n[k].x << ", " << t.n[k].y << ", " << t.n[k].z << ") is hidden but clear of every other box";
      } else if (!t.pressed[k] && !t.clear[k]) {
        ++between, betweenHidden += t.hidden[k];
      }
    }
    EXPECT_EQ(pressedVisible, 0u) << t.name;
    EXPECT_EQ(clearHidden, 0u) << t.name;
    EXPECT_EQ(t.ref["hiddenTexels"].get<size_t>(), hidden) << t.name;  // the manifest counts the mask
  }
  return {between, betweenHidden};
}

// Texels of an instance matching a predicate on world position and normal.
template <class Pred>
std::vector<size_t> select(const InstanceTexels& t, Pred pred) {
  std::vector<size_t> out;
  for (size_t k = 0; k < t.V.size(); ++k)
    if (pred(t.p[k], t.n[k])) out.push_back(k);
  return out;
}

bool along(glm::dvec3 n, glm::dvec3 axis) { return glm::dot(n, axis) > 0.99; }

const InstanceTexels& instanceOf(const Scene& s, const std::string& name) {
  for (const auto& t : s.inst)
    if (t.name == name) return t;
  throw std::runtime_error("no instance " + name);
}

// Prints and returns the scene's figures; checks that compare's visible figures are the same.
std::pair<Figures, Figures> report(const Scene& s, const char* scene) {
  const Figures plane = visibleFigures(s, false), plain = visibleFigures(s, true);
  std::printf("%s: %zu visible texels; plane RMS %.4f max %.4f; plain RMS %.4f max %.4f; reference noise RMS %.4f "
              "(Agresti %.4f) max %.4f\n",
              scene, plane.texels, plane.rms, plane.max, plain.rms, plain.max, plane.noiseRms, plane.agrestiRms, plane.noiseMax);
  const json& c = s.cmpPlane["overall"];
  EXPECT_EQ(c["texels"].get<size_t>(), plane.texels);
  EXPECT_NEAR(c["rms"].get<double>(), plane.rms, 1e-6);
  EXPECT_NEAR(c["maxAbs"].get<double>(), plane.max, 1e-6);
  EXPECT_NEAR(s.cmpPlain["overall"]["rms"].get<double>(), plain.rms, 1e-6);
  return {plane, plain};
}

// The bounds on a scene's visible figures: the assembled maps' (default settings) RMS and max, each at
// least three times the reference's own error there (sqrt(V (1 - V) / N) over the visible texels: the
// manifest's rmsError also counts the hidden ones, among them the edges of a contact, where half the
// rays run into the neighbour), and the plane lookup no worse than the plain one by more than that.
void expectWithin(const Figures& plane, const Figures& plain, double rmsBound, double maxBound) {
  EXPECT_LE(3 * plane.noiseRms, rmsBound) << "the reference needs more rays";
  EXPECT_LE(3 * plane.noiseMax, maxBound) << "the reference needs more rays";
  EXPECT_LE(plane.rms, rmsBound);
  EXPECT_LE(plane.max, maxBound);
  EXPECT_LE(plane.rms, plain.rms + plane.noiseRms);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Scenes against the reference. The bounds of scenes 2 to 4 are the measured figures (fixed seeds: the
// runs are deterministic) times about 1.25, rounded.

TEST(Seams, CoplanarWallsEndToEnd) {
  // Two walls end to end, the second's start face pressed against the first's end face; no floor. The
  // truth is V = 1 on every face but the pressed ones (the boxes are convex and coplanar).
  Kit k = bakeKit("seams-coplanar", {wallDef()});
  Scene s = runScene(k, "walls", {{"w1", "wall", glm::dmat4(1.0)}, {"w2", "wall", translate(3.8, 0, 0)}}, 1024);
  auto [plane, plain] = report(s, "coplanar walls");
  auto [between, betweenHidden] = expectHiddenIsContact(s);
  std::printf("  texels at the contact's edges: %zu, hidden %zu\n", between, betweenHidden);
  for (const char* name : {"w1", "w2"}) {
    const InstanceTexels& t = instanceOf(s, name);
    const glm::dvec3 toOther = std::string(name) == "w1" ? glm::dvec3(1, 0, 0) : glm::dvec3(-1, 0, 0);
    const std::vector<size_t> end =
        select(t, [&](glm::dvec3 p, glm::dvec3 n) { return along(n, toOther) && std::fabs(p.x - 3.8) < 1e-4; });
    size_t endHidden = 0, hidden = 0, notOne = 0;
    for (size_t k2 : end) endHidden += t.hidden[k2];
    // Reference V = 1 within 3 standard errors of a texel none of whose rays hit (0.0014 at 1024 rays).
    const double sigma = aoStandardError(0, uint64_t(t.samples));
    for (size_t k2 = 0; k2 < t.V.size(); ++k2) {
      hidden += t.hidden[k2];
      if (!t.hidden[k2]) notOne += t.V[k2] < 1.0 - 3 * sigma;
    }
    std::printf("  %s: end face %zu texels (%zu hidden); hidden %zu (contact %zu, enclosed %zu)\n", name, end.size(),
                endHidden, hidden, t.ref["contactTexels"].get<size_t>(), t.ref["enclosedTexels"].get<size_t>());
    EXPECT_GT(end.size(), 2000u);
    EXPECT_EQ(endHidden, end.size()) << name;   // the whole pressed face (its edges included)
    EXPECT_LE(hidden, end.size() + 4) << name;  // and next to nothing else (measured: nothing)
    EXPECT_EQ(notOne, 0u) << name;
  }
  // The issue's bound on a flush seam (measured 0.0042, RMS 0.0005); the plain lookup blends in the
  // corners behind the faces (measured 0.073, the figure the issue quotes).
  EXPECT_LE(3 * plane.noiseMax, 0.01);
  EXPECT_LE(plane.max, 0.01);
  EXPECT_GT(plain.max, 0.03);
}

TEST(Seams, LCornerOnAFloor) {
  // Wall a runs along x at the back of a 4 x 4 m floor slab, wall b along z at its left; b's start face
  // presses against a's front face at the corner, both stand on the slab.
  Kit k = bakeKit("seams-lcorner", {wallDef(), slabDef()});
  Scene s = runScene(k, "lcorner",
                     {{"floor", "slab", glm::dmat4(1.0)},
                      {"a", "wall", translate(-2, 0, -1.9)},
                      {"b", "wall", translate(-1.9, 0, -1.8) * rotateY(-90)}},
                     1024);
  auto [plane, plain] = report(s, "L-corner on a floor");
  auto [between, betweenHidden] = expectHiddenIsContact(s);
  std::printf("  texels at the contact's edges: %zu, hidden %zu\n", between, betweenHidden);
  for (const char* w : {"a", "b"}) {
    const InstanceTexels& t = instanceOf(s, w);
    const auto bottom = select(t, [](glm::dvec3, glm::dvec3 n) { return along(n, {0, -1, 0}); });
    size_t h = 0;
    for (size_t k2 : bottom) h += t.hidden[k2];
    EXPECT_EQ(h, bottom.size()) << w << ": the wall's foot stands on the floor";
  }
  const InstanceTexels& b = instanceOf(s, "b");
  const auto start = select(b, [](glm::dvec3 p, glm::dvec3 n) { return along(n, {0, 0, -1}) && std::fabs(p.z + 1.8) < 1e-4; });
  size_t h = 0;
  for (size_t k2 : start) h += b.hidden[k2];
  EXPECT_GT(start.size(), 2000u);
  EXPECT_EQ(h, start.size()) << "b's start face presses against a";
  // Measured: RMS 0.0092 (plain 0.0243), max 0.211 (plain the same) on b's face in the inner corner's
  // top texel row (reference V 0.50, assembled 0.71); the floor 7 mm from a's foot is 0.16 too dark
  // (0.35 against 0.51). Before the slab's grid points on its top face were traced from just above it
  // (they lay inside the slab by rounding and were filled from the layer 0.2 m up), RMS 0.0145, max 0.289
  // on a's bottom texel row 2 cm above the slab (assembled 0.84, reference 0.56).
  expectWithin(plane, plain, 0.012, 0.27);  // RMS: three times the reference noise (0.0039)
}

TEST(Seams, CrateOnAFloor) {
  Kit k = bakeKit("seams-crate", {crateDef(), slabDef()});
  Scene s = runScene(k, "crate", {{"floor", "slab", glm::dmat4(1.0)}, {"crate", "crate", glm::dmat4(1.0)}}, 4096);
  auto [plane, plain] = report(s, "crate on a floor");
  auto [between, betweenHidden] = expectHiddenIsContact(s);
  std::printf("  texels at the contact's edges: %zu, hidden %zu\n", between, betweenHidden);
  const InstanceTexels& crate = instanceOf(s, "crate");
  size_t bottom = 0, bottomHidden = 0, otherHidden = 0;
  for (size_t k2 = 0; k2 < crate.V.size(); ++k2) {
    if (along(crate.n[k2], {0, -1, 0})) ++bottom, bottomHidden += crate.hidden[k2];
    else otherHidden += crate.hidden[k2];
  }
  EXPECT_GT(bottom, 400u);
  EXPECT_EQ(bottomHidden, bottom);
  EXPECT_EQ(otherHidden, 0u) << "a texel on the crate's sides or top is hidden";
  const InstanceTexels& floor = instanceOf(s, "floor");
  size_t under = 0, underHidden = 0, hidden = 0;
  for (size_t k2 = 0; k2 < floor.V.size(); ++k2) {
    hidden += floor.hidden[k2];
    if (along(floor.n[k2], {0, 1, 0}) && std::fabs(floor.p[k2].x) < 0.49 && std::fabs(floor.p[k2].z) < 0.49)
      ++under, underHidden += floor.hidden[k2];
  }
  EXPECT_GT(under, 100u);
  EXPECT_EQ(underHidden, under);
  std::printf("  floor: %zu texels under the crate (%zu hidden), %zu hidden in all\n", under, underHidden, hidden);
  EXPECT_LE(hidden, under + 2 * (9 + 14) + 4);  // the footprint (9 x 14 texels) and at most its border rows
  // Measured: RMS 0.0047 (plain 0.0050; 0.0083 before the slab's on-face grid points were retraced),
  // max 0.123 (plain the same) on the floor 1 cm from the crate's sides (reference V 0.51, assembled
  // 0.39): the crate's grid corners in front of the floor's plane there are interior points of the
  // crate, so the lookup is in the Facing case (the plain sample, which blends in the corners under the
  // floor). The RMS bound is the reference's: three times its noise (0.0025).
  expectWithin(plane, plain, 0.0078, 0.155);
}

TEST(Seams, CrateTwoCentimetresFromAWallOnAFloor) {
  // Three instances: a crate standing on a floor slab 2 cm in front of a wall that stands on the same slab.
  // The crate's back face faces the wall nearer than one grid cell; the wall's grid points under its foot
  // lie inside the slab. Those corners are left out of the plane lookup (their values are the inside of a
  // third block), so the back face's lowest rows keep the wall's occlusion. The slab's grid cannot say so
  // (it is thinner than a cell: its layers fall on its faces, none inside it); the slab is its box, and a
  // point strictly inside the box of such a block is inside its solid.
  Kit k = bakeKit("seams-crate-wall", {crateDef(), slabDef(), wallDef()});
  Scene s = runScene(k, "cratewall",
                     {{"floor", "slab", glm::dmat4(1.0)},
                      {"wall", "wall", translate(-2, 0, -1.9)},
                      {"crate", "crate", translate(0, 0, -1.8 + 0.02 + 0.5)}},
                     1024);
  auto [plane, plain] = report(s, "crate 2 cm from a wall on a floor");
  expectHiddenIsContact(s);
  // The crate's back face: the truth is nearly fully occluded (a 2 cm gap to a 3 m wall).
  const InstanceTexels& crate = instanceOf(s, "crate");
  const auto back = select(crate, [](glm::dvec3, glm::dvec3 n) { return along(n, {0, 0, -1}); });
  auto rmsOn = [&](const std::vector<size_t>& texels, const std::vector<float>& assembled) {
    double s2 = 0;
    size_t n = 0;
    for (size_t k2 : texels)
      if (!crate.hidden[k2]) s2 += std::pow(double(assembled[k2]) - crate.V[k2], 2), ++n;
    return std::sqrt(s2 / double(std::max<size_t>(n, 1)));
  };
  const double backPlane = rmsOn(back, crate.plane), backPlain = rmsOn(back, crate.plain);
  std::printf("  crate's back face: %zu texels, RMS plane %.4f plain %.4f\n", back.size(), backPlane, backPlain);
  EXPECT_GT(back.size(), 500u);
  // Measured: the back face RMS 0.0272 (plain 0.0676; 0.0638 when only the slab's grid decides which of
  // the wall's corners lie inside it, as before the box rule); the scene RMS 0.0125 (plain 0.0212; 0.0157
  // without the box rule), max 0.219 on the back face's bottom texel row (assembled 0.22, reference 0).
  // That row is the product rule's error: alone, the wall occludes about the upper half of its
  // hemisphere and the floor the lower half, so V = (1 - 1/2)(1 - 1/2) where the closed gap makes the
  // truth 0.
  EXPECT_LE(backPlane, 0.035);
  EXPECT_LT(backPlane, backPlain - 0.002);
  expectWithin(plane, plain, 0.015, 0.28);
}

TEST(Seams, CrateTwoCentimetresFromAPanelThinnerThanACell) {
  // A panel 4 cm thick (z in [-0.02, 0.02]) and a crate whose back face stands 2 cm in front of it. The
  // panel's grid (6 m longest axis, 32 points; z: 12 points over 2.04 m, spacing 0.185 m) has its layers
  // at z = -0.093 and 0.093: the corners in front of the crate's back face (normal -z) lie on the
  // panel's far side, where the panel's occlusion points away from the crate; the corners that see the
  // panel from the crate's side lie 5 cm behind the back face, inside the crate. Leaving those out as
  // behind the plane gave the back face no occlusion from the panel (V 1 where the truth is near 0).
  // They count, since their occluded direction points into the back face's half-space.
  const BlockDef panel{"panel", {{{0, 0, -0.02}, {4, 3, 0.02}}}, {}};
  Kit k = bakeKit("seams-panel", {crateDef(), panel});
  const AoGrid g = readGridFile(k.dir / "baked" / "panel.grid.exr").grid;
  ASSERT_EQ(g.res.z, 12);
  Scene s = runScene(k, "cratepanel", {{"panel", "panel", glm::dmat4(1.0)}, {"crate", "crate", translate(2, 0, 0.54)}}, 1024);
  auto [plane, plain] = report(s, "crate 2 cm from a thin panel");
  expectHiddenIsContact(s);
  const InstanceTexels& crate = instanceOf(s, "crate");
  const auto back = select(crate, [](glm::dvec3, glm::dvec3 n) { return along(n, {0, 0, -1}); });
  double s2 = 0, mean = 0, meanRef = 0;
  for (size_t k2 : back) {
    s2 += std::pow(double(crate.plane[k2]) - crate.V[k2], 2);
    mean += crate.plane[k2], meanRef += crate.V[k2];
  }
  const double n = double(std::max<size_t>(back.size(), 1));
  std::printf("  crate's back face: %zu texels, mean V assembled %.4f reference %.4f, RMS %.4f\n", back.size(),
              mean / n, meanRef / n, std::sqrt(s2 / n));
  EXPECT_GT(back.size(), 500u);
  // Measured: back face mean V 0.0905 against 0.0283, RMS 0.130 (0.978 with those corners left out:
  // V = 1.000); the scene RMS 0.0256 (0.181 left out), max 0.469 as the plain lookup's.
  EXPECT_LE(std::sqrt(s2 / n), 0.16);
  expectWithin(plane, plain, 0.032, 0.59);
}

TEST(Seams, PostBetweenTwoWalls) {
  // The kit's straight run: wall, post, wall, the post as thick as the walls (its faces flush with
  // theirs); no floor, so the truth is V = 1 on every visible texel.
  Kit k = bakeKit("seams-post", {wallDef(), postDef()});
  Scene s = runScene(k, "post",
                     {{"w1", "wall", translate(-3.9, 0, 0)}, {"post", "post", glm::dmat4(1.0)}, {"w2", "wall", translate(0.1, 0, 0)}},
                     1024);
  auto [plane, plain] = report(s, "post between two walls");
  auto [between, betweenHidden] = expectHiddenIsContact(s);
  std::printf("  texels at the contact's edges: %zu, hidden %zu\n", between, betweenHidden);
  const InstanceTexels& post = instanceOf(s, "post");
  size_t sides = 0, sidesHidden = 0, otherHidden = 0;
  for (size_t k2 = 0; k2 < post.V.size(); ++k2) {
    if (std::fabs(post.n[k2].x) > 0.99) ++sides, sidesHidden += post.hidden[k2];
    else otherHidden += post.hidden[k2];
  }
  std::printf("  post: %zu texels on its pressed sides (%zu hidden), %zu hidden elsewhere\n", sides, sidesHidden, otherHidden);
  EXPECT_GT(sides, 1000u);
  EXPECT_EQ(sidesHidden, sides);
  EXPECT_EQ(otherHidden, 0u);
  for (const auto& t : s.inst)
    for (size_t k2 = 0; k2 < t.V.size(); ++k2) {
      if (!t.hidden[k2]) {
        ASSERT_EQ(t.V[k2], 1.0f) << t.name << ": nothing can occlude a visible face here";
      }
    }
  // Measured: RMS 0.0011, max 0.0065 (plain RMS 0.023, max 0.121).
  expectWithin(plane, plain, 0.0014, 0.0082);
  EXPECT_GT(plain.max, 0.03);  // what the plane lookup fixes
}

TEST(Seams, ChairOnAFloor) {
  // The chair's feet stand on a floor quad: a literal reference offsets their ray origins below the quad,
  // the rays escape and it calls the feet open; the contact probe hides them. (On a closed slab the
  // origins start inside the slab, the rays hit its back faces and the literal feet come out dark,
  // V 0.03 to 0.05, and enclosed: a thin floor is the case the probe is for.)
  Kit k = bakeKit("seams-chair", {chairDef(), floorQuadDef()});
  const std::vector<Inst> level = {{"floor", "floorquad", glm::dmat4(1.0)}, {"chair", "chair", translate(0.3, 0, -0.2)}};
  Scene s = runScene(k, "chair", level, 1024);
  auto [plane, plain] = report(s, "chair on a floor");
  auto [between, betweenHidden] = expectHiddenIsContact(s);
  std::printf("  texels at the contact's edges: %zu, hidden %zu\n", between, betweenHidden);
  const InstanceTexels& chair = instanceOf(s, "chair");
  const auto feet = select(chair, [](glm::dvec3 p, glm::dvec3 n) { return along(n, {0, -1, 0}) && std::fabs(p.y) < 1e-4; });
  size_t feetHidden = 0;
  for (size_t k2 : feet) feetHidden += chair.hidden[k2];
  std::printf("  chair: hidden %zu (contact %zu, enclosed %zu); feet %zu texels, %zu hidden\n",
              chair.ref["hiddenTexels"].get<size_t>(), chair.ref["contactTexels"].get<size_t>(),
              chair.ref["enclosedTexels"].get<size_t>(), feet.size(), feetHidden);
  EXPECT_GE(chair.ref["contactTexels"].get<size_t>(), feet.size());
  EXPECT_GT(feet.size(), 4u * 50);
  EXPECT_EQ(feetHidden, feet.size());
  // Plane no worse than plain (the bounds are the other scenes' business; measured RMS 0.0178, max 0.12
  // on the floor under the seat; 0.027, max 0.17 on the legs' bottom texel rows before the quad's grid
  // points on it took both sides' A).
  EXPECT_LE(plane.rms, plain.rms + plane.noiseRms);

  // The literal reference (contactFraction 0): no texel hidden, and the feet open. No ray of theirs hits
  // anything, so a few rays per texel show it.
  ReferenceOptions literal;
  literal.samples = 64;
  literal.contactFraction = 0;
  const json m = referenceLevel(k.dir / "chair.json", k.dir / "chair-literal", literal);
  EXPECT_EQ(m["totals"]["hiddenTexels"], 0);
  const std::vector<float> V = mapOf(k.dir / "chair-literal", m, "chair");
  double lowest = 1;
  for (size_t k2 : feet) lowest = std::min(lowest, double(V[chair.texel[k2]]));
  std::printf("  literal reference: the feet's lowest V %.4f\n", lowest);
  EXPECT_GT(lowest, 0.5);  // open: the bug the contact probe fixes
}

// ---------------------------------------------------------------------------------------------------
// AoGrid::samplePlane on a hand-made grid

namespace {

// 3 x 3 x 3 points over [0, 2]^3 (spacing 1), A and d set per point by `fill`.
AoGrid handGrid(const std::function<void(int, int, int, float&, glm::vec3&)>& fill) {
  AoGrid g;
  g.res = {3, 3, 3};
  g.bounds.lo = glm::vec3(0), g.bounds.hi = glm::vec3(2);
  g.A.assign(g.points(), 0.0f);
  g.d.assign(g.points(), glm::vec3(0.0f));
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) fill(i, j, k, g.A[g.index(i, j, k)], g.d[g.index(i, j, k)]);
  return g;
}

// Layer j of the hand grid: A = 0.1 + 0.01 i + 0.02 k + 0.3 j, d = +y (behind layers are darker).
void layered(int i, int j, int k, float& A, glm::vec3& d) {
  A = 0.1f + 0.01f * float(i) + 0.02f * float(k) + 0.3f * float(j);
  d = {0, 1, 0};
}

double bilinear(double a00, double a10, double a01, double a11, double tx, double tz) {
  return (1 - tx) * (1 - tz) * a00 + tx * (1 - tz) * a10 + (1 - tx) * tz * a01 + tx * tz * a11;
}

}  // namespace

TEST(SamplePlane, ReceiverOnAGridLayerGetsThatLayer) {
  // (a) p on the plane y = 1 through a layer of grid points: the lookup is that layer's bilinear
  // interpolation whichever way the receiver faces; the layers above and below carry no weight.
  const AoGrid g = handGrid(layered);
  const glm::dvec3 p(0.25, 1.0, 0.75);
  const double want = bilinear(g.A[g.index(0, 1, 0)], g.A[g.index(1, 1, 0)], g.A[g.index(0, 1, 1)], g.A[g.index(1, 1, 1)], 0.25, 0.75);
  for (glm::dvec3 n : {glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0)}) {
    GridSample plane, plain;
    ASSERT_EQ(g.samplePlane(p, n, 0.0, plane, plain), PlaneLookup::Plane);
    EXPECT_NEAR(plane.A, want, 1e-6);
    EXPECT_NEAR(plain.A, want, 1e-6);
    EXPECT_NEAR(plane.d.y, 1.0, 1e-6);
  }
  // At a grid point: that point's values exactly.
  GridSample plane, plain;
  ASSERT_EQ(g.samplePlane({1, 1, 1}, {0, 0, 1}, 0.0, plane, plain), PlaneLookup::Plane);
  EXPECT_EQ(plane.A, g.A[g.index(1, 1, 1)]);
  EXPECT_EQ(plain.A, g.A[g.index(1, 1, 1)]);
}

TEST(SamplePlane, CornersBehindThePlaneDoNotDarken) {
  // (b) p halfway between layers 0 and 1 (A 0.1.. and 0.4..): the layer behind the receiver's plane
  // gets no weight, so a receiver facing away from the darker layer is not darkened by it.
  const AoGrid g = handGrid(layered);
  const glm::dvec3 p(0.25, 0.5, 0.75);
  auto layer = [&](int j) {
    return bilinear(g.A[g.index(0, j, 0)], g.A[g.index(1, j, 0)], g.A[g.index(0, j, 1)], g.A[g.index(1, j, 1)], 0.25, 0.75);
  };
  GridSample plane, plain;
  // Facing -y: the corners at y = 1 (A 0.4..0.46) lie behind the plane y = 0.5.
  ASSERT_EQ(g.samplePlane(p, {0, -1, 0}, 0.0, plane, plain), PlaneLookup::Plane);
  EXPECT_NEAR(plane.A, layer(0), 1e-6);                        // 0.1 + 0.0025 + 0.015 = 0.1175
  EXPECT_NEAR(plane.A, 0.1175, 1e-6);
  EXPECT_NEAR(plain.A, 0.5 * layer(0) + 0.5 * layer(1), 1e-6);  // the plain lookup blends both: 0.2675
  EXPECT_GT(plain.A, plane.A + 0.1);
  // Facing +y: the corners at y = 0 are behind the plane, but their occluded direction (+y) points into
  // the receiver's half-space (what they see lies in front of it: a panel thinner than a cell between
  // the receiver and the corners in front), so they count: the plain value.
  ASSERT_EQ(g.samplePlane(p, {0, 1, 0}, 0.0, plane, plain), PlaneLookup::Plane);
  EXPECT_NEAR(plane.A, plain.A, 1e-6);
  // A slanted normal: n = (1, 0.5, 0)/|.| through p keeps the corners with (x - 0.25) + (y - 0.5)/2 >= 0:
  // (1, 0, *) and (0, 1, *) (on the plane), (1, 1, *), leaving out (0, 0, *), whose d . n = 0.447 is
  // below 1/2. Weights (tx, ty) = (0.25, 0.5), tz = 0.75.
  ASSERT_EQ(g.samplePlane(p, glm::normalize(glm::dvec3(1, 0.5, 0)), 0.0, plane, plain), PlaneLookup::Plane);
  double wa = 0, wA = 0;
  for (int c = 0; c < 8; ++c) {
    const int i = c & 1, j = (c >> 1) & 1, kk = (c >> 2) & 1;
    if (i == 0 && j == 0) continue;
    const double w = (i ? 0.25 : 0.75) * 0.5 * (kk ? 0.75 : 0.25);
    wa += w, wA += w * g.A[g.index(i, j, kk)];
  }
  EXPECT_NEAR(plane.A, wA / wa, 1e-6);
  // Tilted further toward +y (d . n = 0.6 >= 1/2), the same corners count again: the plain value.
  ASSERT_EQ(g.samplePlane(p, glm::dvec3(0.8, 0.6, 0), 0.0, plane, plain), PlaneLookup::Plane);
  EXPECT_NEAR(plane.A, plain.A, 1e-6);
}

TEST(SamplePlane, InteriorCornerInFrontIsFacing) {
  // (c) A corner in front of the plane that is an interior point of the neighbour (A > 0, no direction):
  // Facing, with the plain sample set. Behind the plane the same corner does not count.
  const AoGrid g = handGrid([](int i, int j, int k, float& A, glm::vec3& d) {
    layered(i, j, k, A, d);
    if (i == 1 && j == 1 && k == 1) A = 0.8f, d = glm::vec3(0);
  });
  const glm::dvec3 p(0.25, 0.5, 0.75);
  GridSample plane, plain;
  EXPECT_EQ(g.samplePlane(p, {0, 1, 0}, 0.0, plane, plain), PlaneLookup::Facing);
  EXPECT_EQ(plane.A, 0.0f);
  float A;
  glm::vec3 d;
  ASSERT_TRUE(g.sample(p, A, d));
  EXPECT_NEAR(plain.A, A, 1e-6);
  EXPECT_NEAR(glm::length(plain.d - d), 0.0, 1e-6);
  EXPECT_EQ(g.samplePlane(p, {0, -1, 0}, 0.0, plane, plain), PlaneLookup::Plane);
  // An interior point with A = 0 (nothing to fill) is no solid: Plane.
  const AoGrid empty = handGrid([](int i, int j, int k, float& A, glm::vec3& d) {
    layered(i, j, k, A, d);
    if (i == 1 && j == 1 && k == 1) A = 0.0f, d = glm::vec3(0);
  });
  EXPECT_EQ(empty.samplePlane(p, {0, 1, 0}, 0.0, plane, plain), PlaneLookup::Plane);
}

TEST(SamplePlane, NoCornerInFrontOnlyWithANegativeOffset) {
  // (d) For p inside the box and a unit normal, the trilinear weights at q = p + offset n (clamped into
  // the box) average to q, so sum w (corner - p) . n = (q - p) . n >= 0 for offset >= 0 (clamping only
  // shortens each component): some corner with weight is in front of the plane, and NoCornerInFront
  // cannot happen (the assembly accepts offsets in [0, 1] spacings). A sweep over points inside cells, on
  // cell faces, edges and the box's faces, with normals pointing anywhere (out of the box included),
  // never gets it; a negative offset does, and then the result is the plain sample at p: finite.
  const AoGrid g = handGrid(layered);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0, 2), s(-1, 1);
  size_t counts[4] = {0, 0, 0, 0};
  for (int trial = 0; trial < 20000; ++trial) {
    glm::dvec3 p(u(rng), u(rng), u(rng)), n(s(rng), s(rng), s(rng));
    for (int a = 0; a < 3; ++a)
      if (trial % (a + 2) == 0) p[a] = std::round(p[a]);  // on cell faces, edges, corners, the box's faces
    if (glm::length(n) < 1e-3) continue;
    n = glm::normalize(n);
    GridSample plane, plain;
    for (double offset : {0.0, 0.5, 1.0}) {
      const PlaneLookup how = g.samplePlane(p, n, offset, plane, plain);
      ++counts[int(how)];
      ASSERT_TRUE(std::isfinite(plane.A) && std::isfinite(plain.A));
    }
  }
  EXPECT_EQ(counts[int(PlaneLookup::NoCornerInFront)], 0u);
  EXPECT_EQ(counts[int(PlaneLookup::Outside)], 0u);
  EXPECT_GT(counts[int(PlaneLookup::Plane)], 50000u);
  // A degenerate normal (zero) keeps every corner: the plain value.
  GridSample plane, plain;
  EXPECT_EQ(g.samplePlane({0.25, 0.5, 0.75}, {0, 0, 0}, 0.0, plane, plain), PlaneLookup::Plane);
  EXPECT_NEAR(plane.A, plain.A, 1e-6);
  // p on the box's top face, n out of the box: the top layer, in front (on the plane).
  EXPECT_EQ(g.samplePlane({0.5, 2.0, 0.5}, {0, 1, 0}, 0.0, plane, plain), PlaneLookup::Plane);
  EXPECT_NEAR(plane.A, bilinear(g.A[g.index(0, 2, 0)], g.A[g.index(1, 2, 0)], g.A[g.index(0, 2, 1)], g.A[g.index(1, 2, 1)], 0.5, 0.5), 1e-6);
  // A negative offset moves the cell behind the plane (a receiver facing -y, away from the grid's
  // occluded direction +y, so no corner behind counts).
  EXPECT_EQ(g.samplePlane({0.5, 0.9, 0.5}, {0, -1, 0}, -1.0, plane, plain), PlaneLookup::NoCornerInFront);
  float A;
  glm::vec3 d;
  ASSERT_TRUE(g.sample({0.5, 0.9, 0.5}, A, d));
  EXPECT_NEAR(plain.A, A, 1e-6);
  EXPECT_EQ(plane.A, 0.0f);
  EXPECT_TRUE(std::isfinite(plain.A) && std::isfinite(plain.d.x));
}

TEST(SamplePlane, BlockBoxIsTheGridBoxLessD) {
  // The box the compositor tests a receiver's tangent plane against: the grid box less D on each side,
  // never smaller than the block's (grown by a relative 1e-6), and none with an unbounded D or a box
  // tighter than 2 D.
  AoGrid g;
  g.res = {4, 4, 4};
  g.bounds.lo = glm::vec3(-2.9f, -1.0f, -1.1f), g.bounds.hi = glm::vec3(2.9f, 4.0f, 1.1f);
  g.distance = 1.0f;
  Box3 b;
  ASSERT_TRUE(g.blockBox(b));
  const glm::vec3 lo(-1.9f, 0.0f, -0.1f), hi(1.9f, 3.0f, 0.1f);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(b.lo[a], lo[a]) << a;
    EXPECT_GE(b.hi[a], hi[a]) << a;
    EXPECT_NEAR(b.lo[a], lo[a], 1e-5) << a;
    EXPECT_NEAR(b.hi[a], hi[a], 1e-5) << a;
  }
  g.distance = INFINITY;
  EXPECT_FALSE(g.blockBox(b));
  g.distance = 1.2f;  // the z extent (2.2) is less than 2 D
  EXPECT_FALSE(g.blockBox(b));
}

TEST(SamplePlane, OutsideGivesNothing) {
  // (e) Outside the box: A = 0 and no direction in both samples, for sample() too.
  const AoGrid g = handGrid(layered);
  GridSample plane, plain;
  for (glm::dvec3 p : {glm::dvec3(-0.01, 1, 1), glm::dvec3(1, 2.01, 1), glm::dvec3(1, 1, 1e9)}) {
    EXPECT_EQ(g.samplePlane(p, {0, 1, 0}, 0.5, plane, plain), PlaneLookup::Outside);
    EXPECT_EQ(plane.A, 0.0f);
    EXPECT_EQ(plain.A, 0.0f);
    EXPECT_EQ(plain.d, glm::vec3(0));
    float A = 1;
    glm::vec3 d(1);
    EXPECT_FALSE(g.sample(p, A, d));
    EXPECT_EQ(A, 0.0f);
    EXPECT_EQ(d, glm::vec3(0));
  }
}

TEST(SamplePlane, ZeroDirectionDropsOutOfTheLookup) {
  // (f) A 2 x 2 x 2 grid over [0, 1]^3, all empty but three corners of the bottom face: (0,0,0) A 0.4
  // d +x, (0,1,0) A 0.2 d +y, and (1,0,0) A 0.8 with no direction (an interior point). At p =
  // (0.5, 0.5, 0) the four bottom corners weigh 1/4 each (the top face none).
  AoGrid g;
  g.res = {2, 2, 2};
  g.bounds.lo = glm::vec3(0), g.bounds.hi = glm::vec3(1);
  g.A.assign(8, 0.0f);
  g.d.assign(8, glm::vec3(0));
  g.A[g.index(0, 0, 0)] = 0.4f, g.d[g.index(0, 0, 0)] = {1, 0, 0};
  g.A[g.index(0, 1, 0)] = 0.2f, g.d[g.index(0, 1, 0)] = {0, 1, 0};
  g.A[g.index(1, 0, 0)] = 0.8f;
  const glm::dvec3 p(0.5, 0.5, 0);
  // Plain (the thesis's lookup): A counts the interior corner; d is the normalized sum of the weighted
  // directions, to which it adds nothing: (1, 1, 0)/sqrt 2, not tilted toward it.
  float A;
  glm::vec3 d;
  ASSERT_TRUE(g.sample(p, A, d));
  EXPECT_NEAR(A, 0.25 * (0.4 + 0.2 + 0.8), 1e-6);
  EXPECT_NEAR(d.x, std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(d.y, std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(d.z, 0.0, 1e-6);
  // Plane, facing -x: the corners at x = 1 (the interior one among them) are behind. A over the front
  // corners (0.4 + 0.2)/2, and d from A*d: (0.4, 0.2, 0) normalized (nearly empty corners steer less).
  GridSample plane, plain;
  ASSERT_EQ(g.samplePlane(p, {-1, 0, 0}, 0.0, plane, plain), PlaneLookup::Plane);
  EXPECT_NEAR(plane.A, 0.3, 1e-6);
  EXPECT_NEAR(plane.d.x, 0.4 / std::sqrt(0.2), 1e-6);
  EXPECT_NEAR(plane.d.y, 0.2 / std::sqrt(0.2), 1e-6);
  EXPECT_NEAR(plain.A, A, 1e-6);
  EXPECT_NEAR(glm::length(plain.d - d), 0.0, 1e-6);
  // Only the interior corner has weight (p at it): A but no direction at all.
  ASSERT_TRUE(g.sample({1, 0, 0}, A, d));
  EXPECT_NEAR(A, 0.8, 1e-6);
  EXPECT_EQ(d, glm::vec3(0));
}

// ---------------------------------------------------------------------------------------------------
// compareOutputs: visible and all-texel figures

TEST(SeamsCompare, VisibleAndAllFiguresByHand) {
  // 4 x 3 texels. Covered (A.position.exr A = 1): all but the last column. B's hidden mask: texels 0
  // and 5 (covered) and 3 (not covered: does not count). A - B per covered texel:
  //   row 0: +0.5 (hidden)  -0.12           0      [not covered, hidden]
  //   row 1: +0.2           -0.4 (hidden)   +0.06  [not covered]
  //   row 2: 0              0               -0.02  [not covered]
  fs::path d = scratchDir("seams-compare");
  const int W = 4, H = 3;
  std::vector<float> b(W * H, 0.5f), a(W * H, 0.5f), hidden(W * H, 0.0f);
  const float diff[12] = {0.5f, -0.12f, 0, 0.3f, 0.2f, -0.4f, 0.06f, -0.3f, 0, 0, -0.02f, 0.45f};
  for (int i = 0; i < W * H; ++i) a[i] = b[i] + diff[i];
  hidden[0] = hidden[5] = hidden[3] = 1.0f;
  ExrImage pos;
  pos.width = W, pos.height = H;
  pos.channels = {"R", "G", "B", "A"};
  pos.planes.assign(4, std::vector<float>(W * H, 0.0f));
  for (int i = 0; i < W * H; ++i) pos.planes[3][i] = i % W == 3 ? 0.0f : 1.0f;
  auto map = [&](const std::vector<float>& v) {
    ExrImage m;
    m.width = W, m.height = H;
    m.channels = {"Y"};
    m.planes = {v};
    return m;
  };
  writeExr(d / "A.ao.exr", map(a));
  writeExr(d / "A.position.exr", pos);
  writeExr(d / "B.ao.exr", map(b));
  writeExr(d / "B.hidden.exr", map(hidden));
  const json r = compareOutputs(d / "A.ao.exr", d / "B.ao.exr", {});
  EXPECT_EQ(r["hiddenTexels"], 2);
  // Visible: -0.12, 0, +0.2, +0.06, 0, 0, -0.02 (7 texels; no value near a threshold, float rounding
  // aside).
  const json& v = r["overall"];
  EXPECT_EQ(v["texels"], 7);
  EXPECT_NEAR(v["rms"].get<double>(), std::sqrt((0.0144 + 0.04 + 0.0036 + 0.0004) / 7), 1e-6);
  EXPECT_NEAR(v["mean"].get<double>(), (-0.12 + 0.2 + 0.06 - 0.02) / 7, 1e-6);
  EXPECT_NEAR(v["maxAbs"].get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(v["p99"].get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(v["above0.01"].get<double>(), 4.0 / 7, 1e-9);
  EXPECT_NEAR(v["above0.05"].get<double>(), 3.0 / 7, 1e-9);
  EXPECT_NEAR(v["above0.1"].get<double>(), 2.0 / 7, 1e-9);
  // All covered: the visible ones and the two hidden, +0.5 and -0.4 (9 texels).
  const json& all = r["all"];
  EXPECT_EQ(all["texels"], 9);
  EXPECT_NEAR(all["rms"].get<double>(), std::sqrt((0.25 + 0.16 + 0.0144 + 0.04 + 0.0036 + 0.0004) / 9), 1e-6);
  EXPECT_NEAR(all["mean"].get<double>(), (0.5 - 0.4 - 0.12 + 0.2 + 0.06 - 0.02) / 9, 1e-6);
  EXPECT_NEAR(all["maxAbs"].get<double>(), 0.5, 1e-6);
  // --hidden-below 0.52 (B = 0.5 everywhere) leaves out every visible texel; the hidden ones stay
  // counted as hidden only, and the all-texel figures do not change.
  CompareOptions below;
  below.hiddenBelow = 0.52;
  const json rb = compareOutputs(d / "A.ao.exr", d / "B.ao.exr", below);
  EXPECT_EQ(rb["overall"]["texels"], 0);
  EXPECT_EQ(rb["hiddenTexels"], 2);  // a hidden texel counts as hidden, not also as below
  EXPECT_EQ(rb["belowTexels"], 7);
  EXPECT_EQ(rb["all"]["texels"], 9);
}


// ---------------------------------------------------------------------------------------------------
// The plane lookup's packed float kernel against its definition in double

namespace {

// DESIGN.md 4 / ao_grid.h, written out directly: per corner of the cell of q (= p, or p + offset n
// clamped), the trilinear weight at p (plain) and at q (plane, only corners with (corner - p) . n >=
// -1e-6 cell, or behind it with d . n >= 1/2), corners inside a third instance left out (the lookup without owners when that leaves no
// weight); plain = sums at p, plane = front sums at q, Facing when an interior corner has plane weight.
// The 8 corners of the cell of x: grid indices, trilinear weights, positions.
void cellCorners(const AoGrid& g, const glm::dvec3& x, size_t idx[8], double w[8], glm::dvec3 pos[8]) {
  int i0[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double u = (x[a] - g.bounds.lo[a]) / (double(g.bounds.hi[a]) - g.bounds.lo[a]) * (g.res[a] - 1);
    i0[a] = std::min(int(std::floor(u)), g.res[a] - 2), t[a] = u - i0[a];
  }
  for (int c = 0; c < 8; ++c) {
    int ii[3];
    w[c] = 1;
    for (int a = 0; a < 3; ++a) ii[a] = i0[a] + ((c >> a) & 1), w[c] *= (c >> a) & 1 ? t[a] : 1 - t[a];
    idx[c] = g.index(ii[0], ii[1], ii[2]), pos[c] = g.position(ii[0], ii[1], ii[2]);
  }
}

PlaneLookup planeByDefinition(const AoGrid& g, const glm::dvec3& p, const glm::dvec3& n, double offset, GridSample& plane,
                              GridSample& plain, const uint8_t* owner, uint8_t self) {
  plane = plain = GridSample{};
  if (!g.contains(p)) return PlaneLookup::Outside;
  glm::dvec3 q = p;
  for (int a = 0; a < 3; ++a) q[a] = std::clamp(p[a] + offset * n[a], double(g.bounds.lo[a]), double(g.bounds.hi[a]));
  const double h = g.minSpacing();
  size_t ip[8], iq[8];
  double wp[8], wq[8];
  glm::dvec3 xp[8], xq[8];
  cellCorners(g, p, ip, wp, xp);
  cellCorners(g, q, iq, wq, xq);
  auto kept = [&](size_t m) { return !owner || owner[m] == 0 || owner[m] == self; };
  double allW = 0, allA = 0, planeW = 0, frontW = 0, frontA = 0;
  glm::dvec3 allD(0), frontD(0);
  bool facing = false;
  for (int c = 0; c < 8; ++c) {
    if (kept(ip[c])) {
      const size_t m = ip[c];
      allW += wp[c], allA += wp[c] * g.A[m], allD += wp[c] * glm::dvec3(g.d[m]);  // plain: d itself
    }
    if (!kept(iq[c])) continue;
    const size_t m = iq[c];
    planeW += wq[c];
    // Behind the receiver's tangent plane, unless the corner's occluded direction points into the
    // receiver's half-space (d . n >= 1/2, in float as the kernel computes it).
    const glm::vec3 nf(n);
    const float towards = g.d[m].x * nf.x + g.d[m].y * nf.y + g.d[m].z * nf.z;
    if (glm::dot(xq[c] - p, n) < -1e-6 * h && !(towards >= 0.5f)) continue;
    frontW += wq[c], frontA += wq[c] * g.A[m], frontD += wq[c] * double(g.A[m]) * glm::dvec3(g.d[m]);
    facing |= wq[c] > 0 && g.A[m] > 0 && g.d[m] == glm::vec3(0);
  }
  if (owner && (!(allW > 0) || !(planeW > 0))) return planeByDefinition(g, p, n, offset, plane, plain, nullptr, 0);
  plain.A = float(owner ? allA / allW : allA);
  if (glm::length(allD) > 1e-12) plain.d = glm::vec3(glm::normalize(allD));
  if (facing) return PlaneLookup::Facing;
  if (!(frontW > 0)) return PlaneLookup::NoCornerInFront;
  plane.A = float(frontA / frontW);
  if (glm::length(frontD) > 1e-12) plane.d = glm::vec3(glm::normalize(frontD));
  return PlaneLookup::Plane;
}

}  // namespace

TEST(SamplePlane, PackedKernelMatchesItsDefinition) {
  // Random grids (some interior points, some points owned by other instances), random receivers and
  // normals, with and without an offset: the lookup (GridFrame's packed points, float lanes) agrees with
  // the definition in double, case for case, to float rounding (measured: A within 2.4e-7, d within 1e-6;
  // bounds 5e-7, a few float ulps of the 8-term sums, and 1e-5 for the normalized direction, whose
  // error grows as the corners' directions cancel).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  AoGrid g;
  g.res = {6, 4, 5};
  g.bounds.lo = glm::vec3(-1.0f, 0.0f, -0.5f), g.bounds.hi = glm::vec3(1.5f, 0.8f, 0.7f);
  g.A.resize(g.points()), g.d.resize(g.points());
  std::vector<uint8_t> owner(g.points(), 0);
  for (size_t m = 0; m < g.points(); ++m) {
    g.A[m] = float(U(rng));
    g.d[m] = glm::normalize(glm::vec3(float(U(rng) - 0.5), float(U(rng) - 0.5), float(U(rng) - 0.5)));
    if (U(rng) < 0.08) g.d[m] = glm::vec3(0.0f);  // interior (filled)
    if (U(rng) < 0.15) owner[m] = uint8_t(1 + int(U(rng) * 3));  // inside instance 1, 2 or 3
  }
  const GridFrame frame(g);
  int cases[4] = {0, 0, 0, 0}, checked = 0;
  double worstA = 0, worstD = 0;
  for (int it = 0; it < 20000; ++it) {
    const glm::dvec3 p(-1.1 + 2.7 * U(rng), -0.1 + 1.0 * U(rng), -0.6 + 1.4 * U(rng));
    const glm::dvec3 n = glm::normalize(glm::dvec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5));
    const double offset = it % 3 == 0 ? 0.3 * U(rng) : 0.0;
    const uint8_t* own = it % 2 ? owner.data() : nullptr;
    GridSample plane, plain, wantPlane, wantPlain;
    const PlaneLookup how = g.samplePlane(frame, p, n, offset, plane, plain, own, 2);
    const PlaneLookup want = planeByDefinition(g, p, n, offset, wantPlane, wantPlain, own, 2);
    ASSERT_EQ(int(how), int(want)) << "lookup " << it;
    ++cases[int(how)];
    if (how == PlaneLookup::Outside) continue;
    ++checked;
    worstA = std::max(worstA, std::fabs(double(plain.A) - wantPlain.A));
    worstD = std::max(worstD, glm::length(glm::dvec3(plain.d - wantPlain.d)));
    ASSERT_NEAR(plain.A, wantPlain.A, 5e-7) << "lookup " << it;
    ASSERT_NEAR(glm::length(glm::dvec3(plain.d - wantPlain.d)), 0.0, 1e-5) << "lookup " << it;
    if (how != PlaneLookup::Plane) continue;
    worstA = std::max(worstA, std::fabs(double(plane.A) - wantPlane.A));
    worstD = std::max(worstD, glm::length(glm::dvec3(plane.d - wantPlane.d)));
    ASSERT_NEAR(plane.A, wantPlane.A, 5e-7) << "lookup " << it;
    ASSERT_NEAR(glm::length(glm::dvec3(plane.d - wantPlane.d)), 0.0, 1e-5) << "lookup " << it;
  }
  std::printf("  %d lookups checked: outside %d, plane %d, facing %d; largest differences: A %.2g, d %.2g\n", checked,
              cases[0], cases[1], cases[2], worstA, worstD);
  EXPECT_GT(cases[int(PlaneLookup::Plane)], 5000);
  EXPECT_GT(cases[int(PlaneLookup::Facing)], 500);
  EXPECT_GT(cases[int(PlaneLookup::Outside)], 1000);
}

TEST(SamplePlane, CacheGivesTheSameBits) {
  // Runs of receivers in one grid cell with one normal (a flat face's texels), as the compositor looks
  // them up with a PlaneLookupCache, between which the cell, the normal, the owner table, the receiver's
  // number or the grid changes: every lookup with the shared cache must give the bits of the same lookup
  // without it (one with its own cache, always refilled; a shared cache that missed any of those changes
  // would keep the wrong corners). PackedKernelMatchesItsDefinition checks the uncached lookups.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  AoGrid g[2];
  std::vector<uint8_t> owner[2];
  for (AoGrid& h : g) {
    h.res = {6, 4, 5};
    h.bounds.lo = glm::vec3(-1.0f, 0.0f, -0.5f), h.bounds.hi = glm::vec3(1.5f, 0.8f, 0.7f);
    h.A.resize(h.points()), h.d.resize(h.points());
  }
  for (int i = 0; i < 2; ++i) {
    owner[i].assign(g[i].points(), 0);
    for (size_t m = 0; m < g[i].points(); ++m) {
      g[i].A[m] = float(U(rng));
      g[i].d[m] = glm::normalize(glm::vec3(float(U(rng) - 0.5), float(U(rng) - 0.5), float(U(rng) - 0.5)));
      if (U(rng) < 0.08) g[i].d[m] = glm::vec3(0.0f);
      if (U(rng) < 0.3) owner[i][m] = uint8_t(1 + int(U(rng) * 3));
    }
  }
  const GridFrame frame[2] = {GridFrame(g[0]), GridFrame(g[1])};
  auto same = [](const GridSample& a, const GridSample& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  PlaneLookupCache cache;
  int lookups = 0, inCell = 0;
  glm::dvec3 p0(0.0), n(0.0, 1.0, 0.0);
  int grid = 0, self = 2;
  const uint8_t* own = nullptr;
  for (int run = 0; run < 3000; ++run) {
    // What changes between runs: the cell (always), and one of normal, owner table, number, grid.
    p0 = glm::dvec3(-1.0 + 2.3 * U(rng), 0.05 + 0.7 * U(rng), -0.45 + 1.1 * U(rng));
    switch (run % 5) {
      case 0: n = glm::normalize(glm::dvec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5)); break;
      case 1: own = own ? nullptr : owner[grid].data(); break;
      case 2: self = 1 + (self % 3); break;
      case 3: grid = 1 - grid, own = own ? owner[grid].data() : nullptr; break;
      default: break;  // only the cell
    }
    for (int t = 0; t < 8; ++t) {
      // Texels a few millimetres apart, most in p0's cell; some runs keep the normal and move on.
      const glm::dvec3 p = p0 + 0.004 * glm::dvec3(U(rng), U(rng), U(rng));
      const double offset = t == 5 ? 0.05 : 0.0;  // an offset lookup does not use the cache
      GridSample plane, plain, wantPlane, wantPlain;
      const PlaneLookup how = g[grid].samplePlane(frame[grid], p, n, offset, plane, plain, own, uint8_t(self), &cache);
      const PlaneLookup want = g[grid].samplePlane(frame[grid], p, n, offset, wantPlane, wantPlain, own, uint8_t(self));
      ASSERT_EQ(int(how), int(want)) << "run " << run << " texel " << t;
      ASSERT_TRUE(same(plain, wantPlain)) << "run " << run << " texel " << t;
      ASSERT_TRUE(same(plane, wantPlane)) << "run " << run << " texel " << t;
      ++lookups;
      inCell += how != PlaneLookup::Outside && offset == 0.0 && t > 0;
    }
  }
  std::printf("  %d lookups, %d after another in the same run\n", lookups, inCell);
  EXPECT_GT(inCell, 15000);
}

TEST(SamplePlane, FloatLanesAgreeBitForBit) {
  // The lanes the corner sums use (vector extensions here) and the plain struct other compilers get:
  // the same multiply-add chain over random values gives the same bits in every lane.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(-2.0f, 2.0f);
  std::vector<float> data(4 * 64);
  for (float& x : data) x = U(rng);
  FloatLanes v{};
  FloatLanesScalar s{};
  for (int k = 0; k < 64; ++k) {
    const float w = U(rng);
    v = v + loadLanes<FloatLanes>(&data[4 * k]) * w;
    s = s + loadLanes<FloatLanesScalar>(&data[4 * k]) * w;
  }
  for (int l = 0; l < 4; ++l) {
    float a = v[l], b = s[l];
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "lane " << l << ": " << a << " vs " << b;
  }
}
