// glsl/common/shadow.glsl's texture and fragment-stage functions in the main job's table:
// each runs the checks of suite/shadow_scene.h on its synthetic scenes and records every value
// with its allowed set (reference/shadow_sampling.h), so that the table and the results file
// list them beside the grid-domain functions, with their value count, error and verdict.
// tests/test_shadow_maps.cpp runs the same checks over more configurations, with the
// properties' wrong-change companions.
//
//   sample_shadow_pcf     4 maps x 1 and 4 cascades x radius 0-3, 256 receivers each
//   prepare_shadow_proj   two gentle planes and a steep one (clamped to 0.01), 64 x 16 pixels,
//                         all five outputs (uv, gradients, depth)
//   blocker_search        3 maps x 1 and 4 cascades x 32 and 16 taps, 512 receivers each:
//                         count and average depth
//   sample_shadow_pcss    the pixels whose value the PCSS scenes fix exactly: no blocker (1),
//                         every tap a blocker with the early-out flag (0), and beyond the
//                         penumbra of step edges at six heights (0 or 1), penumbrae clamped to
//                         one and to 64 texels included
//   blend_cascade_shadow  PCF and PCSS: every pixel's value against the previous draw's and
//                         the step the blend and fade ramps allow, and exactly 1 past the
//                         maximum distance
#include <algorithm>

#include "harness/registry.h"
#include "suite/shadow_scene.h"

