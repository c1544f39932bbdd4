// Tests of T_clip (bake/tclip.h): the closed form against an independent quadrature, the identities of
// DESIGN.md section 2, range safety for every float input, monotonicity, the thesis's numeric method and
// the engine table.
#include "bake/runtime/tclip.h"
#include "bake/runtime/float_lanes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace aobake {
namespace {

constexpr double kPi = std::numbers::pi;

// Gauss-Legendre nodes and weights on [0, 1] (Newton on P_n from the Chebyshev-like first guess).
struct GaussLegendre {
    std::vector<double> x, w;
    explicit GaussLegendre(int n)
    {
        x.resize(n);
        w.resize(n);
        for (int i = 0; i < n; ++i) {
            double t = std::cos(kPi * (i + 0.75) / (n + 0.5));
            double dp = 1.0;
            for (int iter = 0; iter < 100; ++iter) {
                double p0 = 1.0, p1 = t;
                for (int k = 2; k <= n; ++k) {
                    const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n * (t * p1 - p0) / (t * t - 1.0);
                const double step = p1 / dp;
                t -= step;
                if (std::fabs(step) < 1e-16) {
                    break;
                }
            }
            x[i] = 0.5 * (1.0 - t);
            w[i] = 1.0 / ((1.0 - t * t) * dp * dp);  // 2/((1-t^2) P'^2), halved for [0, 1]
        }
    }
};

// Integral of f over [a, b] with the substitution t = a + (b-a)(1 - cos(pi s))/2, which turns the
// square-root behaviour of the integrands below at the ends of each piece into a smooth one, then
// Gauss-Legendre in s.
template <class F>
double integratePiece(const GaussLegendre& gl, double a, double b, F&& f)
{
    double sum = 0.0;
    for (size_t k = 0; k < gl.x.size(); ++k) {
        const double s = gl.x[k];
        const double t = a + (b - a) * 0.5 * (1.0 - std::cos(kPi * s));
        const double dt = (b - a) * 0.5 * kPi * std::sin(kPi * s);
        sum += gl.w[k] * f(t) * dt;
    }
    return sum;
}

// Reference T_clip by quadrature over the hemisphere in spherical coordinates about n (theta from n,
// phi about n, d at phi = 0): T = (1/pi) int_0^{pi/2} cos(theta) sin(theta) Phi(theta) dtheta, where
// Phi(theta) is the length of the phi-interval inside the cone, done analytically:
// w.d = sin(beta) sin(theta) cos(phi) + cos(beta) cos(theta) >= cos(alpha)
//   <=> cos(phi) >= k = (cos alpha - c cos theta)/(sin beta sin theta),  Phi = 2 acos(clamp(k)).
// For narrow cones k is within rounding of ±1 and acos(k) would lose half the digits, so the two margins
// come in product form from theta, beta, alpha:
//   (1 - k) sin(beta) sin(theta) = cos(theta - beta) - cos(alpha) = 2 sin((alpha+theta-beta)/2) sin((alpha-theta+beta)/2)
//   (1 + k) sin(beta) sin(theta) = cos(alpha) - cos(theta + beta) = 2 sin((theta+beta+alpha)/2) sin((theta+beta-alpha)/2)
// and acos(k) = 2 atan2(sqrt(1 - k), sqrt(1 + k)).
// Phi has square-root kinks where k = ±1, i.e. where the cone's boundary meets phi = 0 (|theta - beta| =
// alpha) or phi = pi (theta + beta = alpha, or 2 pi - theta - beta = alpha); the integral is split there.
// It shares nothing with the closed form but the definition.
double quadratureT(double c, double A, int order = 64)  // order: 64 or 128 Gauss-Legendre nodes per piece
{
    static const GaussLegendre gl64(64), gl128(128);
    const GaussLegendre& gl = order == 128 ? gl128 : gl64;
    if (A <= 0.0) {
        return 0.0;
    }
    const double sb = std::sqrt((1.0 - c) * (1.0 + c));
    const double beta = std::atan2(sb, c);
    const double alpha = 2.0 * std::asin(std::sqrt(A));  // precise for small A, unlike acos(1 - 2A)
    auto integrand = [&](double theta) {
        const double below = 2.0 * std::sin(0.5 * (alpha + theta - beta)) * std::sin(0.5 * (alpha - theta + beta));
        const double above = 2.0 * std::sin(0.5 * (theta + beta + alpha)) * std::sin(0.5 * (theta + beta - alpha));
        double phi;
        if (above <= 0.0) {
            phi = 2.0 * kPi;  // k <= -1: the whole circle of this theta is inside the cone
        } else if (below <= 0.0) {
            phi = 0.0;  // k >= 1: none of it
        } else {
            phi = 4.0 * std::atan2(std::sqrt(below), std::sqrt(above));
        }
        return std::cos(theta) * std::sin(theta) * phi / kPi;
    };
    std::vector<double> cuts = {0.0, kPi / 2};
    for (double t : {beta - alpha, beta + alpha, alpha - beta, 2.0 * kPi - alpha - beta}) {
        if (t > 0.0 && t < kPi / 2) {
            cuts.push_back(t);
        }
    }
    std::sort(cuts.begin(), cuts.end());
    double sum = 0.0;
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        if (cuts[k + 1] > cuts[k]) {
            sum += integratePiece(gl, cuts[k], cuts[k + 1], integrand);
        }
    }
    return sum;
}

double sinAlpha(double A) { return std::sqrt(4.0 * A * (1.0 - A)); }

// c values worth testing at one A: the named ones, a regular grid, and the horizon band's edges.
std::vector<double> sweepC(double A, int grid)
{
    std::vector<double> cs = {-1.0, -1.0 + 1e-12, -0.5, 0.0, 0.5, 1.0 - 1e-12, 1.0};
    for (int i = 0; i <= grid; ++i) {
        cs.push_back(-1.0 + 2.0 * i / grid);
    }
    const double sa = sinAlpha(A);
    for (double e : {-sa, sa}) {
        for (double f : {1.0 - 1e-6, 1.0 - 1e-12, 1.0, 1.0 + 1e-12, 1.0 + 1e-6}) {
            const double c = e * f;
            if (c >= -1.0 && c <= 1.0) {
                cs.push_back(c);
            }
        }
    }
    return cs;
}

std::vector<double> sweepA(int grid)
{
    std::vector<double> as = {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 0.01, 0.25, 0.5 - 1e-9, 0.5, 0.5 + 1e-9, 0.75,
                              0.99, 1.0 - 1e-4, 1.0 - 1e-9, 1.0};
    for (int j = 0; j <= grid; ++j) {
        as.push_back(static_cast<double>(j) / grid);
    }
    return as;
}

TEST(Tclip, QuadratureConverged)
{
    // The reference must be far more accurate than the 1e-6 it checks: orders 64 and 128 agree.
    double worst = 0.0;
    for (double A : {1e-9, 1e-4, 0.1, 0.3, 0.5, 0.7, 0.999}) {
        for (double c : sweepC(A, 10)) {
            worst = std::max(worst, std::fabs(quadratureT(c, A, 64) - quadratureT(c, A, 128)));
        }
    }
    std::printf("quadrature: |order 64 - order 128| max = %.3g\n", worst);
    EXPECT_LT(worst, 1e-10);
}

TEST(Tclip, ClosedFormMatchesQuadrature)
{
    double worst = 0.0, worstC = 0.0, worstA = 0.0;
    int count = 0;
    for (double A : sweepA(40)) {
        for (double c : sweepC(A, 80)) {
            const double e = std::fabs(tclip(c, A) - quadratureT(c, A));
            ++count;
            if (e > worst) {
                worst = e;
                worstC = c;
                worstA = A;
            }
        }
    }
    std::printf("closed form vs quadrature: %d points, max |error| = %.3g at c = %.17g, A = %.17g\n", count,
                worst, worstC, worstA);
    // Measured 8.9e-16 (a few ulps of values up to 1); the README claims 1e-15 agreement.
    EXPECT_LT(worst, 1e-15);
}

TEST(Tclip, FastFormMatchesLibmForm)
{
    // tclipFast (polynomial atan2, the compositor's) against tclip (libm's atan2): a dense sweep of the
    // band and the rest, the band edges, narrow cones, A near 1/2 and the complement, NaN and clamps.
    double worst = 0.0, worstC = 0.0, worstA = 0.0;
    int count = 0;
    auto check = [&](double c, double A) {
        const double e = std::fabs(tclipFast(c, A) - tclip(c, A));
        ++count;
        if (e > worst) worst = e, worstC = c, worstA = A;
    };
    for (int j = 0; j <= 2000; ++j) {
        for (int i = 0; i <= 2000; ++i) check(-1.0 + 2.0 * i / 2000, double(j) / 2000);
    }
    for (double A : sweepA(40)) {
        for (double c : sweepC(A, 80)) check(c, A), check(c, 1.0 - A);
    }
    for (double A : {1e-15, 1e-12, 1e-9, 1e-6, 0.5 - 1e-12, 0.5, 0.5 + 1e-12}) {
        const double sa = sinAlpha(std::min(A, 1.0 - A));
        for (double f : {-1.0, -0.999999, -0.5, 0.0, 0.5, 0.999999, 1.0}) check(f * sa, A), check(-f * sa, A);
    }
    std::printf("fast vs libm form: %d points, max |difference| = %.3g at c = %.17g, A = %.17g\n", count, worst,
                worstC, worstA);
    // Two arc tangents within 6.4e-13 each (the fit's error), weighted by at most (1 + c s2)/pi < 0.64,
    // plus rounding: 1e-12. Measured 3.4e-13.
    EXPECT_LT(worst, 1e-12);
    EXPECT_EQ(tclipFast(std::numeric_limits<double>::quiet_NaN(), 0.3), 0.0);
    EXPECT_EQ(tclipFast(0.3, std::numeric_limits<double>::quiet_NaN()), 0.0);
    EXPECT_EQ(tclipFast(2.0, 0.3), tclip(1.0, 0.3));
    EXPECT_EQ(tclipFast(0.2, 1.5), 1.0);
    EXPECT_EQ(tclipFast(0.2, -0.5), 0.0);
    EXPECT_NEAR(tclipFast(0.0, 0.5), 0.5, 1e-12);
}

TEST(Tclip, SmallConesKeepRelativePrecision)
{
    // In the band of a narrow cone T ~ sin^3 alpha while the textbook form's terms are ~ sin alpha: it
    // keeps only about 1e-16/s2 of relative precision (1e-5 at A = 1e-12, and 0 instead of 2e-23 near the
    // lower edge). The rearranged form must track the quadrature in relative terms. The reference itself
    // places the cone's edge to about 1e-16 rad in theta, i.e. to a relative 1e-16/(sin alpha (1 - |f|))
    // of the edge distance, and T grows like that distance^(5/2) near the lower edge: hence the tolerance.
    double worst = 0.0;
    for (double A : {1e-15, 1e-12, 1e-9, 1e-6}) {
        const double sa = sinAlpha(A);
        for (double f : {-0.99, -0.9, -0.5, 0.0, 0.5, 0.9, 0.999999}) {
            const double c = f * sa;
            const double ref = quadratureT(c, A, 128);
            const double relTol = 1e-10 + 10.0 * 1e-16 / (sa * (1.0 - std::fabs(f)));
            worst = std::max(worst, std::fabs(tclip(c, A) - ref) / ref);
            EXPECT_NEAR(tclip(c, A), ref, relTol * ref) << "c = " << c << ", A = " << A;
        }
    }
    std::printf("small cones: max relative |closed - quadrature| = %.3g\n", worst);
}

TEST(Tclip, Identities)
{
    for (int j = 0; j <= 1000; ++j) {
        const double A = 0.5 * j / 1000;
        EXPECT_NEAR(tclip(1.0, A), 4.0 * A * (1.0 - A), 1e-15) << "A = " << A;
    }
    EXPECT_NEAR(tclip(0.0, 0.5), 0.5, 1e-15);
    for (int i = 0; i <= 1000; ++i) {
        const double c = -1.0 + 2.0 * i / 1000;
        EXPECT_NEAR(tclip(c, 0.5), 0.5 * (1.0 + c), 1e-15) << "c = " << c;
    }
    EXPECT_EQ(tclip(0.3, 0.0), 0.0);
    EXPECT_EQ(tclip(-0.3, 1.0), 1.0);
    EXPECT_EQ(tclip(-1.0, 0.4), 0.0);  // a cone entirely below the horizon
}

TEST(Tclip, AverageOverNormalsIsA)
{
    // For a uniformly random normal, c = n.d is uniform in [-1, 1]; the average of T is then the
    // cosine-weighted average of the occluded set over all orientations, which is A. Integrated piecewise
    // (the kinks at c = ±sin alpha are cuts).
    const GaussLegendre gl(64);
    double worst = 0.0;
    for (double A : sweepA(50)) {
        const double sa = sinAlpha(A);
        std::vector<double> cuts = {-1.0, 1.0};
        if (sa > 0.0 && sa < 1.0) {
            cuts.insert(cuts.begin() + 1, {-sa, sa});
        }
        double sum = 0.0;
        for (size_t k = 0; k + 1 < cuts.size(); ++k) {
            sum += integratePiece(gl, cuts[k], cuts[k + 1], [&](double c) { return tclip(c, A); });
        }
        worst = std::max(worst, std::fabs(0.5 * sum - A));
        EXPECT_NEAR(0.5 * sum, A, 1e-7) << "A = " << A;
    }
    std::printf("average over normals: max |mean - A| = %.3g\n", worst);
}

TEST(Tclip, Complement)
{
    for (double A : sweepA(40)) {
        for (double c : sweepC(A, 40)) {
            EXPECT_NEAR(tclip(c, A), 1.0 - tclip(-c, 1.0 - A), 1e-14) << "c = " << c << ", A = " << A;
        }
    }
}

TEST(Tclip, ContinuousAtBandEdgesAndHalf)
{
    // Slope bounds, so a jump larger than slope * step is a discontinuity. Near the band edges T is C^1
    // with slope s2 <= 1 (outside) or 0: the clipped part grows faster than linearly. In A:
    // dT/dalpha <= (1/pi) * (boundary length 2 pi sin alpha) * max(n.w) and dalpha/dA = 2/sin alpha, so
    // |dT/dA| <= 4.
    for (int j = 1; j < 200; ++j) {
        const double A = static_cast<double>(j) / 200;
        const double sa = sinAlpha(A);
        for (double e : {-sa, sa}) {
            for (double h : {1e-12, 1e-9, 1e-6}) {
                const double lo = tclip(e - h, A), at = tclip(e, A), hi = tclip(e + h, A);
                EXPECT_LE(std::fabs(hi - lo), 2.0 * h + 1e-14) << "A = " << A << " edge " << e;
                EXPECT_LE(std::fabs(at - lo), h + 1e-14) << "A = " << A << " edge " << e;
            }
            // The band value meets the outside value on the edge: s2 max(c, 0), or its complement
            // 1 - s2 max(-c, 0) for a cone wider than a hemisphere.
            const double outside = A <= 0.5 ? sa * sa * std::max(e, 0.0) : 1.0 - sa * sa * std::max(-e, 0.0);
            EXPECT_NEAR(tclip(std::nextafter(e, 0.0), A), outside, 1e-14) << "A = " << A << " edge " << e;
        }
    }
    for (int i = 0; i <= 200; ++i) {
        const double c = -1.0 + 2.0 * i / 200;
        for (double h : {1e-12, 1e-9, 1e-6}) {
            EXPECT_LE(std::fabs(tclip(c, 0.5 + h) - tclip(c, 0.5 - h)), 8.0 * h + 1e-14) << "c = " << c;
        }
        EXPECT_NEAR(tclip(c, std::nextafter(0.5, 0.0)), tclip(c, 0.5), 1e-14);
        EXPECT_NEAR(tclip(c, std::nextafter(0.5, 1.0)), tclip(c, 0.5), 1e-14);
    }
}

TEST(Tclip, ClampsAndNaN)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(tclip(nan, 0.3), 0.0);
    EXPECT_EQ(tclip(0.3, nan), 0.0);
    EXPECT_EQ(tclip(nan, nan), 0.0);
    EXPECT_EQ(tclipf(std::numeric_limits<float>::quiet_NaN(), 0.3f), 0.0f);
    EXPECT_EQ(tclip(1.0 + 1e-7, 0.3), tclip(1.0, 0.3));
    EXPECT_EQ(tclip(-1.0 - 1e-7, 0.7), tclip(-1.0, 0.7));
    EXPECT_EQ(tclip(inf, 0.3), tclip(1.0, 0.3));
    EXPECT_EQ(tclip(-inf, 0.7), tclip(-1.0, 0.7));
    EXPECT_EQ(tclip(0.2, -1e-7), 0.0);
    EXPECT_EQ(tclip(0.2, 1.0 + 1e-7), 1.0);
    EXPECT_EQ(tclip(0.2, inf), 1.0);
    EXPECT_EQ(tclip(0.2, -inf), 0.0);
    EXPECT_EQ(tclip(-0.0, 0.5), 0.5);
}

