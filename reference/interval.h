// The interval scalar: the set of results a conformant Vulkan driver may return.
//
// A reference port run on `Interval` instead of `double` computes, for one input, an enclosure
// [lo, hi] of every value the library's formula may produce on a driver that follows
// ../shared/docs/precision.md, plus a flag for "the set contains NaN" (then any result is
// allowed, precision.md: "If that set contains NaN, any result is allowed"). It also carries
// `v`, the formula evaluated in double: the reference value the ULP statistics are taken from.
//
// How rewrites are covered. A driver may re-associate, commute, distribute and contract (fuse
// a*b + c) any expression not marked `precise`. Between two non-polynomial operations
// (division, inversesqrt, exp2, log2, min/max, ...) an expression is a polynomial in its
// operands; whatever tree a driver evaluates it with, each monomial of the expanded polynomial
// passes through at most k rounded operations, k being the number of + - * of the expression as
// written (a rewrite by re-association or distribution does not lengthen the path of a
// monomial; fusing removes roundings). Each rounding multiplies by (1 + d), |d| <= u, so
// (Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., sec. 3.1 and 3.5):
//
//     |computed - exact| <= gamma_k * |E|,   gamma_k = k u / (1 - k u),
//
// where |E| (`mag`) is the polynomial evaluated with the absolute value of every monomial. That
// bound holds for every evaluation order at once. So inside such a "segment" [lo, hi] is
// propagated without rounding (exact interval arithmetic over the operands' own intervals),
// `mag` and `ops` are accumulated, and the rounding term gamma_k * mag is applied once, when
// the segment ends (`close()`), at a non-polynomial operation or at the result.
//
// u = 2^-23: precision.md lets a correctly rounded operation return either neighbour of the
// exact value, an error below 1 ulp <= 2^-23 |x|. Denormals may be flushed in every
// intermediate (no DenormPreserve), which adds up to 2^-126 absolute per operation.
//
// Not covered: rewrites that change the non-polynomial operations themselves (x / c turned
// into x * (1/c) stays inside the 2.5 ulp of division on every driver we know, but the rules
// do not say so), and cancellation-free sign reasoning is applied only where every monomial is
// non-negative (`nonneg`).
//
// The double arithmetic inside is rounded to nearest; every bound is widened outward by one
// double ulp per step (`down`/`up`), which is what directed rounding would give, without
// changing the FPU mode.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "harness/ulp.h"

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

class Interval {
 public:
  // No default member initialisers: GLM keeps vector components in unions, which need a
  // trivially constructible T. Every constructor below sets every field.
  double v;        // the formula in double
  double lo, hi;   // enclosure, rounding of the open segment not yet applied
  double mag;      // |E| of the open segment
  int ops;         // rounded + - * in the open segment
  bool nan;        // the allowed set contains NaN: anything goes
  bool nonneg;     // every monomial of the open segment is >= 0

  Interval() = default;
  // An exactly known operand (a float input or a float constant of the library).
  Interval(double x)  // NOLINT: literals and float inputs convert implicitly, as in GLSL
      : v(x), lo(x), hi(x), mag(std::fabs(x)), ops(0), nan(std::isnan(x)), nonneg(x >= 0) {}
  static Interval range(double lo, double hi, double v) {
    Interval r(v);
    r.lo = lo; r.hi = hi; r.mag = std::max(std::fabs(lo), std::fabs(hi)); r.nonneg = lo >= 0;
    return r;
  }

  // Ends the open segment: applies the any-order rounding bound and clamps what the float
  // format cannot represent. The result is an operand of the next segment.
  Interval closed(const FloatFormat& f = kVulkanFloat32) const {
    Interval r = *this;
    if (ops > 0) {
      const double k = ops;
      const double gamma = k * f.unit / (1 - k * f.unit);
      const double rnd = up(gamma * mag + k * f.underflow);
      r.lo = down(lo - rnd);
      r.hi = up(hi + rnd);
      if (nonneg && r.lo < 0) r.lo = 0;  // sums and products of non-negative terms stay >= 0
    }
    if (r.hi > f.max_finite) r.hi = std::numeric_limits<double>::infinity();
    if (r.lo < -f.max_finite) r.lo = -std::numeric_limits<double>::infinity();
    r.mag = std::max(std::fabs(r.lo), std::fabs(r.hi));
    r.ops = 0;
    r.nonneg = r.lo >= 0;
    return r;
  }

