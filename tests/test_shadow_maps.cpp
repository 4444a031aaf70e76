// glsl/common/shadow.glsl against real shadow maps: the synthetic scenes of suite/shadow_scene.h
// (a step edge, a tilted plane, a random field, an occluder floating above a receiver, as a D32
// 2D-array image bound where bindings.glsl declares it, the GlobalUBO from GlobalUniformData).
// The main job's table runs a subset of the same checks (suite/shadow_maps.cpp); here every
// configuration runs, with the properties and the wrong changes they exist to catch.
//
//   sample_shadow_pcf, blocker_search   compute kernels (HIMALAYA_STAGE_FREE), judged against
//                                       reference/shadow_sampling.h's allowed sets
//   prepare_shadow_proj                 fragment stage (dFdx/dFdy): receiver-plane gradients of
//                                       tilted planes against their analytic slopes
//   sample_shadow_pcss                  fragment stage (gl_FragCoord rotation): behaviours
//   blend_cascade_shadow                fragment stage: continuity across every split and the
//                                       distance fade, PCF and PCSS
//
// Each property has a companion test that applies the wrong change the property exists to
// catch (a one-texel shift of the PCF grid, a wrong sign in the receiver-plane solve, the
// blocker test inverted, the cascade cross-fade reversed) to a scratch copy of glsl/ and
// demands that the same check fails on a stated share of its values, printing the first
// failure it reports. tests/mutations.json applies the same four changes to the registered
// scene functions (suite/shadow_maps.cpp) and demands only that the spec judge rejects them.
#include <gtest/gtest.h>

#include <cmath>

#include "suite/shadow_scene.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

using namespace sc::scene;

class ShadowMaps : public GpuTest {};

// Every map, radius 0 to 3, 1 to 4 cascades: each GPU value inside the allowed set of
// reference/shadow_sampling.h (the tolerance is derived there: Interval projection, the
// subTexelPrecisionBits weight box, 4 x 2^-24 of hardware summation per tap, gamma_(n-1) for
// the loop's float sum and 2.5 ULP for the division by the tap count).
TEST_F(ShadowMaps, sample_shadow_pcf_lies_in_the_reference_range) {
  size_t total = 0;
  for (MapKind kind : {MapKind::step_edge, MapKind::tilted_plane, MapKind::random_field, MapKind::occluder})
    for (int cascades = 1; cascades <= 4; ++cascades)
      for (int radius = 0; radius <= 3; ++radius) {
        const Report r = check_pcf(gpu(), compiler(), kind, cascades, radius, 384, uint32_t(17 + cascades * 4 + radius));
        total += r.checked;
        EXPECT_EQ(r.failed, 0u) << r.summary("sample_shadow_pcf");
      }
  EXPECT_GT(total, 0u);
}

// The range is not so wide that it accepts a neighbour: the PCF grid shifted by one texel
// along u fails on the random field (and the failure names the sample and the miss).
TEST_F(ShadowMaps, a_one_texel_shift_of_the_pcf_grid_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "vec2 uv = p.xy + vec2(x, y) * texel;", "vec2 uv = p.xy + vec2(x + 1, y) * texel;");
  Compiler mutated(lib.root());
  for (int radius = 1; radius <= 3; ++radius) {
    const Report r = check_pcf(gpu(), mutated, MapKind::random_field, 2, radius, 384, 5);
    EXPECT_GT(r.failed, r.checked / 4) << "radius " << radius << ": a shifted PCF grid went unnoticed";
    std::printf("shifted PCF grid, radius %d: %s\n", radius, r.summary("sample_shadow_pcf").c_str());
  }
}

// Receiver-plane gradients of tilted planes against their analytic slopes, within what
// derivatives of rounded positions allow (the Interval solve of reference/shadow_sampling.h
// over the derivative boxes); shadow_uv and ref_depth against the projection. The quads that
// span two cascades (columns 14-15, 30-31, 46-47) are included: shadow.glsl differentiates the
// world position and projects the derivative through the pixel's own cascade, so the gradient
// there is that cascade's slope, not garbage and not zero (see the report).
TEST_F(ShadowMaps, prepare_shadow_proj_gradients_match_the_analytic_slopes) {
  for (const auto& plane : gradient_planes()) {
    const Report r = check_gradients(gpu(), compiler(), plane);
    EXPECT_EQ(r.failed, 0u) << r.summary("prepare_shadow_proj");
  }
}

