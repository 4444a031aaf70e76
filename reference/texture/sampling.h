// Vulkan texture sampling, independent of Vulkan: texel addressing and wrap modes, nearest and
// linear filtering, and depth comparison. A result is a range [lo, hi]: what a conformant
// driver may return.
//
// Rules (Vulkan spec, "Texel Filtering" and "Depth Compare Operation"; ../shared/docs/precision.md):
// - Linear filtering at unnormalised coordinate u = s * width: i0 = floor(u - 0.5), weight
//   alpha = frac(u - 0.5), with alpha kept to subTexelPrecisionBits fraction bits. Whether the
//   driver truncates or rounds is not said, and lavapipe keeps full float precision (finer than
//   its advertised 8 bits, lavapipe.md): every alpha' in [floor(alpha 2^b), ceil(alpha 2^b)] / 2^b
//   and alpha itself are allowed.
// - "Linear filtering weights keep subTexelPrecisionBits fraction bits" (precision.md) also
//   reads as the four bilinear weights (1 - alpha)(1 - beta), ... themselves on the 2^-b grid,
//   and NVIDIA's filter does that: its single-tap depth comparisons come back as multiples of
//   2^-8 (3/256 where the snapped position gives 3.40/256; golden/results/NVIDIA_PROPRIETARY.json
//   has the run). So each weight may also be either 2^-b neighbour of its exact value, with the
//   four still summing to 1 (a weighted average: a fully lit or fully shadowed footprint stays
//   exactly 1 or 0, as both drivers return). The range over those weights is a small linear
//   programme, solved exactly by weighted_range.
// - Each texel of a depth comparison gives 0 or 1; the filtered result is their weighted sum
//   and must lie in [0, 1]. The sum is bilinear in (alpha, beta), so over the allowed weights
//   its extremes sit at the corners of the allowed (alpha, beta) box.
// - D32_SFLOAT references are not clamped (lavapipe.md; the spec clamps only for UNORM).
// - Nearest: i = floor(u); array layer = round-half-to-even(r), clamped to the layers.
#pragma once

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>
#include <vector>

