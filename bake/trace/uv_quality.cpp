#include "bake/trace/uv_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace aobake {
namespace {

// 100 -> "100%", 0.625 -> "62.5%", 0.0004 -> "0.04%".
std::string percent(double f) {
  double p = f * 100.0;
  char buf[32];
  if (p >= 10 || p == 0) std::snprintf(buf, sizeof buf, "%.1f", p);
  else std::snprintf(buf, sizeof buf, "%.2g", p);
  std::string s = buf;
  if (s.find('.') != std::string::npos && s.find('e') == std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s + "%";
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

UvClaims countUvClaims(const BlockMesh& mesh, int width, int height, const UvQualityThresholds& th) {
  UvClaims c;
  if (!mesh.hasUv()) return c;
  // Claims per texel centre, top-left rule on counter-clockwise-normalized triangles. The work is the
  // triangles' bounding boxes in texels; past kClaimBudget (a tiling atlas whose every triangle spans the
  // map) the centres of a coarser grid are counted instead (the fraction is an area ratio).
  constexpr double kClaimBudget = 6.4e7;
  int W = width, H = height;
  if (W > 0 && H > 0) {
    double work = 0;
    for (const auto& t : mesh.triangles) {
      glm::vec2 lo(INFINITY), hi(-INFINITY);
      for (int k = 0; k < 3; ++k) lo = glm::min(lo, mesh.uvs[t[k]]), hi = glm::max(hi, mesh.uvs[t[k]]);
      lo = glm::clamp(lo, glm::vec2(0), glm::vec2(1)), hi = glm::clamp(hi, glm::vec2(0), glm::vec2(1));
      work += (double(hi.x - lo.x) * W + 1) * (double(hi.y - lo.y) * H + 1);
    }
    if (work > kClaimBudget) {
      double f = std::sqrt(kClaimBudget / work);
      W = std::max(std::min(W, 64), int(W * f));
      H = std::max(std::min(H, 64), int(H * f));
    }
    c.claimResolution = W;
    std::vector<uint8_t> claims(size_t(W) * H, 0);
    for (const auto& t : mesh.triangles) {
      glm::dvec2 v[3];
      for (int k = 0; k < 3; ++k) v[k] = glm::dvec2(double(mesh.uvs[t[k]].x) * W, double(mesh.uvs[t[k]].y) * H);
      double area = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
      if (!(std::fabs(area) > 0) || !std::isfinite(area)) continue;
      if (area < 0) std::swap(v[1], v[2]);
      double x0 = std::min({v[0].x, v[1].x, v[2].x}), x1 = std::max({v[0].x, v[1].x, v[2].x});
      double y0 = std::min({v[0].y, v[1].y, v[2].y}), y1 = std::max({v[0].y, v[1].y, v[2].y});
      int xa = std::max(0, int(std::ceil(x0 - 0.5))), xb = std::min(W - 1, int(std::floor(x1 - 0.5)));
      int ya = std::max(0, int(std::ceil(y0 - 0.5))), yb = std::min(H - 1, int(std::floor(y1 - 0.5)));
      bool topLeft[3];
      for (int e = 0; e < 3; ++e) {
        glm::dvec2 d = v[(e + 1) % 3] - v[e];
        topLeft[e] = d.y < 0 || (d.y == 0 && d.x > 0);
      }
      for (int y = ya; y <= yb; ++y)
        for (int x = xa; x <= xb; ++x) {
          glm::dvec2 p(x + 0.5, y + 0.5);
          bool inside = true;
          for (int e = 0; e < 3 && inside; ++e) {
            const glm::dvec2 &a = v[e], &b = v[(e + 1) % 3];
            double w = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
            inside = w > 0 || (w == 0 && topLeft[e]);
          }
          if (inside) {
            uint8_t& n = claims[size_t(y) * W + x];
            if (n < 2) ++n;
          }
        }
    }
    for (uint8_t n : claims) c.claimedTexels += n >= 1, c.overlapTexels += n >= 2;
  }
  const float lo = float(-th.rangeTolerance), hi = float(1.0 + th.rangeTolerance);
  for (const auto& t : mesh.triangles) {
    bool out = false;
    for (int k = 0; k < 3; ++k) {
      glm::vec2 u = mesh.uvs[t[k]];
      out |= !(u.x >= lo && u.x <= hi && u.y >= lo && u.y <= hi);
    }
    c.outsideTriangles += out;
  }
  return c;
}

UvQuality measureUvQuality(const BlockMesh& mesh, const TexelMap& texels, int uvSet, const UvClaims& claims) {
  UvQuality q;
  q.uvSet = uvSet;
  q.present = mesh.hasUv();
  q.triangles = mesh.triangles.size();
  q.resolution = texels.width;
  if (!q.present) return q;
  q.zeroAreaTriangles = texels.zeroAreaUvTriangles;
  q.coveredTexels = texels.coveredTexels;
  q.rasterOverlapTexels = texels.overlapTexels;
  q.claimResolution = claims.claimResolution;
  q.claimedTexels = claims.claimedTexels;
  q.overlapTexels = claims.overlapTexels;
  q.outsideTriangles = claims.outsideTriangles;
  q.min = texels.uvMin;
  q.max = texels.uvMax;
  if (q.triangles) {
    q.zeroAreaFraction = double(q.zeroAreaTriangles) / double(q.triangles);
    q.outsideFraction = double(q.outsideTriangles) / double(q.triangles);
  }
  if (q.claimedTexels) q.overlapFraction = double(q.overlapTexels) / double(q.claimedTexels);
  return q;
}

UvQuality measureUvQuality(const BlockMesh& mesh, const TexelMap& texels, int uvSet, const UvQualityThresholds& th) {
  return measureUvQuality(mesh, texels, uvSet, countUvClaims(mesh, texels.width, texels.height, th));
}

std::string uvUnusableReason(const UvQuality& q, const UvQualityThresholds& th) {
  const std::string set = "TEXCOORD_" + std::to_string(q.uvSet);
  const std::string head = set + " is unusable for an AO map: ";
  const std::string tail = "; generate lightmap UVs with --unwrap (or bake anyway with --allow-overlap)";
  if (!q.present) return set + " is missing; generate lightmap UVs with --unwrap";
  if (q.triangles == 0) return "";
  if (q.zeroAreaFraction > th.maxZeroAreaFraction)
    return head + percent(q.zeroAreaFraction) + " of its triangles have zero area in UV space (limit " +
           percent(th.maxZeroAreaFraction) + "; a colour-palette layout)" + tail;
  if (q.overlapFraction > th.maxOverlapFraction)
    return head + percent(q.overlapFraction) + " of its texels are claimed by more than one triangle (" +
           std::to_string(q.overlapTexels) + " of " + std::to_string(q.claimedTexels) + " at " +
           std::to_string(q.claimResolution) + " x " + std::to_string(q.claimResolution) + "; limit " +
           percent(th.maxOverlapFraction) + "; overlapping or tiling UVs)" + tail;
  if (q.outsideFraction > th.maxOutsideFraction)
    return head + percent(q.outsideFraction) + " of its triangles have UVs outside [" + number(-th.rangeTolerance) +
           ", " + number(1 + th.rangeTolerance) + "] (range u " + number(q.min.x) + ".." + number(q.max.x) + ", v " +
           number(q.min.y) + ".." + number(q.max.y) + "; limit " + percent(th.maxOutsideFraction) +
           "; repeating UVs)" + tail;
  if (q.coveredTexels == 0)
    return head + "its triangles cover no texel at " + std::to_string(q.resolution) + " x " +
           std::to_string(q.resolution) + tail;
  return "";
}

}  // namespace aobake
