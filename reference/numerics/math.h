// GLSL built-ins for the plain scalar types the reference ports run on.
//
// `long double` (Real, harness/judge/judge.h) is the value a GPU result is measured against;
// `float` mirrors a GPU that evaluates the library as written. The interval scalar (interval.h)
// overloads the same names, so a port written once against these names runs on all of them.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <glm/glm.hpp>

// The interval scalar's overloads of the same names (it needs nothing of this file), before
// the plain forms: pow below takes its value from interval.h's detail::pow_value.
#include "reference/numerics/interval.h"  // IWYU pragma: export

namespace sc::math {

template <class T>
concept Plain = std::is_floating_point_v<T>;

template <Plain T> T inversesqrt(T x) { return T(1) / std::sqrt(x); }
template <Plain T> T sqrt(T x) { return std::sqrt(x); }
// pow. The reference value (long double) of the exponent the library writes is x^5 by
// squaring (math::detail::pow_value in interval.h says why); float and double keep libm's.
template <Plain T> T pow(T x, T y) {
  if constexpr (std::is_same_v<T, long double>) return detail::pow_value(x, y);
  else return std::pow(x, y);
}
template <Plain T> T exp2(T x) { return std::exp2(x); }
template <Plain T> T log2(T x) { return std::log2(x); }
template <Plain T> T abs(T x) { return std::fabs(x); }
// GLSL min/max/clamp; min/max return the non-NaN operand as lavapipe and IEEE minNum do.
template <Plain T> T min(T a, T b) { return std::fmin(a, b); }
template <Plain T> T max(T a, T b) { return std::fmax(a, b); }
template <Plain T> T clamp(T x, T lo, T hi) { return min(max(x, lo), hi); }

// The built-ins of normal, noise, transform and the path-tracing sampling, as GLSL defines
// them (the interval forms in interval.h carry the precision rules). In long double they are
// the reference value; in float, a GPU that evaluates them as written.
namespace detail {
// floor of a long double without a change of the x87 rounding mode. floorl (and GCC's inline
// frndint) switch the control word to round-down around frndint, and fldcw serialises the
// x87 unit: the noise's circular judge spent half its time on those two instructions (perf,
// 12-20). With the 64-bit significand of long double, x + 2^63 for 0 < x < 2^63 has no
// fraction bits left, so (x + 2^63) - 2^63 is x rounded to the nearest integer in the
// default mode (the subtraction is exact); one less where that lies above x is the floor.
// Likewise for x < 0 with -2^63. |x| >= 2^63 is an integer already; zeros, infinities and NaN
// are their own floor. Assumes the x87 precision control at 64 bits, the x86-64 ABI's default.
inline long double floor_long_double(long double x) {
  constexpr long double k = 9223372036854775808.0L;  // 2^63
  if (!(std::fabs(x) < k) || x == 0) return x;
  const long double big = x > 0 ? k : -k;
  long double r = (x + big) - big;
  if (r > x) r -= 1;
  return r;
}
}  // namespace detail
template <Plain T> T floor(T x) {
  if constexpr (std::is_same_v<T, long double>) return detail::floor_long_double(x);
  else return std::floor(x);
}
template <Plain T> T fract(T x) { return x - math::floor(x); }
template <Plain T> T sin(T x) { return std::sin(x); }
template <Plain T> T cos(T x) { return std::cos(x); }
template <Plain T> T mix(T x, T y, T a) { return x * (T(1) - a) + y * a; }
template <Plain T> T smoothstep(T e0, T e1, T x) {
  const T t = clamp((x - e0) / (e1 - e0), T(0), T(1));
  return t * t * (T(3) - T(2) * t);
}
// Vector forms on glm::vec<N, T, defaultp>: the fixed qualifier makes them more specialised
// than glm's own templates, which argument-dependent lookup also finds.
template <int N, Plain T> T dot(const glm::vec<N, T, glm::defaultp>& x, const glm::vec<N, T, glm::defaultp>& y) {
  T s = x[0] * y[0];
  for (int i = 1; i < N; ++i) s += x[i] * y[i];
  return s;
}
template <int N, Plain T> T length(const glm::vec<N, T, glm::defaultp>& x) { return sqrt(dot(x, x)); }
template <int N, Plain T> glm::vec<N, T, glm::defaultp> normalize(const glm::vec<N, T, glm::defaultp>& x) {
  return x * inversesqrt(dot(x, x));
}
template <Plain T> glm::vec<3, T, glm::defaultp> cross(const glm::vec<3, T, glm::defaultp>& x,
                                                      const glm::vec<3, T, glm::defaultp>& y) {
  return {x.y * y.z - y.y * x.z, x.z * y.x - y.z * x.x, x.x * y.y - y.x * x.y};
}

}  // namespace sc::math

// The strict judge's overloads of the same names, so a port sees all of them at its
// definition whichever header a translation unit includes first.
#include "reference/numerics/strict.h"  // IWYU pragma: export
