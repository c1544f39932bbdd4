// Shards (`--shard I/N`): a deterministic share of a job for one of N processes (a farm's array task).
// Shard I of N takes the items k with k mod N = I, in an order fixed by the job (`bake`: the inputs
// sorted by block name; `reference`: the layout's instances in order), so the shards together take
// every item exactly once, whichever machine runs which.
#pragma once

#include <cstddef>
#include <string>

namespace aobake {

struct Shard {
  int index = 0, count = 1;  // count 1: the whole job
  bool takes(size_t k) const { return int(k % size_t(count)) == index; }
  bool whole() const { return count == 1; }
  std::string name() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "I/N" with 0 <= I < N <= 65536; throws UsageError otherwise.
Shard parseShard(const std::string& text);

}  // namespace aobake
