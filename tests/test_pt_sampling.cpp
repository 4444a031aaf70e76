// glsl/rt/pt_sampling.glsl (the sampling maths of rt/pt_common.glsl): every function over its
// dense domain (suite/pt_sampling.cpp); the Sobol table against Boost's own generator; the
// generated blue-noise texture; rand_pt through a real texture; the sampling distributions
// against their densities; the densities' normalisation; a white-furnace test of the VNDF
// estimator. rt/pt_common.glsl's own tests are in tests/test_pt_common.cpp.
#include <gtest/gtest.h>

#include <boost/random/sobol.hpp>

#include <cmath>
#include <complex>
#include <numbers>

#include "generated/blue_noise.h"
#include "generated/sobol_directions.h"
#include "harness/core/error.h"
#include "harness/vulkan/host_image.h"
#include "harness/vulkan/compute.h"
#include "reference/rt/pt_sampling.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class PtSamplingProperty : public GpuTest {};
using D3 = glm::dvec3;
using L3 = glm::vec<3, long double, glm::defaultp>;
constexpr double kPi = std::numbers::pi;

std::vector<uint32_t> compile_kernel(const std::string& body,
                                     std::vector<std::pair<std::string, std::string>> defines = {},
                                     const std::string& includes = "#include \"rt/pt_sampling.glsl\"\n") {
  return compiler().compile({"pt_sampling test kernel",
                             "#version 460\n" + includes + "layout(local_size_x = 256) in;\n" + body,
                             Stage::compute, std::move(defines)});
}

Buffer sobol_table_buffer() {
  Buffer b = storage_buffer<uint32_t>(gpu(), 128 * 32);
  std::copy(std::begin(generated::kSobolDirections), std::end(generated::kSobolDirections), b.as<uint32_t>().begin());
  return b;
}

// sobol_bits(dim_base + i % dims, gray(i / dims + 1)) for every invocation i: Boost's
// generator enumerates the points in Gray-code order and skips the point 0, so its n-th point
// is the natural-order point of index gray(n + 1) = (n + 1) ^ ((n + 1) >> 1).
std::vector<uint32_t> gpu_sobol(uint32_t dim_base, uint32_t dims, uint32_t points) {
  static const auto spirv = compile_kernel(R"(
    layout(std430, set = 3, binding = 1) writeonly buffer Out { uint r[]; };
    layout(push_constant) uniform P { uint dim_base; uint dims; uint count; } p;
    void main() {
      uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;
      if (i >= p.count) return;
      uint n = i / p.dims + 1u;
      r[i] = sobol_bits(p.dim_base + i % p.dims, n ^ (n >> 1u));
    })");
  Buffer table = sobol_table_buffer();
  Buffer out = storage_buffer<uint32_t>(gpu(), size_t(dims) * points);
  ComputeKernel k(gpu(), "sobol_bits", spirv, {{3, &table, false, 3}, {1, &out, false, 3}}, 12);
  const uint32_t push[3] = {dim_base, dims, dims * points};
  k.run(uint64_t(dims) * points, push_bytes(push));
  return {out.as<uint32_t>().begin(), out.as<uint32_t>().end()};
}

// Every one of the 128 dimensions, the first 2^16 points of Boost's sequence (the natural
// indices 1 .. 2^16 - 1 and 2^16 + 2^15), bit for bit: Boost's 64-bit direction numbers for
// bits below 32 are the 32-bit ones shifted up by 32, so its top 32 bits must equal ours.
TEST_F(PtSamplingProperty, sobol_equals_boost_bit_for_bit_in_every_dimension) {
  constexpr uint32_t dims = 128, points = 1u << 16;
  const auto got = gpu_sobol(0, dims, points);
  boost::random::sobol engine(dims);
  size_t bad = 0;
  for (uint32_t n = 0; n < points; ++n)
    for (uint32_t d = 0; d < dims; ++d) {
      const uint32_t expected = uint32_t(engine() >> 32);
      if (got[size_t(n) * dims + d] != expected && ++bad <= 5)
        ADD_FAILURE() << "dimension " << d << ", Boost point " << n << ": GPU 0x" << std::hex
                      << got[size_t(n) * dims + d] << ", Boost 0x" << expected;
    }
  EXPECT_EQ(bad, 0u);
}

