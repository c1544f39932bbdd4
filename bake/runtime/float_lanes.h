// Four float lanes for the grid lookups' corner sums (ao_grid.cpp), and two double lanes for T_clip's
// pair of arc tangents (tclip.cpp). Two implementations of each with the same lane-by-lane IEEE
// operations, so every compiler computes the same values:
// - FloatLanesVector, DoubleLanesVector: GCC's and Clang's vector extensions (SSE on x86-64, NEON on ARM);
// - FloatLanesScalar, DoubleLanesScalar: plain structs, for other compilers.
// FloatLanes and DoubleLanes are the ones this compiler uses. SamplePlane.FloatLanesAgreeBitForBit
// (tests/test_seams.cpp) and Tclip.DoubleLanesAgreeBitForBit (tests/test_tclip.cpp) check that both agree
// bit for bit.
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

struct DoubleLanesScalar {
  double l[2];
  double operator[](int i) const { return l[i]; }
  friend DoubleLanesScalar operator+(DoubleLanesScalar a, DoubleLanesScalar b) { return {{a.l[0] + b.l[0], a.l[1] + b.l[1]}}; }
  friend DoubleLanesScalar operator*(DoubleLanesScalar a, DoubleLanesScalar b) { return {{a.l[0] * b.l[0], a.l[1] * b.l[1]}}; }
  friend DoubleLanesScalar operator/(DoubleLanesScalar a, DoubleLanesScalar b) { return {{a.l[0] / b.l[0], a.l[1] / b.l[1]}}; }
  friend DoubleLanesScalar operator+(double a, DoubleLanesScalar b) { return {{a + b.l[0], a + b.l[1]}}; }
  friend DoubleLanesScalar operator*(double a, DoubleLanesScalar b) { return {{a * b.l[0], a * b.l[1]}}; }
};

#if defined(__GNUC__) || defined(__clang__)
typedef float FloatLanesVector __attribute__((vector_size(16)));
typedef double DoubleLanesVector __attribute__((vector_size(16)));
using FloatLanes = FloatLanesVector;
using DoubleLanes = DoubleLanesVector;
#else
using FloatLanes = FloatLanesScalar;
using DoubleLanes = DoubleLanesScalar;
#endif

// Four consecutive floats (no alignment needed).
template <class L>
inline L loadLanes(const float* p) {
  L v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace aobake
