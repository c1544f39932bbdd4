// Heat maps of |A - B| between AO maps, as 8-bit sRGB PNG with a legend (colour bar, scale and title,
// drawn with stb_easy_font): black (0) through red and yellow to white (>= the scale's maximum);
// texels outside the coverage mask are dark blue-grey. Several maps make a mosaic of tiles.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace aobake {

struct HeatTile {
  int width = 0, height = 0;
  std::vector<float> absDiff;   // W*H
  std::vector<uint8_t> mask;    // W*H, or empty for every texel
  std::string label;            // drawn under the tile (e.g. the instance name)
};

// Writes the tiles (each scaled to tileSize pixels, keeping its aspect) in a grid, then the legend.
void writeHeatmap(const std::filesystem::path& target, const std::vector<HeatTile>& tiles, double scaleMax,
                  const std::string& title, int tileSize = 256);

// The colour of a normalized error t in [0, 1] (sRGB bytes).
void heatColour(double t, uint8_t rgb[3]);

// Drawing into an 8-bit RGB image of w x h pixels (px: w*h*3 bytes, row-major); out-of-range pixels are
// ignored. Shared by the heat maps and the preview's comparison legend.
struct RgbCanvas {
  int w, h;
  std::vector<uint8_t>& px;
  void set(int x, int y, const uint8_t c[3]);
  // stb_easy_font text with its top-left at (x, y), each font pixel drawn as scale x scale pixels.
  void text(int x, int y, const std::string& s, int scale, const uint8_t c[3]);
  // A colour bar of heatColour from 0 (left) to 1 (right).
  void heatBar(int x, int y, int width, int height);
};

}  // namespace aobake