// Dimensions from SOBOL_DIMS on take the PCG fallback, pcg_hash(index ^ pcg_hash(dim)).
TEST_F(PtSamplingProperty, dimensions_past_the_table_take_the_pcg_fallback) {
  constexpr uint32_t dims = 8, points = 4096;
  const auto got = gpu_sobol(128, dims, points);
  for (uint32_t n = 0; n < points; ++n)
    for (uint32_t d = 0; d < dims; ++d) {
      const uint32_t index = (n + 1) ^ ((n + 1) >> 1);
      ASSERT_EQ(got[size_t(n) * dims + d], ref::pcg_hash(index ^ ref::pcg_hash(128 + d))) << d << " " << n;
    }
}

// ---- Blue noise ----------------------------------------------------------------------------

TEST(BlueNoise, values_are_a_permutation_of_the_levels) {
  std::vector<int> seen(16384, 0);
  for (uint16_t r : generated::kBlueNoiseRank) {
    ASSERT_LT(r, 16384);
    ++seen[r];
  }
  for (int c : seen) ASSERT_EQ(c, 1);
}

// Mean periodogram |X(k)|^2 / N over the low frequencies 0 < |k| <= 8 (cycles per 128
// texels), relative to the variance sigma^2 of the values. For white noise each periodogram
// value is sigma^2 times an Exp(1) variable, about 100 of them independent (conjugate
// symmetry halves the ~200 frequencies): P(mean < 0.25 sigma^2) = P(Gamma(100, 1) < 25)
// < 1e-20. Blue noise has almost no energy there, so a mean below 0.25 sigma^2 separates the
// two beyond doubt; the same statistic of a white-noise permutation must stay above it.
double low_frequency_power(const std::vector<double>& v) {
  const int n = 128;
  double mean = 0, var = 0;
  for (double x : v) mean += x;
  mean /= double(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  var /= double(v.size());
  std::vector<std::complex<double>> rows(size_t(n * n));
  const auto w = [n](int k) { return std::polar(1.0, -2 * kPi * k / n); };
  for (int y = 0; y < n; ++y)
    for (int k = 0; k < n; ++k) {
      std::complex<double> s = 0;
      for (int x = 0; x < n; ++x) s += (v[size_t(y * n + x)] - mean) * w((k * x) % n);
      rows[size_t(y * n + k)] = s;
    }
  double sum = 0;
  int count = 0;
  for (int ky = -8; ky <= 8; ++ky)
    for (int kx = -8; kx <= 8; ++kx) {
      if ((kx == 0 && ky == 0) || kx * kx + ky * ky > 64) continue;
      std::complex<double> s = 0;
      const int cx = (kx + n) % n, cy = (ky + n) % n;
      for (int y = 0; y < n; ++y) s += rows[size_t(y * n + cx)] * w((cy * y) % n);
      sum += std::norm(s) / (n * n);
      ++count;
    }
  return sum / count / var;
}

TEST(BlueNoise, power_spectrum_is_low_at_low_frequencies) {
  std::vector<double> v, white(16384);
  for (uint16_t r : generated::kBlueNoiseRank) v.push_back((r + 0.5) / 16384);
  EXPECT_LT(low_frequency_power(v), 0.25);
  // The detector itself: the same values in a hashed (white) order are far above.
  for (int i = 0; i < 16384; ++i) white[size_t(i)] = (i + 0.5) / 16384;
  for (int i = 16383; i > 0; --i) std::swap(white[size_t(i)], white[ref::pcg_hash(uint32_t(i)) % uint32_t(i + 1)]);
  EXPECT_GT(low_frequency_power(white), 0.25);
}

// rand_pt through a real blue-noise image: the registered scene function (suite/pt_sampling.cpp),
// run by this binary as PtSampling.rand_pt.

// ---- Distributions -------------------------------------------------------------------------

double chi_square_critical(int dof, double z) {  // Wilson-Hilferty, < 1% error for dof >= 30
  const double k = dof;
  return k * std::pow(1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k)), 3);
}

// Pearson's chi-square of counts against expected probabilities; bins expected below 20
// are pooled into one (the statistic's chi-square approximation needs ~5 per bin; 20 keeps
// it comfortable). Critical value at alpha = 1e-4 per configuration (z = 3.719), so the
// dozen configurations below fail by chance with probability ~1e-3 together.
void expect_chi_square(const std::vector<double>& counts, const std::vector<double>& p, double n,
                       const std::string& what) {
  double chi = 0, pooled_c = 0, pooled_e = 0;
  int bins = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    const double e = p[i] * n;
    if (e < 20) {
      pooled_c += counts[i];
      pooled_e += e;
      continue;
    }
    chi += (counts[i] - e) * (counts[i] - e) / e;
    ++bins;
  }
  if (pooled_e >= 20) {
    chi += (pooled_c - pooled_e) * (pooled_c - pooled_e) / pooled_e;
    ++bins;
  } else {
    EXPECT_LE(pooled_c, pooled_e + 5 * std::sqrt(pooled_e + 1)) << what << ": samples where the density is ~0";
  }
  EXPECT_LT(chi, chi_square_critical(bins - 1, 3.719)) << what << " (" << bins << " bins)";
}

