// See suite/scenes/bc5_scene.h.
#include "suite/scenes/bc5_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <span>
#include <sstream>

#include "harness/compile/glsl_source.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/image.h"
#include "reference/common/normal.h"
#include "reference/numerics/ulp.h"
#include "reference/texture/bc5.h"
#include "suite/domains.h"

namespace sc::scene {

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
namespace {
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
}  // namespace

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
// (bindings.glsl, set 1 binding 0; the array sized by HIMALAYA_BINDLESS_CAPACITY as on a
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
Bc5NormalCheck check_bc5_normals(Context& ctx, Compiler& compiler,
                                 const std::function<ShaderSource(const std::string&, const std::string&)>& kernel) {
  using D3 = glm::dvec3;
  constexpr int kBw = 8, kBh = 8, kW = 4 * kBw, kH = 4 * kBh, kN = kW * kH;
  const std::vector<uint8_t> blocks = bc5_normal_map(kBw, kBh);
  Image img(ctx, {VK_FORMAT_BC5_UNORM_BLOCK, uint32_t(kW), uint32_t(kH), 1, false}, std::as_bytes(std::span(blocks)));
  Sampler smp(ctx, {VK_FILTER_NEAREST});

  // Each texel its own frame: N on a Fibonacci spiral, a tangent at least 10 degrees from it
  // (not unit, not orthogonal), w = +-1, normal_scale 1 (glTF's default) and 0.5 / 2 on every
  // eighth texel.
  std::mt19937 rng(7);
  auto random_unit = [&] {
    std::normal_distribution<double> g;
    for (;;) {
      const D3 v(g(rng), g(rng), g(rng));
      if (glm::length(v) > 1e-3) return glm::normalize(v);
    }
  };
  std::vector<float> frames;
  const auto dirs = domains::fibonacci_sphere(kN);
  for (int i = 0; i < kN; ++i) {
    const D3 N = dirs[size_t(i)];
    D3 t;
    do t = random_unit() * (0.5 + (rng() % 4) * 0.5);
    while (std::fabs(glm::dot(N, glm::normalize(t))) > 0.98);
    const float scale = i % 8 == 3 ? 0.5f : i % 8 == 7 ? 2.0f : 1.0f;
    frames.insert(frames.end(), {float(N.x), float(N.y), float(N.z), scale, float(t.x), float(t.y), float(t.z),
                                 (rng() & 1) ? 1.0f : -1.0f});
  }
  const auto spirv = compiler.compile(kernel("bc5 normal map", R"(layout(local_size_x = 64) in;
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
})"));
  Buffer in = storage_buffer<float>(ctx, frames.size()), out = storage_buffer<float>(ctx, size_t(kN) * 8);
  std::memcpy(in.data(), frames.data(), frames.size() * 4);
  // The map in every element of textures[]: a renderer's unsized array is given
  // kBindlessElements (fixed_descriptor_arrays), and each element the kernel's array has must
  // be bound. The kernel reads element 0 itself; get_shading_normal takes the texel's RG.
  std::vector<ImageBinding> maps;
  for (uint32_t e = 0; e < kBindlessElements; ++e) maps.push_back({1, 0, &img, &smp, e});
  ComputeKernel k(ctx, "bc5 normal map", spirv, {{0, &in, false, 3}, {1, &out, false, 3}}, 8, 64, maps);
  const uint32_t push[2] = {uint32_t(kW), uint32_t(kN)};
  k.run(size_t(kN), push_bytes(push));
  const auto r = out.as<float>();

  using IV2 = glm::vec<2, Interval, glm::defaultp>;
  using IV3 = glm::vec<3, Interval, glm::defaultp>;
  using IV4 = glm::vec<4, Interval, glm::defaultp>;
  using LV2 = glm::vec<2, long double, glm::defaultp>;
  using LV3 = glm::vec<3, long double, glm::defaultp>;
  using LV4 = glm::vec<4, long double, glm::defaultp>;
  Bc5NormalCheck res;
  res.judgement.abs_floor = 1;  // unit-vector components and [0, 1] texels: absolute error near 0
  auto fail = [&](size_t& count, const std::string& m) {
    if (++count <= 5) res.failures.push_back(m);
  };
  // The measured palette: GPU minus the exact fraction, in codes, per [e0 > e1][code].
  double lo_by_code[2][8], hi_by_code[2][8];
  for (int m = 0; m < 2; ++m)
    for (int c = 0; c < 8; ++c) lo_by_code[m][c] = INFINITY, hi_by_code[m][c] = -INFINITY;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + size_t(x);
      const uint8_t* block = &blocks[(size_t(y / 4) * kBw + size_t(x / 4)) * 16];
      const ref::Bc4Range rr = ref::bc4_conformant_range(block, x % 4, y % 4),
                          gr = ref::bc4_conformant_range(block + 8, x % 4, y % 4);
      const float* f = &frames[8 * i];
      const float gpu_rg[2] = {r[8 * i + 4], r[8 * i + 5]};
      const float gpu_n[3] = {r[8 * i], r[8 * i + 1], r[8 * i + 2]};
      const float in_xy[2] = {float(x), float(y)};
      std::ostringstream where;
      where << "texel (" << x << ", " << y << ") of block " << block_hex(block) << " (r endpoints " << int(block[0])
            << ", " << int(block[1]) << "; g " << int(block[8]) << ", " << int(block[9]) << "), decoded exactly ("
            << rr.exact * 255 << ", " << gr.exact * 255 << ")/255, by the GPU (" << gpu_rg[0] * 255 << ", "
            << gpu_rg[1] * 255 << ")/255; N (" << f[0] << ", " << f[1] << ", " << f[2] << "), tangent (" << f[4] << ", "
            << f[5] << ", " << f[6] << ", " << f[7] << "), normal_scale " << f[3];
      for (int c = 0; c < 2; ++c) {
        const ref::Bc4Range& cr = c ? gr : rr;
        const uint8_t* ch = block + 8 * c;
        const double d = double(gpu_rg[c]) - cr.exact;
        const int mode = ch[0] > ch[1], code = ref::bc4_code(ch, x % 4, y % 4);
        lo_by_code[mode][code] = std::min(lo_by_code[mode][code], d * 255);
        hi_by_code[mode][code] = std::max(hi_by_code[mode][code], d * 255);
        res.worst_decode = std::max(res.worst_decode, std::fabs(d));
        res.beyond_one_code += std::fabs(d) > 1.0 / 255 + 0x1p-24;
        res.judgement.record_sampling_width(i, 3 + c, in_xy, 2, gpu_rg[c], cr.exact,
                             AllowedFloats{float_down(cr.lo), float_up(cr.hi), false});
        if (!cr.contains(gpu_rg[c])) {
          std::ostringstream m;
          m << "BC5 decode, " << "rg"[c] << " of " << where.str() << ": GPU " << gpu_rg[c] << " (" << hex(gpu_rg[c])
            << "), allowed [" << cr.lo << ", " << cr.hi << "] (a conformant decode)";
          fail(res.bad_decode, m.str());
        }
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
        res.judgement.record_sampling_width(i, c, in_xy, 2, g, double(exact[c]), a);
        const uint64_t ulps = std::isfinite(g) ? ulp_distance(g, e) : UINT64_MAX;
        if (std::isfinite(g)) res.worst_abs = std::max(res.worst_abs, std::fabs(double(g) - double(exact[c])));
        if (!a.any && std::isfinite(g)) {
          const double half = g >= e ? double(a.last) - double(e) : double(e) - double(a.first);
          if (half > 0) res.worst_use = std::max(res.worst_use, std::fabs(double(g) - double(e)) / half);
        }
        const bool in_set = a.any || (g >= a.first && g <= a.last), in_own = o.any || (g >= o.first && g <= o.last);
        if (!in_set) {
          std::ostringstream m;
          m << "get_shading_normal()." << "xyz"[c] << " at " << where.str() << ": GPU " << g << " (" << hex(g)
            << "), allowed [" << a.first << ", " << a.last << "] (a conformant decode), reference " << double(exact[c])
            << ", " << ulps << " ULP from it";
          fail(res.bad, m.str());
        }
        if (!in_own) {
          std::ostringstream m;
          m << "get_shading_normal()." << "xyz"[c] << " of the GPU's own decoded texel at " << where.str() << ": GPU "
            << g << " (" << hex(g) << "), allowed [" << o.first << ", " << o.last << "] for that texel, " << ulps
            << " ULP from the exact texel's reference";
          fail(res.bad_own, m.str());
        }
      }
    }
  // Each block's palette as a whole: one value per code, in order from e0 to e1.
  for (int by = 0; by < kBh; ++by)
    for (int bx = 0; bx < kBw; ++bx)
      for (int c = 0; c < 2; ++c) {
        const uint8_t* ch = &blocks[(size_t(by) * kBw + size_t(bx)) * 16] + 8 * c;
        const std::string why = ref::bc4_judge_block(ch, [&](int x, int y) {
          return double(r[8 * (size_t(4 * by + y) * kW + size_t(4 * bx + x)) + 4 + size_t(c)]);
        });
        if (!why.empty()) fail(res.bad_blocks, "BC5 block (" + std::to_string(bx) + ", " + std::to_string(by) + ") " +
                                                   "rg"[c] + ": " + why);
      }
  for (int mode = 1; mode >= 0; --mode) {
    std::ostringstream m;
    m.precision(3);
    m << "BC4 palette as decoded, " << (mode ? "8-value mode (e0 > e1)" : "6-value mode (e0 <= e1)")
      << ", GPU minus the exact fraction in codes of 1/255, per code:";
    for (int code = 0; code < 8; ++code) {
      if (!std::isfinite(lo_by_code[mode][code])) continue;
      m << " " << code << ": " << std::fixed << lo_by_code[mode][code];
      if (hi_by_code[mode][code] - lo_by_code[mode][code] >= 0.0005) m << " to " << hi_by_code[mode][code];
      m << std::defaultfloat << ";";
    }
    res.palette.push_back(m.str());
  }
  return res;
}

}  // namespace sc::scene
