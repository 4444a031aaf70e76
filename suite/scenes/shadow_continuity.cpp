// blend_cascade_shadow across the cascades' blend bands and the distance fade; see
// suite/scenes/shadow_checks.h.
#include "suite/scenes/shadow_checks.h"

#include "harness/run/suite_runner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <future>
#include <sstream>

#include "harness/vulkan/fragment.h"

namespace sc::scene {
namespace {

// The step between consecutive draws that the ramps allow at view depth d after a change of
// dd (the sum over the three blend bands and the distance fade, with twice the rounding).
double allowed_step(const GlobalUniformData& g, double d, double dd) {
  const double eps = 0x1p-23;
  double allowed = 0, rounding = 0;
  for (int s = 0; s < 3; ++s) {
    const double split = g.cascade_splits[s], w = g.shadow_blend_width;
    allowed += std::fabs(dd) / (split * w);
    rounding += 3 * eps * (d + split * (1 + w)) / (split * w) + 2.5 * eps;
  }
  const double D = g.shadow_max_distance, fw = g.shadow_distance_fade_width;
  allowed += std::fabs(dd) / (D * fw);
  rounding += 3 * eps * (d + D * (1 + fw)) / (D * fw) + 2.5 * eps + 6 * eps;
  return allowed + 2 * rounding;
}

}  // namespace

// Four cascades, all through the identity matrix, with a different random field in each layer
// (so the cascades disagree, by up to 1, at every pixel), a receiver plane tilted in depth.
// Each pixel keeps its world position (and its PCSS rotation) while draw k moves its view
// depth across one split's blend band, or across the distance fade; between consecutive
// draws the result may change by at most what the ramps allow:
//   |step| <= |dd| / (split * blend_width) + |dd| / (max_distance * fade_width) + 2 eps,
// the cascades' difference being at most 1, and eps the rounding of one evaluation: the ramps
// (d - s (1 - w)) / (s w) cancel to an absolute error of gamma_3 (d + s (1 + w)) / (s w) plus
// 2.5 ULP, and the two mixes of [0, 1] values add 3 roundings of 2^-23 each.

namespace {

// The scene of `mode`: four cascades, all through the identity matrix, a different random
// field in each layer, a receiver tilted in depth along x (its receiver-plane gradient
// clamped to 0.01).
struct BlendScene {
  GlobalUniformData g;
  ref::Texture2DArray map;
  Plane plane;
};
BlendScene blend_scene(uint32_t mode) {
  GlobalUniformData g = shadow_global(4, LightFrame{});
  for (int i = 0; i < 4; ++i) g.cascade_view_proj[i] = glm::mat4(1.0f);
  g.shadow_normal_offset = 0;
  g.shadow_mode = mode;
  g.cascade_light_size_uv = glm::vec4(4.0f / kMapSize);
  g.cascade_pcss_scale = glm::vec4(0.2f);
  return {g, make_map(MapKind::random_field, 4, 77),
          Plane{glm::vec3(-0.75f, -0.75f, 0.5f), glm::vec3(2.0f / 256, 0.0f, 0.0005f), glm::vec3(0.0f, 2.0f / 256, 0.0f),
                glm::vec3(0.0f, 0.0f, 1.0f), "blend"}};
}

// Each pixel's shadow in each cascade (its position does not move between draws): the
// allowed sets blend_cascade_shadow's reference combines per view depth. Once per process for
// a scene (scene_key; the mode is in g), computed ahead by a run (below).
std::shared_ptr<const std::vector<std::array<Interval, 4>>> blend_sets(const BlendScene& scene, int bits) {
  const auto& [g, map, plane] = scene;
  return memo_sets<std::array<Interval, 4>>(scene_key("blend_cascade_shadow", map, g, plane, bits), [&] {
    return sets_on_every_core<std::array<Interval, 4>>(kBlendW * kBlendH, 16, [&](size_t i) {
      const uint32_t x = uint32_t(i % kBlendW), y = uint32_t(i / kBlendW);
      std::array<Interval, 4> s;
      for (int cascade = 0; cascade < 4; ++cascade)
        s[size_t(cascade)] =
            g.shadow_mode == SHADOW_MODE_PCSS
                ? ref::sample_shadow_pcss(map, g, plane_proj(g, plane, x, y, cascade), cascade,
                                          glm::vec2(float(x) + 0.5f, float(y) + 0.5f), bits)
                : ref::sample_shadow_pcf(map, g, plane_world(plane, x, y), ref::point(plane.normal), cascade, bits);
      return s;
    });
  });
}

}  // namespace

void continuity_ahead(const Context& ctx) {
  for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS}) (void)blend_sets(blend_scene(mode), sub_texel_bits(ctx));
}

