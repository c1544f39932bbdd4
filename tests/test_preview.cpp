// `aobake preview` (bake/preview_render.h, bake/preview_cameras.h): an open floor renders at the
// documented lit value, a floor corner is darker, the same camera gives the same bytes (any thread
// count), a manifest compared with itself shows a zero difference, the screen-space figures of a known
// difference, and the six named views.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <regex>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "bake/pipeline/block_bake.h"
#include "bake/pipeline/level_assembly.h"
#include "bake/pipeline/preview_cameras.h"
#include "bake/pipeline/preview_render.h"
#include "cli_runner.h"
#include "formats/gltf_writer.h"
#include "formats/heatmap.h"
#include "formats/png_io.h"
#include "mesh_builders.h"

namespace fs = std::filesystem;
using namespace aobake;
using namespace aobake::test;
using nlohmann::json;

namespace {

// A 40 x 40 m upward floor (y = 0, centred on the origin) and a wall slab 4 m wide (x), 2 m high,
// 0.2 m thick placed at z = -15 (faces at z = -15.1 and -14.9). Baked at D = 1 m, so the floor far from
// the wall has V = 1 exactly (a flat plane bakes to 1) and only the assembly darkens the wall's foot.
struct Kit {
  fs::path dir, layout, manifest;
};

Kit makeKit(const std::string& name) {
  Kit k;
  k.dir = scratchDir(name);
  BlockMesh floor;
  addQuad(floor, {-20, 0, -20}, {0, 0, 40}, {40, 0, 0});
  writeGlb(k.dir / "pvfloor.glb", floor);
  BlockMesh wall;
  addBox(wall, {-2, 0, -0.1f}, {2, 2, 0.1f}, false);
  writeGlb(k.dir / "pvwall.glb", wall);
  BakeOptions o;
  o.resolution = 128;
  o.samples = 64;
  o.gridPoints = 16;
  o.gridSamples = 256;
  bakeBlockFile(k.dir / "pvfloor.glb", k.dir / "baked", o);
  bakeBlockFile(k.dir / "pvwall.glb", k.dir / "baked", o);
  json layout = {{"version", 1},
                 {"blocks", {{"pvfloor", "baked/pvfloor.bake.json"}, {"pvwall", "baked/pvwall.bake.json"}}},
                 {"instances", json::array({{{"name", "floor"}, {"block", "pvfloor"}},
                                            {{"name", "wall"}, {"block", "pvwall"}, {"translation", {0, 0, -15}}}})}};
  k.layout = k.dir / "level.json";
  writeText(k.layout, layout.dump(1));
  assembleLevel(k.layout, k.dir / "assembled", {});
  k.manifest = k.dir / "assembled" / "manifest.json";
  return k;
}

// The documented lit value (bake/preview_render.h): L = albedo * (sky + sun * max(0, l.y)) for an open
// sky-facing floor with V = 1, then the sRGB transfer function (IEC 61966-2-1), computed here
// independently of the renderer.
glm::ivec3 litFloorBytes(const PreviewOptions& o) {
  glm::vec3 l = glm::normalize(o.sunDirection);
  glm::vec3 L = o.albedo * (o.sky + o.sun * std::max(0.0f, l.y));
  glm::ivec3 out;
  for (int k = 0; k < 3; ++k) {
    double c = std::clamp(double(L[k]), 0.0, 1.0);
    double e = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
    out[k] = int(std::lround(e * 255));
  }
  return out;
}

glm::ivec3 pixel(const std::vector<uint8_t>& rgb, int width, int x, int y) {
  const uint8_t* p = &rgb[(size_t(y) * width + x) * 3];
  return {p[0], p[1], p[2]};
}

PreviewCamera camera(glm::dvec3 eye, glm::dvec3 target, double fov = 40) {
  PreviewCamera c;
  c.eye = eye, c.target = target, c.fovY = fov;
  return c;
}

// Looking down at an open part of the floor, more than 20 m from the wall.
const PreviewCamera kOpenFloor = camera({10, 5, 12}, {10, 0, 10});
// Looking at the floor 0.2 m in front of the wall's sunny (+z) face: the wall's foot.
const PreviewCamera kCorner = camera({0, 3, -11}, {0, 0, -14.7});

PreviewImage render(const fs::path& input, const PreviewCamera& cam, bool aoOnly = false, int w = 65, int h = 49) {
  PreviewOptions o;
  o.width = w, o.height = h;
  o.camera = cam;
  o.aoOnly = aoOnly;
  return renderPreview(loadPreviewScene(input), o);
}

std::string cameraArg(const PreviewCamera& c) { return "--camera " + formatCamera(c); }

}  // namespace

