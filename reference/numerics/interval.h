// The interval scalar: the set of results a conformant Vulkan driver may return.
//
// A reference port run on `Interval` instead of `double` computes, for one input, an enclosure
// [lo, hi] of every value the library's formula may produce on a driver that follows
// ../shared/docs/precision.md, plus a flag for "the set contains NaN" (then any result is
// allowed, precision.md: "If that set contains NaN, any result is allowed"). It also carries
// `v`, the formula evaluated in double: the reference value the ULP statistics are taken from.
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
// u = 2^-23: precision.md lets a correctly rounded operation return either neighbour of the
// exact value, an error below 1 ulp <= 2^-23 |x|. Denormals may be flushed in every
// intermediate (no DenormPreserve): a flushed partial result is off by less than 2^-126, and
// that error is multiplied by whatever multiplies the partial result afterwards.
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

#include <glm/glm.hpp>

#include "reference/numerics/ulp.h"

// The operations are small and called once per operation of a formula per sample: inlining
// them into the port lets the compiler keep the fields in registers (2x on D_GGX).
#define SC_HOT [[gnu::always_inline]] inline

namespace sc {

// What the float format allows, as dEQP's tcu::FloatFormat describes it: binary32, results
// either neighbour of the exact value, denormals possibly flushed, overflow to infinity or to
// the largest float.
struct FloatFormat {
  double unit = 0x1p-23;         // relative error of one correctly rounded operation
  double underflow = 0x1p-126;   // absolute error one operation may add (denormal flush)
  double max_finite = 0x1.fffffep127;
};
inline constexpr FloatFormat kVulkanFloat32{};

namespace interval_detail {
// u / (1 - k u): gamma_k / k, the factor of sum k_i |m_i| when no monomial of a segment
// passes through more than k roundings (see the top of this file). For binary32 and
// k <= 128, k u <= 2^-16 and the factor is below u (1 + 2^-15): one constant for the
// segments of the library, which are far shorter.
constexpr double unit_gamma(int k, double unit) { return unit / (1 - k * unit); }
// double(float_down(x)) and double(float_up(x)) on the bits of x: a double with the low 29
// bits of its significand clear is a float, so in the normal float range rounding to the float
// line towards zero is clearing them, and away from zero is adding 2^29 - 1 first (a carry
// into the exponent gives the next binade's first float, still <= the largest float for
// |x| <= the largest float, a float itself). The sign bit is untouched, so for negative x
// "down" is away from zero. Branch-free there; zero, denormal, overflowing, infinite and NaN
// x take ulp.h's functions.
inline constexpr uint64_t kLow29 = (uint64_t(1) << 29) - 1;
inline constexpr uint64_t kFloatMinBits = 0x3810000000000000;  // 2^-126
inline constexpr uint64_t kFloatMaxBits = 0x47efffffe0000000;  // 0x1.fffffep127
[[gnu::always_inline]] inline bool in_float_normal_range(uint64_t u) {
  return (u & ~(uint64_t(1) << 63)) - kFloatMinBits <= kFloatMaxBits - kFloatMinBits;
}
// The rare paths stay out of line: inlined everywhere they made D_GGX's interval evaluation
// 43 KB of code, more than the instruction cache holds.
[[gnu::noinline, gnu::cold]] inline double to_float_down_slow(double x) { return double(float_down(x)); }
[[gnu::noinline, gnu::cold]] inline double to_float_up_slow(double x) { return double(float_up(x)); }
// In the normal range only: negative x (sign bit set) rounds away from zero. On the bits, for
// uint64_t and for the lanes' vectors of them alike (interval_lanes.h).
template <class U>
[[gnu::always_inline]] inline U float_down_u(U u) {
  return (u + (kLow29 & (uint64_t(0) - (u >> 63)))) & ~kLow29;
}
template <class U>
[[gnu::always_inline]] inline U float_up_u(U u) {
  return (u + (kLow29 & ((u >> 63) - 1))) & ~kLow29;
}
[[gnu::always_inline]] inline double float_down_bits(uint64_t u) { return std::bit_cast<double>(float_down_u(u)); }
[[gnu::always_inline]] inline double float_up_bits(uint64_t u) { return std::bit_cast<double>(float_up_u(u)); }
[[gnu::always_inline]] inline double to_float_down(double x) {
  const uint64_t u = std::bit_cast<uint64_t>(x);
  if (!in_float_normal_range(u)) [[unlikely]] return to_float_down_slow(x);
  return float_down_bits(u);
}
[[gnu::always_inline]] inline double to_float_up(double x) {
  const uint64_t u = std::bit_cast<uint64_t>(x);
  if (!in_float_normal_range(u)) [[unlikely]] return to_float_up_slow(x);
  return float_up_bits(u);
}
// Both ends at once with one test, for [lo, hi] rounded outward: true (and the bounds set)
// when both are in the normal float range, where no flush to zero and no overflow can follow.
[[gnu::always_inline]] inline bool outward_fast(double lo, double hi, double& flo, double& fhi) {
  const uint64_t ul = std::bit_cast<uint64_t>(lo), uh = std::bit_cast<uint64_t>(hi);
  flo = float_down_bits(ul);
  fhi = float_up_bits(uh);
  return in_float_normal_range(ul) & in_float_normal_range(uh);
}
[[gnu::always_inline]] inline double rounding_factor(int k, const FloatFormat& f) {
  if ((k <= 128) & (f.unit == kVulkanFloat32.unit)) [[likely]] return kVulkanFloat32.unit * (1 + 0x1p-15);
  return unit_gamma(k, f.unit);
}
}  // namespace interval_detail

class Interval {
 public:
  // No default member initialisers: GLM keeps vector components in unions, which need a
  // trivially constructible T. Every constructor below sets every field.
  double v;        // the formula in double
  double lo, hi;   // enclosure, rounding of the open segment not yet applied
  double mag;      // sum |m_i| over the monomials of the open segment
  double gmag;     // sum f_i |m_i|: each monomial weighted by its number of leaves
  double pk;       // max_i prod_j max(1, |leaf_ij|): bounds partial results (top of the file)
  int ops;         // rounded + - * in the open segment (shared operands counted per use)
  int terms;       // T, the number of monomials of the open segment (1: a single product)
  bool nan;        // the allowed set contains NaN: anything goes
  bool nonneg;     // every monomial of the open segment is >= 0

