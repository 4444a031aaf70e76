// The interval scalar: each rule of ../shared/docs/precision.md on hand-worked cases, and a
// property test that the exact value and the float values of several evaluation orders of the
// library's formulas always lie inside the allowed set.
#include <gtest/gtest.h>

#include <bit>
#include <cfenv>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "reference/common/brdf.h"
#include "reference/numerics/branch.h"
#include "reference/numerics/interval.h"

namespace sc {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
uint32_t ubits(float f) { return std::bit_cast<uint32_t>(f); }
AllowedFloats allowed(const Interval& x) { return allowed_floats(x); }
bool contains(const AllowedFloats& a, float x) { return a.any || (x >= a.first && x <= a.last); }

TEST(Interval, OneRoundedOperationOnExactOperandsIsEitherNeighbour) {
  // 1 + 2 = 3 is representable: the rule gives exactly 3.
  auto a = allowed(Interval(1.0) + Interval(2.0));
  EXPECT_EQ(a.first, 3.0f);
  EXPECT_EQ(a.last, 3.0f);
  // 1 + 2^-30 is not: the two floats around it.
  a = allowed(Interval(1.0) + Interval(0x1p-30));
  EXPECT_EQ(a.first, 1.0f);
  EXPECT_EQ(a.last, 1.0f + 0x1p-23f);
  // 0.1f * 3: exact product 0x3e99999a * 3 between two floats.
  a = allowed(Interval(0.1f) * Interval(3.0));
  EXPECT_EQ(ulp_distance(a.first, a.last), 1u);
  EXPECT_LE(double(a.first), double(0.1f) * 3);
  EXPECT_GE(double(a.last), double(0.1f) * 3);
}

// The ulp that every widening of the interval scalar and of the lanes takes on the bits
// (interval_rule::float_ulp) is ulp.h's ulp_of, precision.md's: at and beside each power of two
// of the normal float range (where the smaller gap is the one below), and between them.
TEST(Interval, UlpOnTheBitsIsPrecisionMdsUlp) {
  for (int e = -125; e <= 127; ++e) {
    const double p = std::ldexp(1.0, e);
    for (const double m : {p, std::nextafter(p, 0.0), std::nextafter(p, 1e300), p * 1.5, p * 1.9999999}) {
      if (!(m > 0x1p-126 && m < 0x1p128)) continue;
      EXPECT_EQ(interval_rule::float_ulp(m, std::bit_cast<uint64_t>(m)), ulp_of(m)) << m;
    }
  }
  // A power of two takes the gap below, half the one above.
  EXPECT_EQ(interval_rule::float_ulp(1.0, std::bit_cast<uint64_t>(1.0)), 0x1p-24);
  EXPECT_EQ(interval_rule::float_ulp(1.5, std::bit_cast<uint64_t>(1.5)), 0x1p-23);
}

// 0 * x is exactly 0 for a finite x ("the exact value when representable"): a closed zero
// times anything finite, however rounded, stays exactly 0, with no rounding bound and no
// flushed-denormal slack (which made sample_ggx_vndf's `lensq > 0.0` undecided at normal
// incidence). Where the other operand may be infinite, 0 * inf is NaN: anything.
TEST(Interval, ZeroTimesAFiniteValueIsExactlyZero) {
  const Interval roughness(0.3f), zero(0.0);
  const Interval alpha = roughness * roughness;  // an open segment of one rounding
  const Interval x = alpha * zero;
  EXPECT_EQ(allowed(x).first, 0.0f);
  EXPECT_EQ(allowed(x).last, 0.0f);
  const Interval lensq = x * x + x * x;
  EXPECT_EQ(allowed(lensq).first, 0.0f);
  EXPECT_EQ(allowed(lensq).last, 0.0f);
  EXPECT_EQ(ref::greater_than(lensq, 0.0), ref::Branch::no);
  // Not for a zero that is only rounded to: 2^-100 * 2^-100 may be flushed to 0 or kept as
  // the smallest denormal.
  const Interval tiny = Interval(0x1p-100) * Interval(0x1p-100);
  EXPECT_GT(allowed(tiny * Interval(2.0)).last, 0.0f);
  // 0 * inf: anything.
  EXPECT_TRUE(allowed(zero * Interval(double(kInf))).any);
}

// x + 0 is exactly x when the 0 is exact, in any order and fused or not: a closed zero added
// to a segment adds neither a rounding nor a term. blocker_search's receiver at a flat plane,
// ref_depth + dz_du * ox + dz_dv * oy with dz = 0, is ref_depth itself, so `>` against a texel
// of that depth is decided (it was charged two roundings, and undecided).
TEST(Interval, AddingAnExactZeroRoundsNothing) {
  const Interval ref(0.3f), zero(0.0);
  const Interval ox = Interval(0.7f) * Interval(0.1f) * Interval(1.3f);  // rounded, open
  const Interval receiver = (ref + zero * ox + zero * ox).closed();
  EXPECT_EQ(receiver.lo, double(0.3f));
  EXPECT_EQ(receiver.hi, double(0.3f));
  EXPECT_EQ(ref::greater_than(receiver, double(0.3f)), ref::Branch::no);  // decided: not above its own depth
  // An accumulator started at 0: the sum of two floats is one rounding, as without it.
  const Interval a(0.1f), b(0.7f);
  const auto sum = allowed(Interval(0.0) + a + b), plain = allowed(a + b);
  EXPECT_EQ(sum.first, plain.first);
  EXPECT_EQ(sum.last, plain.last);
  // A segment of one rounding plus 0 closes as that segment: either neighbour, no gamma bound.
  const auto p = allowed(a * b + zero), q = allowed(a * b);
  EXPECT_EQ(p.first, q.first);
  EXPECT_EQ(p.last, q.last);
  // Not for a zero that is only rounded to (flushed or kept as a denormal): its slack stays.
  const Interval tiny = Interval(0x1p-100) * Interval(0x1p-100);
  EXPECT_LT((ref + tiny).closed().lo, double(0.3f));
  // Nor for a NaN-capable operand: still anything.
  EXPECT_TRUE(allowed(Interval(double(std::nanf(""))) + zero).any);
}

// A product with an infinite magnitude is NaN-capable wherever the other operand can be 0 on
// the GPU, which its closed range says: roughness 2^-126 squared is 2^-252, outside the open
// bounds' zero but flushed to 0 by a driver, and 0 * inversesqrt(0) = 0 * inf is NaN.
TEST(Interval, ZeroTimesInfinityIsFoundThroughTheClosedRange) {
  const Interval r(0x1p-126);
  const Interval alpha = r * r;
  EXPECT_GT(alpha.lo, 0.0);  // the open bounds exclude 0 ...
  EXPECT_EQ(allowed(alpha).first, 0.0f);  // ... the closed range does not
  const Interval rsq = math::inversesqrt(Interval(0.0) + Interval(0.0) * Interval(1.0));
  EXPECT_TRUE(allowed(alpha * Interval(-1.0) * rsq).any);
}

TEST(Interval, DivisionIsTwoAndAHalfUlp) {
  // 1/3 = 0x3eaaaaaa + 2/3 ulp (ulp = 2^-25 in [0.25, 0.5)). Floats within 2.5 ulp:
  // 0x3eaaaaa9 (-1.67), ...aa (-0.67), ...ab (+0.33), ...ac (+1.33), ...ad (+2.33).
  const auto a = allowed(Interval(1.0) / Interval(3.0));
  EXPECT_EQ(ubits(a.first), 0x3eaaaaa9u);
  EXPECT_EQ(ubits(a.last), 0x3eaaaaadu);
  // 1/2 is exact: 2.5 ulp either side, with the smaller gap (2^-25) below and above 0.5.
  const auto h = allowed(Interval(1.0) / Interval(2.0));
  EXPECT_EQ(ulp_distance(h.first, 0.5f), 2u);
  EXPECT_EQ(ulp_distance(h.last, 0.5f), 1u);  // 2.5 * 2^-25 above 0.5 = 1.25 gaps of 2^-24
}

TEST(Interval, DivisionByAnIntervalAroundZeroAllowsAnything) {
  EXPECT_TRUE(allowed(Interval(1.0) / (Interval(1.0) - Interval(1.0))).any);
  // Outside [2^-126, 2^126] the division rule promises nothing either.
  EXPECT_TRUE(allowed(Interval(1.0) / Interval(0x1p-130)).any);
}

TEST(Interval, SqrtIsOneOverInversesqrt) {
  const auto a = allowed(math::sqrt(Interval(4.0)));
  EXPECT_TRUE(contains(a, 2.0f));
  EXPECT_LE(ulp_distance(a.first, a.last), 12u);  // 2 ulp then 2.5 ulp, a few floats each side
  EXPECT_TRUE(allowed(math::sqrt(Interval(-1.0))).any);
  const auto z = allowed(math::sqrt(Interval(0.0)));
  EXPECT_EQ(z.first, 0.0f);
  EXPECT_EQ(z.last, 0.0f);
  EXPECT_EQ(allowed(math::inversesqrt(Interval(0.0))).last, kInf);
}

TEST(Interval, Exp2AndLog2FollowTheirBounds) {
  // exp2(0) = 1 exactly; 3 ulp either side (ulp(1) = 2^-24).
  const auto e = allowed(math::exp2(Interval(0.0)));
  EXPECT_EQ(ulp_distance(e.first, 1.0f), 3u);
  EXPECT_EQ(ulp_distance(e.last, 1.0f), 1u);  // 3 * 2^-24 above 1 is 1.5 gaps of 2^-23
  // log2 in [0.5, 2]: absolute error 2^-21.
  const auto l = allowed(math::log2(Interval(1.0)));
  EXPECT_EQ(l.first, -0x1p-21f);
  EXPECT_EQ(l.last, 0x1p-21f);
  EXPECT_TRUE(allowed(math::log2(Interval(-1.0))).any);
  // pow(0, 5) = exp2(5 * log2(0)) = exp2(-inf) = 0; pow(0, 0) is undefined.
  const auto p = allowed(math::pow(Interval(0.0), Interval(5.0)));
  EXPECT_EQ(p.first, 0.0f);
  EXPECT_EQ(p.last, 0.0f);
  EXPECT_TRUE(allowed(math::pow(Interval(0.0), Interval(0.0))).any);
}

TEST(Interval, OverflowMayGiveInfinityOrTheLargestFloat) {
  const auto a = allowed(Interval(3e38f) * Interval(2.0));
  EXPECT_EQ(a.last, kInf);
  EXPECT_EQ(a.first, std::numeric_limits<float>::max());
}

TEST(Interval, DenormalResultsMayBeFlushed) {
  const auto a = allowed(Interval(0x1p-140f) * Interval(0x1p-5f));  // 2^-145 exactly
  EXPECT_EQ(a.first, 0.0f);
  EXPECT_EQ(a.last, 0x1p-145f);
}

// A partial result a driver forms by re-associating may overflow although neither the value
// written nor any product in the written order does: 1e30 * 1e-30 * 1e30 evaluated as
// (1e30 * 1e30) * 1e-30 is inf * 1e-30 = inf, and with a fourth factor 0 it is inf * 0 = NaN.
TEST(Interval, APartialProductOfAnotherOrderMayOverflow) {
  const Interval a(double(1e30f)), b(double(1e-30f));
  const AllowedFloats reassociated = allowed((a * b * a).closed());
  EXPECT_TRUE(contains(reassociated, kInf)) << "the set [" << reassociated.first << ", " << reassociated.last
                                           << "] leaves out the overflow of (a * a) * b";
  // With an exact zero last: a*b overflows in the written order too; 0 * inf is NaN.
  EXPECT_TRUE(allowed((a * a * Interval(0.0)).closed()).any);
  // Far below the largest float, nothing of the kind: the set stays a narrow one.
  const AllowedFloats small = allowed((Interval(double(1e10f)) * Interval(double(1e-10f)) * Interval(double(1e10f))).closed());
  EXPECT_FALSE(small.any);
  EXPECT_LT(small.last, 1.0001e10f);
}

// A flushed denormal partial result is off by up to 2^-126 times whatever multiplies it
// afterwards, not 2^-126: 2^-126 * 0.99 is a denormal, which an H100 flushed before the
// multiplication by 8e7 and returned 0 for the product (9.3e-31 exactly).
TEST(Interval, AFlushedPartialProductCarriesWhatMultipliesItLater) {
  const Interval x(0x1p-126), y(double(0.99f)), r(double(8e7f));
  const AllowedFloats a = allowed((x * y * r).closed());
  EXPECT_TRUE(contains(a, 0.0f)) << "the set [" << a.first << ", " << a.last << "] leaves out the flushed 0";
  EXPECT_TRUE(contains(a, float(0x1p-126 * double(0.99f) * double(8e7f))));
  // In the normal range the flush term (2^-126 * 8e7) is nothing beside the rounding: the set
  // of 0.5 * 0.25 * 8e7 = 1e7 is the one rounding before the last (2^-23 * 1e7 = 1.19, the
  // floats there 1 apart) rounded outward: 1e7 - 2 .. 1e7 + 2.
  const AllowedFloats n = allowed((Interval(0.5) * Interval(0.25) * Interval(double(8e7f))).closed());
  EXPECT_EQ(n.first, 1e7f - 2);
  EXPECT_EQ(n.last, 1e7f + 2);
}

TEST(Interval, MinMaxClampAreExact) {
  const auto a = allowed(math::max(Interval(0.25), Interval(0.5)));
  EXPECT_EQ(a.first, 0.5f);
  EXPECT_EQ(a.last, 0.5f);
  const auto c = allowed(math::clamp(Interval(2.0), Interval(0.0), Interval(1.0)));
  EXPECT_EQ(c.first, 1.0f);
  EXPECT_EQ(c.last, 1.0f);
}

TEST(Interval, SquareOfAnIntervalAroundZeroIsNonNegative) {
  const Interval d = Interval(1.0) - Interval(1.0 + 0x1p-30);  // [-2^-30, -2^-30] before rounding
  const Interval wide = Interval::range(-1, 1, 0);
  const Interval sq = wide * wide;
  EXPECT_EQ(sq.lo, 0.0);
  EXPECT_GE(allowed(d * d).first, 0.0f);
}

// The any-order claim, tested: for random inputs over the BRDF domains, the exact value and
// the float results of the written order, of lavapipe's rewrite of D_GGX into a lerp, and of
// fused multiply-adds must all lie in the allowed set.
float D_GGX_lerp_form(float NdotH, float r) {  // what lavapipe compiles (../shared/docs/lavapipe.md)
  const float a = r * r, a2 = a * a, x = NdotH * NdotH;
  const float d = (1.0f - x) + x * a2;
  return a2 / (ref::PI * d * d);
}
float D_GGX_fused(float NdotH, float r) {
  const float a = r * r, a2 = a * a;
  const float d = std::fma(NdotH * NdotH, a2 - 1.0f, 1.0f);
  return a2 / (d * (ref::PI * d));
}

TEST(IntervalProperty, ExactAndRewrittenFloatEvaluationsLieInTheAllowedSet) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto near1 = [&] { return 1.0f - std::ldexp(unit(rng), -int(rng() % 24)); };
  size_t checked = 0, unconstrained = 0;
  for (int i = 0; i < 200000; ++i) {
    const float NdotH = (i % 2) ? unit(rng) : near1();
    const float r = (i % 3) ? unit(rng) : std::ldexp(unit(rng), -int(rng() % 12));
    const auto a = allowed(ref::D_GGX(Interval(NdotH), Interval(r)));
    if (a.any) { ++unconstrained; continue; }
    ++checked;
    const float exact = float(ref::D_GGX<long double>(NdotH, r));
    for (float v : {exact, ref::D_GGX<float>(NdotH, r), D_GGX_lerp_form(NdotH, r), D_GGX_fused(NdotH, r)})
      ASSERT_TRUE(contains(a, v)) << "D_GGX(" << NdotH << ", " << r << ") = " << v << " ("
                                  << std::hex << ubits(v) << ") not in [" << a.first << ", " << a.last << "]";
    const float NdotV = unit(rng), NdotL = unit(rng);
    const auto b = allowed(ref::V_SmithGGX(Interval(NdotV), Interval(NdotL), Interval(r)));
    if (!b.any) {
      ASSERT_TRUE(contains(b, float(ref::V_SmithGGX<long double>(NdotV, NdotL, r))));
      ASSERT_TRUE(contains(b, ref::V_SmithGGX<float>(NdotV, NdotL, r)));
    }
    const ref::vec3<float> F0(unit(rng), unit(rng), unit(rng));
    const auto f = ref::F_Schlick(Interval(NdotH), ref::vec3<Interval>(Interval(F0.x), Interval(F0.y), Interval(F0.z)));
    const auto ff = ref::F_Schlick<float>(NdotH, F0);
    const auto fx = ref::F_Schlick<long double>(NdotH, ref::vec3<long double>(F0));
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(contains(allowed(f[c]), ff[c])) << "F_Schlick float order, VdotH=" << NdotH;
      ASSERT_TRUE(contains(allowed(f[c]), float(fx[c]))) << "F_Schlick exact, VdotH=" << NdotH;
    }
  }
  EXPECT_GT(checked, 150000u) << unconstrained << " unconstrained";
}