std::vector<float> random_xi(size_t n, uint32_t seed) {  // 24-bit uniforms from the PCG hash
  std::vector<float> xi(2 * n);
  for (size_t i = 0; i < 2 * n; ++i) xi[i] = float(ref::pcg_hash(uint32_t(i) ^ ref::pcg_hash(seed)) >> 8) * 0x1p-24f;
  return xi;
}

constexpr int kMuBins = 32, kPhiBins = 32;
int bin_of(const D3& L) {
  const int m = std::clamp(int((L.z + 1) / 2 * kMuBins), 0, kMuBins - 1);
  const int f = std::clamp(int((std::atan2(L.y, L.x) + kPi) / (2 * kPi) * kPhiBins), 0, kPhiBins - 1);
  return m * kPhiBins + f;
}

// Cosine-weighted hemisphere: the probability of a bin [mu0, mu1] x [phi0, phi1] is
// (mu1^2 - mu0^2) (phi1 - phi0) / (2 pi), in closed form.
TEST_F(PtSamplingProperty, cosine_hemisphere_samples_follow_their_density) {
  const size_t n = 1 << 18;
  const auto out = evaluate(function("sample_cosine_hemisphere"), random_xi(n, 1));
  std::vector<double> counts(kMuBins * kPhiBins, 0), p(kMuBins * kPhiBins, 0);
  for (size_t i = 0; i < n; ++i) counts[size_t(bin_of({out[3 * i], out[3 * i + 1], out[3 * i + 2]}))] += 1;
  for (int m = 0; m < kMuBins; ++m)
    for (int f = 0; f < kPhiBins; ++f) {
      const double mu0 = std::max(0.0, -1 + 2.0 * m / kMuBins), mu1 = std::max(0.0, -1 + 2.0 * (m + 1) / kMuBins);
      p[size_t(m * kPhiBins + f)] = (mu1 * mu1 - mu0 * mu0) / kPhiBins;
    }
  expect_chi_square(counts, p, double(n), "sample_cosine_hemisphere");
}

// The density of L = reflect(-V, H) for sample_ggx_vndf's H, from the port in long double.
long double vndf_pdf_L(const D3& V, const D3& L, float roughness) {
  const D3 H = glm::normalize(V + L);
  return ref::pdf_ggx_vndf<long double>(H.z, V.z, glm::dot(V, H), roughness);
}

// The histogram is taken over the sampled microfacet normal H itself (the sampler's output),
// in (mu_H, phi_H) over the upper hemisphere: its density D_V(H) = 4 VdotH pdf_L (the
// Jacobian of the reflection, Walter et al. 2007, eq. 14) is continuous there, so a midpoint
// rule converges fast; in L-space the density jumps where H reaches the horizon.
int bin_of_h(const D3& H) {
  const int m = std::clamp(int(H.z * kMuBins), 0, kMuBins - 1);
  const int f = std::clamp(int((std::atan2(H.y, H.x) + kPi) / (2 * kPi) * kPhiBins), 0, kPhiBins - 1);
  return m * kPhiBins + f;
}
long double vndf_pdf_H(const D3& V, const D3& H, float roughness) {
  const double VdotH = glm::dot(V, H);
  return 4 * VdotH * ref::pdf_ggx_vndf<long double>(H.z, V.z, VdotH, roughness);
}

// Bin probabilities of D_V(H) by a midpoint rule with s x s points per bin, in (mu, phi).
std::vector<double> vndf_bins(const D3& V, float r, int s) {
  std::vector<double> p(kMuBins * kPhiBins, 0);
  for (int m = 0; m < kMuBins; ++m)
    for (int f = 0; f < kPhiBins; ++f) {
      long double sum = 0;
      for (int a = 0; a < s; ++a)
        for (int b = 0; b < s; ++b) {
          const double mu = (m + (a + 0.5) / s) / kMuBins;
          const double phi = -kPi + 2 * kPi * (f + (b + 0.5) / s) / kPhiBins;
          const double st = std::sqrt(std::max(0.0, 1 - mu * mu));
          sum += vndf_pdf_H(V, {st * std::cos(phi), st * std::sin(phi), mu}, r);
        }
      p[size_t(m * kPhiBins + f)] = double(sum) * (1.0 / kMuBins) * (2 * kPi / kPhiBins) / (s * s);
    }
  return p;
}

