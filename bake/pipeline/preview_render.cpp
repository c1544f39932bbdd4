// Preview rendering and its scene loading: see preview_render.h.
#include "bake/pipeline/preview_render.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <map>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "bake/runtime/compositor.h"
#include "bake/runtime/errors.h"
#include "bake/trace/level_scene.h"
#include "bake/pipeline/memory_budget.h"
#include "bake/trace/ray_origin.h"
#include "bake/trace/ray_scene.h"
#include "formats/bake_report.h"
#include "bake/runtime/exr_io.h"
#include "formats/file_util.h"
#include "formats/gltf_reader.h"
#include "bake/runtime/baked_block.h"
#include "formats/heatmap.h"
#include "bake/runtime/layout.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace aobake {

// ---- Sampling, camera, colour ----

float sampleVisibility(const PreviewMap& map, glm::vec2 uv) {
  if (map.width <= 0 || map.height <= 0 || map.visibility.empty()) return 1.0f;
  // Continuous texel coordinates whose integers are texel centres (centre of texel x at u = (x + 0.5)/W).
  const float fx = uv.x * float(map.width) - 0.5f, fy = uv.y * float(map.height) - 0.5f;
  if (!std::isfinite(fx) || !std::isfinite(fy)) return 1.0f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float ax = fx - x0f, ay = fy - y0f;
  auto clampX = [&](float x) { return int(std::clamp(x, 0.0f, float(map.width - 1))); };
  auto clampY = [&](float y) { return int(std::clamp(y, 0.0f, float(map.height - 1))); };
  const int x0 = clampX(x0f), x1 = clampX(x0f + 1), y0 = clampY(y0f), y1 = clampY(y0f + 1);
  auto at = [&](int x, int y) { return map.visibility[size_t(y) * map.width + x]; };
  const float top = at(x0, y0) + (at(x1, y0) - at(x0, y0)) * ax;
  const float bottom = at(x0, y1) + (at(x1, y1) - at(x0, y1)) * ax;
  return top + (bottom - top) * ay;
}

std::vector<glm::dvec3> sceneCorners(const PreviewScene& scene) {
  std::vector<Box3> blockBoxes;
  for (const auto& b : scene.blocks) blockBoxes.push_back(bounds(b.mesh));
  std::vector<glm::dvec3> points;
  for (const auto& inst : scene.instances) {
    const Box3& b = blockBoxes.at(size_t(inst.block));
    if (b.empty()) continue;
    for (int k = 0; k < 8; ++k) {
      glm::dvec4 p((k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z, 1.0);
      points.push_back(glm::dvec3(inst.transform * p));
    }
  }
  return points;
}

PreviewCamera automaticCamera(const std::vector<glm::dvec3>& points, double aspect, double fovY) {
  const double az = glm::radians(45.0), el = glm::radians(35.0);
  const glm::dvec3 back(std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az));  // target -> eye
  return framedCamera(points, aspect, fovY, back);
}

