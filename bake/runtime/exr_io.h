// OpenEXR files (DESIGN.md 8), through the OpenEXR library directly so every header attribute gets its
// exact OpenEXR type (v3i, m44f, box3f, ...) and engines and tools can read it. All writes are atomic.
// Channel data is float32, one plane per channel, row 0 = top of the image (glTF UV origin).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "bake/runtime/block_mesh.h"

namespace aobake {

using ExrValue = std::variant<std::string, int, float, double, glm::ivec3, glm::vec3, glm::mat4, Box3,
                              std::vector<float>>;

struct ExrAttribute {
  std::string name;
  ExrValue value;
};

struct ExrImage {
  int width = 0, height = 0;
  std::vector<std::string> channels;      // names, e.g. {"Y"} or {"R","G","B","A"}
  std::vector<std::vector<float>> planes; // one W*H plane per channel
  std::vector<ExrAttribute> attributes;

  const std::vector<float>* plane(const std::string& name) const;
  const ExrAttribute* attribute(const std::string& name) const;
  void set(const std::string& name, ExrValue v);
};

// Writes atomically (temporary name, then rename). Throws OutputError. Refuses non-finite pixels
// (an internal error: no NaN or Inf ever reaches an output file).
void writeExr(const std::filesystem::path& target, const ExrImage& image);

// Bounds on what a file may make the reader allocate. Before any pixel plane is allocated, the header's
// data window and channels are checked against these and against the file's size: a scanline file holds
// an 8-byte offset per chunk, and pixels x channels x 4 bytes of planes must not exceed
// max(64 MiB, 16384 x the file's size), far more than any compression reaches on real images (ZIP, at
// most 1032:1). So a 200-byte file cannot claim a 16384 x 16384 image.
struct ExrReadLimits {
  uint64_t maxPixels = uint64_t(16384) * 16384;  // data window: the largest map a bake writes
  uint64_t maxPlaneBytes = 0;                    // pixels x channels x 4; 0 = only the size check above
};

// Reads every channel as float and every attribute of a known type. Throws InputError naming the file.
// Single-part scanline and tiled files (the level 0 image); multi-part and deep files are refused.
ExrImage readExr(const std::filesystem::path& file, const ExrReadLimits& limits = {});

// The same from a file's bytes (what fuzzers and tests call); `name` names the file in messages.
ExrImage readExrFromMemory(const std::vector<uint8_t>& bytes, const std::string& name,
                           const ExrReadLimits& limits = {});

// A human-readable rendering of an attribute's value (for `aobake inspect`).
std::string formatExrValue(const ExrValue& v);

}  // namespace aobake
