// libFuzzer target: the EXR reader and the grid validation (formats/exr_io.h, formats/grid_file.h) on
// arbitrary bytes, as `aobake inspect` and the assembly read a NAME.grid.exr. Only aobake::Error may
// escape. OpenEXR itself is not instrumented: it is exercised, but libFuzzer steers by aobake's code.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bake/runtime/errors.h"
#include "bake/runtime/exr_io.h"
#include "bake/runtime/grid_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  // Lower than the defaults so that each input stays fast; the size checks are the same code.
  aobake::ExrReadLimits limits;
  // (the planes of a 16 MiB cap, zero-filled per input, ran at 90 inputs/s; 1 MiB keeps thousands).
  limits.maxPixels = uint64_t(1) << 18;
  limits.maxPlaneBytes = uint64_t(1) << 20;
  try {
    aobake::ExrImage image = aobake::readExrFromMemory(bytes, "fuzz.grid.exr", limits);
    aobake::gridFromExr(image, "fuzz.grid.exr");
  } catch (const aobake::Error&) {
  }
  return 0;
}
