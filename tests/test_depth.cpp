// glsl/common/depth.glsl: linearize_depth over 2^20 Reverse-Z depths for every camera
// registered in suite/depth.cpp (finite near/far pairs and infinite far planes), plus the
// properties the formula has: it is decreasing in d, and maps the near and far planes to
// their distances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "harness/judge/domain.h"
#include "reference/common/depth.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class DepthProperty : public GpuTest {};

// The registered cameras, with the projection each one uploads (read back from its bound
// GlobalUBO, so the test cannot drift from the suite).
struct Registered {
  const FunctionUnderTest* f;
  glm::mat4 P;
  bool infinite() const { return P[2][2] == 0.0f; }
};
std::vector<Registered> cameras() {
  std::vector<Registered> out;
  for (const auto& f : Registry::global().functions()) {
    if (placed_file(f, compiler()) != "common/depth.glsl" || f.function != "linearize_depth") continue;
    const auto bound = f.kernel().bound();
    GlobalUniformData g;
    std::memcpy(static_cast<void*>(&g), bound.at(0).bytes.data(), sizeof g);
    out.push_back({&f, g.projection});
  }
  return out;
}

TEST_F(DepthProperty, every_camera_is_registered) {
  size_t finite = 0, infinite = 0;
  for (const auto& c : cameras()) (c.infinite() ? infinite : finite)++;
  EXPECT_GE(finite, 3u);
  EXPECT_GE(infinite, 1u);
}

// Reverse-Z: a larger depth is nearer, so the distance decreases with d. The long double
// reference does not increase (in exact arithmetic it strictly decreases). The rules allow a
// driver to round two neighbouring sums in opposite directions ("either neighbour"), so
// monotonicity of the GPU values is no conformance requirement; lavapipe rounds + and / to
// nearest (../shared/docs/lavapipe.md), and round-to-nearest of monotone operations is
// monotone, so there the GPU values must not increase. Sweep: the registered axis plus runs
// of consecutive floats at both ends and in the middle, where adjacent inputs differ least.
// The domain every camera shares (suite/depth.cpp: reverse_z_depths, built by merging parts
// generated in order): 2^20 distinct depths of (0, 1], ascending, with the special values and,
// at the top, consecutive floats up to 1 (the near plane's neighbourhood).
TEST(DepthDomain, TwoToTheTwentyDistinctAscendingDepthsWithTheSpecialValues) {
  const auto all = cameras();
  ASSERT_FALSE(all.empty());
  const Domain d = all.front().f->kernel().domain();
  ASSERT_EQ(d.size(), size_t(1) << 20);
  std::vector<float> v(d.size());
  d.fill(0, d.size(), v);
  EXPECT_GT(v.front(), 0.0f);
  EXPECT_EQ(v.back(), 1.0f);
  for (size_t i = 1; i < v.size(); ++i) ASSERT_LT(v[i - 1], v[i]) << "at " << i;
  for (const float special : {0x1p-149f, 0x1p-126f, 0x1p-24f, 0.5f, 0x1.fffffep-1f, 1.0f})
    EXPECT_TRUE(std::binary_search(v.begin(), v.end(), special)) << special;
  // The top-up: the 64 largest depths are the 64 floats just below and at 1.
  for (size_t k = 1; k < 64; ++k) EXPECT_EQ(v[v.size() - 1 - k], std::nextafter(v[v.size() - k], 0.0f)) << k;
  // Every camera reads the same depths.
  for (const auto& c : all) EXPECT_EQ(c.f->kernel().domain().size(), d.size());
}

TEST_F(DepthProperty, linearize_depth_decreases_with_depth) {
  std::vector<float> d = unit_axis(size_t(1) << 16);
  d.erase(d.begin());  // 0
  for (float start : {0x1p-20f, 0.5f, 0x1.fffp-1f})
    for (float x = start, i = 0; i < 4096; ++i, x = std::nextafter(x, 2.0f)) d.push_back(x);
  std::sort(d.begin(), d.end());
  d.erase(std::unique(d.begin(), d.end()), d.end());
  for (const auto& c : cameras()) {
    const auto out = evaluate(*c.f, d);
    size_t increases = 0;
    for (size_t i = 1; i < d.size(); ++i) {
      const long double a = ref::linearize_depth<long double>(d[i - 1], c.P[3][2], c.P[2][2]);
      const long double b = ref::linearize_depth<long double>(d[i], c.P[3][2], c.P[2][2]);
      // Non-increasing: the exact function is strictly decreasing, but d + P22 in long double
      // no longer resolves a denormal d next to P22.
      ASSERT_LE(b, a) << c.f->name() << " reference at d = " << hex(d[i]);
      if (out[i] > out[i - 1] && ++increases <= 5 && gpu().info().is_lavapipe())
        ADD_FAILURE() << c.f->name() << ": linearize_depth(" << hex(d[i - 1]) << ") = " << hex(out[i - 1])
                      << " < linearize_depth(" << hex(d[i]) << ") = " << hex(out[i]);
    }
    if (gpu().info().is_lavapipe()) {
      EXPECT_EQ(increases, 0u) << c.f->name() << " over " << d.size() << " depths";
    }
  }
}

