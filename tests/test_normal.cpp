// glsl/common/normal.glsl: every function over its dense domain (suite/normal.cpp), and what
// the file promises: unit shading normals, N back for a degenerate tangent, the bitangent
// sign, normal_scale 0, and the R10G10B10A2 encoding through a real R10G10B10A2_UNORM
// storage image (the driver's float-to-UNORM conversion), its round trip within the
// quantisation bound and the linearity that makes an MSAA resolve of encodings decode to the
// normalised mean.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include "harness/vulkan/host_image.h"
#include "harness/vulkan/image.h"
#include "suite/scenes/bc5_scene.h"
#include "reference/common/normal.h"
#include "suite/domains.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

using D3 = glm::dvec3;
class NormalProperty : public GpuTest {};

D3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const D3 v(g(rng), g(rng), g(rng));
    if (glm::length(v) > 1e-3) return glm::normalize(v);
  }
}

// Random well-conditioned frames: unit N, a tangent at least 10 degrees from N (far from
// the 1e-8 guard), w = +-1, a BC5 texel inside the unit disk, a scale in [0, 2].
std::vector<float> shading_inputs(size_t n, uint32_t seed, float fixed_scale = -1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> in;
  while (in.size() < n * 10) {
    const D3 N = random_unit(rng), t = random_unit(rng);
    if (std::fabs(glm::dot(N, t)) > 0.98) continue;
    const float w = (rng() & 1) ? 1.0f : -1.0f;
    const float r = unit(rng), g = unit(rng);
    if ((2 * r - 1) * (2 * r - 1) + (2 * g - 1) * (2 * g - 1) > 1) continue;
    const float s = fixed_scale >= 0 ? fixed_scale : 2 * unit(rng);
    in.insert(in.end(), {float(N.x), float(N.y), float(N.z), float(t.x), float(t.y), float(t.z), w, r, g, s});
  }
  return in;
}

// The result n * inversesqrt(dot(n, n)) has length 1 up to: the dot's any-order bound
// (gamma_5 relative, all terms >= 0), halved through the inverse square root (2.5 * 2^-23),
// inversesqrt's 2 ulp (2 * 2^-23), and one rounding per component (2^-23): 5.5 * 2^-23, and
// the second-order terms below 6 * 2^-23.
TEST_F(NormalProperty, get_shading_normal_has_unit_length) {
  const auto in = shading_inputs(1 << 16, 1);
  const auto out = evaluate(function("get_shading_normal"), in);
  size_t bad = 0;
  for (size_t i = 0; i < out.size() / 3; ++i) {
    const double len = glm::length(D3(out[3 * i], out[3 * i + 1], out[3 * i + 2]));
    if (!(std::fabs(len - 1) <= 6 * 0x1p-23) && ++bad <= 5)
      ADD_FAILURE() << "|get_shading_normal| = " << len << " at sample " << i;
  }
  EXPECT_EQ(bad, 0u);
}

