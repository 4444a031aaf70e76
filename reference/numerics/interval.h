// The interval scalar: the set of results a conformant Vulkan driver may return.
//
// A reference port run on `Interval` instead of `Real` (long double, harness/judge/judge.h: the
// reference value) computes, for one input, an enclosure [lo, hi] of every value the library's
// formula may produce on a driver that follows ../shared/docs/precision.md, plus a flag for
// "the set contains NaN" (then any result is allowed, precision.md: "If that set contains NaN,
// any result is allowed"). It also carries `v`, the formula evaluated in double. The ULP
// statistics are taken from the port's value in Real, where double would cancel (judge.h says
// where); `v` stands in for it only where no port gives one (the derived judge of a function
// declared from its code, harness/run/derived_judge.cpp).
//
// Layout: the float format and the rounding to its float line are in float_format.h, the
// class (the operations + - * / and the segment bound) here, the GLSL built-ins in
// interval_builtins.h (included at the end of this file), the lanes in interval_lanes.h.
//
// How rewrites are covered. A driver may re-associate, commute, distribute and contract (fuse
// a*b + c) any expression not marked `precise`. Covered here: every order of the terms of a
// sum of products and of the factors of a product, fusion into fma, and distribution of a
// factor over a sum (x*(y - 1) + 1 into (1 - x) + x*y, which lavapipe does). Not covered:
// multiplying out a product of two sums ((a + b) * (c + d) into four products), which only
// adds operations and which no compiler we know performs; such a product is closed first.
// Between two non-polynomial operations (division, inversesqrt, exp2, log2, min/max, ...) an
// expression is a polynomial in its operands (the "segment"). Expand it formally, without
// merging like terms, into T monomials m_i, m_i a product of f_i leaves (operands and
// constants, a shared subexpression counted as often as it is used). Whatever tree a driver
// evaluates the segment with, each rounding multiplies the exact result of its node by
// (1 + d), |d| <= u, so the computed value is sum_i m_i * prod (1 + d) over the nodes that
// form m_i (Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., sec. 3.1, 3.5).
// Those nodes are f_i - 1 products (a product of f leaves takes f - 1 multiplications in any
// tree) and at most T - 1 additions: every addition that helps form m_i joins a subtree that
// contributes another monomial, so T >= 1 + (additions forming m_i); T is the same in every
// tree that re-association, commutation and distribution reach (a * (b + c) and a*b + a*c both
// expand to n_a * (n_b + n_c) monomials); fusing removes roundings. So with
// k_i = (f_i - 1) + (T - 1),
//
//     |computed - exact| <= sum_i gamma_(k_i) |m_i| <= u / (1 - K u) * sum_i k_i |m_i|,
//
// gamma_k = k u / (1 - k u), K = max k_i: one bound for every evaluation order at once. It is
// tracked as mag = sum |m_i| and gmag = sum f_i |m_i| (sum k_i |m_i| = gmag + (T - 2) mag):
// a monomial pays for the products that form it, not for every operation of the segment (a
// 3-term dot product is 2 roundings before the last, where the operation count would say 4).
// K <= ops, the operations of the segment as written with shared operands counted per use:
// the f_i - 1 products and the T - 1 additions of k_i are distinct nodes of that tree (T - 1
// is its number of additions, since products of two sums are closed first).
// Inside a segment [lo, hi] is propagated without rounding (exact interval arithmetic over the
// operands' own intervals) and the rounding term is applied once, when the segment ends
// (`close()`), at a non-polynomial operation or at the result.
//
// Partial results. Whatever tree a driver picks, every node's exact value is a sum, over some
// of the monomials, of a product of some of each one's leaves. So with
// pk = max_i prod_j max(1, |leaf_ij|) (the largest monomial with every leaf raised to at least
// 1), every partial result is at most T * pk in magnitude, and what multiplies a partial
// result on its way to the segment's value (a product of the leaves outside it) at most pk.
// Hence, for the ops - 1 inner nodes: the flushed denormals add at most
// (ops - 1) * 2^-126 * pk, and no partial result can overflow while T * pk stays below the
// largest float. Past that, a driver's re-association may overflow to infinity and then
// make inf - inf or inf * 0: the set is anything. (A product a*b*c with a*b past the largest
// float and c = 0 got {0} without this, where lavapipe returned NaN; 2^-126 * 0.99 flushed
// before the multiplication by 8e7 gave -0 on an H100, outside a set charged 2^-126.)
//
// Not covered: rewrites that change the non-polynomial operations themselves (x / c turned
// into x * (1/c) stays inside the 2.5 ulp of division on every driver we know, but the rules
// do not say so), and cancellation-free sign reasoning is applied only where every monomial is
// non-negative (`nonneg`).
//
// The double arithmetic inside is rounded to nearest. A segment of one operation on closed
// operands rounds its bounds outward exactly (TwoSum, exact float products): they alone decide
// "either neighbour". A longer segment propagates its bounds and magnitudes to nearest and
// `closed()` adds ops * 2^-50 * mag for those roundings (far below the rounding bound). Results of
// libm functions are widened by one double ulp (`down`/`up`). No FPU mode is changed.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "reference/numerics/float_format.h"