TEST(Preview, BilinearThroughTexelCentres) {
  PreviewMap m;
  m.width = 2, m.height = 2;
  m.visibility = {0.0f, 1.0f, 0.5f, 0.25f};  // row 0: (0, 1); row 1: (0.5, 0.25)
  EXPECT_FLOAT_EQ(sampleVisibility(m, {0.25f, 0.25f}), 0.0f);   // texel (0, 0)'s centre
  EXPECT_FLOAT_EQ(sampleVisibility(m, {0.75f, 0.75f}), 0.25f);  // texel (1, 1)'s centre
  EXPECT_FLOAT_EQ(sampleVisibility(m, {0.5f, 0.25f}), 0.5f);    // between (0, 0) and (1, 0)
  EXPECT_FLOAT_EQ(sampleVisibility(m, {0.5f, 0.5f}), 0.4375f);  // the mean of all four
  EXPECT_FLOAT_EQ(sampleVisibility(m, {0.0f, 0.0f}), 0.0f);     // clamped to the edge
  EXPECT_FLOAT_EQ(sampleVisibility(m, {1.2f, -0.3f}), 1.0f);    // outside [0, 1]: the edge texel
}

TEST(Preview, AutomaticCameraFramesThePoints) {
  // Two boxes' corners (an L-shaped level, say): they all lie inside the picture, and tightly.
  std::vector<glm::dvec3> points;
  for (int k = 0; k < 8; ++k) {
    points.push_back({(k & 1) ? 5 : -3, (k & 2) ? 4 : 0, (k & 4) ? 9 : 2});
    points.push_back({(k & 1) ? 12 : 5, (k & 2) ? 1 : 0, (k & 4) ? 4 : 2});
  }
  const double aspect = 16.0 / 9.0;
  PreviewCamera c = automaticCamera(points, aspect, 40);
  glm::dvec3 d = glm::normalize(c.eye - c.target);
  EXPECT_NEAR(std::asin(d.y), glm::radians(35.0), 1e-9);  // elevation
  EXPECT_NEAR(d.x, d.z, 1e-12);                            // azimuth 45 degrees, from +x +z
  EXPECT_GT(d.x, 0);
  glm::dvec3 f = -d, r = glm::normalize(glm::cross(f, glm::dvec3(0, 1, 0))), u = glm::cross(r, f);
  const double t = std::tan(glm::radians(20.0));
  double fill = 0;
  for (const auto& p : points) {
    glm::dvec3 q = p - c.eye;
    double z = glm::dot(q, f);
    ASSERT_GT(z, 0);
    double y = std::fabs(glm::dot(q, u) / z) / t, x = std::fabs(glm::dot(q, r) / z) / (t * aspect);
    EXPECT_LE(y, 0.95 + 1e-9);
    EXPECT_LE(x, 0.95 + 1e-9);
    fill = std::max({fill, x, y});
  }
  EXPECT_NEAR(fill, 0.95, 1e-9);
}

TEST(Preview, OpenFloorRendersAtTheLitValue) {
  Kit k = makeKit("preview-lit");
  const glm::ivec3 want = litFloorBytes(PreviewOptions{});
  for (const fs::path& input : {k.layout, k.manifest}) {
    PreviewImage img = render(input, kOpenFloor);
    // The centre pixel and its neighbours all look at open floor.
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        glm::ivec3 got = pixel(img.rgb, img.width, 32 + dx, 24 + dy);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1) << input << " channel " << c;
      }
    PreviewImage ao = render(input, kOpenFloor, true);
    EXPECT_EQ(pixel(ao.rgb, ao.width, 32, 24), glm::ivec3(255)) << input;
  }
  // The same level a million metres from the world origin (DESIGN.md 6): the level origin keeps the
  // precision, so the open floor still renders at the lit value.
  const double far = 1e6;
  json layout = json::parse(readAll(k.layout));
  layout["instances"][0]["translation"] = {far, 0, far};
  layout["instances"][1]["translation"] = {far, 0, far - 15};
  writeText(k.dir / "far.json", layout.dump(1));
  const glm::dvec3 shift(far, 0, far);
  PreviewImage img = render(k.dir / "far.json", camera(kOpenFloor.eye + shift, kOpenFloor.target + shift));
  glm::ivec3 got = pixel(img.rgb, img.width, 32, 24);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1) << "far level, channel " << c;
}

TEST(Preview, FloorCornerIsDarkerThanTheOpenFloor) {
  Kit k = makeKit("preview-corner");
  const glm::ivec3 open = pixel(render(k.manifest, kOpenFloor).rgb, 65, 32, 24);
  // AO only: the wall's occlusion composited into the floor's map.
  PreviewImage ao = render(k.manifest, kCorner, true);
  glm::ivec3 aoCorner = pixel(ao.rgb, ao.width, 32, 24);
  EXPECT_LT(aoCorner.x, 235);
  EXPECT_EQ(aoCorner.x, aoCorner.y);
  // Lit: the corner is in the sun (the sun comes from +z), so only the AO darkens it.
  glm::ivec3 lit = pixel(render(k.manifest, kCorner).rgb, 65, 32, 24);
  for (int c = 0; c < 3; ++c) EXPECT_LT(lit[c], open[c] - 5) << "channel " << c;
  // The layout shows the floor's own map, baked without the wall: the corner is at the lit value.
  glm::ivec3 alone = pixel(render(k.layout, kCorner).rgb, 65, 32, 24);
  glm::ivec3 want = litFloorBytes(PreviewOptions{});
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(alone[c], want[c], 1) << "channel " << c;
}

