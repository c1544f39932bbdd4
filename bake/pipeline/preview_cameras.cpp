// The named preview cameras: see preview_cameras.h.
#include "bake/pipeline/preview_cameras.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace aobake {

namespace {

struct ViewDef {
  PreviewView view;
  const char* name;
  double azimuth;  // degrees, for the three-quarter views
};

constexpr ViewDef kViews[] = {
    {PreviewView::SouthEast, "se", 45.0}, {PreviewView::SouthWest, "sw", 135.0}, {PreviewView::NorthWest, "nw", 225.0},
    {PreviewView::NorthEast, "ne", 315.0}, {PreviewView::Top, "top", 0.0},        {PreviewView::Eye, "eye", 0.0},
};

const ViewDef& def(PreviewView v) {
  for (const ViewDef& d : kViews)
    if (d.view == v) return d;
  return kViews[0];
}

// From the target towards the eye at this azimuth (from +X towards +Z) and elevation, degrees; the same
// expression as automaticCamera's, so that azimuth 45, elevation 35 gives its vector bit for bit.
glm::dvec3 backDirection(double azimuthDeg, double elevationDeg) {
  const double az = glm::radians(azimuthDeg), el = glm::radians(elevationDeg);
  return glm::dvec3(std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az));
}

constexpr int kColumns = 64;        // columns along the box's longer horizontal side
constexpr int kHitsPerColumn = 32;  // surfaces followed down one column
constexpr int kSightRays = 16;      // horizontal rays per candidate eye
constexpr double kClearance = 0.3;  // metres at kEyeHeight: how far a body keeps from walls

struct Candidate {
  glm::vec3 eye{0.0f};  // level space
  int hits = 0;         // sight rays that met geometry
  int longest = -1;     // the sight ray with the longest hit (the first of equals)
  float longestT = 0;   // its distance
};

// The eye rule of preview_cameras.h, steps 1 to 4; nullopt when no place qualifies.
std::optional<PreviewCamera> eyeInside(const PreviewScene& scene, const glm::dvec3& lo, const glm::dvec3& hi) {
  const glm::dvec3 ext = hi - lo;
  const double s = std::max({ext.x, ext.y, ext.z});
  const double horizontal = std::max(ext.x, ext.z);
  if (!(s > 0) || !(horizontal > 0) || !std::isfinite(s)) return std::nullopt;
  const double h = std::min(kEyeHeight, kEyeShare * ext.y);
  if (!(h > 0)) return std::nullopt;  // a flat scene: nothing to look across
  const PreviewTracer tracer(scene);
  const glm::dvec3 lloD = lo - tracer.origin(), lhiD = hi - tracer.origin();  // the box in level space
  const float hf = float(h), eps = float(h * 1e-3);  // eps: steps past a surface already met

  // Step 2: places to stand, in column order (x fastest), top to bottom within a column.
  const int nx = std::max(1, int(std::ceil(kColumns * ext.x / horizontal - 1e-9)));
  const int nz = std::max(1, int(std::ceil(kColumns * ext.z / horizontal - 1e-9)));
  const glm::vec3 down(0, -1, 0), up(0, 1, 0);
  const float top = float(lhiD.y + s);  // above everything
  const float cosMaxSlope = float(std::cos(glm::radians(45.0)));
  std::vector<glm::vec3> places;
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      const glm::vec3 org(float(lloD.x + (i + 0.5) * ext.x / nx), top, float(lloD.z + (k + 0.5) * ext.z / nz));
      float tnear = 0;
      for (int n = 0; n < kHitsPerColumn; ++n) {
        const auto hit = tracer.nearest(org, down, tnear, INFINITY);
        if (!hit) break;
        tnear = hit->t + eps;
        if (hit->normal.y < cosMaxSlope) continue;  // a wall, a slope too steep, or an underside
        const glm::vec3 p(org.x, org.y - hit->t, org.z);
        if (!tracer.nearest(p, up, eps, hf)) places.push_back(p);
      }
    }
  if (places.empty()) return std::nullopt;

  // Step 3: the floor, the most populated height bin (std::map: the lowest bin wins a tie).
  const double bin = h / 4;
  auto binOf = [&](const glm::vec3& p) { return int(std::floor((double(p.y) - lloD.y) / bin)); };
  std::map<int, size_t> counts;
  for (const auto& p : places) ++counts[binOf(p)];
  int floorBin = counts.begin()->first;
  size_t most = 0;
  for (const auto& [b, n] : counts)
    if (n > most) most = n, floorBin = b;

  // Step 4: the most enclosed floor place with room to stand, then the one with the longest view.
  const float clearance = float(kClearance * h / kEyeHeight);
  std::optional<Candidate> best;
  for (const auto& p : places) {
    if (binOf(p) != floorBin) continue;
    Candidate c;
    c.eye = p + glm::vec3(0, hf, 0);
    bool tooClose = false;
    for (int k = 0; k < kSightRays && !tooClose; ++k) {
      const double az = glm::radians(360.0 * k / kSightRays);
      const glm::vec3 dir(float(std::cos(az)), 0.0f, float(std::sin(az)));
      const auto hit = tracer.nearest(c.eye, dir, 0.0f, INFINITY);
      if (!hit) continue;
      tooClose = hit->t < clearance;
      ++c.hits;
      if (hit->t > c.longestT) c.longestT = hit->t, c.longest = k;
    }
    if (tooClose || c.hits == 0) continue;
    if (!best || c.hits > best->hits || (c.hits == best->hits && c.longestT > best->longestT)) best = c;
  }
  if (!best) return std::nullopt;

  const double az = glm::radians(360.0 * best->longest / kSightRays), pitch = glm::radians(kEyePitchDown);
  const glm::dvec3 dir(std::cos(az) * std::cos(pitch), -std::sin(pitch), std::sin(az) * std::cos(pitch));
  PreviewCamera cam;
  cam.eye = glm::dvec3(best->eye) + tracer.origin();
  cam.target = cam.eye + double(best->longestT) * dir;
  cam.fovY = kEyeFovY;
  return cam;
}

}  // namespace

