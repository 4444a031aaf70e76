// The synthetic shadow scenes of glsl/common/shadow.glsl's texture and fragment-stage functions,
// shared by their checks (suite/scenes/shadow_checks.h), the derived reference's tests and the
// golden images (imaging/shadow_images.cpp): depth maps built here (a step edge, a tilted
// plane, a random field, an occluder floating above a receiver), uploaded as a D32 2D-array
// image with one layer per cascade and bound where bindings.glsl declares it (set 2: binding 5
// with a GREATER_OR_EQUAL linear comparison sampler, binding 6 the same image raw through a
// nearest sampler), the GlobalUBO filled from GlobalUniformData; the receiver planes of the
// fragment-stage checks; and what every check builds its kernels and records its values with.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "harness/compile/compiler.h"
#include "harness/judge/judge.h"
#include "harness/registry/registry.h"
#include "harness/vulkan/buffer.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/context.h"
#include "harness/vulkan/fragment.h"
#include "harness/vulkan/image.h"
#include "reference/common/shadow.h"
#include "suite/scenes/generators.h"
#include "suite/scenes/scene_record.h"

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

// A plane through `origin` with world steps `ax`, `ay` per pixel: world_pos = origin +
// x ax + y ay at pixel centre (x, y), computed in the shader.
struct Plane {
  glm::vec3 origin, ax, ay, normal;
  std::string name;
};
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

// ---- What the checks share ------------------------------------------------------------------

// The kernel of `body` (its declarations and main()) in `stage`, made as the run's library
// places the function (SceneRun::kernel: its file and prerequisites, with its defines, the
// files keeping only what the body reaches: a renderer's shadow file holds its fragment-only
// functions (dFdx, gl_FragCoord) beside the PCF ones, and the whole file does not compile as
// compute).
ShaderSource shadow_kernel(const SceneRun& run, const std::string& name, const std::string& body, Stage stage);
// Where a kernel's own buffers go: the lowest free bindings of set 3 in the judged library (a
// renderer may keep its pass data there).
HarnessBindings free_bindings(const SceneRun& run, Stage stage);
// A fragment shader of `decls` and main() { body }, and the full-screen triangle before it.
std::vector<uint32_t> compile_fragment(const SceneRun& run, const std::string& name, const std::string& decls,
                                       const std::string& body);
const std::vector<uint32_t>& vertex_spirv(Compiler& c);
// A compute kernel of `body` over vec4 records q[] (n samples; `i` the sample), its results
// r[] (out_per_sample floats a sample), with the UBO `g` and the shadow map `map` bound.
// The kernel, its buffers and the map's image are kept from one call of the same `name` to the
// next on the process's shared context (KeptScene): a check's scenes differ in their map's
// texels and their records, rarely in their kernel.
std::vector<float> run_compute(const SceneRun& run, const std::string& name, const std::string& body,
                               const ref::Texture2DArray& map, const GlobalUniformData& g,
                               const std::vector<float>& records, size_t n, size_t out_per_sample);

// The GPU side of a check's scenes kept from one scene to the next (issue 30): the shadow
// map's image (re-uploaded only where the next map's bytes differ: compared whole, never by a
// hash), its samplers and uniform block, the kernel's buffers and its pipeline (made again only
// for other SPIR-V). sample_shadow_pcf's 32 scenes made and uploaded it all 32 times; the
// pipeline and its first dispatch were most of the check's time. Sound: a dispatch then reads
// exactly the words, texels, uniform bytes and records a freshly made one would, and what a
// kernel does not write of its outputs reads as NaN (a failure) in both.
struct KeptScene {
  Context* ctx = nullptr;
  std::unique_ptr<ShadowMapGpu> scene;
  std::vector<float> texels;  // what scene->image holds
  int width = 0, height = 0, layers = 0;
  std::vector<uint32_t> spirv;  // of the kernel below
  Buffer in, out;               // records and results (compute)
  std::unique_ptr<ComputeKernel> compute;
  std::unique_ptr<FragmentKernel> fragment;
  // The map and the uniform block in scene: reused where it has the map's size (the kernels
  // that bound the old one dropped otherwise).
  void hold(Context& ctx, const ref::Texture2DArray& map, const GlobalUniformData& g);
  // The kernel dropped where it is not of `words`.
  void kernel_of(const std::vector<uint32_t>& words);
};
// The kept scene of `name` (locked while `lock` lives); a fresh one, kept by nobody, where
// run.ctx is not the process's shared context (a test's own context may be destroyed, and
// another made where it was).
KeptScene& kept_scene(const SceneRun& run, const std::string& name, std::unique_lock<std::mutex>& lock,
                      std::unique_ptr<KeptScene>& fresh);
int sub_texel_bits(const Context& ctx);

// prepare_shadow_proj's allowed set at pixel (x, y) of a plane, in `cascade`.
ref::ShadowProjRange plane_proj(const GlobalUniformData& g, const Plane& plane, uint32_t x, uint32_t y, int cascade);

}  // namespace sc::scene
