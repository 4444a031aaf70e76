// The synthetic shadow scenes of glsl/common/shadow.glsl's texture and fragment-stage functions,
// shared by the main job's table (the second half of suite/shadow.cpp), the tests (tests/test_shadow.cpp (ShadowMaps))
// and the golden images (tools/golden.cpp): depth maps built here (a step edge, a tilted plane,
// a random field, an occluder floating above a receiver), uploaded as a D32 2D-array image with
// one layer per cascade and bound where bindings.glsl declares it (set 2: binding 5 with a
// GREATER_OR_EQUAL linear comparison sampler, binding 6 the same image raw through a nearest
// sampler), the GlobalUBO filled from GlobalUniformData.
//
//   check_pcf, check_blockers    compute kernels (HIMALAYA_STAGE_FREE), judged against
//                                reference/common/shadow.h's allowed sets
//   check_gradients              fragment stage (dFdx/dFdy): receiver-plane gradients of tilted
//                                planes against their analytic slopes
//   render_pcss                  fragment stage (gl_FragCoord rotation)
//   check_continuity             fragment stage: blend_cascade_shadow across every split and
//                                the distance fade, PCF and PCSS
//
// Each check takes the compiler, so that a test can hand it a mutated copy of the library, and
// how to make its kernels (KernelOf: a run's SceneRun::kernel, the shadow file where the
// judged library has it), and reports both a Report (capped messages for a test's failure) and a Judgement (every value
// with its allowed set, the statistics of the main job's table).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "harness/compile/compiler.h"
#include "harness/vulkan/context.h"
#include "harness/vulkan/fragment.h"
#include "harness/judge/judge.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/image.h"
#include "reference/common/shadow.h"
#include "suite/domains.h"

