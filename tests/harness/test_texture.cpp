// Images and samplers on the GPU against reference/sampling.h: nearest fetches are exact,
// linear filtering and hardware depth comparison (PCF) lie in the range the rules allow.
#include <gtest/gtest.h>

#include <cstring>

#include "harness/kernel.h"
#include "harness/texture.h"
#include "reference/bc5.h"
#include "reference/sampling.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class Texture : public GpuTest {};

std::span<const std::byte> bytes_of(const std::vector<float>& v) { return std::as_bytes(std::span(v)); }

// A kernel that samples `sampler_decl` at the (s, t, layer, ref) quadruples of its input.
std::vector<float> sample_with(const std::string& sampler_decl, const std::string& lookup, const Image& img,
                          const Sampler& smp, const std::vector<float>& coords) {
  const auto spirv = compiler().compile({"texture test", "#version 460\nlayout(local_size_x = 64) in;\n"
      "layout(set = 2, binding = 5) uniform " + sampler_decl + " tex;\n"
      "layout(std430, set = 3, binding = 0) readonly buffer In { vec4 q[]; };\n"
      "layout(std430, set = 3, binding = 1) writeonly buffer Out { float r[]; };\n"
      "layout(push_constant) uniform P { uint n; } p;\n"
      "void main() { uint i = gl_GlobalInvocationID.x; if (i >= p.n) return; vec4 c = q[i]; r[i] = " + lookup + "; }",
      Stage::compute, {}});
  const size_t n = coords.size() / 4;
  Buffer in = storage_buffer<float>(gpu(), coords.size());
  Buffer out = storage_buffer<float>(gpu(), n);
  std::memcpy(in.data(), coords.data(), coords.size() * 4);
  ComputeKernel k(gpu(), "texture test", spirv, {{0, &in, false, 3}, {1, &out, false, 3}}, 4, 64,
                  {{2, 5, &img, &smp}});
  const uint32_t count = uint32_t(n);
  k.run(n, push_bytes(count));
  const auto o = out.as<float>();
  return {o.begin(), o.begin() + long(n)};
}

ref::Texture2DArray random_depths(int w, int h, int layers, uint32_t seed) {
  ref::Texture2DArray t{w, h, layers, std::vector<float>(size_t(w) * h * layers)};
  uint32_t s = seed;
  for (auto& v : t.texels) {
    s = s * 1664525u + 1013904223u;
    v = float(s >> 8) * 0x1p-24f;  // exactly representable in [0, 1)
  }
  return t;
}

TEST_F(Texture, NearestFetchIsExact) {
  const auto ref = random_depths(16, 8, 2, 1);
  Image img(gpu(), {VK_FORMAT_R32_SFLOAT, 16, 8, 2, true}, bytes_of(ref.texels));
  Sampler smp(gpu(), {VK_FILTER_NEAREST});
  std::vector<float> q;
  for (int l = 0; l < 2; ++l)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 16; ++x) q.insert(q.end(), {(x + 0.5f) / 16, (y + 0.5f) / 8, float(l), 0});
  const auto r = sample_with("sampler2DArray", "textureLod(tex, c.xyz, 0.0).r", img, smp, q);
  for (size_t i = 0; i < r.size(); ++i) ASSERT_EQ(r[i], ref.texels[i]) << "texel " << i;
}

// PCF: texture(sampler2DArrayShadow, ...) with linear filtering and GREATER_OR_EQUAL (Reverse-Z:
// lit where the receiver is at or in front of the stored depth). Coordinates on a fine grid
// that crosses texel boundaries, references around the stored depths.
TEST_F(Texture, HardwarePcfLiesInTheAllowedRange) {
  const int w = 8, h = 8;
  const auto tex = random_depths(w, h, 1, 7);
  Image img(gpu(), {VK_FORMAT_D32_SFLOAT, w, h, 1, true}, bytes_of(tex.texels));
  Sampler smp(gpu(), {VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                      VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE, true, VK_COMPARE_OP_GREATER_OR_EQUAL});
  std::vector<float> q;
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i)
      for (float ref : {0.25f, 0.5f, 0.75f}) q.insert(q.end(), {(i + 0.3f) / 64, (j + 0.7f) / 64, 0.0f, ref});
  const auto r = sample_with("sampler2DArrayShadow", "texture(tex, c)", img, smp, q);
  const int bits = int(gpu().limits().subTexelPrecisionBits);
  // The weighted sum of four 0/1 terms in float: within 3 roundings of 2^-24 of the exact sum.
  const double slack = 4 * 0x1p-24;
  size_t bad = 0;
  for (size_t k = 0; k < r.size(); ++k) {
    const auto range = ref::shadow_linear(tex, q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3],
                                          ref::Compare::greater_or_equal, ref::Address::clamp_to_edge, bits);
    if (!range.contains(r[k], slack) && ++bad <= 5)
      ADD_FAILURE() << "PCF at s=" << q[4 * k] << " t=" << q[4 * k + 1] << " ref=" << q[4 * k + 3]
                    << ": GPU " << r[k] << ", allowed [" << range.lo << ", " << range.hi << "]";
  }
  EXPECT_EQ(bad, 0u) << bad << " of " << r.size() << " lookups outside the allowed range";
}

