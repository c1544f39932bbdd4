// Lightmap UVs: see uv_unwrap.h. Geometry in double precision; no threads here (the rasterization that
// measures the result uses TBB but is deterministic), no iteration over hash containers.
#include "bake/uv/uv_unwrap.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "bake/runtime/errors.h"
#include "bake/trace/gutter.h"
#include "bake/trace/texel_raster.h"
#include "bake/uv/uv_lscm.h"
#include "formats/file_util.h"
#include "formats/gltf_reader.h"
#include "formats/gltf_uv_writer.h"

namespace fs = std::filesystem;

namespace aobake {
namespace {

using glm::dvec2;
using glm::dvec3;

inline double cross2(const dvec2& a, const dvec2& b) { return a.x * b.y - a.y * b.x; }
inline double orient(const dvec2& a, const dvec2& b, const dvec2& c) { return cross2(b - a, c - a); }

// ---------------------------------------------------------------------------------------------------
// Faces: the unwrapped triangles with welded vertices and edge adjacency.

struct Faces {
  std::vector<uint32_t> meshTri;              // per face: the BlockMesh triangle
  std::vector<dvec3> P;                       // welded vertex positions
  std::vector<std::array<uint32_t, 3>> F;     // per face: welded vertex ids
  std::vector<dvec3> N;                       // unit normals
  std::vector<double> A;                      // 3D areas
  std::vector<std::array<int32_t, 3>> adj;    // neighbour across edge k (corners k, k+1); -1 none
  std::vector<std::array<int8_t, 3>> adjEdge; // the neighbour's edge index
  size_t size() const { return meshTri.size(); }
};

struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    uint64_t h = uint64_t(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= uint64_t(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return size_t(h);
  }
};

Faces buildFaces(const BlockMesh& m, const std::vector<uint8_t>& include, double weldTolerance) {
  Faces fs;
  Box3 box;
  for (size_t t = 0; t < m.triangles.size(); ++t)
    if (include.empty() || include[t])
      for (int k = 0; k < 3; ++k) box.extend(m.positions[m.triangles[t][k]]);
  const double extent = box.empty() ? 1.0 : std::max(double(box.maxExtent()), 1e-30);
  const double eps = weldTolerance * extent;
  std::vector<int64_t> weldId(m.positions.size(), -1);
  std::unordered_map<CellKey, std::vector<uint32_t>, CellHash> grid;
  auto cellOf = [&](const dvec3& p) {
    return CellKey{int64_t(std::floor(p.x / eps)), int64_t(std::floor(p.y / eps)), int64_t(std::floor(p.z / eps))};
  };
  auto weld = [&](uint32_t v) -> uint32_t {
    if (weldId[v] >= 0) return uint32_t(weldId[v]);
    const dvec3 p(m.positions[v]);
    const CellKey c = cellOf(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = grid.find(CellKey{c.x + dx, c.y + dy, c.z + dz});
          if (it == grid.end()) continue;
          for (uint32_t w : it->second)
            if (glm::length(fs.P[w] - p) <= eps) return uint32_t(weldId[v] = w);
        }
    uint32_t w = uint32_t(fs.P.size());
    fs.P.push_back(p);
    grid[c].push_back(w);
    return uint32_t(weldId[v] = w);
  };
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    if (!include.empty() && !include[t]) continue;
    const auto& tri = m.triangles[t];
    std::array<uint32_t, 3> f{weld(tri.x), weld(tri.y), weld(tri.z)};
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      // Welding collapsed the triangle: it keeps its own vertices (and becomes a chart of its own).
      for (int k = 0; k < 3; ++k) {
        f[k] = uint32_t(fs.P.size());
        fs.P.emplace_back(m.positions[tri[k]]);
      }
    }
    const dvec3 a(m.positions[tri.x]), b(m.positions[tri.y]), c(m.positions[tri.z]);
    dvec3 cr = glm::cross(b - a, c - a);
    double len = glm::length(cr);
    fs.meshTri.push_back(t);
    fs.F.push_back(f);
    fs.N.push_back(len > 0 ? cr / len : dvec3(0, 0, 1));
    fs.A.push_back(0.5 * len);
  }
  // Edges: neighbours across an edge with two faces using it in opposite directions. An edge with more
  // faces (a double-sided shell stored twice, once per winding, gives four; fins on one edge, three)
  // pairs them: faces that traverse it in opposite directions, closest normals first, so each side of a
  // two-sided shell grows charts of its own; pairs folded by more than 120 degrees stay apart.
  struct E {
    uint32_t lo, hi, face;
    int8_t k;
    bool fwd;
  };
  std::vector<E> edges;
  edges.reserve(fs.size() * 3);
  for (uint32_t f = 0; f < fs.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = fs.F[f][k], b = fs.F[f][(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), f, int8_t(k), a < b});
    }
  std::sort(edges.begin(), edges.end(), [](const E& x, const E& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    if (x.face != y.face) return x.face < y.face;
    return x.k < y.k;
  });
  fs.adj.assign(fs.size(), {-1, -1, -1});
  fs.adjEdge.assign(fs.size(), {-1, -1, -1});
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    auto link = [&](const E& x, const E& y) {
      fs.adj[x.face][x.k] = int32_t(y.face), fs.adjEdge[x.face][x.k] = y.k;
      fs.adj[y.face][y.k] = int32_t(x.face), fs.adjEdge[y.face][y.k] = x.k;
    };
    if (j - i == 2 && edges[i].fwd != edges[i + 1].fwd && edges[i].face != edges[i + 1].face) {
      link(edges[i], edges[i + 1]);
    } else if (j - i > 2) {
      struct Pair {
        double dot;
        size_t a, b;
      };
      std::vector<Pair> pairs;
      for (size_t a = i; a < j; ++a)
        for (size_t b = a + 1; b < j; ++b)
          if (edges[a].fwd != edges[b].fwd && edges[a].face != edges[b].face)
            pairs.push_back({glm::dot(fs.N[edges[a].face], fs.N[edges[b].face]), a, b});
      std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
        if (x.dot != y.dot) return x.dot > y.dot;
        return x.a != y.a ? x.a < y.a : x.b < y.b;  // deterministic among equal normals
      });
      std::vector<uint8_t> used(j - i, 0);
      for (const Pair& pr : pairs) {
        if (pr.dot < -0.5 || used[pr.a - i] || used[pr.b - i]) continue;
        used[pr.a - i] = used[pr.b - i] = 1;
        link(edges[pr.a], edges[pr.b]);
      }
    }
    i = j;
  }
  return fs;
}

