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

// The exact decoded value (in [0, 1]) of texel (x, y) of one BC4 channel block of 8 bytes.
inline double bc4_unorm(const uint8_t* block, int x, int y) {
  const int e0 = block[0], e1 = block[1];
  uint64_t bits = 0;
  for (int i = 0; i < 6; ++i) bits |= uint64_t(block[2 + i]) << (8 * i);
  const int code = int((bits >> (3 * (4 * y + x))) & 7);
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

}  // namespace sc::ref
