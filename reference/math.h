// GLSL built-ins for the plain scalar types the reference ports run on.
//
// `double` is the value a GPU result is measured against; `float` mirrors a GPU that evaluates
// the library as written. The interval scalar (interval.h) overloads the same names, so a port
// written once against these names runs on all three.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace sc::math {

template <class T>
concept Plain = std::is_floating_point_v<T>;

template <Plain T> T inversesqrt(T x) { return T(1) / std::sqrt(x); }
template <Plain T> T sqrt(T x) { return std::sqrt(x); }
template <Plain T> T pow(T x, T y) { return std::pow(x, y); }
template <Plain T> T exp2(T x) { return std::exp2(x); }
template <Plain T> T log2(T x) { return std::log2(x); }
template <Plain T> T abs(T x) { return std::fabs(x); }
// GLSL min/max/clamp; min/max return the non-NaN operand as lavapipe and IEEE minNum do.
template <Plain T> T min(T a, T b) { return std::fmin(a, b); }
template <Plain T> T max(T a, T b) { return std::fmax(a, b); }
template <Plain T> T clamp(T x, T lo, T hi) { return min(max(x, lo), hi); }

}  // namespace sc::math

// The interval scalar's overloads of the same names, so a port sees all of them at its
// definition whichever header a translation unit includes first.
#include "reference/interval.h"  // IWYU pragma: export
#include "reference/strict.h"    // IWYU pragma: export