// For several roughness values and view angles: the sampled normals' histogram against the
// density's bin probabilities (chi-square), and the weak white furnace (Heitz 2014,
// "Understanding the Masking-Shadowing Function", sec. 4.2; Heitz 2018, sec. 4): with the
// masking of V alone, integral D(H) G1(V) / (4 NdotV) dL = 1, so the VNDF estimator
// D(H) G1(V) / (4 NdotV pdf(L)) averages to 1 over the samples. Each term is 1 up to the
// GPU pdf's deviation, bounded by its allowed set (interval port at the same inputs); a
// sample the pdf calls impossible (pdf 0: below the surface, back-facing) makes it infinite.
TEST_F(PtSamplingProperty, ggx_vndf_samples_follow_their_density_and_pass_the_white_furnace) {
  const size_t n = 1 << 18;
  for (float r : {0.5f, 0.8f, 1.0f})
    for (double theta : {0.0, 45.0, 80.0}) {
      const double t = theta * kPi / 180;
      const D3 V(std::sin(t), 0, std::cos(t));
      const auto xi = random_xi(n, uint32_t(r * 100 + theta));
      std::vector<float> in;
      for (size_t i = 0; i < n; ++i) in.insert(in.end(), {float(V.x), float(V.y), float(V.z), r, xi[2 * i], xi[2 * i + 1]});
      const auto H = evaluate(function("sample_ggx_vndf"), in);
      std::vector<double> counts(kMuBins * kPhiBins, 0);
      std::vector<float> pdf_in;
      for (size_t i = 0; i < n; ++i) {
        const D3 h(H[3 * i], H[3 * i + 1], H[3 * i + 2]);
        const D3 L = 2 * glm::dot(V, h) * h - V;  // the sampled direction
        counts[size_t(bin_of_h(h))] += 1;
        const D3 hl = glm::normalize(V + L);
        pdf_in.insert(pdf_in.end(), {float(hl.z), float(V.z), float(glm::dot(V, hl)), r});
      }
      const std::string what = "roughness " + std::to_string(r) + ", view " + std::to_string(theta) + " deg";
      // The quadrature must be far more accurate than the counting noise. Its error, estimated
      // by the difference of the midpoint rules on 16 x 16 and 32 x 32 points per bin (an
      // upper bound for the finer rule in the asymptotic regime), would add at most
      // sum (delta N)^2 / (p N) to the statistic: that must stay below 1, against the
      // statistic's own standard deviation sqrt(2 dof) ~ 45.
      const auto p16 = vndf_bins(V, r, 16), p32 = vndf_bins(V, r, 32);
      double quadrature_chi = 0;
      for (size_t b = 0; b < p32.size(); ++b)
        if (p32[b] * n >= 20) quadrature_chi += std::pow((p16[b] - p32[b]) * n, 2) / (p32[b] * n);
      ASSERT_LT(quadrature_chi, 1.0) << what;
      expect_chi_square(counts, p32, double(n), "sample_ggx_vndf, " + what);

      const auto pdf = evaluate(function("pdf_ggx_vndf"), pdf_in);
      long double sum = 0, bound = 0;
      for (size_t i = 0; i < n; ++i) {
        const float* x = &pdf_in[4 * i];
        const long double a = (long double)r * r, a2 = a * a, nv = x[1];
        const long double G1 = 2 * nv / (nv + std::sqrt(a2 + (1 - a2) * nv * nv));
        const long double target = ref::D_GGX<long double>(x[0], r) * G1 / (4 * nv);
        sum += target / pdf[i];
        const AllowedFloats al = allowed_floats(ref::pdf_ggx_vndf(Interval(x[0]), Interval(x[1]), Interval(x[2]), Interval(x[3])));
        ASSERT_FALSE(al.any) << what;
        bound += std::max(std::fabs(target / al.first - 1), std::fabs(target / al.last - 1));
      }
      EXPECT_NEAR(double(sum / n), 1.0, double(bound / n) + 1e-12) << "white furnace, " << what;
    }
}

