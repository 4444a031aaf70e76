#include "imaging/shadow_images.h"

#include <cmath>
#include <cstring>

#include "harness/core/error.h"
#include "harness/registry/placement.h"
#include "harness/vulkan/fragment.h"
#include "reference/numerics/ulp.h"
#include "reference/common/noise.h"
#include "reference/common/shadow.h"
#include "suite/scenes/shadow_scene.h"

namespace sc::golden {

namespace {

using scene::kMapSize;

// The window of the map the picture shows: texels [kX0, kX0 + kSide) x [kY0, kY0 + kSide) of
// the one-cascade occluder map (layer 0: the box over texels 64-159 x 80-175 at depth 0.6, the
// bar over 100-119 x 20-235 at 0.8, the receiver at 0.4 + x 2^-12): both of the box's edges
// in each direction, the bar across it, the receiver beside them.
constexpr int kX0 = 48, kY0 = 64, kSide = 128;

// The receiver plane at screen position (px, py) (pixel centres at + 0.5): the map's own
// receiver surface (0.4 + 2^-12 per texel column, at texel centres), 16 x 2^-12 nearer the
// light, the depth bias a shadow pass applies. Without it the tilted receiver shadows itself
// wherever a tap reaches more texels along its tilt than the normal offset (1.2 texels of
// tilt) covers: PCF radius 3 with its bilinear footprint reaches 4 texels, PCSS's penumbra
// of the bar 13, and prepare_shadow_proj's receiver-plane gradient, clamped at 0.01 per UV,
// cannot follow the tilt of 0.0625 per UV.
constexpr double kBiasTexels = 16;
glm::dvec3 receiver_at(const scene::LightFrame& light, double px, double py) {
  const double tx = kX0 + px, ty = kY0 + py;
  const double depth = 0.4 + (tx - 0.5 + kBiasTexels) * 0x1p-12;
  return light.world_of(0, tx / kMapSize, ty / kMapSize, depth);
}
glm::vec3 receiver_point(const scene::LightFrame& light, int x, int y) {
  return glm::vec3(receiver_at(light, x + 0.5, y + 0.5));
}

// Distance as the suite counts a [0, 1] visibility (abs_floor 1): absolute, in ulp(1) = 2^-24,
// below 1; in ULP at 1.
double visibility_error(float gpu, double reference) {
  if (!std::isfinite(gpu)) return NAN;
  if (std::fabs(reference) < 1) return std::ceil(std::fabs(double(gpu) - reference) / ulp_of(1.0));
  return double(ulp_distance(gpu, float(reference)));
}

void add_pixel(Rendered& r, float gpu, double reference, double lo, double hi) {
  const float flo = float_down(lo), fhi = float_up(hi);
  r.gpu.push_back(gpu);
  r.reference.push_back(reference);
  r.ulp_error.push_back(visibility_error(gpu, reference));
  r.tolerance.push_back(double(ulp_distance(flo, fhi)));
  r.outside_allowed += !(gpu >= flo && gpu <= fhi);
}

// A golden image's kernels are made as its function's scene makes them: the declaration placed
// in the library `c` judges (its file, prerequisites and defines there, not paths written
// here), the shader through SceneRun::kernel (scene::compile_fragment), its own buffers at the
// library's free bindings. The image judges its pixels itself: nothing is recorded into
// `unused`, which a SceneRun must name.
struct GoldenRun {
  FunctionUnderTest f;
  Judgement unused;
  SceneRun run;
  GoldenRun(Context& ctx, Compiler& c, const std::string& id) : f(placed(id, c)), run{{c, unused, f}, ctx} {}