namespace sc::scene {

constexpr int kMapSize = 256;  // texels per side; a power of two, so texel centres are exact

// One orthographic light frame shared by the cascades (the renderer's CSM: one direction,
// nested boxes): x' = r.(p - c), y' = u.(p - c), d' = f.(p - c) along the light's travel;
// clip = (x' / e, y' / e, 0.5 - d' / range): Reverse-Z, nearer the light is greater.
struct LightFrame {
  glm::dvec3 centre{1.0, 2.0, -3.0};
  glm::dvec3 f, r, u;
  double range = 200;
  LightFrame();
  static double half_extent(int cascade);
  glm::mat4 matrix(int cascade) const;
  // The world position whose (u, v, depth) in `cascade` is the given one (in double; the
  // caller rounds it to float and the reference re-projects the float).
  glm::dvec3 world_of(int cascade, double su, double sv, double depth) const;
};

GlobalUniformData shadow_global(int cascades, const LightFrame& light);

enum class MapKind { step_edge, tilted_plane, random_field, occluder };
const char* name_of(MapKind k);

using domains::Lcg;

// Depths are multiples of 2^-24 or small dyadic fractions: exact in D32.
ref::Texture2DArray make_map(MapKind kind, int layers, uint32_t seed);

// The GPU side of a scene: the map as a D32 array, its two samplers, the GlobalUBO.
struct ShadowMapGpu {
  Image image;
  Sampler compare, raw;
  Buffer ubo;
  ShadowMapGpu(Context& ctx, const ref::Texture2DArray& map, const GlobalUniformData& g);
  std::vector<ImageBinding> images() const { return {{2, 5, &image, &compare}, {2, 6, &image, &raw}}; }
};

// What a check found: every value judged into `judgement` (the allowed set rounded outwards to
// floats), the first failures as messages and the worst one.
struct Report {
  size_t checked = 0, failed = 0;
  double worst = 0;
  std::string first, worst_message;
  Judgement judgement;
  // Counts a check needs to mean anything (blocker_search: receivers with blockers, taps
  // decided clear of rounding).
  size_t with_blockers = 0, unambiguous = 0;
  void fail(const std::string& message, double by);
  // One value with its allowed set [lo, hi] and reference value; returns how far outside.
  double judge(uint64_t sample, int component, const std::vector<float>& inputs, float gpu, double reference,
               double lo, double hi);
  std::string summary(const std::string& what) const;
};

std::string vec_hex(const glm::vec3& v);
std::string range_text(double lo, double hi);
double outside_by(double v, double lo, double hi);

// ---- The checks ----------------------------------------------------------------------------

// How a check makes the source of a kernel from `body` (the kernel's own declarations and
// main()); the check sets the stage. In a run, SceneRun::kernel: the shadow functions' file
// and prerequisites as the judged library places them, with the row's defines, the files
// keeping only what the body reaches (a renderer's shadow.glsl holds fragment-only functions
// beside the PCF ones). Empty: this repository's glsl/ layout, common/bindings.glsl then
// common/shadow.glsl, likewise kept to what the body reaches.
using KernelOf = std::function<ShaderSource(const std::string& name, const std::string& body)>;

// sample_shadow_pcf at n receivers at random (u, v) of a random cascade, at depths across the
// map's range, with random normals facing the light; inputs (world_pos, world_normal, cascade).
Report check_pcf(Context& ctx, Compiler& c, MapKind kind, int cascades, int radius, size_t n, uint32_t seed,
                 const KernelOf& kernel = {});

// A plane through `origin` with world steps `ax`, `ay` per pixel: world_pos = origin +
// x ax + y ay at pixel centre (x, y), computed in the shader.
struct Plane {
  glm::vec3 origin, ax, ay, normal;
  std::string name;
};
std::vector<Plane> gradient_planes();  // gentle: below the 0.01 clamp in every cascade
Plane steep_plane();                   // above the clamp in every cascade
// A plane that contains the light's direction along x, in the identity light frame of the
// PCSS scenes (see identity_light): its footprint in the map has no area (det exactly 0), so
// prepare_shadow_proj's gradient is exactly 0.
Plane edge_on_plane();
// A plane whose footprint's determinant is kThresholdDet, just above prepare_shadow_proj's
// edge-on threshold (the float 1e-12), through threshold_light(): the identity but for the v
// row's scale. Its gradient is solved (2^-9 along u), not 0.
constexpr float kThresholdDet = 1.01e-12f;
glm::mat4 threshold_light();
Plane threshold_plane();
// The fragment-shader side of a Plane: its data in push constants (a PlaneData block) and
// plane_world(), the world position at gl_FragCoord.
extern const char* const kPlaneGlsl;
struct PlanePush {
  glm::vec4 origin, ax, ay, normal;
};
PlanePush push_of(const Plane& p);
// The world position at pixel centre (x, y) as plane_world() computes it (any order, each +
// and * correctly rounded), and the derivatives dFdx / dFdy may return there: the difference
// of the quad's two columns (rows), on either row (column) of the quad (coarse or fine).
ref::IVec3 plane_world(const Plane& p, uint32_t x, uint32_t y);
void plane_derivatives(const Plane& p, uint32_t x, uint32_t y, ref::IVec3& dx_world, ref::IVec3& dy_world);
// prepare_shadow_proj over a 64 x 16 target; inputs (pixel.x, pixel.y, cascade). With
// `light_matrix` every cascade uses it (identity: edge_on_plane's frame).
Report check_gradients(Context& ctx, Compiler& c, const Plane& plane, bool expect_clamped = false,
                       const glm::mat4* light_matrix = nullptr, const KernelOf& kernel = {});

// blocker_search at n receivers; inputs (shadow_uv, ref_depth, dz_du, dz_dv, rotation, cascade).
Report check_blockers(Context& ctx, Compiler& c, MapKind kind, int cascades, uint32_t taps, size_t n, uint32_t seed,
                      const KernelOf& kernel = {});

// PCSS scenes in the simplest light frame: the identity cascade matrix (uv = world.xy * 0.5 +
// 0.5, depth = world.z), one screen pixel per texel along u (256 pixels), a flat receiver at
// depth 0.3 (receiver-plane gradient 0), normal offset 0, cascade_pcss_scale 1: the
// penumbra is (avg_blocker - 0.3) UV, clamped to [1, 64] texels.
constexpr uint32_t kPcssW = 256, kPcssH = 32;
constexpr float kReceiver = 0.3f, kFloor = 0.1f;
constexpr uint32_t kPcssFlagBlockerEarlyOut = ref::PCSS_FLAG_BLOCKER_EARLY_OUT;  // shadow.glsl's flag
GlobalUniformData pcss_global(float light_size_uv, uint32_t flags);
// A map constant along v: columns [x0, x1) hold the occluder depth, the rest the floor.
ref::Texture2DArray column_map(int x0, int x1, float occluder);
// The flat receiver at kReceiver, pixel (x, y) over texel (x, y): the default PCSS receiver.
Plane flat_receiver();
// A receiver tilted along u and v (receiver-plane gradients (2^-8, -2^-9), below the clamp)
// and the map of that same plane, each texel 2^-12 above or below it at random: every tap's
// comparison follows the receiver plane, and a wrong plane term flips some of them.
Plane tilted_receiver();
ref::Texture2DArray tilted_self_map(uint32_t seed);
std::vector<float> render_pcss(Context& ctx, Compiler& c, const ref::Texture2DArray& map, const GlobalUniformData& g,
                               const Plane& plane = flat_receiver(), const KernelOf& kernel = {});
// Every pixel of a PCSS image judged against reference/common/shadow.h's allowed set
// (blocker search, penumbra, filter, per arc of the rotation's noise), as samples
// first_sample + y * kPcssW + x; inputs (pixel.x, pixel.y); `what` names the scene.
void judge_pcss(Context& ctx, const std::vector<float>& img, const ref::Texture2DArray& map,
                const GlobalUniformData& g, const Plane& plane, Report& rep, uint64_t first_sample,
                const std::string& what);

// The transition across a step edge (occluder at columns < 128) for a penumbra of P texels:
// pixels (0 < value < 1) at most P + 1 texels from the edge (the Poisson disk lies inside the
// unit circle, and the bilinear footprint adds one texel); beyond that exactly 0 under the
// occluder and 1 beside it. Each pixel beyond is judged into `into` (when given) against its
// exact value.
struct Transition {
  double half_width = 0;  // texels from the edge to the farthest partial pixel
  size_t beyond = 0;      // partial (or wrong) pixels farther than P + 1 from the edge
  std::string first_beyond;
};
Transition transition(const std::vector<float>& img, double penumbra_texels, Report* into = nullptr,
                      uint64_t first_sample = 0);

// blend_cascade_shadow: four cascades through the identity matrix, a different random field in
// each layer, each pixel's view depth swept across every split's blend band and the distance
// fade over 48 draws. Every value is judged against its allowed set (the cascade's and the
// next cascade's PCF or PCSS sets, the blend and fade factors' sets; inputs (pixel.x,
// pixel.y, view depth)), and the step between consecutive draws against what the ramps allow
// (a failure message only: the table's statistics are the allowed sets').
constexpr uint32_t kBlendW = 64, kBlendH = 32, kBlendDraws = 48;
struct ContinuityResult {
  Report rep;
  size_t lit_checked = 0;
  double largest_step = 0;
};
ContinuityResult check_continuity(Context& ctx, Compiler& c, uint32_t mode, const KernelOf& kernel = {});

}  // namespace sc::scene
