// glsl/common/brdf.glsl: every function over its dense domain (registered in suite/brdf.cpp),
// what the library promises in its undefined corners, and the properties the formulas have.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness/judge/domain.h"
#include "reference/common/brdf.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

using ref::vec3;

class BrdfProperty : public GpuTest {};

AllowedFloats allowed_D_GGX(float NdotH, float r) {
  return allowed_floats(ref::D_GGX(Interval(NdotH), Interval(r)));
}

// At roughness 0 the GGX lobe is a Dirac delta. brdf.glsl promises exactly 0 away from the
// peak: a2 = 0 * 0 = 0 exactly, and d = 1 - NdotH^2 is a nonzero float for every NdotH < 1
// (NdotH^2 <= (1 - 2^-24)^2 rounds to at most 1 - 2^-24 on every conformant driver), so the
// quotient 0 / (pi d^2) is exactly 0 within any division error bound.
TEST_F(BrdfProperty, D_GGX_at_roughness_0_is_exactly_0_below_the_peak) {
  std::vector<float> in;
  for (float NdotH : unit_axis(4096))
    if (NdotH < 1.0f) in.insert(in.end(), {NdotH, 0.0f});
  const auto out = evaluate(function("D_GGX"), in);
  size_t bad = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(ref::D_GGX<long double>(in[2 * i], 0.0L), 0.0L);
    if (std::bit_cast<uint32_t>(out[i]) != 0 && ++bad <= 5)
      ADD_FAILURE() << "D_GGX(NdotH=" << hex(in[2 * i]) << ", roughness=0) = " << hex(out[i])
                    << " (" << out[i] << "), expected +0";
  }
  EXPECT_EQ(bad, 0u) << bad << " of " << out.size() << " inputs were not 0";
}

// At the peak itself (NdotH = 1, roughness = 0) the formula is 0 / 0: the library promises
// nothing, and the judge must say so rather than demand a value.
TEST_F(BrdfProperty, D_GGX_at_the_peak_of_roughness_0_is_unconstrained) {
  EXPECT_TRUE(allowed_D_GGX(1.0f, 0.0f).any);
  // ... while a small but usable roughness is constrained at the peak.
  EXPECT_FALSE(allowed_D_GGX(1.0f, 0.25f).any);
}

// Normalisation of a microfacet distribution: the projected microfacet area over the
// hemisphere is one, 2 pi \int_0^1 D(mu) mu dmu = 1 (Walter et al. 2007, eq. 4).
//
// Quadrature: trapezoid in mu on float grid points 1 - s with s geometric from 2^-24 to 1 (the
// lobe has width ~a2 next to mu = 1), plus mu = 1 itself. The reference integral is checked
// against 1 within the quadrature's own error, estimated by Richardson (the difference from
// the same rule on every other point bounds the finer rule's error in the asymptotic regime,
// where it is about a third of that difference). The GPU integral is checked against the
// reference integral within the quadrature of each point's allowed deviation: the GPU can
// move each sample at most to the edge of its allowed set.
TEST_F(BrdfProperty, D_GGX_integrates_to_one_over_the_hemisphere) {
  std::vector<float> mu;
  const int n = 1 << 13;
  for (int i = 0; i < n; ++i) mu.push_back(float(1.0 - std::exp2(-24.0 * double(i) / (n - 1))));
  mu.push_back(0.0f);
  mu.push_back(1.0f);
  std::sort(mu.begin(), mu.end());
  mu.erase(std::unique(mu.begin(), mu.end()), mu.end());

  auto trapezoid = [&](const std::vector<double>& g, size_t step) {
    long double sum = 0;
    for (size_t i = 0; i + 1 < mu.size(); i += step) {
      const size_t j = std::min(i + step, mu.size() - 1);
      sum += 0.5L * (g[i] + g[j]) * ((long double)mu[j] - mu[i]);
    }
    return double(sum);
  };
  for (float r : {0.1f, 0.3f, 0.5f, 0.8f, 1.0f}) {
    std::vector<float> in;
    for (float m : mu) in.insert(in.end(), {m, r});
    const auto gpu = evaluate(function("D_GGX"), in);
    std::vector<double> g_ref(mu.size()), g_gpu(mu.size()), g_dev(mu.size());
    for (size_t i = 0; i < mu.size(); ++i) {
      const double w = 2 * std::numbers::pi * mu[i];
      const double v = double(ref::D_GGX<long double>(mu[i], r));
      const AllowedFloats a = allowed_D_GGX(mu[i], r);
      ASSERT_FALSE(a.any) << "mu=" << mu[i] << " r=" << r;
      g_ref[i] = w * v;
      g_gpu[i] = w * gpu[i];
      g_dev[i] = w * std::max(std::fabs(a.first - v), std::fabs(a.last - v));
    }
    const double I = trapezoid(g_ref, 1), I_half = trapezoid(g_ref, 2);
    const double quadrature_error = std::fabs(I - I_half);
    ASSERT_LT(quadrature_error, 1e-4) << "quadrature too coarse at roughness " << r;
    // The library's D is normalised by float(pi), 8.7e-8 above pi: its integral is
    // pi / float(pi) = 1 - 2.8e-8, not 1. The 1e-12 covers the long double sums.
    const double expected = std::numbers::pi / double(ref::PI);
    EXPECT_NEAR(I, expected, quadrature_error + 1e-12) << "reference integral at roughness " << r;
    EXPECT_NEAR(trapezoid(g_gpu, 1), I, trapezoid(g_dev, 1)) << "GPU integral at roughness " << r;
  }
}

