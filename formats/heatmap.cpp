#include "formats/heatmap.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <stb_easy_font.h>

#include "formats/png_io.h"

namespace aobake {

void heatColour(double t, uint8_t rgb[3]) {
  t = std::clamp(std::isfinite(t) ? t : 1.0, 0.0, 1.0);
  // A black-body ramp: black -> red -> yellow -> white, monotonic in lightness.
  double r = std::clamp(3.0 * t, 0.0, 1.0), g = std::clamp(3.0 * t - 1.0, 0.0, 1.0), b = std::clamp(3.0 * t - 2.0, 0.0, 1.0);
  rgb[0] = uint8_t(std::lround(r * 255)), rgb[1] = uint8_t(std::lround(g * 255)), rgb[2] = uint8_t(std::lround(b * 255));
}

void RgbCanvas::set(int x, int y, const uint8_t c[3]) {
  if (x < 0 || y < 0 || x >= w || y >= h) return;
  std::memcpy(&px[(size_t(y) * w + x) * 3], c, 3);
}

void RgbCanvas::text(int x, int y, const std::string& s, int scale, const uint8_t c[3]) {
  static thread_local char buffer[99999];
  std::string copy = s;
  int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buffer, sizeof buffer);
  for (int q = 0; q < quads; ++q) {
    // stb_easy_font's quads are axis-aligned: vertices 0 and 2 (16 bytes each) span each one.
    const float* v = reinterpret_cast<const float*>(buffer + q * 64);
    float x0 = v[0], y0 = v[1], x1 = v[8], y1 = v[9];
    for (int yy = int(y0 * scale); yy < int(y1 * scale); ++yy)
      for (int xx = int(x0 * scale); xx < int(x1 * scale); ++xx) set(x + xx, y + yy, c);
  }
}

void RgbCanvas::heatBar(int x, int y, int width, int height) {
  for (int i = 0; i < width; ++i) {
    uint8_t rgb[3];
    heatColour(width > 1 ? double(i) / (width - 1) : 0.0, rgb);
    for (int j = y; j < y + height; ++j) set(x + i, j, rgb);
  }
}

void writeHeatmap(const std::filesystem::path& target, const std::vector<HeatTile>& tiles, double scaleMax,
                  const std::string& title, int tileSize) {
  const int n = std::max<int>(1, int(tiles.size()));
  const int cols = std::max(1, int(std::ceil(std::sqrt(double(n)))));
  const int rows = (n + cols - 1) / cols;
  const int labelH = tiles.size() > 1 ? 14 : 0, pad = 6, legendH = 56;
  const int W = std::max(360, cols * (tileSize + pad) + pad), H = rows * (tileSize + labelH + pad) + pad + legendH;
  std::vector<uint8_t> px(size_t(W) * H * 3, 24);
  RgbCanvas c{W, H, px};
  const uint8_t outside[3] = {40, 44, 60}, white[3] = {230, 230, 230};
  for (size_t t = 0; t < tiles.size(); ++t) {
    const HeatTile& tile = tiles[t];
    const int ox = pad + int(t % cols) * (tileSize + pad), oy = pad + int(t / cols) * (tileSize + labelH + pad);
    const double s = double(tileSize) / std::max(tile.width, tile.height);
    const int tw = std::max(1, int(tile.width * s)), th = std::max(1, int(tile.height * s));
    for (int y = 0; y < th; ++y)
      for (int x = 0; x < tw; ++x) {
        // The largest error of the texels this pixel covers, so that small hot spots stay visible.
        int x0 = int(x / s), x1 = std::max(x0 + 1, int((x + 1) / s)), y0 = int(y / s), y1 = std::max(y0 + 1, int((y + 1) / s));
        double e = -1;
        for (int yy = y0; yy < std::min(y1, tile.height); ++yy)
          for (int xx = x0; xx < std::min(x1, tile.width); ++xx) {
            size_t i = size_t(yy) * tile.width + xx;
            if (tile.mask.empty() || tile.mask[i]) e = std::max(e, double(tile.absDiff[i]));
          }
        uint8_t rgb[3];
        if (e < 0) std::memcpy(rgb, outside, 3);
        else heatColour(scaleMax > 0 ? e / scaleMax : 0.0, rgb);
        c.set(ox + x, oy + y, rgb);
      }
    if (labelH) c.text(ox, oy + th + 2, tile.label.substr(0, size_t(tileSize / 6)), 1, white);
  }
  // Legend: title, colour bar, ticks.
  const int ly = H - legendH + 4, bx = pad + 4, bw = W - 2 * pad - 8;
  c.text(bx, ly, title, 2, white);
  c.heatBar(bx, ly + 18, bw, 12);
  char buf[64];
  for (int k = 0; k <= 4; ++k) {
    double v = scaleMax * k / 4;
    std::snprintf(buf, sizeof buf, k == 4 ? ">= %.3g" : "%.3g", v);
    int x = bx + int((bw - 1) * k / 4.0) - (k == 4 ? 40 : k ? 10 : 0);
    c.text(x, ly + 34, buf, 2, white);
  }
  writePng8Rgb(target, W, H, px);
}

}  // namespace aobake