PreviewCamera framedCamera(const std::vector<glm::dvec3>& input, double aspect, double fovY, const glm::dvec3& back) {
  std::vector<glm::dvec3> points = input;
  if (points.empty())
    for (int k = 0; k < 8; ++k) points.push_back(glm::dvec3((k & 1) ? 0.5 : -0.5, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5));
  // The renderer's basis (renderPreview): up is +Y unless the view is within 0.01 degree of vertical.
  const glm::dvec3 f = -back;
  glm::dvec3 upHint(0, 1, 0);
  if (glm::length(glm::cross(f, upHint)) < std::sin(glm::radians(0.01))) upHint = f.y < 0 ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 0, 1);
  const glm::dvec3 r = glm::normalize(glm::cross(f, upHint)), u = glm::cross(r, f);
  // Target: the middle of the points' extent across the view (along r and u) and along it (f).
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (const auto& p : points) {
    const glm::dvec3 q(glm::dot(p, r), glm::dot(p, u), glm::dot(p, f));
    lo = glm::min(lo, q), hi = glm::max(hi, q);
  }
  const glm::dvec3 mid = 0.5 * (lo + hi);
  glm::dvec3 target = mid.x * r + mid.y * u + mid.z * f;
  const double size = std::max(1e-6, glm::length(hi - lo));
  // The nearest distance d at which every point q (relative to the target) projects inside the view
  // shrunk by the margin: |q.r| <= (d + q.f) tan(h) aspect and |q.u| <= (d + q.f) tan(h), and lies in front.
  const double margin = 0.95;
  const double tanV = std::tan(glm::radians(fovY) / 2) * margin, tanH = std::tan(glm::radians(fovY) / 2) * aspect * margin;
  auto fit = [&](const glm::dvec3& t) {
    double d = 0;
    for (const auto& p : points) {
      const glm::dvec3 q = p - t;
      const double qf = glm::dot(q, f);
      d = std::max({d, std::fabs(glm::dot(q, r)) / tanH - qf, std::fabs(glm::dot(q, u)) / tanV - qf, 1e-3 * size - qf});
    }
    return d;
  };
  double dist = fit(target);
  // Perspective enlarges the near side: move the target across the view until the projected extent is
  // centred (a few fixed steps; each step's fit keeps every point inside).
  for (int step = 0; step < 4; ++step) {
    const glm::dvec3 eye = target + dist * back;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const auto& p : points) {
      const glm::dvec3 q = p - eye;
      const double z = glm::dot(q, f), x = glm::dot(q, r) / (z * tanH), y = glm::dot(q, u) / (z * tanV);
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    target += dist * (0.5 * (x0 + x1) * tanH * r + 0.5 * (y0 + y1) * tanV * u);
    dist = fit(target);
  }
  PreviewCamera c;
  c.target = target;
  c.eye = target + dist * back;
  c.fovY = fovY;
  return c;
}

std::string formatCamera(const PreviewCamera& c) {
  const double v[7] = {c.eye.x, c.eye.y, c.eye.z, c.target.x, c.target.y, c.target.z, c.fovY};
  std::string s;
  for (int i = 0; i < 7; ++i) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v[i]);  // shortest decimal that reads back exactly
    if (i) s += ',';
    s.append(buf, r.ptr);
  }
  return s;
}

uint8_t encodeSrgb8(float linear) {
  float c = std::isfinite(linear) ? std::clamp(linear, 0.0f, 1.0f) : 0.0f;
  float e = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return uint8_t(std::lround(std::clamp(e, 0.0f, 1.0f) * 255.0f));
}

namespace {

glm::vec3 background(const PreviewOptions& o, const glm::vec3& dir) {
  const float y = std::clamp(dir.y, -1.0f, 1.0f);
  return o.horizon + (y >= 0 ? (o.zenith - o.horizon) * y : (o.nadir - o.horizon) * -y);
}

template <class V>
bool finite(const V& v) {
  for (int k = 0; k < V::length(); ++k)
    if (!std::isfinite(v[k])) return false;
  return true;
}

void validate(const PreviewOptions& o) {
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
    throw InputError("preview: the image size must be 1..16384 pixels each way, got " + std::to_string(o.width) + " x " +
                     std::to_string(o.height));
  if (o.supersample < 1 || o.supersample > 8) throw InputError("preview: supersample must be 1..8");
  if (o.camera) {
    const PreviewCamera& c = *o.camera;
    if (!finite(c.eye) || !finite(c.target) || !std::isfinite(c.fovY) || !(c.fovY > 0 && c.fovY < 180))
      throw InputError("preview: the camera needs finite numbers and a field of view in (0, 180) degrees");
    if (c.eye == c.target) throw InputError("preview: the camera's eye and target are the same point");
  }
  if (!(o.autoFovY > 0 && o.autoFovY < 180)) throw InputError("preview: the field of view must lie in (0, 180) degrees");
  if (!finite(o.sunDirection) || glm::length(o.sunDirection) == 0.0f)
    throw InputError("preview: the sun direction must be a finite non-zero vector");
}

}  // namespace

// ---- The scene in Embree ----

