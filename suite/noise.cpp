// glsl/common/noise.glsl under test, with a circular judge.
//
// The noise is a point on the circle [0, 1): fract wraps at 1, so a GPU value of 0.9999
// against a reference of 0.0001 is 2e-4 away, not the 2^30 float steps between them on the
// float line. The judge therefore works in a circular coordinate centred on the reference r:
//     u(x) = 1.5 + wrap(x - r),   wrap(t) = t - round(t) in [-0.5, 0.5],
// which lies in [1, 2], where the float spacing is a uniform 2^-23. Distances in the
// statistics are absolute errors in units of 2^-23 ("ULP" below means that). The allowed
// set is the union of arcs from reference/common/noise.h (the inner and outer fract's pieces,
// precision.md: fract correctly rounded, dot any order, the product correctly rounded); the
// GPU value passes if it lies in one of them. Rounded outward to the 2^-23 grid of u, an arc
// is at most one grid step (1.2e-7) wider than the exact arc; the arcs are ~1e-4 wide at
// screen coordinates near 2048 (53 * the ulp of the inner dot), so the leniency is 1e-3 of
// the width. An arc of half the circle or more allows everything (unconstrained).
//
// Domain: interleaved_gradient_noise over every pixel centre (x + 0.5, y + 0.5) of a 1024 x
// 1024 tile spread over a 4K screen (x = 0.5 + 3.75 i, y = 0.5 + 2.1 j, plus 0 and the edge
// pixels of 4K and 8K); the temporal variant over 1024 positions x 1024 frames (0..1019
// and four large frame numbers, where the shift makes the inner fract so coarse that the set
// becomes the whole circle: counted as unconstrained, which is what the rules give).
#include <cmath>

#include "harness/judge/circular.h"
#include "harness/registry/declare.h"
#include "reference/common/noise.h"
#include "suite/domains.h"

namespace sc {
namespace {

using V2I = glm::vec<2, Interval, glm::defaultp>;
using V2L = glm::vec<2, long double, glm::defaultp>;

// The port inlined whole into the loop (as judge.h's call_inlined does for the other judges):
// Intervals passed by value across a call are copied through the stack with loads that
// cannot be store-forwarded, which was most of this judge's own time (perf, 12-20).
JudgeFn circular_judge(bool temporal) {
  return [temporal](const float* in, const float* gpu, uint64_t first, size_t n, Judgement& J) __attribute__((flatten)) {
    const int width = temporal ? 3 : 2;
    for (size_t i = 0; i < n; ++i) {
      const float* x = in + i * size_t(width);
      const uint64_t sample = first + i;
      const uint32_t frame = temporal ? uint32_t(x[2]) : 0;
      const long double rl = temporal ? ref::interleaved_gradient_noise(V2L(x[0], x[1]), frame)
                                      : ref::interleaved_gradient_noise(V2L(x[0], x[1]));
      const double r = double(rl);
      const bool measure_width = sample % Judgement::kWidthStride == 0;
      if (gpu[i] == float(r) && !measure_width) {
        J.record_exact();
        continue;
      }
      const V2I p{Interval(x[0]), Interval(x[1])};
      const auto arcs = temporal ? ref::interleaved_gradient_noise_arcs(p, frame)
                                 : ref::interleaved_gradient_noise_arcs(p);
      judge_circular(sample, x, width, gpu[i], r, {arcs.begin(), arcs.end()}, measure_width, J);
    }
  };
}

Factor screen_axis(float step, std::vector<float> extra) {
  Factor f{1, std::move(extra)};
  for (int i = 0; f.rows() < 1024; ++i) f.values.push_back(0.5f + step * float(i));
  return f;
}

Factor positions() {  // 1024 (x, y) pixel centres, shuffled pairs of the two axes
  const Factor xs = screen_axis(3.75f, {0.0f, 3839.5f, 7679.5f}), ys = screen_axis(2.1f, {0.0f, 2159.5f, 4319.5f});
  Factor f{2, {}};
  const Factor perm = domains::rows_of(scalar_factor([] {
                                         std::vector<float> v(1024);
                                         for (int i = 0; i < 1024; ++i) v[size_t(i)] = float(i);
                                         return v;
                                       }()),
                                       2, 3);
  for (size_t i = 0; i < 1024; ++i)
    f.values.insert(f.values.end(), {xs.values[i], ys.values[size_t(perm.values[2 * i + 1])]});
  return f;
}

Factor frames() {
  Factor f{1, {}};
  for (int i = 0; i < 1020; ++i) f.values.push_back(float(i));
  for (float big : {65535.0f, 1048575.0f, 4194303.0f, 16777215.0f}) f.values.push_back(big);
  return f;
}

constexpr auto noise = [](auto p) { return ref::interleaved_gradient_noise(p); };
constexpr auto temporal_noise = [](auto p, auto frame) { return ref::interleaved_gradient_noise(p, uint32_t(frame)); };

// As written (SignedZeroInfNanPreserve) lavapipe's noise is the float port bit for bit
// (../shared/docs/lavapipe.md): the strict judge needs no circular distance for equality.
SC_REGISTER_FUNCTION(declare<float(glm::vec2), with_strict>(
    {"screen_pos"}, judged_by(circular_judge(false), noise), {
    .function = "interleaved_gradient_noise",
    .domain_note = "screen_pos: 1024 x 1024 pixel centres over a 4K screen, plus 0 and the 4K/8K edges; "
                   "values shown on the circle as u = 1.5 + wrap(x - reference), in units of 2^-23",
    .domain = [] {
      const Factor xs = screen_axis(3.75f, {0.0f, 3839.5f, 7679.5f});
      const Factor ys = screen_axis(2.1f, {0.0f, 2159.5f, 4319.5f});
      return Domain({xs, ys});
    },
    .id = "interleaved_gradient_noise",
    .circular = true,
}));

SC_REGISTER_FUNCTION(declare<float(glm::vec2, float)>(
    {"screen_pos", "frame"}, judged_by(circular_judge(true), temporal_noise), {
    .function = "interleaved_gradient_noise",
    .call = "interleaved_gradient_noise(screen_pos, uint(frame))",
    .domain_note = "screen_pos: 1024 pixel centres over a 4K screen x frame 0..1019 and 65535, 2^20-1, 2^22-1, "
                   "2^24-1; values shown on the circle as u = 1.5 + wrap(x - reference), in units of 2^-23",
    .domain = [] { return Domain({positions(), frames()}); },
    .id = "interleaved_gradient_noise_temporal",
    .circular = true,
}));

}  // namespace
}  // namespace sc
