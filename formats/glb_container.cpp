// The GLB container: see glb_container.h.
#include "formats/glb_container.h"

#include <cstring>

#include "bake/runtime/errors.h"

namespace aobake {
namespace {

uint32_t readLe32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

}  // namespace

bool isGlb(const uint8_t* data, size_t size) { return size >= 4 && std::memcmp(data, "glTF", 4) == 0; }

GlbChunks splitGlb(const uint8_t* b, size_t fileSize, const std::string& name) {
  const uint64_t size = fileSize;
  const std::string glb = name + ": GLB ";
  auto fail = [](const std::string& m) { throw InputError(m); };
  if (size < 12) fail(glb + "truncated: " + std::to_string(size) + " bytes, the header needs 12");
  const uint32_t version = readLe32(b + 4), length = readLe32(b + 8);
  if (version != 2) fail(glb + "version " + std::to_string(version) + " is not supported (expected 2)");
  if (length > size)
    fail(glb + "truncated: the header says " + std::to_string(length) + " bytes, the file has " + std::to_string(size));
  if (length < 20) fail(glb + "header length " + std::to_string(length) + " leaves no room for the JSON chunk");
  const uint32_t jsonLength = readLe32(b + 12), jsonType = readLe32(b + 16);
  if (jsonType != 0x4E4F534Au) fail(glb + "chunk 0 is not the JSON chunk (type " + std::to_string(jsonType) + ")");
  if (jsonLength == 0) fail(glb + "the JSON chunk is empty");
  if (20 + uint64_t(jsonLength) > length)
    fail(glb + "the JSON chunk (" + std::to_string(jsonLength) + " bytes) runs past the end of the container (" +
         std::to_string(length) + " bytes)");
  GlbChunks c;
  c.json = std::string_view(reinterpret_cast<const char*>(b) + 20, jsonLength);
  const uint64_t binAt = 20 + uint64_t(jsonLength);
  if (binAt == length) return c;  // no BIN chunk
  if (binAt + 8 > length)
    fail(glb + "truncated: chunk 1 at byte " + std::to_string(binAt) + " has no room for its 8-byte header");
  const uint32_t binLength = readLe32(b + binAt), binType = readLe32(b + binAt + 4);
  if (binAt + 8 + binLength > length)
    fail(glb + "chunk 1 (" + std::to_string(binLength) + " bytes at byte " + std::to_string(binAt + 8) +
         ") runs past the end of the container (" + std::to_string(length) + " bytes)");
  if (binType == 0x004E4942u) c.bin = b + binAt + 8, c.binSize = binLength;
  return c;
}

}  // namespace aobake