// The operations are small and called once per operation of a formula per sample: inlining
// them into the port lets the compiler keep the fields in registers (2x on D_GGX).
#define SC_HOT [[gnu::always_inline]] inline

namespace sc {

// The rules of the segment bound (interval_rule::) and of the built-ins (builtin_rule::), once
// for the scalar Interval and the lanes.
#include "reference/numerics/interval_rules.h"

class Interval {
 public:
  // No default member initialisers: GLM keeps vector components in unions, which need a
  // trivially constructible T. Every constructor below sets every field.
  double v;        // the formula in double (not the reference: that is the port in Real)
  double lo, hi;   // enclosure, rounding of the open segment not yet applied
  double mag;      // sum |m_i| over the monomials of the open segment
  double gmag;     // sum f_i |m_i|: each monomial weighted by its number of leaves
  double pk;       // max_i prod_j max(1, |leaf_ij|): bounds partial results (top of the file)
  int ops;         // rounded + - * in the open segment (shared operands counted per use)
  int terms;       // T, the number of monomials of the open segment (1: a single product)
  bool nan;        // the allowed set contains NaN: anything goes
  bool nonneg;     // every monomial of the open segment is >= 0

  Interval() = default;
  // An exactly known operand (a float input or a float constant of the library); a denormal
  // one may be read as zero (interval_rule::input_lo). Branch-free: the flush costs a
  // flattened evaluation (as the judge runs it) 1-2 ns per sample of D_GGX or F_Schlick.
  Interval(double x)  // NOLINT: literals and float inputs convert implicitly, as in GLSL
      : v(x), lo(x), hi(x), mag(std::fabs(x)), gmag(std::fabs(x)), pk(interval_rule::closed_pk(std::fabs(x))), ops(0),
        terms(1), nan(std::isnan(x)), nonneg(x >= 0) {
    lo = interval_rule::input_lo(x, mag);
    hi = interval_rule::input_hi(x, mag);
  }
  static Interval range(double lo, double hi, double v) {
    Interval r(v);
    r.lo = lo; r.hi = hi; r.mag = r.gmag = std::max(std::fabs(lo), std::fabs(hi)); r.nonneg = lo >= 0;
    r.pk = interval_rule::closed_pk(r.mag);
    return r;
  }

  // Ends the open segment: applies the any-order rounding bound and clamps what the float
  // format cannot represent. The result is an operand of the next segment.
  SC_HOT Interval closed(const FloatFormat& f = kVulkanFloat32) const {
    if (ops == 0) return *this;  // already a float range (leaves are floats; results are closed)
    // Whichever operation a driver evaluates last, it is a node of every monomial's tree,
    // and its result is a float neighbour of its exact value; that exact value is within
    // sum_i gamma_(k_i - 1) |m_i| of the segment's exact value. So each monomial takes the
    // any-order bound of its k_i - 1 other roundings,
    //     sum (k_i - 1) |m_i| = sum (f_i + T - 3) |m_i| = gmag + (T - 3) mag,
    // and the last rounding is the outward rounding to the float line. One operation on
    // exact operands gives precisely "either neighbour of the exact value, the exact value
    // when representable". (With T <= 2 every monomial has f_i + T >= 3 here, since a
    // segment of two or more operations has either two additions or a product of three.)
    //
    // Slack, all of it proportional to mag: the bounds of a segment of two or more
    // operations are propagated rounded to nearest (see operator+), within ops * 2^-52 mag;
    // mag and gmag are rounded to nearest (at most 3 roundings per operation), which leaves
    // gmag + (T - 3) mag within ops * 2^-51 * (2 ops + 1) mag of its exact value and the
    // rounding term within ops * 2^-52 mag of its own (u (2 ops + 1) < 2^-1 for ops < 2^21);
    // rnd and lo - rnd, hi + rnd are three more roundings to nearest, below 2^-51 mag. So
    // ops * 2^-50 mag covers them all (ops >= 2). Denormals flushed in the inner operations
    // add (ops - 1) * 2^-126 * pk (precision.md: in every intermediate; top of the file);
    // the factor 1 + 2^-14 covers what the roundings after a flush (at most ops < 2^7 of
    // them, (1 + 2^-23)^128 < 1 + 2^-15) and the rounding of pk to nearest add to it, and the
    // second-order products of two flushed errors (2^-126 smaller).
    double rlo = lo, rhi = hi;
    if (ops > 1) {
      const double rnd = interval_rule::segment_rounding(gmag, mag, pk, ops, terms, f);
      rlo = lo - rnd;
      rhi = hi + rnd;
      if (may_overflow(f)) [[unlikely]] return anything(v);
    }
    Interval r;
    r.v = v;
    // A NaN bound comes from inf - inf or 0 * inf in the bounds or magnitudes, where `nan` is
    // normally set already; where it is not (a magnitude that overflowed double), anything.
    r.nan = nan | (rlo != rlo) | (rhi != rhi);
    if (!float_line::outward_fast(rlo, rhi, r.lo, r.hi) || f.max_finite != kVulkanFloat32.max_finite)
        [[unlikely]] {
      const Bounds b = outward_slow(rlo, rhi, f);
      r.lo = b.lo;
      r.hi = b.hi;
    }
    if (nonneg) r.lo = std::max(r.lo, 0.0);  // sums and products of non-negative terms stay >= 0
    r.mag = r.gmag = std::max(std::fabs(r.lo), std::fabs(r.hi));
    r.pk = interval_rule::closed_pk(r.mag);
    r.ops = 0;
    r.terms = 1;
    r.nonneg = r.lo >= 0;
    return r;
  }