struct PreviewTracer::Impl {
  // Per Embree instance, what shading needs in level space (float: the level is already shifted near 0).
  struct Instance {
    const PreviewBlock* block = nullptr;
    const BlockScene* scene = nullptr;
    const PreviewMap* map = nullptr;
    glm::mat3 linear{1.0f}, normal{1.0f};  // block -> level (linear part), its inverse transpose
    glm::vec3 translation{0.0f};
    float originScale = 1.0f;              // for offsetRayOrigin: the block's size in level space
  };
  std::vector<std::unique_ptr<BlockScene>> blockScenes;
  std::vector<Instance> instances;  // by Embree instance id
  glm::dvec3 origin{0.0};
  std::unique_ptr<LevelScene> level;
};

PreviewTracer::PreviewTracer(const PreviewScene& scene) : impl_(std::make_unique<Impl>()) {
  Impl& T = *impl_;
  // Embree scenes of the blocks with triangles; instances of empty blocks are left out.
  T.blockScenes.resize(scene.blocks.size());
  for (size_t b = 0; b < scene.blocks.size(); ++b)
    if (!scene.blocks[b].mesh.triangles.empty()) T.blockScenes[b] = std::make_unique<BlockScene>(scene.blocks[b].mesh, false);
  std::vector<Box3> worldBoxes;
  std::vector<size_t> used;  // Embree instance id -> scene instance
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const PreviewInstance& inst = scene.instances[i];
    if (inst.block < 0 || size_t(inst.block) >= scene.blocks.size()) throw Error(ExitCode::Failure, "preview: instance block index out of range");
    if (inst.map >= int(scene.maps.size())) throw Error(ExitCode::Failure, "preview: instance map index out of range");
    if (!T.blockScenes[size_t(inst.block)]) continue;
    used.push_back(i);
    worldBoxes.push_back(transformBox(T.blockScenes[size_t(inst.block)]->bounds(), inst.transform));
  }
  // Level space = world - origin, composed in double, so a level far from the world origin keeps float precision.
  T.origin = levelOrigin(worldBoxes);
  std::vector<glm::dmat4> toLevel;
  std::vector<int> instBlock;
  for (size_t i : used) {
    const PreviewInstance& inst = scene.instances[i];
    glm::dmat4 m = inst.transform;
    m[3] -= glm::dvec4(T.origin, 0.0);
    toLevel.push_back(m);
    instBlock.push_back(inst.block);
    Impl::Instance s;
    s.block = &scene.blocks[size_t(inst.block)];
    s.scene = T.blockScenes[size_t(inst.block)].get();
    s.map = inst.map >= 0 ? &scene.maps[size_t(inst.map)] : nullptr;
    const glm::dmat3 lin(m);
    s.linear = glm::mat3(lin);
    s.normal = glm::mat3(glm::transpose(glm::inverse(lin)));
    s.translation = glm::vec3(glm::dvec3(m[3]));
    double maxScale = 0;
    for (int c = 0; c < 3; ++c) maxScale = std::max(maxScale, glm::length(lin[c]));
    s.originScale = std::max(1e-30f, float(s.scene->scale() * maxScale));
    T.instances.push_back(s);
  }
  std::vector<const BlockScene*> scenes;
  for (const auto& b : T.blockScenes) scenes.push_back(b.get());
  T.level = std::make_unique<LevelScene>(scenes, instBlock, toLevel);
}

PreviewTracer::~PreviewTracer() = default;

const glm::dvec3& PreviewTracer::origin() const { return impl_->origin; }

std::optional<PreviewTracer::Surface> PreviewTracer::nearest(const glm::vec3& org, const glm::vec3& dir, float tnear,
                                                             float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = org.x, rh.ray.org_y = org.y, rh.ray.org_z = org.z;
  rh.ray.dir_x = dir.x, rh.ray.dir_y = dir.y, rh.ray.dir_z = dir.z;
  rh.ray.tnear = tnear, rh.ray.tfar = tfar, rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu, rh.ray.id = 0, rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->level->handle(), &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.instID[0] >= impl_->instances.size()) return std::nullopt;
  const Impl::Instance& s = impl_->instances[rh.hit.instID[0]];
  return Surface{rh.ray.tfar, glm::normalize(s.normal * s.scene->triNormal(rh.hit.primID))};
}

