// Resource limits (issue 8): the memory a request will need is estimated before anything is allocated,
// and a request that would not fit fails with a clear error instead of swapping or being killed.
#pragma once

#include <cstddef>
#include <string>

namespace aobake {

// MemAvailable from /proc/meminfo (or, elsewhere, physical memory), in bytes.
size_t availableMemoryBytes();

// Throws InputError "WHAT needs N GiB but only M GiB are available" when need > available.
void checkMemory(size_t needBytes, const std::string& what);

std::string formatBytes(double bytes);

}  // namespace aobake
