#include "formats/png_io.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imageio.h>

#include "bake/errors.h"
#include "formats/file_util.h"

namespace fs = std::filesystem;

namespace aobake {
namespace {

void writeWithOiio(const fs::path& target, const OIIO::ImageSpec& spec, const void* data) {
  writeAtomically(target, [&](const fs::path& tmp) {
    auto out = OIIO::ImageOutput::create("png");
    if (!out) throw OutputError(pathString(target) + ": OpenImageIO has no PNG writer");
    if (!out->open(tmp.string(), spec) || !out->write_image(spec.format, data) || !out->close())
      throw OutputError(pathString(target) + ": cannot write PNG: " + out->geterror());
  });
}

}  // namespace

void writePng16Grey(const fs::path& target, int w, int h, const std::vector<float>& values,
                    const std::vector<std::pair<std::string, std::string>>& text) {
  std::vector<uint16_t> px(size_t(w) * h);
  for (size_t i = 0; i < px.size(); ++i) {
    float v = values[i];
    v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    px[i] = uint16_t(std::lround(v * 65535.0f));
  }
  OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::UINT16);
  // AO is data, not colour: glTF's occlusionTexture is read linearly.
  spec.attribute("oiio:ColorSpace", "Linear");
  for (const auto& [k, v] : text) spec.attribute(k, v);
  writeWithOiio(target, spec, px.data());
}

void writePng8Rgb(const fs::path& target, int w, int h, const std::vector<uint8_t>& rgb) {
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  writeWithOiio(target, spec, rgb.data());
}

PngImage readPng(const fs::path& file) {
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) throw InputError(pathString(file) + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  PngImage img;
  img.width = spec.width, img.height = spec.height, img.channels = spec.nchannels;
  img.pixels.resize(size_t(img.width) * img.height * img.channels);
  if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError(pathString(file) + ": cannot read image: " + in->geterror());
  return img;
}

}  // namespace aobake