  // Some partial result of the open segment may overflow in some evaluation order
  // (interval_rule::partial_may_overflow). A one-operation segment has no partial result but
  // its own, which closing rounds outward to infinity where it overflows.
  SC_HOT bool may_overflow(const FloatFormat& f = kVulkanFloat32) const {
    return (ops > 1) & interval_rule::partial_may_overflow(pk, terms, f);
  }

  // Outward to the float line where a bound is zero, denormal, beyond the largest float or
  // not finite.
  // The out-of-line helpers take and return plain doubles: a reference to an Interval would
  // keep the caller's intervals in memory instead of registers.
  struct Bounds {
    double lo, hi;
  };
  [[gnu::noinline]] static Bounds outward_slow(double rlo, double rhi, const FloatFormat& f) {
    Bounds r{float_line::to_float_down(rlo), float_line::to_float_up(rhi)};
    // A denormal result may be flushed to zero (no DenormPreserve).
    if (r.lo > 0 && r.lo < 0x1p-126) r.lo = 0;
    if (r.hi < 0 && r.hi > -0x1p-126) r.hi = 0;
    if (r.hi > f.max_finite) r.hi = std::numeric_limits<double>::infinity();
    if (r.lo < -f.max_finite) r.lo = -std::numeric_limits<double>::infinity();
    return r;
  }