PreviewImage renderPreview(const PreviewScene& scene, const PreviewOptions& opt, bool keepSamples,
                           const ProgressFn& progress) {
  validate(opt);
  const int W = opt.width, H = opt.height, K = opt.supersample;
  const size_t pixels = size_t(W) * H;
  checkMemory(pixels * 3 + (keepSamples ? pixels * K * K * sizeof(float) : 0), "preview: the image");

  PreviewImage img;
  img.width = W, img.height = H, img.supersample = K;
  img.camera = opt.camera ? *opt.camera : automaticCamera(sceneCorners(scene), double(W) / H, opt.autoFovY);

  const PreviewTracer tracer(scene);
  const std::vector<PreviewTracer::Impl::Instance>& shading = tracer.impl().instances;
  const glm::dvec3 origin = tracer.origin();

  // Camera basis in level space.
  const glm::dvec3 eyeD = img.camera.eye - origin, targetD = img.camera.target - origin;
  const glm::vec3 eye(eyeD);
  const glm::vec3 fwd(glm::normalize(targetD - eyeD));
  glm::vec3 up(0, 1, 0);
  if (glm::length(glm::cross(fwd, up)) < std::sin(glm::radians(0.01f))) up = fwd.y < 0 ? glm::vec3(0, 0, -1) : glm::vec3(0, 0, 1);
  const glm::vec3 right = glm::normalize(glm::cross(fwd, up));
  up = glm::cross(right, fwd);
  const float tanHalf = float(std::tan(glm::radians(img.camera.fovY) / 2)), aspect = float(W) / float(H);
  const glm::vec3 sunDir = glm::normalize(opt.sunDirection);

  img.rgb.assign(pixels * 3, 0);
  if (keepSamples) img.samples.assign(pixels * K * K, NAN);
  std::vector<size_t> hitCount(size_t(H), 0);
  ProgressTracker tracker(progress, "pixels", size_t(H));
  RTCScene handle = tracer.impl().level->handle();

  tbb::parallel_for(tbb::blocked_range<int>(0, H, 4), [&](const tbb::blocked_range<int>& rows) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // neighbouring primary rays
    RTCIntersectContext shadowCtx;
    rtcInitIntersectContext(&shadowCtx);
    for (int py = rows.begin(); py != rows.end(); ++py) {
      size_t hits = 0;
      for (int px = 0; px < W; ++px) {
        glm::vec3 sum(0.0f);
        bool anyHit = false;
        for (int j = 0; j < K; ++j)
          for (int i = 0; i < K; ++i) {
            // The sub-sample at the centre of cell (i, j) of the pixel's K x K grid.
            const float sx = (2.0f * (float(px) + (float(i) + 0.5f) / float(K)) / float(W) - 1.0f) * tanHalf * aspect;
            const float sy = (1.0f - 2.0f * (float(py) + (float(j) + 0.5f) / float(K)) / float(H)) * tanHalf;
            const glm::vec3 dir = glm::normalize(fwd + sx * right + sy * up);
            RTCRayHit rh;
            rh.ray.org_x = eye.x, rh.ray.org_y = eye.y, rh.ray.org_z = eye.z;
            rh.ray.dir_x = dir.x, rh.ray.dir_y = dir.y, rh.ray.dir_z = dir.z;
            rh.ray.tnear = 0.0f, rh.ray.tfar = INFINITY, rh.ray.time = 0.0f;
            rh.ray.mask = 0xFFFFFFFFu, rh.ray.id = 0, rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(handle, &ctx, &rh);
            float V = NAN;
            glm::vec3 colour;
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.instID[0] >= shading.size()) {
              colour = background(opt, dir);
            } else {
              anyHit = true;
              const PreviewTracer::Impl::Instance& s = shading[rh.hit.instID[0]];
              const BlockMesh& mesh = s.block->mesh;
              const unsigned prim = rh.hit.primID;
              const glm::uvec3 tri = mesh.triangles[prim];
              const float b1 = rh.hit.u, b2 = rh.hit.v, b0 = 1.0f - b1 - b2;
              V = 1.0f;
              if (s.map && mesh.hasUv())
                V = sampleVisibility(*s.map, b0 * mesh.uvs[tri.x] + b1 * mesh.uvs[tri.y] + b2 * mesh.uvs[tri.z]);
              glm::vec3 ng = glm::normalize(s.normal * s.scene->triNormal(prim));
              glm::vec3 ns = ng;
              if (!mesh.normals.empty()) {
                glm::vec3 nb = b0 * mesh.normals[tri.x] + b1 * mesh.normals[tri.y] + b2 * mesh.normals[tri.z];
                if (glm::dot(nb, nb) > 0) ns = glm::normalize(s.normal * nb);
              }
              // Seen from behind: shade the side the viewer sees (the map holds the front's V).
              if (glm::dot(ng, dir) > 0) ng = -ng, ns = -ns;
              if (opt.aoOnly) {
                colour = glm::vec3(V);
              } else {
                glm::vec3 light = V * (opt.ground + (opt.sky - opt.ground) * (0.5f + 0.5f * ns.y));
                const float ndl = glm::dot(ns, sunDir);
                if (ndl > 0 && glm::dot(ng, sunDir) > 0) {
                  bool lit = true;
                  if (opt.sunShadows) {
                    const glm::vec3 pb = b0 * mesh.positions[tri.x] + b1 * mesh.positions[tri.y] + b2 * mesh.positions[tri.z];
                    const glm::vec3 p = offsetRayOrigin(s.linear * pb + s.translation, ng, s.originScale);
                    lit = !rayOccluded(handle, shadowCtx, p, sunDir, INFINITY);
                  }
                  if (lit) light += opt.sun * ndl;
                }
                colour = opt.albedo * light;
              }
            }
            sum += colour;
            if (keepSamples) img.samples[(size_t(py) * W + px) * K * K + size_t(j) * K + i] = V;
          }
        const glm::vec3 c = sum / float(K * K);
        uint8_t* out = &img.rgb[(size_t(py) * W + px) * 3];
        for (int k = 0; k < 3; ++k) out[k] = encodeSrgb8(c[k]);
        hits += anyHit;
      }
      hitCount[size_t(py)] = hits;
      tracker.add(1);
    }
  });
  checkEmbree("rendering the preview");
  for (size_t h : hitCount) img.hitPixels += h;
  return img;
}

