// sample_shadow_pcss on the PCSS scenes; see suite/scenes/shadow_checks.h.
#include "suite/scenes/shadow_checks.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <memory>
#include <sstream>

#include "harness/vulkan/fragment.h"

namespace sc::scene {

std::vector<float> render_pcss(const SceneRun& run, const ref::Texture2DArray& map, const GlobalUniformData& g,
                               const Plane& plane) {
  const PlanePush push = push_of(plane);
  const auto fs = compile_fragment(run, "sample_shadow_pcss", std::string(kPlaneGlsl) + "layout(location = 0) out float o;",
                                   "  ShadowProjData proj = prepare_shadow_proj(plane_world(), plane.normal.xyz, 0);\n"
                                   "  o = sample_shadow_pcss(proj, 0);");
  // The scenes' map, uniform block and pipeline kept from one scene to the next (KeptScene):
  // every pixel of the target is drawn, after a clear, in every run.
  std::unique_lock<std::mutex> lock;
  std::unique_ptr<KeptScene> fresh;
  KeptScene& k = kept_scene(run, "sample_shadow_pcss", lock, fresh);
  k.hold(run.ctx, map, g);
  k.kernel_of(fs);
  if (!k.fragment)
    k.fragment = std::make_unique<FragmentKernel>(run.ctx, "sample_shadow_pcss", vertex_spirv(run.compiler), fs, kPcssW,
                                                  kPcssH, std::vector<VkFormat>{VK_FORMAT_R32_SFLOAT},
                                                  std::vector<BufferBinding>{{0, &k.scene->ubo, true, 0}},
                                                  k.scene->images(), uint32_t(sizeof push));
  k.fragment->run(push_bytes(push));
  const auto t = k.fragment->target(0);
  return {t.begin(), t.end()};
}

std::shared_ptr<const std::vector<Interval>> pcss_sets(int bits, const ref::Texture2DArray& map,
                                                       const GlobalUniformData& g, const Plane& plane) {
  return memo_sets<Interval>(scene_key("sample_shadow_pcss", map, g, plane, bits), [&] {
    return sets_on_every_core<Interval>(size_t(kPcssW) * kPcssH, 64, [&](size_t i) {
      const uint32_t x = uint32_t(i % kPcssW), y = uint32_t(i / kPcssW);
      return ref::sample_shadow_pcss(map, g, plane_proj(g, plane, x, y, 0), 0, glm::vec2(float(x) + 0.5f, float(y) + 0.5f),
                                     bits);
    });
  });
}

namespace {

// Every pixel judged in pixel order against its set.
void judge_pixels(const std::vector<float>& img, const std::vector<Interval>& sets, Judgement& into,
                  uint64_t first_sample) {
  for (uint32_t y = 0; y < kPcssH; ++y)
    for (uint32_t x = 0; x < kPcssW; ++x) {
      const Interval& allowed = sets[size_t(y) * kPcssW + x];
      judge_value(into, first_sample + uint64_t(y) * kPcssW + x, 0, {float(x), float(y)}, img[size_t(y) * kPcssW + x],
                  allowed.v, allowed.lo, allowed.hi);
    }
}

}  // namespace

void judge_pcss(const Context& ctx, const std::vector<float>& img, const ref::Texture2DArray& map,
                const GlobalUniformData& g, const Plane& plane, Judgement& into, uint64_t first_sample) {
  judge_pixels(img, *pcss_sets(sub_texel_bits(ctx), map, g, plane), into, first_sample);
}

void render_and_judge_pcss(const SceneRun& run, const ref::Texture2DArray& map, const GlobalUniformData& g,
                           const Plane& plane, Judgement& into, uint64_t first_sample) {
  // The sets are computed while the scene renders: they need no GPU value (the map, the
  // uniform block, the plane and the sub-texel bits are all they read), and the render's
  // pipeline creation and first draw keep one core busy and the other mostly idle. The
  // judgement is the one of the sets computed after the render: the same sets, the same pixels in
  // the same order.
  const int bits = sub_texel_bits(run.ctx);
  auto sets = std::async(std::launch::async, [&] { return pcss_sets(bits, map, g, plane); });
  const std::vector<float> img = render_pcss(run, map, g, plane);
  judge_pixels(img, *sets.get(), into, first_sample);
}

// The transition across a step edge (occluder at columns < 128) for an occluder at height h
// above the receiver: pixels (0 < value < 1) at most P + 1 texels from the edge, where P is
// the clamped penumbra (the Poisson disk lies inside the unit circle, and the bilinear
// footprint adds one texel); beyond that exactly 0 under the occluder and 1 beside it.
Transition transition(const std::vector<float>& img, double penumbra_texels, Judgement* into, uint64_t first_sample) {
  Transition t;
  for (uint32_t y = 0; y < kPcssH; ++y)
    for (uint32_t x = 0; x < kPcssW; ++x) {
      const float v = img[size_t(y) * kPcssW + x];
      const double d = std::fabs(x + 0.5 - 128.0);
      const bool partial = v > 0.0f && v < 1.0f;
      if (partial) t.half_width = std::max(t.half_width, d);
      const float expected = x < 128 ? 0.0f : 1.0f;
      const bool outside_penumbra = d > penumbra_texels + 1.0 + 1e-3;
      if (into && outside_penumbra)
        judge_value(*into, first_sample + y * kPcssW + x, 0, {float(x), float(y), float(penumbra_texels)}, v, expected,
                    expected, expected);
      if (outside_penumbra && v != expected && t.beyond++ == 0) {
        std::ostringstream m;
        m << "pixel (" << x << ", " << y << "), " << d << " texels from the edge: GPU " << v << ", expected exactly "
          << expected << " beyond the penumbra of " << penumbra_texels << " texels + 1";
        t.first_beyond = m.str();
      }
    }
  return t;
}

}  // namespace sc::scene