TEST(Preview, SameCameraGivesTheSameImage) {
  Kit k = makeKit("preview-same");
  const fs::path a = k.dir / "a.png", b = k.dir / "b.png", c = k.dir / "c.png", d = k.dir / "d.png";
  const std::string common = q(k.manifest) + " --size 160x90 ";
  RunResult r1 = runAobake("preview " + common + "-o " + q(a) + " --threads 1");
  ASSERT_EQ(r1.code, 0) << r1.err;
  RunResult r2 = runAobake("preview " + common + "-o " + q(b) + " --threads 2");
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(readAll(a), readAll(b));
  // The printed camera reproduces the automatic one.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r1.err, m, std::regex("camera: (\\S+)"))) << r1.err;
  RunResult r3 = runAobake("preview " + common + "-o " + q(c) + " --camera " + m[1].str());
  ASSERT_EQ(r3.code, 0) << r3.err;
  EXPECT_EQ(readAll(a), readAll(c));
  // A given camera, twice.
  ASSERT_EQ(runAobake("preview " + common + "-o " + q(c) + " " + cameraArg(kCorner) + " --threads 1").code, 0);
  ASSERT_EQ(runAobake("preview " + common + "-o " + q(d) + " " + cameraArg(kCorner) + " --threads 2").code, 0);
  EXPECT_EQ(readAll(c), readAll(d));
  EXPECT_NE(readAll(a), readAll(c));
  PngRgb8 png = readPng8Rgb(a);
  EXPECT_EQ(png.width, 160);
  EXPECT_EQ(png.height, 90);
}

TEST(Preview, CompareWithItselfIsZero) {
  Kit k = makeKit("preview-compare");
  const int W = 96, H = 64;
  const fs::path a = k.dir / "cmp1.png", b = k.dir / "cmp2.png";
  const std::string args = "preview " + q(k.manifest) + " --compare " + q(k.manifest) + " --size 96x64 " + cameraArg(kCorner);
  RunResult r = runAobake(args + " -o " + q(a) + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("difference: max 0 "), std::string::npos) << r.err;
  ASSERT_EQ(runAobake(args + " -o " + q(b) + " --threads 1").code, 0);
  EXPECT_EQ(readAll(a), readAll(b));
  PngRgb8 png = readPng8Rgb(a);
  ASSERT_EQ(png.width, 3 * W);
  ASSERT_EQ(png.height, H + comparisonLegendHeight());
  uint8_t zero[3];
  heatColour(0.0, zero);
  size_t hits = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      glm::ivec3 left = pixel(png.pixels, png.width, x, y), right = pixel(png.pixels, png.width, W + x, y),
                 diff = pixel(png.pixels, png.width, 2 * W + x, y);
      ASSERT_EQ(left, right) << x << "," << y;
      // Each difference pixel is the zero heat colour (geometry) or the background of the left panel.
      if (diff == glm::ivec3(zero[0], zero[1], zero[2])) ++hits;
      else ASSERT_EQ(diff, left) << x << "," << y;
    }
  EXPECT_GT(hits, size_t(W * H / 2));  // the camera looks down at the floor: most pixels hit it

  // The layout (the blocks' own maps) against the assembly: the wall's foot differs.
  RunResult r2 = runAobake("preview " + q(k.layout) + " --compare " + q(k.manifest) + " --size 96x64 " + cameraArg(kCorner) +
                           " -o " + q(b));
  ASSERT_EQ(r2.code, 0) << r2.err;
  PngRgb8 p2 = readPng8Rgb(b);
  glm::ivec3 centre = pixel(p2.pixels, p2.width, 2 * W + W / 2, H / 2);
  // A heat colour above zero (the black-body ramp: red first, r >= g >= b), not magenta (geometry differs).
  EXPECT_GT(centre.x, 0) << centre.x << "," << centre.y << "," << centre.z;
  EXPECT_TRUE(centre.x >= centre.y && centre.y >= centre.z) << centre.x << "," << centre.y << "," << centre.z;
  const std::string said = r2.out + r2.err;
  const size_t at = said.find("difference: max ");
  ASSERT_NE(at, std::string::npos) << said;
  EXPECT_GT(std::stod(said.substr(at + 16)), 0.01) << said;
  EXPECT_EQ(said.find("magenta"), std::string::npos) << said;
}

