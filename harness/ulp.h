// ULP arithmetic on IEEE-754 binary32, independent of Vulkan.
//
// Distances between floats use the ordered-integer mapping: the bit pattern of a non-negative
// float, read as an integer, grows with its value; negative floats are mirrored below zero, so
// consecutive floats differ by exactly 1 and +0 and -0 both map to 0.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace sc {

inline int64_t ordered_int(float f) {
  const uint32_t u = std::bit_cast<uint32_t>(f);
  const int64_t mag = int64_t(u & 0x7fffffffu);
  return (u & 0x80000000u) ? -mag : mag;
}

// Number of representable floats stepped over from a to b. Both must be finite or infinite
// (infinity is the step after the largest float); NaN has no place on the line.
inline uint64_t ulp_distance(float a, float b) {
  const int64_t d = ordered_int(a) - ordered_int(b);
  return uint64_t(d < 0 ? -d : d);
}

// The float nearest to x (round to nearest even), with overflow to infinity as IEEE does.
inline float nearest_float(double x) { return float(x); }

// The largest float <= x and the smallest float >= x ("directed rounding" of a double bound
// to the float line). Used to turn an interval in double into the set of floats it contains.
inline float float_down(double x) {
  float f = float(x);
  if (double(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
inline float float_up(double x) {
  float f = float(x);
  if (double(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// ulp(x) as ../shared/docs/precision.md defines it: the gap between the two finite floats that
// bracket the exact value x; at a power of two, the smaller gap (the one below). Denormal
// spacing (2^-149) is the floor.
inline double ulp_of(double x) {
  x = std::fabs(x);
  if (!(x < 0x1p128)) return std::numeric_limits<double>::infinity();
  if (x < 0x1p-126) return 0x1p-149;
  int e = std::ilogb(x);  // x in [2^e, 2^(e+1))
  if (std::ldexp(1.0, e) == x) --e;  // at a power of two the gap below is the smaller one
  return e - 23 < -149 ? 0x1p-149 : std::ldexp(1.0, e - 23);
}

}  // namespace sc
