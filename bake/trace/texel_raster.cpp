// UV-space rasterization: see texel_raster.h. Triangles are binned into 32x32-texel tiles; each tile is
// rasterized on its own (TBB) visiting its triangles in index order, so the result does not depend on
// the thread count. Geometry in texel units is evaluated in double precision.
#include "bake/trace/texel_raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

namespace aobake {
namespace {

constexpr int kTile = 32;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

struct Tri2 {
  glm::dvec2 a, b, c;
  double area;  // signed, twice the area
};

inline double edgeFn(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& q) {
  return (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x);
}

inline glm::dvec3 barycentric(const Tri2& t, const glm::dvec2& q) {
  return glm::dvec3(edgeFn(t.b, t.c, q), edgeFn(t.c, t.a, q), edgeFn(t.a, t.b, q)) / t.area;
}

// A triangle's separating axes against a texel square: per edge, its normal and the triangle's extent along
// it. Computed once per triangle and tile rather than per texel (the same arithmetic, so the same bits).
struct TriAxes {
  glm::dvec2 axis[3];
  double tmin[3], tmax[3];
};

TriAxes triAxes(const Tri2& t) {
  TriAxes a;
  const glm::dvec2 v[3] = {t.a, t.b, t.c};
  for (int e = 0; e < 3; ++e) {
    glm::dvec2 d = v[(e + 1) % 3] - v[e];
    a.axis[e] = glm::dvec2(-d.y, d.x);
    double tmin = INFINITY, tmax = -INFINITY;
    for (int k = 0; k < 3; ++k) {
      double p = glm::dot(a.axis[e], v[k]);
      tmin = std::min(tmin, p), tmax = std::max(tmax, p);
    }
    a.tmin[e] = tmin, a.tmax[e] = tmax;
  }
  return a;
}

// Do the triangle's and the unit square [x,x+1]x[y,y+1]'s interiors intersect? (separating axes)
bool touchesTexel(const TriAxes& a, double x, double y) {
  const glm::dvec2 sq[4] = {{x, y}, {x + 1, y}, {x, y + 1}, {x + 1, y + 1}};
  for (int e = 0; e < 3; ++e) {
    double smin = INFINITY, smax = -INFINITY;
    for (int k = 0; k < 4; ++k) {
      double p = glm::dot(a.axis[e], sq[k]);
      smin = std::min(smin, p), smax = std::max(smax, p);
    }
    if (a.tmax[e] <= smin || a.tmin[e] >= smax) return false;
  }
  return true;  // the box axes were tested by the caller's bounding-box loop
}

// Closest point of segment ab to q, as the parameter along ab.
inline double segmentParam(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& q) {
  glm::dvec2 d = b - a;
  double len2 = glm::dot(d, d);
  return len2 > 0 ? std::clamp(glm::dot(q - a, d) / len2, 0.0, 1.0) : 0.0;
}

// Barycentrics of the point of the triangle nearest to q, and the squared distance; w = barycentric(t, q).
glm::dvec3 nearestOnTriangle(const Tri2& t, const glm::dvec2& q, const glm::dvec3& w, double& dist2) {
  if (w.x >= 0 && w.y >= 0 && w.z >= 0) {
    dist2 = 0;
    return w;
  }
  const glm::dvec2 v[3] = {t.a, t.b, t.c};
  dist2 = INFINITY;
  glm::dvec3 best(1, 0, 0);
  for (int e = 0; e < 3; ++e) {
    int i = e, j = (e + 1) % 3;
    double s = segmentParam(v[i], v[j], q);
    glm::dvec2 p = v[i] + s * (v[j] - v[i]);
    double d2 = glm::dot(p - q, p - q);
    if (d2 < dist2) {
      dist2 = d2;
      best = glm::dvec3(0);
      best[i] = 1 - s;
      best[j] = s;
    }
  }
  return best;
}

struct SubRecord {
  uint32_t tri = kNone;
  bool overlap = false;  // a second triangle that is not the first one's UV neighbour contains the point
  glm::vec3 w{0};
};

struct TexelRecord {
  bool touched = false;
  double dist2 = INFINITY;
  uint32_t tri = kNone;
  glm::vec3 w{0};
};

}  // namespace

size_t texelMapBytesEstimate(const BlockMesh& mesh, const TexelRasterOptions& opt) {
  size_t texels = size_t(opt.width) * size_t(opt.height);
  size_t k2 = size_t(opt.supersample) * size_t(opt.supersample);
  // Per texel: coverage, sample offset, position, normal; samples assume the worst case (all covered).
  return texels * (1 + 4 + 12 + 12) + texels * k2 * sizeof(TexelSample) + mesh.triangles.size() * 64;
}

TexelMap rasterizeTexels(const BlockMesh& mesh, const TexelRasterOptions& opt) {
  TexelMap out;
  const int W = opt.width, H = opt.height, K = std::max(1, opt.supersample);
  out.width = W;
  out.height = H;
  out.supersample = K;
  const size_t N = out.texels();
  const int tilesX = (W + kTile - 1) / kTile, tilesY = (H + kTile - 1) / kTile;

  // Triangles in texel units; bin them into the tiles their bounding boxes overlap.
  std::vector<Tri2> tris(mesh.triangles.size());
  std::vector<std::vector<uint32_t>> bins(size_t(tilesX) * tilesY);
  glm::vec2 uvMin(INFINITY), uvMax(-INFINITY);
  for (uint32_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    glm::vec2 uv[3] = {mesh.uvs[t.x], mesh.uvs[t.y], mesh.uvs[t.z]};
    bool outside = false;
    for (const auto& u : uv) {
      uvMin = glm::min(uvMin, u), uvMax = glm::max(uvMax, u);
      outside |= u.x < 0 || u.x > 1 || u.y < 0 || u.y > 1;
    }
    out.outsideUvTriangles += outside;
    Tri2 tr{{double(uv[0].x) * W, double(uv[0].y) * H},
            {double(uv[1].x) * W, double(uv[1].y) * H},
            {double(uv[2].x) * W, double(uv[2].y) * H}, 0};
    tr.area = edgeFn(tr.a, tr.b, tr.c);
    double scale2 = std::max({glm::dot(tr.b - tr.a, tr.b - tr.a), glm::dot(tr.c - tr.a, tr.c - tr.a),
                              glm::dot(tr.c - tr.b, tr.c - tr.b)});
    tris[i] = tr;
    if (!(std::fabs(tr.area) > 1e-12 * scale2) || !std::isfinite(tr.area)) {
      ++out.zeroAreaUvTriangles;
      continue;
    }
    double x0 = std::min({tr.a.x, tr.b.x, tr.c.x}), x1 = std::max({tr.a.x, tr.b.x, tr.c.x});
    double y0 = std::min({tr.a.y, tr.b.y, tr.c.y}), y1 = std::max({tr.a.y, tr.b.y, tr.c.y});
    if (x1 <= 0 || y1 <= 0 || x0 >= W || y0 >= H) continue;
    int tx0 = std::clamp(int(std::floor(x0)), 0, W - 1) / kTile, tx1 = std::clamp(int(std::ceil(x1)) - 1, 0, W - 1) / kTile;
    int ty0 = std::clamp(int(std::floor(y0)), 0, H - 1) / kTile, ty1 = std::clamp(int(std::ceil(y1)) - 1, 0, H - 1) / kTile;
    for (int ty = ty0; ty <= ty1; ++ty)
      for (int tx = tx0; tx <= tx1; ++tx) bins[size_t(ty) * tilesX + tx].push_back(i);
  }
  if (!mesh.triangles.empty()) out.uvMin = uvMin, out.uvMax = uvMax;

  out.covered.assign(N, 0);
  out.position.assign(N, glm::vec3(0));
  out.normal.assign(N, glm::vec3(0));
  std::vector<uint32_t> counts(N, 0);
  std::vector<std::vector<TexelSample>> tileSamples(bins.size());
  std::vector<size_t> tileOverlap(bins.size(), 0);

  auto sampleAt = [&](uint32_t ti, glm::vec3 w) {
    // Keep sample points a hair (1e-5 of the triangle) inside their triangle: a point exactly on an edge
    // where a wall meets a floor would start its rays on the wall's plane, and those could slip past it.
    w = glm::max(w, glm::vec3(1e-5f));
    w /= w.x + w.y + w.z;
    const auto& t = mesh.triangles[ti];
    glm::vec3 A = mesh.positions[t.x], B = mesh.positions[t.y], C = mesh.positions[t.z];
    TexelSample s;
    s.p = glm::vec3(glm::dvec3(A) * double(w.x) + glm::dvec3(B) * double(w.y) + glm::dvec3(C) * double(w.z));
    s.ng = glm::normalize(glm::cross(B - A, C - A));
    glm::vec3 n = mesh.normals[t.x] * w.x + mesh.normals[t.y] * w.y + mesh.normals[t.z] * w.z;
    float len = glm::length(n);
    s.n = len > 1e-12f && std::isfinite(len) ? n / len : s.ng;
    if (glm::dot(s.ng, s.n) < 0) s.ng = -s.ng;
    s.tri = ti;
    return s;
  };

  // Triangles of one chart meet at shared UV vertices; a point on their common edge is not an overlap.
  auto shareUvVertex = [&](uint32_t a, uint32_t b) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (mesh.uvs[mesh.triangles[a][i]] == mesh.uvs[mesh.triangles[b][j]]) return true;
    return false;
  };