TEST(Preview, GlbInputFindsItsMaps) {
  Kit k = makeKit("preview-glb");
  const fs::path out = k.dir / "wall.png";
  RunResult withMaps = runAobake("preview " + q(k.dir / "pvwall.glb") + " --maps " + q(k.dir / "baked") + " --size 64x48 -o " + q(out));
  ASSERT_EQ(withMaps.code, 0) << withMaps.err;
  EXPECT_EQ(withMaps.err.find("warning"), std::string::npos) << withMaps.err;
  // A NAME.bake.json beside the glb (here: a copy of the block in the bake folder).
  fs::copy_file(k.dir / "pvwall.glb", k.dir / "baked" / "pvwall.glb");
  RunResult beside = runAobake("preview " + q(k.dir / "baked" / "pvwall.glb") + " --size 64x48 -o " + q(out));
  ASSERT_EQ(beside.code, 0) << beside.err;
  EXPECT_EQ(beside.err.find("warning"), std::string::npos) << beside.err;
  // The bake report itself.
  RunResult bake = runAobake("preview " + q(k.dir / "baked" / "pvwall.bake.json") + " --size 64x48 -o " + q(out));
  ASSERT_EQ(bake.code, 0) << bake.err;
  // No map anywhere: V = 1 and a warning.
  RunResult none = runAobake("preview " + q(k.dir / "pvwall.glb") + " --size 64x48 -o " + q(out));
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_NE(none.err.find("V = 1"), std::string::npos) << none.err;
  EXPECT_EQ(runAobake("preview " + q(k.dir / "pvwall.glb") + " --maps " + q(k.dir) + " -o " + q(out)).code, 3);
}

TEST(Preview, BadOptionsAndInputs) {
  fs::path dir = scratchDir("preview-bad");
  BlockMesh floor;
  addQuad(floor, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0});
  writeGlb(dir / "tile.glb", floor);
  const std::string in = q(dir / "tile.glb") + " -q -o " + q(dir / "x.png");
  for (const char* bad : {"--size 12x", "--size 0x10", "--size 20000x10", "--size 1.5x2", "--camera 1,2,3",
                          "--camera 1,2,3,4,5,6,0", "--camera 1,2,3,1,2,3,40", "--camera 1,2,3,4,5,6,x", "--ss 0",
                          "--heat-scale 0"})
    EXPECT_EQ(runAobake("preview " + in + " " + bad).code, 2) << bad;
  EXPECT_EQ(runAobake("preview " + in + " --size 8x8").code, 0);
  EXPECT_EQ(runAobake("preview " + q(dir / "missing.json") + " -o " + q(dir / "x.png")).code, 3);
  writeText(dir / "other.json", "{\"hello\": 1}");
  EXPECT_EQ(runAobake("preview " + q(dir / "other.json") + " -o " + q(dir / "x.png")).code, 3);
  writeText(dir / "broken.json", "{\"version\": 1, \"blocks\": {\"a\": \"nope.bake.json\"}, \"instances\": [{\"block\": \"a\"}]}");
  EXPECT_EQ(runAobake("preview " + q(dir / "broken.json") + " -o " + q(dir / "x.png")).code, 3);
}

// ---- Screen-space figures (DESIGN.md 5) ----

namespace {

// A hand-made render of W x H pixels with K x K = 4 rays each, all NaN (missing) until set.
PreviewImage blankImage(int w, int h) {
  PreviewImage img;
  img.width = w, img.height = h, img.supersample = 2;
  img.rgb.assign(size_t(w) * h * 3, 0);
  img.samples.assign(size_t(w) * h * 4, NAN);
  return img;
}

void setRays(PreviewImage& img, size_t pixel, std::initializer_list<float> v) {
  size_t k = 0;
  for (float x : v) img.samples[pixel * 4 + k++] = x;
}

}  // namespace