// A one-texel shift of the lookup must leave the range: the reference is not so loose that it
// accepts any neighbour.
TEST_F(Texture, AOneTexelShiftIsCaught) {
  const int w = 8, h = 8;
  const auto tex = random_depths(w, h, 1, 7);
  Image img(gpu(), {VK_FORMAT_D32_SFLOAT, w, h, 1, true}, bytes_of(tex.texels));
  Sampler smp(gpu(), {VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                      VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE, true, VK_COMPARE_OP_GREATER_OR_EQUAL});
  std::vector<float> q;
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 32; ++i) q.insert(q.end(), {(i + 0.5f) / 32, (j + 0.5f) / 32, 0.0f, 0.5f});
  const auto r = sample_with("sampler2DArrayShadow", "texture(tex, vec4(c.x + 1.0 / 8.0, c.yzw))", img, smp, q);
  size_t outside = 0;
  for (size_t k = 0; k < r.size(); ++k)
    outside += !ref::shadow_linear(tex, q[4 * k], q[4 * k + 1], 0, 0.5f, ref::Compare::greater_or_equal,
                                   ref::Address::clamp_to_edge, 8).contains(r[k], 4 * 0x1p-24);
  EXPECT_GT(outside, r.size() / 4) << "a shifted PCF grid went unnoticed";
}

}  // namespace
}  // namespace sc::testing

namespace sc::testing {
namespace {

// BC5 blocks of random endpoints and codes (both endpoint orders, so both BC4 modes), sampled
// with nearest filtering at every texel centre, against the C++ decoder of the same blocks,
// within the decode freedom of reference/bc5.h (one code; two on lavapipe, an open finding).
TEST_F(Texture, Bc5DecodesAsTheDataFormatSpecificationSays) {
  const int w = 64, h = 64, bw = w / 4, bh = h / 4;
  std::vector<uint8_t> blocks(size_t(bw) * bh * 16);
  uint32_t s = 99;
  for (auto& b : blocks) {
    s = s * 1664525u + 1013904223u;
    b = uint8_t(s >> 24);
  }
  Image img(gpu(), {VK_FORMAT_BC5_UNORM_BLOCK, uint32_t(w), uint32_t(h), 1, true},
            std::as_bytes(std::span(blocks)));
  Sampler smp(gpu(), {VK_FILTER_NEAREST});
  std::vector<float> q;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 2; ++c) q.insert(q.end(), {(x + 0.5f) / w, (y + 0.5f) / h, 0.0f, float(c)});
  const auto r = sample_with("sampler2DArray", "textureLod(tex, c.xyz, 0.0)[int(c.w)]", img, smp, q);
  const double tol = ref::bc4_decode_codes(gpu().info().is_lavapipe()) / 255 + 0x1p-24;
  double worst = 0;
  size_t bad = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t* block = &blocks[(size_t(y / 4) * bw + size_t(x / 4)) * 16];
      const auto expect = ref::bc5_unorm(block, x % 4, y % 4);
      for (int c = 0; c < 2; ++c) {
        const double d = std::fabs(r[(size_t(y) * w + size_t(x)) * 2 + size_t(c)] - expect[size_t(c)]);
        worst = std::max(worst, d);
        if (d > tol && ++bad <= 5)
          ADD_FAILURE() << "BC5 texel (" << x << ", " << y << ") channel " << c << ": GPU "
                        << r[(size_t(y) * w + size_t(x)) * 2 + size_t(c)] << ", decoder " << expect[size_t(c)]
                        << " (endpoints " << int(block[8 * c]) << ", " << int(block[8 * c + 1]) << ")";
      }
    }
  EXPECT_EQ(bad, 0u) << bad << " texels off; worst " << worst * 255 << " codes";
  std::printf("BC5: worst difference from the exact decode %.3f codes of 1/255\n", worst * 255);
}

}  // namespace
}  // namespace sc::testing