// ---------------------------------------------------------------------------------------------------
// Charts by region growing.

std::vector<std::vector<uint32_t>> growCharts(const Faces& fs, double angleDeg) {
  const double cosMax = std::cos(angleDeg * M_PI / 180.0);
  std::vector<uint32_t> order(fs.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return fs.A[a] > fs.A[b]; });
  std::vector<int32_t> chartOf(fs.size(), -1);
  std::vector<std::vector<uint32_t>> charts;
  using Item = std::pair<double, uint32_t>;  // (1 - cos to the chart normal, face): smallest first
  for (uint32_t seed : order) {
    if (chartOf[seed] >= 0) continue;
    const int32_t c = int32_t(charts.size());
    charts.emplace_back();
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    dvec3 sum(0);
    auto accept = [&](uint32_t f) {
      chartOf[f] = c;
      charts[c].push_back(f);
      sum += fs.A[f] * fs.N[f];
      const dvec3 n = glm::normalize(sum);
      for (int k = 0; k < 3; ++k) {
        int32_t g = fs.adj[f][k];
        if (g >= 0 && chartOf[g] < 0) pq.emplace(1.0 - glm::dot(fs.N[g], n), uint32_t(g));
      }
    };
    accept(seed);
    while (!pq.empty()) {
      uint32_t g = pq.top().second;
      pq.pop();
      if (chartOf[g] >= 0) continue;
      const double len = glm::length(sum);
      if (!(len > 0) || glm::dot(fs.N[g], sum / len) < cosMax) continue;
      accept(g);
    }
  }
  return charts;
}

// ---------------------------------------------------------------------------------------------------
// Parameterizing one chart.

struct Chart {
  std::vector<uint32_t> faces;
  std::vector<std::array<uint32_t, 3>> corner;  // per face: local vertex ids
  std::vector<dvec2> uv;                         // per local vertex, metres (UV area = 3D area)
  bool planar = false;
  double area = 0;                               // 3D area
  dvec2 size{0};                                 // bounding box after orientation (metres)
};

struct Context {
  const Faces& fs;
  const UnwrapOptions& opt;
  std::vector<uint32_t> stamp;
  std::vector<uint32_t> localOf;
  uint32_t stampValue = 0;
  explicit Context(const Faces& f, const UnwrapOptions& o) : fs(f), opt(o), stamp(f.size(), 0), localOf(f.size(), 0) {}
  void mark(const std::vector<uint32_t>& faces) {
    ++stampValue;
    for (uint32_t i = 0; i < faces.size(); ++i) stamp[faces[i]] = stampValue, localOf[faces[i]] = i;
  }
  bool in(int32_t f) const { return f >= 0 && stamp[size_t(f)] == stampValue; }
};

struct UnionFind {
  std::vector<uint32_t> p;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) p[std::max(a, b)] = std::min(a, b);
  }
};

// Do two chart boundary segments cross (properly)? Segments sharing a vertex never count.
bool boundarySelfIntersects(const std::vector<dvec2>& uv, const std::vector<std::array<uint32_t, 2>>& segs) {
  if (segs.size() < 4) return false;
  dvec2 lo(INFINITY), hi(-INFINITY);
  for (const auto& s : segs)
    for (uint32_t v : s) lo = glm::min(lo, uv[v]), hi = glm::max(hi, uv[v]);
  const dvec2 ext = hi - lo;
  const double cells = std::sqrt(double(segs.size()));
  const double h = std::max({ext.x, ext.y, 1e-300}) / std::max(1.0, cells);
  const int gx = std::clamp(int(ext.x / h) + 1, 1, 2048), gy = std::clamp(int(ext.y / h) + 1, 1, 2048);
  std::vector<std::vector<uint32_t>> grid(size_t(gx) * gy);
  auto cx = [&](double x) { return std::clamp(int((x - lo.x) / ext.x * gx), 0, gx - 1); };
  auto cy = [&](double y) { return std::clamp(int((y - lo.y) / ext.y * gy), 0, gy - 1); };
  for (uint32_t i = 0; i < segs.size(); ++i) {
    dvec2 a = uv[segs[i][0]], b = uv[segs[i][1]];
    int x0 = ext.x > 0 ? cx(std::min(a.x, b.x)) : 0, x1 = ext.x > 0 ? cx(std::max(a.x, b.x)) : 0;
    int y0 = ext.y > 0 ? cy(std::min(a.y, b.y)) : 0, y1 = ext.y > 0 ? cy(std::max(a.y, b.y)) : 0;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) grid[size_t(y) * gx + x].push_back(i);
  }
  for (const auto& cell : grid)
    for (size_t i = 0; i < cell.size(); ++i)
      for (size_t j = i + 1; j < cell.size(); ++j) {
        const auto &s = segs[cell[i]], &t = segs[cell[j]];
        if (s[0] == t[0] || s[0] == t[1] || s[1] == t[0] || s[1] == t[1]) continue;
        const dvec2 a = uv[s[0]], b = uv[s[1]], c = uv[t[0]], d = uv[t[1]];
        double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
        if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return true;
      }
  return false;
}