// Slopes beyond SHADOW_MAX_RECEIVER_PLANE_GRADIENT come back as exactly +-0.01 (clamp is exact).
TEST_F(ShadowMaps, prepare_shadow_proj_clamps_gradients_at_0_01) {
  const Report r = check_gradients(gpu(), compiler(), steep_plane(), true);
  EXPECT_EQ(r.failed, 0u) << r.summary("prepare_shadow_proj");
}

// A wrong sign in the solve (the u numerator negated) fails, naming the pixel and the miss.
TEST_F(ShadowMaps, a_wrong_sign_in_the_receiver_plane_solve_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "grad = vec2(dy.y * dx.z - dx.y * dy.z,", "grad = vec2(dx.y * dy.z - dy.y * dx.z,");
  Compiler mutated(lib.root());
  const Report r = check_gradients(gpu(), mutated, gradient_planes()[0]);
  EXPECT_GT(r.failed, r.checked / 10) << "a sign error in the receiver-plane solve went unnoticed";
  std::printf("receiver-plane sign error: %s\n", r.summary("prepare_shadow_proj").c_str());
}

// The count is exact (a float integer) and equal to the reference's wherever every tap's
// verdict is clear of rounding; the average depth of the blockers within sum / n's rounding.
TEST_F(ShadowMaps, blocker_search_counts_and_averages_the_blockers) {
  for (MapKind kind : {MapKind::occluder, MapKind::random_field, MapKind::step_edge})
    for (int cascades : {1, 4})
      for (uint32_t taps : {32u, 16u}) {
        const Report r = check_blockers(gpu(), compiler(), kind, cascades, taps, 1024, 11 + taps + uint32_t(cascades));
        // The check must see blockers (and mostly unambiguous taps) to mean anything.
        EXPECT_GT(r.with_blockers, 1024u / 4) << name_of(kind) << ": too few receivers with blockers";
        EXPECT_GT(r.unambiguous, 1024u / 2) << name_of(kind) << ": too many taps decided by rounding";
        EXPECT_EQ(r.failed, 0u) << r.summary("blocker_search");
      }
}

// The blocker test inverted (`stored > receiver` turned into `stored <= receiver`) fails.
TEST_F(ShadowMaps, an_inverted_blocker_test_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "if (stored > receiver) {", "if (stored <= receiver) {");
  Compiler mutated(lib.root());
  const Report r = check_blockers(gpu(), mutated, MapKind::occluder, 4, 32, 512, 3);
  EXPECT_GT(r.failed, r.checked / 8) << "an inverted blocker test went unnoticed";
  std::printf("inverted blocker test: %s\n", r.summary("blocker_search").c_str());
}

// No texel nearer the light than the receiver: no blocker, exactly 1 (lit) everywhere.
TEST_F(ShadowMaps, sample_shadow_pcss_without_blockers_is_lit) {
  const auto img = render_pcss(gpu(), compiler(), column_map(0, 0, 0), pcss_global(0.3f, 0));
  for (size_t i = 0; i < img.size(); ++i)
    ASSERT_EQ(img[i], 1.0f) << "sample_shadow_pcss at pixel (" << i % kPcssW << ", " << i / kPcssW
                            << ") with no blocker in the map: GPU " << img[i] << ", expected exactly 1";
}

// A 16-texel occluder strip (columns 120-135) at depth 0.9, a blocker search of 2 texels and a
// penumbra clamped to 64 texels: at the strip's centre (pixels 124-131) every search tap is a
// blocker. With PCSS_FLAG_BLOCKER_EARLY_OUT the result is exactly 0; without it the 64-texel
// PCF reaches the lit floor beside the strip and the result is well above 0 -- so the flag
// is what made it 0.
TEST_F(ShadowMaps, sample_shadow_pcss_early_out_when_every_tap_is_a_blocker) {
  const auto map = column_map(120, 136, 0.9f);
  const auto with = render_pcss(gpu(), compiler(), map, pcss_global(2.0f / kMapSize, kPcssFlagBlockerEarlyOut));
  const auto without = render_pcss(gpu(), compiler(), map, pcss_global(2.0f / kMapSize, 0));
  for (uint32_t y = 0; y < kPcssH; ++y)
    for (uint32_t x = 124; x < 132; ++x) {
      const size_t i = size_t(y) * kPcssW + x;
      EXPECT_EQ(with[i], 0.0f) << "sample_shadow_pcss at pixel (" << x << ", " << y
                               << ") with every blocker tap blocked and the early-out flag: GPU " << with[i];
      EXPECT_GT(without[i], 0.5f) << "sample_shadow_pcss at pixel (" << x << ", " << y
                                  << ") without the flag: GPU " << without[i]
                                  << "; a 64-texel penumbra over a 16-texel strip is mostly lit";
    }
}