  Interval() = default;
  // An exactly known operand (a float input or a float constant of the library). A denormal
  // one may be read as zero: "Denormals may be flushed to zero on input" (precision.md; NVIDIA
  // does, and returns sample_cosine_hemisphere(2^-149, y) = 0 where the unflushed value is
  // -3.7e-23), so it stands for [min(x, 0), max(x, 0)].
  Interval(double x)  // NOLINT: literals and float inputs convert implicitly, as in GLSL
      : v(x), lo(x), hi(x), mag(std::fabs(x)), gmag(std::fabs(x)), pk(std::max(1.0, std::fabs(x))), ops(0), terms(1),
        nan(std::isnan(x)), nonneg(x >= 0) {
    // Branch-free (zero included: min(0, 0) = 0); it costs a flattened evaluation (as the
    // judge runs it) 1-2 ns per sample of D_GGX or F_Schlick.
    const bool tiny = mag < 0x1p-126;
    lo = tiny ? std::min(x, 0.0) : x;
    hi = tiny ? std::max(x, 0.0) : x;
  }
  static Interval range(double lo, double hi, double v) {
    Interval r(v);
    r.lo = lo; r.hi = hi; r.mag = r.gmag = std::max(std::fabs(lo), std::fabs(hi)); r.nonneg = lo >= 0;
    r.pk = std::max(1.0, r.mag);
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
      const double w = std::max(0.0, gmag + double(terms - 3) * mag);  // max: 0 for inf - inf
      const double rnd = w * interval_detail::rounding_factor(ops - 1, f) +
                         (double(ops) * 0x1p-50 * mag + double(ops - 1) * f.underflow * pk * (1 + 0x1p-14));
      rlo = lo - rnd;
      rhi = hi + rnd;
      if (may_overflow(f)) [[unlikely]] return anything(v);
    }
    Interval r;
    r.v = v;
    // A NaN bound comes from inf - inf or 0 * inf in the bounds or magnitudes, where `nan` is
    // normally set already; where it is not (a magnitude that overflowed double), anything.
    r.nan = nan | (rlo != rlo) | (rhi != rhi);
    if (!interval_detail::outward_fast(rlo, rhi, r.lo, r.hi) || f.max_finite != kVulkanFloat32.max_finite)
        [[unlikely]] {
      const Bounds b = outward_slow(rlo, rhi, f);
      r.lo = b.lo;
      r.hi = b.hi;
    }
    if (nonneg) r.lo = std::max(r.lo, 0.0);  // sums and products of non-negative terms stay >= 0
    r.mag = r.gmag = std::max(std::fabs(r.lo), std::fabs(r.hi));
    r.pk = std::max(1.0, r.mag);
    r.ops = 0;
    r.terms = 1;
    r.nonneg = r.lo >= 0;
    return r;
  }