TEST(Preview, ScreenSpaceFiguresOfAKnownDifference) {
  // 20 x 10 pixels. Values are multiples of 1/256 (exact in float and double), so every sum below is
  // exact and the expected figures need no tolerance beyond the final division and square root.
  PreviewImage L = blankImage(20, 10), R = blankImage(20, 10);
  // Pixels 0..99: all four rays hit in both; e = +p/256 for even p, -p/256 for odd p.
  for (size_t p = 0; p < 100; ++p) {
    const float d = float(p) / 256 * (p % 2 ? -1.0f : 1.0f);
    setRays(L, p, {0.5f, 0.5f, 0.5f, 0.5f});
    setRays(R, p, {0.5f - d, 0.5f - d, 0.5f - d, 0.5f - d});
  }
  // Pixels 100..149 miss in both: not counted. Pixel 150: two rays hit in both (differences +0.25 and
  // -0.125), one misses in both, one hits on the left only (magenta): counted, e = 0.0625 = 16/256 from
  // its two rays alone. Pixels 151..199 hit on the left only: magenta, not counted.
  setRays(L, 150, {0.75f, 0.25f, NAN, 0.5f});
  setRays(R, 150, {0.5f, 0.375f, NAN, NAN});
  for (size_t p = 151; p < 200; ++p) setRays(L, p, {0.5f, 0.5f, 0.5f, 0.5f});
  ComparisonImage c = composeComparison(L, R, 0.1, "a", "b");
  EXPECT_EQ(c.geometryPixels, 101u);
  EXPECT_EQ(c.mismatchedPixels, 50u);
  // |e| sorted: 0, 1, ..., 16, 16, 17, ..., 99 (/256), 101 values; the nearest rank ceil(0.99 * 101) =
  // 100 is the 100th smallest, 98/256.
  EXPECT_EQ(c.p99, 98.0 / 256);
  EXPECT_EQ(c.maxAbs, 99.0 / 256);
  // Sum of e^2 = (0^2 + ... + 99^2 + 16^2) / 256^2 = (328350 + 256) / 65536; the signed sum: the 50 even
  // p add 2450, the 50 odd p subtract 2500, pixel 150 adds 16: -34 / 256.
  EXPECT_DOUBLE_EQ(c.rms, std::sqrt(328606.0 / 65536 / 101));
  EXPECT_DOUBLE_EQ(c.mean, -34.0 / 256 / 101);
  // The heat map keeps the mean |difference| (pixel 150 is magenta, so it is left out of that max).
  EXPECT_EQ(c.maxDifference, 99.0 / 256);

  // One counted pixel: p99 and max are its |e|, RMS too.
  PreviewImage A = blankImage(2, 1), B = blankImage(2, 1);
  setRays(A, 0, {0.25f, NAN, NAN, NAN});
  setRays(B, 0, {0.75f, NAN, NAN, NAN});
  c = composeComparison(A, B, 0.1, "a", "b");
  EXPECT_EQ(c.geometryPixels, 1u);
  EXPECT_EQ(c.rms, 0.5);
  EXPECT_EQ(c.p99, 0.5);
  EXPECT_EQ(c.maxAbs, 0.5);
  EXPECT_EQ(c.mean, -0.5);
  // No pixel on geometry in both: every figure 0 (never NaN), no pixel counted.
  c = composeComparison(blankImage(3, 2), blankImage(3, 2), 0.1, "a", "b");
  EXPECT_EQ(c.geometryPixels, 0u);
  EXPECT_EQ(c.rms, 0.0);
  EXPECT_EQ(c.p99, 0.0);
  EXPECT_EQ(c.maxAbs, 0.0);
  EXPECT_EQ(c.mean, 0.0);
}

// ---- Named views ----

namespace {

// One room in memory (no maps: V = 1): an 8 x 8 m room (inner faces at |x|, |z| = 3.9, walls 3 m high,
// 0.2 m thick) with a 1.2 m doorway in its south (+z) wall, a 0.4 m pillar in the middle and a crate
// (a second block, twice) in the north-east corner, on a 16 x 16 m ground slab (top y = 0) that runs
// 4 m past the walls: places to stand outside the room too, so the eye's rule must pick the inside.
PreviewScene roomScene(double scale = 1.0) {
  PreviewScene scene;
  BlockMesh room;
  addBox(room, {-8, -0.2f, -8}, {8, 0, 8}, false);
  addBox(room, {-4.1f, 0, -4.1f}, {4.1f, 3, -3.9f}, false);  // north
  addBox(room, {-4.1f, 0, -3.9f}, {-3.9f, 3, 3.9f}, false);  // west
  addBox(room, {3.9f, 0, -3.9f}, {4.1f, 3, 3.9f}, false);    // east
  addBox(room, {-4.1f, 0, 3.9f}, {-0.6f, 3, 4.1f}, false);   // south, west of the doorway
  addBox(room, {0.6f, 0, 3.9f}, {4.1f, 3, 4.1f}, false);     // south, east of the doorway
  addBox(room, {-0.2f, 0, -0.2f}, {0.2f, 3, 0.2f}, false);   // pillar
  BlockMesh crate;
  addBox(crate, {-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f}, false);
  scene.blocks.push_back({"room", std::move(room)});
  scene.blocks.push_back({"crate", std::move(crate)});
  const glm::dmat4 s = glm::scale(glm::dmat4(1.0), glm::dvec3(scale));
  scene.instances.push_back({"room", 0, s, -1});
  scene.instances.push_back({"crate-a", 1, s * glm::translate(glm::dmat4(1.0), glm::dvec3(3.2, 0, -3.2)), -1});
  scene.instances.push_back({"crate-b", 1, s * glm::translate(glm::dmat4(1.0), glm::dvec3(3.2, 1, -3.2)), -1});
  return scene;
}

// The fraction of pixels on geometry of a small render with this camera.
double geometryFraction(const PreviewScene& scene, const PreviewCamera& cam) {
  PreviewOptions o;
  o.width = 96, o.height = 54, o.supersample = 1;
  o.camera = cam;
  PreviewImage img = renderPreview(scene, o);
  return double(img.hitPixels) / (96.0 * 54.0);
}

glm::dvec3 viewDirection(const PreviewCamera& c) { return glm::normalize(c.target - c.eye); }

}  // namespace

