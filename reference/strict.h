// The strict judge's scalar: what lavapipe returns for the library's formula when a kernel is
// compiled with the SignedZeroInfNanPreserve execution mode.
//
// With that mode lavapipe evaluates expressions as written (no re-association, no lerp
// rewrite; ../shared/docs/lavapipe.md measured D_GGX and the noise bit for bit against a C++
// float port), and its + - * /, sqrt, min, max, clamp are correctly rounded to nearest. So
// the float port, run operation for operation in the written order, must match bit for bit.
// The approximate builtins (exp2, log2, pow; sin, cos) are not mirrored: each may return any
// float its own precision.md rule allows, and the range [lo, hi] carries that freedom through
// the rest of the formula. Rounding to nearest is monotone, so evaluating the endpoints
// bounds every result; until an approximate builtin is met, lo == hi: one float.
//
// Mirrors of lavapipe where GLSL's definition allows choices: inversesqrt is 1 / sqrt (two
// correctly rounded steps, lavapipe's own lowering), normalize is v / length(v), smoothstep
// is t * (t * (3 - 2t)), mix is x * (1 - a) + y * a.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "reference/interval.h"

namespace sc {

struct StrictFloat {
  float lo, hi;  // no initialisers: GLM keeps components in unions (trivial construction)

  StrictFloat() = default;
  StrictFloat(double x) : lo(float(x)), hi(float(x)) {}  // NOLINT: literals, float inputs
  StrictFloat(float a, float b) : lo(a), hi(b) {}
  static StrictFloat range(float a, float b) {
    StrictFloat r;
    r.lo = std::min(a, b);
    r.hi = std::max(a, b);
    if (std::isnan(a) || std::isnan(b)) r.lo = r.hi = std::numeric_limits<float>::quiet_NaN();
    return r;
  }
  bool point() const { return std::bit_cast<uint32_t>(lo) == std::bit_cast<uint32_t>(hi); }

  friend StrictFloat operator-(StrictFloat a) { return {-a.hi, -a.lo}; }
  friend StrictFloat operator+(StrictFloat a, StrictFloat b) {
    return a.point() && b.point() ? StrictFloat{a.lo + b.lo, a.lo + b.lo} : range(a.lo + b.lo, a.hi + b.hi);
  }
  friend StrictFloat operator-(StrictFloat a, StrictFloat b) {
    return a.point() && b.point() ? StrictFloat{a.lo - b.lo, a.lo - b.lo} : range(a.lo - b.hi, a.hi - b.lo);
  }
  friend StrictFloat operator*(StrictFloat a, StrictFloat b) {
    if (a.point() && b.point()) return {a.lo * b.lo, a.lo * b.lo};
    const float p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
    return range(std::min(std::min(p1, p2), std::min(p3, p4)), std::max(std::max(p1, p2), std::max(p3, p4)));
  }
  friend StrictFloat operator/(StrictFloat a, StrictFloat b) {
    if (a.point() && b.point()) return {a.lo / b.lo, a.lo / b.lo};
    if (b.lo <= 0 && b.hi >= 0) return range(-INFINITY, INFINITY);
    const float q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
    return range(std::min(std::min(q1, q2), std::min(q3, q4)), std::max(std::max(q1, q2), std::max(q3, q4)));
  }
};

namespace math {

inline StrictFloat sqrt(StrictFloat x) { return StrictFloat::range(std::sqrt(x.lo), std::sqrt(x.hi)); }
inline StrictFloat inversesqrt(StrictFloat x) {
  return StrictFloat::range(1.0f / std::sqrt(x.hi), 1.0f / std::sqrt(x.lo));
}
inline StrictFloat abs(StrictFloat x) {
  if (x.lo >= 0) return x;
  if (x.hi <= 0) return -x;
  return StrictFloat::range(0.0f, std::max(-x.lo, x.hi));
}
// min/max return the non-NaN operand, as lavapipe does.
inline StrictFloat min(StrictFloat a, StrictFloat b) {
  return StrictFloat::range(std::fmin(a.lo, b.lo), std::fmin(a.hi, b.hi));
}
inline StrictFloat max(StrictFloat a, StrictFloat b) {
  return StrictFloat::range(std::fmax(a.lo, b.lo), std::fmax(a.hi, b.hi));
}
inline StrictFloat clamp(StrictFloat x, StrictFloat lo, StrictFloat hi) { return min(max(x, lo), hi); }

// An approximate builtin: the union of the sets its rule allows at the two endpoints of its
// (monotone) argument range, taken from the interval scalar's rule for that one operation on
// exact float operands.
template <class F>
StrictFloat approximate(StrictFloat x, F rule) {
  const AllowedFloats a = allowed_floats(rule(Interval(x.lo))), b = allowed_floats(rule(Interval(x.hi)));
  if (a.any || b.any) return StrictFloat::range(-INFINITY, INFINITY);
  return StrictFloat::range(std::min(a.first, b.first), std::max(a.last, b.last));
}
inline StrictFloat exp2(StrictFloat x) { return approximate(x, [](const Interval& v) { return exp2(v); }); }
inline StrictFloat log2(StrictFloat x) { return approximate(x, [](const Interval& v) { return log2(v); }); }
// pow with a constant exponent (the library's only use): monotone in x on x >= 0.
inline StrictFloat pow(StrictFloat x, StrictFloat y) {
  const float e = y.lo;
  return approximate(x, [e](const Interval& v) { return pow(v, Interval(e)); });
}

}  // namespace math

// The strict verdict of one GPU value: equal to the mirror (bit for bit up to the sign of
// zero) where it is one float, inside [lo, hi] where an approximate builtin widened it; NaN
// where the mirror is NaN (SignedZeroInfNanPreserve keeps IEEE NaN for + - * /).
inline bool strict_allows(StrictFloat s, float gpu) {
  if (std::isnan(s.lo)) return std::isnan(gpu);
  return gpu >= s.lo && gpu <= s.hi;
}

}  // namespace sc
