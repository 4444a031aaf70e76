// BC5 (two BC4 channels) decoding, from the Khronos Data Format Specification, "BC4" and "BC5":
// each 4x4 block holds, per channel, two 8-bit endpoints and sixteen 3-bit codes. UNORM:
//   e0 > e1: code 0 -> e0, 1 -> e1, 2..7 -> ((8 - c) e0 + (c - 1) e1) / 7
//   e0 <= e1: code 0 -> e0, 1 -> e1, 2..5 -> ((6 - c) e0 + (c - 1) e1) / 5, 6 -> 0, 7 -> 255
// all over 255. The codes are a 48-bit little-endian field after the endpoints, texel
// (x, y) of the block at bits 3 (4 y + x).
#pragma once

#include <array>
#include <cstdint>

namespace sc::ref {

// The 3-bit code of texel (x, y) of one BC4 channel block of 8 bytes.
inline int bc4_code(const uint8_t* block, int x, int y) {
  uint64_t bits = 0;
  for (int i = 0; i < 6; ++i) bits |= uint64_t(block[2 + i]) << (8 * i);
  return int((bits >> (3 * (4 * y + x))) & 7);
}

// The exact decoded value (in [0, 1]) of texel (x, y) of one BC4 channel block of 8 bytes.
inline double bc4_unorm(const uint8_t* block, int x, int y) {
  const int e0 = block[0], e1 = block[1];
  const int code = bc4_code(block, x, y);
  double v;
  if (code == 0) v = e0;
  else if (code == 1) v = e1;
  else if (e0 > e1) v = ((8 - code) * e0 + (code - 1) * e1) / 7.0;
  else if (code <= 5) v = ((6 - code) * e0 + (code - 1) * e1) / 5.0;
  else v = code == 6 ? 0 : 255;
  return v / 255.0;
}

// A BC5 block is the red BC4 block followed by the green one.
inline std::array<double, 2> bc5_unorm(const uint8_t* block16, int x, int y) {
  return {bc4_unorm(block16, x, y), bc4_unorm(block16 + 8, x, y)};
}

// How far a decoder's texel may lie from the exact fraction above, in codes of 1/255.
// The Data Format Specification gives the interpolated values as exact fractions of the 8-bit
// endpoints; decoders work in 8-bit integers and may round or truncate the fraction
// (lavapipe's truncates: (6 e0 + e1) / 7 in integers, measured 68/255 where the exact value is
// 68.857/255), so a conformant texel is within one code of the exact value.
inline constexpr double kBc4DecodeCodes = 1.0;
// Lavapipe (Mesa 22.3) is further off: up to 1.6 codes below the exact value in the 6-value
// mode (endpoints 48, 167, code 5: exact 143.2/255, lavapipe 142/255), which truncation does
// not explain. Whether the DFS allows it is open (README, "Lavapipe facts"); the harness pins
// lavapipe's measured behaviour below 2 codes so it cannot get worse unseen, and holds every
// other driver to kBc4DecodeCodes.
inline constexpr double kBc4DecodeCodesLavapipe = 2.0;
inline double bc4_decode_codes(bool lavapipe) { return lavapipe ? kBc4DecodeCodesLavapipe : kBc4DecodeCodes; }

// The decoded values a texel may take: the exact fraction +- `codes` / 255, plus one rounding
// of the 8-bit value to float (2^-24 relative, taken absolute on [0, 1]), inside [0, 1].
struct Bc4Range {
  double exact, lo, hi;
  bool contains(double v) const { return v >= lo && v <= hi; }
};
inline Bc4Range bc4_unorm_range(const uint8_t* block, int x, int y, double codes) {
  const double v = bc4_unorm(block, x, y), t = codes / 255.0 + 0x1p-24;
  return {v, v - t < 0 ? 0.0 : v - t, v + t > 1 ? 1.0 : v + t};
}

}  // namespace sc::ref
