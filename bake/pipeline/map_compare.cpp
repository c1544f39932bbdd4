#include "bake/pipeline/map_compare.h"

#include <algorithm>
#include <cmath>

namespace aobake {

nlohmann::json CompareStats::toJson() const {
  return {{"texels", texels}, {"rms", rms}, {"mean", mean}, {"maxAbs", maxAbs}, {"p99", p99},
          {"above0.01", above001}, {"above0.05", above005}, {"above0.1", above010}};
}

void MapComparison::add(const float* a, const float* b, const uint8_t* mask, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (mask && !mask[i]) continue;
    double d = double(a[i]) - double(b[i]);
    sum_ += d, sum2_ += d * d;
    absDiff_.push_back(float(std::fabs(d)));
  }
}

CompareStats MapComparison::stats() const {
  CompareStats s;
  s.texels = absDiff_.size();
  if (s.texels == 0) return s;
  const double n = double(s.texels);
  s.rms = std::sqrt(sum2_ / n);
  s.mean = sum_ / n;
  std::vector<float> sorted = absDiff_;
  std::sort(sorted.begin(), sorted.end());
  s.maxAbs = sorted.back();
  // Nearest-rank 99th percentile.
  size_t rank = size_t(std::ceil(0.99 * n));
  s.p99 = sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
  auto frac = [&](float t) { return double(sorted.end() - std::upper_bound(sorted.begin(), sorted.end(), t)) / n; };
  s.above001 = frac(0.01f), s.above005 = frac(0.05f), s.above010 = frac(0.1f);
  return s;
}

}  // namespace aobake
