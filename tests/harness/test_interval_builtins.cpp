// The interval built-ins of normal, noise, transform and the path-tracing sampling
// (reference/numerics/interval.h): each precision.md rule on hand-worked cases, and a property test
// that the exact value and float evaluations in several orders lie inside the allowed set
// while values just beyond a rule's bound lie outside it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "reference/numerics/math.h"

namespace sc {
namespace {

using V2 = glm::vec<2, Interval, glm::defaultp>;
using V3 = glm::vec<3, Interval, glm::defaultp>;
using F3 = glm::vec<3, float, glm::defaultp>;
using L3 = glm::vec<3, long double, glm::defaultp>;

AllowedFloats allowed(const Interval& x) { return allowed_floats(x); }
bool contains(const AllowedFloats& a, float x) { return a.any || (x >= a.first && x <= a.last); }
bool contains(const Interval& x, float f) { return contains(allowed(x), f); }
V3 iv(F3 v) { return V3(Interval(v.x), Interval(v.y), Interval(v.z)); }
L3 ld(F3 v) { return L3(v.x, v.y, v.z); }

TEST(IntervalBuiltins, FloorIsExact) {
  auto a = allowed(math::floor(Interval(2.5)));
  EXPECT_EQ(a.first, 2.0f);
  EXPECT_EQ(a.last, 2.0f);
  a = allowed(math::floor(Interval(-0.5)));
  EXPECT_EQ(a.first, -1.0f);
  EXPECT_EQ(a.last, -1.0f);
  a = allowed(math::floor(Interval::range(1.5, 3.25, 2)));
  EXPECT_EQ(a.first, 1.0f);
  EXPECT_EQ(a.last, 3.0f);
}

// The long-double floor of the reference values (math::detail::floor_long_double, which
// avoids floorl's rounding-mode switch) is floorl, bit for bit: signs of zero, halves, the
// ends of the 2^63 shortcut, values that are integers already, non-finite values, and random
// bit patterns of every exponent.
TEST(ReferenceFloor, LongDoubleFloorIsFloorlBitForBit) {
  const auto same = [](long double x) {
    const long double a = math::floor(x), b = std::floor(x);
    if (std::isnan(b)) return std::isnan(a);
    return a == b && std::signbit(a) == std::signbit(b);
  };
  const long double two63 = 9223372036854775808.0L, inf = std::numeric_limits<long double>::infinity();
  for (long double x : {0.0L, -0.0L, 0.5L, -0.5L, 1.0L, -1.0L, 1.5L, -1.5L, 2.5L, -2.5L, 0.9999999999L,
                        -0.9999999999L, 1e-4000L, -1e-4000L, two63, -two63, two63 - 1, -(two63 - 1),
                        two63 / 2 + 0.5L, -(two63 / 2 + 0.5L), two63 * 4, -two63 * 4, 12345.678L, -12345.678L, inf,
                        -inf, std::numeric_limits<long double>::quiet_NaN()})
    EXPECT_TRUE(same(x)) << double(x);
  std::mt19937_64 rng(20261220);
  int bad = 0;
  for (int i = 0; i < 200000; ++i) {
    // A random significand (explicit integer bit set) and sign, exponents around [-70, 70].
    const long double x = std::ldexp((long double)(rng() | (uint64_t(1) << 63)), int(rng() % 141) - 70 - 63) *
                          ((rng() & 1) ? -1 : 1);
    if (!same(x)) ++bad;
  }
  EXPECT_EQ(bad, 0);
}

TEST(IntervalBuiltins, FractOfAFloatIsItsExactFraction) {
  // fract(2.75) = 0.75, representable: the rule gives it exactly.
  auto a = allowed(math::fract(Interval(2.75)));
  EXPECT_EQ(a.first, 0.75f);
  EXPECT_EQ(a.last, 0.75f);
  // fract(-2^-30) = 1 - 2^-30 lies between 1 - 2^-24 and 1: both may be returned.
  a = allowed(math::fract(Interval(-0x1p-30)));
  EXPECT_EQ(a.first, 1.0f - 0x1p-24f);
  EXPECT_EQ(a.last, 1.0f);
}

TEST(IntervalBuiltins, FractAcrossAnIntegerKeepsBothSides) {
  // Over [0.875, 1.125] the floats below 1 give [0.875, 1 - 2^-24], those from 1 up [0, 0.125].
  const auto p = math::fract_pieces(Interval::range(0.875, 1.125, 1.0));
  ASSERT_EQ(p.count, 2);
  EXPECT_EQ(p.piece[0].lo, 0.875);
  EXPECT_EQ(p.piece[0].hi, 1.0 - 0x1p-24);
  EXPECT_EQ(p.piece[1].lo, 0.0);
  EXPECT_EQ(p.piece[1].hi, 0.125);
  // The hull, what plain `fract` returns, covers both: a superset, never a subset.
  const auto h = allowed(math::fract(Interval::range(0.875, 1.125, 1.0)));
  EXPECT_EQ(h.first, 0.0f);
  EXPECT_EQ(h.last, 1.0f - 0x1p-24f);
  // Two integers inside: everything in [0, 1].
  const auto w = math::fract_pieces(Interval::range(0.5, 2.5, 1.0));
  ASSERT_EQ(w.count, 1);
  EXPECT_EQ(w.piece[0].lo, 0.0);
  EXPECT_EQ(w.piece[0].hi, 1.0);
}

TEST(IntervalBuiltins, SinCosHaveAnAbsoluteBoundInsideMinusPiToPi) {
  // sin(0) = 0: every float within 2^-11.
  auto a = allowed(math::sin(Interval(0.0)));
  EXPECT_EQ(a.first, -0x1p-11f);
  EXPECT_EQ(a.last, 0x1p-11f);
  // cos over [-0.5, 0.5]: the maximum 1 is inside, the minimum cos(0.5) at the ends.
  a = allowed(math::cos(Interval::range(-0.5, 0.5, 0)));
  EXPECT_EQ(a.last, float_down(1 + 0x1p-11));
  EXPECT_NEAR(a.first, std::cos(0.5) - 0x1p-11, 1e-7);
  // float(pi) = 3.14159274 is above pi: outside the rule's domain, nothing is promised. The
  // float below pi is inside.
  EXPECT_TRUE(allowed(math::sin(Interval(3.14159265358979323846f))).any);
  EXPECT_FALSE(allowed(math::sin(Interval(0x1.921fb4p+1f))).any);
  EXPECT_TRUE(allowed(math::cos(Interval(-4.0))).any);
}

TEST(IntervalBuiltins, MixSmoothstepAndTheirUndefinedCases) {
  // mix(2, 4, 0.5) = 3: four rounded operations over |E| = 2 * 1.5 + 4 * 0.5 = 5, so the
  // any-order bound is gamma_3 * 5 = 1.8e-6, 7.5 ulp of 3 (ulp 2^-22), plus the last rounding.
  const auto m = allowed(math::mix(Interval(2.0), Interval(4.0), Interval(0.5)));
  EXPECT_TRUE(contains(m, 3.0f));
  EXPECT_LE(ulp_distance(m.first, 3.0f), 9u);
  EXPECT_LE(ulp_distance(m.last, 3.0f), 9u);
  EXPECT_TRUE(contains(math::smoothstep(Interval(0.0), Interval(1.0), Interval(0.5)), 0.5f));
  EXPECT_TRUE(contains(math::smoothstep(Interval(0.0), Interval(1.0), Interval(2.0)), 1.0f));
  EXPECT_TRUE(allowed(math::smoothstep(Interval(1.0), Interval(0.0), Interval(0.5))).any);
  EXPECT_TRUE(allowed(math::smoothstep(Interval(1.0), Interval(1.0), Interval(0.5))).any);
}

TEST(IntervalBuiltins, DotLengthNormalizeCross) {
  // dot of exact small integers: 4 + 10 + 18 = 32, every order exact, and the any-order
  // bound (2 roundings before the last for each monomial: 2 u * 32) stays within a few ulp.
  const auto d = allowed(math::dot(iv({1, 2, 3}), iv({4, 5, 6})));
  EXPECT_TRUE(contains(d, 32.0f));
  EXPECT_LE(ulp_distance(d.first, d.last), 16u);
  // length((3, 4)) = 5, through 1 / inversesqrt(25).
  EXPECT_TRUE(contains(math::length(V2(Interval(3.0), Interval(4.0))), 5.0f));
  // normalize((3, 0, 4)) = (0.6, 0, 0.8); the zero component is 0 * r, exactly 0.
  const V3 n = math::normalize(iv({3, 0, 4}));
  EXPECT_TRUE(contains(n.x, 0.6f));
  EXPECT_TRUE(contains(n.z, 0.8f));
  EXPECT_EQ(allowed(n.y).first, 0.0f);
  EXPECT_EQ(allowed(n.y).last, 0.0f);
  // normalize(0) is undefined.
  EXPECT_TRUE(allowed(math::normalize(iv({0, 0, 0})).x).any);
  const V3 c = math::cross(iv({1, 0, 0}), iv({0, 1, 0}));
  EXPECT_TRUE(contains(c.z, 1.0f));
  // 0 * 0 - 1 * 0: every product exactly 0; the set keeps only the denormal-flush slack of
  // its two inner operations (2 * 2^-126, precision.md: denormals may be flushed anywhere),
  // rounded outward by one float step: below 2^-124.
  EXPECT_GE(allowed(c.x).first, -0x1p-124f);
  EXPECT_LE(allowed(c.x).last, 0x1p-124f);
}

// Random inputs: the exact value (long double), the float evaluation as written and in the
// orders a driver may choose must be allowed; a value just beyond a rule's own bound must not.
TEST(IntervalBuiltinsProperty, ExactAndFloatEvaluationsLieInTheAllowedSet) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> sym(-1.0f, 1.0f), unit(0.0f, 1.0f), big(-100.0f, 100.0f);
  for (int i = 0; i < 100000; ++i) {
    // floor / fract of a float: exact.
    const float x = big(rng);
    ASSERT_TRUE(contains(math::floor(Interval(x)), std::floor(x)));
    ASSERT_TRUE(contains(math::fract(Interval(x)), x - std::floor(x))) << x;
    ASSERT_TRUE(contains(math::fract(Interval(x)), float(math::fract<long double>(x))));
    // fract over a range: every float of the range has its fract in one of the pieces.
    const float lo = big(rng), hi = lo + unit(rng) * 1.5f, y = lo + (hi - lo) * unit(rng);
    const auto p = math::fract_pieces(Interval::range(lo, hi, lo));
    bool in = false;
    for (int k = 0; k < p.count; ++k) in |= contains(p.piece[k], y - std::floor(y));
    ASSERT_TRUE(in) << "fract(" << y << ") over [" << lo << ", " << hi << "]";

    // sin / cos strictly inside [-pi, pi] (the float below pi at most).
    const float t = sym(rng) * 0x1.921fb4p+1f;
    const Interval s = math::sin(Interval(t)), c = math::cos(Interval(t));
    ASSERT_TRUE(contains(s, std::sin(t)) && contains(c, std::cos(t))) << t;
    // Within the rule's 2^-11 (less a float step of rounding slack) is allowed, beyond it not.
    const double in_bound = 0x1p-11 - 0x1p-22, out_bound = 0x1p-11 + 0x1p-20;
    ASSERT_TRUE(contains(s, float(std::sin(double(t)) + in_bound)));
    ASSERT_FALSE(contains(s, float(std::sin(double(t)) + out_bound)));
    ASSERT_FALSE(contains(c, float(std::cos(double(t)) - out_bound)));

    // mix: written order, the lerp x + a (y - x), and fused.
    const float mx = sym(rng), my = sym(rng), ma = unit(rng);
    const Interval mi = math::mix(Interval(mx), Interval(my), Interval(ma));
    ASSERT_TRUE(contains(mi, math::mix(mx, my, ma)));
    ASSERT_TRUE(contains(mi, mx + ma * (my - mx)));
    ASSERT_TRUE(contains(mi, std::fma(my, ma, mx * (1.0f - ma))));
    ASSERT_TRUE(contains(mi, float(math::mix<long double>(mx, my, ma))));

    // smoothstep: GLSL's t*t*(3 - 2t) and lavapipe's t*(t*(3 - 2t)).
    const float e0 = sym(rng), e1 = e0 + 0.01f + unit(rng), sx = e0 - 0.2f + unit(rng) * (e1 - e0 + 0.4f);
    const Interval si = math::smoothstep(Interval(e0), Interval(e1), Interval(sx));
    const float tt = math::clamp((sx - e0) / (e1 - e0), 0.0f, 1.0f);
    ASSERT_TRUE(contains(si, math::smoothstep(e0, e1, sx)));
    ASSERT_TRUE(contains(si, tt * (tt * (3.0f - 2.0f * tt))));
    ASSERT_TRUE(contains(si, float(math::smoothstep<long double>(e0, e1, sx))));

    // dot in both orders, fused, and exact; length; normalize as x * inversesqrt and as
    // lavapipe's x / length(x); cross as written and fused.
    const F3 a(sym(rng), sym(rng), sym(rng)), b(sym(rng), sym(rng), sym(rng));
    const Interval di = math::dot(iv(a), iv(b));
    ASSERT_TRUE(contains(di, math::dot(a, b)));
    ASSERT_TRUE(contains(di, (a.z * b.z + a.y * b.y) + a.x * b.x));
    ASSERT_TRUE(contains(di, std::fma(a.x, b.x, std::fma(a.y, b.y, a.z * b.z))));
    ASSERT_TRUE(contains(di, float(math::dot(ld(a), ld(b)))));
    ASSERT_TRUE(contains(math::length(iv(a)), math::length(a)));
    ASSERT_TRUE(contains(math::length(iv(a)), float(math::length(ld(a)))));
    const V3 ni = math::normalize(iv(a));
    const F3 nf = math::normalize(a), nl = a / math::length(a);
    const L3 nx = math::normalize(ld(a));
    const V3 ci = math::cross(iv(a), iv(b));
    const F3 cf = math::cross(a, b);
    const L3 cx = math::cross(ld(a), ld(b));
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(contains(ni[k], nf[k]) && contains(ni[k], nl[k]) && contains(ni[k], float(nx[k])))
          << "normalize component " << k;
      ASSERT_TRUE(contains(ci[k], cf[k]) && contains(ci[k], float(cx[k]))) << "cross component " << k;
    }
    ASSERT_TRUE(contains(ci.x, std::fma(a.y, b.z, -(b.y * a.z))));
    // A dot product off by far more than its any-order bound (3 u * |E| with the last
    // rounding) is rejected.
    const double mag = std::fabs(a.x * b.x) + std::fabs(a.y * b.y) + std::fabs(a.z * b.z);
    ASSERT_FALSE(contains(di, float(double(math::dot(ld(a), ld(b))) + 1e-5 * mag + 1e-30)));
  }
}

}  // namespace
}  // namespace sc
