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

}  // namespace aobake