  // Directed rounding without changing the FPU mode: the double result of + or * rounded to
  // nearest is stepped one double outward only when the exact error term (TwoSum, or fma for
  // products) says it was rounded the wrong way; an exact result stays exact.
  SC_HOT static double next_down(double x) {
    if (std::isnan(x) || x == -std::numeric_limits<double>::infinity()) return x;
    if (x == 0) return -0x1p-1074;
    uint64_t u = std::bit_cast<uint64_t>(x);
    u = x > 0 ? u - 1 : u + 1;
    return std::bit_cast<double>(u);
  }
  static double next_up(double x) { return -next_down(-x); }
  SC_HOT static double add_down(double a, double b) {
    const double s = a + b;
    if (!std::isfinite(s)) return s;
    const double bb = s - a, err = (a - (s - bb)) + (b - bb);  // TwoSum (Knuth)
    return err < 0 ? next_down(s) : s;
  }
  SC_HOT static double add_up(double a, double b) { return -add_down(-a, -b); }
  // The rounding error of p = fl(a * b), exactly: a*b - p (Dekker's product with Veltkamp's
  // split; plain double operations, since x86-64's baseline has no FMA instruction and libm's
  // software fma is ten times slower). Valid while a*b neither overflows nor underflows.
  SC_HOT static double product_error(double a, double b, double p) {
    constexpr double split = 134217729.0;  // 2^27 + 1
    const double ca = split * a, ah = ca - (ca - a), al = a - ah;
    const double cb = split * b, bh = cb - (cb - b), bl = b - bh;
    return ((ah * bh - p) + ah * bl + al * bh) + al * bl;
  }
  // True when x has at most 26 significant bits: a product of two such doubles is exact.
  static bool short_significand(double x) {
    return (std::bit_cast<uint64_t>(x) & ((uint64_t(1) << 27) - 1)) == 0;
  }
  SC_HOT static double mul_down(double a, double b) {
    // The common case first, with one branch: floats (or closed results), a normal product.
    {
      const double p = a * b, m = std::fabs(p);
      if ((short_significand(a) & short_significand(b) & (m >= 0x1p-1022) & (m <= 0x1.fffffffffffffp1023)) != 0)
          [[likely]]
        return p;
    }
    return mul_down_slow(a, b);
  }
  [[gnu::noinline, gnu::cold]] static double mul_down_slow(double a, double b) {
    const double p = mul0(a, b);
    if (!std::isfinite(p)) return p;
    // A product that underflowed to 0 has a nonzero exact value of the product's sign.
    if (p == 0) return (a == 0 || b == 0 || (a < 0) == (b < 0)) ? 0.0 : -0x1p-1074;
    // Floats (24 bits) and their closed results multiply exactly in double: no rounding to
    // direct, and an exact one-operation result stays exact. Other products take one double
    // ulp of outward slack instead of the exact error term: beside the gamma_k bound of a
    // segment of two or more operations, that one ulp of double never shows in a float.
    if (short_significand(a) && short_significand(b)) return p;
    return down(p);
  }
  SC_HOT static double mul_up(double a, double b) { return -mul_down(-a, b); }
  // Quotients: the residual a - q*b (exact through product_error) says on which side of q the
  // exact a/b lies. Exactness matters here: at an exact power-of-two quotient the 2.5-ulp
  // widening that follows must use the smaller gap (tests/harness/test_interval.cpp).
  SC_HOT static double div_down(double a, double b) {
    const double q = a / b, aq = std::fabs(q);
    // Away from overflow and underflow of the residual's products and of the split of q.
    if (!((aq >= 0x1p-900) & (aq <= 0x1p995) & (std::fabs(b) <= 0x1p995) & (std::fabs(a) >= 0x1p-900))) [[unlikely]]
      return div_down_slow(a, b, q);
    const double r = residual_sign(a, b, q);  // the sign of a - q b
    // a/b < q: one double step towards -inf, on the bits and without a branch (which side
    // the residual falls is data, a coin toss for the branch predictor). q is normal here.
    const uint64_t below = uint64_t((b > 0) ? r < 0 : r > 0), u = std::bit_cast<uint64_t>(q);
    const uint64_t neg = u >> 63;  // towards -inf: magnitude down for q > 0, up for q < 0
    return std::bit_cast<double>(u + (below & neg) - (below & (neg ^ 1)));
  }
  // A double of the sign of a - q b (zero when it is zero), q = fl(a / b). For a divisor of at
  // most 26 significant bits (floats, closed results): q = qh + ql with qh of 26 bits
  // (Veltkamp), qh b and ql b are exact (<= 53 bits, far from underflow for |a| >= 2^-900),
  // a - qh b is exact (Sterbenz: qh b is within 2^-25 of a), and the
  // difference of two exact doubles rounded to nearest keeps the sign of the exact one.
  // Other divisors take Dekker's exact product error.
  SC_HOT static double residual_sign(double a, double b, double q) {
    if (short_significand(b)) [[likely]] {
      constexpr double split = 134217729.0;  // 2^27 + 1
      const double c = split * q, qh = c - (c - q), ql = q - qh;
      return (a - qh * b) - ql * b;
    }
    const double p = q * b;
    return (a - p) - product_error(q, b, p);  // a - p is exact (Sterbenz)
  }
  [[gnu::noinline, gnu::cold]] static double div_down_slow(double a, double b, double q) {
    if (!std::isfinite(q) || q == 0) return q == 0 && a != 0 && (a < 0) != (b < 0) ? -0x1p-1074 : q;
    return down(q);
  }
  SC_HOT static double div_up(double a, double b) { return -div_down(-a, b); }
  // Generic outward slack for results of libm functions, whose rounding is not known exactly.
  SC_HOT static double down(double x) {
    return std::isinf(x) ? x : x - (std::fabs(x) * 0x1p-52 + 0x1p-1074);
  }
  SC_HOT static double up(double x) { return std::isinf(x) ? x : x + (std::fabs(x) * 0x1p-52 + 0x1p-1074); }
  // Correctly rounded sqrt (IEEE), directed by the residual q*q - x.
  static double sqrt_down(double x) {
    const double q = std::sqrt(x);
    if (!std::isfinite(q) || q == 0) return q;
    if (x > 0x1p1000 || x < 0x1p-900) return down(q);
    const double p = q * q;
    return ((p - x) + product_error(q, q, p)) > 0 ? next_down(q) : q;  // q*q > x
  }
  static double sqrt_up(double x) {
    const double q = std::sqrt(x);
    if (!std::isfinite(q) || q == 0) return q;
    if (x > 0x1p1000 || x < 0x1p-900) return up(q);
    const double p = q * q;
    return ((p - x) + product_error(q, q, p)) < 0 ? next_up(q) : q;
  }
  // 1/sqrt(x) bounded below / above. In double, y = 1 / sqrt(x) is two correctly rounded
  // operations, within 2^-52 (1 + 2^-52) of the exact value, so y (1 -+ 2^-51), itself
  // rounded to nearest, is on the right side. The exact value is a double only where x is an
  // even power of two (1/sqrt(x) is rational only for a square, and a binary fraction only
  // for a power of 4): there y is exact and kept, so that the 2-ulp widening that follows
  // takes the smaller gap at the power of two. Elsewhere y (1 -+ 2^-51) may admit one float
  // more than the exact bound would, at an edge that falls within 2^-51 of a float: a
  // superset, never a subset. Far from 1 (where the scaled terms could underflow) and at 0
  // and inf, the residual-directed sqrt and division.
  static constexpr double kRsqrtSide = 0x1p-51;
  SC_HOT static double rsqrt_down(double x) { return rsqrt_bound(x, -kRsqrtSide); }
  SC_HOT static double rsqrt_up(double x) { return rsqrt_bound(x, kRsqrtSide); }
  SC_HOT static double rsqrt_bound(double x, double side) {
    if ((x >= 0x1p-1000) & (x <= 0x1p1000)) [[likely]] {
      return interval_rule::rsqrt_side(1 / std::sqrt(x), std::bit_cast<uint64_t>(x), side);
    }
    return rsqrt_slow(x, side);
  }
  [[gnu::noinline]] static double rsqrt_slow(double x, double side) {
    return side < 0 ? div_down(1, sqrt_up(x)) : div_up(1, sqrt_down(x));
  }
  // [lo, hi] widened by n binary32 ulp of every exact value inside it. ulp_of is monotone in
  // |x|, so the ulp at the larger magnitude serves both ends; for a single point it is the
  // point's own ulp (with the smaller gap at a power of two). Infinities stay.
  SC_HOT static std::pair<double, double> widen(double lo, double hi, double n) {
    const double m = std::max(std::fabs(lo), std::fabs(hi));
    const uint64_t mb = std::bit_cast<uint64_t>(m);
    if ((mb > float_line::kFloatMinBits) & (mb < 0x47f0000000000000)) [[likely]] {
      // m in (2^-126, 2^128), both bounds finite: ulp_of(m) on the bits.
      const double u = n * interval_rule::float_ulp(m, mb);
      return {lo - u, hi + u};
    }
    const double u = std::isinf(m) ? 0 : n * ulp_of(m);
    return {std::isinf(lo) ? lo : lo - u, std::isinf(hi) ? hi : hi + u};
  }

