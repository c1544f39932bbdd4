#include "formats/png_io.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "bake/runtime/errors.h"
#include "formats/file_util.h"

namespace fs = std::filesystem;

namespace aobake {
namespace {

void writeImage(const fs::path& target, png_image& img, const void* data) {
  writeAtomically(target, [&](const fs::path& tmp) {
    if (!png_image_write_to_file(&img, tmp.c_str(), 0, data, 0, nullptr))
      throw OutputError(pathString(target) + ": cannot write PNG: " + img.message);
  });
}

template <class T>
std::vector<T> readImage(const fs::path& file, uint32_t format, int& w, int& h) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, file.c_str()))
    throw InputError(pathString(file) + ": cannot read PNG: " + img.message);
  img.format = format;
  std::vector<T> px(PNG_IMAGE_SIZE(img) / sizeof(T));
  if (!png_image_finish_read(&img, nullptr, px.data(), 0, nullptr)) {
    png_image_free(&img);
    throw InputError(pathString(file) + ": cannot read PNG: " + img.message);
  }
  w = int(img.width), h = int(img.height);
  return px;
}

}  // namespace

void writePng16Grey(const fs::path& target, int w, int h, const std::vector<float>& values) {
  std::vector<uint16_t> px(size_t(w) * h);
  for (size_t i = 0; i < px.size(); ++i) {
    float v = values[i];
    v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    px[i] = uint16_t(std::lround(v * 65535.0f));
  }
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = png_uint_32(w), img.height = png_uint_32(h);
  img.format = PNG_FORMAT_LINEAR_Y;  // 16-bit, linear
  writeImage(target, img, px.data());
}

void writePng8Rgb(const fs::path& target, int w, int h, const std::vector<uint8_t>& rgb) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = png_uint_32(w), img.height = png_uint_32(h);
  img.format = PNG_FORMAT_RGB;  // 8-bit, sRGB
  writeImage(target, img, rgb.data());
}

PngGrey16 readPng16Grey(const fs::path& file) {
  PngGrey16 r;
  r.pixels = readImage<uint16_t>(file, PNG_FORMAT_LINEAR_Y, r.width, r.height);
  return r;
}

PngRgb8 readPng8Rgb(const fs::path& file) {
  PngRgb8 r;
  r.pixels = readImage<uint8_t>(file, PNG_FORMAT_RGB, r.width, r.height);
  return r;
}

}  // namespace aobake