  tbb::parallel_for(size_t(0), bins.size(), [&](size_t tile) {
    const int tx = int(tile % tilesX), ty = int(tile / tilesX);
    const int X0 = tx * kTile, Y0 = ty * kTile, X1 = std::min(W, X0 + kTile), Y1 = std::min(H, Y0 + kTile);
    const int tw = X1 - X0, th = Y1 - Y0;
    std::vector<TexelRecord> texel(size_t(tw) * th);
    std::vector<SubRecord> sub(size_t(tw) * th * K * K);
    for (uint32_t ti : bins[tile]) {
      const Tri2& tr = tris[ti];
      const TriAxes axes = triAxes(tr);
      double x0 = std::min({tr.a.x, tr.b.x, tr.c.x}), x1 = std::max({tr.a.x, tr.b.x, tr.c.x});
      double y0 = std::min({tr.a.y, tr.b.y, tr.c.y}), y1 = std::max({tr.a.y, tr.b.y, tr.c.y});
      int xa = std::max(X0, int(std::floor(x0))), xb = std::min(X1 - 1, int(std::ceil(x1)) - 1);
      int ya = std::max(Y0, int(std::floor(y0))), yb = std::min(Y1 - 1, int(std::ceil(y1)) - 1);
      for (int y = ya; y <= yb; ++y)
        for (int x = xa; x <= xb; ++x) {
          if (!touchesTexel(axes, x, y)) continue;
          size_t li = size_t(y - Y0) * tw + (x - X0);
          TexelRecord& rec = texel[li];
          rec.touched = true;
          const glm::dvec2 centre(x + 0.5, y + 0.5);
          const glm::dvec3 wc = barycentric(tr, centre);
          if (rec.dist2 > 0) {  // once a triangle holds the centre (distance 0), no later one replaces it
            double d2;
            glm::dvec3 wn = nearestOnTriangle(tr, centre, wc, d2);
            if (d2 < rec.dist2) rec.dist2 = d2, rec.tri = ti, rec.w = glm::vec3(wn);
          }
          for (int sy = 0; sy < K; ++sy)
            for (int sx = 0; sx < K; ++sx) {
              glm::dvec2 q(x + (sx + 0.5) / K, y + (sy + 0.5) / K);
              glm::dvec3 w = K == 1 ? wc : barycentric(tr, q);  // K = 1: q is the centre
              if (!(w.x >= 0 && w.y >= 0 && w.z >= 0)) continue;
              SubRecord& sr = sub[li * K * K + size_t(sy) * K + sx];
              if (sr.tri == kNone) sr.tri = ti, sr.w = glm::vec3(w);
              else if (!sr.overlap && !shareUvVertex(sr.tri, ti)) sr.overlap = true;
            }
        }
    }
    auto& samples = tileSamples[tile];
    samples.reserve(size_t(tw) * th);  // at least one per touched texel
    for (int y = Y0; y < Y1; ++y)
      for (int x = X0; x < X1; ++x) {
        size_t li = size_t(y - Y0) * tw + (x - X0);
        if (!texel[li].touched) continue;
        size_t gi = size_t(y) * W + x;
        out.covered[gi] = 1;
        size_t before = samples.size();
        bool overlap = false;
        for (int s = 0; s < K * K; ++s) {
          const SubRecord& sr = sub[li * K * K + s];
          overlap |= sr.overlap;
          if (sr.tri != kNone) samples.push_back(sampleAt(sr.tri, sr.w));
        }
        if (samples.size() == before) samples.push_back(sampleAt(texel[li].tri, texel[li].w));
        tileOverlap[tile] += overlap;
        counts[gi] = uint32_t(samples.size() - before);
        glm::dvec3 p(0), n(0);
        for (size_t k = before; k < samples.size(); ++k) p += glm::dvec3(samples[k].p), n += glm::dvec3(samples[k].n);
        double m = double(samples.size() - before);
        out.position[gi] = glm::vec3(p / m);
        double nl = glm::length(n);
        out.normal[gi] = nl > 0 ? glm::vec3(n / nl) : samples[before].ng;
      }
  });

  // Gather the tiles' samples in row-major texel order.
  out.sampleBegin.assign(N + 1, 0);
  for (size_t i = 0; i < N; ++i) out.sampleBegin[i + 1] = out.sampleBegin[i] + counts[i];
  out.samples.resize(out.sampleBegin[N]);
  tbb::parallel_for(size_t(0), bins.size(), [&](size_t tile) {
    const int tx = int(tile % tilesX), ty = int(tile / tilesX);
    const int X0 = tx * kTile, Y0 = ty * kTile, X1 = std::min(W, X0 + kTile), Y1 = std::min(H, Y0 + kTile);
    size_t k = 0;
    const auto& samples = tileSamples[tile];
    for (int y = Y0; y < Y1; ++y)
      for (int x = X0; x < X1; ++x) {
        size_t gi = size_t(y) * W + x;
        for (uint32_t c = 0; c < counts[gi]; ++c) out.samples[out.sampleBegin[gi] + c] = samples[k++];
      }
  });
  for (size_t i = 0; i < N; ++i) out.coveredTexels += out.covered[i];
  for (size_t o : tileOverlap) out.overlapTexels += o;
  return out;
}

}  // namespace aobake