namespace sc::ref {

enum class Address { clamp_to_edge, clamp_to_border };
enum class Compare { greater_or_equal, less_or_equal, greater, less };

struct Texture2DArray {
  int width = 1, height = 1, layers = 1;
  std::vector<float> texels;  // layer-major, then rows, then texels
  float border = 1.0f;        // FLOAT_OPAQUE_WHITE's depth / red
  float fetch(int x, int y, int layer, Address a) const {
    if (x < 0 || y < 0 || x >= width || y >= height) {
      if (a == Address::clamp_to_border) return border;
      x = std::clamp(x, 0, width - 1);
      y = std::clamp(y, 0, height - 1);
    }
    return texels[(size_t(layer) * height + size_t(y)) * width + size_t(x)];
  }
};

struct SampleRange {
  double lo, hi;
  double exact = 0;  // the weighted sum with the exact weights: the filter's ideal value
  bool contains(double v, double slack = 0) const { return v >= lo - slack && v <= hi + slack; }
};

inline int array_layer(const Texture2DArray& t, float r) {
  return std::clamp(int(std::nearbyint(r)), 0, t.layers - 1);  // FE_TONEAREST: half to even
}

inline double compare(Compare op, double ref, double texel) {
  switch (op) {
    case Compare::greater_or_equal: return ref >= texel ? 1 : 0;
    case Compare::less_or_equal: return ref <= texel ? 1 : 0;
    case Compare::greater: return ref > texel ? 1 : 0;
    case Compare::less: return ref < texel ? 1 : 0;
  }
  return 0;
}

// The allowed linear weights for a fractional position: [lo, hi].
inline std::pair<double, double> allowed_weight(double frac, int sub_texel_bits) {
  const double scale = std::ldexp(1.0, sub_texel_bits);
  return {std::floor(frac * scale) / scale, std::min(1.0, std::ceil(frac * scale) / scale)};
}

// min and max of sum w_i c_i over weights w_i in [floor(x_i 2^b), ceil(x_i 2^b)] / 2^b with
// sum w_i = 1, for exact weights x_i that sum to 1 (so the set is not empty, and contains x).
// Start from every weight at its lower end; the mass left, 1 - sum of the lower ends, goes to
// the smallest c first for the minimum (each weight up to its upper end) and to the largest
// first for the maximum: the greedy solution of this one-constraint box programme.
inline std::pair<double, double> weighted_range(const double (&x)[4], const double (&c)[4], int sub_texel_bits) {
  const double scale = std::ldexp(1.0, sub_texel_bits);
  double lo_w[4], room[4], base = 0, mass = 1;
  for (int i = 0; i < 4; ++i) {
    lo_w[i] = std::floor(x[i] * scale) / scale;
    room[i] = std::ceil(x[i] * scale) / scale - lo_w[i];
    base += lo_w[i] * c[i];
    mass -= lo_w[i];
  }
  int order[4] = {0, 1, 2, 3};
  std::sort(order, order + 4, [&](int a, int b) { return c[a] < c[b]; });
  auto fill = [&](auto first, auto last) {
    double left = mass, sum = base;
    for (auto it = first; it != last && left > 0; ++it) {
      const double take = std::min(left, room[*it]);
      sum += take * c[*it];
      left -= take;
    }
    return sum;
  };
  return {fill(order, order + 4), fill(std::reverse_iterator<int*>(order + 4), std::reverse_iterator<int*>(order))};
}

// The 2x2 footprint of linear filtering at (s, t): the fractional position (alpha, beta) and
// f of its four texels, in the order of bilinear_weights.
struct Footprint {
  double fa, fb;
  double c[4];  // f(t00), f(t10), f(t01), f(t11)
};
template <class F>
Footprint footprint(const Texture2DArray& tex, double s, double t, float layer, Address a, F f) {
  const int l = array_layer(tex, layer);
  const double u = s * tex.width - 0.5, v = t * tex.height - 0.5;
  const int i0 = int(std::floor(u)), j0 = int(std::floor(v));
  return {u - i0, v - j0,
          {f(tex.fetch(i0, j0, l, a)), f(tex.fetch(i0 + 1, j0, l, a)), f(tex.fetch(i0, j0 + 1, l, a)),
           f(tex.fetch(i0 + 1, j0 + 1, l, a))}};
}
struct BilinearWeights {
  double w[4];
  double sum(const double (&c)[4]) const { return w[0] * c[0] + w[1] * c[1] + w[2] * c[2] + w[3] * c[3]; }
};
inline BilinearWeights bilinear_weights(double al, double be) {
  return {{(1 - al) * (1 - be), al * (1 - be), (1 - al) * be, al * be}};
}

// Bilinear filtering of f(texel) over the 2x2 footprint at (s, t), as a range over the allowed
// weights. f maps a texel value to the filtered quantity (identity, or a depth comparison).
template <class F>
SampleRange linear(const Texture2DArray& tex, double s, double t, float layer, Address a,
                   int sub_texel_bits, F f) {
  const Footprint p = footprint(tex, s, t, layer, a, f);
  const auto [alo, ahi] = allowed_weight(p.fa, sub_texel_bits);
  const auto [blo, bhi] = allowed_weight(p.fb, sub_texel_bits);
  double lo = INFINITY, hi = -INFINITY;
  for (double al : {alo, ahi, p.fa})
    for (double be : {blo, bhi, p.fb}) {
      const BilinearWeights x = bilinear_weights(al, be);
      const double r = x.sum(p.c);
      const auto [wlo, whi] = weighted_range(x.w, p.c, sub_texel_bits);
      lo = std::min({lo, r, wlo});
      hi = std::max({hi, r, whi});
    }
  return {lo, hi, bilinear_weights(p.fa, p.fb).sum(p.c)};
}

inline SampleRange nearest(const Texture2DArray& tex, double s, double t, float layer, Address a) {
  const double v = tex.fetch(int(std::floor(s * tex.width)), int(std::floor(t * tex.height)),
                             array_layer(tex, layer), a);
  return {v, v, v};
}

// texture(sampler2DArrayShadow, vec4(s, t, layer, ref)) with linear filtering.
inline SampleRange shadow_linear(const Texture2DArray& tex, double s, double t, float layer, float ref,
                                 Compare op, Address a, int sub_texel_bits) {
  return linear(tex, s, t, layer, a, sub_texel_bits, [&](float texel) { return compare(op, ref, texel); });
}
// Its ideal value alone: the exact weights, no allowed range (SampleRange::exact).
inline double shadow_linear_exact(const Texture2DArray& tex, double s, double t, float layer, float ref,
                                  Compare op, Address a) {
  const Footprint p = footprint(tex, s, t, layer, a, [&](float texel) { return compare(op, ref, texel); });
  return bilinear_weights(p.fa, p.fb).sum(p.c);
}

}  // namespace sc::ref
