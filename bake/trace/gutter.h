// Gutter (DESIGN.md 3.3): texels outside the coverage mask but within G texels of a chart take the
// value of their nearest covered texel, so bilinear filtering and mip level L (G >= 2^L) stay clean.
// "Within G" is the square neighbourhood (Chebyshev distance <= G), which is what a 2^L x 2^L mip block
// needs; "nearest" is exact Euclidean distance, from a separable distance transform with feature
// tracking (Felzenszwalb & Huttenlocher 2012, "Distance Transforms of Sampled Functions"); ties go to the
// lower texel index in each pass, so the result is deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace aobake {

// Default gutter width for a map of this resolution: covers the mips down to 128 texels
// (1024 -> 8, 512 -> 4), at least 2.
int defaultGutter(int resolution);

// For every texel: the index of the covered texel whose value it takes (itself when covered), or -1
// when it is farther than G from every chart (it keeps the background).
std::vector<int32_t> gutterSources(const std::vector<uint8_t>& covered, int width, int height, int gutter);

// Copies values into the gutter: data[i] = data[src[i]] for gutter texels.
template <class T>
void applyGutter(std::vector<T>& data, const std::vector<int32_t>& src) {
  for (size_t i = 0; i < src.size(); ++i)
    if (src[i] >= 0 && size_t(src[i]) != i) data[i] = data[size_t(src[i])];
}

}  // namespace aobake
