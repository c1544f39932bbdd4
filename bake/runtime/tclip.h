// T_clip: the ambient occlusion cast on a receiver by an occlusion cone that its tangent plane clips.
//
// An AO grid point stores A, the fraction of the full sphere of directions that is occluded, and d, the
// average occluded direction. The occluded set is modelled as a cone with axis d and half-angle alpha,
// A = (1 - cos alpha)/2, so cos alpha = 1 - 2A and sin^2 alpha = 4A(1-A). A receiver with unit normal n
// sees the part of the cone above its tangent plane, weighted by the cosine like AO:
//
//   T_clip(c, A) = (1/pi) * integral over (cone ∩ hemisphere(n)) of (n.w) dw,   c = cos beta = n.d.
//
// Units: c is a cosine and A a fraction of the sphere (both dimensionless); the result is an AO value
// (fraction of the cosine-weighted hemisphere, 0 = nothing occluded, 1 = fully occluded); angles are in
// radians.
//
// Sources: the function and its table come from Jansson 2013 (seed thesis), section 4.2 (figures 4.2 and
// 4.3, "lookup table T_clip"), which computes it numerically by counting points on the sphere. The closed
// form is the irradiance from a uniformly bright spherical cap partly below the horizon (Snyder 1996,
// "Area light sources for real-time graphics"; the form of Lagarde & de Rousiers 2014, "Moving Frostbite
// to PBR", sphere area lights, illuminanceSphereOrDisk), with the cone's cot alpha in place of the sphere
// light's sqrt(1/sin^2 sigma - 1), divided by pi. DESIGN.md section 2 fixes the definition, the closed
// form and the checks.
#pragma once

#include <vector>

namespace aobake {

// Closed form of T_clip, accurate to a few ulps of 1 everywhere (and to a small relative error for small
// cones): evaluated without alpha = acos(1-2A) and without the cancellations of the textbook form at small
// A, at A = 1/2 and at the edges of the horizon band |c| < sin alpha (see tclip.cpp).
// Inputs slightly out of range are clamped: c to [-1, 1], A to [0, 1]. A NaN in either input returns 0
// (no occlusion: a broken grid value must not darken or poison the receiver). The result is always finite
// and in [0, 1].
double tclip(double c, double A);

// The same closed form with a polynomial atan2 in place of libm's (within 7e-13 of it): within 1e-12 of
// tclip() everywhere (Tclip.FastFormMatchesLibmForm measures 3.4e-13 over 4 million points), with fewer
// instructions; what the compositor evaluates (the maps it writes are float: 6e-8 steps near 1).
double tclipFast(double c, double A);

// The same, for engines and float tables: evaluates in double, rounds the result once.
float tclipf(float c, float A);

// The thesis's numeric method (Jansson 2013, section 4.2): N points spread uniformly over the unit sphere
// (a spherical Fibonacci lattice, deterministic), T(c, A) = (4/N) * sum over the points w with w.d >= cos
// alpha and w.n > 0 of (n.w). Uniform points have density N/(4 pi), so each point carries the solid angle
// 4 pi/N and contributes (4 pi/N) * (n.w)/pi. The thesis counts points (no cosine); the cosine here makes
// it estimate the same quantity as the closed form. Its error is the lattice's discretization error at the
// cone's boundary: measured on the 64x64 table nodes it falls about as N^-0.7 (max 3.3e-2 at 256 points,
// 6.3e-4 at 65536), see tests/test_tclip.cpp.
// The receiver normal n is the lattice pole (+z), d = (sin beta, 0, cos beta); even N puts exactly half of
// the points above the plane and makes T(c, 1) = 1 exactly.
class TclipNumeric {
public:
    // points >= 1 (std::invalid_argument otherwise).
    explicit TclipNumeric(int points);

    int points() const { return points_; }

    // One evaluation, O(N). Same input conventions as tclip(): clamped, NaN -> 0. Valid for every alpha
    // (no complement needed), so it also checks the closed form's complement branch.
    double operator()(double c, double A) const;

    // A size x size table laid out as tclipTable(): per column (fixed c) the points above the plane are
    // sorted by w.d once, so every A of the column is one binary search in a prefix sum:
    // O(size * N log N) in all. Columns run in parallel (TBB); the result does not depend on the thread
    // count.
    std::vector<float> table(int size) const;

private:
    int points_;
    // The lattice points with z > 0 (the only ones that can count): x and z, since d lies in the xz plane
    // and n = +z.
    std::vector<double> x_, z_;
};

enum class TclipMethod { Closed, Numeric };

// The table written for engines: size x size floats, row-major (index j * size + i). Column i holds
// c = -1 + 2 i/(size-1), row j holds A = j/(size-1): texel centres lie on the end points, so a shader
// samples it at u = ((c+1)/2 * (size-1) + 0.5)/size, v = (A * (size-1) + 0.5)/size with bilinear
// filtering and clamp-to-edge. size >= 2; points (Numeric only) >= 1; std::invalid_argument otherwise.
std::vector<float> tclipTable(int size = 64, TclipMethod method = TclipMethod::Closed, int points = 65536);

// Bilinear lookup into such a table as a GPU sampler does it with the addressing above (clamped to the
// end points), in double precision. Real hardware quantizes the filter weights (typically to 8 fractional
// bits), which adds up to half a weight step times the neighbouring texels' difference.
// NaN inputs return 0, like tclip().
double tclipTableBilinear(const std::vector<float>& table, int size, double c, double A);

// Worst |bilinear lookup - closed form| over the (c, A) square: probesPerCell x probesPerCell probes per
// texel cell (cell edges included), plus, on every probed A, the points on and just beside the horizon
// band's edges c = ±sin alpha, where T_clip has its kink (the hard part of the table).
double tclipTableMaxError(const std::vector<float>& table, int size, int probesPerCell = 16);

// Worst |numeric - closed form| of the numeric method with this many points, over the nodes of a
// size x size table (the values an engine would get from a numerically built table at its texel centres).
double tclipNumericMaxError(int points, int size = 64);

}  // namespace aobake