// A zero tangent: t = 0 - N * dot(N, 0) is exactly 0 on every driver (all products are
// exact zeros), so the guard fires and N comes back bit for bit, unit or not.
TEST_F(NormalProperty, zero_tangent_returns_N_unchanged) {
  std::vector<float> in;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> sym(-3.0f, 3.0f), unit(0.0f, 1.0f);
  for (int i = 0; i < 4096; ++i)
    in.insert(in.end(), {sym(rng), sym(rng), sym(rng), 0.0f, 0.0f, 0.0f, (i & 1) ? 1.0f : -1.0f,
                         unit(rng), unit(rng), 2 * unit(rng)});
  const auto out = evaluate(function("get_shading_normal"), in);
  for (size_t i = 0; i < 4096; ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(std::bit_cast<uint32_t>(out[3 * i + size_t(c)]), std::bit_cast<uint32_t>(in[10 * i + size_t(c)]))
          << "sample " << i << " component " << c;
}

// tangent.w is the bitangent sign: flipping it mirrors the result across the N-T plane. For
// each frame, the component of the result along cross(N, T) must have the sign of w times
// the texel's y (where that component is far above the rounding: |y * scale| > 1e-3), and
// the two results must agree along T and N within the sum of their allowed sets' deviation.
TEST_F(NormalProperty, bitangent_sign_follows_tangent_w) {
  auto in = shading_inputs(1 << 14, 3);
  std::vector<float> flipped = in;
  for (size_t i = 0; i < in.size() / 10; ++i) flipped[10 * i + 6] = -in[10 * i + 6];
  const auto a = evaluate(function("get_shading_normal"), in);
  const auto b = evaluate(function("get_shading_normal"), flipped);
  size_t checked = 0;
  for (size_t i = 0; i < a.size() / 3; ++i) {
    const float* x = &in[10 * i];
    const D3 N(x[0], x[1], x[2]), t0(x[3], x[4], x[5]);
    const D3 T = glm::normalize(t0 - N * glm::dot(N, t0)), B = glm::cross(N, T);
    const double y = (2.0 * x[8] - 1) * x[9];
    const D3 ra(a[3 * i], a[3 * i + 1], a[3 * i + 2]), rb(b[3 * i], b[3 * i + 1], b[3 * i + 2]);
    EXPECT_NEAR(glm::dot(ra, T), glm::dot(rb, T), 1e-5) << i;
    EXPECT_NEAR(glm::dot(ra, N), glm::dot(rb, N), 1e-5) << i;
    if (std::fabs(y) < 1e-3) continue;
    ++checked;
    EXPECT_EQ(glm::dot(ra, B) > 0, (x[6] > 0) == (y > 0)) << "w = " << x[6] << ", sample " << i;
    EXPECT_EQ(glm::dot(rb, B) > 0, (x[6] < 0) == (y > 0)) << "flipped w, sample " << i;
  }
  EXPECT_GT(checked, (a.size() / 3) * 9 / 10);
}

// normal_scale 0: n = T * 0 + B * 0 + N * z = N * z, normalised: N / |N| up to the rounding
// of N * z (2^-23 per component), the dot (gamma_5, halved by the inverse square root),
// inversesqrt's 2 ulp and the final product (2^-23): below 7.5 * 2^-23 per unit component.
// At the rim of the disk (z = 0) the zero-length guard returns N itself. Every texel,
// including the rim, is tried.
TEST_F(NormalProperty, normal_scale_0_returns_the_geometric_normal) {
  auto in = shading_inputs(1 << 14, 4, 0.0f);
  for (size_t i = 0; i < 64; ++i) {  // rim texels: (1, 0.5), (0.5, 0), ...
    const float rim[4][2] = {{1.0f, 0.5f}, {0.0f, 0.5f}, {0.5f, 1.0f}, {0.5f, 0.0f}};
    in[10 * i + 7] = rim[i % 4][0];
    in[10 * i + 8] = rim[i % 4][1];
  }
  const auto out = evaluate(function("get_shading_normal"), in);
  for (size_t i = 0; i < out.size() / 3; ++i) {
    const D3 N(in[10 * i], in[10 * i + 1], in[10 * i + 2]), n = glm::normalize(N);
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(out[3 * i + size_t(c)], n[c], 8 * 0x1p-23) << "sample " << i << " component " << c;
  }
}

// ---- R10G10B10A2 through a real R10G10B10A2_UNORM storage image ----------------------

constexpr uint32_t kSide = 256;  // 65536 normals

std::vector<uint32_t> compile_kernel(const std::string& body) {
  return compiler().compile({"normal image kernel",
                             "#version 460\n#include \"common/normal.glsl\"\nlayout(local_size_x = 256) in;\n" + body,
                             Stage::compute, {}});
}

struct Codes {
  uint32_t r, g, b, a;
};
Codes unpack(uint32_t t) { return {t & 1023u, (t >> 10) & 1023u, (t >> 20) & 1023u, t >> 30}; }

// The float the kernel stored may be any of the encode function's allowed set; the UNORM
// conversion may then write either of the two codes nearest to it (precision.md), 0.0 and
// 1.0 exactly 0 and 1023. So a code c is allowed when c is within [floor(lo * 1023),
// ceil(hi * 1023)] of the allowed set [lo, hi] of the encoded value (clamped to [0, 1]), and
// exactly 0 / 1023 when the set is exactly {0} / {1}.
bool code_allowed(uint32_t code, const AllowedFloats& a, uint32_t max_code) {
  const double lo = std::clamp(double(a.first), 0.0, 1.0), hi = std::clamp(double(a.last), 0.0, 1.0);
  if (lo == hi && (lo == 0 || lo == 1)) return code == uint32_t(lo * max_code);
  return code >= uint32_t(std::floor(lo * max_code)) && code <= uint32_t(std::ceil(hi * max_code));
}

TEST_F(NormalProperty, r10g10b10a2_round_trip_through_a_storage_image) {
  std::mt19937 rng(5);
  const size_t n = kSide * kSide;
  Buffer normals = storage_buffer<float>(gpu(), n * 4), decoded = storage_buffer<float>(gpu(), n * 4);
  std::vector<D3> ns(n);
  for (size_t i = 0; i < n; ++i) {
    ns[i] = random_unit(rng);
    if (i < 6) ns[i] = D3(0), ns[i][i / 2] = (i % 2) ? -1.0 : 1.0;  // the axes: codes 0, 511/512, 1023
    for (int c = 0; c < 3; ++c) normals.as<float>()[4 * i + size_t(c)] = float(ns[i][c]);
  }
  HostImage image(gpu(), VK_FORMAT_A2B10G10R10_UNORM_PACK32, kSide, kSide, 4);
  // Encode into the image, then, in a second kernel, read it back and decode.
  const auto encode = compile_kernel(R"(
    layout(std430, set = 0, binding = 0) readonly buffer In { vec4 n[]; };
    layout(set = 0, binding = 1, rgb10_a2) uniform writeonly image2D normal_buffer;
    void main() {
      uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;
      if (i >= 65536u) return;
      imageStore(normal_buffer, ivec2(i % 256u, i / 256u), encode_normal_r10g10b10a2(n[i].xyz));
    })");
  run_image_kernel(gpu(), "encode", encode, {{0, &normals}}, {{0, 1, &image}}, n);
  const std::vector<uint32_t> texels(image.texels<uint32_t>().begin(), image.texels<uint32_t>().end());

  size_t bad = 0;
  for (size_t i = 0; i < n; ++i) {
    const glm::vec<3, Interval, glm::defaultp> v{Interval(float(ns[i].x)), Interval(float(ns[i].y)), Interval(float(ns[i].z))};
    const auto e = ref::encode_normal_r10g10b10a2(v);
    const Codes c = unpack(texels[i]);
    const uint32_t got[3] = {c.r, c.g, c.b};
    for (int k = 0; k < 3; ++k)
      if (!code_allowed(got[k], allowed_floats(e[k]), 1023) && ++bad <= 5)
        ADD_FAILURE() << "encode(n." << "xyz"[k] << " = " << float(ns[i][k]) << ") stored code " << got[k]
                      << ", allowed encoded value [" << allowed_floats(e[k]).first << ", "
                      << allowed_floats(e[k]).last << "] * 1023";
    if (c.a != 3 && ++bad <= 5) ADD_FAILURE() << "alpha code " << c.a << ", 1.0 must store 3";
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(unpack(texels[0]).r, 1023u);  // +X: 1.0 exactly
  EXPECT_EQ(unpack(texels[1]).r, 0u);     // -X: 0.0 exactly

  const auto decode = compile_kernel(R"(
    layout(std430, set = 0, binding = 0) writeonly buffer Out { vec4 d[]; };
    layout(set = 0, binding = 1, rgb10_a2) uniform readonly image2D normal_buffer;
    void main() {
      uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;
      if (i >= 65536u) return;
      d[i] = vec4(decode_normal_r10g10b10a2(imageLoad(normal_buffer, ivec2(i % 256u, i / 256u))), 0.0);
    })");
  run_image_kernel(gpu(), "decode", decode, {{0, &decoded}}, {{0, 1, &image}}, n);
  // Each stored code is within one code step (1 / 1023) of the encoded value, 2 / 1023 in
  // [-1, 1]: the decoded vector before normalisation is n + e with |e| <= sqrt(3) * 2 / 1023,
  // and |m / |m| - n| <= 2 |e| for a unit n. The float rounding (~1e-6) is far below.
  const double bound = 2 * std::sqrt(3.0) * 2 / 1023 + 1e-6;
  double worst = 0;
  for (size_t i = 0; i < n; ++i) {
    const D3 d(decoded.as<float>()[4 * i], decoded.as<float>()[4 * i + 1], decoded.as<float>()[4 * i + 2]);
    worst = std::max(worst, glm::length(d - ns[i]));
  }
  EXPECT_LE(worst, bound);
  // The quantisation is real: a 10-bit round trip is not lossless.
  EXPECT_GT(worst, 1e-4);
}

// An MSAA resolve averages encoded texels. The encoding is affine, so
// decode((encode(a) + encode(b)) / 2) = normalize((a + b) / 2): on floats (the allowed set of
// the port of that composition, which equals normalize(a + b) in exact arithmetic), and
// through the image, where each averaged component carries at most one code step of error
// (2 / 1023 in [-1, 1]) and the bound on the direction is 2 |e| / |mean|.
TEST_F(NormalProperty, averaged_encodings_decode_to_the_normalised_mean) {
  FunctionUnderTest avg;
  avg.function = "decode_normal_r10g10b10a2";
  avg.id = "decode_of_average";
  avg.params = {{"vec3", "a"}, {"vec3", "b"}};
  avg.result = "vec3";
  avg.kind = GeneratedKernel{.call = "decode_normal_r10g10b10a2((encode_normal_r10g10b10a2(a) + encode_normal_r10g10b10a2(b)) * 0.5)"};
  std::mt19937 rng(6);
  std::vector<float> in;
  std::vector<std::pair<D3, D3>> pairs;
  while (pairs.size() < (1u << 14)) {
    const D3 a = random_unit(rng), b = random_unit(rng);
    if (glm::length(a + b) < 0.5) continue;  // the mean must have a direction
    pairs.emplace_back(a, b);
    in.insert(in.end(), {float(a.x), float(a.y), float(a.z), float(b.x), float(b.y), float(b.z)});
  }
  const auto out = evaluate(avg, in);
  using IV3 = glm::vec<3, Interval, glm::defaultp>;
  using LV3 = glm::vec<3, long double, glm::defaultp>;
  size_t bad = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const float* x = &in[6 * i];
    const IV3 a{Interval(x[0]), Interval(x[1]), Interval(x[2])}, b{Interval(x[3]), Interval(x[4]), Interval(x[5])};
    const auto ea = ref::encode_normal_r10g10b10a2(a), eb = ref::encode_normal_r10g10b10a2(b);
    const auto set = ref::decode_normal_r10g10b10a2((ea + eb) * Interval(0.5));
    const LV3 la(x[0], x[1], x[2]), lb(x[3], x[4], x[5]);
    const LV3 mean = math::normalize(la + lb);
    const LV3 exact = ref::decode_normal_r10g10b10a2(
        (ref::encode_normal_r10g10b10a2(la) + ref::encode_normal_r10g10b10a2(lb)) * 0.5L);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(double(exact[k]), double(mean[k]), 1e-15);  // the identity itself
      const AllowedFloats al = allowed_floats(set[k]);
      if (!(al.any || (out[3 * i + size_t(k)] >= al.first && out[3 * i + size_t(k)] <= al.last)) && ++bad <= 5)
        ADD_FAILURE() << "decode of the average, component " << k << ": " << out[3 * i + size_t(k)]
                      << " not in [" << al.first << ", " << al.last << "]";
    }
  }
  EXPECT_EQ(bad, 0u);
}