// The per-monomial bound on a hand-worked case: 1*4 + 2*5 + 3*6 = 32, three monomials of two
// leaves, so whatever the order each passes through at most 1 product and 2 additions, 2
// roundings before the last: 2 u * 32 = 2^-17 either side, then the last rounding outward
// to the float line. Below 32 the floats are 2^-19 apart (4 steps), above 2^-18 (2 steps);
// the double-rounding slack (5 * 2^-50 * 32) pushes each end one float further out.
TEST(Interval, DotProductPaysTwoRoundingsPerMonomial) {
  const Interval d = Interval(1.0) * Interval(4.0) + Interval(2.0) * Interval(5.0) + Interval(3.0) * Interval(6.0);
  const auto a = allowed(d);
  EXPECT_EQ(ulp_distance(a.first, 32.0f), 5u);
  EXPECT_EQ(ulp_distance(a.last, 32.0f), 3u);
}

// Division by a float: the residual's sign decides the side of the exact quotient, so the
// allowed set is exactly the floats within 2.5 ulp of the exact a/b (the exact quotient in
// long double, whose 64-bit significand holds it to 2^-64; inputs where a candidate lies that
// close to the edge of the bound are skipped).
TEST(IntervalProperty, QuotientOfFloatsIsExactlyTheFloatsWithinTwoAndAHalfUlp) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<float> mant(1.0f, 2.0f);
  for (int i = 0; i < 100000; ++i) {
    const float a = std::ldexp(mant(rng), int(rng() % 40) - 20), b = std::ldexp(mant(rng), int(rng() % 40) - 20);
    const auto al = allowed(Interval(a) / Interval(b));
    const long double q = (long double)a / (long double)b;
    const long double bound = 2.5L * (long double)ulp_of(double(q));
    float c = float(q);
    for (int k = 0; k < 4; ++k) c = float_next_down(c);
    for (int k = 0; k < 9; ++k, c = float_next_up(c)) {
      const long double dist = std::fabs((long double)c - q);
      if (std::fabs(dist - bound) < bound * 0x1p-50L) continue;
      ASSERT_EQ(contains(al, c), dist <= bound) << a << " / " << b << ", candidate " << c;
    }
  }
}

