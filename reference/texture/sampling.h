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
#include <stdexcept>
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

// The allowed linear weights for a fractional position: [lo, hi]. With scale = 2^b given (the
// search of shadow.h asks for millions): k / 2^b and k * 2^-b are the same exact double for
// the integers k here.
inline std::pair<double, double> allowed_weight_at(double frac, double scale, double inv_scale) {
  return {std::floor(frac * scale) * inv_scale, std::min(1.0, std::ceil(frac * scale) * inv_scale)};
}
inline std::pair<double, double> allowed_weight(double frac, int sub_texel_bits) {
  const double scale = std::ldexp(1.0, sub_texel_bits);
  return allowed_weight_at(frac, scale, 1 / scale);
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

// fn(weights) at each corner of the allowed (alpha, beta) box of a footprint, and at the
// exact position: where a bilinear sum over the allowed weights takes its extremes.
template <class Fn>
void for_each_allowed_corner(const Footprint& p, double scale, double inv_scale, Fn&& fn) {
  const auto [alo, ahi] = allowed_weight_at(p.fa, scale, inv_scale);
  const auto [blo, bhi] = allowed_weight_at(p.fb, scale, inv_scale);
  for (double al : {alo, ahi, p.fa})
    for (double be : {blo, bhi, p.fb}) fn(bilinear_weights(al, be));
}

// Bilinear filtering of f(texel) over the 2x2 footprint at (s, t), as a range over the allowed
// weights. f maps a texel value to the filtered quantity (identity, or a depth comparison).
template <class F>
SampleRange linear(const Texture2DArray& tex, double s, double t, float layer, Address a,
                   int sub_texel_bits, F f) {
  const Footprint p = footprint(tex, s, t, layer, a, f);
  double lo = INFINITY, hi = -INFINITY;
  const double scale = std::ldexp(1.0, sub_texel_bits);
  for_each_allowed_corner(p, scale, 1 / scale, [&](const BilinearWeights& x) {
    const double r = x.sum(p.c);
    const auto [wlo, whi] = weighted_range(x.w, p.c, sub_texel_bits);
    lo = std::min({lo, r, wlo});
    hi = std::max({hi, r, whi});
  });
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
// weighted_range for terms that are each 0 or 1 (a depth comparison's), without the sort: the
// same greedy in closed form. Every quantity it adds is a multiple of 2^-b of magnitude at
// most 4 (x 2^b, floor and ceil, / 2^b are exact; so are the sums of four of them for b <= 48),
// so the greedy's order within the weights of one term value does not change a bit: the
// minimum gives the mass left after the lower ends first to the 0 terms (R0, their room) and
// the rest, up to R1, to the 1 terms; the maximum gives it to the 1 terms first.
// `pass` holds the four terms; returns weighted_range's pair, bit for bit.
struct GridWeights {  // the lower ends and the room of x's four weights, and the mass left
  double lo_w[4], room[4], mass;
  GridWeights(const double (&x)[4], double scale, double inv_scale) : mass(1) {
    for (int i = 0; i < 4; ++i) {
      lo_w[i] = std::floor(x[i] * scale) * inv_scale;
      room[i] = std::ceil(x[i] * scale) * inv_scale - lo_w[i];
      mass -= lo_w[i];
    }
  }
  std::pair<double, double> range(const bool (&pass)[4]) const {
    double base = 0, r0 = 0, r1 = 0;
    for (int i = 0; i < 4; ++i) {
      base += pass[i] ? lo_w[i] : 0.0;
      (pass[i] ? r1 : r0) += room[i];
    }
    const double left0 = mass > 0 ? std::max(0.0, mass - r0) : mass;
    return {base + (left0 > 0 ? std::min(left0, r1) : 0.0), base + (mass > 0 ? std::min(mass, r1) : 0.0)};
  }
};
inline constexpr int kGridWeightsMaxBits = 48;

// The corners of one axis of a search over several positions, each once: for every position
// (s or t) its cell (the footprint's first texel along the axis) and the weights
// for_each_allowed_corner takes there (the allowed ends and the fraction itself), duplicates
// dropped. A position on a texel-centre line has fraction 0 and one weight; two positions of
// one weight step share their ends. A minimum or maximum over every position's corners is one
// over these, each evaluated once.
class AxisCorners {
 public:
  static constexpr int kMaxPositions = 24;
  AxisCorners(int size, double scale, double inv_scale) : size_(size), scale_(scale), inv_scale_(inv_scale) {}
  void add(double x) {
    if (positions_ == kMaxPositions) throw std::logic_error("AxisCorners: more positions than a box search has");
    at_[positions_++] = x;
    const double u = x * size_ - 0.5;  // footprint()'s
    const int cell = int(std::floor(u));
    const double f = u - cell;
    const auto [lo, hi] = allowed_weight_at(f, scale_, inv_scale_);
    for (double w : {lo, hi, f}) {
      bool seen = false;
      for (int k = 0; k < n_ && !seen; ++k) seen = cell_[k] == cell && w_[k] == w;
      if (!seen) {
        cell_[n_] = cell;
        w_[n_++] = w;
      }
    }
  }
  int size() const { return n_; }
  int cell(int k) const { return cell_[k]; }
  double weight(int k) const { return w_[k]; }
  // Whether entry k is the first of its cell (the cells to visit, each once).
  bool first_of_cell(int k) const {
    for (int j = 0; j < k; ++j)
      if (cell_[j] == cell_[k]) return false;
    return true;
  }
  int positions() const { return positions_; }
  double position(int k) const { return at_[k]; }

 private:
  int size_;
  double scale_, inv_scale_;
  int n_ = 0, positions_ = 0;
  int cell_[3 * kMaxPositions];
  double w_[3 * kMaxPositions], at_[kMaxPositions];
};

// shadow_linear at two references at once, over every pair of positions (s, t) of two axes,
// as a search over a box of coordinates and an interval of references takes it: the lowest
// result at ref_lo and the highest at ref_hi over the pairs, each bit for bit the minimum of
// shadow_linear's .lo at ref_lo and the maximum of its .hi at ref_hi. Each cell's texels and
// comparisons are taken once, and each (cell, alpha, beta) corner evaluated once: every pair's
// corners are among them, and every one of them is a pair's (a cell's weights come from its
// positions), so the extremes are the same doubles.
inline std::pair<double, double> shadow_linear_lo_hi(const Texture2DArray& tex, const AxisCorners& s,
                                                     const AxisCorners& t, float layer, float ref_lo, float ref_hi,
                                                     Compare op, Address a, int sub_texel_bits) {
  double lo = INFINITY, hi = -INFINITY;
  if (sub_texel_bits > kGridWeightsMaxBits) {  // the general greedy, pair by pair
    for (int i = 0; i < s.positions(); ++i)
      for (int j = 0; j < t.positions(); ++j) {
        lo = std::min(lo, shadow_linear(tex, s.position(i), t.position(j), layer, ref_lo, op, a, sub_texel_bits).lo);
        hi = std::max(hi, shadow_linear(tex, s.position(i), t.position(j), layer, ref_hi, op, a, sub_texel_bits).hi);
      }
    return {lo, hi};
  }
  const double scale = std::ldexp(1.0, sub_texel_bits), inv_scale = 1 / scale;
  const int l = array_layer(tex, layer);
  for (int ci = 0; ci < s.size(); ++ci) {
    if (!s.first_of_cell(ci)) continue;
    for (int cj = 0; cj < t.size(); ++cj) {
      if (!t.first_of_cell(cj)) continue;
      const int i0 = s.cell(ci), j0 = t.cell(cj);
      // footprint()'s texels, in bilinear_weights' order
      const float texel[4] = {tex.fetch(i0, j0, l, a), tex.fetch(i0 + 1, j0, l, a), tex.fetch(i0, j0 + 1, l, a),
                              tex.fetch(i0 + 1, j0 + 1, l, a)};
      bool pass_lo[4], pass_hi[4];
      double c_lo[4], c_hi[4];
      for (int k = 0; k < 4; ++k) {
        c_lo[k] = compare(op, ref_lo, texel[k]);
        c_hi[k] = compare(op, ref_hi, texel[k]);
        pass_lo[k] = c_lo[k] == 1;
        pass_hi[k] = c_hi[k] == 1;
      }
      for (int ka = ci; ka < s.size(); ++ka) {
        if (s.cell(ka) != i0) continue;
        for (int kb = cj; kb < t.size(); ++kb) {
          if (t.cell(kb) != j0) continue;
          const BilinearWeights x = bilinear_weights(s.weight(ka), t.weight(kb));
          const GridWeights grid(x.w, scale, inv_scale);
          lo = std::min({lo, x.sum(c_lo), grid.range(pass_lo).first});
          hi = std::max({hi, x.sum(c_hi), grid.range(pass_hi).second});
        }
      }
    }
  }
  return {lo, hi};
}
// At one position.
inline std::pair<double, double> shadow_linear_lo_hi(const Texture2DArray& tex, double s, double t, float layer,
                                                     float ref_lo, float ref_hi, Compare op, Address a,
                                                     int sub_texel_bits) {
  const double scale = std::ldexp(1.0, sub_texel_bits), inv_scale = 1 / scale;
  AxisCorners ss(tex.width, scale, inv_scale), ts(tex.height, scale, inv_scale);
  ss.add(s);
  ts.add(t);
  return shadow_linear_lo_hi(tex, ss, ts, layer, ref_lo, ref_hi, op, a, sub_texel_bits);
}

// Its ideal value alone: the exact weights, no allowed range (SampleRange::exact).
inline double shadow_linear_exact(const Texture2DArray& tex, double s, double t, float layer, float ref,
                                  Compare op, Address a) {
  const Footprint p = footprint(tex, s, t, layer, a, [&](float texel) { return compare(op, ref, texel); });
  return bilinear_weights(p.fa, p.fb).sum(p.c);
}

}  // namespace sc::ref
