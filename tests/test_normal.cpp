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
#include "reference/texture/bc5.h"
#include "reference/common/normal.h"
#include "suite/domains.h"
#include "tests/gpu_test.h"

SC_TEST_LIBRARY_FILE("common/normal.glsl", "Normal");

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
  avg.file = "common/normal.glsl";
  avg.params = {{"vec3", "a"}, {"vec3", "b"}};
  avg.result = "vec3";
  avg.call = "decode_normal_r10g10b10a2((encode_normal_r10g10b10a2(a) + encode_normal_r10g10b10a2(b)) * 0.5)";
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

// One BC4 channel block (8 bytes): endpoints e0, e1 and the 16 texel codes (row-major 4 x 4),
// packed as the Data Format Specification lays them out (48-bit little-endian field, texel
// (x, y) at bit 3 (4 y + x)).
std::array<uint8_t, 8> bc4_block(int e0, int e1, const std::array<int, 16>& codes) {
  std::array<uint8_t, 8> b{uint8_t(e0), uint8_t(e1)};
  uint64_t bits = 0;
  for (int i = 0; i < 16; ++i) bits |= uint64_t(codes[size_t(i)] & 7) << (3 * i);
  for (int i = 0; i < 6; ++i) b[size_t(2 + i)] = uint8_t(bits >> (8 * i));
  return b;
}

// A BC4 encoder for 16 values of [0, 1]: the extremes rounded to 8 bits as endpoints, in the
// eight-value mode (e0 > e1) or the six-value one (e0 <= e1), each texel the code whose value
// (by the reference decoder) is nearest.
std::array<uint8_t, 8> encode_bc4(const std::array<double, 16>& v, bool six_value_mode) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const int a = int(std::lround(*lo * 255)), b = int(std::lround(*hi * 255));
  const int e0 = six_value_mode ? a : b, e1 = six_value_mode ? b : a;
  std::array<double, 8> palette{};
  for (int c = 0; c < 8; ++c) palette[size_t(c)] = ref::bc4_unorm(bc4_block(e0, e1, {c}).data(), 0, 0);
  std::array<int, 16> codes{};
  for (int i = 0; i < 16; ++i)
    for (int c = 1; c < 8; ++c)
      if (std::fabs(palette[size_t(c)] - v[size_t(i)]) < std::fabs(palette[size_t(codes[size_t(i)])] - v[size_t(i)]))
        codes[size_t(i)] = c;
  return bc4_block(e0, e1, codes);
}

std::string block_hex(const uint8_t* b) {
  char buf[40];
  for (int i = 0; i < 16; ++i) std::snprintf(buf + 2 * i, 3, "%02x", b[i]);
  return buf;
}

