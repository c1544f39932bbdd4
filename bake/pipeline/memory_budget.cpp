#include "bake/pipeline/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "bake/runtime/errors.h"

namespace aobake {

size_t availableMemoryBytes() {
  // AOBAKE_MEMORY_LIMIT (bytes, or with a K/M/G suffix) caps what aobake may use, e.g. on a shared build
  // machine (and lets tests exercise the check).
  if (const char* env = std::getenv("AOBAKE_MEMORY_LIMIT"); env && *env) {
    char* end = nullptr;
    double v = std::strtod(env, &end);
    const std::string suffix = end ? end : "";
    static const std::pair<const char*, double> units[] = {{"", 1.0}, {"K", 1024.0}, {"k", 1024.0}, {"M", 1048576.0},
                                                           {"m", 1048576.0}, {"G", 1073741824.0}, {"g", 1073741824.0}};
    double unit = 0;
    for (const auto& [name, factor] : units)
      if (suffix == name) unit = factor;
    if (!(unit > 0) || !(v > 0) || !std::isfinite(v) || end == env)
      throw InputError(std::string("AOBAKE_MEMORY_LIMIT=") + env + ": expected a number of bytes, optionally with K, M or G");
    return size_t(std::min(v * unit, 1.8e19));
  }
  std::ifstream f("/proc/meminfo");
  std::string key;
  size_t kb;
  std::string unit;
  while (f >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024;
  long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? size_t(pages) * size_t(size) : size_t(-1);
}

std::string formatBytes(double b) {
  char buf[64];
  if (b >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.1f GiB", b / (1024.0 * 1024 * 1024));
  else std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  return buf;
}

void checkMemory(size_t need, const std::string& what) {
  size_t avail = availableMemoryBytes();
  if (need > avail)
    throw InputError(what + " needs about " + formatBytes(double(need)) + " of memory but only " +
                     formatBytes(double(avail)) + " is available; lower the resolution or supersampling");
}

}  // namespace aobake
