// glsl/common/shadow.glsl under test: the two functions of it that need no shadow map,
// select_cascade and shadow_distance_fade (the texture and fragment-stage functions run on
// shadow maps as scene functions, below). The kernels define
// HIMALAYA_STAGE_FREE, which leaves out the fragment-only functions of the file, and read the
// GlobalUBO through bindings.glsl, filled from GlobalUniformData.
//
// select_cascade is registered once per cascade count (1 to 4), with the split distances of a
// practical split scheme (log/uniform blend, lambda ~0.75, near 0.1, shadows to 100 m) and a
// 10 % blend band; its kernel returns (cascade index, blend factor). shadow_distance_fade is
// registered with a 10 % fade band, with a hard cut (width 0) and with a negative width (also
// a hard cut).
//
// Domain: 2^20 view depths over [0, 1.25 x the maximum distance] uniformly, plus runs of
// consecutive floats on both sides of every split, every blend-band start and the maximum
// distance (the exact comparisons and the ends of the ramps).
//
// Allowed error: the cascade index comes from exact comparisons of the input with UBO floats,
// so its allowed set is the one value (reference/common/shadow.h, exact_less). The blend and fade
// factors are clamp((d - s (1 - w)) / (s w), 0, 1): three rounded + - * in the numerator
// (any order, gamma_3 times |d| + |s| (1 + |w|)), one product in the denominator, the
// 2.5-ulp division, the exact clamp. Near the start of a band the numerator cancels, and the
// allowed set is wide in ULP there (absolute error ~1e-7 relative to s).
#include <algorithm>
#include <cstring>
#include <functional>
#include <string>

#include "harness/registry/declare.h"
#include "harness/run/suite_runner.h"
#include "reference/common/shadow.h"
#include "suite/scenes/shadow_checks.h"
#include "harness/core/warnings.h"