// ---- get_shading_normal from a real BC5 texture ---------------------------------------

TEST_F(NormalProperty, get_shading_normal_from_a_bc5_texture_sampled_on_the_device) {
  // As the main job runs it: the registered row's kernel (its file, prerequisites and defines).
  const FunctionUnderTest f = placed(function("get_shading_normal_bc5_texture"));
  Judgement judgement;
  const auto r = scene::check_bc5_normals(SceneRun{{compiler(), judgement, f}, gpu()});
  for (const auto& w : judgement.worst) ADD_FAILURE() << describe_failure(f.function, f.input_names(), w);
  for (size_t i = 2; i < judgement.findings.size(); ++i) ADD_FAILURE() << judgement.findings[i];
  EXPECT_EQ(r.bad_decode, 0u) << r.bad_decode << " decoded channels outside what a conformant decoder may return";
  EXPECT_EQ(r.bad_blocks, 0u) << r.bad_blocks << " block channels whose palette is out of order or not one value per code";
  EXPECT_EQ(r.bad, 0u) << r.bad << " normal components outside the allowed set";
  EXPECT_EQ(r.bad_own, 0u) << r.bad_own << " normal components outside the set of the GPU's own texel";
  std::printf("BC5 normal map: worst decode %.3f codes from the exact fraction (%zu channels beyond one code); "
              "normal components up to %.3g (%.0f ulp(1)) from the exact texel's reference, using up to %.1f %% of "
              "the allowed set\n",
              r.worst_decode * 255, r.beyond_one_code, r.worst_abs, r.worst_abs / 0x1p-24, 100 * r.worst_use);
  // The measured palette: the first two findings, one per BC4 mode.
  for (size_t i = 0; i < 2 && i < judgement.findings.size(); ++i) std::printf("%s\n", judgement.findings[i].c_str());
}

}  // namespace
}  // namespace sc::testing
