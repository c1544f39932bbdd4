// `aobake preview`: a picture of baked AO as a game would show it. Embree primary rays (a fixed K x K
// grid per pixel) into a scene of instanced blocks; each hit is shaded with its instance's AO map
// (bilinear, through the gutter) times a simple sky-and-sun light, written as 8-bit sRGB.
//
// Shading of a hit with unit normal n (turned towards the viewer), AO map value V and sun direction l:
//   colour = albedo * (V * hemi(n) + sun * max(0, n.l) * S)
//   hemi(n) = ground + (sky - ground) * (1 + n.y) / 2   (hemisphere light: sky above, ground below)
//   S = 0 when a shadow ray towards the sun hits geometry, else 1 (1 always with sunShadows off)
// so the LIT VALUE of an open, unshadowed, sky-facing floor (n = +Y) with V = 1 is, per channel,
//   L = albedo * (sky + sun * max(0, l.y))
// encoded to sRGB (IEC 61966-2-1) and rounded to 8 bits. With aoOnly the colour is V itself (grey).
// Rays that miss everything show the background: a sky gradient by the ray's elevation.
//
// Deterministic: each pixel depends only on its own rays (TBB over rows), so images are bit-identical
// for any thread count. The level is shifted to levelOrigin() (bake/level_scene.h) before it reaches
// Embree, so levels far from the world origin keep float precision.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bake/pipeline/block_bake.h"
#include "bake/runtime/block_mesh.h"
#include "bake/runtime/progress.h"

namespace aobake {

// A pinhole camera in world space (metres). The image's up is world +Y; when the view is within 0.01
// degree of vertical it is -Z (looking down) or +Z (looking up) instead.
struct PreviewCamera {
  glm::dvec3 eye{0.0};
  glm::dvec3 target{0.0, 0.0, -1.0};
  double fovY = 40.0;  // vertical field of view, degrees, in (0, 180)
};

struct PreviewOptions {
  int width = 1280, height = 720;          // pixels, 1..16384 each
  int supersample = 2;                     // K: K x K rays per pixel on a fixed grid, averaged in linear light
  std::optional<PreviewCamera> camera;     // none: automaticCamera() of the scene
  double autoFovY = 40.0;                  // the automatic camera's vertical field of view, degrees
  bool aoOnly = false;                     // draw V as grey (linear V, sRGB-encoded) instead of lighting
  bool sunShadows = true;                  // a shadow ray per lit sample
  // Light, linear RGB (scene-referred; a lit floor stays below 1, so nothing clips).
  // Towards the sun, world space: from the automatic camera's side, more from +X than from +Z, so the
  // faces the camera sees differ in brightness.
  glm::vec3 sunDirection = glm::normalize(glm::vec3(0.55f, 0.75f, 0.3f));
  glm::vec3 albedo{0.7f};                  // every surface: constant grey
  glm::vec3 sky{0.42f, 0.47f, 0.56f};      // hemisphere light from above (weighted by V)
  glm::vec3 ground{0.14f, 0.13f, 0.12f};   // hemisphere light from below (weighted by V)
  glm::vec3 sun{0.50f, 0.46f, 0.40f};      // sun irradiance on a surface facing it
  // Background (rays that hit nothing), linear in the ray direction's y: zenith at +1, horizon at 0,
  // nadir at -1 (a soft blue-grey, since the automatic camera looks down on it).
  glm::vec3 zenith{0.30f, 0.46f, 0.74f}, horizon{0.78f, 0.83f, 0.90f}, nadir{0.42f, 0.47f, 0.55f};
};

// An AO map: visibility V, width x height floats, row 0 at the top (v = 0), as NAME.ao.exr.
struct PreviewMap {
  int width = 0, height = 0;
  std::vector<float> visibility;
};

struct PreviewBlock {
  std::string name;
  BlockMesh mesh;  // block space; uvs = the set its maps are laid out on (may be empty without maps)
};

struct PreviewInstance {
  std::string name;
  int block = 0;                 // index into PreviewScene::blocks
  glm::dmat4 transform{1.0};     // block space -> world
  int map = -1;                  // index into PreviewScene::maps; -1: V = 1 everywhere
};

struct PreviewScene {
  std::vector<PreviewBlock> blocks;
  std::vector<PreviewMap> maps;  // shared by the instances that use the same file
  std::vector<PreviewInstance> instances;
};

// V at UV (u, v), bilinear between texel centres (texel (x, y) covers u in [x/W, (x+1)/W], v in
// [y/H, (y+1)/H], DESIGN.md 3.1; its centre is at ((x + 0.5)/W, (y + 0.5)/H)), clamped to the edge.
float sampleVisibility(const PreviewMap& map, glm::vec2 uv);

// The 8 world-space corners of every instance's (transformed) block bounding box: what the automatic
// camera frames. Far tighter than one box around the level, which for an L-shaped or multi-storey level
// holds much empty space.
std::vector<glm::dvec3> sceneCorners(const PreviewScene& scene);

// A three-quarter view of a point set: the view direction comes from azimuth 45 degrees (from +X
// towards +Z, i.e. the camera stands on the +X+Z side) and 35 degrees above the horizon; the target is
// the point whose view axis passes through the middle of the points' extent across the view; the
// distance is the nearest at which every point lies inside 95% of the vertical and horizontal field of
// view. No points: a view of a unit cube at the origin.
PreviewCamera automaticCamera(const std::vector<glm::dvec3>& points, double aspect, double fovY = 40.0);

// The same framing for any view direction: `back` is the unit vector from the target towards the eye.
// The picture's right and up axes follow the renderer's rule (PreviewCamera), so a view straight down
// (back = +Y) frames the scene with -Z up. automaticCamera(p, a, f) is framedCamera(p, a, f, back at
// azimuth 45, elevation 35), bit for bit.
PreviewCamera framedCamera(const std::vector<glm::dvec3>& points, double aspect, double fovY, const glm::dvec3& back);

// "ex,ey,ez,tx,ty,tz,fov": the form --camera reads (shortest round-trip decimals).
std::string formatCamera(const PreviewCamera& camera);

struct PreviewImage {
  int width = 0, height = 0;
  PreviewCamera camera;            // the camera used
  std::vector<uint8_t> rgb;        // 3 * W * H sRGB bytes, row 0 at the top
  // With keepSamples: V of each of the K x K rays of each pixel (pixel-major, then row-major in the
  // pixel), NaN where the ray hit nothing. The --compare difference is computed from these.
  int supersample = 1;
  std::vector<float> samples;
  size_t hitPixels = 0;            // pixels with at least one ray on geometry
};

// The scene in Embree for ray queries (the renderer's and the eye camera's, bake/preview_cameras.h):
// one Embree scene per block with triangles, instanced, shifted to levelOrigin() of the instances'
// boxes. Keeps pointers into `scene`, which must outlive it.
class PreviewTracer {
 public:
  explicit PreviewTracer(const PreviewScene& scene);
  ~PreviewTracer();
  PreviewTracer(const PreviewTracer&) = delete;
  PreviewTracer& operator=(const PreviewTracer&) = delete;

