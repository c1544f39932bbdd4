// OpenEXR files (DESIGN.md 8), through the OpenEXR library directly so every header attribute gets its
// exact OpenEXR type (v3i, m44f, box3f, ...) and engines and tools can read it. All writes are atomic.
// Channel data is float32, one plane per channel, row 0 = top of the image (glTF UV origin).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "bake/block_mesh.h"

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

// Reads every channel as float and every attribute of a known type. Throws InputError naming the file.
ExrImage readExr(const std::filesystem::path& file);

// A human-readable rendering of an attribute's value (for `aobake inspect`).
std::string formatExrValue(const ExrValue& v);

}  // namespace aobake