TEST(Tclip, FiniteAndInRangeForEveryFloat)
{
    // Float bit patterns: a stride through all 2^32 (both signs, denormals, huge values, inf, NaN
    // payloads) plus the edges themselves and their neighbours.
    std::vector<float> values;
    for (uint64_t bits = 0; bits < (uint64_t{1} << 32); bits += 1048573) {  // prime stride, ~4096 values
        values.push_back(std::bit_cast<float>(static_cast<uint32_t>(bits)));
    }
    const float inf = std::numeric_limits<float>::infinity();
    for (float v : {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, std::numeric_limits<float>::denorm_min(),
                    -std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min(),
                    std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), inf, -inf,
                    std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::quiet_NaN(),
                    std::numeric_limits<float>::signaling_NaN()}) {
        values.push_back(v);
        values.push_back(std::nextafter(v, inf));
        values.push_back(std::nextafter(v, -inf));
    }
    long bad = 0, total = 0;
    for (float c : values) {
        for (float A : values) {
            const float t = tclipf(c, A);
            ++total;
            if (!(std::isfinite(t) && t >= 0.0f && t <= 1.0f)) {
                if (bad++ == 0) {
                    ADD_FAILURE() << "tclipf(" << c << ", " << A << ") = " << t;
                }
            }
        }
    }
    EXPECT_EQ(bad, 0) << "of " << total;
    // Denser one-dimensional sweeps through the bit patterns with the other input at typical values.
    for (uint64_t bits = 0; bits < (uint64_t{1} << 32); bits += 4099) {
        const float v = std::bit_cast<float>(static_cast<uint32_t>(bits));
        for (float other : {-0.7f, 0.0f, 0.3f, 0.5f, 1.0f}) {
            for (float t : {tclipf(v, std::fabs(other)), tclipf(other, v)}) {
                if (!(std::isfinite(t) && t >= 0.0f && t <= 1.0f)) {
                    ADD_FAILURE() << "bits " << bits << " other " << other << " -> " << t;
                    return;
                }
            }
        }
    }
}

