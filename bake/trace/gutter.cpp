#include "bake/trace/gutter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

namespace aobake {

int defaultGutter(int resolution) { return std::max(2, resolution / 128); }

namespace {

// 1D squared-distance transform with feature tracking over n samples of f (INF where no site):
// out[q] = min_p (q-p)^2 + f[p], arg[q] = the p attaining it (lower envelope of parabolas).
void dt1d(const double* f, const int32_t* site, int n, double* out, int32_t* arg, std::vector<int>& v,
          std::vector<double>& z) {
  const double INF = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == INF) continue;
    if (k < 0) {
      k = 0, v[0] = q, z[0] = -INF, z[1] = INF;
      continue;
    }
    double s;
    while (true) {  // terminates at k = 0 because z[0] = -inf and s is finite
      int p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * q - 2.0 * p);
      if (s <= z[k]) --k;
      else break;
    }
    ++k;
    v[k] = q, z[k] = s, z[k + 1] = INF;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) out[q] = INF, arg[q] = -1;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    double d = double(q - v[j]);
    out[q] = d * d + f[v[j]];
    arg[q] = site[v[j]];
  }
}

}  // namespace

std::vector<int32_t> gutterSources(const std::vector<uint8_t>& covered, int W, int H, int G) {
  const size_t N = size_t(W) * H;
  std::vector<int32_t> src(N, -1);
  if (G <= 0) {
    for (size_t i = 0; i < N; ++i) src[i] = covered[i] ? int32_t(i) : -1;
    return src;
  }
  const double INF = std::numeric_limits<double>::infinity();
  // Pass 1 (columns): squared vertical distance to the nearest covered texel of the column.
  std::vector<double> g(N);
  std::vector<int32_t> gs(N);
  tbb::parallel_for(0, W, [&](int x) {
    std::vector<double> f(H), o(H);
    std::vector<int32_t> s(H), a(H);
    std::vector<int> v(H + 1);
    std::vector<double> z(H + 2);
    for (int y = 0; y < H; ++y) {
      size_t i = size_t(y) * W + x;
      f[y] = covered[i] ? 0.0 : INF;
      s[y] = int32_t(i);
    }
    dt1d(f.data(), s.data(), H, o.data(), a.data(), v, z);
    for (int y = 0; y < H; ++y) g[size_t(y) * W + x] = o[y], gs[size_t(y) * W + x] = a[y];
  });
  // Pass 2 (rows): combine with horizontal distance; exact nearest covered texel in Euclidean distance.
  std::vector<int32_t> nearest(N);
  tbb::parallel_for(0, H, [&](int y) {
    std::vector<double> o(W);
    std::vector<int> v(W + 1);
    std::vector<double> z(W + 2);
    dt1d(&g[size_t(y) * W], &gs[size_t(y) * W], W, o.data(), &nearest[size_t(y) * W], v, z);
  });
  // The gutter region: texels whose Chebyshev distance to a covered texel is <= G (square dilation,
  // separable: a covered texel within G in the row, then within G in the column).
  std::vector<uint8_t> rowNear(N, 0);
  tbb::parallel_for(0, H, [&](int y) {
    const uint8_t* c = &covered[size_t(y) * W];
    int last = -1000000000;
    std::vector<int> prevCov(W), nextCov(W);
    for (int x = 0; x < W; ++x) { if (c[x]) last = x; prevCov[x] = last; }
    last = 2000000000;
    for (int x = W - 1; x >= 0; --x) { if (c[x]) last = x; nextCov[x] = last; }
    for (int x = 0; x < W; ++x)
      rowNear[size_t(y) * W + x] = (x - prevCov[x] <= G || nextCov[x] - x <= G) ? 1 : 0;
  });
  tbb::parallel_for(0, W, [&](int x) {
    int last = -1000000000;
    std::vector<int> prev(H), next(H);
    for (int y = 0; y < H; ++y) { if (rowNear[size_t(y) * W + x]) last = y; prev[y] = last; }
    last = 2000000000;
    for (int y = H - 1; y >= 0; --y) { if (rowNear[size_t(y) * W + x]) last = y; next[y] = last; }
    for (int y = 0; y < H; ++y) {
      size_t i = size_t(y) * W + x;
      if (y - prev[y] <= G || next[y] - y <= G) src[i] = covered[i] ? int32_t(i) : nearest[i];
    }
  });
  return src;
}

}  // namespace aobake