  static FunctionUnderTest placed(const std::string& id, const Compiler& c) {
    const FunctionUnderTest* declared = Registry::global().find(id);
    if (!declared) throw Error("golden image of " + id + ": no such function under test");
    Placement p = place(*declared, c);
    if (p.kind != Placement::judged) throw Error("golden image of " + id + ": " + p.why);
    return std::move(p.f);
  }
};

}  // namespace

Rendered shadow_pcf_image(Context& ctx, Compiler& c, int radius) {
  const scene::LightFrame light;
  GlobalUniformData g = scene::shadow_global(1, light);
  g.shadow_pcf_radius = uint32_t(radius);
  const auto map = scene::make_map(scene::MapKind::occluder, 1, 1);
  scene::ShadowMapGpu gpu_scene(ctx, map, g);
  const glm::vec3 normal = glm::vec3(glm::normalize(-light.f));  // the receiver faces the light
  // World positions from a buffer: PCF takes no derivatives, so helper invocations (which read
  // 0 from buffers on lavapipe) do not matter, and the reference gets the exact floats.
  Buffer positions = storage_buffer<float>(ctx, size_t(kSide) * kSide * 4);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const glm::vec3 p = receiver_point(light, x, y);
      float* w = &positions.as<float>()[(size_t(y) * kSide + size_t(x)) * 4];
      w[0] = p.x, w[1] = p.y, w[2] = p.z, w[3] = 0;
    }
  const GoldenRun golden(ctx, c, "sample_shadow_pcf");
  const HarnessBindings io = scene::free_bindings(golden.run, Stage::fragment);
  const auto fs = scene::compile_fragment(golden.run, "sample_shadow_pcf golden",
                                          "layout(std430, set = " + std::to_string(io.set) + ", binding = " +
                                              std::to_string(io.in) + ") readonly buffer W { vec4 wp[]; };\n"
                                              "layout(push_constant) uniform N { vec4 normal; } n;\n"
                                              "layout(location = 0) out float o;",
                                          "  uint i = uint(gl_FragCoord.y) * " + std::to_string(kSide) +
                                              "u + uint(gl_FragCoord.x);\n"
                                              "  o = sample_shadow_pcf(wp[i].xyz, n.normal.xyz, 0);");
  FragmentKernel k(ctx, "sample_shadow_pcf golden", scene::vertex_spirv(c), fs, kSide, kSide, {VK_FORMAT_R32_SFLOAT},
                   {{0, &gpu_scene.ubo, true, 0}, {io.in, &positions, false, io.set}}, gpu_scene.images(), 16);
  const glm::vec4 push(normal, 0.0f);
  k.run(push_bytes(push));
  const auto out = k.target(0);
  Rendered r;
  r.width = r.height = kSide;
  const int bits = int(ctx.limits().subTexelPrecisionBits);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const Interval a = ref::sample_shadow_pcf(map, g, receiver_point(light, x, y), normal, 0, bits);
      add_pixel(r, out[size_t(y) * kSide + size_t(x)], a.v, a.lo, a.hi);
    }
  return r;
}

Rendered shadow_pcss_image(Context& ctx, Compiler& c) {
  const scene::LightFrame light;
  GlobalUniformData g = scene::shadow_global(1, light);
  g.shadow_mode = SHADOW_MODE_PCSS;
  // A search radius of 0.03 UV (7.7 texels) and a penumbra of (blocker - receiver) / 8 UV:
  // 6.4 texels under the box, 12.8 under the bar (contact hardening shows between them).
  g.cascade_light_size_uv[0] = 0.03f;
  g.cascade_pcss_scale[0] = 0.125f;
  const auto map = scene::make_map(scene::MapKind::occluder, 1, 1);
  scene::ShadowMapGpu gpu_scene(ctx, map, g);
  // The plane in push constants, the world position computed per pixel in the shader, so that
  // prepare_shadow_proj's derivatives see a plane (helper invocations read 0 from buffers).
  const glm::dvec3 o = receiver_at(light, 0, 0);
  const scene::PlanePush push = scene::push_of({glm::vec3(o), glm::vec3(receiver_at(light, 1, 0) - o),
                                                 glm::vec3(receiver_at(light, 0, 1) - o),
                                                 glm::vec3(glm::normalize(-light.f)), "golden receiver"});
  const GoldenRun golden(ctx, c, "sample_shadow_pcss");
  const auto fs = scene::compile_fragment(
      golden.run, "sample_shadow_pcss golden",
      std::string(scene::kPlaneGlsl) +
          "layout(location = 0) out float o; layout(location = 1) out vec4 proj_out;\n"
          "layout(location = 2) out float depth_out;",
      "  ShadowProjData proj = prepare_shadow_proj(plane_world(), plane.normal.xyz, 0);\n"
      "  o = sample_shadow_pcss(proj, 0);\n"
      "  proj_out = vec4(proj.shadow_uv, proj.dz_du, proj.dz_dv); depth_out = proj.ref_depth;");
  FragmentKernel k(ctx, "sample_shadow_pcss golden", scene::vertex_spirv(c), fs, kSide, kSide,
                   {VK_FORMAT_R32_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32_SFLOAT},
                   {{0, &gpu_scene.ubo, true, 0}}, gpu_scene.images(), uint32_t(sizeof push));
  k.run(push_bytes(push));
  const auto out = k.target(0), proj = k.target(1), depth = k.target(2);
  Rendered r;
  r.width = r.height = kSide;
  const int bits = int(ctx.limits().subTexelPrecisionBits);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const size_t i = size_t(y) * kSide + size_t(x);
      // The allowed set given the ShadowProjData the GPU's prepare_shadow_proj produced here
      // (judged on its own by the shadow tests): reference/common/shadow.h's sample_shadow_pcss.
      const ref::ShadowProjInput in{{proj[4 * i], proj[4 * i + 1]}, depth[i], proj[4 * i + 2], proj[4 * i + 3]};
      const Interval a =
          ref::sample_shadow_pcss(map, g, ref::range_of(in), 0, glm::vec2(float(x) + 0.5f, float(y) + 0.5f), bits);
      add_pixel(r, out[i], a.v, a.lo, a.hi);
    }
  return r;
}

}  // namespace sc::golden