TEST(Tclip, MonotoneInAAndC)
{
    // More of the sphere occluded never occludes less of the hemisphere; a cone turned towards the normal
    // never occludes less (both zonal profiles decrease with angle).
    std::vector<double> as;
    for (int j = 0; j <= 4000; ++j) {
        as.push_back(static_cast<double>(j) / 4000);
    }
    for (double a : {1e-12, 1e-9, 0.5 - 1e-9, 0.5, 0.5 + 1e-9, 1.0 - 1e-9}) {
        as.push_back(a);
    }
    std::sort(as.begin(), as.end());
    long violations = 0;
    for (int i = 0; i <= 200; ++i) {
        const double c = -1.0 + 2.0 * i / 200;
        for (size_t k = 1; k < as.size(); ++k) {
            if (tclip(c, as[k]) < tclip(c, as[k - 1]) - 1e-12) {
                if (violations++ == 0) {
                    ADD_FAILURE() << "decreasing in A at c = " << c << ", A = " << as[k];
                }
            }
        }
    }
    for (int j = 0; j <= 200; ++j) {
        const double A = static_cast<double>(j) / 200;
        std::vector<double> cs = sweepC(A, 2000);
        std::sort(cs.begin(), cs.end());
        for (size_t k = 1; k < cs.size(); ++k) {
            if (tclip(cs[k], A) < tclip(cs[k - 1], A) - 1e-12) {
                if (violations++ == 0) {
                    ADD_FAILURE() << "decreasing in c at c = " << cs[k] << ", A = " << A;
                }
            }
        }
    }
    EXPECT_EQ(violations, 0);
}

