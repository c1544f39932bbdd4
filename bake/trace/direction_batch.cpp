// See direction_batch.h. Integer hashing, square roots and the polynomial sin/cos (sampler.h) vectorize
// where the target has 32-bit vector multiplies (SSE4.1 and up). This library is built without
// contraction into FMA (which the avx512 target has), errno or traps (bake/trace/CMakeLists.txt), so every
// version gives the scalar functions' bits.
#include "bake/trace/direction_batch.h"

#include "bake/trace/grid_bake.h"

namespace aobake {

namespace {

template <class Direction>
inline void directionLoop(const Direction& dir, uint32_t n, float* __restrict x, float* __restrict y,
                          float* __restrict z) {
  for (uint32_t k = 0; k < n; ++k) {
    const glm::vec3 d = dir(k);
    x[k] = d.x, y[k] = d.y, z[k] = d.z;
  }
}

// flatten: the whole loop body inlined, so it vectorizes.
template <class Direction>
[[gnu::target("avx2"), gnu::flatten]] void directionsAvx2(const Direction& dir, uint32_t n, float* x, float* y, float* z) {
  directionLoop(dir, n, x, y, z);
}

template <class Direction>
[[gnu::target("avx512f,avx512vl,avx512dq,avx512bw"), gnu::flatten]] void directionsAvx512(const Direction& dir, uint32_t n,
                                                                                         float* x, float* y, float* z) {
  directionLoop(dir, n, x, y, z);
}

template <class Direction>
[[gnu::flatten]] void directionsBaseline(const Direction& dir, uint32_t n, float* x, float* y, float* z) {
  directionLoop(dir, n, x, y, z);
}

// A namespace-scope initializer may run before libgcc's own CPU detection: run it first.
const bool kAvx2 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}();
const bool kAvx512 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
}();

template <class Direction>
void directions(DirectionKernel k, const Direction& dir, uint32_t n, float* x, float* y, float* z) {
  if (k == DirectionKernel::Auto)
    k = kAvx512 ? DirectionKernel::Avx512 : kAvx2 ? DirectionKernel::Avx2 : DirectionKernel::Baseline;
  if (k == DirectionKernel::Avx512) directionsAvx512(dir, n, x, y, z);
  else if (k == DirectionKernel::Avx2) directionsAvx2(dir, n, x, y, z);
  else directionsBaseline(dir, n, x, y, z);
}

}  // namespace

bool directionKernelRuns(DirectionKernel k) {
  return k == DirectionKernel::Avx2 ? kAvx2 : k == DirectionKernel::Avx512 ? kAvx512 : true;
}

void aoRayDirections(const AoRayFrame& f, uint32_t i0, uint32_t n, uint32_t seed, float* x, float* y, float* z,
                     DirectionKernel k) {
  directions(k, [&f, i0, seed](uint32_t j) { return aoRayDirection(f, i0 + j, seed); }, n, x, y, z);
}

void gridRayDirections(uint32_t i0, uint32_t n, uint32_t seed, float* x, float* y, float* z, DirectionKernel k) {
  directions(k, [i0, seed](uint32_t j) { return gridRayDirection(i0 + j, seed); }, n, x, y, z);
}

}  // namespace aobake