TEST(Preview, ViewNames) {
  const std::vector<std::string> want = {"se", "sw", "nw", "ne", "top", "eye"};
  EXPECT_EQ(previewViewNames(), want);
  ASSERT_EQ(previewViews().size(), 6u);
  for (size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(previewViewName(previewViews()[k]), want[k]);
    EXPECT_EQ(parsePreviewView(want[k]), previewViews()[k]);
  }
  EXPECT_FALSE(parsePreviewView("NE"));
  EXPECT_FALSE(parsePreviewView(""));
}

TEST(Preview, ThreeQuarterAndTopViews) {
  const PreviewScene scene = roomScene();
  const std::vector<glm::dvec3> corners = sceneCorners(scene);
  const double aspect = 16.0 / 9.0;
  // se is automaticCamera bit for bit (the pictures of `preview` without --view keep their camera).
  const PreviewCamera se = previewViewCamera(PreviewView::SouthEast, scene, corners, aspect, 40);
  const PreviewCamera automatic = automaticCamera(corners, aspect, 40);
  EXPECT_EQ(std::memcmp(&se, &automatic, sizeof se), 0) << formatCamera(se) << " vs " << formatCamera(automatic);
  // The four three-quarter views: 35 degrees up, from their compass corner (north = -z, east = +x).
  const struct {
    PreviewView v;
    double sx, sz;  // signs of the eye's side
  } quarter[] = {{PreviewView::SouthEast, 1, 1}, {PreviewView::SouthWest, -1, 1}, {PreviewView::NorthWest, -1, -1},
                 {PreviewView::NorthEast, 1, -1}};
  for (const auto& q : quarter) {
    const PreviewCamera c = previewViewCamera(q.v, scene, corners, aspect, 40);
    const glm::dvec3 back = -viewDirection(c);
    const std::string name = previewViewName(q.v);
    EXPECT_NEAR(std::asin(back.y), glm::radians(35.0), 1e-9) << name;
    EXPECT_NEAR(back.x * q.sx, back.z * q.sz, 1e-9) << name;  // azimuth on the diagonal
    EXPECT_GT(back.x * q.sx, 0) << name;
    EXPECT_EQ(c.fovY, 40) << name;
  }
  // Top: straight down, every corner inside the 95% frame (the picture's right is +x, its up is -z).
  const PreviewCamera top = previewViewCamera(PreviewView::Top, scene, corners, aspect, 40);
  const glm::dvec3 f = viewDirection(top);
  EXPECT_EQ(f, glm::dvec3(0, -1, 0));
  const double t = std::tan(glm::radians(20.0));
  double fill = 0;
  for (const auto& p : corners) {
    const glm::dvec3 q = p - top.eye;
    const double z = -q.y, x = std::fabs(q.x / z) / (t * aspect), y = std::fabs(q.z / z) / t;
    ASSERT_GT(z, 0);
    EXPECT_LE(x, 0.95 + 1e-9);
    EXPECT_LE(y, 0.95 + 1e-9);
    fill = std::max({fill, x, y});
  }
  EXPECT_NEAR(fill, 0.95, 1e-9);  // framed tightly, as automaticCamera
}