// Each density integrates to 1 over its domain: the cosine density over the hemisphere
// (midpoint rule in mu, exact for a linear integrand) and the VNDF density of L over the
// whole sphere (midpoint in (mu, phi); its quadrature error estimated by the difference from
// the half-resolution rule, Richardson). The GPU's integral may differ from the reference's
// by the quadrature of each value's allowed deviation.
TEST_F(PtSamplingProperty, densities_integrate_to_one) {
  {
    const int n = 4096;
    std::vector<float> in;
    for (int i = 0; i < n; ++i) in.push_back(float((i + 0.5) / n));
    const auto out = evaluate(function("pdf_cosine_hemisphere"), in);
    double I = 0, dev = 0;
    for (int i = 0; i < n; ++i) {
      I += 2 * kPi * out[size_t(i)] / n;
      const AllowedFloats a = allowed_floats(ref::pdf_cosine_hemisphere(Interval(in[size_t(i)])));
      dev += 2 * kPi * (a.last - a.first) / n;
    }
    // The midpoint rule is exact for the linear integrand: 2 pi * float(INV_PI) * 1/2, which
    // is pi * float(INV_PI) = 1 - 2.8e-8 (the library's float constant, not 1/pi).
    EXPECT_NEAR(I, kPi * double(ref::INV_PI), dev + 1e-12);
  }
  for (float r : {0.5f, 1.0f})
    for (double theta : {0.0, 60.0}) {
      const double t = theta * kPi / 180;
      const D3 V(std::sin(t), 0, std::cos(t));
      const int n = 512;
      std::vector<float> in;
      std::vector<long double> ref_values;
      for (int m = 0; m < n; ++m)
        for (int f = 0; f < n; ++f) {
          const double mu = -1 + 2.0 * (m + 0.5) / n, phi = -kPi + 2 * kPi * (f + 0.5) / n;
          const double st = std::sqrt(1 - mu * mu);
          const D3 L(st * std::cos(phi), st * std::sin(phi), mu), H = glm::normalize(V + L);
          in.insert(in.end(), {float(H.z), float(V.z), float(glm::dot(V, H)), r});
          ref_values.push_back(ref::pdf_ggx_vndf<long double>(in[in.size() - 4], in[in.size() - 3], in[in.size() - 2], r));
        }
      const auto out = evaluate(function("pdf_ggx_vndf"), in);
      const double w = (2.0 / n) * (2 * kPi / n);
      long double I = 0, I_gpu = 0, I_half = 0, dev = 0;
      for (int m = 0; m < n; ++m)
        for (int f = 0; f < n; ++f) {
          const size_t k = size_t(m * n + f);
          I += ref_values[k] * w;
          I_gpu += out[k] * w;
          const AllowedFloats a = allowed_floats(ref::pdf_ggx_vndf(Interval(in[4 * k]), Interval(in[4 * k + 1]),
                                                                   Interval(in[4 * k + 2]), Interval(in[4 * k + 3])));
          dev += (a.any ? 0 : std::max(std::fabs(a.last - ref_values[k]), std::fabs(a.first - ref_values[k]))) * w;
        }
      // The half-resolution rule: the 2 x 2 blocks' mean value at their own centres.
      for (int m = 0; m < n / 2; ++m)
        for (int f = 0; f < n / 2; ++f) {
          const double mu = -1 + 2.0 * (m + 0.5) / (n / 2), phi = -kPi + 2 * kPi * (f + 0.5) / (n / 2);
          const double st = std::sqrt(1 - mu * mu);
          I_half += vndf_pdf_L(V, {st * std::cos(phi), st * std::sin(phi), mu}, r) * 4 * w;
        }
      const double quadrature = double(std::fabs(I - I_half));
      const std::string what = "roughness " + std::to_string(r) + ", view " + std::to_string(theta) + " deg";
      ASSERT_LT(quadrature, 5e-3) << what;
      // D_GGX normalises by float(PI): the exact integral is pi / float(PI) = 1 - 2.8e-8.
      EXPECT_NEAR(double(I), kPi / double(ref::PI), quadrature + 1e-12) << "reference integral, " << what;
      EXPECT_NEAR(double(I_gpu), double(I), double(dev) + 1e-9) << "GPU integral, " << what;
    }
}

// Russian roulette: before bounce 2 every path survives with probability 1; from bounce 2 on
// the probability is the clamped luminance, and `survive` is rand_val < p.
TEST_F(PtSamplingProperty, russian_roulette_starts_at_bounce_2_and_clamps) {
  const std::vector<float> in = {10, 10, 10, 1, 0.99f,  0, 0, 0, 2, 0.04f,  0, 0, 0, 2, 0.06f,
                                 10, 10, 10, 2, 0.94f,  10, 10, 10, 2, 0.96f,  0, 0, 0, 0, 0.99f};
  const auto out = evaluate(function("russian_roulette"), in);
  const float expected[6][2] = {{1, 1}, {0.05f, 1}, {0.05f, 0}, {0.95f, 1}, {0.95f, 0}, {1, 1}};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(out[2 * size_t(i)], expected[i][0]) << "case " << i;
    EXPECT_EQ(out[2 * size_t(i) + 1], expected[i][1]) << "case " << i;
  }
}

}  // namespace
}  // namespace sc::testing