namespace sc {
namespace {


constexpr float kMaxDistance = 100.0f;

// Splits of a practical split scheme (Zhang et al. 2006, "Parallel-Split Shadow Maps"):
// lambda-weighted blend of logarithmic and uniform splits between near 0.1 and 100, in float.
glm::vec4 practical_splits(int count) {
  glm::vec4 s(0.0f);
  const double n = 0.1, f = kMaxDistance, lambda = 0.75;
  for (int i = 1; i <= count; ++i) {
    const double t = double(i) / count;
    s[i - 1] = float(lambda * n * std::pow(f / n, t) + (1 - lambda) * (n + (f - n) * t));
  }
  s[count - 1] = kMaxDistance;
  return s;
}

GlobalUniformData shadow_global(int count, float blend_width, float fade_width) {
  GlobalUniformData g;
  std::memset(static_cast<void*>(&g), 0, sizeof g);
  g.feature_flags = FEATURE_SHADOWS;
  g.shadow_cascade_count = uint32_t(count);
  g.cascade_splits = practical_splits(count);
  // The splits past the count are not the library's to read: they hold a depth beyond the
  // whole domain (1.25 x the maximum distance), so a loop that reads one more split
  // (`i <= count`) selects a cascade that does not exist and fails, where zeros there would
  // never be below a depth and hide it.
  for (int i = count; i < int(MAX_SHADOW_CASCADES); ++i) g.cascade_splits[i] = 1000 * kMaxDistance;
  g.shadow_blend_width = blend_width;
  g.shadow_max_distance = kMaxDistance;
  g.shadow_distance_fade_width = fade_width;
  g.shadow_texel_size = 1.0f / 2048.0f;
  return g;
}

std::vector<float> depth_sweep(const GlobalUniformData& g) {
  std::vector<float> edges{g.shadow_max_distance, g.shadow_max_distance * (1.0f - g.shadow_distance_fade_width)};
  for (uint32_t i = 0; i < g.shadow_cascade_count; ++i) {
    edges.push_back(g.cascade_splits[int(i)]);
    edges.push_back(g.cascade_splits[int(i)] * (1.0f - g.shadow_blend_width));
  }
  std::vector<float> v;
  constexpr int kRun = 1024;
  for (float e : edges) {
    float up = e, down = e;
    for (int i = 0; i < kRun; ++i) {
      v.push_back(up);
      v.push_back(std::nextafter(down, 0.0f));
      up = std::nextafter(up, 1e30f);
      down = std::nextafter(down, 0.0f);
    }
  }
  const size_t n = (size_t(1) << 20) - v.size();
  const auto uniform = uniform_axis(0.0f, 1.25f * kMaxDistance, n);
  v.insert(v.end(), uniform.begin(), uniform.end());
  return v;
}

std::vector<std::byte> bytes_of(const GlobalUniformData& g) {
  std::vector<std::byte> b(sizeof g);
  std::memcpy(b.data(), &g, sizeof g);
  return b;
}

// `stored`: the cascade count the UBO holds where it is not `count` (-1: it is). The library
// clamps the count to [1, MAX_SHADOW_CASCADES], so 0 selects as 1 cascade and 7 as 4; a kernel
// that dropped the clamp selects cascade -1, or cascades past the splits, and fails.
SC_GCC12_FALSE_POSITIVES_BEGIN
FunctionUnderTest select_cascade_for(int count, int stored = -1) {
  const GlobalUniformData sweep = shadow_global(count, 0.1f, 0.1f);  // the splits the domain probes
  GlobalUniformData g = sweep;
  if (stored >= 0) g.shadow_cascade_count = uint32_t(stored);
  auto f = [g](auto d) { return ref::select_cascade(d, g); };
  const glm::vec4 s = g.cascade_splits;
  std::string note = "view_depth: 2^20 depths of [0, 125] with runs of consecutive floats at every split and band "
                     "start; " + std::to_string(count) + " cascades" +
                     (stored >= 0 ? " (the UBO holds " + std::to_string(stored) + ", which the library clamps to that)" : "") + ", splits";
  for (int i = 0; i < count; ++i) note += " " + std::to_string(s[i]);
  note += ", blend width 0.1; result (cascade, blend_factor)";
  return declare<glm::vec2(float), by_intervals>({"view_depth"}, f, {
      .function = "select_cascade",
      .abs_floor = 1.0,  // (cascade, blend): the blend factor is a [0, 1] value, absolute error near 0
      .includes = {"common/bindings.glsl"},
      .call = "sc_select_cascade(view_depth)",
      .preamble = "vec2 sc_select_cascade(float d) { float b; int c = select_cascade(d, b); return vec2(float(c), b); }",
      .domain_note = note,
      .domain = [sweep] { return Domain({scalar_factor(depth_sweep(sweep))}); },
      .bound = [g] { return std::vector<BoundData>{{0, 0, true, bytes_of(g)}}; },
      .id = stored >= 0 ? "select_cascade_count_" + std::to_string(stored) + "_as_" + std::to_string(count)
                   : "select_cascade_" + std::to_string(count) + (count == 1 ? "_cascade" : "_cascades"),
      .defines = {{"HIMALAYA_STAGE_FREE", ""}},
  });
}
SC_GCC12_FALSE_POSITIVES_END

FunctionUnderTest shadow_distance_fade_for(const std::string& id, float fade_width) {
  const GlobalUniformData g = shadow_global(4, 0.1f, fade_width);
  auto f = [g](auto d) { return ref::shadow_distance_fade(d, g); };
  return declare<float(float), by_intervals>({"view_depth"}, f, {
      .function = "shadow_distance_fade",
      .abs_floor = 1.0,  // a [0, 1] fade factor: absolute error near 0
      .includes = {"common/bindings.glsl"},
      .domain_note = "view_depth: 2^20 depths of [0, 125]; shadow_max_distance 100, fade width " +
                     std::to_string(fade_width),
      .domain = [g] { return Domain({scalar_factor(depth_sweep(g))}); },
      .bound = [g] { return std::vector<BoundData>{{0, 0, true, bytes_of(g)}}; },
      .id = id,
      .defines = {{"HIMALAYA_STAGE_FREE", ""}},
  });
}

std::vector<FunctionUnderTest> select_cascade_counts() {
  std::vector<FunctionUnderTest> out;
  for (int count = 1; count <= int(MAX_SHADOW_CASCADES); ++count) out.push_back(select_cascade_for(count));
  // Counts outside [1, MAX_SHADOW_CASCADES], which the library clamps: 0 and 7.
  out.push_back(select_cascade_for(1, 0));
  out.push_back(select_cascade_for(int(MAX_SHADOW_CASCADES), 7));
  return out;
}
SC_REGISTER_FUNCTIONS(select_cascade_counts());

SC_REGISTER_FUNCTION(shadow_distance_fade_for("shadow_distance_fade", 0.1f));
SC_REGISTER_FUNCTION(shadow_distance_fade_for("shadow_distance_fade_hard_cut", 0.0f));
// A negative width is no fade band (the `!(width > 0.0)` guard): a hard cut, not a ramp
// running backwards from 1.1 x the maximum distance.
SC_REGISTER_FUNCTION(shadow_distance_fade_for("shadow_distance_fade_negative_width", -0.1f));

}  // namespace
}  // namespace sc

