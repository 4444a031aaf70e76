// Port of the testable part of glsl/common/shadow.glsl (select_cascade, shadow_distance_fade),
// the exact comparisons they branch on, and the generator of the file's Poisson disks
// (tools/gen_poisson.cpp prints and writes them; tests/test_shadow.cpp checks the committed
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

#include "reference/math.h"
#include "reference/scene_data.h"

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
inline constexpr const char* kPoissonBegin = "// BEGIN POISSON DISKS (generated by tools/gen_poisson.cpp; do not edit)";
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