TEST(TclipNumeric, ConvergesToClosedForm)
{
    std::vector<double> errors;
    for (int n : {256, 1024, 4096, 16384, 65536}) {
        const auto start = std::chrono::steady_clock::now();
        const double e = tclipNumericMaxError(n, 64);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("numeric T_clip: %6d points, 64x64 table, max |error| = %.3g, %.3f s\n", n, e, seconds);
        errors.push_back(e);
    }
    for (size_t k = 1; k < errors.size(); ++k) {
        EXPECT_LT(errors[k], errors[k - 1]) << "step " << k;
    }
    EXPECT_LT(errors.back(), errors.front() / 20);  // measured 3.35e-2 -> 6.3e-4, about N^-0.7
    EXPECT_LT(errors.back(), 1e-2);
}

TEST(TclipNumeric, EdgesAndTableAgreeWithPointEvaluation)
{
    const TclipNumeric numeric(4096);
    EXPECT_EQ(numeric.points(), 4096);
    for (double c : {-1.0, -0.3, 0.0, 0.6, 1.0}) {
        EXPECT_EQ(numeric(c, 0.0), 0.0);
        EXPECT_NEAR(numeric(c, 1.0), 1.0, 1e-15);  // even N: the upper half's z sum to N/4
    }
    EXPECT_EQ(numeric(std::numeric_limits<double>::quiet_NaN(), 0.5), 0.0);
    const int size = 17;
    const std::vector<float> table = numeric.table(size);
    ASSERT_EQ(table.size(), static_cast<size_t>(size * size));
    for (int j = 0; j < size; ++j) {
        for (int i = 0; i < size; ++i) {
            const double c = -1.0 + 2.0 * i / (size - 1), A = static_cast<double>(j) / (size - 1);
            EXPECT_NEAR(table[j * size + i], numeric(c, A), 1e-6) << "i = " << i << ", j = " << j;
        }
    }
    EXPECT_THROW(TclipNumeric(0), std::invalid_argument);
}