// Tries to parameterize `faces` as one chart; false when it must be split.
bool buildChart(Context& cx, const std::vector<uint32_t>& faces, Chart& out) {
  const Faces& fs = cx.fs;
  const size_t n = faces.size();
  cx.mark(faces);
  // Local vertices: corners joined across the chart's interior edges (fans; bow-ties stay apart).
  UnionFind uf(3 * n);
  size_t interiorHalf = 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t f = faces[i];
    for (int k = 0; k < 3; ++k) {
      int32_t g = fs.adj[f][k];
      if (!cx.in(g)) continue;
      ++interiorHalf;
      uint32_t j = cx.localOf[size_t(g)];
      int m = fs.adjEdge[f][k];
      uf.unite(3 * i + k, 3 * j + (m + 1) % 3);
      uf.unite(3 * i + (k + 1) % 3, 3 * j + m);
    }
  }
  std::vector<int32_t> idOfRoot(3 * n, -1);
  out.faces = faces;
  out.corner.assign(n, {0, 0, 0});
  std::vector<dvec3> pos;
  for (uint32_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      uint32_t r = uf.find(3 * i + k);
      if (idOfRoot[r] < 0) {
        idOfRoot[r] = int32_t(pos.size());
        pos.push_back(fs.P[fs.F[faces[i]][k]]);
      }
      out.corner[i][k] = uint32_t(idOfRoot[r]);
    }
  const long V = long(pos.size()), Eint = long(interiorHalf / 2);
  const long euler = V + Eint - 2 * long(n);  // V - E + F with E = 3F - Eint

  dvec3 sum(0);
  out.area = 0;
  for (uint32_t f : faces) sum += fs.A[f] * fs.N[f], out.area += fs.A[f];
  const double sl = glm::length(sum);
  if (!(sl > 0)) return false;
  const dvec3 navg = sum / sl;
  const double cosPlanar = std::cos(cx.opt.planarToleranceDegrees * M_PI / 180.0);
  out.planar = true;
  for (uint32_t f : faces) out.planar &= glm::dot(fs.N[f], navg) >= cosPlanar;

  std::vector<dvec2> uv(pos.size());
  if (out.planar) {
    dvec3 helper = std::fabs(navg.x) <= std::fabs(navg.y) && std::fabs(navg.x) <= std::fabs(navg.z) ? dvec3(1, 0, 0)
                   : std::fabs(navg.y) <= std::fabs(navg.z)                                       ? dvec3(0, 1, 0)
                                                                                                   : dvec3(0, 0, 1);
    dvec3 t = glm::normalize(glm::cross(helper, navg)), b = glm::cross(navg, t);
    for (size_t v = 0; v < pos.size(); ++v) uv[v] = dvec2(glm::dot(pos[v], t), glm::dot(pos[v], b));
  } else {
    if (euler != 1) return false;
    std::vector<glm::uvec3> tris(n);
    for (uint32_t i = 0; i < n; ++i) tris[i] = glm::uvec3(out.corner[i][0], out.corner[i][1], out.corner[i][2]);
    if (!lscmParameterize(pos, tris, uv)) return false;
  }
  // Orientation (front = counter-clockwise) and scale (UV area = 3D area).
  double auv = 0;
  for (uint32_t i = 0; i < n; ++i) auv += 0.5 * orient(uv[out.corner[i][0]], uv[out.corner[i][1]], uv[out.corner[i][2]]);
  if (!std::isfinite(auv) || auv == 0) return false;
  if (auv < 0) {
    for (auto& u : uv) u.x = -u.x;
    auv = -auv;
  }
  const double k = std::sqrt(out.area / auv);
  // Centre first (precision), then scale.
  dvec2 lo(INFINITY), hi(-INFINITY);
  for (const auto& u : uv) lo = glm::min(lo, u), hi = glm::max(hi, u);
  const dvec2 mid = 0.5 * (lo + hi);
  for (auto& u : uv) u = (u - mid) * k;
  // Every triangle positive and not (nearly) degenerate; LSCM charts within the stretch limit.
  for (uint32_t i = 0; i < n; ++i) {
    const double a = 0.5 * orient(uv[out.corner[i][0]], uv[out.corner[i][1]], uv[out.corner[i][2]]);
    const double s = a / fs.A[faces[i]];
    if (!(s > 1e-6)) return false;
    if (!out.planar && n > 1 && std::max(s, 1.0 / s) > cx.opt.maxChartStretch) return false;
  }
  // No self-overlap: with every triangle positive, the chart overlaps itself only if its boundary crosses.
  std::vector<std::array<uint32_t, 2>> segs;
  for (uint32_t i = 0; i < n; ++i)
    for (int e = 0; e < 3; ++e)
      if (!cx.in(fs.adj[faces[i]][e])) segs.push_back({out.corner[i][e], out.corner[i][(e + 1) % 3]});
  if (boundarySelfIntersects(uv, segs)) return false;
  out.uv = std::move(uv);
  return true;
}

