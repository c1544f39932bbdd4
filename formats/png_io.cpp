#include "formats/png_io.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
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

// libpng's full API for the AO map, whose compression the simplified one cannot set: the Paeth filter and
// zlib's run-length strategy write a heightfield's noisy map in about 2.7 ms against 13 ms for the
// simplified API's defaults (adaptive filters, zlib level 6) at about the same size (79 KB against 77 KB),
// and a flat kit block's smaller (5.8 KB against 6.7 KB). The same chunks as the simplified API writes
// for linear grey: gAMA 1.0 and the sRGB primaries in cHRM.
struct PngErrors {
  char message[256] = "";
};

void onPngError(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngErrors*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}

void onPngWarning(png_structp, png_const_charp) {}

// Returns false with errors->message set. libpng reports errors by longjmp, so nothing here has a destructor.
bool writeGrey16(std::FILE* f, png_uint_32 w, png_uint_32 h, const uint16_t* px, PngErrors* errors) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, errors, &onPngError, &onPngWarning);
  if (!png) {
    std::snprintf(errors->message, sizeof errors->message, "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  if (!info) png_error(png, "out of memory");
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_gAMA_fixed(png, info, PNG_GAMMA_LINEAR);
  png_set_cHRM_fixed(png, info, 31270, 32900, 64000, 33000, 30000, 60000, 15000, 6000);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_PAETH);
  png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  if (std::endian::native == std::endian::little) png_set_swap(png);  // PNG's samples are big-endian
  for (png_uint_32 y = 0; y < h; ++y) png_write_row(png, reinterpret_cast<png_const_bytep>(px + size_t(y) * w));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void writePng16Grey(const fs::path& target, int w, int h, const std::vector<float>& values) {
  std::vector<uint16_t> px(size_t(w) * h);
  for (size_t i = 0; i < px.size(); ++i) {
    float v = values[i];
    v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    px[i] = uint16_t(std::lround(v * 65535.0f));
  }
  writeAtomically(target, [&](const fs::path& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw OutputError(pathString(target) + ": cannot write PNG: " + std::strerror(errno));
    PngErrors errors;
    const bool ok = writeGrey16(f, png_uint_32(w), png_uint_32(h), px.data(), &errors);
    const bool closed = std::fclose(f) == 0;
    if (!ok) throw OutputError(pathString(target) + ": cannot write PNG: " + errors.message);
    if (!closed) throw OutputError(pathString(target) + ": cannot write PNG: " + std::strerror(errno));
  });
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
