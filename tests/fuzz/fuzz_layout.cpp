// libFuzzer target: the layout reader (formats/layout.h) on arbitrary text. Only aobake::Error may
// escape; parseLayout reads no block, so nothing touches the file system.
#include <cstddef>
#include <cstdint>
#include <string>

#include "bake/runtime/errors.h"
#include "bake/runtime/layout.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    aobake::parseLayout(text, "/nonexistent/aobake-fuzz/level.json");
  } catch (const aobake::Error&) {
  }
  return 0;
}
