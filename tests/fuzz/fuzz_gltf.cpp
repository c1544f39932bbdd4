// libFuzzer target: the glTF / GLB reader (formats/gltf_reader.h) on arbitrary bytes. Only
// aobake::Error may escape; anything else (a crash, a sanitizer report, another exception, an
// allocation beyond -rss_limit_mb, a run beyond -timeout) is a bug in the reader.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bake/runtime/errors.h"
#include "formats/gltf_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  aobake::GltfLoadOptions options;
  options.requireUv = false;         // read on past a missing TEXCOORD_0: more of the reader is reached
  options.allowExternal = false;     // URIs must stay inside baseDir...
  options.maxVertices = 1 << 16;     // ...and the limits keep every input fast (the defaults are far larger)
  options.maxTriangles = 1 << 17;
  try {
    // A folder that does not exist: relative buffer URIs resolve into it and find nothing, so the
    // target never reads the machine's files.
    aobake::loadGltfFromMemory(bytes, "fuzz.gltf", "/nonexistent/aobake-fuzz", options);
  } catch (const aobake::Error&) {
  }
  return 0;
}