TEST(Preview, EyeViewStandsInsideTheLevel) {
  const PreviewScene scene = roomScene();
  const std::vector<glm::dvec3> corners = sceneCorners(scene);
  std::vector<std::string> said;
  const LogFn log = [&](const std::string& l) { said.push_back(l); };
  const PreviewCamera eye = previewViewCamera(PreviewView::Eye, scene, corners, 16.0 / 9.0, 40, log);
  EXPECT_TRUE(said.empty());  // no fallback
  // Inside the walls (inner faces at 3.9) with a body's clearance, although the ground slab runs 4 m
  // outside them: the most enclosed place wins.
  EXPECT_LT(std::fabs(eye.eye.x), 3.9 - 0.3 + 1e-6) << formatCamera(eye);
  EXPECT_LT(std::fabs(eye.eye.z), 3.9 - 0.3 + 1e-6) << formatCamera(eye);
  // 1.7 m above the floor (y = 0; the float rays put it within a few ulps of 1.7).
  EXPECT_NEAR(eye.eye.y, kEyeHeight, 1e-5) << formatCamera(eye);
  // 10 degrees down, 60 degrees field of view, looking along one of the 16 horizontal azimuths.
  const glm::dvec3 d = viewDirection(eye);
  EXPECT_NEAR(std::asin(-d.y), glm::radians(kEyePitchDown), 1e-9);
  EXPECT_EQ(eye.fovY, kEyeFovY);
  const double az = std::atan2(d.z, d.x) / glm::radians(22.5);
  EXPECT_NEAR(az, std::round(az), 1e-9);
  // Deterministic: the same camera again, bit for bit.
  const PreviewCamera again = previewViewCamera(PreviewView::Eye, scene, corners, 16.0 / 9.0, 40);
  EXPECT_EQ(std::memcmp(&eye, &again, sizeof eye), 0);

  // A scene lower than a storey (a 1.2 m tile 0.05 m thick with a 0.5 m crate, 0.55 m in all): the
  // eye is kEyeShare of that above the floor (0.3025 m), under the crate's top, and looks at the crate.
  PreviewScene small;
  BlockMesh tile, crate;
  addBox(tile, {-0.6f, -0.05f, -0.6f}, {0.6f, 0, 0.6f}, false);
  addBox(crate, {-0.25f, 0, -0.25f}, {0.25f, 0.5f, 0.25f}, false);
  small.blocks.push_back({"tile", std::move(tile)});
  small.blocks.push_back({"crate", std::move(crate)});
  small.instances.push_back({"tile", 0, glm::dmat4(1.0), -1});
  small.instances.push_back({"crate", 1, glm::dmat4(1.0), -1});
  said.clear();
  const PreviewCamera low = previewViewCamera(PreviewView::Eye, small, sceneCorners(small), 16.0 / 9.0, 40, log);
  EXPECT_TRUE(said.empty());
  EXPECT_NEAR(low.eye.y, kEyeShare * 0.55, 1e-6) << formatCamera(low);
  EXPECT_GT(geometryFraction(small, low), 0.3);

  // A lone wall: no floor to stand on; the low outside view (azimuth 45, elevation 10) and a warning.
  PreviewScene wall;
  BlockMesh w;
  addBox(w, {-2, 0, -0.1f}, {2, 3, 0.1f}, false);
  wall.blocks.push_back({"wall", std::move(w)});
  wall.instances.push_back({"wall", 0, glm::dmat4(1.0), -1});
  said.clear();
  const PreviewCamera outside = previewViewCamera(PreviewView::Eye, wall, sceneCorners(wall), 16.0 / 9.0, 40, log);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_NE(said[0].find("eye view"), std::string::npos) << said[0];
  const glm::dvec3 back = -viewDirection(outside);
  EXPECT_NEAR(std::asin(back.y), glm::radians(10.0), 1e-9);
  EXPECT_NEAR(back.x, back.z, 1e-9);
  EXPECT_EQ(outside.fovY, 40);
}

TEST(Preview, EyeViewIsTheSameForAnyThreadCount) {
  // The eye's search is serial and the render is per pixel: one thread and two give the same camera and
  // the same bytes.
  const PreviewScene scene = roomScene();
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    PreviewOptions o;
    o.width = 64, o.height = 36;
    o.camera = previewViewCamera(PreviewView::Eye, scene, sceneCorners(scene), 64.0 / 36.0, 40);
    return renderPreview(scene, o);
  };
  const PreviewImage a = run(1), b = run(2);
  EXPECT_EQ(std::memcmp(&a.camera, &b.camera, sizeof a.camera), 0) << formatCamera(a.camera) << " vs " << formatCamera(b.camera);
  EXPECT_EQ(a.rgb, b.rgb);
}

TEST(Preview, EveryViewSeesGeometry) {
  // The room at 1 m and at 1e-4 (DESIGN.md 6: blocks of 1e-4 m), and a million metres away: every
  // view shows geometry. The framed views fit the 16 m ground slab into 95% of the frame (a diamond in
  // the three-quarter views); the eye stands inside the room looking down across its floor.
  const glm::dmat4 far = glm::translate(glm::dmat4(1.0), glm::dvec3(1e6, 0, -1e6));
  for (const double scale : {1.0, 1e-4, -1.0}) {
    PreviewScene scene = roomScene(scale < 0 ? 1.0 : scale);
    if (scale < 0)
      for (auto& inst : scene.instances) inst.transform = far * inst.transform;
    const std::vector<glm::dvec3> corners = sceneCorners(scene);
    for (PreviewView v : previewViews()) {
      const PreviewCamera c = previewViewCamera(v, scene, corners, 96.0 / 54.0, 40);
      const double got = geometryFraction(scene, c);
      // Measured at all three: the three-quarter views 0.33, top 0.41, eye 0.86 (the sky above the far
      // walls). A camera that misses the scene or frames a corner of it falls far below these bounds.
      EXPECT_GT(got, v == PreviewView::Eye ? 0.7 : 0.25) << previewViewName(v) << " at scale " << scale << ": " << formatCamera(c);
    }
  }
}

