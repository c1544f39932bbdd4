// Parallel loops of the run-time library. An engine may hand in its own task system (a ParallelFor
// hook); without one the loops use TBB when the library was built with it (AOBAKE_WITH_TBB), and run
// serially otherwise. Every loop in the library writes only its own indices' results, so the outcome is
// the same for any hook, thread count or split.
#pragma once

#include <cstddef>
#include <functional>

namespace aobake {

// Runs body(begin, end) over disjoint ranges covering [0, n), each at most `grain` long unless the hook
// chooses otherwise; returns when all have run. Bodies may run concurrently.
using RangeBody = std::function<void(size_t begin, size_t end)>;
using ParallelFor = std::function<void(size_t n, size_t grain, const RangeBody& body)>;

// The hook if set, else TBB (when built with it), else one call body(0, n).
void parallelFor(const ParallelFor& hook, size_t n, size_t grain, const RangeBody& body);

// Whether the library was built with TBB (the default parallel loop).
bool parallelHasTbb();

}  // namespace aobake
