// PNG output through OpenImageIO: 16-bit grey AO maps for engines and viewers, 8-bit sRGB RGB for
// previews and heat maps. Atomic writes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace aobake {

// values in [0,1] (clamped), W*H, row 0 at the top; stored linearly as round(v * 65535).
void writePng16Grey(const std::filesystem::path& target, int width, int height, const std::vector<float>& values,
                    const std::vector<std::pair<std::string, std::string>>& text = {});

// rgb: 3*W*H bytes, already sRGB-encoded.
void writePng8Rgb(const std::filesystem::path& target, int width, int height, const std::vector<uint8_t>& rgb);

struct PngImage {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // channels per pixel, [0,1]
};
PngImage readPng(const std::filesystem::path& file);

}  // namespace aobake