  // Doubles are rounded to nearest; these widen a bound by one double ulp (directed rounding).
  static double down(double x) { return x - (std::fabs(x) * 0x1p-52 + 0x1p-1074); }
  static double up(double x) { return x + (std::fabs(x) * 0x1p-52 + 0x1p-1074); }

  friend Interval operator-(const Interval& a) {
    Interval r = a;
    r.v = -a.v; r.lo = -a.hi; r.hi = -a.lo;
    r.nonneg = a.lo == 0 && a.hi == 0;
    return r;
  }
  friend Interval operator+(const Interval& a, const Interval& b) {
    Interval r(0.0);
    r.v = a.v + b.v;
    r.lo = down(a.lo + b.lo);
    r.hi = up(a.hi + b.hi);
    r.mag = up(a.mag + b.mag);
    r.ops = a.ops + b.ops + 1;
    r.nan = a.nan || b.nan || std::isnan(r.lo) || std::isnan(r.hi);
    r.nonneg = a.nonneg && b.nonneg;
    return r;
  }
  friend Interval operator-(const Interval& a, const Interval& b) { return a + (-b); }
  friend Interval operator*(const Interval& a, const Interval& b) {
    Interval r(0.0);
    r.v = a.v * b.v;
    if (&a == &b) {
      // x * x of one operand: the square's range, not the product of two independent ranges.
      const double l2 = mul0(a.lo, a.lo), h2 = mul0(a.hi, a.hi);
      r.lo = (a.lo <= 0 && a.hi >= 0) ? 0 : down(std::min(l2, h2));
      r.hi = up(std::max(l2, h2));
      r.nonneg = true;
    } else {
      const double p1 = mul0(a.lo, b.lo), p2 = mul0(a.lo, b.hi), p3 = mul0(a.hi, b.lo),
                   p4 = mul0(a.hi, b.hi);
      r.lo = down(std::min(std::min(p1, p2), std::min(p3, p4)));
      r.hi = up(std::max(std::max(p1, p2), std::max(p3, p4)));
      r.nonneg = a.nonneg && b.nonneg;
    }
    r.mag = up(mul0(a.mag, b.mag));
    r.ops = a.ops + b.ops + 1;
    r.nan = a.nan || b.nan || ((isinf(a) && contains0(b)) || (isinf(b) && contains0(a)));
    return r;
  }
  // x / y: 2.5 ulp for |y| in [2^-126, 2^126] (precision.md); outside that, nothing is promised.
  friend Interval operator/(const Interval& an, const Interval& bn) {
    const Interval a = an.closed(), b = bn.closed();
    const double v = a.v / b.v;
    if (a.nan || b.nan || !divisor_in_range(b) || isinf(a)) return anything(v);
    const double q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
    double lo = std::min(std::min(q1, q2), std::min(q3, q4));
    double hi = std::max(std::max(q1, q2), std::max(q3, q4));
    return finish(v, down(lo - 2.5 * ulp_of(lo)), up(hi + 2.5 * ulp_of(hi)), true);
  }

  friend bool isinf(const Interval& a) { return std::isinf(a.lo) || std::isinf(a.hi); }
  friend bool contains0(const Interval& a) { return a.lo <= 0 && a.hi >= 0; }

  // An interval whose allowed set is everything (NaN possible, or a rule gives no bound).
  static Interval anything(double v) {
    Interval r(v);
    r.nan = true;
    r.lo = -std::numeric_limits<double>::infinity();
    r.hi = std::numeric_limits<double>::infinity();
    r.nonneg = false;
    return r;
  }
  // A closed result [lo, hi] of a non-polynomial operation; denormal results may be flushed.
  static Interval finish(double v, double lo, double hi, bool may_underflow) {
    if (may_underflow) {
      if (lo > 0 && lo < 0x1p-126) lo = 0;
      if (hi < 0 && hi > -0x1p-126) hi = 0;
    }
    Interval r = range(lo, hi, v);
    return r.closed();
  }

