// Port of the testable part of glsl/common/shadow.glsl (select_cascade, shadow_distance_fade),
// the exact comparisons they branch on, and the generator of the file's Poisson disks
// (tools/generators/gen_poisson.cpp prints and writes them; tests/test_shadow.cpp checks the committed
// arrays against it).
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "reference/common/bindings.h"
#include "reference/common/noise.h"
#include "reference/numerics/interval.h"
#include "reference/numerics/interval_lanes.h"
#include "reference/numerics/math.h"
#include "reference/texture/sampling.h"

namespace sc {

// Comparisons the library makes between floats that are inputs or UBO values: exact on every
// driver (comparisons are not rounded), so the branch taken is known. On plain scalars they
// are the comparison; on Interval both operands must be exactly known points (an input or a
// UBO float, never a computed value, whose set of allowed results could straddle the other
// operand), and the comparison is taken on those points. Found by ADL from the port.
template <math::Plain T> bool exact_less(T a, T b) { return a < b; }
template <math::Plain T> bool exact_greater_equal(T a, T b) { return a >= b; }
template <math::Plain T> bool exact_greater(T a, T b) { return a > b; }

inline double exact_point(const Interval& x) {
  if (x.nan || x.ops != 0 || x.lo != x.hi)
    throw std::logic_error("exact comparison of a computed value: only inputs and UBO floats branch exactly");
  return x.lo;
}
inline bool exact_less(const Interval& a, const Interval& b) { return exact_point(a) < exact_point(b); }
inline bool exact_greater_equal(const Interval& a, const Interval& b) { return exact_point(a) >= exact_point(b); }
inline bool exact_greater(const Interval& a, const Interval& b) { return exact_point(a) > exact_point(b); }

namespace ref {

template <class T> using vec2 = glm::vec<2, T, glm::defaultp>;

// select_cascade as (cascade index, blend factor); see shadow.glsl for the design.
template <class T>
vec2<T> select_cascade(T view_depth, const GlobalUniformData& g) {
  using namespace sc::math;
  const int count = std::clamp(int(g.shadow_cascade_count), 1, int(MAX_SHADOW_CASCADES));
  int cascade = count - 1;
  for (int i = 0; i < count; ++i)
    if (exact_less(view_depth, T(g.cascade_splits[i]))) {
      cascade = i;
      break;
    }
  T blend = T(0);
  const T width = T(g.shadow_blend_width);
  if (cascade + 1 < count && exact_greater(width, T(0))) {
    const T split = T(g.cascade_splits[cascade]);
    const T start = split * (T(1) - width);
    blend = clamp((view_depth - start) / (split * width), T(0), T(1));
  }
  return {T(double(cascade)), blend};
}

template <class T>
T shadow_distance_fade(T view_depth, const GlobalUniformData& g) {
  using namespace sc::math;
  const T max_distance = T(g.shadow_max_distance), width = T(g.shadow_distance_fade_width);
  if (exact_greater_equal(view_depth, max_distance)) return T(1);
  if (!exact_greater(width, T(0))) return T(0);
  const T start = max_distance * (T(1) - width);
  return clamp((view_depth - start) / (max_distance * width), T(0), T(1));
}

// ---- Poisson disks -----------------------------------------------------------------------
//
// Dart throwing in the unit disk: candidates uniform in the square [-1, 1]^2 from a fixed-seed
// PCG32, kept when inside the disk and at least `min_distance` from every point kept so far.
// No transcendental function is involved (rejection instead of polar sampling), so the output
// is the same on every IEEE-754 machine. Coordinates are rounded to float before the checks,
// so the floats written into shadow.glsl satisfy the constraints themselves. Points come in
// acceptance order: each one is far from all earlier ones, so a prefix (fewer taps than the
// array holds, GlobalUBO.pcss_*_samples) is itself well spread.

struct PoissonDisk {
  const char* name;        // the GLSL array
  int count;
  double min_distance;     // pairwise, in the unit disk
  uint64_t seed;
};
// Minimum distances: a hexagonal packing of n points in the unit disk's area pi has spacing
// sqrt(2 pi / (sqrt(3) n)) (0.337 for 32, 0.272 for 49); dart throwing saturates at roughly
// 0.7 of it and the disk's rim costs more, so 0.6 of it, rounded down: 0.2 and 0.16.
inline constexpr PoissonDisk kPoissonDisks[] = {
    {"kBlockerSearchSamples", 32, 0.20, 0x5eed0032u},
    {"kPCFSamples", 49, 0.16, 0x5eed0049u},
};
inline constexpr int kPoissonMaxCandidates = 1 << 20;

struct Pcg32 {  // O'Neill 2014, PCG-XSH-RR 64/32
  uint64_t state, inc;
  explicit Pcg32(uint64_t seed) : state(0), inc((seed << 1) | 1) {
    next();
    state += seed;
    next();
  }
  uint32_t next() {
    const uint64_t old = state;
    state = old * 6364136223846793005ull + inc;
    const uint32_t xorshifted = uint32_t(((old >> 18) ^ old) >> 27), rot = uint32_t(old >> 59);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  double unit() { return double(next()) * 0x1p-32; }  // [0, 1), exact in double
};

inline std::vector<glm::vec2> poisson_disk(const PoissonDisk& d) {
  Pcg32 rng(d.seed);
  std::vector<glm::vec2> points;
  const double r2 = d.min_distance * d.min_distance;
  for (int tries = 0; int(points.size()) < d.count; ++tries) {
    if (tries == kPoissonMaxCandidates)
      throw std::runtime_error(std::string("poisson_disk: ") + d.name + " did not reach " +
                               std::to_string(d.count) + " points");
    const glm::vec2 p(float(2 * rng.unit() - 1), float(2 * rng.unit() - 1));
    const double px = p.x, py = p.y;
    if (px * px + py * py >= 1.0) continue;
    bool far = true;
    for (const auto& q : points) {
      const double dx = px - q.x, dy = py - q.y;
      if (dx * dx + dy * dy < r2) {
        far = false;
        break;
      }
    }
    if (far) points.push_back(p);
  }
  return points;
}

// The text shadow.glsl holds between its marker lines (the markers not included).
inline constexpr const char* kPoissonBegin = "// BEGIN POISSON DISKS (generated by tools/generators/gen_poisson.cpp; do not edit)";
inline constexpr const char* kPoissonEnd = "// END POISSON DISKS";

inline std::string poisson_glsl() {
  std::string s;
  char buf[64];
  for (const auto& d : kPoissonDisks) {
    const auto pts = poisson_disk(d);
    std::snprintf(buf, sizeof buf, "%.2f", d.min_distance);
    s += "// " + std::to_string(d.count) + " points in the unit disk, pairwise distance >= " + buf + "\n";
    s += "const vec2 " + std::string(d.name) + "[" + std::to_string(d.count) + "] = vec2[](\n";
    for (size_t i = 0; i < pts.size(); ++i) {
      std::snprintf(buf, sizeof buf, "    vec2(%.9g, %.9g)", double(pts[i].x), double(pts[i].y));
      s += buf;
      s += i + 1 < pts.size() ? ",\n" : "\n";
    }
    s += ");\n";
  }
  return s;
}

}  // namespace ref
}  // namespace sc

// ---- The shadow-map functions ------------------------------------------------------------
//
// Port of the shadow-map functions of glsl/common/shadow.glsl (sample_shadow_pcf,
// blocker_search, the projection and the receiver-plane solve of prepare_shadow_proj) on top
// of reference/texture/sampling.h, as sets of allowed results.
//
// How a result is bounded:
// - The arithmetic before a texture lookup (normal offset, matrix x vector, * 0.5 + 0.5, the
//   tap offset) is one polynomial segment of the Interval scalar (reference/numerics/interval.h): every
//   evaluation order at once, each monomial's |value| times gamma of its most roundings.
// - A lookup at an Interval coordinate is the union of sampling.h's ranges over the corners of
//   the coordinate box and over both sides of every texel-centre line inside it: within one
//   2x2 footprint the bilinear sum is bilinear in (alpha, beta), so its extremes over a box of
//   allowed weights sit at the box's corners, and sampling.h's linear() already takes the
//   corners of the subTexelPrecisionBits quantisation at each point. The depth reference is an
//   Interval too: GREATER_OR_EQUAL passes more texels for a larger reference, so the lowest
//   sum is taken at its lower end and the highest at its upper end.
// - The hardware's weighted sum itself is computed in float by the texture unit: the 0/1
//   terms times the weights, three additions of values in [0, 1], each rounding < 2^-24 of
//   the exact sum; 4 x 2^-24 as in tests/harness/test_texture.cpp (kHardwarePcfSlack).
// - The PCF loop then adds (2r + 1)^2 such values in float, in whatever order the compiler
//   chooses (Interval: gamma_(n-1) times the sum of the tap upper bounds), and divides by the
//   tap count, an exact float (an integer <= 49): 2.5 ULP (precision.md).
namespace sc::ref {

inline constexpr double kHardwarePcfSlack = 4 * 0x1p-24;

using IVec3 = glm::vec<3, Interval, glm::defaultp>;

// shadow_offset_position + shadow_project, in the GLSL's order (the Interval bound covers any
// other): world -> (u, v, depth) of the cascade, one open polynomial segment per component.
inline IVec3 shadow_project(const GlobalUniformData& g, const IVec3& world_pos, const IVec3& world_normal,
                            int cascade, bool offset = true) {
  const glm::mat4& m = g.cascade_view_proj[cascade];
  IVec3 q = world_pos;
  if (offset) {
    const Interval k = Interval(g.shadow_normal_offset) * Interval(g.cascade_texel_world_size[cascade]);
    for (int i = 0; i < 3; ++i) q[i] = world_pos[i] + world_normal[i] * k;
  }
  IVec3 p;
  for (int i = 0; i < 3; ++i)
    p[i] = Interval(m[0][i]) * q[0] + Interval(m[1][i]) * q[1] + Interval(m[2][i]) * q[2] + Interval(m[3][i]);
  p[0] = p[0] * Interval(0.5) + Interval(0.5);
  p[1] = p[1] * Interval(0.5) + Interval(0.5);
  return p;
}

// shadow_project_direction: the same matrix at w = 0, clip.xy * 0.5.
inline IVec3 shadow_project_direction(const GlobalUniformData& g, const IVec3& d, int cascade) {
  const glm::mat4& m = g.cascade_view_proj[cascade];
  IVec3 p;
  for (int i = 0; i < 3; ++i) p[i] = Interval(m[0][i]) * d[0] + Interval(m[1][i]) * d[1] + Interval(m[2][i]) * d[2];
  p[0] = p[0] * Interval(0.5);
  p[1] = p[1] * Interval(0.5);
  return p;
}

inline IVec3 point(const glm::vec3& v) { return IVec3(Interval(v.x), Interval(v.y), Interval(v.z)); }

// Positions at which to evaluate sampling.h inside [lo, hi] along an axis of `size` texels:
// the ends, and both sides of every texel-centre line (k + 0.5) / size inside (there the 2x2
// footprint moves by one texel). In place: shadow_linear_box asks for them on a box that
// spans at most 9 texels along an axis (at most 8 lines inside, 18 positions).
struct FootprintCandidates {
  static constexpr int kMax = 24;
  double at[kMax];
  int n = 0;
  FootprintCandidates(double lo, double hi, int size) {
    push(lo);
    push(hi);
    for (int k = int(std::floor(lo * size - 0.5)); k <= int(std::ceil(hi * size - 0.5)); ++k) {
      const double b = (k + 0.5) / size;
      if (b > lo && b <= hi) {
        push(b);
        push(std::nextafter(b, -1.0));
      }
    }
  }
  void push(double x) {
    if (n == kMax) throw std::logic_error("FootprintCandidates: a box wider than shadow_linear_box searches");
    at[n++] = x;
  }
  const double* begin() const { return at; }
  const double* end() const { return at + n; }
};

// texture(sampler2DArrayShadow, vec4(s, t, layer, ref)), linear, clamp to edge,
// GREATER_OR_EQUAL, at Interval coordinates and reference: [lo, hi] without the hardware slack.
inline SampleRange shadow_linear_box(const Texture2DArray& tex, const Interval& s_in, const Interval& t_in, int layer,
                                     const Interval& ref_in, int sub_texel_bits) {
  const Interval s = s_in.closed(), t = t_in.closed(), ref = ref_in.closed();
  // Every texel any footprint in the box can touch (texels floor(u - 0.5) and the next, u =
  // s * width, over the box): when all of them pass at the lowest reference, or all fail at
  // the highest, the result is exactly 1 or 0 whatever the weights (a weighted average with
  // weights summing to 1). Most taps of a shadow map lie in such a region; the exact search
  // below is for the others.
  {
    const int i0 = int(std::floor(s.lo * tex.width - 0.5)), i1 = int(std::floor(s.hi * tex.width - 0.5)) + 1;
    const int j0 = int(std::floor(t.lo * tex.height - 0.5)), j1 = int(std::floor(t.hi * tex.height - 0.5)) + 1;
    bool all_pass = true, all_fail = true;
    for (int j = j0; j <= j1 && (all_pass || all_fail); ++j)
      for (int i = i0; i <= i1 && (all_pass || all_fail); ++i) {
        const float texel = tex.fetch(i, j, layer, Address::clamp_to_edge);
        all_pass = all_pass && compare(Compare::greater_or_equal, float(ref.lo), texel) == 1;
        all_fail = all_fail && compare(Compare::greater_or_equal, float(ref.hi), texel) == 0;
      }
    if (all_pass || all_fail) {
      const double v = all_pass ? 1 : 0;
      return {v, v, v};
    }
    // A box wider than 3 x 3 texels over texels that differ: its footprints reach both a passing
    // and a failing texel, and the search below (quadratic in the texel lines the box crosses)
    // would only confirm [0, 1].
    if ((i1 - i0) * (j1 - j0) > 9)
      return {0, 1,
              shadow_linear_exact(tex, s.v, t.v, float(layer), float(ref.v), Compare::greater_or_equal,
                                  Address::clamp_to_edge)};
  }
  SampleRange r{INFINITY, -INFINITY};
  const double scale = std::ldexp(1.0, sub_texel_bits), inv_scale = 1 / scale;
  AxisCorners ss(tex.width, scale, inv_scale), ts(tex.height, scale, inv_scale);
  for (double s0 : FootprintCandidates(s.lo, s.hi, tex.width)) ss.add(s0);
  for (double t0 : FootprintCandidates(t.lo, t.hi, tex.height)) ts.add(t0);
  std::tie(r.lo, r.hi) = shadow_linear_lo_hi(tex, ss, ts, float(layer), float(ref.lo), float(ref.hi),
                                             Compare::greater_or_equal, Address::clamp_to_edge, sub_texel_bits);
  // The reference value: exact weights at the coordinates and depth evaluated in double.
  r.exact = shadow_linear_exact(tex, s.v, t.v, float(layer), float(ref.v), Compare::greater_or_equal,
                                Address::clamp_to_edge);
  return r;
}

// One hardware PCF lookup as an operand of the float arithmetic that follows.
inline Interval pcf_tap(const Texture2DArray& tex, const Interval& s, const Interval& t, int layer,
                        const Interval& ref, int sub_texel_bits) {
  const auto r = shadow_linear_box(tex, s, t, layer, ref, sub_texel_bits);
  const double lo = std::max(0.0, r.lo - kHardwarePcfSlack), hi = std::min(1.0, r.hi + kHardwarePcfSlack);
  return Interval::range(lo, hi, r.exact);
}

// sample_shadow_pcf(world_pos, world_normal, cascade): radius 0 is one lookup; radius r a
// (2r + 1)^2 grid of lookups one texel apart, summed and divided by the tap count.
// The world position may be a computed one (a set); the normal is exact.
inline Interval sample_shadow_pcf(const Texture2DArray& tex, const GlobalUniformData& g, const IVec3& world_pos,
                                  const IVec3& world_normal, int cascade, int sub_texel_bits) {
  const IVec3 p = shadow_project(g, world_pos, world_normal, cascade);
  const int r = int(g.shadow_pcf_radius);
  if (r <= 0) return pcf_tap(tex, p[0], p[1], cascade, p[2], sub_texel_bits);
  const Interval texel(g.shadow_texel_size);
  Interval sum(0.0);
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x)
      sum = sum + pcf_tap(tex, p[0] + Interval(double(x)) * texel, p[1] + Interval(double(y)) * texel, cascade, p[2],
                          sub_texel_bits);
  const double side = 2 * r + 1;
  return (sum / Interval(side * side)).closed();
}
inline Interval sample_shadow_pcf(const Texture2DArray& tex, const GlobalUniformData& g, const glm::vec3& world_pos,
                                  const glm::vec3& world_normal, int cascade, int sub_texel_bits) {
  return sample_shadow_pcf(tex, g, point(world_pos), point(world_normal), cascade, sub_texel_bits);
}

// ---- blocker_search -------------------------------------------------------------------------

// textureLod(sampler2DArray, ...) with nearest filtering at Interval coordinates: f(value) of
// every texel the box can select (i = floor(s * width), clamped to the edge), rows first.
template <class F>
void nearest_candidates(const Texture2DArray& tex, const Interval& s_in, const Interval& t_in, int layer, F&& f) {
  const Interval s = s_in.closed(), t = t_in.closed();
  for (int j = int(std::floor(t.lo * tex.height)); j <= int(std::floor(t.hi * tex.height)); ++j)
    for (int i = int(std::floor(s.lo * tex.width)); i <= int(std::floor(s.hi * tex.width)); ++i)
      f(tex.fetch(i, j, layer, Address::clamp_to_edge));
}

// ---- The taps' boxes, several taps at once ----------------------------------------------------
//
// The arithmetic of a tap before its lookup (the disk offset rotated, scaled, added to the
// coordinates, and the receiver plane at the tap) is the same formula for every tap of a
// pixel with another (px, py): each tap a lane of IntervalLanes (interval_lanes.h), whose sets
// are the scalar Interval's bit for bit. A lane that leaves the lanes' mirrored path is
// computed again on the scalar Interval, as the judges do.

// A tap's lookup: its coordinates and the receiver's depth there, each closed.
template <class T>
struct TapBox {
  T s, t, receiver;
};

// boxes[i] = box(px_i, py_i, lift) for the first `taps` offsets of `disk`: box is generic in
// the interval type, and lift(Interval) makes an exact or closed operand of that type.
template <class Box>
void tap_boxes(const std::vector<glm::vec2>& disk, int taps, const Box& box, TapBox<Interval>* boxes) {
  constexpr int kMaxTaps = 64;
  if (taps > kMaxTaps || taps > int(disk.size())) throw std::logic_error("tap_boxes: more taps than the disk holds");
  bool slow[kMaxTaps] = {};
  lanes::run([&](auto level) {
    using L = typename decltype(level)::IntervalLanes;
    constexpr int kLanes = L::kLanes;
    const auto lift = [](const Interval& k) { return L::broadcast(k); };
    for (int first = 0; first < taps; first += kLanes) {
      typename decltype(level)::F64 px, py;
      for (int l = 0; l < kLanes; ++l) {  // the last lanes repeat the last tap
        const size_t i = size_t(std::min(first + l, taps - 1));
        px[l] = disk[i].x;
        py[l] = disk[i].y;
      }
      const TapBox<L> b = box(L::leaves(px), L::leaves(py), lift);
      for (int l = 0; l < kLanes && first + l < taps; ++l) {
        slow[first + l] = b.s.is_slow(l) || b.t.is_slow(l) || b.receiver.is_slow(l);
        boxes[first + l] = {b.s.lane(l), b.t.lane(l), b.receiver.lane(l)};
      }
    }
  });
  const auto same = [](const Interval& k) { return k; };
  for (int i = 0; i < taps; ++i)
    if (slow[i]) boxes[i] = box(Interval(disk[size_t(i)].x), Interval(disk[size_t(i)].y), same);
}

struct ShadowProjInput {  // ShadowProjData as the test passes it in (exact floats)
  glm::vec2 shadow_uv;
  float ref_depth, dz_du, dz_dv;
};
// ShadowProjData as a set of allowed values: what prepare_shadow_proj may have returned for a
// computed position (each field closed, a float range).
struct ShadowProjRange {
  Interval u, v, ref_depth, dz_du, dz_dv;
};
// The two taps' formulas, as the GLSL writes them, for tap_boxes: px, py the disk offset in T,
// lift(x) an Interval operand in T. blocker_search's: the offset rotated by (c, s), scaled by
// the light size and (1, scale_y), one open segment each (the GLSL closes nothing in between).
template <class T, class Lift>
TapBox<T> blocker_tap_box(const T& px, const T& py, const Lift& lift, const Interval& c, const Interval& s,
                          const Interval& radius, const Interval& scale_y, const ShadowProjRange& proj) {
  const T ox = (px * lift(c) - py * lift(s)) * lift(radius);
  const T oy = (px * lift(s) + py * lift(c)) * lift(radius) * lift(scale_y);
  return {(lift(proj.u) + ox).closed(), (lift(proj.v) + oy).closed(),
          (lift(proj.ref_depth) + lift(proj.dz_du) * ox + lift(proj.dz_dv) * oy).closed()};
}
// sample_shadow_pcss's filter taps: the rotation and the penumbra scaling each closed (a
// function's result and a float product in the GLSL).
template <class T, class Lift>
TapBox<T> pcf_tap_box(const T& px, const T& py, const Lift& lift, const Interval& c, const Interval& s,
                      const Interval& penumbra, const Interval& scale_y, const ShadowProjRange& proj) {
  const T ox = ((px * lift(c) - py * lift(s)).closed() * lift(penumbra)).closed();
  const T oy = ((px * lift(s) + py * lift(c)).closed() * lift(penumbra) * lift(scale_y)).closed();
  return {(lift(proj.u) + ox).closed(), (lift(proj.v) + oy).closed(),
          (lift(proj.ref_depth) + lift(proj.dz_du) * ox + lift(proj.dz_dv) * oy).closed()};
}

inline ShadowProjRange range_of(const ShadowProjInput& p) {
  return {Interval(p.shadow_uv.x), Interval(p.shadow_uv.y), Interval(p.ref_depth), Interval(p.dz_du),
          Interval(p.dz_dv)};
}

struct BlockerRange {
  double count_lo = 0, count_hi = 0;  // num_blockers: an exact small integer in float
  double avg_lo = 0, avg_hi = 0;      // avg_blocker (0 when no blocker)
  bool ambiguous = false;             // some tap's verdict or texel depends on rounding
};

// blocker_search(proj, cascade, rotation, avg, n): tap i of kBlockerSearchSamples rotated by
// (cos, sin)(rotation) -- 2^-11 absolute error each, for rotation in [-pi, pi] only -- scaled
// by cascade_light_size_uv and (1, cascade_uv_scale_y); a blocker when the stored depth is
// greater than the receiver plane at the tap. The count is exact once every tap's verdict is
// known; where a tap may go either way (its texel or its comparison is within rounding) the
// count is a range. The average is sum / count in float (gamma_(n-1) and 2.5 ULP); where the
// set of blockers is not known it is bounded by the smallest and largest depth any possible
// blocker has.
// The rotation may be an Interval itself (sample_shadow_pcss's, from the noise's allowed arcs).
inline BlockerRange blocker_search(const Texture2DArray& tex, const GlobalUniformData& g, const ShadowProjRange& proj,
                                   int cascade, const Interval& rotation) {
  static const std::vector<glm::vec2> disk = poisson_disk(kPoissonDisks[0]);
  const int taps = std::clamp(int(g.pcss_blocker_samples), 1, 32);
  const Interval radius(g.cascade_light_size_uv[cascade]), scale_y(g.cascade_uv_scale_y[cascade]);
  const Interval c = sc::math::cos(rotation), s = sc::math::sin(rotation);
  BlockerRange out;
  Interval sum(0.0);
  double possible_lo = INFINITY, possible_hi = -INFINITY;
  TapBox<Interval> boxes[32];
  tap_boxes(disk, taps, [&](const auto& px, const auto& py, const auto& lift) {
    return blocker_tap_box(px, py, lift, c, s, radius, scale_y, proj);
  }, boxes);
  for (int i = 0; i < taps; ++i) {
    const Interval& receiver = boxes[i].receiver;
    bool can_block = false, can_miss = false, single_texel = true, first = true;
    float stored = 0;  // the first texel the box can select
    nearest_candidates(tex, boxes[i].s, boxes[i].t, cascade, [&](float d) {
      if (first) stored = d;
      single_texel = single_texel && d == stored;
      first = false;
      if (d > receiver.lo) {
        can_block = true;
        possible_lo = std::min(possible_lo, double(d));
        possible_hi = std::max(possible_hi, double(d));
      }
      if (!(d > receiver.hi)) can_miss = true;
    });
    if (can_block && can_miss) out.ambiguous = true;
    if (can_block && !can_miss && !single_texel) out.ambiguous = true;  // the depth added is not known
    out.count_hi += can_block;
    out.count_lo += can_block && !can_miss;
    if (can_block && !can_miss && single_texel) sum = sum + Interval(stored);
  }
  if (out.count_hi == 0) return out;  // no blocker possible: avg 0, n 0
  if (!out.ambiguous) {
    const Interval avg = (sum / Interval(out.count_lo)).closed();
    out.avg_lo = avg.lo;
    out.avg_hi = avg.hi;
  } else {
    // n values each in [possible_lo, possible_hi], summed and divided in float.
    out.avg_lo = INFINITY;
    out.avg_hi = -INFINITY;
    for (double n = std::max(1.0, out.count_lo); n <= out.count_hi; ++n) {
      Interval acc(0.0);
      for (int k = 0; k < int(n); ++k) acc = acc + Interval::range(possible_lo, possible_hi, possible_lo);
      const Interval avg = (acc / Interval(n)).closed();
      out.avg_lo = std::min(out.avg_lo, avg.lo);
      out.avg_hi = std::max(out.avg_hi, avg.hi);
    }
    if (out.count_lo == 0) out.avg_lo = 0;  // no blocker at all is possible: avg 0
  }
  return out;
}

inline BlockerRange blocker_search(const Texture2DArray& tex, const GlobalUniformData& g, const ShadowProjInput& proj,
                                   int cascade, float rotation) {
  return blocker_search(tex, g, range_of(proj), cascade, Interval(rotation));
}

// ---- prepare_shadow_proj's receiver-plane solve ------------------------------------------------

// The gradient (dz_du, dz_dv) from the screen derivatives of the world position, as the GLSL
// writes it: J^-T dz over the projected derivatives, 0 when |det| <= 1e-12, clamped to
// +-0.01. `det_ambiguous` is set when the det interval straddles the 1e-12 threshold (either
// branch may be taken).
struct GradientRange {
  Interval du, dv;
  bool det_ambiguous = false;
  bool zero = false;  // the edge-on branch is taken for sure
};

inline GradientRange receiver_plane_gradient(const GlobalUniformData& g, const IVec3& dx_world, const IVec3& dy_world,
                                             int cascade) {
  const IVec3 dx = shadow_project_direction(g, dx_world, cascade), dy = shadow_project_direction(g, dy_world, cascade);
  const Interval det = (dx[0] * dy[1] - dx[1] * dy[0]).closed();
  GradientRange r;
  const double a_lo = det.lo > 0 ? det.lo : det.hi < 0 ? -det.hi : 0.0;
  const double a_hi = std::max(std::fabs(det.lo), std::fabs(det.hi));
  const Interval lim(0.01f);
  // The GLSL's literal 1e-12 is a float: the threshold is that float, not the double 1e-12
  // (about 40 floats lie between them).
  constexpr double kEdgeOn = double(1e-12f);
  if (a_hi <= kEdgeOn) {
    r.zero = true;
    r.du = r.dv = Interval(0.0);
    return r;
  }
  if (a_lo <= kEdgeOn) r.det_ambiguous = true;
  r.du = sc::math::clamp((dy[1] * dx[2] - dx[1] * dy[2]).closed() / det, -lim, lim);
  r.dv = sc::math::clamp((dx[0] * dy[2] - dy[0] * dx[2]).closed() / det, -lim, lim);
  return r;
}


// ---- sample_shadow_pcss, blend_cascade_shadow ---------------------------------------------------

inline constexpr float SHADOW_ROTATION_TURN = 6.28318453f;  // shadow.glsl's constants, as floats
inline constexpr float SHADOW_MAX_PENUMBRA_TEXELS = 64.0f;
inline constexpr uint32_t PCSS_FLAG_BLOCKER_EARLY_OUT = 1u << 0;

// The union of two allowed sets (a hull: a float range).
inline Interval unite(const Interval& a, const Interval& b) {
  const Interval x = a.closed(), y = b.closed();
  Interval r = Interval::range(std::min(x.lo, y.lo), std::max(x.hi, y.hi), x.v);
  r.nan = x.nan || y.nan;
  return r;
}

// prepare_shadow_proj at a computed world position whose screen derivatives are allowed to be
// dx_world, dy_world: the projection and the receiver-plane gradient, the gradient's set
// joined with 0 where the determinant may fall on either side of the edge-on threshold.
inline ShadowProjRange prepare_shadow_proj(const GlobalUniformData& g, const IVec3& world_pos, const IVec3& world_normal,
                                           const IVec3& dx_world, const IVec3& dy_world, int cascade) {
  const IVec3 p = shadow_project(g, world_pos, world_normal, cascade);
  const GradientRange grad = receiver_plane_gradient(g, dx_world, dy_world, cascade);
  ShadowProjRange r{p[0].closed(), p[1].closed(), p[2].closed(), grad.du.closed(), grad.dv.closed()};
  if (grad.det_ambiguous) {
    r.dz_du = unite(r.dz_du, Interval(0.0));
    r.dz_dv = unite(r.dz_dv, Interval(0.0));
  }
  return r;
}

// sample_shadow_pcss's rotation at a pixel centre: (interleaved_gradient_noise(frag) - 0.5) *
// SHADOW_ROTATION_TURN, one allowed set per arc of the noise (noise.h keeps an input whose
// noise may wrap past 1 as two narrow arcs, not the whole turn).
inline std::vector<Interval> pcss_rotations(const glm::vec2& frag) {
  std::vector<Interval> r;
  for (const Interval& arc : interleaved_gradient_noise_arcs(glm::vec<2, Interval, glm::defaultp>(frag.x, frag.y)))
    r.push_back(((arc - Interval(0.5)) * Interval(SHADOW_ROTATION_TURN)).closed());
  return r;
}

// sample_shadow_pcss(proj, cascade) for a rotation in `rotation`, as its allowed set:
// - the blocker search's allowed counts and average (blocker_search above);
// - no blocker possible: exactly 1; the early-out (flag set, every tap a blocker): exactly 0;
// - otherwise the penumbra (avg - ref_depth) * cascade_pcss_scale, clamped to [1, 64] texels
//   (an exact clamp; 64 * texel is a rounded product), and pcss_pcf_samples taps of
//   kPCFSamples rotated by the same angle and scaled by that penumbra, each a hardware PCF
//   lookup against the receiver plane at the tap (pcf_tap), summed and divided by the tap
//   count (an exact small integer: 2.5 ULP).
// The penumbra, the rotation and the plane enter every tap as their whole allowed sets, taken
// independently per tap: a superset of what one evaluation can return, never narrower. Where
// the search's outcome is not known, the union of every outcome's set.
inline Interval sample_shadow_pcss(const Texture2DArray& tex, const GlobalUniformData& g, const ShadowProjRange& proj,
                                   int cascade, const Interval& rotation, int sub_texel_bits) {
  static const std::vector<glm::vec2> disk = poisson_disk(kPoissonDisks[1]);
  const BlockerRange b = blocker_search(tex, g, proj, cascade, rotation);
  if (b.count_hi == 0) return Interval(1.0);
  bool any = false;
  Interval out(0.0);
  auto add = [&](const Interval& x) {
    out = any ? unite(out, x) : x.closed();
    any = true;
  };
  if (b.count_lo == 0) add(Interval(1.0));
  const double blocker_taps = std::clamp(int(g.pcss_blocker_samples), 1, 32);
  const bool early_out = (g.pcss_flags & PCSS_FLAG_BLOCKER_EARLY_OUT) != 0;
  if (early_out && b.count_hi >= blocker_taps) add(Interval(0.0));
  // The filter runs for a count of at least 1 that does not take the early-out.
  if (!(early_out && std::max(1.0, b.count_lo) >= blocker_taps)) {
    const Interval texel(g.shadow_texel_size);
    const Interval avg = Interval::range(b.avg_lo, b.avg_hi, 0.5 * (b.avg_lo + b.avg_hi));
    const Interval penumbra = sc::math::clamp(((avg - proj.ref_depth) * Interval(g.cascade_pcss_scale[cascade])).closed(),
                                              texel, (Interval(SHADOW_MAX_PENUMBRA_TEXELS) * texel).closed());
    const int taps = std::clamp(int(g.pcss_pcf_samples), 1, 49);
    const Interval c = sc::math::cos(rotation), s = sc::math::sin(rotation);
    const Interval scale_y(g.cascade_uv_scale_y[cascade]);
    Interval sum(0.0);
    TapBox<Interval> boxes[49];
    tap_boxes(disk, taps, [&](const auto& px, const auto& py, const auto& lift) {
      return pcf_tap_box(px, py, lift, c, s, penumbra, scale_y, proj);
    }, boxes);
    for (int i = 0; i < taps; ++i)
      sum = sum + pcf_tap(tex, boxes[i].s, boxes[i].t, cascade, boxes[i].receiver, sub_texel_bits);
    add(sum / Interval(double(taps)));
  }
  return out;
}

// sample_shadow_pcss at the pixel centre `frag` (gl_FragCoord.xy): the union over the
// rotation's arcs.
inline Interval sample_shadow_pcss(const Texture2DArray& tex, const GlobalUniformData& g, const ShadowProjRange& proj,
                                   int cascade, const glm::vec2& frag, int sub_texel_bits) {
  const auto rotations = pcss_rotations(frag);
  Interval out = sample_shadow_pcss(tex, g, proj, cascade, rotations[0], sub_texel_bits);
  for (size_t i = 1; i < rotations.size(); ++i)
    out = unite(out, sample_shadow_pcss(tex, g, proj, cascade, rotations[i], sub_texel_bits));
  return out;
}

// blend_cascade_shadow(world_pos, world_normal, view_depth) given the allowed set of the
// shadow (PCF or PCSS, per the UBO's mode) in each cascade at this pixel: select_cascade's
// cascade (exact comparisons) and blend factor, the distance fade; exactly 1 once the fade may
// reach 1; the cross-fade with the next cascade wherever the blend factor may be > 0 (joined
// with the cascade's own shadow where it may also be 0); then mix(shadow, 1, fade).
inline Interval blend_cascade_shadow(const GlobalUniformData& g, float view_depth, const Interval shadow_of[4]) {
  const vec2<Interval> sel = select_cascade(Interval(view_depth), g);
  const int cascade = int(sel.x.v);
  const Interval blend = sel.y.closed();
  const int count = std::clamp(int(g.shadow_cascade_count), 1, int(MAX_SHADOW_CASCADES));
  const int next = std::min(cascade + 1, count - 1);
  const Interval fade = shadow_distance_fade(Interval(view_depth), g).closed();
  if (fade.lo >= 1) return Interval(1.0);
  Interval shadow = shadow_of[cascade];
  if (blend.lo > 0) shadow = sc::math::mix(shadow_of[cascade], shadow_of[next], blend).closed();
  else if (blend.hi > 0) shadow = unite(shadow, sc::math::mix(shadow_of[cascade], shadow_of[next], blend));
  Interval r = sc::math::mix(shadow, Interval(1.0), fade).closed();
  if (fade.hi >= 1) r = unite(r, Interval(1.0));
  return r;
}

}  // namespace sc::ref