// The any-order claim for sums of products, tested on random polynomials: n terms, each a
// product of 1 to 4 random floats. The interval is computed once in the written order (left
// to right); the floats are evaluated in random trees of the products and of the sum, with
// random fusion of a product into the addition that consumes it, and the long-double value
// too; all must lie inside. "Either neighbour" lets a driver round every operation the same
// way, so most trials run with the FPU rounding upward or downward; with factors just above
// +-1 (1 + k 2^-23, whose products lie just above a float) each product then errs by almost
// a whole ulp, near the worst case the bound must cover: with the bound scaled by 3/4 this
// test fails (tried by hand).
TEST(IntervalProperty, RandomOrdersAndFusionsOfSumsOfProductsLieInside) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> val(-2.0f, 2.0f);
  auto near_one = [&] {
    const float x = 1.0f + float(1 + rng() % 64) * 0x1p-23f;
    return (rng() & 3) ? x : -x;
  };
  struct Item {
    float v;          // the value, when not a pending product
    bool pending;     // a product a * b not yet rounded (may be fused into an addition)
    float a, b;
  };
  auto value = [](const Item& it) { return it.pending ? it.a * it.b : it.v; };
  for (int i = 0; i < 20000; ++i) {
    const int n = 1 + int(rng() % 5);
    std::vector<std::vector<float>> terms(static_cast<size_t>(n));
    const bool ones = i % 2;
    for (auto& t : terms) {
      t.resize(1 + rng() % 4);
      for (float& x : t) x = ones ? near_one() : val(rng);
    }
    Interval iv(0.0);
    long double exact = 0;
    for (int k = 0; k < n; ++k) {
      Interval p(terms[size_t(k)][0]);
      long double pe = terms[size_t(k)][0];
      for (size_t j = 1; j < terms[size_t(k)].size(); ++j) {
        p = p * Interval(terms[size_t(k)][j]);
        pe *= terms[size_t(k)][j];
      }
      iv = k == 0 ? p : iv + p;
      exact += pe;
    }
    const auto al = allowed(iv);
    ASSERT_TRUE(contains(al, float(exact)));
    for (int trial = 0; trial < 8; ++trial) {
      static constexpr int kModes[3] = {FE_TONEAREST, FE_UPWARD, FE_DOWNWARD};
      std::fesetround(kModes[trial % 3]);
      std::vector<Item> sum;
      for (const auto& t : terms) {
        // Read through volatile after the mode is set, so no product is computed before.
        std::vector<float> f(t.size());
        for (size_t j = 0; j < t.size(); ++j) f[j] = static_cast<const volatile float&>(t[j]);
        std::shuffle(f.begin(), f.end(), rng);
        // A random product tree: combine two random factors until two remain, keep those two
        // pending (the last product, a candidate for fusion).
        while (f.size() > 2) {
          const size_t x = rng() % f.size();
          const float fx = f[x];
          f.erase(f.begin() + long(x));
          const size_t y = rng() % f.size();
          f[y] = fx * f[y];
        }
        sum.push_back(f.size() == 1 ? Item{f[0], false, 0, 0} : Item{0, true, f[0], f[1]});
      }
      while (sum.size() > 1) {
        const size_t x = rng() % sum.size();
        const Item ix = sum[x];
        sum.erase(sum.begin() + long(x));
        const size_t y = rng() % sum.size();
        const Item iy = sum[y];
        float r;
        if (ix.pending && (rng() & 1)) r = std::fma(ix.a, ix.b, value(iy));
        else if (iy.pending && (rng() & 1)) r = std::fma(iy.a, iy.b, value(ix));
        else r = value(ix) + value(iy);
        sum[y] = Item{r, false, 0, 0};
      }
      const float got = value(sum[0]);
      std::fesetround(FE_TONEAREST);
      ASSERT_TRUE(contains(al, got)) << "polynomial " << i << " trial " << trial << ": " << got << " not in ["
                                     << al.first << ", " << al.last << "], exact " << double(exact);
    }
  }
}