// F_Schlick(1, F0) = F0 + (1 - F0) * pow(0, 5) = F0 exactly, given pow(0, 5) = 0 (GLSL defines
// pow(0, y > 0) as 0; exp2(5 * log2(0)) = exp2(-inf) = 0). F_Schlick(0, F0) = F0 + (1 - F0) is 1
// in exact arithmetic; in float it is within the allowed set, which must contain 1.
TEST_F(BrdfProperty, F_Schlick_at_normal_and_grazing_incidence) {
  const Factor F0 = unit_rows(3, 4096, 3);
  for (float VdotH : {1.0f, 0.0f}) {
    std::vector<float> in;
    for (size_t i = 0; i < F0.rows(); ++i)
      in.insert(in.end(), {VdotH, F0.values[3 * i], F0.values[3 * i + 1], F0.values[3 * i + 2]});
    const auto out = evaluate(function("F_Schlick"), in);
    size_t bad = 0;
    for (size_t i = 0; i < F0.rows(); ++i)
      for (int c = 0; c < 3; ++c) {
        const float f0 = F0.values[3 * i + size_t(c)], gpu = out[3 * i + size_t(c)];
        const vec3<Interval> iv = ref::F_Schlick(Interval(VdotH), vec3<Interval>(Interval(F0.values[3 * i]),
                                                  Interval(F0.values[3 * i + 1]), Interval(F0.values[3 * i + 2])));
        const AllowedFloats a = allowed_floats(iv[c]);
        const long double r = ref::F_Schlick<long double>(VdotH, vec3<long double>(f0))[0];
        if (VdotH == 1.0f) {
          EXPECT_EQ(r, (long double)f0);
          // A denormal F0 may be read as 0 ("Denormals may be flushed to zero on input",
          // precision.md; NVIDIA does), and F_Schlick(1, 0) is 0.
          const bool flushed = gpu == 0.0f && std::fabs(f0) < 0x1p-126f;
          if (gpu != f0 && !flushed && ++bad <= 5)
            ADD_FAILURE() << "F_Schlick(1, F0." << "xyz"[c] << "=" << hex(f0) << ") = " << hex(gpu);
        } else {
          EXPECT_NEAR(double(r), 1.0, 1e-15);
          EXPECT_TRUE(!a.any && a.first <= 1.0f && a.last >= 1.0f);
          if (!(gpu >= a.first && gpu <= a.last) && ++bad <= 5)
            ADD_FAILURE() << "F_Schlick(0, F0=" << hex(f0) << ") = " << hex(gpu) << ", allowed ["
                          << hex(a.first) << ", " << hex(a.last) << "]";
        }
      }
    EXPECT_EQ(bad, 0u) << "VdotH = " << VdotH;
  }
}

// Height-correlated Smith is symmetric in view and light. The reference is symmetric bit for
// bit (the sum of the two terms commutes). On the GPU each value must lie in its allowed set;
// on lavapipe, which never fuses a*b + c, the swapped call computes the same two products and
// adds them in the other order, so the results must be bit-identical too. A driver that fuses
// one product into the sum may round the two orders differently and stay conformant.
TEST_F(BrdfProperty, V_SmithGGX_is_symmetric_in_NdotV_and_NdotL) {
  const auto axis = unit_axis(64);
  std::vector<float> in, swapped;
  for (float v : axis)
    for (float l : axis)
      for (float r : {0.0f, 0.05f, 0.5f, 1.0f}) {
        in.insert(in.end(), {v, l, r});
        swapped.insert(swapped.end(), {l, v, r});
      }
  const auto a = evaluate(function("V_SmithGGX"), in);
  const auto b = evaluate(function("V_SmithGGX"), swapped);
  size_t asym = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const float v = in[3 * i], l = in[3 * i + 1], r = in[3 * i + 2];
    ASSERT_EQ(ref::V_SmithGGX<long double>(v, l, r), ref::V_SmithGGX<long double>(l, v, r));
    const AllowedFloats al = allowed_floats(ref::V_SmithGGX(Interval(v), Interval(l), Interval(r)));
    if (!al.any) {
      EXPECT_TRUE(b[i] >= al.first && b[i] <= al.last)
          << "V_SmithGGX(" << hex(l) << ", " << hex(v) << ", " << hex(r) << ") = " << hex(b[i]);
    }
    if (std::bit_cast<uint32_t>(a[i]) != std::bit_cast<uint32_t>(b[i]) && ++asym <= 5 &&
        gpu().info().is_lavapipe())
      ADD_FAILURE() << "V_SmithGGX(" << hex(v) << ", " << hex(l) << ", " << hex(r) << ") = "
                    << hex(a[i]) << " but swapped " << hex(b[i]);
  }
  if (gpu().info().is_lavapipe()) {
    EXPECT_EQ(asym, 0u);
  }
}

// Done-means of the foundation: the classic slip of using linear roughness as alpha in D_GGX
// must fail its test, with a message that names the function, the worst input in hex, the GPU
// value, the reference value and the ULP distance, and how many other inputs failed.
TEST_F(BrdfProperty, D_GGX_with_alpha_equal_to_roughness_fails_with_a_full_message) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "float a  = roughness * roughness;", "float a  = roughness;");
  Compiler mutated(lib.root());
  const FunctionUnderTest& f = function("D_GGX");
  const FunctionResult r = run_function(f, mutated);
  ASSERT_EQ(r.verdict, Verdict::fail);
  const std::string msg = r.report(f);
  for (const char* part : {"D_GGX (common/brdf.glsl)", "values outside the allowed set",
                           "NdotH=0x", "roughness=0x", "GPU 0x", "reference ", "allowed [",
                           "ULP from the reference", "ULP outside the allowed set",
                           "other values failed"})
    EXPECT_NE(msg.find(part), std::string::npos) << "missing '" << part << "' in:\n" << msg;
  EXPECT_GT(r.judgement.failed, r.judgement.values / 4) << msg;
}

}  // namespace
}  // namespace sc::testing
