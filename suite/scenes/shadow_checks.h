// The checks of glsl/common/shadow.glsl's texture and fragment-stage functions on the scenes of
// suite/scenes/shadow_scene.h, one file each, shared by the main job's table (the second half
// of suite/shadow.cpp) and the tests (tests/test_shadow.cpp, ShadowMaps):
//
//   check_pcf          shadow_pcf.cpp          compute kernels (HIMALAYA_STAGE_FREE), judged
//   check_blockers     shadow_blockers.cpp     against reference/common/shadow.h's allowed sets
//   check_gradients    shadow_gradients.cpp    fragment stage (dFdx/dFdy): receiver-plane
//                                              gradients of tilted planes against their
//                                              analytic slopes
//   render_pcss,       shadow_pcss.cpp         fragment stage (gl_FragCoord rotation)
//   judge_pcss, render_and_judge_pcss, transition
//   check_continuity   shadow_continuity.cpp   fragment stage: blend_cascade_shadow across every
//                                              split and the distance fade, PCF and PCSS
//
// Each runs with a SceneRun: the device, the compiler (a test hands it a mutated copy of the
// library), the Judgement every value is recorded into with its allowed set (the statistics
// and verdict of the table, and what a test counts), and the function as the judged library
// places it, whose kernel (SceneRun::kernel) every kernel of the check is built from.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "harness/registry/registry.h"
#include "suite/scenes/set_memo.h"
#include "suite/scenes/shadow_scene.h"

namespace sc::scene {

// The key of a shadow scene's kept sets (set_memo.h): everything its reference reads, the map,
// the uniform block (the shadow mode among it), the receiver plane and the sub-texel bits.
inline SetKey scene_key(const char* what, const ref::Texture2DArray& map, const GlobalUniformData& g, const Plane& plane,
                        int bits) {
  SetKey k(what);
  k.add(map).add(g).add(plane.origin).add(plane.ax).add(plane.ay).add(plane.normal).add(bits);
  return k;
}

// sample_shadow_pcf at n receivers at random (u, v) of a random cascade, at depths across the
// map's range, with random normals facing the light; inputs (world_pos, world_normal, cascade).
void check_pcf(const SceneRun& run, MapKind kind, int cascades, int radius, size_t n, uint32_t seed);

// Planes in the light's frame: gentle ones below the 0.01 clamp in every cascade, a steep one
// above it in all.
std::vector<Plane> gradient_planes();
Plane steep_plane();
// A plane that contains the light's direction along x, in the identity light frame of the
// PCSS scenes: its footprint in the map has no area (det exactly 0), so prepare_shadow_proj's
// gradient is exactly 0.
Plane edge_on_plane();
// A plane whose footprint's determinant is kThresholdDet, just above prepare_shadow_proj's
// edge-on threshold (the float 1e-12), through threshold_light(): the identity but for the v
// row's scale. Its gradient is solved (2^-9 along u), not 0.
constexpr float kThresholdDet = 1.01e-12f;
glm::mat4 threshold_light();
Plane threshold_plane();
// prepare_shadow_proj over a 64 x 16 target; inputs (pixel.x, pixel.y, cascade). With
// `light_matrix` every cascade uses it (identity: edge_on_plane's frame).
void check_gradients(const SceneRun& run, const Plane& plane, bool expect_clamped = false,
                     const glm::mat4* light_matrix = nullptr);

// blocker_search at n receivers; inputs (shadow_uv, ref_depth, dz_du, dz_dv, rotation, cascade).
// Returns what the check saw, which it needs to mean anything: receivers with blockers, and
// receivers whose taps are all decided clear of rounding.
struct BlockerCoverage {
  size_t with_blockers = 0, unambiguous = 0;
};
BlockerCoverage check_blockers(const SceneRun& run, MapKind kind, int cascades, uint32_t taps, size_t n,
                               uint32_t seed);

// A PCSS image of `map` under `g` (kPcssW x kPcssH, row-major).
std::vector<float> render_pcss(const SceneRun& run, const ref::Texture2DArray& map, const GlobalUniformData& g,
                               const Plane& plane = flat_receiver());
// The allowed set of every pixel of a PCSS scene (the reference is the cost: 49 taps of box
// lookups per pixel), once per process for a scene (set_memo.h): a run computes them ahead.
std::shared_ptr<const std::vector<Interval>> pcss_sets(int sub_texel_bits, const ref::Texture2DArray& map,
                                                       const GlobalUniformData& g, const Plane& plane);
// Every pixel of a PCSS image judged into `into` against reference/common/shadow.h's allowed
// set (blocker search, penumbra, filter, per arc of the rotation's noise), as samples
// first_sample + y * kPcssW + x; inputs (pixel.x, pixel.y).
void judge_pcss(const Context& ctx, const std::vector<float>& img, const ref::Texture2DArray& map,
                const GlobalUniformData& g, const Plane& plane, Judgement& into, uint64_t first_sample);
// render_pcss then judge_pcss, the allowed sets computed while the image renders.
void render_and_judge_pcss(const SceneRun& run, const ref::Texture2DArray& map, const GlobalUniformData& g,
                           const Plane& plane, Judgement& into, uint64_t first_sample);

// The transition across a step edge (occluder at columns < 128) for a penumbra of P texels:
// pixels (0 < value < 1) at most P + 1 texels from the edge (the Poisson disk lies inside the
// unit circle, and the bilinear footprint adds one texel); beyond that exactly 0 under the
// occluder and 1 beside it. Each pixel beyond is judged into `into` (when given) against its
// exact value; inputs (pixel.x, pixel.y, P).
struct Transition {
  double half_width = 0;  // texels from the edge to the farthest partial pixel
  size_t beyond = 0;      // partial (or wrong) pixels farther than P + 1 from the edge
  std::string first_beyond;
};
Transition transition(const std::vector<float>& img, double penumbra_texels, Judgement* into = nullptr,
                      uint64_t first_sample = 0);

// blend_cascade_shadow: four cascades through the identity matrix, a different random field in
// each layer, each pixel's view depth swept across every split's blend band and the distance
// fade over 48 draws. Every value is judged against its allowed set (the cascade's and the
// next cascade's PCF or PCSS sets, the blend and fade factors' sets; inputs (pixel.x,
// pixel.y, view depth)), and the step between consecutive draws against what the ramps allow
// (a property: fail_property).
constexpr uint32_t kBlendW = 64, kBlendH = 32, kBlendDraws = 48;
struct Continuity {
  size_t lit_checked = 0;  // values past the maximum distance, whose set is {1}
  double largest_step = 0;
};
Continuity check_continuity(const SceneRun& run, uint32_t mode);
// The sets of both modes, ahead of the run (WorkAhead, harness/registry/registry.h).
void continuity_ahead(const Context& ctx);

}  // namespace sc::scene
