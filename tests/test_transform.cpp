// glsl/common/transform.glsl: rotate_y over its dense domain (suite/transform.cpp), and what
// a rotation promises: it keeps lengths, and rotating by -theta undoes theta.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "reference/common/transform.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

using L3 = glm::vec<3, long double, glm::defaultp>;
class TransformProperty : public GpuTest {};

// gamma_3 = 3u / (1 - 3u), u = 2^-23 (precision.md: either neighbour, below 1 ulp <= 2^-23
// relative): each output c*d.x + s*d.z has two products and a sum, and the any-order bound
// of reference/numerics/interval.h puts it within gamma_2 * (|c d.x| + |s d.z|) before its last
// rounding; gamma_3 covers the last rounding too.
constexpr double kGamma3 = 3 * 0x1p-23 / (1 - 3 * 0x1p-23);

double rotation_error_bound(float dx, float dz, float s, float c) {
  const double ex = std::fabs(double(c) * dx) + std::fabs(double(s) * dz);
  const double ez = std::fabs(double(c) * dz) + std::fabs(double(s) * dx);
  return kGamma3 * std::sqrt(ex * ex + ez * ez) + 2 * 0x1p-126;  // + denormal flushes
}

struct Cases {
  std::vector<float> in;  // d.xyz, s, c
  size_t n = 0;
};
Cases random_cases(size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> sym(-1.0f, 1.0f);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  Cases c;
  for (size_t i = 0; i < n; ++i) {
    const double a = angle(rng);
    const float scale = std::ldexp(1.0f, int(rng() % 40) - 20);  // lengths from 2^-20 to 2^20
    c.in.insert(c.in.end(), {sym(rng) * scale, sym(rng) * scale, sym(rng) * scale, float(std::sin(a)), float(std::cos(a))});
  }
  c.n = n;
  return c;
}

// |R(theta) d| = |d| when s^2 + c^2 = 1; the CPU's float sine and cosine make that
// sqrt(s^2 + c^2) on the xz part, and the GPU may add its rounding (the bound above).
TEST_F(TransformProperty, rotate_y_preserves_length) {
  const Cases cs = random_cases(1 << 16);
  const auto out = evaluate(function("rotate_y"), cs.in);
  size_t bad = 0;
  for (size_t i = 0; i < cs.n; ++i) {
    const float* x = &cs.in[5 * i];
    const long double sc2 = (long double)x[3] * x[3] + (long double)x[4] * x[4];
    const long double expected = std::sqrt((long double)x[1] * x[1] + sc2 * ((long double)x[0] * x[0] + (long double)x[2] * x[2]));
    const long double got = std::sqrt((long double)out[3 * i] * out[3 * i] + (long double)out[3 * i + 1] * out[3 * i + 1] +
                                      (long double)out[3 * i + 2] * out[3 * i + 2]);
    const double bound = rotation_error_bound(x[0], x[2], x[3], x[4]);
    if (std::fabs(double(got - expected)) > bound && ++bad <= 5)
      ADD_FAILURE() << "|rotate_y(d, s, c)| = " << double(got) << ", expected " << double(expected) << " +- " << bound
                    << " for d = (" << x[0] << ", " << x[1] << ", " << x[2] << "), s = " << x[3] << ", c = " << x[4];
    // The part that is not rounding: |d| itself, to the float sine's and cosine's own error.
    const long double d = std::sqrt((long double)x[0] * x[0] + (long double)x[1] * x[1] + (long double)x[2] * x[2]);
    EXPECT_NEAR(double(expected / d), 1.0, 2 * 0x1p-24);
  }
  EXPECT_EQ(bad, 0u);
}

// rotate_y(rotate_y(d, s, c), -s, c) = (s^2 + c^2) d on x and z, d.y unchanged. Each rotation
// adds at most its rounding bound, and the second rotation (norm sqrt(s^2 + c^2) ~ 1)
// carries the first one's error along unchanged in size.
TEST_F(TransformProperty, rotating_by_minus_theta_undoes_theta) {
  FunctionUnderTest twice = function("rotate_y");
  twice.generated()->call = "rotate_y(rotate_y(d, s, c), -s, c)";
  twice.id = "rotate_y_twice";
  const Cases cs = random_cases(1 << 16);
  const auto out = evaluate(twice, cs.in);
  size_t bad = 0;
  for (size_t i = 0; i < cs.n; ++i) {
    const float* x = &cs.in[5 * i];
    const double s = x[3], c = x[4], sc2 = s * s + c * c;
    const glm::dvec3 once{c * x[0] + s * x[2], x[1], c * x[2] - s * x[0]};
    const double bound = 1.0000002 * rotation_error_bound(x[0], x[2], x[3], x[4]) +
                         rotation_error_bound(float(once.x), float(once.z), -x[3], x[4]) * 1.0000002;
    const double expected[3] = {sc2 * x[0], x[1], sc2 * x[2]};
    for (int k = 0; k < 3; ++k)
      if (std::fabs(out[3 * i + size_t(k)] - expected[k]) > bound && ++bad <= 5)
        ADD_FAILURE() << "rotate_y(rotate_y(d, s, c), -s, c)[" << k << "] = " << out[3 * i + size_t(k)]
                      << ", expected " << expected[k] << " +- " << bound;
    EXPECT_EQ(out[3 * i + 1], x[1]) << "d.y passes through both rotations untouched";
  }
  EXPECT_EQ(bad, 0u);
}

// The direction of the rotation: a positive yaw turns +Z towards +X (transform.glsl's
// matrix), and a quarter turn with exact (s, c) = (1, 0) is exact.
TEST_F(TransformProperty, quarter_turn_maps_z_to_x) {
  const auto out = evaluate(function("rotate_y"), {0, 0, 1, 1, 0, 1, 0, 0, 1, 0});
  EXPECT_EQ(out[0], 1.0f);
  EXPECT_EQ(out[1], 0.0f);
  EXPECT_EQ(out[2], 0.0f);
  EXPECT_EQ(out[3], 0.0f);
  EXPECT_EQ(out[5], -1.0f);  // +X turns to -Z
}

}  // namespace
}  // namespace sc::testing