TEST(TclipTable, TexelCentresOnEndPoints)
{
    const int size = 64;
    const std::vector<float> table = tclipTable(size);
    ASSERT_EQ(table.size(), static_cast<size_t>(size * size));
    for (int j = 0; j < size; ++j) {
        const double A = static_cast<double>(j) / (size - 1);
        EXPECT_NEAR(table[j * size + 0], quadratureT(-1.0, A), 6.0e-8);
        EXPECT_NEAR(table[j * size + size - 1], quadratureT(1.0, A), 6.0e-8);
        for (int i = 0; i < size; ++i) {
            const double c = -1.0 + 2.0 * i / (size - 1);
            // Against the independent quadrature (not the closed form that built the table): a float
            // texel is within half an ulp of T (<= 6e-8) plus the quadrature's 1e-15.
            EXPECT_NEAR(table[j * size + i], quadratureT(c, A), 6.0e-8) << "c = " << c << ", A = " << A;
            EXPECT_NEAR(tclipTableBilinear(table, size, c, A), table[j * size + i], 1e-15);
        }
    }
    EXPECT_EQ(table[0], 0.0f);                           // c = -1, A = 0
    EXPECT_EQ(table[size - 1], 0.0f);                    // c = 1, A = 0
    EXPECT_EQ(table[(size - 1) * size], 1.0f);           // c = -1, A = 1
    EXPECT_EQ(table[(size - 1) * size + size - 1], 1.0f);
    // Clamp-to-edge outside the square, NaN -> 0.
    EXPECT_EQ(tclipTableBilinear(table, size, -3.0, 0.5), tclipTableBilinear(table, size, -1.0, 0.5));
    EXPECT_EQ(tclipTableBilinear(table, size, 0.2, 7.0), tclipTableBilinear(table, size, 0.2, 1.0));
    EXPECT_EQ(tclipTableBilinear(table, size, std::nan(""), 0.5), 0.0);
    EXPECT_THROW(tclipTable(1), std::invalid_argument);
    EXPECT_THROW(tclipTableBilinear(table, 32, 0.0, 0.0), std::invalid_argument);
}