// Splits at the area median along the principal axis of the face centroids, then into connected pieces.
std::vector<std::vector<uint32_t>> splitChart(Context& cx, const std::vector<uint32_t>& faces) {
  const Faces& fs = cx.fs;
  const size_t n = faces.size();
  std::vector<dvec3> cen(n);
  dvec3 mean(0);
  double total = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto& f = fs.F[faces[i]];
    cen[i] = (fs.P[f[0]] + fs.P[f[1]] + fs.P[f[2]]) / 3.0;
    mean += fs.A[faces[i]] * cen[i];
    total += fs.A[faces[i]];
  }
  mean /= total;
  glm::dmat3 cov(0.0);
  for (size_t i = 0; i < n; ++i) {
    dvec3 d = cen[i] - mean;
    cov += fs.A[faces[i]] * glm::outerProduct(d, d);
  }
  dvec3 axis = glm::normalize(dvec3(1.0, 0.7071, 0.3183));
  for (int it = 0; it < 64; ++it) {
    dvec3 next = cov * axis;
    double l = glm::length(next);
    if (!(l > 0)) break;
    axis = next / l;
  }
  std::vector<std::pair<double, uint32_t>> proj(n);
  for (size_t i = 0; i < n; ++i) proj[i] = {glm::dot(cen[i] - mean, axis), uint32_t(i)};
  std::sort(proj.begin(), proj.end());
  size_t cut = 1;
  double acc = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    acc += fs.A[faces[proj[i].second]];
    cut = i + 1;
    if (acc >= 0.5 * total) break;
  }
  std::vector<std::vector<uint32_t>> halves(2);
  for (size_t i = 0; i < n; ++i) halves[i < cut ? 0 : 1].push_back(faces[proj[i].second]);
  std::vector<std::vector<uint32_t>> pieces;
  for (auto& h : halves) {
    std::sort(h.begin(), h.end());
    cx.mark(h);
    std::vector<uint8_t> done(h.size(), 0);
    for (size_t s = 0; s < h.size(); ++s) {
      if (done[s]) continue;
      std::vector<uint32_t> piece;
      std::deque<uint32_t> q{uint32_t(s)};
      done[s] = 1;
      while (!q.empty()) {
        uint32_t i = q.front();
        q.pop_front();
        piece.push_back(h[i]);
        for (int k = 0; k < 3; ++k) {
          int32_t g = fs.adj[h[i]][k];
          if (!cx.in(g)) continue;
          uint32_t j = cx.localOf[size_t(g)];
          if (!done[j]) done[j] = 1, q.push_back(j);
        }
      }
      std::sort(piece.begin(), piece.end());
      pieces.push_back(std::move(piece));
    }
  }
  return pieces;
}

