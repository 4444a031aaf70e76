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
#include <vector>

#include "reference/common/bindings.h"
#include "reference/numerics/interval.h"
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
// footprint moves by one texel).
inline std::vector<double> footprint_candidates(double lo, double hi, int size) {
  std::vector<double> c{lo, hi};
  for (int k = int(std::floor(lo * size - 0.5)); k <= int(std::ceil(hi * size - 0.5)); ++k) {
    const double b = (k + 0.5) / size;
    if (b > lo && b <= hi) {
      c.push_back(b);
      c.push_back(std::nextafter(b, -1.0));
    }
  }
  return c;
}

// texture(sampler2DArrayShadow, vec4(s, t, layer, ref)), linear, clamp to edge,
// GREATER_OR_EQUAL, at Interval coordinates and reference: [lo, hi] without the hardware slack.
inline SampleRange shadow_linear_box(const Texture2DArray& tex, const Interval& s_in, const Interval& t_in, int layer,
                                     const Interval& ref_in, int sub_texel_bits) {
  const Interval s = s_in.closed(), t = t_in.closed(), ref = ref_in.closed();
  SampleRange r{INFINITY, -INFINITY};
  for (double s0 : footprint_candidates(s.lo, s.hi, tex.width))
    for (double t0 : footprint_candidates(t.lo, t.hi, tex.height)) {
      const auto lo = shadow_linear(tex, s0, t0, float(layer), float(ref.lo), Compare::greater_or_equal,
                                    Address::clamp_to_edge, sub_texel_bits);
      const auto hi = shadow_linear(tex, s0, t0, float(layer), float(ref.hi), Compare::greater_or_equal,
                                    Address::clamp_to_edge, sub_texel_bits);
      r.lo = std::min(r.lo, lo.lo);
      r.hi = std::max(r.hi, hi.hi);
    }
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
inline Interval sample_shadow_pcf(const Texture2DArray& tex, const GlobalUniformData& g, const glm::vec3& world_pos,
                                  const glm::vec3& world_normal, int cascade, int sub_texel_bits) {
  const IVec3 p = shadow_project(g, point(world_pos), point(world_normal), cascade);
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

// ---- blocker_search -------------------------------------------------------------------------

// textureLod(sampler2DArray, ...) with nearest filtering at Interval coordinates: every texel
// value the box can select (i = floor(s * width), clamped to the edge).
inline std::vector<float> nearest_candidates(const Texture2DArray& tex, const Interval& s_in, const Interval& t_in,
                                             int layer) {
  const Interval s = s_in.closed(), t = t_in.closed();
  std::vector<float> v;
  for (int j = int(std::floor(t.lo * tex.height)); j <= int(std::floor(t.hi * tex.height)); ++j)
    for (int i = int(std::floor(s.lo * tex.width)); i <= int(std::floor(s.hi * tex.width)); ++i)
      v.push_back(tex.fetch(i, j, layer, Address::clamp_to_edge));
  return v;
}

struct ShadowProjInput {  // ShadowProjData as the test passes it in (exact floats)
  glm::vec2 shadow_uv;
  float ref_depth, dz_du, dz_dv;
};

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
inline BlockerRange blocker_search(const Texture2DArray& tex, const GlobalUniformData& g, const ShadowProjInput& proj,
                                   int cascade, const Interval& rotation) {
  static const std::vector<glm::vec2> disk = poisson_disk(kPoissonDisks[0]);
  const int taps = std::clamp(int(g.pcss_blocker_samples), 1, 32);
  const Interval radius(g.cascade_light_size_uv[cascade]), scale_y(g.cascade_uv_scale_y[cascade]);
  const Interval c = sc::math::cos(rotation), s = sc::math::sin(rotation);
  BlockerRange out;
  Interval sum(0.0);
  double possible_lo = INFINITY, possible_hi = -INFINITY;
  for (int i = 0; i < taps; ++i) {
    const Interval px(disk[size_t(i)].x), py(disk[size_t(i)].y);
    const Interval ox = (px * c - py * s) * radius, oy = (px * s + py * c) * radius * scale_y;
    const Interval receiver =
        (Interval(proj.ref_depth) + Interval(proj.dz_du) * ox + Interval(proj.dz_dv) * oy).closed();
    const auto stored =
        nearest_candidates(tex, Interval(proj.shadow_uv.x) + ox, Interval(proj.shadow_uv.y) + oy, cascade);
    bool can_block = false, can_miss = false;
    for (float d : stored) {
      if (d > receiver.lo) {
        can_block = true;
        possible_lo = std::min(possible_lo, double(d));
        possible_hi = std::max(possible_hi, double(d));
      }
      if (!(d > receiver.hi)) can_miss = true;
    }
    const bool single_texel = std::all_of(stored.begin(), stored.end(), [&](float d) { return d == stored[0]; });
    if (can_block && can_miss) out.ambiguous = true;
    if (can_block && !can_miss && !single_texel) out.ambiguous = true;  // the depth added is not known
    out.count_hi += can_block;
    out.count_lo += can_block && !can_miss;
    if (can_block && !can_miss && single_texel) sum = sum + Interval(stored[0]);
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
  return blocker_search(tex, g, proj, cascade, Interval(rotation));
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
  if (a_hi <= 1e-12) {
    r.zero = true;
    r.du = r.dv = Interval(0.0);
    return r;
  }
  if (a_lo <= 1e-12) r.det_ambiguous = true;
  r.du = sc::math::clamp((dy[1] * dx[2] - dx[1] * dy[2]).closed() / det, -lim, lim);
  r.dv = sc::math::clamp((dx[0] * dy[2] - dy[0] * dx[2]).closed() / det, -lim, lim);
  return r;
}

}  // namespace sc::ref
