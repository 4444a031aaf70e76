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
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>

#include <glm/glm.hpp>

#include "reference/numerics/interval.h"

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
  // One float (the common case: nothing approximate came before): one evaluation of the rule,
  // which for pow is most of F_Schlick's strict judge.
  const AllowedFloats a = allowed_floats(rule(Interval(x.lo)));
  const AllowedFloats b = x.point() ? a : allowed_floats(rule(Interval(x.hi)));
  if (a.any || b.any) return StrictFloat::range(-INFINITY, INFINITY);
  return StrictFloat::range(std::min(a.first, b.first), std::max(a.last, b.last));
}
// The same for a non-monotone rule (sin, cos): the union over the range's endpoints holds only
// for a single float, so a wider range allows anything.
template <class F>
StrictFloat approximate_any(StrictFloat x, F rule) {
  if (!x.point()) return StrictFloat::range(-INFINITY, INFINITY);
  return approximate(x, rule);
}
inline StrictFloat exp2(StrictFloat x) { return approximate(x, [](const Interval& v) { return exp2(v); }); }
inline StrictFloat log2(StrictFloat x) { return approximate(x, [](const Interval& v) { return log2(v); }); }
// pow with a constant exponent (the library's only use): monotone in x on x >= 0.
// The rule's evaluation (libm log2 and exp2 of both bounds) is most of F_Schlick's strict
// judge, and its domain holds each VdotH for a run of 1024 consecutive samples: the last
// result is kept per thread and returned for the same operands, compared by their bits.
inline StrictFloat pow(StrictFloat x, StrictFloat y) {
  struct Last {
    uint32_t lo, hi, e;
    StrictFloat r;
    bool valid;
  };
  thread_local Last last{};
  const uint32_t lo = std::bit_cast<uint32_t>(x.lo), hi = std::bit_cast<uint32_t>(x.hi),
                 e = std::bit_cast<uint32_t>(y.lo);
  if (last.valid && last.lo == lo && last.hi == hi && last.e == e) return last.r;
  const float ef = y.lo;
  const StrictFloat r = approximate(x, [ef](const Interval& v) { return pow(v, Interval(ef)); });
  last = {lo, hi, e, r, true};
  return r;
}

// floor and fract are exact (fract(x) = x - floor(x) is representable for every float x).
inline StrictFloat floor(StrictFloat x) { return StrictFloat::range(std::floor(x.lo), std::floor(x.hi)); }
inline StrictFloat fract(StrictFloat x) {
  if (std::floor(x.lo) == std::floor(x.hi)) return StrictFloat::range(x.lo - std::floor(x.lo), x.hi - std::floor(x.hi));
  return StrictFloat::range(0.0f, 0x1.fffffep-1f);  // the range wraps: any fraction
}
inline StrictFloat sin(StrictFloat x) { return approximate_any(x, [](const Interval& v) { return sin(v); }); }
inline StrictFloat cos(StrictFloat x) { return approximate_any(x, [](const Interval& v) { return cos(v); }); }
inline StrictFloat mix(StrictFloat x, StrictFloat y, StrictFloat a) { return x * (StrictFloat(1.0) - a) + y * a; }
inline StrictFloat smoothstep(StrictFloat e0, StrictFloat e1, StrictFloat x) {
  const StrictFloat t = clamp((x - e0) / (e1 - e0), StrictFloat(0.0), StrictFloat(1.0));
  return t * (t * (StrictFloat(3.0) - StrictFloat(2.0) * t));
}
// dot in GLM's order, which lavapipe's matches: ((x0 y0 + x1 y1) + x2 y2) + ...
template <int N>
StrictFloat dot(const glm::vec<N, StrictFloat, glm::defaultp>& a, const glm::vec<N, StrictFloat, glm::defaultp>& b) {
  StrictFloat s = a[0] * b[0];
  for (int i = 1; i < N; ++i) s = s + a[i] * b[i];
  return s;
}
template <int N>
StrictFloat length(const glm::vec<N, StrictFloat, glm::defaultp>& a) { return sqrt(dot(a, a)); }
template <int N>
glm::vec<N, StrictFloat, glm::defaultp> normalize(const glm::vec<N, StrictFloat, glm::defaultp>& a) {
  const StrictFloat l = length(a);
  glm::vec<N, StrictFloat, glm::defaultp> r;
  for (int i = 0; i < N; ++i) r[i] = a[i] / l;  // lavapipe: v / length(v)
  return r;
}
inline glm::vec<3, StrictFloat, glm::defaultp> cross(const glm::vec<3, StrictFloat, glm::defaultp>& x,
                                                     const glm::vec<3, StrictFloat, glm::defaultp>& y) {
  return {x.y * y.z - y.y * x.z, x.z * y.x - y.z * x.x, x.x * y.y - y.x * x.y};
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