  // Some partial result of the open segment may overflow in some evaluation order: T * pk
  // (top of the file), grown by the roundings on its way ((1 + 2^-23)^128 < 1 + 2^-15), may
  // pass the largest float. A one-operation segment has no partial result but its own, which
  // closing rounds outward to infinity where it overflows.
  SC_HOT bool may_overflow(const FloatFormat& f = kVulkanFloat32) const {
    return (ops > 1) & (double(terms) * pk > f.max_finite * (1 - 0x1p-14));
  }

  // Outward to the float line where a bound is zero, denormal, beyond the largest float or
  // not finite.
  // The out-of-line helpers take and return plain doubles: a reference to an Interval would
  // keep the caller's intervals in memory instead of registers.
  struct Bounds {
    double lo, hi;
  };
  [[gnu::noinline]] static Bounds outward_slow(double rlo, double rhi, const FloatFormat& f) {
    Bounds r{interval_detail::to_float_down(rlo), interval_detail::to_float_up(rhi)};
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
  SC_HOT static double rsqrt_down(double x) { return rsqrt_bound(x, -0x1p-51); }
  SC_HOT static double rsqrt_up(double x) { return rsqrt_bound(x, 0x1p-51); }
  SC_HOT static double rsqrt_bound(double x, double side) {
    if ((x >= 0x1p-1000) & (x <= 0x1p1000)) [[likely]] {
      const double y = 1 / std::sqrt(x);
      const uint64_t u = std::bit_cast<uint64_t>(x);
      const bool power_of_4 = ((u & ((uint64_t(1) << 52) - 1)) == 0) & (((u >> 52) & 1) == 1);
      return power_of_4 ? y : y + y * side;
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
    if ((mb > interval_detail::kFloatMinBits) & (mb < 0x47f0000000000000)) [[likely]] {
      // m in (2^-126, 2^128), both bounds finite: ulp_of(m) = 2^(e - 23) for m in [2^e, 2^(e+1)),
      // the gap below (2^(e - 24)) at a power of two, on the exponent bits.
      const uint64_t pow2 = (mb & ((uint64_t(1) << 52) - 1)) == 0;
      const double u = n * std::bit_cast<double>(((mb >> 52) - 23 - pow2) << 52);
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
    // The monomials of both, as they were (magnitudes to nearest: see closed()).
    r.mag = a.mag + b.mag;
    r.gmag = a.gmag + b.gmag;
    r.pk = std::max(a.pk, b.pk);
    r.ops = a.ops + b.ops + 1;
    r.terms = a.terms + b.terms;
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
    if (closed_operands) {
      r.mag = a.mag * b.mag;  // 0 * inf: see product_counts
      r.gmag = 2 * r.mag;  // one monomial of two leaves
      r.pk = a.pk * b.pk;
      r.terms = 1;
    } else {
      product_counts(a, b, r);
    }
    r.ops = a.ops + b.ops + 1;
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
  // The monomials of a product are the products m_i n_j, of f_i + f_j leaves:
  // sum (f_i + f_j) |m_i n_j| = gmag_a mag_b + mag_a gmag_b (to nearest: see closed()).
  SC_HOT static void product_counts(const Interval& a, const Interval& b, Interval& r) {
    // 0 * inf gives a NaN magnitude, and closed() a NaN bound and `nan` (anything): it needs
    // an infinite magnitude, where `nan` is set already or the set is beyond double anyway.
    r.mag = a.mag * b.mag;
    r.gmag = a.gmag * b.mag + a.mag * b.gmag;
    r.pk = a.pk * b.pk;
    r.terms = a.terms * b.terms;
  }
  SC_HOT static bool floats_only(const Interval& a, const Interval& b) {
    const uint64_t low = (std::bit_cast<uint64_t>(a.lo) | std::bit_cast<uint64_t>(a.hi) |
                          std::bit_cast<uint64_t>(b.lo) | std::bit_cast<uint64_t>(b.hi)) & interval_detail::kLow29;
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
  // x / y: 2.5 ulp for |y| in [2^-126, 2^126] (precision.md); outside that, nothing is promised.
  SC_HOT friend Interval operator/(const Interval& an, const Interval& bn) {
    const Interval a = an.closed(), b = bn.closed();
    const double v = a.v / b.v;
    if (a.nan || b.nan || !divisor_in_range(b) || isinf(a)) return anything(v);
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
    const auto [wlo, whi] = widen(lo, hi, 2.5);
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
      const double flo = interval_detail::float_up_bits(ul), fhi = interval_detail::float_down_bits(uh);
      if (interval_detail::in_float_normal_range(ul) & interval_detail::in_float_normal_range(uh) & (flo <= fhi))
          [[likely]]
        return range(flo, fhi, v);
    }
    const Bounds b = finish_slow(lo, hi, may_underflow);
    return range(b.lo, b.hi, v);
  }
  [[gnu::noinline]] static Bounds finish_slow(double lo, double hi, bool may_underflow) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    constexpr double big = 0x1.fffffep127;
    double flo = lo < -big ? -inf : interval_detail::to_float_up(lo);
    double fhi = hi > big ? inf : interval_detail::to_float_down(hi);
    if (flo > fhi) [[unlikely]] {  // no float inside: keep the two around it
      flo = interval_detail::to_float_down(lo);
      fhi = interval_detail::to_float_up(hi);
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
  // The division rule holds for |y| in [2^-126, 2^126]: the divisor's whole interval must be.
  static bool divisor_in_range(const Interval& b) {
    return (b.lo >= 0x1p-126 && b.hi <= 0x1p126) || (b.hi <= -0x1p-126 && b.lo >= -0x1p126);
  }
};

// GLSL built-ins on intervals, each with its precision.md rule.
namespace math {

inline Interval abs(const Interval& xn) {
  const Interval x = xn.closed();
  if (x.lo >= 0) return x;
  if (x.hi <= 0) return -x;
  Interval r = Interval::range(0, std::max(-x.lo, x.hi), std::fabs(x.v));
  r.nan = x.nan;
  return r;
}
// min, max, clamp are exact.
inline Interval min(const Interval& an, const Interval& bn) {
  const Interval a = an.closed(), b = bn.closed();
  Interval r = Interval::range(std::min(a.lo, b.lo), std::min(a.hi, b.hi), std::fmin(a.v, b.v));
  r.nan = a.nan || b.nan;
  return r;
}
inline Interval max(const Interval& an, const Interval& bn) {
  const Interval a = an.closed(), b = bn.closed();
  Interval r = Interval::range(std::max(a.lo, b.lo), std::max(a.hi, b.hi), std::fmax(a.v, b.v));
  r.nan = a.nan || b.nan;
  return r;
}
inline Interval clamp(const Interval& x, const Interval& lo, const Interval& hi) {
  return min(max(x, lo), hi);
}

// inversesqrt: 2 ulp. Undefined for x < 0 (NaN allowed); inversesqrt(0) is +inf.
// inversesqrt_of(closed x, v) gives the bounds with v as the value carried: sqrt passes its
// own and spares the division and square root of an inner value it never reads.
namespace detail {
SC_HOT Interval inversesqrt_of(const Interval& x, double v) {
  if (x.nan || x.lo < 0) return Interval::anything(v);
  const double lo = Interval::rsqrt_down(x.hi), hi = Interval::rsqrt_up(x.lo);
  const auto [wlo, whi] = Interval::widen(lo, hi, 2);
  return Interval::finish(v, wlo, whi, true);
}
}  // namespace detail
inline Interval inversesqrt(const Interval& xn) {
  const Interval x = xn.closed();
  return detail::inversesqrt_of(x, 1 / std::sqrt(x.v));
}

// sqrt: as 1.0 / inversesqrt(x), i.e. inversesqrt's 2 ulp, then a division's 2.5 ulp. The
// division by inversesqrt(0) = +inf is outside the 2.5-ulp range of the rule; it is taken as
// IEEE's 1 / inf = 0, the value every driver returns for sqrt(0).
inline Interval sqrt(const Interval& xn) {
  const double v = std::sqrt(xn.v);
  const Interval y = detail::inversesqrt_of(xn.closed(), v);
  if (y.nan) return Interval::anything(v);
  // y's bounds are normal floats (finish flushes denormals): their reciprocals to nearest
  // are as good as exact here (Interval::quotient_hull's comment says why).
  const double lo = std::isinf(y.hi) ? 0.0 : 1 / y.hi;
  const double hi = std::isinf(y.lo) ? 0.0 : 1 / y.lo;
  const auto [wlo, whi] = Interval::widen(lo, hi, 2.5);
  // 1 / inf is taken as exactly 0 (see above); a finite reciprocal gets the 2.5 ulp.
  return Interval::finish(v, std::isinf(y.hi) ? 0.0 : wlo, std::isinf(y.lo) ? 0.0 : whi, true);
}

// exp2: 3 + 2|x| ulp. A result whose exact value is below 2^-126 may be flushed to 0; at
// x = -inf the rule's bound is infinite, and the IEEE and GLSL value 0 is taken instead.
// The bounds of each rule are computed by *_of(closed x, v), v being the value the result
// carries: pow passes its own and skips the libm calls of the inner values.
namespace detail {
inline Interval exp2_of(const Interval& x, double v) {
  if (x.nan) return Interval::anything(v);
  // libm's exp2 is within a double ulp, and exact at integers (a power of two).
  auto exact_lo = [](double t) { return t == std::floor(t) ? std::exp2(t) : Interval::down(std::exp2(t)); };
  auto exact_hi = [](double t) { return t == std::floor(t) ? std::exp2(t) : Interval::up(std::exp2(t)); };
  const double lo0 = exact_lo(x.lo), hi0 = exact_hi(x.hi);
  // The rule's 3 + 2|x| ulp, at the larger |x| of the interval; at x = -inf the result is 0.
  const double far = std::max(std::isinf(x.lo) ? 0 : std::fabs(x.lo), std::isinf(x.hi) ? 0 : std::fabs(x.hi));
  auto [lo, hi] = Interval::widen(lo0, hi0, 3 + 2 * far);
  if (std::isinf(x.lo) && x.lo < 0) lo = 0;
  if (std::isinf(x.hi) && x.hi < 0) hi = 0;
  if (lo < 0) lo = 0;  // exp2 is never negative; a rounded result keeps the sign
  return Interval::finish(v, lo, hi, true);
}
inline Interval log2_of(const Interval& x, double v) {
  if (x.nan || x.lo < 0) return Interval::anything(v);
  const double lo0 = std::log2(x.lo), hi0 = x.hi == x.lo ? lo0 : std::log2(x.hi);
  double err = 0;
  if (x.lo <= 2 && x.hi >= 0.5) err = 0x1p-21;
  const double far = std::max(std::isinf(lo0) ? 0 : std::fabs(lo0), std::fabs(hi0));
  if (x.lo < 0.5 || x.hi > 2) err = std::max(err, 3 * ulp_of(far));
  const double lo = std::isinf(lo0) ? lo0 : Interval::down(lo0 - err - std::fabs(lo0) * 0x1p-50);
  const double hi = std::isinf(hi0) ? hi0 : Interval::up(hi0 + err + std::fabs(hi0) * 0x1p-50);
  return Interval::finish(v, lo, hi, false);
}
}  // namespace detail

inline Interval exp2(const Interval& xn) {
  const Interval x = xn.closed();
  return detail::exp2_of(x, std::exp2(x.v));
}

// log2: absolute error < 2^-21 for x in [0.5, 2], 3 ulp outside. Undefined for x < 0;
// log2(0) = -inf.
inline Interval log2(const Interval& xn) {
  const Interval x = xn.closed();
  return detail::log2_of(x, std::log2(x.v));
}

// pow: as exp2(y * log2(x)). Undefined for x < 0, and for x = 0 with y <= 0.
namespace detail {
// The value of pow in double (the interval's v) and in long double (the reference, through
// math.h's pow): for the exponent the library writes (pow(1 - VdotH, 5)), by squaring. Three
// roundings, within 4 units of the type's last place relative, where libm's pow has one:
// at a tenth of pow's cost in double and 1/200 of powl's (490 ns a call) in long double, and
// never visible at float resolution. NaN, infinities, signed zeros and negative x come out as
// pow's.
template <class T>
T pow_value(T x, T y) {
  if (y == 5) {
    const T x2 = x * x;
    return x2 * x2 * x;
  }
  return std::pow(x, y);
}
}  // namespace detail
inline Interval pow(const Interval& x, const Interval& y) {
  const Interval yc = y.closed();
  const double v = detail::pow_value(x.v, y.v);
  const Interval xc = x.closed();
  if (xc.lo <= 0 && yc.lo <= 0) return Interval::anything(v);
  // The inner values are never read (the result carries v): 0 spares their libm calls.
  return detail::exp2_of((yc * detail::log2_of(xc, 0)).closed(), v);
}

}  // namespace math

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


// ---------------------------------------------------------------------------------------------
// Built-ins of the rest of the library (normal, noise, transform, path-tracing sampling), each
// with its precision.md rule. Vector forms take glm::vec<N, Interval, defaultp>, the type the
// ports and the judge use (fixing the qualifier keeps them more specialised than glm's own
// dot/cross/..., which argument-dependent lookup also finds).
namespace math {

// floor: correctly rounded, and floor of a float is a float, so exact. Monotone: the bounds'
// floors bound the set.
inline Interval floor(const Interval& xn) {
  const Interval x = xn.closed();
  Interval r = Interval::range(std::floor(x.lo), std::floor(x.hi), std::floor(x.v));
  r.nan = x.nan;
  return r;
}

// fract(x) = x - floor(x), correctly rounded (either float neighbour of the exact value).
// For x >= 0 the exact value is a float; for x < 0 it may not be (fract(-2^-30) = 1 - 2^-30),
// and rounding up can then give 1.0, so 1.0 is a possible result.
//
// fract is discontinuous at every integer. Over an interval [lo, hi] with no integer in
// (lo, hi] the allowed set is one range; with one integer n in (lo, hi] it is the union
// [fract(lo), fract(largest float < n)] U [0, hi - n] of two ranges that an interval cannot
// hold. `fract_pieces` returns the pieces, so a judge that knows its value is circular (noise)
// keeps both; `fract` returns their hull, which is honest (a superset) but loose. An interval
// spanning two or more integers gives the whole [0, 1].
struct FractPieces {
  Interval piece[2];
  int count;  // 1 or 2
};
inline FractPieces fract_pieces(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = x.v - std::floor(x.v);
  FractPieces p;
  p.count = 1;
  if (x.nan || isinf(x)) {  // fract(inf) is NaN
    p.piece[0] = Interval::anything(v);
    return p;
  }
  // The exact fract of a float bound, computed in double: exact, since a float's fraction
  // bits fit a double's significand. Rounded outward to the float line (either neighbour).
  auto piece = [v](double a, double b) {
    Interval r = Interval::range(double(float_down(a)), double(float_up(b)), v);
    return r;
  };
  const double fl = std::floor(x.lo), fh = std::floor(x.hi);
  if (fl == fh) {
    p.piece[0] = piece(x.lo - fl, x.hi - fl);
  } else if (fh == fl + 1) {
    // The floats of [lo, fh) and of [fh, hi]; the largest float below fh is the step below it.
    const double below = double(float_next_down(float(fh)));
    p.piece[0] = piece(x.lo - fl, below - fl);
    p.piece[1] = piece(0.0, x.hi - fh);
    p.count = 2;
  } else {
    p.piece[0] = Interval::range(0.0, 1.0, v);
  }
  return p;
}
inline Interval fract(const Interval& x) {
  const FractPieces p = fract_pieces(x);
  if (p.count == 1) return p.piece[0];
  Interval r = Interval::range(std::min(p.piece[0].lo, p.piece[1].lo),
                               std::max(p.piece[0].hi, p.piece[1].hi), p.piece[0].v);
  return r;
}

// sin, cos: absolute error <= 2^-11, and only for arguments in [-pi, pi]; outside, nothing is
// promised (anything). The float nearest pi, 3.14159274, is above pi, so sin(float(PI)) is
// already unconstrained: the library keeps its angles inside with the float below pi.
// The exact range over [lo, hi] comes from the endpoints and the extrema inside (double libm
// within a double ulp, widened by `down`/`up`), then 2^-11 either side. The result is not
// clamped to [-1, 1]: the rule allows 1 + 2^-11.
namespace detail {
inline bool in_sin_domain(const Interval& x) {
  // Floats are never within 1e-7 of pi, so double pi (below the real pi by 1.2e-16) decides
  // membership of every float exactly.
  return !x.nan && x.lo >= -3.141592653589793 && x.hi <= 3.141592653589793;
}
inline Interval trig_finish(double v, double lo, double hi) {
  return Interval::finish(v, Interval::down(lo) - 0x1p-11, Interval::up(hi) + 0x1p-11, false);
}
}  // namespace detail
inline Interval sin(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = std::sin(x.v);
  if (!detail::in_sin_domain(x)) return Interval::anything(v);
  constexpr double half_pi = 1.5707963267948966;
  double lo = std::min(std::sin(x.lo), std::sin(x.hi)), hi = std::max(std::sin(x.lo), std::sin(x.hi));
  if (x.lo <= half_pi && x.hi >= half_pi) hi = 1;
  if (x.lo <= -half_pi && x.hi >= -half_pi) lo = -1;
  return detail::trig_finish(v, lo, hi);
}
inline Interval cos(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = std::cos(x.v);
  if (!detail::in_sin_domain(x)) return Interval::anything(v);
  double lo = std::min(std::cos(x.lo), std::cos(x.hi)), hi = std::max(std::cos(x.lo), std::cos(x.hi));
  if (x.lo <= 0 && x.hi >= 0) hi = 1;
  return detail::trig_finish(v, lo, hi);
}

// mix(x, y, a): as x * (1 - a) + y * a, a polynomial: the segment bound covers every order
// and the lerp forms a driver may rewrite it to.
inline Interval mix(const Interval& x, const Interval& y, const Interval& a) {
  return x * (Interval(1.0) - a) + y * a;
}

// smoothstep(e0, e1, x): as t * t * (3 - 2 t) with t = clamp((x - e0) / (e1 - e0), 0, 1);
// undefined for e0 >= e1 (anything). t appears in both factors: interval arithmetic loses that
// correlation, so the set is a superset of the reachable values (wider, never narrower).
inline Interval smoothstep(const Interval& e0, const Interval& e1, const Interval& x) {
  const Interval a = e0.closed(), b = e1.closed();
  const double v = [&] {
    const double t = std::clamp((x.v - a.v) / (b.v - a.v), 0.0, 1.0);
    return t * t * (3 - 2 * t);
  }();
  if (a.nan || b.nan || a.hi >= b.lo) return Interval::anything(v);
  const Interval t = clamp((x - a) / (b - a), Interval(0.0), Interval(1.0));
  Interval r = t * t * (Interval(3.0) - Interval(2.0) * t);
  r.v = v;
  return r;
}

// dot(x, y): as the sum of x_i * y_i in any order: one polynomial segment of N monomials of
// two leaves, each through at most 1 + (N - 1) roundings in any summation order or fusion
// (the bound at the top of this file: 2 before the last for N = 3). dot(x, x) squares
// each component (the same operand), so its monomials are known non-negative.
template <int N>
Interval dot(const glm::vec<N, Interval, glm::defaultp>& x, const glm::vec<N, Interval, glm::defaultp>& y) {
  Interval s = x[0] * y[0];
  for (int i = 1; i < N; ++i) s = s + x[i] * y[i];
  return s;
}
// length(x): as sqrt(dot(x, x)).
template <int N>
Interval length(const glm::vec<N, Interval, glm::defaultp>& x) {
  return sqrt(dot(x, x));
}
// normalize(x): as x * inversesqrt(dot(x, x)); undefined at x = 0 (inversesqrt(0) = inf,
// times 0: the product's NaN flag says anything).
template <int N>
glm::vec<N, Interval, glm::defaultp> normalize(const glm::vec<N, Interval, glm::defaultp>& x) {
  const Interval r = inversesqrt(dot(x, x));
  glm::vec<N, Interval, glm::defaultp> out;
  for (int i = 0; i < N; ++i) out[i] = x[i] * r;
  return out;
}
// cross(x, y): as differences of products, x.y * y.z - y.y * x.z, ...
inline glm::vec<3, Interval, glm::defaultp> cross(const glm::vec<3, Interval, glm::defaultp>& x,
                                                  const glm::vec<3, Interval, glm::defaultp>& y) {
  return {x.y * y.z - y.y * x.z, x.z * y.x - y.z * x.x, x.x * y.y - y.x * x.y};
}

}  // namespace math

}  // namespace sc