  // Level space = world - origin().
  const glm::dvec3& origin() const;
  // The nearest hit of a level-space ray with t in [tnear, tfar]: its distance and the unit geometric
  // normal of the triangle's front (counter-clockwise) side in level space. Thread-safe.
  struct Surface {
    float t = 0;
    glm::vec3 normal{0.0f};
  };
  std::optional<Surface> nearest(const glm::vec3& org, const glm::vec3& dir, float tnear, float tfar) const;

  struct Impl;  // defined in preview_render.cpp (the renderer reads its per-instance shading data)
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Renders the scene (the camera: opt.camera, or automaticCamera(sceneCorners(scene)) when absent).
// Throws InputError for bad options, InterruptedError when cancelled.
PreviewImage renderPreview(const PreviewScene& scene, const PreviewOptions& opt, bool keepSamples = false,
                           const ProgressFn& progress = {});

// One picture [left | right | difference] with a legend strip of comparisonLegendHeight() pixels
// below. The difference panel: the heat colour (formats/heatmap.h: black 0 -> red -> yellow -> white
// at and above heatScale) of the mean |V_left - V_right| over the pixel's rays; pixels whose rays all
// miss in both show the left background; pixels where one side hits geometry and the other does not
// (the two scenes differ) are magenta (255, 0, 255). Both images need keepSamples and the same camera.
//
// The screen-space error (DESIGN.md 5), in linear V: a pixel counts when at least one of its rays hits
// geometry in both images (so a magenta pixel counts through its rays that hit in both), and its error
// is e = the mean over those rays of V_left - V_right (signed, so that opposite errors inside one pixel
// cancel as they do on screen). Over the counted pixels: RMS of e, mean of e, the nearest-rank 99th
// percentile of |e| (the ceil(0.99 n)-th smallest) and max |e|; all 0 when no pixel counts. The heat
// colour stays the mean |V_left - V_right| (unchanged pictures; it also shows a pixel whose rays differ
// in opposite directions).
struct ComparisonImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  double maxDifference = 0;        // max over pixels (not magenta) of the mean |V_left - V_right|
  size_t mismatchedPixels = 0;     // magenta pixels
  size_t geometryPixels = 0;       // pixels with at least one ray on geometry in both
  double rms = 0, mean = 0, p99 = 0, maxAbs = 0;  // of e over the geometry pixels
};
ComparisonImage composeComparison(const PreviewImage& left, const PreviewImage& right, double heatScale,
                                  const std::string& leftLabel, const std::string& rightLabel);
int comparisonLegendHeight();

// Linear [0, 1] -> sRGB byte (IEC 61966-2-1 transfer function, clamped, rounded).
uint8_t encodeSrgb8(float linear);

// ---- Scene loading (the inputs of `aobake preview`) ----
//
// The input's kind is found from its content:
// - a layout (JSON with "blocks" and "instances"): every instance shows its block's own map (the
//   bake without neighbours);
// - a manifest (JSON with "layout" and "instances", from `assemble` or `reference`): every instance
//   shows the map the manifest lists for it; transforms come from the manifest's layout;
// - NAME.bake.json: the baked block alone (its glTF with its map);
// - NAME.glb / NAME.gltf: the block alone with the map of the first NAME.bake.json found in: mapsDir
//   (when given), the glTF's folder, then out/kit/ under the current folder (where scripts/demo.sh
//   bakes samples/kit). With mapsDir, DIR/NAME.ao.exr (laid out on TEXCOORD_0, or the EXR's
//   aobake:uvSet) is used when DIR holds no NAME.bake.json. No map found: V = 1 and a warning.
struct PreviewLoadOptions {
  std::filesystem::path mapsDir;   // for .glb/.gltf inputs
  bool allowExternal = false;      // glTF buffers outside the asset's folder
  std::vector<std::string> ignoreExtensions;  // required glTF extensions to load anyway (a block's report adds its own)
};

PreviewScene loadPreviewScene(const std::filesystem::path& input, const PreviewLoadOptions& opt = {},
                              const LogFn& log = {});

}  // namespace aobake
