#include "bake/runtime/parallel.h"

#include <algorithm>

#ifdef AOBAKE_WITH_TBB
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#endif

namespace aobake {

void parallelFor(const ParallelFor& hook, size_t n, size_t grain, const RangeBody& body) {
  if (n == 0) return;
  grain = std::max<size_t>(grain, 1);
  if (hook) return hook(n, grain, body);
#ifdef AOBAKE_WITH_TBB
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                    [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
#else
  body(0, n);
#endif
}

bool parallelHasTbb() {
#ifdef AOBAKE_WITH_TBB
  return true;
#else
  return false;
#endif
}

}  // namespace aobake
