// PNG files through libpng (its simplified API, and the full one where the AO map's compression is set): 16-bit grey AO maps for engines and viewers (stored
// linearly: glTF's occlusionTexture is data, not colour), 8-bit sRGB RGB for previews and heat maps.
// Atomic writes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace aobake {

// values in [0,1] (clamped; NaN -> 0), W*H, row 0 at the top; stored as round(v * 65535).
void writePng16Grey(const std::filesystem::path& target, int width, int height, const std::vector<float>& values);

// rgb: 3*W*H bytes, already sRGB-encoded.
void writePng8Rgb(const std::filesystem::path& target, int width, int height, const std::vector<uint8_t>& rgb);

// Reading back (tests, inspect, compare): grey as 16-bit values, or RGB as 8-bit sRGB values.
struct PngGrey16 {
  int width = 0, height = 0;
  std::vector<uint16_t> pixels;
};
PngGrey16 readPng16Grey(const std::filesystem::path& file);

struct PngRgb8 {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;  // 3 per pixel
};
PngRgb8 readPng8Rgb(const std::filesystem::path& file);

}  // namespace aobake