const std::vector<PreviewView>& previewViews() {
  static const std::vector<PreviewView> all = [] {
    std::vector<PreviewView> v;
    for (const ViewDef& d : kViews) v.push_back(d.view);
    return v;
  }();
  return all;
}

std::string previewViewName(PreviewView v) { return def(v).name; }

std::vector<std::string> previewViewNames() {
  std::vector<std::string> names;
  for (const ViewDef& d : kViews) names.push_back(d.name);
  return names;
}

std::optional<PreviewView> parsePreviewView(const std::string& name) {
  for (const ViewDef& d : kViews)
    if (name == d.name) return d.view;
  return std::nullopt;
}

PreviewCamera previewViewCamera(PreviewView v, const PreviewScene& scene, const std::vector<glm::dvec3>& corners,
                                double aspect, double fovY, const LogFn& log) {
  switch (v) {
    case PreviewView::SouthEast:
      return automaticCamera(corners, aspect, fovY);
    case PreviewView::SouthWest:
    case PreviewView::NorthWest:
    case PreviewView::NorthEast:
      return framedCamera(corners, aspect, fovY, backDirection(def(v).azimuth, 35.0));
    case PreviewView::Top:
      return framedCamera(corners, aspect, fovY, glm::dvec3(0, 1, 0));
    case PreviewView::Eye:
      break;
  }
  // The box of the corners, as framedCamera's default when there are none.
  glm::dvec3 lo(-0.5), hi(0.5);
  if (!corners.empty()) {
    lo = glm::dvec3(INFINITY), hi = glm::dvec3(-INFINITY);
    for (const auto& p : corners) lo = glm::min(lo, p), hi = glm::max(hi, p);
  }
  if (auto cam = eyeInside(scene, lo, hi)) return *cam;
  if (log) log("eye view: no place to stand inside the scene with geometry around it; a low view from outside instead "
               "(azimuth 45, elevation 10 degrees)");
  return framedCamera(corners, aspect, fovY, backDirection(45.0, 10.0));
}

}  // namespace aobake