// Rotates the chart to its minimum-area bounding rectangle (wider than high) and moves it to the origin.
void orientChart(Chart& c) {
  std::vector<dvec2> pts = c.uv;
  std::sort(pts.begin(), pts.end(), [](const dvec2& a, const dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  std::vector<dvec2> hull;
  if (pts.size() >= 3) {
    std::vector<dvec2> h(2 * pts.size());
    size_t k = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && orient(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
      h[k++] = pts[i];
    }
    for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && orient(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
      h[k++] = pts[i - 1];
    }
    h.resize(k - 1);
    hull = h;
  } else {
    hull = pts;
  }
  double bestArea = INFINITY;
  dvec2 bestDir(1, 0);
  for (size_t i = 0; i < hull.size(); ++i) {
    dvec2 d = hull[(i + 1) % hull.size()] - hull[i];
    double l = glm::length(d);
    if (!(l > 0)) continue;
    d /= l;
    dvec2 lo(INFINITY), hi(-INFINITY);
    for (const auto& p : hull) {
      dvec2 q(glm::dot(p, d), cross2(d, p));
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
    double area = (hi.x - lo.x) * (hi.y - lo.y);
    if (area < bestArea * (1 - 1e-9)) bestArea = area, bestDir = d;
  }
  // Rotation by -angle(bestDir): (x, y) -> (x.d, d x p). Keeps orientation (a rotation).
  for (auto& p : c.uv) p = dvec2(glm::dot(p, bestDir), cross2(bestDir, p));
  dvec2 lo(INFINITY), hi(-INFINITY);
  for (const auto& p : c.uv) lo = glm::min(lo, p), hi = glm::max(hi, p);
  if (hi.y - lo.y > hi.x - lo.x) {
    for (auto& p : c.uv) p = dvec2(-p.y, p.x);
    lo = dvec2(INFINITY), hi = dvec2(-INFINITY);
    for (const auto& p : c.uv) lo = glm::min(lo, p), hi = glm::max(hi, p);
  }
  for (auto& p : c.uv) p -= lo;
  c.size = hi - lo;
}

// ---------------------------------------------------------------------------------------------------
// Packing.

struct Footprint {
  int w = 0, h = 0;           // columns and rows of the dilated footprint
  int shiftX = 0, shiftY = 0; // local texel of the footprint's first column / row
  std::vector<int> top, bot;  // per column, rows relative to shiftY; top = INT_MAX where empty
};

constexpr double kSlack = 0.01;  // texels: conservative margin (float rounding of the final UVs)

// A chart at scale s (texels per metre) in its local texel grid of gw x gh texels: q = uv * s + o. Per
// column the first and last texel its triangles touch, and per row the first and last column: enough to
// derive the column profiles of all four quarter turns exactly, since a quarter turn about the grid maps
// texels onto texels.
struct ChartRaster {
  int gw = 0, gh = 0;
  double o = 0, s = 0;
  std::vector<int> colTop, colBot, rowLeft, rowRight;  // INT_MAX / INT_MIN where empty
};

// The touched range along axis b of the strip [k - slack, k + 1 + slack] along axis a, per strip k.
void stripRanges(const Chart& c, const std::vector<dvec2>& q, int a, int n, std::vector<int>& lo, std::vector<int>& hi) {
  const int b = 1 - a;
  lo.assign(size_t(n), INT_MAX);
  hi.assign(size_t(n), INT_MIN);
  for (const auto& cor : c.corner) {
    const dvec2 p[3] = {q[cor[0]], q[cor[1]], q[cor[2]]};
    const double x0 = std::min({p[0][a], p[1][a], p[2][a]}), x1 = std::max({p[0][a], p[1][a], p[2][a]});
    const int ka = std::max(0, int(std::floor(x0 - kSlack))), kb = std::min(n - 1, int(std::floor(x1 + kSlack)));
    for (int k = ka; k <= kb; ++k) {
      const double xa = k - kSlack, xb = k + 1 + kSlack;
      double ylo = INFINITY, yhi = -INFINITY;
      for (int e = 0; e < 3; ++e) {
        const dvec2 &u = p[e], &v = p[(e + 1) % 3];
        if (u[a] >= xa && u[a] <= xb) ylo = std::min(ylo, u[b]), yhi = std::max(yhi, u[b]);
        for (double X : {xa, xb})
          if ((u[a] < X && v[a] > X) || (u[a] > X && v[a] < X)) {
            const double y = u[b] + (v[b] - u[b]) * (X - u[a]) / (v[a] - u[a]);
            ylo = std::min(ylo, y), yhi = std::max(yhi, y);
          }
      }
      if (ylo > yhi) continue;
      lo[size_t(k)] = std::min(lo[size_t(k)], int(std::floor(ylo - kSlack)));
      hi[size_t(k)] = std::max(hi[size_t(k)], int(std::floor(yhi + kSlack)));
    }
  }
}

ChartRaster rasterChart(const Chart& c, double s, double o) {
  ChartRaster r;
  r.s = s, r.o = o;
  r.gw = int(std::ceil(c.size.x * s + 2 * o)) + 2;
  r.gh = int(std::ceil(c.size.y * s + 2 * o)) + 2;
  std::vector<dvec2> q(c.uv.size());
  for (size_t v = 0; v < q.size(); ++v) q[v] = c.uv[v] * s + dvec2(o);
  stripRanges(c, q, 0, r.gw, r.colTop, r.colBot);
  stripRanges(c, q, 1, r.gh, r.rowLeft, r.rowRight);
  return r;
}

// Local texel coordinates of a chart point after r quarter turns (counter-clockwise in UV) in the grid.
inline dvec2 turned(const ChartRaster& cr, const dvec2& uv, int r) {
  const dvec2 q = uv * cr.s + dvec2(cr.o);
  switch (r) {
    case 1: return dvec2(cr.gh - q.y, q.x);
    case 2: return dvec2(cr.gw - q.x, cr.gh - q.y);
    case 3: return dvec2(q.y, cr.gw - q.x);
    default: return q;
  }
}

// The footprint after r quarter turns, dilated by G texels (Chebyshev) and trimmed to its extent.
Footprint footprint(const ChartRaster& cr, int r, int G) {
  const int gw = (r % 2) ? cr.gh : cr.gw;
  std::vector<int> top0(size_t(gw), INT_MAX), bot0(size_t(gw), INT_MIN);
  for (int c = 0; c < gw; ++c) {
    int t = INT_MAX, b = INT_MIN;
    switch (r) {
      case 0: t = cr.colTop[c], b = cr.colBot[c]; break;
      case 1: {  // (i, j) -> (gh0 - 1 - j, i)
        int j = cr.gh - 1 - c;
        t = cr.rowLeft[j], b = cr.rowRight[j];
        break;
      }
      case 2: {  // (i, j) -> (gw0 - 1 - i, gh0 - 1 - j)
        int i = cr.gw - 1 - c;
        if (cr.colTop[i] != INT_MAX) t = cr.gh - 1 - cr.colBot[i], b = cr.gh - 1 - cr.colTop[i];
        break;
      }
      default: {  // (i, j) -> (j, gw0 - 1 - i)
        int j = c;
        if (cr.rowLeft[j] != INT_MAX) t = cr.gw - 1 - cr.rowRight[j], b = cr.gw - 1 - cr.rowLeft[j];
        break;
      }
    }
    if (t == INT_MAX) continue;
    top0[c] = t, bot0[c] = b;
  }
  Footprint f;
  std::vector<int> top(size_t(gw), INT_MAX), bot(size_t(gw), INT_MIN);
  for (int col = 0; col < gw; ++col) {
    if (top0[col] == INT_MAX) continue;
    for (int d = std::max(0, col - G); d <= std::min(gw - 1, col + G); ++d) {
      top[d] = std::min(top[d], top0[col] - G);
      bot[d] = std::max(bot[d], bot0[col] + G);
    }
  }
  int c0 = 0, c1 = gw - 1;
  while (c0 < gw && top[c0] == INT_MAX) ++c0;
  while (c1 >= 0 && top[c1] == INT_MAX) --c1;
  if (c0 > c1) return f;
  int r0 = INT_MAX, r1 = INT_MIN;
  for (int col = c0; col <= c1; ++col)
    if (top[col] != INT_MAX) r0 = std::min(r0, top[col]), r1 = std::max(r1, bot[col]);
  f.w = c1 - c0 + 1;
  f.h = r1 - r0 + 1;
  f.shiftX = c0;
  f.shiftY = r0;
  f.top.resize(f.w), f.bot.resize(f.w);
  for (int col = c0; col <= c1; ++col) {
    f.top[col - c0] = top[col] == INT_MAX ? INT_MAX : top[col] - r0;
    f.bot[col - c0] = top[col] == INT_MAX ? INT_MIN : bot[col] - r0;
  }
  return f;
}

struct Placement {
  int x = 0, y = 0, r = 0;
  Footprint fp;
  ChartRaster raster;  // only its grid size, scale and offset are used after packing
};

// Skyline packing at scale s; false when a chart does not fit. lowestTop: a chart goes where its top
// edge is lowest (then its bottom), else where its bottom edge is lowest (then its top).
bool pack(const std::vector<Chart>& charts, const std::vector<uint32_t>& order, bool lowestTop,
          double s, int R, int G, double o, std::vector<Placement>& out) {
  out.assign(charts.size(), Placement{});
  std::vector<int> sky(size_t(R), 0);
  for (uint32_t ci : order) {
    const Chart& c = charts[ci];
    bool found = false;
    long bestBottom = LONG_MAX, bestY = LONG_MAX;
    Placement best;
    const ChartRaster cr = rasterChart(c, s, o);
    for (int r = 0; r < 4; ++r) {
      Footprint fp = footprint(cr, r, G);
      if (fp.w == 0 || fp.w > R || fp.h > R) continue;
      int bx = -1;
      long by = 0, bb = LONG_MAX;
      // Candidates whose top is above yMax cannot win (nor tie): the column scan stops there.
      long limit = long(R) - fp.h;
      if (found) limit = std::min(limit, lowestTop ? bestY : bestBottom - fp.h);
      for (int x = 0; x + fp.w <= R; ++x) {
        const long yMax = bx < 0 ? limit : std::min(limit, lowestTop ? by : bb - fp.h);
        long y = 0;
        bool over = false;
        for (int col = 0; col < fp.w && !over; ++col)
          if (fp.top[col] != INT_MAX) {
            y = std::max(y, long(sky[size_t(x + col)]) - fp.top[col]);
            over = y > yMax;
          }
        if (over) continue;
        long bottom = y + fp.h;
        bool better = lowestTop ? (y < by || (y == by && bottom < bb)) : (bottom < bb || (bottom == bb && y < by));
        if (bx < 0 || better) bb = bottom, by = y, bx = x;
      }
      if (bx < 0) continue;
      bool better = lowestTop ? (by < bestY || (by == bestY && bb < bestBottom))
                              : (bb < bestBottom || (bb == bestBottom && by < bestY));
      if (!found || better) {
        bestBottom = bb, bestY = by;
        best.x = bx, best.y = int(by), best.r = r, best.fp = std::move(fp);
        best.raster.gw = cr.gw, best.raster.gh = cr.gh, best.raster.s = cr.s, best.raster.o = cr.o;
        found = true;
      }
    }
    if (!found) return false;
    for (int col = 0; col < best.fp.w; ++col)
      if (best.fp.top[col] != INT_MAX) sky[size_t(best.x + col)] = best.y + best.fp.bot[col] + 1;
    out[ci] = std::move(best);
  }
  return true;
}

double triArea2(const glm::vec2& a, const glm::vec2& b, const glm::vec2& c) {
  return std::fabs(double(b.x - a.x) * double(c.y - a.y) - double(b.y - a.y) * double(c.x - a.x));
}

}  // namespace

// ---------------------------------------------------------------------------------------------------

MeshUnwrap unwrapMesh(const BlockMesh& mesh, const UnwrapOptions& opt, const std::vector<uint8_t>& include) {
  if (opt.resolution < 8 || opt.resolution > 16384) throw InputError("unwrap: resolution must be in 8..16384");
  const int R = opt.resolution;
  const int G = opt.gutter < 0 ? defaultGutter(R) : opt.gutter;
  if (G < 0 || 4 * G >= R) throw InputError("unwrap: gutter " + std::to_string(G) + " is too wide for " + std::to_string(R) + " texels");
  if (!(opt.chartAngleDegrees > 0 && opt.chartAngleDegrees < 90))
    throw InputError("unwrap: the chart angle must be in (0, 90) degrees");

  const auto t0 = std::chrono::steady_clock::now();
  MeshUnwrap out;
  out.report.resolution = R;
  out.report.gutter = G;
  Faces fs = buildFaces(mesh, include, opt.weldTolerance);
  if (fs.size() == 0) throw InputError("unwrap: the block has no triangles to unwrap");
  out.report.triangles = fs.size();

  // Charts, parameterized; failures are split until they succeed (a single triangle always does).
  Context cx(fs, opt);
  std::deque<std::vector<uint32_t>> work;
  for (auto& c : growCharts(fs, opt.chartAngleDegrees)) {
    std::sort(c.begin(), c.end());
    work.push_back(std::move(c));
  }
  std::vector<Chart> charts;
  while (!work.empty()) {
    std::vector<uint32_t> faces = std::move(work.front());
    work.pop_front();
    Chart c;
    if (buildChart(cx, faces, c)) {
      orientChart(c);
      charts.push_back(std::move(c));
      continue;
    }
    if (faces.size() == 1) throw Error(ExitCode::Failure, "unwrap: a single triangle could not be parameterized");
    ++out.report.splits;
    for (auto& p : splitChart(cx, faces)) work.push_back(std::move(p));
  }
  out.report.charts = charts.size();
  for (const auto& c : charts) (c.planar ? out.report.planarCharts : out.report.lscmCharts)++;

  // Packing: the largest global scale at which the charts fit. Four deterministic heuristics (order by
  // area or by the shorter side; lowest top or lowest bottom first) are tried; the largest scale wins
  // (ties: the first). The first heuristic searches from the area bound down in 10 % steps, then bisects;
  // each other one only bisects above the best scale so far (when it fits there at all).
  std::vector<uint32_t> byArea(charts.size()), byHeight(charts.size());
  std::iota(byArea.begin(), byArea.end(), 0u);
  std::iota(byHeight.begin(), byHeight.end(), 0u);
  std::stable_sort(byArea.begin(), byArea.end(), [&](uint32_t a, uint32_t b) { return charts[a].area > charts[b].area; });
  std::stable_sort(byHeight.begin(), byHeight.end(), [&](uint32_t a, uint32_t b) {
    if (charts[a].size.y != charts[b].size.y) return charts[a].size.y > charts[b].size.y;
    return charts[a].area > charts[b].area;
  });
  struct Heuristic {
    const std::vector<uint32_t>* order;
    bool lowestTop;
  };
  const Heuristic heuristics[4] = {{&byArea, true}, {&byHeight, true}, {&byArea, false}, {&byHeight, false}};
  double totalArea = 0, maxSide = 0;
  for (const auto& c : charts) totalArea += c.area, maxSide = std::max({maxSide, c.size.x, c.size.y});
  const double o = G + 1.0;
  const double sHi = std::min(double(R) / std::sqrt(totalArea), std::max(1e-30, (R - 2.0 * G - 4.0) / std::max(maxSide, 1e-300)));
  std::vector<Placement> place, trial;
  auto tryPack = [&](const Heuristic& h, double scale, std::vector<Placement>& p) {
    return pack(charts, *h.order, h.lowestTop, scale, R, G, o, p);
  };
  double s = sHi, sFail = 0;
  bool fits = tryPack(heuristics[0], s, place);
  for (int k = 0; !fits && k < 80; ++k) {
    sFail = s;
    s *= 0.9;
    fits = tryPack(heuristics[0], s, place);
  }
  if (!fits)
    throw InputError("unwrap: " + std::to_string(charts.size()) + " charts do not fit into " + std::to_string(R) + " x " +
                     std::to_string(R) + " texels with a gutter of " + std::to_string(G) +
                     " (each chart needs at least " + std::to_string(2 * G + 1) + " x " + std::to_string(2 * G + 1) +
                     " texels); raise --resolution or lower --gutter");
  // Bisection to 0.05 % of the scale (the texel grid makes finer steps pointless).
  if (sFail > 0)
    while (sFail - s > 5e-4 * s) {
      double mid = 0.5 * (s + sFail);
      if (tryPack(heuristics[0], mid, trial)) s = mid, place.swap(trial);
      else sFail = mid;
    }
  for (int h = 1; h < 4; ++h) {
    double lo = s * 1.001, hi = sHi;
    if (!(lo < hi) || !tryPack(heuristics[h], lo, trial)) continue;
    std::vector<Placement> best;
    best.swap(trial);
    if (tryPack(heuristics[h], hi, trial)) lo = hi, best.swap(trial);
    else
      while (hi - lo > 5e-4 * lo) {
        double mid = 0.5 * (lo + hi);
        if (tryPack(heuristics[h], mid, trial)) lo = mid, best.swap(trial);
        else hi = mid;
      }
    s = lo;
    place.swap(best);
  }
  out.report.texelsPerMetre = s;

  // Final UVs per corner.
  out.cornerUv.assign(mesh.triangles.size() * 3, glm::vec2(0));
  out.chartOf.assign(mesh.triangles.size(), -1);
  for (uint32_t ci = 0; ci < charts.size(); ++ci) {
    const Chart& c = charts[ci];
    const Placement& pl = place[ci];
    const dvec2 shift(double(pl.x - pl.fp.shiftX), double(pl.y - pl.fp.shiftY));
    std::vector<glm::vec2> uv(c.uv.size());
    for (size_t v = 0; v < c.uv.size(); ++v) {
      dvec2 q = turned(pl.raster, c.uv[v], pl.r) + shift;
      uv[v] = glm::vec2(float(q.x / R), float(q.y / R));
    }
    for (size_t i = 0; i < c.faces.size(); ++i) {
      uint32_t t = fs.meshTri[c.faces[i]];
      out.chartOf[t] = int32_t(ci);
      for (int k = 0; k < 3; ++k) out.cornerUv[3 * size_t(t) + k] = uv[c.corner[i][k]];
    }
  }

  // Quality: stretch and a rasterization of the new layout.
  double sumUv = 0, sum3d = 0;
  std::vector<double> uvArea(fs.size());
  for (uint32_t f = 0; f < fs.size(); ++f) {
    uint32_t t = fs.meshTri[f];
    uvArea[f] = 0.5 * triArea2(out.cornerUv[3 * t], out.cornerUv[3 * t + 1], out.cornerUv[3 * t + 2]);
    sumUv += uvArea[f];
    sum3d += fs.A[f];
  }
  const double ratio = sumUv / sum3d;
  double wsum = 0, maxS = 0;
  for (uint32_t f = 0; f < fs.size(); ++f) {
    double st = uvArea[f] / (fs.A[f] * ratio);
    double m = st > 0 ? std::max(st, 1.0 / st) : INFINITY;
    wsum += fs.A[f] * m;
    maxS = std::max(maxS, m);
  }
  out.report.meanStretch = wsum / sum3d;
  out.report.maxStretch = maxS;
  BlockMesh laid = meshWithUnwrap(mesh, out);
  TexelRasterOptions ro;
  ro.width = ro.height = R;
  TexelMap tm = rasterizeTexels(laid, ro);
  out.report.coveredTexels = tm.coveredTexels;
  out.report.utilization = double(tm.coveredTexels) / double(tm.texels());
  out.report.overlapTexels = tm.overlapTexels;
  out.report.zeroAreaUvTriangles = tm.zeroAreaUvTriangles;
  out.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

BlockMesh meshWithUnwrap(const BlockMesh& mesh, const MeshUnwrap& u) {
  BlockMesh m;
  m.sources = mesh.sources;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (u.chartOf[t] < 0) continue;
    uint32_t base = uint32_t(m.positions.size());
    for (int k = 0; k < 3; ++k) {
      uint32_t v = mesh.triangles[t][k];
      m.positions.push_back(mesh.positions[v]);
      m.normals.push_back(mesh.normals.empty() ? glm::vec3(0, 1, 0) : mesh.normals[v]);
      m.uvs.push_back(u.cornerUv[3 * t + k]);
    }
    m.triangles.emplace_back(base, base + 1, base + 2);
    m.triSource.push_back(mesh.triSource.empty() ? 0 : mesh.triSource[t]);
    if (t < mesh.triInPrimitive.size()) m.triInPrimitive.push_back(mesh.triInPrimitive[t]);
  }
  return m;
}

GltfLoadOptions unwrapLoadOptions(const UnwrapOptions& opt) {
  GltfLoadOptions lo;
  lo.uvSet = -1;
  lo.requireUv = false;
  lo.allowExternal = opt.allowExternal;
  lo.ignoreExtensions = opt.ignoreExtensions;
  return lo;
}

UnwrapResult unwrapGltf(const fs::path& in, const fs::path& outGlb, const UnwrapOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const GltfLoadResult loaded = loadGltf(in, unwrapLoadOptions(opt));
  UnwrapResult r = unwrapGltf(in, loaded, outGlb, opt);
  r.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();  // the load included
  return r;
}

UnwrapResult unwrapGltf(const fs::path& in, const GltfLoadResult& loaded, const fs::path& outGlb, const UnwrapOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const BlockMesh& mesh = loaded.mesh;
  GltfUvWriter writer(in, opt.allowExternal);
  const std::string name = pathString(in);

  // Vertex ranges of the primitive instances (appended contiguously, in source order) and the first
  // occurrence of each primitive.
  std::vector<uint32_t> base(mesh.sources.size());
  std::vector<uint8_t> first(mesh.sources.size(), 0);
  std::set<std::pair<int, int>> seen;
  size_t at = 0, repeated = 0;
  std::map<int, std::set<int>> repeatedNodes;
  for (size_t s = 0; s < mesh.sources.size(); ++s) {
    const auto& src = mesh.sources[s];
    long nv = writer.vertexCount(src.mesh, src.primitive);
    if (nv < 0) throw Error(ExitCode::Failure, name + ": mesh " + std::to_string(src.mesh) + " primitive " +
                                                   std::to_string(src.primitive) + " has no POSITION in the writer");
    base[s] = uint32_t(at);
    at += size_t(nv);
    if (seen.insert({src.mesh, src.primitive}).second) first[s] = 1;
    else ++repeated, repeatedNodes[src.mesh].insert(src.node);
  }
  if (at != mesh.positions.size())
    throw Error(ExitCode::Failure, name + ": the block's vertices (" + std::to_string(mesh.positions.size()) +
                                       ") do not match its primitives' (" + std::to_string(at) + ")");
  std::vector<uint8_t> include(mesh.triangles.size(), 0);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) include[t] = first[mesh.triSource[t]];

  MeshUnwrap mu;
  try {
    mu = unwrapMesh(mesh, opt, include);
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }

  // Per primitive: the reader's triangles with their new corner UVs and their place in the file.
  if (mesh.triInPrimitive.size() != mesh.triangles.size())
    throw Error(ExitCode::Failure, name + ": the block's triangles carry no record of their place in the file");
  std::vector<PrimitiveUvs> prims;
  std::vector<int> primOf(mesh.sources.size(), -1);
  for (size_t s = 0; s < mesh.sources.size(); ++s)
    if (first[s]) {
      primOf[s] = int(prims.size());
      prims.push_back({mesh.sources[s].mesh, mesh.sources[s].primitive, {}});
    }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!include[t]) continue;
    const uint32_t s = mesh.triSource[t];
    PrimitiveUvTriangle pt;
    pt.index = mesh.triInPrimitive[t];
    for (int k = 0; k < 3; ++k) {
      pt.v[k] = mesh.triangles[t][k] - base[s];
      pt.uv[k] = mu.cornerUv[3 * t + k];
    }
    prims[size_t(primOf[s])].triangles.push_back(pt);
  }
  GltfUvWriteStats ws = writer.write(outGlb, prims, opt.uvOut);

  UnwrapResult r;
  r.uvSet = ws.uvSet;
  r.output = outGlb;
  r.report = mu.report;
  r.report.uvSet = ws.uvSet;
  r.report.repeatedInstances = repeated;
  r.report.splitPrimitives = ws.splitPrimitives;
  r.report.addedVertices = ws.addedVertices;
  r.report.warnings = loaded.warnings;
  for (const auto& [m, nodes] : repeatedNodes) {
    std::string list;
    for (int n : nodes) list += (list.empty() ? "" : ", ") + std::to_string(n);
    r.report.warnings.push_back(name + ": mesh " + std::to_string(m) + " is used again by node(s) " + list +
                                "; those instances share the first one's UVs (their texels overlap it in the AO map)");
  }
  r.report.warnings.insert(r.report.warnings.end(), ws.warnings.begin(), ws.warnings.end());
  r.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string unwrapReportJson(const UnwrapReport& r) {
  nlohmann::ordered_json j;
  j["uvSet"] = r.uvSet;
  j["resolution"] = r.resolution;
  j["gutter"] = r.gutter;
  j["triangles"] = r.triangles;
  j["charts"] = r.charts;
  j["planarCharts"] = r.planarCharts;
  j["lscmCharts"] = r.lscmCharts;
  j["splits"] = r.splits;
  j["texelsPerMetre"] = r.texelsPerMetre;
  j["coveredTexels"] = r.coveredTexels;
  j["utilization"] = r.utilization;
  j["overlapTexels"] = r.overlapTexels;
  j["zeroAreaUvTriangles"] = r.zeroAreaUvTriangles;
  j["meanStretch"] = r.meanStretch;
  j["maxStretch"] = std::isfinite(r.maxStretch) ? nlohmann::ordered_json(r.maxStretch) : nlohmann::ordered_json(nullptr);
  j["repeatedInstances"] = r.repeatedInstances;
  j["splitPrimitives"] = r.splitPrimitives;
  j["addedVertices"] = r.addedVertices;
  j["seconds"] = r.seconds;
  j["warnings"] = r.warnings;
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

std::string unwrapReportText(const UnwrapReport& r) {
  char buf[512];
  std::string s;
  std::snprintf(buf, sizeof buf, "charts %zu (%zu planar, %zu LSCM; %zu splits) over %zu triangles\n", r.charts,
                r.planarCharts, r.lscmCharts, r.splits, r.triangles);
  s += buf;
  std::snprintf(buf, sizeof buf, "utilization %.1f%% (%zu of %d x %d texels; gutter %d, %.4g texels/m)\n",
                100 * r.utilization, r.coveredTexels, r.resolution, r.resolution, r.gutter, r.texelsPerMetre);
  s += buf;
  std::snprintf(buf, sizeof buf, "area stretch mean %.4f, max %.4f\n", r.meanStretch, r.maxStretch);
  s += buf;
  std::snprintf(buf, sizeof buf, "overlapping texels %zu, zero-area UV triangles %zu\n", r.overlapTexels, r.zeroAreaUvTriangles);
  s += buf;
  if (r.uvSet >= 0) {
    std::snprintf(buf, sizeof buf, "TEXCOORD_%d written; %zu primitives split at seams (+%zu vertices); %.3f s\n", r.uvSet,
                  r.splitPrimitives, r.addedVertices, r.seconds);
    s += buf;
  }
  return s;
}

}  // namespace aobake