// D_GGX in the orders and fusions a driver may choose: the product r^4 in any tree, d by
// distribution (lavapipe's lerp) and re-association, fused or not, PI distributed over d,
// the two d factors of the denominator evaluated differently, and the division correctly
// rounded; each with the FPU rounding to nearest, upward and downward (either neighbour,
// the same way every time). All inside the interval computed from the written order. (Less
// sharp than the polynomial test above: it fails with the segment bounds scaled by 1/4, not
// by 1/2, since the division's 2.5 ulp and the closings are not scaled.)
TEST(IntervalProperty, DGGXInEveryRewriteLiesInside) {
  std::mt19937 rng(999);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto near1 = [&] { return 1.0f - std::ldexp(unit(rng), -int(rng() % 24)); };
  const float PI = ref::PI;
  size_t checked = 0;
  for (int i = 0; i < 100000; ++i) {
    const float N0 = (i % 2) ? unit(rng) : near1();
    const float r0 = (i % 3) ? unit(rng) : std::ldexp(unit(rng), -int(rng() % 12));
    const auto al = allowed(ref::D_GGX(Interval(N0), Interval(r0)));
    if (al.any) continue;
    ++checked;
    for (int mode : {FE_TONEAREST, FE_UPWARD, FE_DOWNWARD}) {
    std::fesetround(mode);
    const float N = static_cast<const volatile float&>(N0), r = static_cast<const volatile float&>(r0);
    const float a = r * r;
    const float a2s[3] = {a * a, r * (r * (r * r)), ((r * r) * r) * r};
    const float x = N * N;
    for (float a2 : a2s) {
      const float ds[8] = {x * (a2 - 1.0f) + 1.0f,      (1.0f - x) + x * a2,
                           x * a2 + (1.0f - x),          (x * a2 - x) + 1.0f,
                           (x * a2 + 1.0f) - x,          std::fma(x, a2, 1.0f - x),
                           std::fma(x, a2 - 1.0f, 1.0f), std::fma(N, N * (a2 - 1.0f), 1.0f)};
      for (float d1 : ds) {
        const float d2 = ds[rng() % 8];
        const float pd[3] = {PI * d1, std::fma(PI * x, a2 - 1.0f, PI), (PI * x) * a2 + (PI - PI * x)};
        for (float p : pd)
          for (float den : {p * d2, PI * (d1 * d2)}) {
            const float q = a2 / den;
            if (!contains(al, q)) std::fesetround(FE_TONEAREST);
            ASSERT_TRUE(contains(al, q)) << "D_GGX(" << N << ", " << r << "): " << q << " not in [" << al.first
                                         << ", " << al.last << "], rounding mode " << mode;
          }
      }
    }
    std::fesetround(FE_TONEAREST);
    }
  }
  EXPECT_GT(checked, 80000u);
}

}  // namespace
}  // namespace sc
