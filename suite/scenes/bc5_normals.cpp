// get_shading_normal on a driver-decoded BC5 normal map; see suite/scenes/bc5_scene.h.
#include "suite/scenes/bc5_scene.h"

#include <cmath>
#include <cstring>
#include <random>
#include <span>
#include <sstream>

#include "harness/compile/kernel_source.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/image.h"
#include "reference/common/normal.h"
#include "reference/numerics/ulp.h"
#include "reference/texture/bc5.h"
#include "suite/scenes/generators.h"
#include "suite/scenes/scene_record.h"

namespace sc::scene {
namespace {

using D3 = glm::dvec3;
constexpr int kBw = 8, kBh = 8, kW = 4 * kBw, kH = 4 * kBh, kN = kW * kH;

// Each texel its own frame, (N, normal_scale) then the tangent: N on a Fibonacci spiral, a
// tangent at least 10 degrees from it (not unit, not orthogonal), w = +-1, normal_scale 1
// (glTF's default) and 0.5 / 2 on every eighth texel.
std::vector<float> texel_frames() {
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
  return frames;
}

// The kernel over the map: per texel (normal, 0) then (rg, 0, 0), eight floats.
std::vector<float> run_kernel(const SceneRun& run, const std::vector<uint8_t>& blocks, const std::vector<float>& frames) {
  Image img(run.ctx, {VK_FORMAT_BC5_UNORM_BLOCK, uint32_t(kW), uint32_t(kH), 1, false}, std::as_bytes(std::span(blocks)));
  Sampler smp(run.ctx, {VK_FILTER_NEAREST});
  // The kernel's buffers at the lowest free bindings of set 3 in the judged library.
  const HarnessBindings io = free_harness_bindings(run.compiler.declared_bindings(run.kernel("bindings", "").text));
  const std::string set = std::to_string(io.set);
  const auto spirv = run.compiler.compile(run.kernel("bc5 normal map", "layout(local_size_x = 64) in;\n"
      "layout(std430, set = " + set + ", binding = " + std::to_string(io.in) +
      ") readonly buffer In { vec4 frame[]; };   // (N, scale), tangent\n"
      "layout(std430, set = " + set + ", binding = " + std::to_string(io.out) +
      ") writeonly buffer Out { vec4 result[]; }; // (normal, 0), (rg, 0, 0)\n" + R"(layout(push_constant) uniform P { uint width; uint count; } p;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= p.count) return;
    vec2 rg = texelFetch(textures[0], ivec2(i % p.width, i / p.width), 0).rg;
    vec4 Ns = frame[2u * i];
    result[2u * i] = vec4(get_shading_normal(Ns.xyz, frame[2u * i + 1u], rg, Ns.w), 0.0);
    result[2u * i + 1u] = vec4(rg, 0.0, 0.0);
})"));
  Buffer in = storage_buffer<float>(run.ctx, frames.size()), out = storage_buffer<float>(run.ctx, size_t(kN) * 8);
  std::memcpy(in.data(), frames.data(), frames.size() * 4);
  // The map in every element of textures[]: a renderer's unsized array is given
  // kBindlessElements (fixed_descriptor_arrays), and each element the kernel's array has must
  // be bound. The kernel reads element 0 itself; get_shading_normal takes the texel's RG.
  std::vector<ImageBinding> maps;
  for (uint32_t e = 0; e < kBindlessElements; ++e) maps.push_back({1, 0, &img, &smp, e});
  ComputeKernel k(run.ctx, "bc5 normal map", spirv, {{io.in, &in, false, io.set}, {io.out, &out, false, io.set}}, 8,
                  64, maps);
  const uint32_t push[2] = {uint32_t(kW), uint32_t(kN)};
  k.run(size_t(kN), push_bytes(push));
  const auto r = out.as<float>();
  return {r.begin(), r.end()};
}

// The measured palette: GPU minus the exact fraction, in codes, per [e0 > e1][code].
struct Palette {
  double lo[2][8], hi[2][8];
  Palette() {
    for (int m = 0; m < 2; ++m)
      for (int c = 0; c < 8; ++c) lo[m][c] = INFINITY, hi[m][c] = -INFINITY;
  }
  void add(int mode, int code, double codes) {
    lo[mode][code] = std::min(lo[mode][code], codes);
    hi[mode][code] = std::max(hi[mode][code], codes);
  }
  // One finding per BC4 mode.
  std::string finding(int mode) const {
    std::ostringstream m;
    m.precision(3);
    m << "BC4 palette as decoded, " << (mode ? "8-value mode (e0 > e1)" : "6-value mode (e0 <= e1)")
      << ", GPU minus the exact fraction in codes of 1/255, per code:";
    for (int code = 0; code < 8; ++code) {
      if (!std::isfinite(lo[mode][code])) continue;
      m << " " << code << ": " << std::fixed << lo[mode][code];
      if (hi[mode][code] - lo[mode][code] >= 0.0005) m << " to " << hi[mode][code];
      m << std::defaultfloat << ";";
    }
    return m.str();
  }
};

using IV2 = glm::vec<2, Interval, glm::defaultp>;
using IV3 = glm::vec<3, Interval, glm::defaultp>;
using IV4 = glm::vec<4, Interval, glm::defaultp>;
using LV2 = glm::vec<2, long double, glm::defaultp>;
using LV3 = glm::vec<3, long double, glm::defaultp>;
using LV4 = glm::vec<4, long double, glm::defaultp>;

// Texel (x, y): its decoded RG against a conformant decode (components 3-4), its normal
// against the set over that decode (components 0-2) and against the set of the GPU's own
// decoded RG (a property: which half went wrong).
void judge_texel(Judgement& J, Bc5NormalCheck& res, Palette& palette, int x, int y,
                 const uint8_t* block, const float* f, const float* r) {
  const size_t i = size_t(y) * kW + size_t(x);
  const ref::Bc4Range rr = ref::bc4_conformant_range(block, x % 4, y % 4),
                      gr = ref::bc4_conformant_range(block + 8, x % 4, y % 4);
  const float gpu_rg[2] = {r[4], r[5]};
  const float gpu_n[3] = {r[0], r[1], r[2]};
  const float in_xy[2] = {float(x), float(y)};
  for (int c = 0; c < 2; ++c) {
    const ref::Bc4Range& cr = c ? gr : rr;
    const uint8_t* ch = block + 8 * c;
    const double d = double(gpu_rg[c]) - cr.exact;
    palette.add(ch[0] > ch[1], ref::bc4_code(ch, x % 4, y % 4), d * 255);
    res.worst_decode = std::max(res.worst_decode, std::fabs(d));
    res.beyond_one_code += std::fabs(d) > 1.0 / 255 + 0x1p-24;
    J.record_sampling_width(i, 3 + c, in_xy, 2, gpu_rg[c], cr.exact, AllowedFloats{float_down(cr.lo), float_up(cr.hi), false});
    res.bad_decode += !cr.contains(gpu_rg[c]);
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
    J.record_sampling_width(i, c, in_xy, 2, g, double(exact[c]), a);
    if (std::isfinite(g)) res.worst_abs = std::max(res.worst_abs, std::fabs(double(g) - double(exact[c])));
    if (!a.any && std::isfinite(g)) {
      const double half = g >= e ? double(a.last) - double(e) : double(e) - double(a.first);
      if (half > 0) res.worst_use = std::max(res.worst_use, std::fabs(double(g) - double(e)) / half);
    }
    res.bad += !(a.any || (g >= a.first && g <= a.last));
    if (!(o.any || (g >= o.first && g <= o.last))) {
      ++res.bad_own;
      std::ostringstream m;
      m << "get_shading_normal()." << "xyz"[c] << " of the GPU's own decoded texel (" << gpu_rg[0] * 255 << ", "
        << gpu_rg[1] * 255 << ")/255 at texel (" << x << ", " << y << ") of block " << block_hex(block) << ": GPU "
        << g << " (" << hex(g) << "), allowed [" << o.first << ", " << o.last << "] for that texel";
      fail_property(J, m.str());
    }
  }
}

}  // namespace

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
Bc5NormalCheck check_bc5_normals(const SceneRun& run) {
  const std::vector<uint8_t> blocks = bc5_normal_map(kBw, kBh);
  const std::vector<float> frames = texel_frames();
  const std::vector<float> r = run_kernel(run, blocks, frames);
  Judgement J = check_judgement(run);  // abs_floor 1: unit-vector components and [0, 1] texels
  Bc5NormalCheck res;
  Palette palette;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + size_t(x);
      judge_texel(J, res, palette, x, y, &blocks[(size_t(y / 4) * kBw + size_t(x / 4)) * 16], &frames[8 * i],
                  &r[8 * i]);
    }
  // The measured palette leads the findings, before any failure named there.
  J.findings.insert(J.findings.begin(), {palette.finding(1), palette.finding(0)});
  // Each block's palette as a whole: one value per code, in order from e0 to e1. Out of order
  // (or two values for one code) fails the row, with its reason.
  for (int by = 0; by < kBh; ++by)
    for (int bx = 0; bx < kBw; ++bx)
      for (int c = 0; c < 2; ++c) {
        const uint8_t* ch = &blocks[(size_t(by) * kBw + size_t(bx)) * 16] + 8 * c;
        const std::string why = ref::bc4_judge_block(ch, [&](int x, int y) {
          return double(r[8 * (size_t(4 * by + y) * kW + size_t(4 * bx + x)) + 4 + size_t(c)]);
        });
        if (why.empty()) continue;
        ++res.bad_blocks;
        fail_property(J, "BC5 block (" + std::to_string(bx) + ", " + std::to_string(by) + ") " + "rg"[c] + ": " + why);
      }
  run.into.merge(J);
  return res;
}

}  // namespace sc::scene