// ---- Comparison ----

namespace {

constexpr int kLegendHeight = 30;

}  // namespace

int comparisonLegendHeight() { return kLegendHeight; }

ComparisonImage composeComparison(const PreviewImage& L, const PreviewImage& R, double heatScale,
                                  const std::string& leftLabel, const std::string& rightLabel) {
  if (L.width != R.width || L.height != R.height || L.supersample != R.supersample)
    throw Error(ExitCode::Failure, "composeComparison: the two images differ in size");
  const int W = L.width, H = L.height, S = L.supersample * L.supersample;
  const size_t pixels = size_t(W) * H;
  if (L.samples.size() != pixels * S || R.samples.size() != pixels * S)
    throw Error(ExitCode::Failure, "composeComparison: render both images with keepSamples");
  ComparisonImage out;
  out.width = 3 * W, out.height = H + kLegendHeight;
  out.rgb.assign(size_t(out.width) * out.height * 3, 24);
  RgbCanvas c{out.width, out.height, out.rgb};
  const uint8_t magenta[3] = {255, 0, 255}, white[3] = {230, 230, 230};
  std::vector<double> absError;  // |e| of each geometry pixel, for the percentile
  double sumError = 0, sumSquares = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t p = size_t(y) * W + x;
      c.set(x, y, &L.rgb[p * 3]);
      c.set(W + x, y, &R.rgb[p * 3]);
      double diff = 0, signedDiff = 0;
      int both = 0, one = 0;
      for (int s = 0; s < S; ++s) {
        const float a = L.samples[p * S + s], b = R.samples[p * S + s];
        if (std::isnan(a) != std::isnan(b)) ++one;
        else if (!std::isnan(a)) ++both, diff += std::fabs(double(a) - double(b)), signedDiff += double(a) - double(b);
      }
      if (both) {
        // Serial, in pixel order: the sums are the same for any thread count.
        const double e = signedDiff / both;
        sumError += e, sumSquares += e * e;
        absError.push_back(std::fabs(e));
        out.maxAbs = std::max(out.maxAbs, std::fabs(e));
      }
      uint8_t rgb[3];
      if (one) {
        std::memcpy(rgb, magenta, 3);
        ++out.mismatchedPixels;
      } else if (both) {
        diff /= both;
        out.maxDifference = std::max(out.maxDifference, diff);
        heatColour(heatScale > 0 ? diff / heatScale : 0.0, rgb);
      } else {
        std::memcpy(rgb, &L.rgb[p * 3], 3);  // background in both
      }
      c.set(2 * W + x, y, rgb);
    }
  out.geometryPixels = absError.size();
  if (!absError.empty()) {
    const double n = double(absError.size());
    out.rms = std::sqrt(sumSquares / n);
    out.mean = sumError / n;
    // Nearest rank: the ceil(99 n / 100)-th smallest value (1-based), in integers (0.99 * n in floating
    // point can land just above an integer and skip a rank).
    const size_t rank = (99 * absError.size() + 99) / 100;
    std::nth_element(absError.begin(), absError.begin() + std::ptrdiff_t(rank - 1), absError.end());
    out.p99 = absError[rank - 1];
  }
  // Legend: the two inputs' names under their panels, the colour bar and its scale under the difference.
  const int scale = W >= 480 ? 2 : 1;  // stb_easy_font's glyphs are about 7 pixels high
  c.text(4, H + 8, leftLabel, scale, white);
  c.text(W + 4, H + 8, rightLabel, scale, white);
  const int bx = 2 * W + 4, bw = std::max(2, W - 8);
  c.heatBar(bx, H + 3, bw, 7);
  char buf[96];
  std::snprintf(buf, sizeof buf, "|V left - V right|: 0 .. >= %.3g%s", heatScale,
                out.mismatchedPixels ? "   magenta: geometry differs" : "");
  c.text(bx, H + 13, buf, scale, white);
  return out;
}

