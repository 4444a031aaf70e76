// The GLSL built-ins on the interval scalar (interval.h), each with its rule of
// ../shared/docs/precision.md ("Precision of GLSL.std.450 Instructions"): the set of results a
// conformant driver may return for a built-in applied to every value of its operands' sets.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "reference/numerics/interval.h"

namespace sc {

// The interval types the built-ins below that are formulas of other operations take: Interval,
// and each level's IntervalLanes (interval_lanes.h sets its own).
template <class T>
inline constexpr bool kIntervalType = false;
template <>
inline constexpr bool kIntervalType<Interval> = true;
template <class T>
concept IntervalType = kIntervalType<T>;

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
  const auto [wlo, whi] = Interval::widen(lo, hi, builtin_rule::kInversesqrtUlp);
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
  const auto [wlo, whi] = Interval::widen(lo, hi, interval_rule::kDivisionUlp);
  // 1 / inf is taken as exactly 0 (see above); a finite reciprocal gets the 2.5 ulp.
  return Interval::finish(v, std::isinf(y.hi) ? 0.0 : wlo, std::isinf(y.lo) ? 0.0 : whi, true);
}

// exp2: 3 + 2|x| ulp. A result whose exact value is below 2^-126 may be flushed to 0; at
// x = -inf the rule's bound is infinite, and the IEEE and GLSL value 0 is taken instead.
// The bounds of each rule are computed by *_of(closed x, v), v being the value the result
// carries: pow passes its own and skips the libm calls of the inner values.
namespace detail {
// libm's exp2 bounded below and above: within a double ulp, and exact at integers (a power of
// two). The lanes take them lane by lane.
inline double exp2_down(double t) { return t == std::floor(t) ? std::exp2(t) : Interval::down(std::exp2(t)); }
inline double exp2_up(double t) { return t == std::floor(t) ? std::exp2(t) : Interval::up(std::exp2(t)); }
inline Interval exp2_of(const Interval& x, double v) {
  if (x.nan) return Interval::anything(v);
  const double far = builtin_rule::exp2_far(std::fabs(x.lo), std::fabs(x.hi));
  auto [lo, hi] = Interval::widen(exp2_down(x.lo), exp2_up(x.hi), builtin_rule::exp2_ulp(far));
  builtin_rule::exp2_clamp(x.lo, x.hi, lo, hi);
  return Interval::finish(v, lo, hi, true);
}
inline Interval log2_of(const Interval& x, double v) {
  if (x.nan || x.lo < 0) return Interval::anything(v);
  const double lo0 = std::log2(x.lo), hi0 = x.hi == x.lo ? lo0 : std::log2(x.hi);
  double err = 0;
  if (builtin_rule::log2_abs_applies(x.lo, x.hi)) err = builtin_rule::kLog2AbsError;
  const double far = std::max(std::isinf(lo0) ? 0 : std::fabs(lo0), std::fabs(hi0));
  if (builtin_rule::log2_ulp_applies(x.lo, x.hi)) err = std::max(err, builtin_rule::kLog2Ulp * ulp_of(far));
  const double slack = builtin_rule::kLibmLog2Slack;
  const double lo = std::isinf(lo0) ? lo0 : Interval::down(lo0 - err - std::fabs(lo0) * slack);
  const double hi = std::isinf(hi0) ? hi0 : Interval::up(hi0 + err + std::fabs(hi0) * slack);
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
  if (builtin_rule::pow_undefined(xc.lo, yc.lo)) return Interval::anything(v);
  // The inner values are never read (the result carries v): 0 spares their libm calls.
  return detail::exp2_of((yc * detail::log2_of(xc, 0)).closed(), v);
}

}  // namespace math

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
// promised (anything: builtin_rule::sin_cos_domain). The float nearest pi, 3.14159274, is above
// pi, so sin(float(PI)) is already unconstrained: the library keeps its angles inside with the
// float below pi. The exact range over [lo, hi] comes from the endpoints and the extrema inside
// (builtin_rule::sin_extrema, cos_extrema; double libm within a double ulp, widened by
// `down`/`up`), then 2^-11 either side. The result is not clamped to [-1, 1]: the rule allows
// 1 + 2^-11. The lanes (interval_lanes.h) take the same steps.
namespace detail {
inline bool in_sin_domain(const Interval& x) { return !x.nan && builtin_rule::sin_cos_domain(x.lo, x.hi); }
inline Interval trig_finish(double v, double lo, double hi) {
  return Interval::finish(v, Interval::down(lo) - builtin_rule::kSinCosAbsError,
                          Interval::up(hi) + builtin_rule::kSinCosAbsError, false);
}
}  // namespace detail
inline Interval sin(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = std::sin(x.v);
  if (!detail::in_sin_domain(x)) return Interval::anything(v);
  double lo = std::min(std::sin(x.lo), std::sin(x.hi)), hi = std::max(std::sin(x.lo), std::sin(x.hi));
  builtin_rule::sin_extrema(x.lo, x.hi, lo, hi);
  return detail::trig_finish(v, lo, hi);
}
inline Interval cos(const Interval& xn) {
  const Interval x = xn.closed();
  const double v = std::cos(x.v);
  if (!detail::in_sin_domain(x)) return Interval::anything(v);
  double lo = std::min(std::cos(x.lo), std::cos(x.hi)), hi = std::max(std::cos(x.lo), std::cos(x.hi));
  builtin_rule::cos_extrema(x.lo, x.hi, hi);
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
// (the bound at the top of interval.h: 2 before the last for N = 3). dot(x, x) squares
// each component (the same operand), so its monomials are known non-negative.
//
// dot and normalize are one template for Interval and the lanes (IntervalType): both are
// formulas of operations whose own rules the type carries. A level's lanes are found by
// argument-dependent lookup in their namespace (interval_lanes.h); the template is compiled
// where it is instantiated into a level's flattened code, as a port's is (lanes_each_level.h).
template <IntervalType T, int N>
T dot(const glm::vec<N, T, glm::defaultp>& x, const glm::vec<N, T, glm::defaultp>& y) {
  T s = x[0] * y[0];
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
template <IntervalType T, int N>
glm::vec<N, T, glm::defaultp> normalize(const glm::vec<N, T, glm::defaultp>& x) {
  const T r = inversesqrt(dot(x, x));
  glm::vec<N, T, glm::defaultp> out;
  for (int i = 0; i < N; ++i) out[i] = x[i] * r;
  return out;
}
// cross(x, y): as differences of products, x.y * y.z - y.y * x.z, ...; one template for Interval
// and the lanes, as dot.
template <IntervalType T>
glm::vec<3, T, glm::defaultp> cross(const glm::vec<3, T, glm::defaultp>& x, const glm::vec<3, T, glm::defaultp>& y) {
  return {x.y * y.z - y.y * x.z, x.z * y.x - y.z * x.x, x.x * y.y - y.x * x.y};
}

}  // namespace math

}  // namespace sc