// A 32 x 32 BC5_UNORM normal map (8 x 8 blocks):
//   block rows 0-3: a smooth tangent-space normal field (the normals of a height field of two
//     sine bumps, r = x / 2 + 1 / 2, g = y / 2 + 1 / 2), encoded by encode_bc4 in the eight-
//     and six-value modes alternately (a checkerboard of blocks);
//   block row 4: hand-made extremes: all eight codes of (255, 0) and (0, 255); e0 = e1; the
//     literal 0 and 255 of the six-value mode; the endpoints 48, 167 where lavapipe's decode
//     is 1.6 codes low; adjacent endpoints (1, 0) and (254, 255); texels at the rim of the
//     disk and outside it (r = g = 255: z clamps to 0) and the centre (128, 128);
//   block rows 5-7: random bytes (either endpoint order, any codes).
std::vector<uint8_t> bc5_normal_map(int bw, int bh) {
  std::vector<uint8_t> m(size_t(bw) * size_t(bh) * 16);
  auto put = [&](int bx, int by, const std::array<uint8_t, 8>& r, const std::array<uint8_t, 8>& g) {
    uint8_t* b = &m[(size_t(by) * size_t(bw) + size_t(bx)) * 16];
    std::copy(r.begin(), r.end(), b);
    std::copy(g.begin(), g.end(), b + 8);
  };
  const int w = 4 * bw, h = 4 * bh;
  for (int by = 0; by < 4; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      std::array<double, 16> r{}, g{};
      for (int i = 0; i < 16; ++i) {
        const double u = (4 * bx + i % 4 + 0.5) / w, v = (4 * by + i / 4 + 0.5) / h;
        // h(u, v) = 0.15 sin(2 pi u) sin(2 pi v) + 0.05 cos(6 pi u): n = normalize(-dh/du, -dh/dv, 1)
        const double du = 0.15 * 2 * M_PI * std::cos(2 * M_PI * u) * std::sin(2 * M_PI * v) -
                          0.05 * 6 * M_PI * std::sin(6 * M_PI * u);
        const double dv = 0.15 * 2 * M_PI * std::sin(2 * M_PI * u) * std::cos(2 * M_PI * v);
        const glm::dvec3 n = glm::normalize(glm::dvec3(-du, -dv, 1));
        r[size_t(i)] = n.x * 0.5 + 0.5;
        g[size_t(i)] = n.y * 0.5 + 0.5;
      }
      const bool six = (bx + by) % 2 == 1;
      put(bx, by, encode_bc4(r, six), encode_bc4(g, !six));
    }
  std::array<int, 16> all{}, five{};
  for (int i = 0; i < 16; ++i) all[size_t(i)] = i % 8, five[size_t(i)] = i % 2 ? 5 : 4;
  const std::array<int, 16> centre{};  // code 0 everywhere
  put(0, 4, bc4_block(255, 0, all), bc4_block(0, 255, all));
  put(1, 4, bc4_block(128, 128, all), bc4_block(200, 200, all));
  put(2, 4, bc4_block(48, 167, all), bc4_block(167, 48, all));
  put(3, 4, bc4_block(48, 167, five), bc4_block(48, 167, five));
  put(4, 4, bc4_block(1, 0, all), bc4_block(254, 255, all));
  put(5, 4, bc4_block(255, 255, centre), bc4_block(255, 255, centre));  // outside the disk
  put(6, 4, bc4_block(255, 128, all), bc4_block(128, 0, all));          // the rim and around it
  put(7, 4, bc4_block(128, 128, centre), bc4_block(128, 128, centre));  // the centre: z = 1
  uint32_t s = 2026;
  for (size_t i = size_t(5) * size_t(bw) * 16; i < m.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    m[i] = uint8_t(s >> 24);
  }
  return m;
}

