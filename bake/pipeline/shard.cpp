// Shards: see shard.h.
#include "bake/pipeline/shard.h"

#include <cstdlib>

#include "bake/runtime/errors.h"

namespace aobake {

Shard parseShard(const std::string& text) {
  const size_t slash = text.find('/');
  auto number = [&](const std::string& s, long& v) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    v = std::strtol(s.c_str(), nullptr, 10);
    return true;
  };
  long i = 0, n = 0;
  if (slash == std::string::npos || !number(text.substr(0, slash), i) || !number(text.substr(slash + 1), n) || n < 1 ||
      n > 65536 || i >= n)
    throw UsageError("--shard " + text + ": expected I/N with 0 <= I < N (e.g. 0/4 for the first of four shards)");
  Shard s;
  s.index = int(i), s.count = int(n);
  return s;
}

}  // namespace aobake
