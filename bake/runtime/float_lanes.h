// Four float lanes for the grid lookups' corner sums (ao_grid.cpp). Two implementations with the same
// lane-by-lane IEEE operations, so every compiler computes the same values:
// - FloatLanesVector: GCC's and Clang's vector extensions (SSE on x86-64, NEON on ARM);
// - FloatLanesScalar: a plain struct, for other compilers.
// FloatLanes is the one this compiler uses. tests/test_seams.cpp (SamplePlane.FloatLanesAgreeBitForBit) checks that
// both agree bit for bit.
#pragma once

#include <cstring>

namespace aobake {

struct FloatLanesScalar {
  float l[4];
  float operator[](int i) const { return l[i]; }
  FloatLanesScalar operator+(const FloatLanesScalar& o) const {
    return {{l[0] + o.l[0], l[1] + o.l[1], l[2] + o.l[2], l[3] + o.l[3]}};
  }
  FloatLanesScalar operator*(float s) const { return {{l[0] * s, l[1] * s, l[2] * s, l[3] * s}}; }
};

#if defined(__GNUC__) || defined(__clang__)
typedef float FloatLanesVector __attribute__((vector_size(16)));
using FloatLanes = FloatLanesVector;
#else
using FloatLanes = FloatLanesScalar;
#endif

// Four consecutive floats (no alignment needed).
template <class L>
inline L loadLanes(const float* p) {
  L v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace aobake