  SC_HOT friend Interval operator-(const Interval& a) {
    Interval r = a;
    r.v = -a.v; r.lo = -a.hi; r.hi = -a.lo;
    r.nonneg = a.lo == 0 && a.hi == 0;
    return r;
  }
  // Inside a segment. The bounds of a result of one operation on closed operands (ops == 1) are
  // rounded outward exactly: closing it applies no any-order bound, so they decide the floats
  // "either neighbour of the exact value" allows. A result of two or more operations is closed
  // with gamma_(ops-1) * mag >= 2^-23 mag: its bounds are propagated rounded to nearest, which
  // is branch-free, and `closed()` adds ops * 2^-52 * mag for those roundings. That covers
  // them: each rounding of a bound is below 2^-53 of a magnitude that mag dominates (every
  // |bound| <= mag of its operation), and an error carried into a sum or product grows by
  // the other operand's magnitude no more than mag does (Higham's argument again, for the
  // double roundings), so a bound of `ops` operations is within ops * 2^-52 * mag of the
  // exact interval bound (second-order terms included in the factor 2).
  SC_HOT friend Interval operator+(const Interval& a, const Interval& b) {
    // x + 0 is exactly x when the 0 is exact (a closed zero: an input of 0, or a product with
    // a closed zero factor, see multiply): "the exact value when representable", in whatever
    // order a driver adds it, fused or not (fma(0, y, x) = x for finite y). Its monomial is
    // zero in every evaluation, so it adds neither a rounding nor a term: an addition that
    // joins it to the rest of the segment is exact, and the additions left to round the
    // other monomials are those of the segment without it. Without this rule, ref_depth +
    // dz_du * ox + dz_dv * oy with a flat receiver (dz = 0) was charged two roundings, and
    // blocker_search's `>` at a texel's exact depth was undecided (as was prepare_shadow_proj's
    // `> 1e-12` for a determinant of exactly 1e-12 through 1 * x + 0 * y + 0 * z).
    if (exact_zero(b)) [[unlikely]] {
      Interval r = a;
      r.v = a.v + b.v;
      return r;
    }
    if (exact_zero(a)) [[unlikely]] {
      Interval r = b;
      r.v = a.v + b.v;
      return r;
    }
    Interval r;
    r.v = a.v + b.v;
    if (a.ops + b.ops == 0) {
      r.lo = add_down(a.lo, b.lo);
      r.hi = add_up(a.hi, b.hi);
    } else {
      r.lo = a.lo + b.lo;
      r.hi = a.hi + b.hi;
    }
    interval_rule::sum_counts(a, b, r);
    r.nan = a.nan | b.nan | std::isnan(r.lo) | std::isnan(r.hi);
    r.nonneg = a.nonneg & b.nonneg;
    return r;
  }
  SC_HOT friend Interval operator-(const Interval& a, const Interval& b) { return a + (-b); }
  SC_HOT friend Interval operator*(const Interval& an, const Interval& bn) {
    // A product of two sums is closed first: multiplying one out would square the magnitude
    // of the any-order bound, and no compiler distributes a sum over a sum (it only adds
    // operations). Distributing one factor over one sum stays covered.
    const bool same = &an == &bn;
    if ((an.terms > 1) & (bn.terms > 1)) {
      const Interval a = an.closed();
      return same ? multiply(a, a, true) : multiply(a, bn.closed(), false);
    }
    return multiply(an, bn, same);
  }