namespace sc {
namespace {

using namespace scene;

std::vector<std::string> shadow_includes() { return {"common/bindings.glsl"}; }

// The statistics and the verdict of the table are the Judgement's; a Report's messages are
// for a test's failure, so only its judgement is kept.
void keep(const SceneRun& run, const Report& r) { run.into.merge(r.judgement); }

SC_REGISTER_FUNCTION({
    .function = "sample_shadow_pcf",
    .abs_floor = 1,
    .file = "common/shadow.glsl",
    .params = {{"vec3", "world_pos"}, {"vec3", "world_normal"}, {"float", "cascade"}},
    .result = "float",
    .includes = shadow_includes(),
    .domain_note = "receivers at random (u, v, depth) of a random cascade with normals facing the light, on a step "
                   "edge, a tilted plane, a random field and a floating occluder (D32 arrays, 256 texels), 1 and 4 "
                   "cascades, radius 0-3",
    .scene =
        [](const SceneRun& run) {
          for (MapKind kind : {MapKind::step_edge, MapKind::tilted_plane, MapKind::random_field, MapKind::occluder})
            for (int cascades : {1, 4})
              for (int radius = 0; radius <= 3; ++radius)
                keep(run, check_pcf(run.ctx, run.compiler, kind, cascades, radius, 256,
                                    uint32_t(101 + cascades * 4 + radius)));
        },
    .defines = {{"HIMALAYA_STAGE_FREE", "1"}},
});

SC_REGISTER_FUNCTION({
    .function = "prepare_shadow_proj",
    .file = "common/shadow.glsl",
    .params = {{"float", "pixel_x"}, {"float", "pixel_y"}, {"float", "cascade"}},
    .result = "ShadowProjData",  // [0] shadow_uv.x [1] shadow_uv.y [2] dz_du [3] dz_dv [4] ref_depth
    .includes = shadow_includes(),
    .domain_note = "fragment stage, 64 x 16 pixels of tilted planes (two gentle, one steep: gradients clamped to "
                   "+-0.01), four cascades by column, quads spanning two cascades included; components [0] "
                   "shadow_uv.x [1] shadow_uv.y [2] dz_du [3] dz_dv [4] ref_depth",
    .scene =
        [](const SceneRun& run) {
          for (const auto& plane : gradient_planes()) keep(run, check_gradients(run.ctx, run.compiler, plane));
          keep(run, check_gradients(run.ctx, run.compiler, steep_plane(), true));
        },
});

SC_REGISTER_FUNCTION({
    .function = "blocker_search",
    .abs_floor = 1,
    .file = "common/shadow.glsl",
    .params = {{"vec2", "shadow_uv"}, {"float", "ref_depth"}, {"float", "dz_du"}, {"float", "dz_dv"},
               {"float", "rotation"}, {"float", "cascade"}},
    .result = "vec2",  // [0] avg_blocker [1] num_blockers
    .includes = shadow_includes(),
    .domain_note = "receivers at random (u, v, depth, receiver-plane gradient), rotations in [-pi, pi], on the "
                   "occluder, random-field and step-edge maps, 1 and 4 cascades, 32 and 16 taps; components [0] "
                   "avg_blocker [1] num_blockers (reference value: the middle of the allowed set)",
    .scene =
        [](const SceneRun& run) {
          for (MapKind kind : {MapKind::occluder, MapKind::random_field, MapKind::step_edge})
            for (int cascades : {1, 4})
              for (uint32_t taps : {32u, 16u})
                keep(run, check_blockers(run.ctx, run.compiler, kind, cascades, taps, 512,
                                         23 + taps + uint32_t(cascades)));
        },
    .defines = {{"HIMALAYA_STAGE_FREE", "1"}},
});

// The PCSS pixels whose value is fixed exactly, judged against it; the partial pixels of a
// penumbra have no single right value (tests/test_shadow_maps.cpp checks how wide they spread).
void pcss_scenes(const SceneRun& run) {
  Report rep;
  rep.judgement.abs_floor = 1;
  uint64_t base = 0;
  auto exact = [&](const std::vector<float>& img, uint32_t x0, uint32_t x1, float expected) {
    for (uint32_t y = 0; y < kPcssH; ++y)
      for (uint32_t x = x0; x < x1; ++x)
        rep.judge(base + y * kPcssW + x, 0, {float(x), float(y), 0.0f}, img[size_t(y) * kPcssW + x], expected,
                  expected, expected);
    base += kPcssW * kPcssH;
  };
  // No texel nearer the light than the receiver: lit everywhere.
  exact(render_pcss(run.ctx, run.compiler, column_map(0, 0, 0), pcss_global(0.3f, 0)), 0, kPcssW, 1.0f);
  // A 16-texel strip at depth 0.9, a 2-texel blocker search: every tap at the strip's centre
  // is a blocker, and the early-out flag makes the result 0.
  exact(render_pcss(run.ctx, run.compiler, column_map(120, 136, 0.9f),
                    pcss_global(2.0f / kMapSize, kPcssFlagBlockerEarlyOut)),
        124, 132, 0.0f);
  // Step edges at heights whose penumbrae are 0.03, 2.6, 7.7, 38.4 and 154 texels (the first
  // and the last clamped to 1 and 64): 0 and 1 beyond the clamped penumbra + 1 texel.
  const GlobalUniformData g = pcss_global(0.3f, 0);
  const double texel = 1.0 / kMapSize;
  for (double h : {1e-4, 0.01, 0.03, 0.15, 0.6}) {
    const auto img = render_pcss(run.ctx, run.compiler, column_map(0, 128, float(kReceiver + h)), g);
    transition(img, std::clamp(h, texel, 64 * texel) / texel, &rep, base);
    base += kPcssW * kPcssH;
  }
  run.into.merge(rep.judgement);
}

SC_REGISTER_FUNCTION({
    .function = "sample_shadow_pcss",
    .abs_floor = 1,
    .file = "common/shadow.glsl",
    .params = {{"float", "pixel_x"}, {"float", "pixel_y"}, {"float", "penumbra_texels"}},
    .result = "float",
    .includes = shadow_includes(),
    .domain_note = "fragment stage, 256 x 32 pixels of a flat receiver under column maps (identity light frame): "
                   "the pixels with an exact value (no blocker: 1; all blockers with the early-out flag: 0; beyond "
                   "the clamped penumbra + 1 texel of a step edge: 0 or 1)",
    .scene = pcss_scenes,
});

SC_REGISTER_FUNCTION({
    .function = "blend_cascade_shadow",
    .abs_floor = 1,
    .file = "common/shadow.glsl",
    .params = {{"float", "pixel_x"}, {"float", "pixel_y"}, {"float", "view_depth_before"}, {"float", "view_depth"}},
    .result = "float",
    .includes = shadow_includes(),
    .domain_note = "fragment stage, 64 x 32 pixels, four cascades with different random fields, each pixel's view "
                   "depth swept over 48 draws across a split's blend band or the distance fade, PCF then PCSS: "
                   "the value against the previous draw's (the reference) +- the step the ramps allow; exactly 1 "
                   "past the maximum distance",
    .scene =
        [](const SceneRun& run) {
          for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS})
            run.into.merge(check_continuity(run.ctx, run.compiler, mode).rep.judgement);
        },
});

}  // namespace
}  // namespace sc