TEST(TclipTable, BilinearErrorOf64x64)
{
    const std::vector<float> closed = tclipTable(64);
    const double e = tclipTableMaxError(closed, 64, 16);
    std::printf("64x64 closed-form table: bilinear max |error| = %.4g\n", e);
    EXPECT_TRUE(std::isfinite(e));
    // Measured 1.359e-3 (and 1.36e-3 with 48 probes per cell). The worst cells are the corners c = ±1,
    // A = 1/2, where the band edge c = ±sin alpha runs tangent to c = ±1: there T behaves like a function
    // of sqrt(1 + c) (resp. sqrt(1 - c)), which bilinear filtering in c resolves only to first order, so
    // this error halves, not quarters, when the table size doubles. Away from those corners the 64x64
    // error is about 5e-4 (small A near c = 0), and its RMS over the square about 1e-4.
    EXPECT_LT(e, 1.5e-3);
    // Denser probing finds no worse error: the probe density is enough.
    const double dense = tclipTableMaxError(closed, 64, 48);
    std::printf("64x64 closed-form table: bilinear max |error| with 48 probes per cell = %.4g\n", dense);
    EXPECT_LT(dense, 1.02 * e);
    const std::vector<float> numeric = tclipTable(64, TclipMethod::Numeric, 65536);
    std::printf("64x64 numeric table (65536 points): bilinear max |error| = %.4g\n",
                tclipTableMaxError(numeric, 64, 16));
    for (int size : {16, 32, 128, 256}) {
        std::printf("%dx%d closed-form table: bilinear max |error| = %.4g\n", size, size,
                    tclipTableMaxError(tclipTable(size), size, 16));
    }
}

}  // namespace
}  // namespace aobake

