// The float format a conformant Vulkan driver computes in, as ../shared/docs/precision.md
// describes it, and the rounding of a double to its float line.
//
// u = 2^-23: precision.md lets a correctly rounded operation return either neighbour of the
// exact value, an error below 1 ulp <= 2^-23 |x|. Denormals may be flushed in every
// intermediate (no DenormPreserve): a flushed partial result is off by less than 2^-126, and
// that error is multiplied by whatever multiplies the partial result afterwards. An exact
// result beyond the largest float may come back as infinity or as the largest float.
//
// The roundings here work on the bits of a double and are templates on the integer type, so
// the scalar Interval (interval.h) and the lanes (interval_lanes.h, vectors of uint64_t) round
// with one definition.
#pragma once

#include <bit>
#include <cstdint>

#include "reference/numerics/ulp.h"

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

namespace float_line {
// u / (1 - k u): gamma_k / k, the factor of sum k_i |m_i| when no monomial of a segment
// passes through more than k roundings (see the top of interval.h). For binary32 and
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
}  // namespace float_line

}  // namespace sc