// d = 1 is the near plane and (finite frusta) d = 0 the far plane. The projection's floats
// carry the renderer's own rounding: P[2][2] = fl(n / fl(f - n)) and P[3][2] = fl(fl(n f) /
// fl(f - n)), each within 2 or 3 correctly rounded operations (relative error (1 + u)^3 - 1,
// u = 2^-24, round to nearest on the CPU). Near: P32 / (1 + P22) = n f / (f - n + n) = n, with
// P22 entering through 1 + P22 whose relative sensitivity is P22 / (1 + P22) < 1, so the
// reference is within ~6u of n. Far: P32 / P22 = f, exactly 3u + 2u = 5u from the roundings.
// 8u covers both with margin for the long double evaluation; the GPU value must then lie in
// its allowed set, and that set within 8u + 4.5 ulp of the plane distance (one rounded sum,
// 2.5-ulp division, and the float grid of the result).
TEST_F(DepthProperty, near_and_far_planes_map_to_their_distances) {
  constexpr double u = 0x1p-24;
  for (const auto& c : cameras()) {
    const double P32 = c.P[3][2], P22 = c.P[2][2];
    // n and f from the matrix in double: the planes the frustum was built with.
    const double n = c.infinite() ? P32 : P32 / (1.0 + P22);
    std::vector<float> in{1.0f};
    if (!c.infinite()) in.push_back(0.0f);
    const auto out = evaluate(*c.f, in);
    for (size_t i = 0; i < in.size(); ++i) {
      const double plane = in[i] == 1.0f ? n : P32 / P22;
      const long double r = ref::linearize_depth<long double>(in[i], P32, P22);
      EXPECT_NEAR(double(r), plane, 8 * u * plane) << c.f->name() << " d = " << in[i];
      const AllowedFloats a = allowed_floats(ref::linearize_depth(Interval(in[i]), Interval(P32), Interval(P22)));
      ASSERT_FALSE(a.any);
      EXPECT_TRUE(out[i] >= a.first && out[i] <= a.last)
          << c.f->name() << "(" << in[i] << ") = " << hex(out[i]) << ", allowed [" << hex(a.first) << ", "
          << hex(a.last) << "]";
      EXPECT_NEAR(out[i], plane, 8 * u * plane + 4.5 * ulp_of(plane)) << c.f->name() << " d = " << in[i];
    }
  }
}

// An infinite far plane: distance n / d, so halving d doubles the distance. For d = 2^-k
// the sum d + 0 is exact and n / 2^-k = n 2^k is a float: the 2.5-ulp division rule still
// admits its neighbours, so every driver is checked against the allowed set; lavapipe, whose
// division is correctly rounded, must return n 2^k exactly.
TEST_F(DepthProperty, infinite_far_plane_is_n_over_d) {
  for (const auto& c : cameras()) {
    if (!c.infinite()) continue;
    std::vector<float> in;
    for (int k = 0; k <= 100; ++k) in.push_back(std::ldexp(1.0f, -k));
    const auto out = evaluate(*c.f, in);
    for (size_t i = 0; i < in.size(); ++i) {
      const float exact = std::ldexp(c.P[3][2], int(i));
      const AllowedFloats a = allowed_floats(ref::linearize_depth(Interval(in[i]), Interval(c.P[3][2]), Interval(0.0)));
      EXPECT_TRUE(out[i] >= a.first && out[i] <= a.last) << c.f->name() << "(2^-" << i << ") = " << hex(out[i]);
      if (gpu().info().is_lavapipe()) {
        EXPECT_EQ(out[i], exact) << c.f->name() << "(2^-" << i << ")";
      }
    }
  }
}

// The classic slip of a transposed element (P[2][3], the -1 that makes clip w = -vz, instead
// of P[3][2]) must fail the dense test of every camera.
TEST_F(DepthProperty, a_transposed_projection_element_fails) {
  ScratchLibrary lib;
  lib.replace("common/depth.glsl", "global.projection[3][2] / (d", "global.projection[2][3] / (d");
  Compiler mutated(lib.root());
  for (const auto& c : cameras()) {
    const FunctionResult r = run_function(*c.f, mutated);
    EXPECT_EQ(r.verdict, Verdict::fail) << r.report(*c.f);
    EXPECT_EQ(r.judgement.failed, r.judgement.values - r.judgement.unconstrained) << c.f->name();
  }
}

}  // namespace
}  // namespace sc::testing
