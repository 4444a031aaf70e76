// Port of glsl/common/constants.glsl.
//
// The GLSL constants are `const float`: the driver sees the float nearest to each decimal
// literal, so the reference uses exactly those floats, promoted to whatever scalar it runs on.
// The distance between float(PI) and pi is the library's choice, not the driver's error.
#pragma once

namespace sc::ref {

inline constexpr float PI = 3.14159265358979323846f;
inline constexpr float TWO_PI = 6.28318530717958647692f;
inline constexpr float HALF_PI = 1.57079632679489661923f;
inline constexpr float INV_PI = 0.31830988618379067154f;
inline constexpr float EPSILON = 0.0001f;

}  // namespace sc::ref