 private:
  SC_HOT static Interval multiply(const Interval& a, const Interval& b, bool same) {
    // 0 * x is exactly +-0 for every finite x: nothing is rounded ("the exact value when
    // representable", precision.md) and no intermediate is nonzero to be flushed, in whatever
    // order a driver evaluates the product. So a closed zero (an input of 0, or a result known
    // to be exactly 0) times a finite operand is a closed zero, not a segment whose closing
    // adds a rounding bound and 2^-126 per operation for flushed denormals: that slack made
    // sample_ggx_vndf's `lensq > 0.0` undecided at normal incidence (alpha * 0), so its
    // fallback tangent went unjudged. mag <= 2^127: the other operand stays finite however its
    // own roundings fall.
    if ((exact_zero(a) & finite_operand(b)) | (exact_zero(b) & finite_operand(a))) [[unlikely]] {
      Interval z(0.0);
      z.v = a.v * b.v;
      return z;
    }
    Interval r;
    r.v = a.v * b.v;
    const bool closed_operands = (a.ops + b.ops) == 0;
    // Floats multiply exactly in double (24 + 24 bits; magnitudes within 2^-298 and 2^256), so
    // for closed operands and leaves that are floats the products to nearest are the exact
    // ones: the "either neighbour" bounds of a one-operation segment need no directed
    // rounding. Other closed operands (a double that is not a float) take it.
    if (closed_operands && !floats_only(a, b)) [[unlikely]] {
      const Bounds d = directed_bounds(a.lo, a.hi, b.lo, b.hi, same);
      r.lo = d.lo;
      r.hi = d.hi;
      r.nonneg = same | (a.nonneg & b.nonneg);
    } else if (same) {
      // x * x of one operand: the square's range, not the product of two independent ranges.
      const double al = std::fabs(a.lo), ah = std::fabs(a.hi);
      const double small = std::min(al, ah), large = std::max(al, ah);
      r.lo = (a.lo <= 0) & (a.hi >= 0) ? 0 : small * small;
      r.hi = large * large;
      r.nonneg = true;
    } else {
      // Products of bounds to nearest, no 0 * inf guard: a NaN bound needs a 0 bound times an
      // infinite one, and then `nan` is set below (contains0 and an infinite magnitude).
      if (a.lo >= 0 && b.lo >= 0) {  // the common case of the library's [0, 1] quantities
        r.lo = a.lo * b.lo;
        r.hi = a.hi * b.hi;
      } else if (a.lo >= 0 && b.hi <= 0) {
        r.lo = a.hi * b.lo;
        r.hi = a.lo * b.hi;
      } else if (a.hi <= 0 && b.lo >= 0) {
        r.lo = a.lo * b.hi;
        r.hi = a.hi * b.lo;
      } else {
        const Bounds h = nearest_hull(a.lo, a.hi, b.lo, b.hi);
        r.lo = h.lo;
        r.hi = h.hi;
      }
      r.nonneg = a.nonneg & b.nonneg;
    }
    interval_rule::product_counts(a, b, r);
    // 0 * inf may be in the set: an infinite magnitude (a superset of an infinite bound) times
    // an operand containing 0.
    constexpr double inf = std::numeric_limits<double>::infinity();
    r.nan = a.nan | b.nan;
    if (std::max(a.mag, b.mag) == inf) [[unlikely]]
      // Whether the other operand can be 0 on the GPU is asked of its closed range: an open
      // segment's bounds leave out the rounding and the flushed denormals its closing adds,
      // and a product of tiny factors (alpha = roughness^2 = 2^-252 at roughness 2^-126, which
      // a driver flushes to 0) is 0 on the GPU though its open bounds exclude 0.
      r.nan |= ((a.mag == inf) & contains0(b.closed())) | ((b.mag == inf) & contains0(a.closed()));
    return r;
  }
  SC_HOT static bool exact_zero(const Interval& x) { return (x.ops == 0) & (x.lo == 0) & (x.hi == 0) & !x.nan; }
  // Finite in every evaluation: no partial result of its open segment can overflow either
  // (0 * inf is NaN).
  SC_HOT static bool finite_operand(const Interval& x) { return !x.nan & (x.mag <= 0x1p127) & !x.may_overflow(); }
  // An operand that straddles 0 (rare in the library): all four products of bounds.
  [[gnu::noinline]] static Bounds nearest_hull(double alo, double ahi, double blo, double bhi) {
    // Rounding to nearest is monotone: the extreme rounded products are the rounded
    // extreme products.
    const double p0 = mul0n(alo, blo), p1 = mul0n(alo, bhi);
    const double p2 = mul0n(ahi, blo), p3 = mul0n(ahi, bhi);
    return {std::min(std::min(p0, p1), std::min(p2, p3)), std::max(std::max(p0, p1), std::max(p2, p3))};
  }
  [[gnu::noinline]] static Bounds directed_hull(double alo, double ahi, double blo, double bhi) {
    return {std::min(std::min(mul_down(alo, blo), mul_down(alo, bhi)), std::min(mul_down(ahi, blo), mul_down(ahi, bhi))),
            std::max(std::max(mul_up(alo, blo), mul_up(alo, bhi)), std::max(mul_up(ahi, blo), mul_up(ahi, bhi)))};
  }
  SC_HOT static bool floats_only(const Interval& a, const Interval& b) {
    const uint64_t low = (std::bit_cast<uint64_t>(a.lo) | std::bit_cast<uint64_t>(a.hi) |
                          std::bit_cast<uint64_t>(b.lo) | std::bit_cast<uint64_t>(b.hi)) & float_line::kLow29;
    return (low == 0) & (a.mag <= 0x1.fffffep127) & (b.mag <= 0x1.fffffep127);
  }
  // One product of closed operands that are not all floats: bounds rounded outward exactly.
  [[gnu::noinline]] static Bounds directed_bounds(double alo, double ahi, double blo, double bhi, bool same) {
    if (same) {
      const double al = std::fabs(alo), ah = std::fabs(ahi);
      const double small = std::min(al, ah), large = std::max(al, ah);
      return {(alo <= 0 && ahi >= 0) ? 0 : mul_down(small, small), mul_up(large, large)};
    }
    if (alo >= 0 && blo >= 0) return {mul_down(alo, blo), mul_up(ahi, bhi)};
    if (alo >= 0 && bhi <= 0) return {mul_down(ahi, blo), mul_up(alo, bhi)};
    if (ahi <= 0 && blo >= 0) return {mul_down(alo, bhi), mul_up(ahi, blo)};
    return directed_hull(alo, ahi, blo, bhi);
  }