TEST(Preview, ViewsWriteSixPicturesWithTheirFigures) {
  Kit k = makeKit("preview-views");
  const fs::path out = k.dir / "pics" / "cmp.png";
  const std::string common = "preview " + q(k.manifest) + " --size 96x54 -o " + q(out);
  RunResult r = runAobake(common + " --compare " + q(k.manifest) + " --views --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out));  // only the six
  const json j = json::parse(r.out);  // stdout holds the JSON alone
  ASSERT_EQ(j["views"].size(), 6u);
  std::vector<std::string> cameras;
  for (size_t v = 0; v < 6; ++v) {
    const json& e = j["views"][v];
    const std::string name = previewViewNames()[v];
    EXPECT_EQ(e["name"], name);
    const fs::path file = k.dir / "pics" / ("cmp-" + name + ".png");
    EXPECT_EQ(e["output"], file.string());
    PngRgb8 png = readPng8Rgb(file);
    EXPECT_EQ(png.width, 3 * 96) << name;
    // The manifest against itself: exactly 0 over a non-zero number of pixels, no geometry mismatch.
    EXPECT_GT(e["pixels"].get<size_t>(), 96u * 54 / 4) << name;
    EXPECT_EQ(e["pixels"], e["hitPixels"]) << name;
    EXPECT_EQ(e["rms"].get<double>(), 0.0) << name;
    EXPECT_EQ(e["p99"].get<double>(), 0.0) << name;
    EXPECT_EQ(e["maxAbs"].get<double>(), 0.0) << name;
    EXPECT_EQ(e["mismatchedPixels"], 0) << name;
    cameras.push_back(e["camera"]);
  }
  EXPECT_EQ(j["mean"]["views"], 6);
  EXPECT_EQ(j["mean"]["rms"].get<double>(), 0.0);
  EXPECT_NE(r.err.find("screen-space |V1 - V2|, mean over 6 views: RMS 0, p99 0, max 0"), std::string::npos) << r.err;
  // Six different cameras; se is the camera of a plain comparison (the automatic one, both scenes).
  EXPECT_EQ(std::set<std::string>(cameras.begin(), cameras.end()).size(), 6u);
  RunResult plain = runAobake(common + " --compare " + q(k.manifest) + " --json");
  ASSERT_EQ(plain.code, 0) << plain.err;
  const json p = json::parse(plain.out);
  ASSERT_EQ(p["views"].size(), 1u);
  EXPECT_EQ(p["views"][0]["name"], "se");
  EXPECT_EQ(p["views"][0]["camera"], cameras[0]);
  EXPECT_NE(plain.err.find("screen-space |V1 - V2| over " + std::to_string(p["views"][0]["pixels"].get<size_t>()) +
                           " geometry pixels: RMS 0, p99 0, max 0"),
            std::string::npos)
      << plain.err;

  // Without --compare: the pictures and cameras, no figures; a --view picture is that view's.
  RunResult alone = runAobake(common + " --views --json -q");
  ASSERT_EQ(alone.code, 0) << alone.err;
  const json a = json::parse(alone.out);
  ASSERT_EQ(a["views"].size(), 6u);
  EXPECT_FALSE(a.contains("mean"));
  EXPECT_FALSE(a["views"][5].contains("rms"));
  EXPECT_EQ(a["views"][5]["camera"], cameras[5]);
  EXPECT_EQ(readPng8Rgb(k.dir / "pics" / "cmp-eye.png").width, 96);
  const fs::path single = k.dir / "eye.png";
  RunResult one = runAobake("preview " + q(k.manifest) + " --size 96x54 --view eye -o " + q(single));
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.err.find("camera: " + cameras[5] + " "), std::string::npos) << one.err;
  EXPECT_EQ(readAll(single), readAll(k.dir / "pics" / "cmp-eye.png"));
}

TEST(Preview, ViewOptionsAreChecked) {
  fs::path dir = scratchDir("preview-view-options");
  BlockMesh floor;
  addQuad(floor, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0});
  writeGlb(dir / "tile.glb", floor);
  const std::string in = "preview " + q(dir / "tile.glb") + " -q --size 16x9 -o " + q(dir / "x.png");
  for (const char* bad : {"--view north", "--view", "--view SE", "--view top --camera 1,2,3,0,0,0,40", "--views --camera 1,2,3,0,0,0,40",
                          "--view eye --views"}) {
    RunResult r = runAobake(in + " " + bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
  }
  // The message names the choices.
  RunResult r = runAobake(in + " --view north");
  EXPECT_NE(r.err.find("eye"), std::string::npos) << r.err;
  for (const std::string& v : previewViewNames()) EXPECT_EQ(runAobake(in + " --view " + v).code, 0) << v;
}
