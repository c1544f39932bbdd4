// The GLB container (glTF 2.0 section 4.4): a 12-byte header, the JSON chunk, and optionally the BIN
// chunk. One checked splitter for everything that reads GLB files (the reader, the UV writer, the level
// glTF writer's block import).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace aobake {

struct GlbChunks {
  std::string_view json;          // the JSON chunk's text
  const uint8_t* bin = nullptr;   // the BIN chunk's bytes (null: no BIN chunk)
  size_t binSize = 0;
};

// Whether the bytes begin with the GLB magic "glTF".
bool isGlb(const uint8_t* data, size_t size);

// The chunks of a GLB file, checked: version 2, the header's length within the file, chunk 0 a
// non-empty JSON chunk inside the container, chunk 1 (when there is room for one) inside it too; a
// second chunk of another type than BIN is ignored, as the specification asks. Throws InputError
// "NAME: GLB ..." naming what is wrong and the sizes. (tinygltf 2.7 accepts a BIN chunk running up to
// 8 bytes past the container and reads past the end of the file.)
GlbChunks splitGlb(const uint8_t* data, size_t size, const std::string& name);

}  // namespace aobake
