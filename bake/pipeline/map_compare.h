// Error figures between two AO maps over covered texels (DESIGN.md 5): RMS, mean (A - B), max |A - B|,
// the 99th percentile of |A - B| and the fractions of texels above 0.01, 0.05 and 0.1. Statistics can be
// pooled over many maps (a manifest's instances).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace aobake {

struct CompareStats {
  size_t texels = 0;
  double rms = 0, mean = 0, maxAbs = 0, p99 = 0;
  double above001 = 0, above005 = 0, above010 = 0;  // fractions of the texels
  nlohmann::json toJson() const;
};

class MapComparison {
 public:
  // Adds the texels where mask is non-zero (mask may be null: every texel).
  void add(const float* a, const float* b, const uint8_t* mask, size_t n);
  CompareStats stats() const;

 private:
  std::vector<float> absDiff_;
  double sum_ = 0, sum2_ = 0;
};

}  // namespace aobake
