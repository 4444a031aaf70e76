// BC5 (two BC4 channels) decoding, from the Khronos Data Format Specification, "BC4" and "BC5":
// each 4x4 block holds, per channel, two 8-bit endpoints and sixteen 3-bit codes. UNORM:
//   e0 > e1: code 0 -> e0, 1 -> e1, 2..7 -> ((8 - c) e0 + (c - 1) e1) / 7
//   e0 <= e1: code 0 -> e0, 1 -> e1, 2..5 -> ((6 - c) e0 + (c - 1) e1) / 5, 6 -> 0, 7 -> 255
// all over 255. The codes are a 48-bit little-endian field after the endpoints, texel
// (x, y) of the block at bits 3 (4 y + x).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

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

// ---- What a conformant decoder may return -------------------------------------------------
//
// The Vulkan specification points at the Data Format Specification's exact fractions, but no
// conformance suite holds hardware to them: every vendor's decoder has been modelled bit-
// exactly by people who needed to (8-bit integer arithmetic that truncates, as lavapipe's
// does; fixed-point weights of 1/64 or 1/256; NVIDIA's palette measured up to 6.2 codes off
// the fraction), none of them is the exact fraction, and all of them are conformant drivers.
// So a texel is judged by what the format itself fixes, not by one decoder's rounding:
//   - an endpoint code (0, 1) decodes to its endpoint, and the six-value mode's codes 6 and 7
//     to 0 and 1: those are exact 8-bit values, and every decoder returns them exactly;
//   - an interpolated code decodes between the block's endpoints;
//   - and nearer its own exact fraction than any other code's: within half the spacing of the
//     palette (|e0 - e1| / 14 codes in the eight-value mode, / 10 in the six-value one) of
//     its fraction, and never held tighter than one code (a decoder in 8-bit integers may
//     round or truncate the fraction). A decoder outside that no longer maps the codes to the
//     palette slots the format defines; the worst decoder measured (NVIDIA, 6.2 codes with
//     endpoints 36 codes apart per slot) is at a third of it;
//   - the palette is monotonic in the code, from e0 through codes 2, 3, ... to e1 (checked
//     per block on what a decoder returned: bc4_palette_order below);
// each plus the conversion of the 8-bit value to float, c / 255 (precision.md: "UNORM to float
// is c / (2^b - 1)"; a float division, 2.5 ULP, at most 2.5 x 2^-24 on [0, 1]: lavapipe's is
// 1.2 ULP off at 206 / 255, a product by a rounded 1 / 255).
struct Bc4Range {
  double exact, lo, hi;
  bool contains(double v) const { return v >= lo && v <= hi; }
};
inline bool bc4_interpolated(int e0, int e1, int code) { return code >= 2 && (e0 > e1 || code <= 5); }
// The bound around an interpolated code's fraction, in codes of 1/255.
inline double bc4_conformant_codes(int e0, int e1) {
  const double spacing = std::abs(e0 - e1) / (e0 > e1 ? 7.0 : 5.0);
  return std::max(1.0, spacing / 2);
}
inline Bc4Range bc4_conformant_range(const uint8_t* block, int x, int y) {
  const int e0 = block[0], e1 = block[1], code = bc4_code(block, x, y);
  const double v = bc4_unorm(block, x, y), r = 2.5 * 0x1p-24;
  if (!bc4_interpolated(e0, e1, code)) return {v, std::max(0.0, v - r), std::min(1.0, v + r)};
  const double t = bc4_conformant_codes(e0, e1) / 255;
  const double lo = std::max(v - t, std::min(e0, e1) / 255.0), hi = std::min(v + t, std::max(e0, e1) / 255.0);
  return {v, std::max(0.0, lo - r), std::min(1.0, hi + r)};
}

// The palette of one BC4 channel block as a decoder returned it: the value of each code the
// block's texels use (NaN where no texel uses it), and whether texels of one code disagreed.
struct Bc4Palette {
  std::array<double, 8> value;
  bool inconsistent = false;
  Bc4Palette() { value.fill(NAN); }
};
// `decoded(x, y)`: the decoder's value of texel (x, y) of the block.
template <class Decoded>
Bc4Palette bc4_measured_palette(const uint8_t* block, Decoded&& decoded) {
  Bc4Palette p;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const int c = bc4_code(block, x, y);
      const double v = decoded(x, y);
      if (std::isnan(p.value[size_t(c)])) p.value[size_t(c)] = v;
      else if (p.value[size_t(c)] != v) p.inconsistent = true;
    }
  return p;
}
// The palette's order along the format's ramp, e0, code 2, 3, ... (7, or 5), e1: every used
// entry at or beyond the previous used one in the direction from e0 to e1. Returns the first
// code out of order, or -1.
inline int bc4_palette_order(const uint8_t* block, const Bc4Palette& p) {
  const int e0 = block[0], e1 = block[1];
  const double dir = e1 >= e0 ? 1 : -1;
  std::vector<int> ramp{0};
  for (int c = 2; c <= (e0 > e1 ? 7 : 5); ++c) ramp.push_back(c);
  ramp.push_back(1);
  double last = NAN;
  for (int c : ramp) {
    const double v = p.value[size_t(c)];
    if (std::isnan(v)) continue;
    if (!std::isnan(last) && (v - last) * dir < 0) return c;
    last = v;
  }
  return -1;
}

// Judges a decoder's 16 texels of one BC4 channel block by the rules above: each texel in its
// conformant range, one value per code, the palette in order. Returns what is wrong, naming the
// texel, code, value and range ("" when nothing is).
template <class Decoded>
std::string bc4_judge_block(const uint8_t* block, Decoded&& decoded) {
  const int e0 = block[0], e1 = block[1];
  auto codes = [](double v) { return std::to_string(v * 255); };
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const Bc4Range r = bc4_conformant_range(block, x, y);
      const double v = decoded(x, y);
      if (!r.contains(v))
        return "texel (" + std::to_string(x) + ", " + std::to_string(y) + "), code " +
               std::to_string(bc4_code(block, x, y)) + " of endpoints " + std::to_string(e0) + ", " +
               std::to_string(e1) + ": decoded " + codes(v) + "/255, exact " + codes(r.exact) + "/255, allowed [" +
               codes(r.lo) + ", " + codes(r.hi) + "]/255";
    }
  const Bc4Palette p = bc4_measured_palette(block, decoded);
  if (p.inconsistent)
    return "endpoints " + std::to_string(e0) + ", " + std::to_string(e1) + ": texels of one code decode differently";
  if (const int c = bc4_palette_order(block, p); c >= 0)
    return "endpoints " + std::to_string(e0) + ", " + std::to_string(e1) + ": code " + std::to_string(c) + " (" +
           codes(p.value[size_t(c)]) + "/255) is out of the palette's order from e0 to e1";
  return "";
}

}  // namespace sc::ref