// ---- The texture and fragment-stage functions, on shadow maps ------------------------------------
//
// glsl/common/shadow.glsl's texture and fragment-stage functions in the main job's table:
// each runs the checks of suite/scenes/shadow_checks.h on its synthetic scenes and records every value
// with its allowed set (reference/common/shadow.h), so that the table and the results file
// list them beside the grid-domain functions, with their value count, error and verdict.
// tests/test_shadow.cpp (ShadowMaps) runs the same checks over more configurations, with the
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
namespace sc {
namespace {

using namespace scene;

std::vector<std::string> shadow_includes() { return {"common/bindings.glsl"}; }

SC_REGISTER_FUNCTION(declare<float(glm::vec3, glm::vec3, float)>(
    {"world_pos", "world_normal", "cascade"}, scene_function([](const SceneRun& run) {
      for (MapKind kind : {MapKind::step_edge, MapKind::tilted_plane, MapKind::random_field, MapKind::occluder})
        for (int cascades : {1, 4})
          for (int radius = 0; radius <= 3; ++radius)
            check_pcf(run, kind, cascades, radius, 256, uint32_t(101 + cascades * 4 + radius));
    }), {
    .function = "sample_shadow_pcf",
    .abs_floor = 1,
    .includes = shadow_includes(),
    .domain_note = "receivers at random (u, v, depth) of a random cascade with normals facing the light, on a step "
                   "edge, a tilted plane, a random field and a floating occluder (D32 arrays, 256 texels), 1 and 4 "
                   "cascades, radius 0-3",
    .defines = {{"HIMALAYA_STAGE_FREE", "1"}},
}));

// Components [0] shadow_uv.x [1] shadow_uv.y [2] dz_du [3] dz_dv [4] ref_depth.
SC_REGISTER_FUNCTION(declare<GlslStruct<"ShadowProjData", 5>(float, float, float)>(
    {"pixel_x", "pixel_y", "cascade"}, scene_function([](const SceneRun& run) {
      for (const auto& plane : gradient_planes()) check_gradients(run, plane);
      check_gradients(run, steep_plane(), true);
      const glm::mat4 identity(1.0f), threshold = threshold_light();
      check_gradients(run, edge_on_plane(), false, &identity);
      check_gradients(run, threshold_plane(), false, &threshold);
    }), {
    .function = "prepare_shadow_proj",
    .includes = shadow_includes(),
    .domain_note = "fragment stage, 64 x 16 pixels of tilted planes (two gentle, one steep: gradients clamped to "
                   "+-0.01), four cascades by column, quads spanning two cascades included; components [0] "
                   "shadow_uv.x [1] shadow_uv.y [2] dz_du [3] dz_dv [4] ref_depth",
}));

// Components [0] avg_blocker [1] num_blockers.
SC_REGISTER_FUNCTION(declare<glm::vec2(glm::vec2, float, float, float, float, float)>(
    {"shadow_uv", "ref_depth", "dz_du", "dz_dv", "rotation", "cascade"}, scene_function([](const SceneRun& run) {
      for (MapKind kind : {MapKind::occluder, MapKind::random_field, MapKind::step_edge})
        for (int cascades : {1, 4})
          for (uint32_t taps : {32u, 16u})
            check_blockers(run, kind, cascades, taps, 512, 23 + taps + uint32_t(cascades));
      // Tap counts the library clamps to [1, 32]: 1, and 0 and 40 (read as 1 and 32).
      for (uint32_t taps : {1u, 0u, 40u})
        check_blockers(run, MapKind::step_edge, 4, taps, 512, 29 + taps);
    }), {
    .function = "blocker_search",
    .abs_floor = 1,
    .includes = shadow_includes(),
    .domain_note = "receivers at random (u, v, depth, receiver-plane gradient), rotations in [-pi, pi], on the "
                   "occluder, random-field and step-edge maps, 1 and 4 cascades, 32 and 16 taps; components [0] "
                   "avg_blocker [1] num_blockers (reference value: the middle of the allowed set)",
    .defines = {{"HIMALAYA_STAGE_FREE", "1"}},
}));

// Every pixel of each PCSS scene judged against its allowed set (render_and_judge_pcss): the blocker
// search's allowed counts and average, the penumbra they give, and the filter's taps, per arc
// of the rotation's noise.
// Each scene handed to `visit` (its name is for the reader of this list).
using PcssVisit = std::function<void(const ref::Texture2DArray& map, const GlobalUniformData& g, const Plane& plane)>;
void for_each_pcss_scene(const PcssVisit& visit) {
  auto scene = [&](const std::string&, const ref::Texture2DArray& map, const GlobalUniformData& g,
                   const Plane& plane = flat_receiver()) { visit(map, g, plane); };
  const double texel = 1.0 / kMapSize;
  // No texel nearer the light than the receiver: lit everywhere.
  scene("no occluder", column_map(0, 0, 0), pcss_global(0.3f, 0));
  // A 16-texel strip at depth 0.9 and a 2-texel blocker search: every tap at the strip's
  // centre is a blocker; with the early-out flag the result there is 0, without it the filter's.
  const auto strip = column_map(120, 136, 0.9f);
  scene("a 16-texel strip, early-out flag", strip, pcss_global(float(2 * texel), kPcssFlagBlockerEarlyOut));
  scene("a 16-texel strip", strip, pcss_global(float(2 * texel), 0));
  // Step edges at heights whose penumbrae are 0.03, 2.6, 7.7, 38.4 and 154 texels (the first
  // and the last clamped to 1 and 64).
  for (double h : {1e-4, 0.01, 0.03, 0.15, 0.6})
    scene("a step edge " + std::to_string(h) + " above the receiver", column_map(0, 128, float(kReceiver + h)),
          pcss_global(0.3f, 0));
  // A one-texel blocker search near a step edge: pixels that find no blocker (lit, although the
  // filter's footprint would reach the occluder) and pixels that find exactly one.
  scene("a step edge, a one-texel search", column_map(0, 128, float(kReceiver + 0.01)), pcss_global(float(texel), 0));
  // The receiver plane: a tilted receiver over its own plane +- 2^-12, a 4-texel search, a
  // penumbra scale of 256 (11 to 20 texels) and an elliptic disk (v scaled by 0.75): each
  // tap's comparison follows the plane's gradient at the tap, and a wrong plane term (2 x
  // 2^-9 x 20 / 256 = 3e-4 > 2^-12 at the rim) flips the outer taps.
  {
    GlobalUniformData g = pcss_global(float(4 * texel), 0);
    g.cascade_pcss_scale[0] = 256.0f;
    g.cascade_uv_scale_y[0] = 0.75f;
    scene("a tilted receiver over its own plane", tilted_self_map(91), g, tilted_receiver());
  }
  // Tap counts the library clamps (blocker taps to [1, 32], filter taps to [1, 49]), with and
  // without the early-out, on a step edge with a 4-texel search.
  const auto edge = column_map(0, 128, float(kReceiver + 0.03));
  struct Taps {
    uint32_t blocker, filter, flags;
  };
  for (const Taps t : {Taps{1, 1, kPcssFlagBlockerEarlyOut}, Taps{40, 60, kPcssFlagBlockerEarlyOut}, Taps{0, 0, 0},
                       Taps{32, 49, kPcssFlagBlockerEarlyOut}}) {
    GlobalUniformData g = pcss_global(float(4 * texel), t.flags);
    g.pcss_blocker_samples = t.blocker;
    g.pcss_pcf_samples = t.filter;
    scene("a step edge (" + std::to_string(t.blocker) + " blocker taps, " + std::to_string(t.filter) +
              " filter taps)",
          edge, g);
  }
}

void pcss_scenes(const SceneRun& run) {
  // One judgement over every scene, its samples numbered on from scene to scene.
  Judgement J = check_judgement(run);
  uint64_t base = 0;
  for_each_pcss_scene([&](const ref::Texture2DArray& map, const GlobalUniformData& g, const Plane& plane) {
    render_and_judge_pcss(run, map, g, plane, J, base);
    base += kPcssW * kPcssH;
  });
  run.into.merge(J);
}

// The scenes' sets ahead of the run (WorkAhead, harness/registry/registry.h).
void pcss_ahead(const Context& ctx) {
  const int bits = sub_texel_bits(ctx);
  for_each_pcss_scene([&](const ref::Texture2DArray& map, const GlobalUniformData& g, const Plane& plane) {
    (void)pcss_sets(bits, map, g, plane);
  });
}

SC_REGISTER_FUNCTION(declare<float(float, float, float)>(
    {"pixel_x", "pixel_y", "penumbra_texels"}, scene_function(pcss_scenes, pcss_ahead), {
    .function = "sample_shadow_pcss",
    .abs_floor = 1,
    .includes = shadow_includes(),
    .domain_note = "fragment stage, 256 x 32 pixels of 14 scenes (identity light frame): a flat receiver under "
                   "no occluder, a strip (with and without the early-out flag), step edges at six heights (one with "
                   "a one-texel search) and at clamped tap counts (1/1, 40/60, 0/0, 32/49); a tilted receiver over "
                   "its own plane +- 2^-12 (penumbra scale 256, v scale 0.75); every pixel against the set its "
                   "blocker search, penumbra and filter allow",
}));

SC_REGISTER_FUNCTION(declare<float(float, float, float, float)>(
    {"pixel_x", "pixel_y", "view_depth_before", "view_depth"}, scene_function([](const SceneRun& run) {
      for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS}) check_continuity(run, mode);
    }, continuity_ahead), {
    .function = "blend_cascade_shadow",
    .abs_floor = 1,
    .includes = shadow_includes(),
    .domain_note = "fragment stage, 64 x 32 pixels, four cascades with different random fields, each pixel's view "
                   "depth swept over 48 draws across a split's blend band or the distance fade, PCF then PCSS: "
                   "the value against the previous draw's (the reference) +- the step the ramps allow; exactly 1 "
                   "past the maximum distance",
}));

}  // namespace
}  // namespace sc
