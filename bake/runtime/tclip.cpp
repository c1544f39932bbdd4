// T_clip: closed form, the thesis's numeric method, and the lookup table for engines (see tclip.h).
#include "bake/runtime/tclip.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>


#include "bake/runtime/float_lanes.h"
#include "bake/runtime/parallel.h"

namespace aobake {
namespace {

constexpr double kPi = std::numbers::pi;

// atan(u) - u for 0 <= u < 1/8, without the cancellation of the direct difference: the alternating
// Taylor series -u^3/3 + u^5/5 - ..., nine terms, so the first term left out is below 1e-17 relative.
double atanMinusIdentitySmall(double u)
{
    // 1/3 - v/5 + v^2/7 - ... + v^8/19 in v = u^2, by Estrin's scheme (see polyAtan2Pair).
    static constexpr double kC[9] = {1.0 / 3, -1.0 / 5, 1.0 / 7, -1.0 / 9, 1.0 / 11, -1.0 / 13, 1.0 / 15, -1.0 / 17, 1.0 / 19};
    const double v = u * u, v2 = v * v, v4 = v2 * v2, v8 = v4 * v4;
    const double p0 = kC[0] + kC[1] * v, p1 = kC[2] + kC[3] * v, p2 = kC[4] + kC[5] * v, p3 = kC[6] + kC[7] * v;
    const double sum = ((p0 + p1 * v2) + (p2 + p3 * v2) * v4) + kC[8] * v8;
    return -u * v * sum;
}

// T_clip for a cone no wider than a hemisphere (0 <= A <= 1/2), c in [-1, 1].
//
// DESIGN.md section 2 writes the partly clipped case with x = cot alpha, s = sin beta,
// y = -x c/s, st = s sqrt(1-y^2):  pi T = (c acos(y) - x st) s2 + atan2(st, x).
// With ca = cos alpha = 1 - 2A, sa = sin alpha = sqrt(s2) and r = sqrt(s2 - c^2) (real inside the band
// |c| < sa) the same quantities are exact rearrangements:
//   1 - y^2 = (s2 - c^2)/(s^2 s2)  =>  st = r/sa,  acos(y) = atan2(r, -ca c),
//   x st s2 = ca r,                    atan2(st, x) = atan2(r, ca),
// so  pi T = c s2 atan2(r, -ca c) + atan2(r, ca) - ca r.
// This form never divides by s (c -> ±1) or by sa (A -> 0), never takes acos or sqrt(1 - y^2) near
// y = ±1 (the band edges, where both lose half the digits), and r = sqrt((sa-|c|)(sa+|c|)) keeps full
// relative precision at the band edges. For a narrow cone atan2(r, ca) and ca r nearly cancel (both
// ~ sin alpha, their difference ~ sin^3 alpha), so there, with u = r/ca = tan of the angle
// atan2(r, ca):  atan(u) - ca^2 u = (atan(u) - u) + s2 u  (ca^2 = 1 - s2), and atan(u) - u goes by series.
template <class Atan2Pair>
double tclipCap(double c, double A, Atan2Pair atan2Pair)
{
    if (A <= 0.0) {
        return 0.0;
    }
    const double s2 = 4.0 * A * (1.0 - A);
    const double sa = std::sqrt(s2);
    const double ac = std::fabs(c);
    if (ac >= sa) {
        // The whole cone lies above (c > 0) or below the horizon: the cap's full cosine-weighted measure,
        // pi s2 c (a cap's projected solid angle), divided by pi.
        return c > 0.0 ? s2 * c : 0.0;
    }
    const double ca = 1.0 - 2.0 * A;
    const double r = std::sqrt((sa - ac) * (sa + ac));
    double edgeAngle, capAngle;  // atan2(r, ca), atan2(r, -ca c): one pass for both
    atan2Pair(r, ca, -ca * c, edgeAngle, capAngle);
    double edge;  // atan2(r, ca) - ca r
    if (r < 0.125 * ca) {
        const double u = r / ca;
        edge = atanMinusIdentitySmall(u) + s2 * u;
    } else {
        edge = edgeAngle - ca * r;
    }
    const double t = (c * s2 * capAngle + edge) * (1.0 / kPi);
    return std::clamp(t, 0.0, 1.0);
}

void libmAtan2Pair(double y, double x0, double x1, double& a0, double& a1)
{
    a0 = std::atan2(y, x0), a1 = std::atan2(y, x1);
}

// atan2(y, x0) and atan2(y, x1) for y >= 0 (the only case T_clip needs: r >= 0), each within 7e-13 of
// std::atan2: per lane the ratio min/max of |x| and y in [0, 1], atan there as t * g(t^2) with g a
// degree-13 polynomial (a least-squares fit at Chebyshev nodes of atan(sqrt(s))/sqrt(s) on [0, 1] by
// scripts/fit_atan_polynomial.py, which prints these coefficients; largest error over a 200,001-point
// sweep 6.4e-13), then the octant. The two angles share one division and one polynomial evaluation in
// two lanes (DoubleLanes, float_lanes.h), by Estrin's scheme (a tree of depth 4 instead of a chain of 13 multiply-adds: the latency
// that bounds a T_clip evaluation; its rounding differs from Horner's by a few ulps).
void polyAtan2Pair(double y, double x0, double x1, double& a0, double& a1)
{
    static constexpr double kG[14] = {0.99999999998112021,  -0.33333333059425813, 0.19999988166852972,
                                      -0.14285474143434204, 0.11108327865218073,  -0.09070399712793048,
                                      0.075895964283350992, -0.063010242033995856, 0.04926103839393943,
                                      -0.033743708274563633, 0.018612229876980767, -0.0074928360299366939,
                                      0.0019146843520008294, -0.00023005831609977827};
    const double ax0 = std::fabs(x0), ax1 = std::fabs(x1);
    const double mx0 = std::max(y, ax0), mn0 = std::min(y, ax0), mx1 = std::max(y, ax1), mn1 = std::min(y, ax1);
    const bool zero0 = !(mx0 > 0.0), zero1 = !(mx1 > 0.0);  // y = x = 0: the angle is 0
    const DoubleLanes mn = {zero0 ? 0.0 : mn0, zero1 ? 0.0 : mn1}, mx = {zero0 ? 1.0 : mx0, zero1 ? 1.0 : mx1};
    const DoubleLanes t = mn / mx, s = t * t;
    const DoubleLanes s2 = s * s, s4 = s2 * s2, s8 = s4 * s4;
    const DoubleLanes p0 = kG[0] + kG[1] * s, p1 = kG[2] + kG[3] * s, p2 = kG[4] + kG[5] * s, p3 = kG[6] + kG[7] * s;
    const DoubleLanes p4 = kG[8] + kG[9] * s, p5 = kG[10] + kG[11] * s, p6 = kG[12] + kG[13] * s;
    const DoubleLanes q0 = p0 + p1 * s2, q1 = p2 + p3 * s2, q2 = p4 + p5 * s2;
    const DoubleLanes a = t * ((q0 + q1 * s4) + (q2 + p6 * s4) * s8);
    auto octant = [](double v, double yy, double ax, double x, bool zero) {
        if (zero) {
            return 0.0;
        }
        if (yy > ax) {
            v = 0.5 * kPi - v;
        }
        return x < 0.0 ? kPi - v : v;
    };
    a0 = octant(a[0], y, ax0, x0, zero0), a1 = octant(a[1], y, ax1, x1, zero1);
}

template <class Atan2Pair>
double tclipWith(double c, double A, Atan2Pair atan2Pair)
{
    if (std::isnan(c) || std::isnan(A)) {
        return 0.0;
    }
    c = std::clamp(c, -1.0, 1.0);
    A = std::clamp(A, 0.0, 1.0);
    if (A > 0.5) {
        // The occluded set's complement is the cone about -d with A' = 1 - A (exact in floating point
        // for A in [1/2, 1]); the whole hemisphere integrates to 1. The cap form needs alpha <= pi/2.
        return std::clamp(1.0 - tclipCap(-c, 1.0 - A, atan2Pair), 0.0, 1.0);
    }
    return tclipCap(c, A, atan2Pair);
}

void checkTableSize(int size, const char* who)
{
    // 16384^2 floats is 1 GiB: anything larger is a mistake, and size*size must not overflow.
    if (size < 2 || size > 16384) {
        throw std::invalid_argument(std::string(who) + ": table size must be in [2, 16384], got " +
                                    std::to_string(size));
    }
}

// The axes of the table (texel centres on the end points, see tclip.h).
double tableC(int i, int size) { return -1.0 + 2.0 * i / (size - 1); }
double tableA(int j, int size) { return static_cast<double>(j) / (size - 1); }

}  // namespace

double tclip(double c, double A) { return tclipWith(c, A, libmAtan2Pair); }

// A lambda, not the function pointer: its own instantiation of tclipWith, into which the pair inlines.
double tclipFast(double c, double A) {
  return tclipWith(c, A, [](double y, double x0, double x1, double& a0, double& a1) { polyAtan2Pair(y, x0, x1, a0, a1); });
}

float tclipf(float c, float A)
{
    return static_cast<float>(tclip(static_cast<double>(c), static_cast<double>(A)));
}

// ---------------------------------------------------------------------------------------------------
// Numeric method

TclipNumeric::TclipNumeric(int points) : points_(points)
{
    if (points < 1) {
        throw std::invalid_argument("TclipNumeric: points must be >= 1, got " + std::to_string(points));
    }
    // Spherical Fibonacci lattice (e.g. Marques et al. 2013, "Spherical Fibonacci point sets for
    // illumination integrals"): z_i = 1 - (2i+1)/N, phi_i = i * golden angle. Equal-area rows in z, so
    // the points are uniform in solid angle; only z > 0 can contribute.
    const double goldenAngle = kPi * (3.0 - std::sqrt(5.0));
    x_.reserve(points / 2 + 1);
    z_.reserve(points / 2 + 1);
    for (int i = 0; i < points; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / points;
        if (z <= 0.0) {
            break;  // z decreases with i
        }
        const double phi = std::fmod(i * goldenAngle, 2.0 * kPi);
        x_.push_back(std::sqrt((1.0 - z) * (1.0 + z)) * std::cos(phi));
        z_.push_back(z);
    }
}

double TclipNumeric::operator()(double c, double A) const
{
    if (std::isnan(c) || std::isnan(A)) {
        return 0.0;
    }
    c = std::clamp(c, -1.0, 1.0);
    A = std::clamp(A, 0.0, 1.0);
    if (A <= 0.0) {
        return 0.0;  // an empty cone; a lattice point exactly on d has measure zero
    }
    const double sb = std::sqrt((1.0 - c) * (1.0 + c));
    const double cosAlpha = 1.0 - 2.0 * A;  // w inside the cone <=> w.d >= cos alpha (thesis: acos(w.d) < alpha)
    double sum = 0.0;
    for (size_t k = 0; k < z_.size(); ++k) {
        if (A >= 1.0 || x_[k] * sb + z_[k] * c >= cosAlpha) {
            sum += z_[k];
        }
    }
    return std::clamp(4.0 * sum / points_, 0.0, 1.0);
}

std::vector<float> TclipNumeric::table(int size) const
{
    checkTableSize(size, "TclipNumeric::table");
    std::vector<float> table(static_cast<size_t>(size) * size);
    const size_t m = z_.size();
    parallelFor({}, size_t(size), 1, [&](size_t columnBegin, size_t columnEnd) {
        std::vector<std::pair<double, double>> keyed(m);  // (w.d, n.w) of each point above the plane
        std::vector<double> prefix(m + 1);
        for (int i = int(columnBegin); i < int(columnEnd); ++i) {
            const double c = tableC(i, size);
            const double sb = std::sqrt((1.0 - c) * (1.0 + c));
            for (size_t k = 0; k < m; ++k) {
                keyed[k] = {x_[k] * sb + z_[k] * c, z_[k]};
            }
            // Sort by w.d, largest first: the points inside a cone of any aperture are then a prefix.
            // Ties are broken by n.w so the order, and the sums, do not depend on the sort's stability.
            std::sort(keyed.begin(), keyed.end(), std::greater<>());
            prefix[0] = 0.0;
            for (size_t k = 0; k < m; ++k) {
                prefix[k + 1] = prefix[k] + keyed[k].second;
            }
            for (int j = 0; j < size; ++j) {
                const double A = tableA(j, size);
                size_t inside = 0;
                if (A >= 1.0) {
                    inside = m;
                } else if (A > 0.0) {
                    const double cosAlpha = 1.0 - 2.0 * A;
                    inside = static_cast<size_t>(
                        std::partition_point(keyed.begin(), keyed.end(),
                                             [&](const auto& p) { return p.first >= cosAlpha; }) -
                        keyed.begin());
                }
                const double t = std::clamp(4.0 * prefix[inside] / points_, 0.0, 1.0);
                table[static_cast<size_t>(j) * size + i] = static_cast<float>(t);
            }
        }
    });
    return table;
}

// ---------------------------------------------------------------------------------------------------
// Table

std::vector<float> tclipTable(int size, TclipMethod method, int points)
{
    checkTableSize(size, "tclipTable");
    if (method == TclipMethod::Numeric) {
        return TclipNumeric(points).table(size);
    }
    std::vector<float> table(static_cast<size_t>(size) * size);
    for (int j = 0; j < size; ++j) {
        for (int i = 0; i < size; ++i) {
            table[static_cast<size_t>(j) * size + i] =
                static_cast<float>(tclip(tableC(i, size), tableA(j, size)));
        }
    }
    return table;
}

double tclipTableBilinear(const std::vector<float>& table, int size, double c, double A)
{
    checkTableSize(size, "tclipTableBilinear");
    if (table.size() != static_cast<size_t>(size) * size) {
        throw std::invalid_argument("tclipTableBilinear: table holds " + std::to_string(table.size()) +
                                    " values, expected " + std::to_string(size) + "^2");
    }
    if (std::isnan(c) || std::isnan(A)) {
        return 0.0;
    }
    // Texel coordinates in which texel centres are the integers 0..size-1 (the sampler's s*size - 0.5),
    // clamped to the edge texels (CLAMP_TO_EDGE).
    const double last = size - 1;
    const double u = std::clamp((c + 1.0) * 0.5 * last, 0.0, last);
    const double v = std::clamp(A * last, 0.0, last);
    const int i0 = std::min(static_cast<int>(u), size - 2);
    const int j0 = std::min(static_cast<int>(v), size - 2);
    const double fu = u - i0;
    const double fv = v - j0;
    auto at = [&](int i, int j) { return static_cast<double>(table[static_cast<size_t>(j) * size + i]); };
    const double bottom = at(i0, j0) + fu * (at(i0 + 1, j0) - at(i0, j0));
    const double top = at(i0, j0 + 1) + fu * (at(i0 + 1, j0 + 1) - at(i0, j0 + 1));
    return bottom + fv * (top - bottom);
}

double tclipTableMaxError(const std::vector<float>& table, int size, int probesPerCell)
{
    checkTableSize(size, "tclipTableMaxError");
    if (probesPerCell < 1) {
        throw std::invalid_argument("tclipTableMaxError: probesPerCell must be >= 1");
    }
    const int lines = (size - 1) * probesPerCell + 1;  // probe lines per axis, cell edges included
    std::vector<double> rowMax(lines, 0.0);
    parallelFor({}, size_t(lines), 1, [&](size_t rowBegin, size_t rowEnd) {
        for (int b = int(rowBegin); b < int(rowEnd); ++b) {
            const double A = static_cast<double>(b) / (lines - 1);
            double worst = 0.0;
            auto probe = [&](double c) {
                if (c >= -1.0 && c <= 1.0) {
                    worst = std::max(worst, std::fabs(tclipTableBilinear(table, size, c, A) - tclip(c, A)));
                }
            };
            for (int a = 0; a < lines; ++a) {
                probe(-1.0 + 2.0 * a / (lines - 1));
            }
            // The kink of T_clip along the horizon band's edges, on it and a hair to either side.
            const double sa = std::sqrt(4.0 * A * (1.0 - A));
            for (double edge : {-sa, sa}) {
                probe(edge);
                probe(std::nextafter(edge, -2.0));
                probe(std::nextafter(edge, 2.0));
            }
            rowMax[b] = worst;
        }
    });
    return *std::max_element(rowMax.begin(), rowMax.end());
}

double tclipNumericMaxError(int points, int size)
{
    const std::vector<float> table = TclipNumeric(points).table(size);
    double worst = 0.0;
    for (int j = 0; j < size; ++j) {
        for (int i = 0; i < size; ++i) {
            const double e = std::fabs(table[static_cast<size_t>(j) * size + i] -
                                       tclip(tableC(i, size), tableA(j, size)));
            worst = std::max(worst, e);
        }
    }
    return worst;
}

}  // namespace aobake