 public:
  // x / y: interval_rule::kDivisionUlp for a divisor in range (interval_rule::divisor_in_range).
  SC_HOT friend Interval operator/(const Interval& an, const Interval& bn) {
    const Interval a = an.closed(), b = bn.closed();
    const double v = a.v / b.v;
    if (a.nan || b.nan || !interval_rule::divisor_in_range(b.lo, b.hi) || isinf(a)) return anything(v);
    double lo, hi;
    if (a.lo >= 0 && b.lo > 0) {  // both positive
      if (floats_only(a, b)) [[likely]] {
        // Quotients of floats need no directed rounding here (see quotient_hull).
        lo = a.lo / b.hi;
        hi = a.hi / b.lo;
      } else {
        lo = div_down(a.lo, b.hi);
        hi = div_up(a.hi, b.lo);
      }
    } else {
      const Bounds h = quotient_hull(a.lo, a.hi, b.lo, b.hi);
      lo = h.lo;
      hi = h.hi;
    }
    const auto [wlo, whi] = widen(lo, hi, interval_rule::kDivisionUlp);
    return finish(v, wlo, whi, true);
  }
  // Why a quotient of two floats, rounded to nearest, gives the same allowed floats as the
  // exact quotient once it is widened by 2.5 ulp and rounded inward (finish). Let q = a/b,
  // a = A 2^p, b = B 2^q' with integers A < 2^24 and 2^23 <= B < 2^24 (b is normal: the
  // rule's range), q in [2^e, 2^(e+1)). The bound q - 2.5 ulp turns into a different float
  // only if a float F lies between the exact and the computed bound, i.e. q is within the
  // computing error of F + 2.5 ulp, a point of the grid k 2^(e-24) (F's own ulp is ulp or
  // ulp / 2). But q - k 2^(e-24) = (A 2^(p - q' - e + 24) - k B) 2^(e-24) / B, and
  // 2^(p - q' - e) >= B / A > 1/2 makes p - q' - e + 24 >= 24, so the bracket is an
  // integer: q is either on the grid (then it has at most 25 significant bits, the division
  // and the subtraction of 2.5 ulp are exact) or at least 2^(e-24) / 2^24 = 2^-48 q away
  // from it. The computed bound is within 2^-52 q (the division and the subtraction, 2^-53
  // each) of the exact one: never across a float. The same keeps it on the right side of a
  // power of two, where widen's ulp changes. The same holds for 1 / y in sqrt.
  // (inversesqrt has no such gap: 1 / sqrt(a) can come within 2^-72 of a float, so its
  // bounds keep their directed slack.)
  [[gnu::noinline]] static Bounds quotient_hull(double alo, double ahi, double blo, double bhi) {
    return {std::min(std::min(div_down(alo, blo), div_down(alo, bhi)), std::min(div_down(ahi, blo), div_down(ahi, bhi))),
            std::max(std::max(div_up(alo, blo), div_up(alo, bhi)), std::max(div_up(ahi, blo), div_up(ahi, bhi)))};
  }

