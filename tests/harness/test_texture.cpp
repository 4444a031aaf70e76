// Images and samplers on the GPU against reference/texture/sampling.h: nearest fetches are exact,
// linear filtering and hardware depth comparison (PCF) lie in the range the rules allow.
#include <gtest/gtest.h>

#include <cstring>

#include "harness/judge/judge.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/image.h"
#include "reference/common/shadow.h"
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

// The closed form of the grid weights for 0/1 terms (GridWeights, which the shadow-map search
// uses) is weighted_range's greedy, bit for bit: every pattern of passing texels, at exact
// bilinear weights of random positions, at positions on the 2^-b grid and at its neighbours
// (no room, or all of it), for 4 and 8 bits.
TEST(FilterWeights, TheClosedFormForComparisonsIsTheGreedy) {
  uint32_t state = 12345;
  auto unit = [&] { return double((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24; };
  size_t compared = 0;
  for (int bits : {4, 8})
    for (int k = 0; k < 2000; ++k) {
      double al = unit(), be = unit();
      if (k % 4 == 1) al = std::ldexp(std::floor(al * 256), -8);
      if (k % 4 == 2) be = std::nextafter(std::ldexp(std::floor(be * 16), -4), 1.0);
      const ref::BilinearWeights x = ref::bilinear_weights(al, be);
      const ref::GridWeights grid(x.w, std::ldexp(1.0, bits), std::ldexp(1.0, -bits));
      for (int pattern = 0; pattern < 16; ++pattern) {
        double c[4];
        bool pass[4];
        for (int i = 0; i < 4; ++i) c[i] = (pass[i] = (pattern >> i) & 1) ? 1 : 0;
        const auto greedy = ref::weighted_range(x.w, c, bits), closed = grid.range(pass);
        ASSERT_EQ(closed.first, greedy.first) << "al " << al << " be " << be << " pattern " << pattern;
        ASSERT_EQ(closed.second, greedy.second) << "al " << al << " be " << be << " pattern " << pattern;
        ++compared;
      }
    }
  EXPECT_EQ(compared, 2u * 2000 * 16);
}

// shadow_linear at two references at once is shadow_linear's low end at the one and its high
// end at the other, bit for bit, over positions across texel lines and references at, around
// and between the stored depths.
TEST(FilterWeights, TwoReferencesAtOnceAreShadowLinearAtEach) {
  const auto tex = random_depths(8, 8, 1, 11);
  uint32_t state = 777;
  auto unit = [&] { return double((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24; };
  for (int k = 0; k < 4000; ++k) {
    const double s = unit() * 1.2 - 0.1, t = unit() * 1.2 - 0.1;
    const float d = tex.texels[size_t(k) % tex.texels.size()];
    const float lo = k % 3 == 0 ? d : float(unit()), hi = k % 5 == 0 ? lo : std::max(lo, float(unit()));
    for (int bits : {4, 8}) {
      const auto both = ref::shadow_linear_lo_hi(tex, s, t, 0, lo, hi, ref::Compare::greater_or_equal,
                                                 ref::Address::clamp_to_edge, bits);
      ASSERT_EQ(both.first, ref::shadow_linear(tex, s, t, 0, lo, ref::Compare::greater_or_equal,
                                               ref::Address::clamp_to_edge, bits).lo) << "s " << s << " t " << t;
      ASSERT_EQ(both.second, ref::shadow_linear(tex, s, t, 0, hi, ref::Compare::greater_or_equal,
                                                ref::Address::clamp_to_edge, bits).hi) << "s " << s << " t " << t;
    }
  }
}

// Over several positions per axis (a box search's candidates: ends, texel-centre lines and
// the double below them), each corner taken once, the extremes are those of shadow_linear
// position pair by position pair.
TEST(FilterWeights, ABoxSearchIsShadowLinearAtEveryPair) {
  const auto tex = random_depths(8, 8, 1, 13);
  uint32_t state = 99;
  auto unit = [&] { return double((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24; };
  for (int k = 0; k < 1000; ++k) {
    for (int bits : {4, 8}) {
      const double scale = std::ldexp(1.0, bits);
      ref::AxisCorners ss(tex.width, scale, 1 / scale), ts(tex.height, scale, 1 / scale);
      std::vector<double> sp, tp;
      const double s0 = unit(), t0 = unit(), line = (std::floor(s0 * 8) + 0.5) / 8;
      for (double x : {s0, s0 + unit() * 0x1p-9, line, std::nextafter(line, -1.0)}) sp.push_back(x);
      for (double x : {t0, t0 + unit() * 0x1p-6}) tp.push_back(x);
      for (double x : sp) ss.add(x);
      for (double x : tp) ts.add(x);
      const float lo = float(unit()), hi = std::max(lo, float(unit()));
      const auto both = ref::shadow_linear_lo_hi(tex, ss, ts, 0, lo, hi, ref::Compare::greater_or_equal,
                                                 ref::Address::clamp_to_edge, bits);
      double want_lo = INFINITY, want_hi = -INFINITY;
      for (double a : sp)
        for (double b : tp) {
          want_lo = std::min(want_lo, ref::shadow_linear(tex, a, b, 0, lo, ref::Compare::greater_or_equal,
                                                         ref::Address::clamp_to_edge, bits).lo);
          want_hi = std::max(want_hi, ref::shadow_linear(tex, a, b, 0, hi, ref::Compare::greater_or_equal,
                                                         ref::Address::clamp_to_edge, bits).hi);
        }
      ASSERT_EQ(both.first, want_lo) << "case " << k << ", " << bits << " bits";
      ASSERT_EQ(both.second, want_hi) << "case " << k << ", " << bits << " bits";
    }
  }
}

// The shadow taps' boxes on lanes (reference/common/shadow.h, tap_boxes) are the scalar
// Interval's, every field, at every lanes level the CPU has: both formulas, rotations in
// [-pi, pi], projections with and without a receiver-plane gradient (a zero gradient takes the
// exact-zero paths), 1 to 49 taps (a last group of lanes only partly used).
bool same_interval(const Interval& a, const Interval& b) {
  return std::memcmp(&a.v, &b.v, sizeof(double)) == 0 && std::memcmp(&a.lo, &b.lo, sizeof(double)) == 0 &&
         std::memcmp(&a.hi, &b.hi, sizeof(double)) == 0 && std::memcmp(&a.mag, &b.mag, sizeof(double)) == 0 &&
         std::memcmp(&a.gmag, &b.gmag, sizeof(double)) == 0 && std::memcmp(&a.pk, &b.pk, sizeof(double)) == 0 &&
         a.ops == b.ops && a.terms == b.terms && a.nan == b.nan && a.nonneg == b.nonneg;
}
TEST(ShadowTapBoxes, LanesAreTheScalarTaps) {
  const auto disk = ref::poisson_disk(ref::kPoissonDisks[1]);
  uint32_t state = 4242;
  auto unit = [&] { return float((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24f; };
  const int saved = lanes::level();
  size_t compared = 0;
  for (int level = lanes::kBaseLevel; level <= lanes::cpu_level(); ++level) {
    lanes::set_level(level);
    for (int k = 0; k < 200; ++k) {
      const Interval rot = (Interval(unit()) - Interval(0.5)) * Interval(6.28318453f);
      const Interval c = math::cos(rot), s = math::sin(rot);
      const bool flat = k % 2 == 0;
      const ref::ShadowProjRange proj{(Interval(unit()) * Interval(0.9) + Interval(0.05)).closed(), Interval(unit()),
                                      Interval(unit() * 0.5f + 0.25f), Interval(flat ? 0.0f : unit() * 0.02f - 0.01f),
                                      Interval(flat ? 0.0f : unit() * 0.02f - 0.01f)};
      const Interval size(unit() * 0.05f), scale_y(0.75f);
      const int taps = 1 + k % 49;
      const auto same = [](const Interval& x) { return x; };
      for (bool filter : {false, true}) {
        auto box = [&](const auto& px, const auto& py, const auto& lift) {
          return filter ? ref::pcf_tap_box(px, py, lift, c, s, size, scale_y, proj)
                        : ref::blocker_tap_box(px, py, lift, c, s, size, scale_y, proj);
        };
        ref::TapBox<Interval> boxes[49];
        ref::tap_boxes(disk, taps, box, boxes);
        for (int i = 0; i < taps; ++i) {
          const auto want = box(Interval(disk[size_t(i)].x), Interval(disk[size_t(i)].y), same);
          ASSERT_TRUE(same_interval(boxes[i].s, want.s) && same_interval(boxes[i].t, want.t) &&
                      same_interval(boxes[i].receiver, want.receiver))
              << "level " << level << ", case " << k << ", tap " << i << (filter ? " (filter)" : " (blocker)");
          ++compared;
        }
      }
    }
  }
  lanes::set_level(saved);
  EXPECT_GT(compared, 0u);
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
// with nearest filtering at every texel centre, judged as a conformant decoder may decode them
// (reference/texture/bc5.h: endpoint codes exact, interpolated codes between the endpoints and
// within half a palette step of their fraction, the palette in order). The measured palette,
// per code in codes of 1/255 from the exact fraction, is printed: a driver's decoder shows there.
TEST_F(Texture, Bc5DecodesAsAConformantDecoderMay) {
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
  double worst = 0;
  double worst_by_code[2][8] = {};  // [e0 > e1][code], in codes of 1/255 from the exact fraction
  size_t bad = 0;
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx)
      for (int c = 0; c < 2; ++c) {
        const uint8_t* block = &blocks[(size_t(by) * bw + size_t(bx)) * 16] + 8 * c;
        auto decoded = [&](int x, int y) {
          return double(r[(size_t(4 * by + y) * w + size_t(4 * bx + x)) * 2 + size_t(c)]);
        };
        for (int y = 0; y < 4; ++y)
          for (int x = 0; x < 4; ++x) {
            const double d = std::fabs(decoded(x, y) - ref::bc4_unorm(block, x, y));
            worst = std::max(worst, d);
            double& by_code = worst_by_code[block[0] > block[1]][ref::bc4_code(block, x, y)];
            by_code = std::max(by_code, d * 255);
          }
        const std::string why = ref::bc4_judge_block(block, decoded);
        if (!why.empty() && ++bad <= 5)
          ADD_FAILURE() << "BC5 block (" << bx << ", " << by << ") channel " << c << ": " << why;
      }
  EXPECT_EQ(bad, 0u) << bad << " block channels not decoded as a conformant decoder may";
  std::printf("BC5: worst difference from the exact decode %.3f codes of 1/255\n", worst * 255);
  for (int mode = 1; mode >= 0; --mode) {
    std::printf("BC5 measured palette, worst by code, %s:", mode ? "e0 > e1 (8 values)" : "e0 <= e1 (6 values)");
    for (int code = 0; code < 8; ++code) std::printf(" %d:%.2f", code, worst_by_code[mode][code]);
    std::printf("\n");
  }
}

// The judge above against decoders that are wrong: each must be rejected on the same kind of
// blocks (CPU only). A conformant decoder that truncates in 8-bit integers must pass.
double exact_bc4(const uint8_t* b, int code) {
  const int e0 = b[0], e1 = b[1];
  if (code == 0) return e0 / 255.0;
  if (code == 1) return e1 / 255.0;
  if (e0 > e1) return ((8 - code) * e0 + (code - 1) * e1) / 7.0 / 255;
  if (code <= 5) return ((6 - code) * e0 + (code - 1) * e1) / 5.0 / 255;
  return code == 6 ? 0.0 : 1.0;
}

TEST(Bc4Judge, RejectsWrongDecodersAndAcceptsATruncatingOne) {
  std::vector<uint8_t> blocks(size_t(256) * 8);
  uint32_t s = 7;
  for (auto& b : blocks) {
    s = s * 1664525u + 1013904223u;
    b = uint8_t(s >> 24);
  }
  // Endpoints at least 16 apart, so that each wrong decoder has slots to be wrong in.
  for (size_t i = 0; i < blocks.size(); i += 8)
    if (std::abs(int(blocks[i]) - int(blocks[i + 1])) < 16) blocks[i + 1] = uint8_t(blocks[i] + 100);
  struct Decoder {
    const char* name;
    double (*of)(const uint8_t*, int);
  };
  const Decoder wrong[] = {
      {"codes 2 and 3 swapped", [](const uint8_t* b, int c) { return exact_bc4(b, c == 2 ? 3 : c == 3 ? 2 : c); }},
      {"endpoints swapped", [](const uint8_t* b, int c) { return c <= 1 ? exact_bc4(b, 1 - c) : exact_bc4(b, c); }},
      {"weights of 1/8 for 1/7", [](const uint8_t* b, int c) {
         const int e0 = b[0], e1 = b[1];
         return e0 > e1 && c >= 2 ? ((8 - c) * e0 + (c - 1) * e1) / 8.0 / 255 : exact_bc4(b, c);
       }},
  };
  const size_t n = blocks.size() / 8;
  for (const Decoder& d : wrong) {
    size_t rejected = 0;
    for (size_t i = 0; i < blocks.size(); i += 8) {
      const uint8_t* b = &blocks[i];
      rejected += !ref::bc4_judge_block(b, [&](int x, int y) { return d.of(b, ref::bc4_code(b, x, y)); }).empty();
    }
    // Swapped endpoints and swapped codes show in every block that uses the codes; the 1/8
    // weights only in the eight-value mode (half the blocks).
    EXPECT_GT(rejected, n / 3) << d.name << ": rejected in " << rejected << " of " << n << " blocks";
  }
  for (size_t i = 0; i < blocks.size(); i += 8) {
    const uint8_t* b = &blocks[i];
    auto truncating = [&](int x, int y) { return std::floor(exact_bc4(b, ref::bc4_code(b, x, y)) * 255 + 1e-9) / 255; };
    EXPECT_EQ(ref::bc4_judge_block(b, truncating), "") << "an 8-bit truncating decoder";
  }
}

}  // namespace
}  // namespace sc::testing