TEST(Tclip, DoubleLanesAgreeBitForBit) {
  using aobake::DoubleLanes, aobake::DoubleLanesScalar;
  // The two lanes tclipFast's arc tangents use (vector extensions here) and the plain struct other
  // compilers get: the operations of its polynomial (a quotient, products and sums with scalar
  // coefficients, Estrin's tree) over random values give the same bits in both lanes.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.01, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const double a0 = U(rng), a1 = U(rng), b0 = U(rng), b1 = U(rng), c0 = U(rng) - 0.5, c1 = U(rng) - 0.5;
    auto chain = [&](auto t) {
      using L = decltype(t);
      const L s = t * t, s2 = s * s, p0 = c0 + c1 * s, p1 = c1 + c0 * s;
      return t * ((p0 + p1 * s2) + (c0 + c1 * s2) * (s2 * s2));
    };
    const DoubleLanes v = chain(DoubleLanes{a0, a1} / DoubleLanes{b0 + a0, b1 + a1});
    const DoubleLanesScalar w = chain(DoubleLanesScalar{{a0, a1}} / DoubleLanesScalar{{b0 + a0, b1 + a1}});
    for (int l = 0; l < 2; ++l)
      ASSERT_EQ(std::bit_cast<uint64_t>(double(v[l])), std::bit_cast<uint64_t>(w[l])) << "lane " << l << ", case " << k;
  }
}
