// The bakes' ray directions several at a time: a sample point's consecutive samples, computed by a loop
// the compiler vectorizes (16 lanes where the CPU has AVX-512, 8 where it has AVX2, chosen once), with the same bits as the
// one-at-a-time functions they loop over (tests/test_sampler.cpp).
#pragma once

#include <cstdint>

#include "bake/trace/ao_bake.h"

namespace aobake {

// Which version computes a batch: Auto is the CPU's choice (what the bakes use); the tests also ask for
// Baseline (the build's target ISA: the fallback where the CPU has no AVX2) and, where
// directionKernelRuns says so, Avx2 and Avx512 (AVX-512 F, VL, DQ and BW).
enum class DirectionKernel { Auto, Baseline, Avx2, Avx512 };
bool directionKernelRuns(DirectionKernel k);

// aoRayDirection(f, i0 + k, seed) for k < n: n floats each to x, y and z.
void aoRayDirections(const AoRayFrame& f, uint32_t i0, uint32_t n, uint32_t seed, float* x, float* y, float* z,
                     DirectionKernel k = DirectionKernel::Auto);

// gridRayDirection(i0 + k, seed) for k < n.
void gridRayDirections(uint32_t i0, uint32_t n, uint32_t seed, float* x, float* y, float* z,
                       DirectionKernel k = DirectionKernel::Auto);

}  // namespace aobake
