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
// The float after / before f on the line (f finite or infinite, not NaN).
inline float float_next_up(float f) {
  if (f == std::numeric_limits<float>::infinity()) return f;
  if (f == 0) return std::numeric_limits<float>::denorm_min();
  const uint32_t u = std::bit_cast<uint32_t>(f);
  return std::bit_cast<float>(f > 0 ? u + 1 : u - 1);
}
inline float float_next_down(float f) { return -float_next_up(-f); }
inline float float_down(double x) {
  const float f = float(x);
  return double(f) > x ? float_next_down(f) : f;
}
inline float float_up(double x) {
  const float f = float(x);
  return double(f) < x ? float_next_up(f) : f;
}

// ulp(x) as ../shared/docs/precision.md defines it: the gap between the two finite floats that
// bracket the exact value x; at a power of two, the smaller gap (the one below). Denormal
// spacing (2^-149) is the floor.
inline double ulp_of(double x) {
  x = std::fabs(x);
  if (!(x < 0x1p128)) return std::numeric_limits<double>::infinity();
  if (x <= 0x1p-126) return 0x1p-149;  // denormal spacing, also the gap below 2^-126
  const uint64_t bits = std::bit_cast<uint64_t>(x);
  int e = int(bits >> 52) - 1023;                         // x in [2^e, 2^(e+1))
  if ((bits & ((uint64_t(1) << 52) - 1)) == 0) --e;       // a power of two: the gap below
  return std::bit_cast<double>(uint64_t(e - 23 + 1023) << 52);  // 2^(e-23), a normal double
}

}  // namespace sc
