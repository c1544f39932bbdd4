// `aobake preview` (bake/preview_render.h): an open floor renders at the documented lit value, a floor
// corner is darker, the same camera gives the same bytes (any thread count), and a manifest compared
// with itself shows a zero difference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <regex>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "bake/block_bake.h"
#include "bake/level_assembly.h"
#include "bake/preview_render.h"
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