// ---- Scene loading ----

namespace {

std::string lower(std::string s) {
  for (char& ch : s) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

class SceneLoader {
 public:
  SceneLoader(const PreviewLoadOptions& opt, const LogFn& log) : opt_(opt), log_(log) {}

  // A baked block (its NAME.bake.json): loads its glTF once; returns the block index and its own map.
  int bakedBlock(const fs::path& report, const std::string& who, fs::path* ownMap, int* resolution) {
    const std::string key = pathString(fs::weakly_canonical(report));
    auto it = blocks_.find(key);
    if (it == blocks_.end()) {
      std::error_code ec;
      if (!fs::is_regular_file(report, ec)) throw InputError(who + pathString(report) + " not found (bake the block first)");
      json j = readJsonFile(report);
      Known k;
      try {
        const fs::path dir = report.parent_path();
        const fs::path input = dir / fs::u8path(j.at("input").get<std::string>());
        k.map = dir / fs::u8path(j.at("outputs").at("ao").get<std::string>());
        k.resolution = j.contains("texels") ? j["texels"].value("resolution", 0) : 0;
        k.block = addBlock(j.at("block").get<std::string>(), input, j.at("uvSet").get<int>(),
                           j.at("inputHash").get<std::string>(), who, recordedLoadOptions(j));
      } catch (const json::exception& e) {
        throw InputError(who + pathString(report) + ": not a valid NAME.bake.json (" + e.what() + ")");
      }
      it = blocks_.emplace(key, k).first;
    }
    if (ownMap) *ownMap = it->second.map;
    if (resolution) *resolution = it->second.resolution;
    return it->second.block;
  }

  // A glTF block; inputHash (when known) is checked against the file read.
  // `recorded`: the bake report's load options (its --allow-external and --ignore-extension), if any.
  int addBlock(const std::string& name, const fs::path& gltf, int uvSet, const std::string& inputHash, const std::string& who,
               const GltfLoadOptions& recorded = {}) {
    GltfLoadOptions lo = recorded;
    lo.uvSet = uvSet;
    lo.requireUv = uvSet >= 0;
    lo.allowExternal = opt_.allowExternal || recorded.allowExternal;
    lo.ignoreExtensions.insert(lo.ignoreExtensions.end(), opt_.ignoreExtensions.begin(), opt_.ignoreExtensions.end());
    GltfLoadResult r;
    try {
      r = loadGltf(gltf, lo);
    } catch (const InputError& e) {
      throw InputError(who + e.what());
    }
    if (!inputHash.empty() && hashFiles(r.files) != inputHash)
      warn(pathString(gltf) + " changed since block \"" + name + "\" was baked; its map may not fit (bake it again)");
    scene_.blocks.push_back({name, std::move(r.mesh)});
    return int(scene_.blocks.size() - 1);
  }

  // An AO map (NAME.ao.exr), read once however many instances use it. resolution: the expected texels
  // per side for the memory check (0 = unknown).
  int map(const fs::path& file, int resolution, const std::string& who) {
    const std::string key = pathString(fs::weakly_canonical(file));
    auto it = maps_.find(key);
    if (it != maps_.end()) return it->second;
    mapBytes_ += size_t(resolution) * resolution * sizeof(float);
    checkMemory(mapBytes_, "preview: reading the AO maps");
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw InputError(who + pathString(file) + ": AO map not found");
    AoMap a;
    try {
      a = readAoMap(file);
    } catch (const InputError& e) {
      throw InputError(who + e.what());
    }
    PreviewMap m;
    m.width = a.width, m.height = a.height;
    m.visibility = std::move(a.visibility);
    scene_.maps.push_back(std::move(m));
    maps_.emplace(key, int(scene_.maps.size() - 1));
    return int(scene_.maps.size() - 1);
  }

  void instance(const std::string& name, int block, const glm::dmat4& transform, int map) {
    scene_.instances.push_back({name, block, transform, map});
  }

  void warn(const std::string& line) {
    if (log_) log_("warning: " + line);
  }

  PreviewScene take() { return std::move(scene_); }

 private:
  struct Known {
    int block = -1;
    fs::path map;
    int resolution = 0;
  };
  const PreviewLoadOptions& opt_;
  const LogFn& log_;
  PreviewScene scene_;
  std::map<std::string, Known> blocks_;
  std::map<std::string, int> maps_;
  size_t mapBytes_ = 0;
};

// Adds a layout's instances, each showing the map `maps` names for it (none, or not named there: its
// block's own map); `source` names the file in messages. Returns how many `maps` did not name.
size_t addLayoutInstances(SceneLoader& L, const Layout& layout, const std::string& source,
                          const std::map<std::string, fs::path>* maps) {
  size_t missing = 0;
  for (size_t i = 0; i < layout.instances.size(); ++i) {
    const LayoutInstance& li = layout.instances[i];
    const std::string who = source + ": " + describeInstance(i, li.name) + ", block \"" + li.block + "\": ";
    fs::path own;
    int res = 0;
    int b = L.bakedBlock(layout.blocks.at(li.block), who, &own, &res);
    auto it = maps ? maps->find(li.name) : std::map<std::string, fs::path>::const_iterator();
    const bool named = maps && it != maps->end();
    missing += maps && !named;
    L.instance(li.name, b, li.transform, L.map(named ? it->second : own, res, who));
  }
  return missing;
}

void loadLayout(SceneLoader& L, const fs::path& file) { addLayoutInstances(L, readLayout(file), pathString(file), nullptr); }

void loadManifest(SceneLoader& L, const fs::path& file, const json& m) {
  const fs::path dir = file.parent_path();
  const std::string mname = pathString(file);
  fs::path layoutFile;
  std::map<std::string, fs::path> maps;
  try {
    layoutFile = dir / fs::u8path(m.at("layout").get<std::string>());
    for (const auto& e : m.at("instances")) maps[e.at("name").get<std::string>()] = dir / fs::u8path(e.at("map").get<std::string>());
  } catch (const json::exception& e) {
    throw InputError(mname + ": not a valid manifest (" + e.what() + ")");
  }
  Layout layout;
  try {
    layout = readLayout(layoutFile);
  } catch (const InputError& e) {
    throw InputError(mname + ": its layout: " + e.what());
  }
  const size_t missing = addLayoutInstances(L, layout, mname, &maps);
  if (missing)
    L.warn(mname + ": " + std::to_string(missing) + " instances of " + pathString(layoutFile) +
           " are not in the manifest; they show their blocks' own maps");
}

void loadGltfBlock(SceneLoader& L, const fs::path& gltf, const PreviewLoadOptions& opt) {
  std::string name = pathString(gltf.stem());
  const std::string who = pathString(gltf) + ": ";
  std::vector<fs::path> reports;
  if (!opt.mapsDir.empty()) {
    reports.push_back(opt.mapsDir / fs::u8path(name + ".bake.json"));
  } else {
    reports.push_back(gltf.parent_path() / fs::u8path(name + ".bake.json"));
    reports.push_back(fs::path("out") / "kit" / fs::u8path(name + ".bake.json"));
  }
  std::error_code ec;
  for (const auto& r : reports)
    if (fs::is_regular_file(r, ec)) {
      json j = readJsonFile(r);
      fs::path own;
      int block = -1, res = 0;
      try {
        own = r.parent_path() / fs::u8path(j.at("outputs").at("ao").get<std::string>());
        res = j.contains("texels") ? j["texels"].value("resolution", 0) : 0;
        // The given file, on the UV set the maps were baked on; the hash says whether the map still fits it.
        block = L.addBlock(name, gltf, j.at("uvSet").get<int>(), j.at("inputHash").get<std::string>(), who,
                           recordedLoadOptions(j));
      } catch (const json::exception& e) {
        throw InputError(who + pathString(r) + ": not a valid NAME.bake.json (" + e.what() + ")");
      }
      L.instance(name, block, glm::dmat4(1.0), L.map(own, res, who));
      return;
    }
  if (!opt.mapsDir.empty()) {
    const fs::path exr = opt.mapsDir / fs::u8path(name + ".ao.exr");
    if (!fs::is_regular_file(exr, ec))
      throw InputError(who + "--maps " + pathString(opt.mapsDir) + " holds neither " + name + ".bake.json nor " + name + ".ao.exr");
    int uvSet = 0;
    if (const ExrAttribute* a = readExr(exr).attribute("aobake:uvSet"))
      if (const int* v = std::get_if<int>(&a->value)) uvSet = *v;
    int block = L.addBlock(name, gltf, uvSet, "", who);
    L.instance(name, block, glm::dmat4(1.0), L.map(exr, 0, who));
    return;
  }
  L.warn(who + "no baked map found (looked for " + name + ".bake.json beside it and in out/kit/); rendering with V = 1 "
         "(bake it with aobake bake, or give --maps DIR)");
  int block = L.addBlock(name, gltf, -1, "", who);
  L.instance(name, block, glm::dmat4(1.0), -1);
}

}  // namespace

PreviewScene loadPreviewScene(const fs::path& input, const PreviewLoadOptions& opt, const LogFn& log) {
  std::error_code ec;
  if (!fs::is_regular_file(input, ec)) throw InputError(pathString(input) + ": not found");
  SceneLoader L(opt, log);
  const std::string ext = lower(pathString(input.extension()));
  if (ext == ".glb" || ext == ".gltf") {
    loadGltfBlock(L, input, opt);
  } else if (ext == ".json") {
    json j = readJsonFile(input);
    if (!j.is_object()) throw InputError(pathString(input) + ": not a layout, manifest or NAME.bake.json");
    if (j.contains("block") && j.contains("outputs")) {
      const std::string who = pathString(input) + ": ";
      fs::path own;
      int res = 0;
      int b = L.bakedBlock(input, who, &own, &res);
      L.instance(j.value("block", std::string("block")), b, glm::dmat4(1.0), L.map(own, res, who));
    } else if (j.contains("layout") && j.contains("instances")) {
      loadManifest(L, input, j);
    } else if (j.contains("instances") && j.contains("blocks")) {
      loadLayout(L, input);
    } else {
      throw InputError(pathString(input) + ": not a layout, manifest or NAME.bake.json (no \"instances\" or \"outputs\")");
    }
  } else {
    throw InputError(pathString(input) + ": expected a layout or manifest (.json), a NAME.bake.json or a block (.glb, .gltf)");
  }
  return L.take();
}

}  // namespace aobake