Continuity check_continuity(const SceneRun& run, uint32_t mode) {
  const BlendScene scene = blend_scene(mode);
  const auto& [g, map, plane] = scene;
  const PlanePush push = push_of(plane);
  // The sets are computed (or waited for, where the run computes them ahead) while the kernel
  // is made and every draw renders (the device's work, mostly one core's): they read the map,
  // the uniform block, the plane and the sub-texel bits, never a GPU value, and the values are
  // judged against them only after the last draw, in the order one loop over the draws would.
  const int bits = sub_texel_bits(run.ctx);
  auto shadow_of_ahead = std::async(std::launch::async, [&] { return blend_sets(scene, bits); });
  const HarnessBindings io = free_bindings(run, Stage::fragment);
  const auto fs = compile_fragment(
      run, "blend_cascade_shadow",
      std::string(kPlaneGlsl) + "layout(std430, set = " + std::to_string(io.set) + ", binding = " + std::to_string(io.in) +
          ") readonly buffer Depths { float view_depth[]; };\n"
          "layout(location = 0) out float o;",
      "  float d = view_depth[uint(gl_FragCoord.y) * " + std::to_string(kBlendW) + "u + uint(gl_FragCoord.x)];\n"
      "  o = blend_cascade_shadow(plane_world(), plane.normal.xyz, d);");
  // The map, the uniform block, the depths' buffer and the pipeline kept from the PCF run to
  // the PCSS one (KeptScene: the same map and shader; the mode is in the uniform block).
  std::unique_lock<std::mutex> lock;
  std::unique_ptr<KeptScene> fresh;
  KeptScene& k = kept_scene(run, "blend_cascade_shadow", lock, fresh);
  k.hold(run.ctx, map, g);
  k.kernel_of(fs);
  constexpr size_t kPixels = size_t(kBlendW) * kBlendH;
  if (k.in.size() != kPixels * sizeof(float)) {
    k.fragment.reset();  // it bound the old buffer
    k.in = storage_buffer<float>(run.ctx, kPixels);
  }
  if (!k.fragment)
    k.fragment = std::make_unique<FragmentKernel>(
        run.ctx, "blend_cascade_shadow", vertex_spirv(run.compiler), fs, kBlendW, kBlendH,
        std::vector<VkFormat>{VK_FORMAT_R32_SFLOAT},
        std::vector<BufferBinding>{{0, &k.scene->ubo, true, 0}, {io.in, &k.in, false, io.set}}, k.scene->images(),
        uint32_t(sizeof push));
  // Rows in four blocks of 8: the bands of splits 0, 1, 2 and the distance fade; each swept
  // from a quarter band before its start to a quarter band past its end.
  auto sweep = [&](uint32_t x, uint32_t y, uint32_t draw) {
    const uint32_t block = y / 8;
    const double end = block < 3 ? g.cascade_splits[int(block)] : g.shadow_max_distance;
    const double w = block < 3 ? g.shadow_blend_width : g.shadow_distance_fade_width;
    const double lo = end * (1 - 1.25 * w), hi = end * (1 + 0.25 * w);
    return float(lo + (hi - lo) * (draw + (x + 0.5) / kBlendW) / kBlendDraws);
  };
  // Every draw's view depths and values, draw after draw.
  std::vector<float> depth(kBlendDraws * kPixels), value(kBlendDraws * kPixels);
  for (uint32_t draw = 0; draw < kBlendDraws; ++draw) {
    float* d = depth.data() + draw * kPixels;
    for (uint32_t y = 0; y < kBlendH; ++y)
      for (uint32_t x = 0; x < kBlendW; ++x) d[y * kBlendW + x] = sweep(x, y, draw);
    std::copy(d, d + kPixels, k.in.as<float>().begin());
    k.fragment->run(push_bytes(push));
    const auto t = k.fragment->target(0);
    std::copy(t.begin(), t.begin() + long(kPixels), value.begin() + long(draw * kPixels));
  }
  lock = {};
  const auto shadow_of_kept = shadow_of_ahead.get();
  const auto& shadow_of = *shadow_of_kept;
  const std::vector<Interval> sets = sets_on_every_core<Interval>(kBlendDraws * kPixels, 1024, [&](size_t j) {
    return ref::blend_cascade_shadow(g, depth[j], shadow_of[j % kPixels].data());
  });
  Judgement J = check_judgement(run);
  Continuity res;
  for (uint32_t draw = 0; draw < kBlendDraws; ++draw)
    for (uint32_t i = 0; i < kPixels; ++i) {
      const size_t j = draw * kPixels + i;
      const float d = depth[j], v = value[j];
      const float px = float(i % kBlendW), py = float(i / kBlendW);
      if (d >= g.shadow_max_distance) ++res.lit_checked;  // fade to fully lit, exactly (the set is {1})
      const Interval& set = sets[j];
      judge_value(J, uint64_t(draw) * kPixels + i, 0, {px, py, d}, v, set.v, set.lo, set.hi);
      if (draw == 0) continue;
      const double d0 = depth[j - kPixels], step = std::fabs(double(v) - value[j - kPixels]);
      res.largest_step = std::max(res.largest_step, step);
      const double allowed = allowed_step(g, d, d - d0);
      if (step > allowed) {
        std::ostringstream m;
        m.precision(9);
        m << "blend_cascade_shadow (" << (mode == SHADOW_MODE_PCSS ? "PCSS" : "PCF") << ") at pixel (" << i % kBlendW
          << ", " << i / kBlendW << "): view depth " << d0 << " -> " << d << " changed the shadow "
          << value[j - kPixels] << " -> " << v << ", a step of " << step << ", the ramps allow " << allowed;
        fail_property(J, m.str());
      }
    }
  run.into.merge(J);
  return res;
}

}  // namespace sc::scene
