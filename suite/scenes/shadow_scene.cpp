// The synthetic shadow scenes; see suite/scenes/shadow_scene.h.
#include "suite/scenes/shadow_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <span>

#include "harness/compile/glsl_source.h"
#include "harness/compile/kernel_source.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/fragment.h"

namespace sc::scene {

LightFrame::LightFrame() {
  f = glm::normalize(glm::dvec3(0.3, -1.0, 0.2));
  r = glm::normalize(glm::cross(f, glm::dvec3(0, 0, 1)));
  u = glm::cross(r, f);
}

double LightFrame::half_extent(int cascade) { return 5.0 * std::ldexp(1.0, cascade); }

glm::mat4 LightFrame::matrix(int cascade) const {
  const double e = half_extent(cascade);
  glm::dmat4 m(0.0);  // m[column][row]
  for (int j = 0; j < 3; ++j) {
    m[j][0] = r[j] / e;
    m[j][1] = u[j] / e;
    m[j][2] = -f[j] / range;
  }
  m[3][0] = -glm::dot(r, centre) / e;
  m[3][1] = -glm::dot(u, centre) / e;
  m[3][2] = 0.5 + glm::dot(f, centre) / range;
  m[3][3] = 1;
  return glm::mat4(m);
}

glm::dvec3 LightFrame::world_of(int cascade, double su, double sv, double depth) const {
  const double e = half_extent(cascade);
  return centre + r * ((2 * su - 1) * e) + u * ((2 * sv - 1) * e) + f * ((0.5 - depth) * range);
}


GlobalUniformData shadow_global(int cascades, const LightFrame& light) {
  GlobalUniformData g;
  std::memset(static_cast<void*>(&g), 0, sizeof g);
  g.feature_flags = FEATURE_SHADOWS;
  g.shadow_cascade_count = uint32_t(cascades);
  g.shadow_texel_size = 1.0f / kMapSize;
  g.shadow_normal_offset = 1.5f;
  g.shadow_max_distance = 100.0f;
  g.shadow_blend_width = 0.1f;
  g.shadow_distance_fade_width = 0.1f;
  g.shadow_pcf_radius = 1;
  g.cascade_splits = glm::vec4(6.69f, 14.88f, 32.1f, 100.0f);
  for (int c = cascades; c < 4; ++c) g.cascade_splits[c] = 100.0f;
  g.cascade_splits[cascades - 1] = 100.0f;
  for (int c = 0; c < 4; ++c) {
    g.cascade_view_proj[c] = light.matrix(c);
    g.cascade_texel_world_size[c] = float(2 * LightFrame::half_extent(c) / kMapSize);
  }
  g.shadow_mode = SHADOW_MODE_PCF;
  g.pcss_blocker_samples = 32;
  g.pcss_pcf_samples = 49;
  g.cascade_light_size_uv = glm::vec4(0.02f, 0.015f, 0.01f, 0.008f);
  g.cascade_pcss_scale = glm::vec4(1.0f);
  g.cascade_uv_scale_y = glm::vec4(1.0f, 0.8f, 1.25f, 1.0f);
  return g;
}

const char* name_of(MapKind k) {
  switch (k) {
    case MapKind::step_edge: return "step-edge";
    case MapKind::tilted_plane: return "tilted-plane";
    case MapKind::random_field: return "random-field";
    case MapKind::occluder: return "occluder";
  }
  return "?";
}

// Depths are multiples of 2^-24 or small dyadic fractions: exact in D32.
ref::Texture2DArray make_map(MapKind kind, int layers, uint32_t seed) {
  ref::Texture2DArray t{kMapSize, kMapSize, layers, std::vector<float>(size_t(kMapSize) * kMapSize * size_t(layers))};
  Lcg rng{seed};
  for (int l = 0; l < layers; ++l)
    for (int y = 0; y < kMapSize; ++y)
      for (int x = 0; x < kMapSize; ++x) {
        float& d = t.texels[(size_t(l) * kMapSize + size_t(y)) * kMapSize + size_t(x)];
        switch (kind) {
          case MapKind::step_edge:  // a slanted edge, different per layer: 0.7 above, 0.3 below
            d = (3 * x + (l + 1) * y < 2 * kMapSize + 16 * l) ? 0.7f : 0.3f;
            break;
          case MapKind::tilted_plane:
            d = 0.3f + float(x) * 0x1p-10f + float(y) * (float(l + 1) * 0x1p-12f);
            break;
          case MapKind::random_field:
            d = 0.25f + 0.5f * rng.unit();
            break;
          case MapKind::occluder: {  // receiver at 0.4 (slightly tilted), a box at 0.6, a bar at 0.8
            const bool box = x >= 64 + 8 * l && x < 160 && y >= 80 && y < 176;
            const bool bar = x >= 100 && x < 120 && y >= 20 && y < 236;
            d = bar ? 0.8f : box ? 0.6f : 0.4f + float(x) * 0x1p-12f;
            break;
          }
        }
      }
  return t;
}

ShadowMapGpu::ShadowMapGpu(Context& ctx, const ref::Texture2DArray& map, const GlobalUniformData& g)
    : image(ctx, {VK_FORMAT_D32_SFLOAT, uint32_t(map.width), uint32_t(map.height), uint32_t(map.layers), true},
            std::as_bytes(std::span(map.texels))),
      compare(ctx, {VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE, true,
                    VK_COMPARE_OP_GREATER_OR_EQUAL}),
      raw(ctx, {VK_FILTER_NEAREST}),
      ubo(uniform_buffer(ctx, sizeof(GlobalUniformData))) {
  std::memcpy(ubo.data(), &g, sizeof g);
}

const char* const kPlaneGlsl =
    "layout(push_constant) uniform PlaneData { vec4 origin, ax, ay, normal; } plane;\n"
    "vec3 plane_world() { return plane.origin.xyz + gl_FragCoord.x * plane.ax.xyz + gl_FragCoord.y * plane.ay.xyz; }\n";

PlanePush push_of(const Plane& p) {
  return {glm::vec4(p.origin, 0), glm::vec4(p.ax, 0), glm::vec4(p.ay, 0), glm::vec4(p.normal, 0)};
}

ref::IVec3 plane_world(const Plane& p, uint32_t x, uint32_t y) {
  // A zero term (an origin or step component of 0, whose product is exactly 0) adds nothing
  // and rounds nothing in any order, so it is left out of the segment: a component with one
  // nonzero term is then exact when representable, and an edge-on plane's footprint exactly 0.
  ref::IVec3 w;
  for (int i = 0; i < 3; ++i) {
    Interval sum(0.0);
    bool any = false;
    auto add = [&](const Interval& t) {
      sum = any ? sum + t : t;
      any = true;
    };
    if (p.origin[i] != 0) add(Interval(p.origin[i]));
    if (p.ax[i] != 0) add(Interval(x + 0.5) * Interval(p.ax[i]));
    if (p.ay[i] != 0) add(Interval(y + 0.5) * Interval(p.ay[i]));
    w[i] = sum.closed();
  }
  return w;
}

void plane_derivatives(const Plane& p, uint32_t x, uint32_t y, ref::IVec3& dxw, ref::IVec3& dyw) {
  // Each a correctly rounded subtraction of two rounded positions (precision.md); coarse
  // derivatives may use either row (column) of the quad, so the union over both.
  const uint32_t x0 = x & ~1u, y0 = y & ~1u;
  const ref::IVec3 w00 = plane_world(p, x0, y0), w10 = plane_world(p, x0 + 1, y0), w01 = plane_world(p, x0, y0 + 1),
                   w11 = plane_world(p, x0 + 1, y0 + 1);
  for (int i = 0; i < 3; ++i) {
    dxw[i] = ref::unite(w10[i] - w00[i], w11[i] - w01[i]);
    dyw[i] = ref::unite(w01[i] - w00[i], w11[i] - w10[i]);
  }
}

GlobalUniformData pcss_global(float light_size_uv, uint32_t flags) {
  GlobalUniformData g = shadow_global(1, LightFrame{});
  g.cascade_view_proj[0] = glm::mat4(1.0f);
  g.shadow_normal_offset = 0;
  g.shadow_mode = SHADOW_MODE_PCSS;
  g.pcss_flags = flags;
  g.cascade_light_size_uv = glm::vec4(light_size_uv);
  g.cascade_pcss_scale = glm::vec4(1.0f);
  g.cascade_uv_scale_y = glm::vec4(1.0f);
  return g;
}

// A map constant along v: columns [x0, x1) hold the occluder depth, the rest the floor.
ref::Texture2DArray column_map(int x0, int x1, float occluder) {
  ref::Texture2DArray t{kMapSize, kMapSize, 1, std::vector<float>(size_t(kMapSize) * kMapSize)};
  for (int y = 0; y < kMapSize; ++y)
    for (int x = 0; x < kMapSize; ++x) t.texels[size_t(y) * kMapSize + size_t(x)] = x >= x0 && x < x1 ? occluder : kFloor;
  return t;
}

// Pixel x at u = (x + 0.5) / 256 (the texel's centre) through the identity frame.
Plane flat_receiver() {
  return {glm::vec3(-1.0f, -1.0f, kReceiver), glm::vec3(2.0f / kPcssW, 0.0f, 0.0f), glm::vec3(0.0f, 2.0f / kMapSize, 0.0f),
          glm::vec3(0.0f, 0.0f, 1.0f), "flat"};
}

// depth = 0.5 + 2^-16 x - 2^-17 y (pixel centres), over map rows 112-143: d depth / du =
// 256 * 2^-16 = 2^-8, d depth / dv = -2^-9. Every position and step is exact in float.
constexpr float kTiltU = 0x1p-16f, kTiltV = -0x1p-17f, kTiltDepth = 0.5f, kSelfOffset = 0x1p-12f;
Plane tilted_receiver() {
  return {glm::vec3(-1.0f, -0.125f, kTiltDepth), glm::vec3(2.0f / kPcssW, 0.0f, kTiltU),
          glm::vec3(0.0f, 2.0f / kMapSize, kTiltV), glm::vec3(0.0f, 0.0f, 1.0f), "tilted"};
}
ref::Texture2DArray tilted_self_map(uint32_t seed) {
  ref::Texture2DArray t{kMapSize, kMapSize, 1, std::vector<float>(size_t(kMapSize) * kMapSize)};
  Lcg rng{seed};
  // Texel (i, j) is the receiver's plane at its centre, whose pixel centre is (i + 0.5,
  // j - 112 + 0.5), plus or minus 2^-12 (exact: multiples of 2^-18 near 0.5).
  for (int j = 0; j < kMapSize; ++j)
    for (int i = 0; i < kMapSize; ++i)
      t.texels[size_t(j) * kMapSize + size_t(i)] = kTiltDepth + float(i + 0.5) * kTiltU + float(j - 112 + 0.5) * kTiltV +
                                                   (rng.unit() < 0.5f ? kSelfOffset : -kSelfOffset);
  return t;
}

// ---- What the checks share ------------------------------------------------------------------

int sub_texel_bits(const Context& ctx) { return int(ctx.limits().subTexelPrecisionBits); }

const std::vector<uint32_t>& vertex_spirv(Compiler& c) {
  static const auto v = c.compile({"fullscreen triangle", fullscreen_triangle_vertex_source(), Stage::vertex, {}});
  return v;
}

ShaderSource shadow_kernel(const SceneRun& run, const std::string& name, const std::string& body, Stage stage) {
  ShaderSource s = run.kernel(name, body);
  s.stage = stage;
  return s;
}

HarnessBindings free_bindings(const SceneRun& run, Stage stage) {
  return free_harness_bindings(run.compiler.declared_bindings(shadow_kernel(run, "bindings", "", stage).text));
}

std::vector<uint32_t> compile_fragment(const SceneRun& run, const std::string& name, const std::string& decls,
                                       const std::string& body) {
  return run.compiler.compile(shadow_kernel(run, name, decls + "\nvoid main() {\n" + body + "\n}\n", Stage::fragment));
}

void KeptScene::hold(Context& c, const ref::Texture2DArray& map, const GlobalUniformData& g) {
  if (ctx != &c || !scene || width != map.width || height != map.height || layers != map.layers) {
    compute.reset();  // they bound the old scene's image and uniform buffer
    fragment.reset();
    spirv.clear();
    in = Buffer();
    out = Buffer();
    scene = std::make_unique<ShadowMapGpu>(c, map, g);
    ctx = &c;
    width = map.width;
    height = map.height;
    layers = map.layers;
    texels = map.texels;
    return;
  }
  // Every texel's bits compared (float == would take -0 for 0 and never match a NaN).
  if (std::memcmp(texels.data(), map.texels.data(), texels.size() * sizeof(float)) != 0) {
    scene->image.upload(std::as_bytes(std::span(map.texels)));
    texels = map.texels;
  }
  std::memcpy(scene->ubo.data(), &g, sizeof g);
}

void KeptScene::kernel_of(const std::vector<uint32_t>& words) {
  if (words == spirv) return;
  compute.reset();
  fragment.reset();
  spirv = words;
}

KeptScene& kept_scene(const SceneRun& run, const std::string& name, std::unique_lock<std::mutex>& lock,
                      std::unique_ptr<KeptScene>& fresh) {
  // Never erased while the process runs: the shared context outlives them but for its
  // clean-up at exit, whose handler was registered before this map was made (and so runs after
  // the map is destroyed). A context renewed after a hung dispatch is another address (the old
  // one is never freed): hold() then makes everything anew, the old objects skipping their
  // destruction on the poisoned context.
  static std::mutex m;
  static std::map<std::string, std::unique_ptr<KeptScene>> kept;
  if (!Context::shared_exists() || &Context::shared() != &run.ctx) {
    fresh = std::make_unique<KeptScene>();
    return *fresh;
  }
  lock = std::unique_lock<std::mutex>(m);
  auto& slot = kept[name];
  if (!slot) slot = std::make_unique<KeptScene>();
  return *slot;
}

std::vector<float> run_compute(const SceneRun& run, const std::string& name, const std::string& body,
                               const ref::Texture2DArray& map, const GlobalUniformData& g,
                               const std::vector<float>& records, size_t n, size_t out_per_sample) {
  const HarnessBindings io = free_bindings(run, Stage::compute);
  const std::string set = std::to_string(io.set);
  const std::string src = "layout(local_size_x = 64) in;\n"
                          "layout(std430, set = " + set + ", binding = " + std::to_string(io.in) +
                          ") readonly buffer In { vec4 q[]; };\n"
                          "layout(std430, set = " + set + ", binding = " + std::to_string(io.out) +
                          ") writeonly buffer Out { float r[]; };\n"
                          "layout(push_constant) uniform P { uint n; } p;\n"
                          "void main() { uint i = gl_GlobalInvocationID.x; if (i >= p.n) return;\n" + body + "\n}\n";
  const auto spirv = run.compiler.compile(shadow_kernel(run, name, src, Stage::compute));
  std::unique_lock<std::mutex> lock;
  std::unique_ptr<KeptScene> fresh;
  KeptScene& k = kept_scene(run, name, lock, fresh);
  k.hold(run.ctx, map, g);
  k.kernel_of(spirv);
  const size_t results = n * out_per_sample;
  if (k.in.size() != records.size() * sizeof(float) || k.out.size() != results * sizeof(float)) {
    k.compute.reset();  // it bound the old buffers
    k.in = storage_buffer<float>(run.ctx, records.size());
    k.out = storage_buffer<float>(run.ctx, results);
  }
  std::memcpy(k.in.data(), records.data(), records.size() * sizeof(float));
  const auto o = k.out.as<float>();
  std::fill(o.begin(), o.end(), std::numeric_limits<float>::quiet_NaN());
  if (!k.compute)
    k.compute = std::make_unique<ComputeKernel>(
        run.ctx, name, spirv,
        std::vector<BufferBinding>{{0, &k.scene->ubo, true, 0}, {io.in, &k.in, false, io.set}, {io.out, &k.out, false, io.set}},
        4, 64, k.scene->images());
  const uint32_t count = uint32_t(n);
  k.compute->run(n, push_bytes(count));
  return {o.begin(), o.begin() + long(results)};
}

// prepare_shadow_proj's allowed set at pixel (x, y) of a plane, in `cascade`.
ref::ShadowProjRange plane_proj(const GlobalUniformData& g, const Plane& plane, uint32_t x, uint32_t y, int cascade) {
  ref::IVec3 dxw, dyw;
  plane_derivatives(plane, x, y, dxw, dyw);
  return ref::prepare_shadow_proj(g, plane_world(plane, x, y), ref::point(plane.normal), dxw, dyw, cascade);
}

}  // namespace sc::scene
