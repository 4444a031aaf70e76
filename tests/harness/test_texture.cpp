// Images and samplers on the GPU against reference/texture/sampling.h: nearest fetches are exact,
// linear filtering and hardware depth comparison (PCF) lie in the range the rules allow.
#include <gtest/gtest.h>

#include <cstring>

#include "harness/judge/judge.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/image.h"
#include "reference/texture/bc5.h"
#include "reference/texture/sampling.h"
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

// The filter weights on the 2^-b grid (reference/texture/sampling.h, weighted_range), by hand: one
// passing texel of exact weight 3.40/256 may weigh 3/256 or 4/256 (NVIDIA returns 3/256); a
// fully passing or fully failing footprint stays exactly 1 or 0, since the weights sum to 1;
// weights already on the grid leave no freedom.
TEST(FilterWeights, EachWeightMayTakeEitherGridNeighbourAndTheySumToOne) {
  const double x[4] = {3.4 / 256, 0.5 - 3.4 / 256, 0.25, 0.25};
  const auto one = ref::weighted_range(x, {1, 0, 0, 0}, 8);
  EXPECT_EQ(one.first, 3.0 / 256);
  EXPECT_EQ(one.second, 4.0 / 256);
  const auto all = ref::weighted_range(x, {1, 1, 1, 1}, 8);
  EXPECT_EQ(all.first, 1.0);
  EXPECT_EQ(all.second, 1.0);
  const auto none = ref::weighted_range(x, {0, 0, 0, 0}, 8);
  EXPECT_EQ(none.first, 0.0);
  EXPECT_EQ(none.second, 0.0);
  // Three of four passing: 1 minus the one failing weight, which is 3/256 or 4/256.
  const auto three = ref::weighted_range(x, {0, 1, 1, 1}, 8);
  EXPECT_EQ(three.first, 1 - 4.0 / 256);
  EXPECT_EQ(three.second, 1 - 3.0 / 256);
  const double grid[4] = {0.25, 0.25, 0.25, 0.25};
  const auto exact = ref::weighted_range(grid, {1, 0, 1, 0}, 8);
  EXPECT_EQ(exact.first, 0.5);
  EXPECT_EQ(exact.second, 0.5);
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
// within the decode freedom of reference/texture/bc5.h (one code; two on lavapipe, an open finding).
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
  double worst_by_code[2][8] = {};  // [e0 > e1][code], in codes of 1/255
  size_t bad = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t* block = &blocks[(size_t(y / 4) * bw + size_t(x / 4)) * 16];
      const auto expect = ref::bc5_unorm(block, x % 4, y % 4);
      for (int c = 0; c < 2; ++c) {
        const float g = r[(size_t(y) * w + size_t(x)) * 2 + size_t(c)];
        const int e0 = block[8 * c], e1 = block[8 * c + 1], code = ref::bc4_code(block + 8 * c, x % 4, y % 4);
        const double d = std::fabs(g - expect[size_t(c)]);
        worst = std::max(worst, d);
        double& by_code = worst_by_code[e0 > e1][code];
        by_code = std::max(by_code, d * 255);
        // The weight of e0 the GPU's value implies, beside the DFS's (8 - code) / 7 or
        // (6 - code) / 5: a decoder with its own palette shows here.
        if (d > tol && ++bad <= 5)
          ADD_FAILURE() << "BC5 texel (" << x << ", " << y << ") channel " << c << ": GPU " << g << " (" << hex(g)
                        << ", " << g * 255 << "/255), decoder " << expect[size_t(c)] << " (" << expect[size_t(c)] * 255
                        << "/255), " << d * 255 << " codes off, allowed " << tol * 255 << " (endpoints " << e0 << ", "
                        << e1 << ", code " << code << ", implied weight of e0 "
                        << (e0 == e1 ? 0.0 : (g * 255 - e1) / (e0 - e1)) << ")";
      }
    }
  EXPECT_EQ(bad, 0u) << bad << " texels off; worst " << worst * 255 << " codes";
  std::printf("BC5: worst difference from the exact decode %.3f codes of 1/255\n", worst * 255);
  for (int mode = 1; mode >= 0; --mode) {
    std::printf("BC5 worst by code, %s:", mode ? "e0 > e1 (8 values)" : "e0 <= e1 (6 values)");
    for (int code = 0; code < 8; ++code) std::printf(" %d:%.2f", code, worst_by_code[mode][code]);
    std::printf("\n");
  }
}

}  // namespace
}  // namespace sc::testing