 private:
  // Products of bounds where 0 * inf means 0 (an endpoint 0 is an exact zero).
  static double mul0(double x, double y) { return (x == 0 || y == 0) ? 0.0 : x * y; }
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
inline Interval inversesqrt(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = 1 / std::sqrt(x.v);
  if (x.nan || x.lo < 0) return Interval::anything(v);
  const double lo = Interval::down(1 / std::sqrt(x.hi)), hi = Interval::up(1 / std::sqrt(x.lo));
  return Interval::finish(v, lo - 2 * ulp_of(lo), hi + 2 * ulp_of(hi), true);
}

// sqrt: as 1.0 / inversesqrt(x), i.e. inversesqrt's 2 ulp, then a division's 2.5 ulp. The
// division by inversesqrt(0) = +inf is outside the 2.5-ulp range of the rule; it is taken as
// IEEE's 1 / inf = 0, the value every driver returns for sqrt(0).
inline Interval sqrt(const Interval& xn) {
  const Interval y = inversesqrt(xn);
  const double v = std::sqrt(xn.v);
  if (y.nan) return Interval::anything(v);
  const double lo = std::isinf(y.hi) ? 0.0 : Interval::down(1 / y.hi);
  const double hi = Interval::up(1 / y.lo);
  return Interval::finish(v, lo == 0 ? 0.0 : lo - 2.5 * ulp_of(lo), hi + 2.5 * ulp_of(hi), true);
}

// exp2: 3 + 2|x| ulp. A result whose exact value is below 2^-126 may be flushed to 0; at
// x = -inf the rule's bound is infinite, and the IEEE and GLSL value 0 is taken instead.
inline Interval exp2(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = std::exp2(x.v);
  if (x.nan) return Interval::anything(v);
  const double lo0 = std::exp2(x.lo), hi0 = std::exp2(x.hi);
  const double lo_ulps = std::isinf(x.lo) ? 0 : 3 + 2 * std::fabs(x.lo);
  const double hi_ulps = 3 + 2 * std::fabs(x.hi);
  double lo = Interval::down(lo0 * (1 - 0x1p-50)) - lo_ulps * ulp_of(lo0);
  if (lo < 0) lo = 0;  // exp2 is never negative; a rounded result keeps the sign
  const double hi = Interval::up(hi0 * (1 + 0x1p-50)) + hi_ulps * ulp_of(hi0);
  return Interval::finish(v, lo, hi, true);
}

// log2: absolute error < 2^-21 for x in [0.5, 2], 3 ulp outside. Undefined for x < 0;
// log2(0) = -inf.
inline Interval log2(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = std::log2(x.v);
  if (x.nan || x.lo < 0) return Interval::anything(v);
  const double lo0 = std::log2(x.lo), hi0 = std::log2(x.hi);
  double err = 0;
  if (x.lo <= 2 && x.hi >= 0.5) err = 0x1p-21;
  const double far = std::max(std::isinf(lo0) ? 0 : std::fabs(lo0), std::fabs(hi0));
  if (x.lo < 0.5 || x.hi > 2) err = std::max(err, 3 * ulp_of(far));
  const double lo = std::isinf(lo0) ? lo0 : Interval::down(lo0 - err - std::fabs(lo0) * 0x1p-50);
  const double hi = Interval::up(hi0 + err + std::fabs(hi0) * 0x1p-50);
  return Interval::finish(v, lo, hi, false);
}

// pow: as exp2(y * log2(x)). Undefined for x < 0, and for x = 0 with y <= 0.
inline Interval pow(const Interval& x, const Interval& y) {
  const Interval yc = y.closed();
  const double v = std::pow(x.v, y.v);
  if (x.closed().lo <= 0 && yc.lo <= 0) return Interval::anything(v);
  Interval r = exp2(yc * log2(x));
  r.v = v;
  return r;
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

}  // namespace sc