  SC_HOT friend bool isinf(const Interval& a) { return std::isinf(a.lo) | std::isinf(a.hi); }
  SC_HOT friend bool contains0(const Interval& a) { return (a.lo <= 0) & (a.hi >= 0); }

  // An interval whose allowed set is everything (NaN possible, or a rule gives no bound).
  static Interval anything(double v) {
    Interval r(v);
    r.nan = true;
    r.lo = -std::numeric_limits<double>::infinity();
    r.hi = std::numeric_limits<double>::infinity();
    r.nonneg = false;
    return r;
  }
  // A closed result of a non-polynomial operation whose rule allows every float within
  // [lo, hi] ("within N ulp of the exact value", "absolute error below E"). The result is a
  // float, so the bounds are rounded inward to the float line: no allowed float is lost and
  // none outside the rule is admitted. Beyond the largest float the result may be infinite;
  // a denormal result may be flushed to zero.
  SC_HOT static Interval finish(double v, double lo, double hi, bool may_underflow) {
    {
      // Inward in the normal float range: lo up, hi down; nothing to flush or clamp there.
      const uint64_t ul = std::bit_cast<uint64_t>(lo), uh = std::bit_cast<uint64_t>(hi);
      const double flo = float_line::float_up_bits(ul), fhi = float_line::float_down_bits(uh);
      if (float_line::in_float_normal_range(ul) & float_line::in_float_normal_range(uh) & (flo <= fhi))
          [[likely]]
        return range(flo, fhi, v);
    }
    const Bounds b = finish_slow(lo, hi, may_underflow);
    return range(b.lo, b.hi, v);
  }
  [[gnu::noinline]] static Bounds finish_slow(double lo, double hi, bool may_underflow) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    constexpr double big = 0x1.fffffep127;
    double flo = lo < -big ? -inf : float_line::to_float_up(lo);
    double fhi = hi > big ? inf : float_line::to_float_down(hi);
    if (flo > fhi) [[unlikely]] {  // no float inside: keep the two around it
      flo = float_line::to_float_down(lo);
      fhi = float_line::to_float_up(hi);
    }
    if (may_underflow) {
      if (flo > 0 && flo < 0x1p-126) flo = 0;
      if (fhi < 0 && fhi > -0x1p-126) fhi = 0;
    }
    return {flo, fhi};
  }

 private:
  // Products of bounds where 0 * inf means 0 (an endpoint 0 is an exact zero).
  SC_HOT static double mul0(double x, double y) { return (x == 0 || y == 0) ? 0.0 : x * y; }
  // The same without a branch, for bounds propagated to nearest: a NaN product of bounds is
  // 0 * inf (mul0's 0) or comes from a NaN bound, which has set `nan` already. The sign of a
  // zero bound may differ from mul0's, which no comparison sees.
  SC_HOT static double mul0n(double x, double y) {
    const double p = x * y;
    return p == p ? p : 0.0;
  }
};

// Turns an interval into the set of floats it allows: [first, last] on the float line.
struct AllowedFloats {
  float first, last;
  bool any;
};
inline AllowedFloats allowed_floats(const Interval& xn) {
  const Interval x = xn.closed();
  if (x.nan) return {-std::numeric_limits<float>::infinity(),
                     std::numeric_limits<float>::infinity(), true};
  return {float_down(x.lo), float_up(x.hi), false};
}

}  // namespace sc

// The GLSL built-ins on Interval: whoever includes the class gets them, as before the split.
#include "reference/numerics/interval_builtins.h"  // IWYU pragma: export