// Contact hardening: the penumbra is (avg_blocker - receiver) * cascade_pcss_scale, so the
// transition widens with the occluder's height above the receiver; below one texel it is
// clamped to one texel (heights 1e-4 and 2e-3, i.e. 0.03 and 0.5 texel, give the same image);
// above 64 texels to 64 (heights 0.4 and 0.6, 102 and 154 texels, give the same image, and the
// transition stays within 65 texels).
TEST_F(ShadowMaps, sample_shadow_pcss_penumbra_grows_with_the_blocker_distance_and_is_clamped) {
  const GlobalUniformData g = pcss_global(0.3f, 0);
  const double texel = 1.0 / kMapSize;
  double previous = -1;
  for (double h : {0.01, 0.03, 0.08, 0.15}) {  // 2.6, 7.7, 20.5, 38.4 texels
    const auto img = render_pcss(gpu(), compiler(), column_map(0, 128, float(kReceiver + h)), g);
    const double p = std::clamp(h, texel, 64 * texel) / texel;
    const auto t = transition(img, p);
    EXPECT_EQ(t.beyond, 0u) << "sample_shadow_pcss, occluder " << h << " above the receiver: " << t.first_beyond;
    // The 49 rotated taps reach at least half the disk's radius across the edge in every
    // direction (the disk's outermost points are at 0.96, spread around it).
    EXPECT_GE(t.half_width, 0.5 * p) << "sample_shadow_pcss, occluder " << h
                                     << " above the receiver: transition only " << t.half_width
                                     << " texels wide for a penumbra of " << p << " texels";
    EXPECT_GT(t.half_width, previous) << "the penumbra did not grow from the previous height to " << h;
    previous = t.half_width;
  }
  auto same_image = [&](double h1, double h2, const char* what) {
    const auto a = render_pcss(gpu(), compiler(), column_map(0, 128, float(kReceiver + h1)), g);
    const auto b = render_pcss(gpu(), compiler(), column_map(0, 128, float(kReceiver + h2)), g);
    size_t differ = 0, first = 0;
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i] != b[i] && differ++ == 0) first = i;
    EXPECT_EQ(differ, 0u) << what << ": occluder heights " << h1 << " and " << h2 << " differ at " << differ
                          << " pixels, first (" << first % kPcssW << ", " << first / kPcssW << "): " << a[first]
                          << " vs " << b[first];
    return a;
  };
  const auto low = same_image(1e-4, 2e-3, "penumbra clamped to one texel");
  const auto t_low = transition(low, 1.0);
  EXPECT_EQ(t_low.beyond, 0u) << "one-texel penumbra: " << t_low.first_beyond;
  const auto high = same_image(0.4, 0.6, "penumbra clamped to 64 texels");
  const auto t_high = transition(high, 64.0);
  EXPECT_EQ(t_high.beyond, 0u) << "64-texel penumbra: " << t_high.first_beyond;
  EXPECT_GE(t_high.half_width, 32.0) << "64-texel penumbra only " << t_high.half_width << " texels wide";
}

TEST_F(ShadowMaps, blend_cascade_shadow_is_continuous_across_every_split_and_fades_to_lit) {
  for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS}) {
    const auto r = check_continuity(gpu(), compiler(), mode);
    EXPECT_EQ(r.rep.failed, 0u) << r.rep.summary(mode == SHADOW_MODE_PCSS ? "blend_cascade_shadow (PCSS)"
                                                                          : "blend_cascade_shadow (PCF)");
    EXPECT_GT(r.lit_checked, 0u);
    // The sweep must see the cascades disagree, or continuity is not being tested.
    EXPECT_GT(r.largest_step, 0.005) << "the cascades' shadows never differed";
  }
}

// The cross-fade reversed (mix(next, this, blend)) jumps at every split and fails.
TEST_F(ShadowMaps, a_reversed_cascade_cross_fade_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "shadow = mix(shadow, shadow_next, blend);", "shadow = mix(shadow_next, shadow, blend);");
  Compiler mutated(lib.root());
  for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS}) {
    const auto r = check_continuity(gpu(), mutated, mode);
    EXPECT_GT(r.rep.failed, 0u) << "a reversed cross-fade went unnoticed";
    std::printf("reversed cross-fade: %s\n", r.rep.summary("blend_cascade_shadow").c_str());
  }
}

}  // namespace
}  // namespace sc::testing