// get_shading_normal in its renderer form: the normal map in the library's own textures[]
// (bindings.glsl, set 1 binding 0; the array sized 1 by HIMALAYA_BINDLESS_CAPACITY as on a
// device without descriptor indexing), a real VK_FORMAT_BC5_UNORM_BLOCK image decoded by the
// driver, its RG passed straight in as forward.frag does. texelFetch at each texel: the
// texel under test is the one addressed, no filtering (the sampler is nearest anyway).
//
// Judged against the reference get_shading_normal of the C++-decoded texel: the allowed set
// is the port on Interval (precision.md, operation by operation, every evaluation order) with
// the texel's RG not a point but the range a conformant decoder may return (reference/texture/bc5.h:
// endpoints exact, interpolated codes between them and within half a palette step of the exact
// fraction, plus the float conversion). So the GPU normal must
// be one a conformant driver could compute from a texel a conformant decoder could return.
// Two more checks say which half went wrong when one does: the decoded RG the kernel read
// must lie in that decode range, and the normal must lie in the (much narrower) allowed set
// of get_shading_normal applied to the RG the GPU actually decoded.
TEST_F(NormalProperty, get_shading_normal_from_a_bc5_texture_sampled_on_the_device) {
  constexpr int kBw = 8, kBh = 8, kW = 4 * kBw, kH = 4 * kBh, kN = kW * kH;
  const std::vector<uint8_t> blocks = bc5_normal_map(kBw, kBh);
  Image img(gpu(), {VK_FORMAT_BC5_UNORM_BLOCK, uint32_t(kW), uint32_t(kH), 1, false}, std::as_bytes(std::span(blocks)));
  Sampler smp(gpu(), {VK_FILTER_NEAREST});

  // Each texel its own frame: N on a Fibonacci spiral, a tangent at least 10 degrees from it
  // (not unit, not orthogonal), w = +-1, normal_scale 1 (glTF's default) and 0.5 / 2 on every
  // eighth texel.
  std::mt19937 rng(7);
  std::vector<float> frames;
  const auto dirs = domains::fibonacci_sphere(kN);
  for (int i = 0; i < kN; ++i) {
    const D3 N = dirs[size_t(i)];
    D3 t;
    do t = random_unit(rng) * (0.5 + (rng() % 4) * 0.5);
    while (std::fabs(glm::dot(N, glm::normalize(t))) > 0.98);
    const float scale = i % 8 == 3 ? 0.5f : i % 8 == 7 ? 2.0f : 1.0f;
    frames.insert(frames.end(), {float(N.x), float(N.y), float(N.z), scale, float(t.x), float(t.y), float(t.z),
                                 (rng() & 1) ? 1.0f : -1.0f});
  }
  const auto spirv = compiler().compile({"bc5 normal map",
                                         R"(#version 460
#include "common/bindings.glsl"
#include "common/normal.glsl"
layout(local_size_x = 64) in;
layout(std430, set = 3, binding = 0) readonly buffer In { vec4 frame[]; };   // (N, scale), tangent
layout(std430, set = 3, binding = 1) writeonly buffer Out { vec4 result[]; }; // (normal, 0), (rg, 0, 0)
layout(push_constant) uniform P { uint width; uint count; } p;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= p.count) return;
    vec2 rg = texelFetch(textures[0], ivec2(i % p.width, i / p.width), 0).rg;
    vec4 Ns = frame[2u * i];
    result[2u * i] = vec4(get_shading_normal(Ns.xyz, frame[2u * i + 1u], rg, Ns.w), 0.0);
    result[2u * i + 1u] = vec4(rg, 0.0, 0.0);
})",
                                         Stage::compute,
                                         {{"HIMALAYA_BINDLESS_CAPACITY", "1"}}});
  Buffer in = storage_buffer<float>(gpu(), frames.size()), out = storage_buffer<float>(gpu(), size_t(kN) * 8);
  std::memcpy(in.data(), frames.data(), frames.size() * 4);
  ComputeKernel k(gpu(), "bc5 normal map", spirv, {{0, &in, false, 3}, {1, &out, false, 3}}, 8, 64,
                  {{1, 0, &img, &smp}});
  const uint32_t push[2] = {uint32_t(kW), uint32_t(kN)};
  k.run(size_t(kN), push_bytes(push));
  const auto r = out.as<float>();

  using IV2 = glm::vec<2, Interval, glm::defaultp>;
  using IV3 = glm::vec<3, Interval, glm::defaultp>;
  using IV4 = glm::vec<4, Interval, glm::defaultp>;
  using LV2 = glm::vec<2, long double, glm::defaultp>;
  using LV3 = glm::vec<3, long double, glm::defaultp>;
  using LV4 = glm::vec<4, long double, glm::defaultp>;
  size_t bad_decode = 0, bad = 0, bad_own = 0, beyond_one_code = 0;
  double worst_decode = 0, worst_use = 0, worst_abs = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + size_t(x);
      const uint8_t* block = &blocks[(size_t(y / 4) * kBw + size_t(x / 4)) * 16];
      const ref::Bc4Range rr = ref::bc4_conformant_range(block, x % 4, y % 4),
                          gr = ref::bc4_conformant_range(block + 8, x % 4, y % 4);
      const float* f = &frames[8 * i];
      const float gpu_rg[2] = {r[8 * i + 4], r[8 * i + 5]};
      const float gpu_n[3] = {r[8 * i], r[8 * i + 1], r[8 * i + 2]};
      std::ostringstream where;
      where << "texel (" << x << ", " << y << ") of block " << block_hex(block) << " (r endpoints " << int(block[0])
            << ", " << int(block[1]) << "; g " << int(block[8]) << ", " << int(block[9]) << "), decoded exactly ("
            << rr.exact * 255 << ", " << gr.exact * 255 << ")/255, by the GPU (" << gpu_rg[0] * 255 << ", "
            << gpu_rg[1] * 255 << ")/255; N (" << f[0] << ", " << f[1] << ", " << f[2] << "), tangent (" << f[4] << ", "
            << f[5] << ", " << f[6] << ", " << f[7] << "), normal_scale " << f[3];
      for (int c = 0; c < 2; ++c) {
        const ref::Bc4Range& cr = c ? gr : rr;
        const double d = std::fabs(double(gpu_rg[c]) - cr.exact);
        worst_decode = std::max(worst_decode, d);
        beyond_one_code += d > 1.0 / 255 + 0x1p-24;
        if (!cr.contains(gpu_rg[c]) && ++bad_decode <= 5)
          ADD_FAILURE() << "BC5 decode, " << "rg"[c] << " of " << where.str() << ": GPU " << gpu_rg[c] << " ("
                        << hex(gpu_rg[c]) << "), allowed [" << cr.lo << ", " << cr.hi << "] (a conformant decode)";
      }
      const IV3 N{Interval(f[0]), Interval(f[1]), Interval(f[2])};
      const IV4 T{Interval(f[4]), Interval(f[5]), Interval(f[6]), Interval(f[7])};
      const IV2 rg{Interval::range(float_down(rr.lo), float_up(rr.hi), rr.exact),
                   Interval::range(float_down(gr.lo), float_up(gr.hi), gr.exact)};
      const IV3 set = ref::get_shading_normal(N, T, rg, Interval(f[3]));
      const IV3 own = ref::get_shading_normal(N, T, IV2{Interval(gpu_rg[0]), Interval(gpu_rg[1])}, Interval(f[3]));
      const LV3 exact = ref::get_shading_normal(LV3(f[0], f[1], f[2]), LV4(f[4], f[5], f[6], f[7]),
                                                LV2(rr.exact, gr.exact), (long double)f[3]);
      for (int c = 0; c < 3; ++c) {
        const AllowedFloats a = allowed_floats(set[c]), o = allowed_floats(own[c]);
        const float g = gpu_n[c], e = float(exact[c]);
        const uint64_t ulps = std::isfinite(g) ? ulp_distance(g, e) : UINT64_MAX;
        if (std::isfinite(g)) worst_abs = std::max(worst_abs, std::fabs(double(g) - double(exact[c])));
        if (!a.any && std::isfinite(g)) {
          const double half = g >= e ? double(a.last) - double(e) : double(e) - double(a.first);
          if (half > 0) worst_use = std::max(worst_use, std::fabs(double(g) - double(e)) / half);
        }
        const bool in_set = a.any || (g >= a.first && g <= a.last), in_own = o.any || (g >= o.first && g <= o.last);
        if (!in_set && ++bad <= 5)
          ADD_FAILURE() << "get_shading_normal()." << "xyz"[c] << " at " << where.str() << ": GPU " << g << " ("
                        << hex(g) << "), allowed [" << a.first << ", " << a.last << "] (a conformant decode), reference " << double(exact[c]) << ", " << ulps << " ULP from it";
        if (!in_own && ++bad_own <= 5)
          ADD_FAILURE() << "get_shading_normal()." << "xyz"[c] << " of the GPU's own decoded texel at " << where.str()
                        << ": GPU " << g << " (" << hex(g) << "), allowed [" << o.first << ", " << o.last
                        << "] for that texel, " << ulps << " ULP from the exact texel's reference";
      }
    }
  EXPECT_EQ(bad_decode, 0u) << bad_decode << " decoded channels outside the decode freedom";
  EXPECT_EQ(bad, 0u) << bad << " normal components outside the allowed set";
  EXPECT_EQ(bad_own, 0u) << bad_own << " normal components outside the set of the GPU's own texel";
  std::printf("BC5 normal map: worst decode %.3f codes from the exact fraction (%zu channels beyond one code); "
              "normal components up to %.3g (%.0f ulp(1)) from the exact texel's reference, using up to %.1f %% of "
              "the allowed set\n",
              worst_decode * 255, beyond_one_code, worst_abs, worst_abs / 0x1p-24, 100 * worst_use);
}

}  // namespace
}  // namespace sc::testing
