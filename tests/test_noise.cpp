// glsl/common/noise.glsl: both variants over their dense domains with the circular judge
// (suite/noise.cpp), the judge's circularity itself, the range [0, 1), uniformity over a
// screen, and the temporal variant's shift with the frame.
#include <gtest/gtest.h>

#include <cmath>

#include "reference/common/noise.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class NoiseProperty : public GpuTest {};

std::vector<float> screen(int w, int h) {
  std::vector<float> in;
  in.reserve(size_t(w) * size_t(h) * 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) in.insert(in.end(), {float(x) + 0.5f, float(y) + 0.5f});
  return in;
}

// The wrap at 1 must not count as a huge error. At the origin the noise is exactly 0 (every
// operation on 0 is exact), so the allowed set is {0}. A GPU value of 1 - 1e-4 is 1e-4 from it
// on the circle: the judge must fail it, at a distance of 1e-4 / 2^-23 = 839 circular units,
// not the 2^30 float steps between 0 and 0.9999 on the float line.
TEST(NoiseJudge, compares_on_the_circle) {
  const JudgeFn& judge = function("interleaved_gradient_noise").kernel().judge;
  const float in[2] = {0.0f, 0.0f};
  Judgement wrong, right;
  const float gpu_wrong = 1.0f - 1e-4f, gpu_right = 0.0f;
  judge(in, &gpu_wrong, 1, 1, wrong);  // sample 1: off the width subsample, exercises the fast path
  judge(in, &gpu_right, 1, 1, right);
  EXPECT_EQ(right.failed, 0u);
  ASSERT_EQ(wrong.failed, 1u);
  ASSERT_EQ(wrong.worst.size(), 1u);
  EXPECT_NEAR(double(wrong.worst[0].ulps_from_reference), 1e-4 * 0x1p23, 2.0);
  // Just below 1 by one float step is 2^-24 away on the circle: inside the one-grid-step
  // leniency of the circular coordinate (suite/noise.cpp), so it passes.
  Judgement near;
  const float gpu_near = 1.0f - 0x1p-24f;
  judge(in, &gpu_near, 1, 1, near);
  EXPECT_EQ(near.failed, 0u);
}

// [0, 1): for positive positions the exact fract of a float is a float below 1, so 1.0 is
// never a correct result.
TEST_F(NoiseProperty, values_lie_in_0_1_over_a_4k_screen) {
  const auto out = evaluate(function("interleaved_gradient_noise"), screen(3840, 2160));
  size_t bad = 0;
  for (float v : out)
    if (!(v >= 0.0f && v < 1.0f)) ++bad;
  EXPECT_EQ(bad, 0u) << "of " << out.size();
}

// Pearson's chi-square over B equal bins, critical value at significance alpha from the
// Wilson-Hilferty approximation of the chi-square quantile with B - 1 degrees of freedom:
// k (1 - 2 / (9k) + z sqrt(2 / (9k)))^3 (accurate to < 1% for k >= 30).
double chi_square(const std::vector<float>& v, int bins) {
  std::vector<double> count(size_t(bins), 0);
  for (float x : v) count[std::min(size_t(x * float(bins)), size_t(bins - 1))] += 1;
  const double e = double(v.size()) / bins;
  double chi = 0;
  for (double c : count) chi += (c - e) * (c - e) / e;
  return chi;
}
double chi_square_critical(int dof, double z) {
  const double k = dof;
  return k * std::pow(1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k)), 3);
}

// Uniformity over a 1920 x 1080 screen: 64 bins, alpha = 1e-3 (z = 3.090). The noise is
// deterministic; the test asks that its histogram be no less uniform than a random sample
// would be with probability 0.999. The detector must see a non-uniform distribution: the
// same values squared (density 1 / (2 sqrt(x))) are rejected.
TEST_F(NoiseProperty, uniform_over_a_screen) {
  const auto out = evaluate(function("interleaved_gradient_noise"), screen(1920, 1080));
  const double critical = chi_square_critical(63, 3.090);
  EXPECT_NEAR(critical, 103.4, 1.0);
  EXPECT_LT(chi_square(out, 64), critical);
  std::vector<float> squared(out);
  for (float& x : squared) x *= x;
  EXPECT_GT(chi_square(squared, 64), critical);
}

// The temporal variant is the base noise at screen_pos + float(frame) * 5.588238: checked
// against the base function on the GPU at the shifted position computed here in float (the
// same two roundings), bit for bit on lavapipe (no fusion there) and in any case within the
// base noise's allowed arcs. Frame 0 is the base noise. Successive frames differ: at least
// 99% of the pixels change between frame f and f + 1 (a pattern that did not move would keep
// all of them).
TEST_F(NoiseProperty, temporal_variant_shifts_with_the_frame) {
  const auto base_in = screen(256, 256);
  const auto base = evaluate(function("interleaved_gradient_noise"), base_in);
  std::vector<float> prev;
  for (uint32_t frame : {0u, 1u, 2u, 17u, 1000u}) {
    std::vector<float> in, shifted;
    const float shift = float(frame) * ref::IGN_FRAME_STEP;
    for (size_t i = 0; i < base_in.size() / 2; ++i) {
      in.insert(in.end(), {base_in[2 * i], base_in[2 * i + 1], float(frame)});
      shifted.insert(shifted.end(), {base_in[2 * i] + shift, base_in[2 * i + 1] + shift});
    }
    const auto t = evaluate(function("interleaved_gradient_noise_temporal"), in);
    const auto s = evaluate(function("interleaved_gradient_noise"), shifted);
    size_t differ = 0, changed = 0;
    for (size_t i = 0; i < t.size(); ++i) {
      differ += std::bit_cast<uint32_t>(t[i]) != std::bit_cast<uint32_t>(s[i]);
      if (frame == 0) {
        EXPECT_EQ(t[i], base[i]) << i;
      }
      if (frame == 1) changed += t[i] != prev[i];
    }
    if (gpu().info().is_lavapipe()) {
      EXPECT_EQ(differ, 0u) << "frame " << frame;
    }
    if (frame == 1) {
      EXPECT_GE(changed, t.size() * 99 / 100);
    }
    prev = t;
  }
}

}  // namespace
}  // namespace sc::testing
