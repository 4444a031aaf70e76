// The synthetic shadow scenes; see suite/scenes/shadow_scene.h.
#include "suite/scenes/shadow_scene.h"
#include "harness/compile/glsl_source.h"
#include "harness/compile/kernel_source.h"
#include "harness/core/parallel.h"
#include "harness/core/warnings.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>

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

namespace {

int sub_texel_bits(Context& ctx) { return int(ctx.limits().subTexelPrecisionBits); }

const std::vector<uint32_t>& vertex_spirv(Compiler& c) {
  static const auto v = c.compile({"fullscreen triangle", fullscreen_triangle_vertex_source(), Stage::vertex, {}});
  return v;
}

// The kernel of `body` (its declarations and main()) in `stage`: made by `kernel` (a run's
// SceneRun::kernel: the shadow functions' file where the judged library has it, with its
// prerequisites and the row's defines), else after glsl/'s common/bindings.glsl and
// common/shadow.glsl (compute kernels with HIMALAYA_STAGE_FREE, as the compute rows declare
// it). Either way the included files keep only what the body reaches: a renderer's shadow
// file holds its fragment-only functions (dFdx, gl_FragCoord) beside the PCF ones, and the
// whole file does not compile as compute.
ShaderSource shadow_kernel(const KernelOf& kernel, const std::string& name, const std::string& body, Stage stage) {
  ShaderSource s;
  if (kernel) {
    s = kernel(name, body);
  } else {
    s = {name, "#version 460\n#include \"common/bindings.glsl\"\n#include \"common/shadow.glsl\"\n" + body, stage, {}};
    if (stage == Stage::compute) s.defines = {{"HIMALAYA_STAGE_FREE", "1"}};
    s.roots = identifiers_of(body);
  }
  s.stage = stage;
  return s;
}

// Where a kernel's own buffers go: the lowest free bindings of set 3 in the judged library (a
// renderer may keep its pass data there).
HarnessBindings free_bindings(Compiler& c, const KernelOf& kernel, Stage stage) {
  return free_harness_bindings(c.declared_bindings(shadow_kernel(kernel, "bindings", "", stage).text));
}

std::vector<uint32_t> compile_fragment(Compiler& c, const KernelOf& kernel, const std::string& name,
                                       const std::string& decls, const std::string& body) {
  return c.compile(shadow_kernel(kernel, name, decls + "\nvoid main() {\n" + body + "\n}\n", Stage::fragment));
}

// A compute kernel over vec4 records, with the scene's UBO and shadow map bound.
std::vector<float> run_compute(Context& ctx, Compiler& c, const KernelOf& kernel, const std::string& name,
                               const std::string& body, const ShadowMapGpu& scene, const std::vector<float>& records,
                               size_t n, size_t out_per_sample) {
  const HarnessBindings io = free_bindings(c, kernel, Stage::compute);
  const std::string set = std::to_string(io.set);
  const std::string src = "layout(local_size_x = 64) in;\n"
                          "layout(std430, set = " + set + ", binding = " + std::to_string(io.in) +
                          ") readonly buffer In { vec4 q[]; };\n"
                          "layout(std430, set = " + set + ", binding = " + std::to_string(io.out) +
                          ") writeonly buffer Out { float r[]; };\n"
                          "layout(push_constant) uniform P { uint n; } p;\n"
                          "void main() { uint i = gl_GlobalInvocationID.x; if (i >= p.n) return;\n" + body + "\n}\n";
  const auto spirv = c.compile(shadow_kernel(kernel, name, src, Stage::compute));
  Buffer in = storage_buffer<float>(ctx, records.size());
  Buffer out = storage_buffer<float>(ctx, n * out_per_sample);
  std::memcpy(in.data(), records.data(), records.size() * sizeof(float));
  ComputeKernel k(ctx, name, spirv,
                  {{0, &scene.ubo, true, 0}, {io.in, &in, false, io.set}, {io.out, &out, false, io.set}}, 4, 64,
                  scene.images());
  const uint32_t count = uint32_t(n);
  k.run(n, push_bytes(count));
  const auto o = out.as<float>();
  return {o.begin(), o.begin() + long(n * out_per_sample)};
}

}  // namespace

void Report::fail(const std::string& message, double by) {
  if (failed++ < 5) first += "  " + message + "\n";
  if (by > worst || failed == 1) {
    worst = by;
    worst_message = message;
  }
}

double Report::judge(uint64_t sample, int component, const std::vector<float>& inputs, float gpu, double reference,
                     double lo, double hi) {
  ++checked;
  judgement.record_sampling_width(sample, component, inputs.data(), int(inputs.size()), gpu, reference,
                                  AllowedFloats{float_down(lo), float_up(hi), false});
  return std::isnan(gpu) ? INFINITY : outside_by(gpu, lo, hi);
}

std::string Report::summary(const std::string& what) const {
  std::ostringstream s;
  s << what << ": " << failed << " of " << checked << " values outside the allowed set\n"
    << first << (failed > 5 ? "  ...\n" : "") << "  worst: " << worst_message;
  return s.str();
}

SC_GCC12_FALSE_POSITIVES_BEGIN
std::string vec_hex(const glm::vec3& v) { return "(" + hex(v.x) + ", " + hex(v.y) + ", " + hex(v.z) + ")"; }
SC_GCC12_FALSE_POSITIVES_END
std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s.precision(9);
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}
double outside_by(double v, double lo, double hi) { return v < lo ? lo - v : v > hi ? v - hi : 0; }

// ---- sample_shadow_pcf ---------------------------------------------------------------------

// Receivers at random (u, v) of a random cascade, at depths across the map's range, with
// random normals facing the light (the normal offset moves them 1.5 texels along it).
Report check_pcf(Context& ctx, Compiler& c, MapKind kind, int cascades, int radius, size_t n, uint32_t seed,
                 const KernelOf& kernel) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(cascades, light);
  g.shadow_pcf_radius = uint32_t(radius);
  const auto map = make_map(kind, 4, seed);
  ShadowMapGpu scene(ctx, map, g);
  Lcg rng{seed * 7919u + 1};
  std::vector<float> rec;
  std::vector<glm::vec3> wp(n), nrm(n);
  std::vector<int> cas(n);
  for (size_t i = 0; i < n; ++i) {
    cas[i] = int(rng.unit() * float(cascades));
    const glm::dvec3 w = light.world_of(cas[i], rng.in(0.02f, 0.98f), rng.in(0.02f, 0.98f), rng.in(0.2f, 0.85f));
    wp[i] = glm::vec3(w);
    nrm[i] = glm::vec3(glm::normalize(-light.f + glm::dvec3(rng.in(-0.6f, 0.6f), rng.in(-0.6f, 0.6f), rng.in(-0.6f, 0.6f))));
    rec.insert(rec.end(), {wp[i].x, wp[i].y, wp[i].z, float(cas[i]), nrm[i].x, nrm[i].y, nrm[i].z, 0.0f});
  }
  const auto out = run_compute(ctx, c, kernel, "sample_shadow_pcf on a shadow map",
                               "vec4 a = q[2 * i], b = q[2 * i + 1]; r[i] = sample_shadow_pcf(a.xyz, b.xyz, int(a.w));",
                               scene, rec, n, 1);
  Report rep;
  rep.judgement.abs_floor = 1;  // a [0, 1] visibility: absolute error near 0
  const int bits = sub_texel_bits(ctx);
  for (size_t i = 0; i < n; ++i) {
    const Interval allowed = ref::sample_shadow_pcf(map, g, wp[i], nrm[i], cas[i], bits);
    const double by = rep.judge(i, 0, {wp[i].x, wp[i].y, wp[i].z, nrm[i].x, nrm[i].y, nrm[i].z, float(cas[i])}, out[i],
                                allowed.v, allowed.lo, allowed.hi);
    if (by > 0) {
      const auto p = ref::shadow_project(g, ref::point(wp[i]), ref::point(nrm[i]), cas[i]);
      std::ostringstream m;
      m.precision(9);
      m << "sample_shadow_pcf(world_pos=" << vec_hex(wp[i]) << ", world_normal=" << vec_hex(nrm[i]) << ", cascade="
        << cas[i] << ") on the " << name_of(kind) << " map, radius " << radius << ", " << cascades
        << " cascades, sample " << i << " (texel " << p[0].v * kMapSize << ", " << p[1].v * kMapSize
        << ", receiver depth " << p[2].v << "): GPU " << out[i] << " (" << hex(out[i]) << "), allowed "
        << range_text(allowed.lo, allowed.hi) << ", outside by " << by;
      rep.fail(m.str(), by);
    }
  }
  return rep;
}

// ---- prepare_shadow_proj -----------------------------------------------------------------

// A plane through `origin` with world steps `ax`, `ay` per pixel: world_pos = origin +
// x ax + y ay at pixel centre (x, y), computed in the shader. Its depth gradient in the UV of
// a cascade is analytic: project the steps through the cascade matrix (J, dz) and solve
// J^T g = dz, in double.

glm::dvec2 analytic_gradient(const glm::mat4& m, const glm::vec3& ax, const glm::vec3& ay) {
  auto project = [&](const glm::vec3& d) {
    glm::dvec3 p(0.0);
    for (int i = 0; i < 3; ++i) p[i] = double(m[0][i]) * d.x + double(m[1][i]) * d.y + double(m[2][i]) * d.z;
    return glm::dvec3(p.x * 0.5, p.y * 0.5, p.z);
  };
  const glm::dvec3 dx = project(ax), dy = project(ay);
  const double det = dx.x * dy.y - dx.y * dy.x;
  return {(dy.y * dx.z - dx.y * dy.z) / det, (dx.x * dy.z - dy.x * dx.z) / det};
}

constexpr uint32_t kGradW = 64, kGradH = 16, kCascadeColumns = 16;

// The pixel's cascade changes between columns 14 and 15, 30 and 31, 46 and 47: inside a 2x2
// quad, so those quads span two cascades.
int cascade_of_column(uint32_t x) { return std::min(int((x + 1) / kCascadeColumns), 3); }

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

Report check_gradients(Context& ctx, Compiler& c, const Plane& plane, bool expect_clamped, const glm::mat4* light_matrix,
                       const KernelOf& kernel) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(4, light);
  if (light_matrix)
    for (int i = 0; i < 4; ++i) g.cascade_view_proj[i] = *light_matrix;
  const auto map = make_map(MapKind::random_field, 4, 1);
  ShadowMapGpu scene(ctx, map, g);
  // The plane comes in push constants, not a storage buffer: lavapipe's helper invocations
  // (the lanes of a quad outside the triangle, which the derivatives need) read 0 from
  // storage buffers, so along the diagonal where it splits the full-screen triangle's clipped
  // rectangle in two, derivatives of positions read from a buffer are garbage (measured: dFdy
  // of a plane off by 0.6 world units in the quads on the diagonal). The renderer's positions
  // are interpolated inputs, which helpers do have.
  const PlanePush push = push_of(plane);
  const auto fs = compile_fragment(
      c, kernel, "prepare_shadow_proj on " + plane.name,
      std::string(kPlaneGlsl) + "layout(location = 0) out vec4 o; layout(location = 1) out float depth;",
      "  vec3 wp = plane_world();\n"
      "  int cascade = min((int(gl_FragCoord.x) + 1) / " + std::to_string(kCascadeColumns) + ", 3);\n"
      "  ShadowProjData p = prepare_shadow_proj(wp, plane.normal.xyz, cascade);\n"
      "  o = vec4(p.shadow_uv, p.dz_du, p.dz_dv); depth = p.ref_depth;");
  FragmentKernel k(ctx, "prepare_shadow_proj", vertex_spirv(c), fs, kGradW, kGradH,
                   {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32_SFLOAT}, {{0, &scene.ubo, true, 0}}, scene.images(),
                   uint32_t(sizeof push));
  k.run(push_bytes(push));
  const auto o = k.target(0), depth = k.target(1);
  auto world = [&](uint32_t x, uint32_t y) { return plane_world(plane, x, y); };
  Report rep;
  for (uint32_t y = 0; y < kGradH; ++y)
    for (uint32_t x = 0; x < kGradW; ++x) {
      const uint32_t x0 = x & ~1u;
      ref::IVec3 dxw, dyw;
      plane_derivatives(plane, x, y, dxw, dyw);
      const int cascade = cascade_of_column(x);
      const auto grad = ref::receiver_plane_gradient(g, dxw, dyw, cascade);
      // An edge-on plane (no footprint) has no slope to solve for: the function's is exactly 0.
      const glm::dvec2 exact =
          grad.zero ? glm::dvec2(0.0) : analytic_gradient(g.cascade_view_proj[cascade], plane.ax, plane.ay);
      const glm::dvec2 exact_clamped = glm::clamp(exact, glm::dvec2(-double(0.01f)), glm::dvec2(double(0.01f)));
      const float* px = &o[(size_t(y) * kGradW + x) * 4];
      const bool spans = cascade_of_column(x0) != cascade_of_column(x0 + 1);
      const Interval* comp[2] = {&grad.du, &grad.dv};
      for (int a = 0; a < 2; ++a) {
        const float v = px[2 + a];
        const std::vector<float> in{float(x), float(y), float(cascade)};
        const uint64_t sample = uint64_t(y) * kGradW + x;
        double by = 0;
        if (grad.det_ambiguous) {  // the solve's determinant may be 0: anything goes
          ++rep.checked;
          rep.judgement.record(sample, 2 + a, in.data(), 3, v, exact_clamped[a], AllowedFloats{-INFINITY, INFINITY, true});
        } else {
          // A clamped slope is exactly +-0.01 (the clamp is exact); otherwise the solve's set.
          const double lo = expect_clamped ? exact_clamped[a] : comp[a]->lo;
          const double hi = expect_clamped ? exact_clamped[a] : comp[a]->hi;
          by = rep.judge(sample, 2 + a, in, v, exact_clamped[a], lo, hi);
          // The analytic slope must itself be inside the allowed set: the set is centred on it.
          if (outside_by(exact_clamped[a], comp[a]->lo, comp[a]->hi) > 0) by = std::max(by, 1e-30);
        }
        if (by > 0) {
          std::ostringstream m;
          m.precision(9);
          m << "prepare_shadow_proj on the " << plane.name << " plane at pixel (" << x << ", " << y << "), cascade "
            << cascade << (spans ? " (its quad spans two cascades)" : "") << ": " << (a ? "dz_dv" : "dz_du") << " GPU "
            << v << " (" << hex(v) << "), analytic slope " << exact[a] << (expect_clamped ? " (clamped to 0.01)" : "")
            << ", allowed " << range_text(comp[a]->lo, comp[a]->hi) << " (" << comp[a]->hi - exact_clamped[a]
            << " either side of the slope, from derivatives of rounded positions), off the slope by "
            << v - exact_clamped[a];
          rep.fail(m.str(), by);
        }
      }
      // shadow_uv and ref_depth: the pixel's own (rounded) position through its cascade.
      const auto p = ref::shadow_project(g, world(x, y), ref::point(plane.normal), cascade);
      const float got[3] = {px[0], px[1], depth[size_t(y) * kGradW + x]};
      for (int a = 0; a < 3; ++a) {
        const Interval pa = p[a].closed();
        const double by = rep.judge(uint64_t(y) * kGradW + x, a == 2 ? 4 : a, {float(x), float(y), float(cascade)},
                                    got[a], pa.v, pa.lo, pa.hi);
        if (by > 0) {
          std::ostringstream m;
          m.precision(9);
          m << "prepare_shadow_proj on the " << plane.name << " plane at pixel (" << x << ", " << y << "), cascade "
            << cascade << ": " << (a == 0 ? "shadow_uv.x" : a == 1 ? "shadow_uv.y" : "ref_depth") << " GPU " << got[a]
            << ", allowed " << range_text(pa.lo, pa.hi) << ", outside by " << by;
          rep.fail(m.str(), by);
        }
      }
    }
  return rep;
}

// Planes given in the light's frame: steps of 0.05 world units per pixel across the light and
// a depth step along it; their slopes in cascade c scale with its half extent (5 * 2^c), so the
// gentle planes stay below the 0.01 clamp in every cascade and the steep one is above it in
// all.
std::vector<Plane> gradient_planes() {
  const LightFrame l;
  auto v = [](const glm::dvec3& d) { return glm::vec3(d); };
  const glm::vec3 origin = v(l.centre + l.r * 0.3 - l.u * 0.2), n = v(-l.f);
  return {
      {origin, v(l.r * 0.05 - l.f * 0.001), v(l.u * 0.05 + l.f * 0.0007), n, "gentle axis-aligned"},
      {origin, v(l.r * 0.04 + l.u * 0.03 + l.f * 0.0008), v(-l.r * 0.02 + l.u * 0.05 - l.f * 0.0005),
       v(glm::normalize(-l.f + l.r * 0.1)), "gentle skewed"},
  };
}
Plane edge_on_plane() {
  // Identity frame: u = x * 0.5 + 0.5, v = y * 0.5 + 0.5, depth = z. Screen x moves the
  // position along z alone (the light's direction), screen y along y: dFdx's projection has
  // no u or v part, so the determinant is exactly 0.
  return {glm::vec3(0.25f, -0.5f, 0.4f), glm::vec3(0.0f, 0.0f, 0x1p-9f), glm::vec3(0.0f, 0x1p-7f, 0.0f),
          glm::vec3(0.0f, 0.0f, 1.0f), "edge-on"};
}
glm::mat4 threshold_light() {
  glm::mat4 m(1.0f);
  m[1][1] = kThresholdDet * 0x1p22f;  // v = y * k * 0.5 + 0.5
  return m;
}
Plane threshold_plane() {
  // dFdx = (2^-10, 0, 2^-20), dFdy = (0, 2^-10, 0), exact (positions are small multiples of
  // powers of two); projected: dx = (2^-11, 0, 2^-20), dy = (0, k 2^-11, 0), det = k 2^-22 =
  // kThresholdDet, and dz_du = 2^-20 / 2^-11 = 2^-9.
  return {glm::vec3(0.0f, 0.0f, 0.4f), glm::vec3(0x1p-10f, 0.0f, 0x1p-20f), glm::vec3(0.0f, 0x1p-10f, 0.0f),
          glm::vec3(0.0f, 0.0f, 1.0f), "just above the edge-on threshold"};
}
Plane steep_plane() {
  const LightFrame l;
  return {glm::vec3(l.centre), glm::vec3(l.r * 0.05 - l.f * 0.05), glm::vec3(l.u * 0.05 + l.f * 0.05),
          glm::vec3(-l.f), "steep"};
}
// ---- blocker_search ------------------------------------------------------------------------

Report check_blockers(Context& ctx, Compiler& c, MapKind kind, int cascades, uint32_t taps, size_t n, uint32_t seed,
                      const KernelOf& kernel) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(cascades, light);
  g.pcss_blocker_samples = taps;
  const auto map = make_map(kind, 4, seed);
  ShadowMapGpu scene(ctx, map, g);
  Lcg rng{seed * 31u + 3};
  std::vector<float> rec;
  std::vector<ref::ShadowProjInput> proj(n);
  std::vector<int> cas(n);
  std::vector<float> rot(n);
  for (size_t i = 0; i < n; ++i) {
    cas[i] = int(rng.unit() * float(cascades));
    proj[i] = {{rng.in(0.05f, 0.95f), rng.in(0.05f, 0.95f)},
               kind == MapKind::occluder ? rng.in(0.39f, 0.7f) : rng.in(0.2f, 0.8f), rng.in(-0.01f, 0.01f),
               rng.in(-0.01f, 0.01f)};
    // Rotations inside [-pi, pi], where cos and sin are bounded (precision.md).
    rot[i] = rng.in(-3.1415925f, 3.1415925f);
    if (i % 4 == 3) {
      // A flat receiver at the exact depth of the texel under it: every tap into texels of
      // that depth compares equal, which `>` counts as no blocker and `>=` as one (the
      // receiver is ref_depth + 0 * ox + 0 * oy, exactly ref_depth on every driver).
      const int tx = std::min(int(proj[i].shadow_uv.x * float(kMapSize)), kMapSize - 1);
      const int ty = std::min(int(proj[i].shadow_uv.y * float(kMapSize)), kMapSize - 1);
      proj[i].ref_depth = map.fetch(tx, ty, cas[i], ref::Address::clamp_to_edge);
      proj[i].dz_du = proj[i].dz_dv = 0.0f;
    }
    rec.insert(rec.end(), {proj[i].shadow_uv.x, proj[i].shadow_uv.y, proj[i].ref_depth, proj[i].dz_du, proj[i].dz_dv,
                           rot[i], float(cas[i]), 0.0f});
  }
  const auto out = run_compute(ctx, c, kernel, "blocker_search on a shadow map",
                               "vec4 a = q[2 * i], b = q[2 * i + 1]; ShadowProjData pr;\n"
                               "pr.shadow_uv = a.xy; pr.ref_depth = a.z; pr.dz_du = a.w; pr.dz_dv = b.x;\n"
                               "float avg, num; blocker_search(pr, int(b.z), b.y, avg, num);\n"
                               "r[2 * i] = avg; r[2 * i + 1] = num;",
                               scene, rec, n, 2);
  Report rep;
  rep.judgement.abs_floor = 1;  // counts >= 1 in ULP, average depths in [0, 1] absolute
  size_t with_blockers = 0, unambiguous = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto b = ref::blocker_search(map, g, proj[i], cas[i], rot[i]);
    const float avg = out[2 * i], num = out[2 * i + 1];
    with_blockers += b.count_lo > 0;
    unambiguous += !b.ambiguous;
    // The reference values of the statistics: the middle of each allowed set (the count is
    // exact wherever no tap is decided by rounding; the average has no single float value).
    const std::vector<float> in{proj[i].shadow_uv.x, proj[i].shadow_uv.y, proj[i].ref_depth, proj[i].dz_du,
                                proj[i].dz_dv, rot[i], float(cas[i])};
    double by_n = rep.judge(i, 1, in, num, 0.5 * (b.count_lo + b.count_hi), b.count_lo, b.count_hi);
    if (num != std::floor(num)) by_n = std::max(by_n, double(std::fabs(num - std::round(num))));
    // No blocker: the average is 0 by definition of the function.
    const double by_avg = num == 0 ? rep.judge(i, 0, in, avg, 0, 0, 0)
                                   : rep.judge(i, 0, in, avg, 0.5 * (b.avg_lo + b.avg_hi), b.avg_lo, b.avg_hi);
    if (by_n > 0 || by_avg > 0) {
      std::ostringstream m;
      m.precision(9);
      m << "blocker_search(shadow_uv=(" << hex(proj[i].shadow_uv.x) << ", " << hex(proj[i].shadow_uv.y)
        << "), ref_depth=" << hex(proj[i].ref_depth) << ", dz=(" << hex(proj[i].dz_du) << ", " << hex(proj[i].dz_dv)
        << "), cascade=" << cas[i] << ", rotation=" << hex(rot[i]) << " (" << rot[i] << ")) on the " << name_of(kind)
        << " map, " << taps << " taps, sample " << i << " (texel " << proj[i].shadow_uv.x * kMapSize << ", "
        << proj[i].shadow_uv.y * kMapSize << "): GPU num_blockers " << num << ", allowed "
        << range_text(b.count_lo, b.count_hi) << "; GPU avg_blocker " << avg << ", allowed "
        << range_text(b.avg_lo, b.avg_hi) << "; off by " << std::max(by_n, by_avg);
      rep.fail(m.str(), std::max(by_n, by_avg));
    }
  }
  // The test must see blockers (and mostly unambiguous taps) to mean anything.
  rep.with_blockers = with_blockers;
  rep.unambiguous = unambiguous;
  return rep;
}

// ---- sample_shadow_pcss ------------------------------------------------------------------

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

std::vector<float> render_pcss(Context& ctx, Compiler& c, const ref::Texture2DArray& map, const GlobalUniformData& g,
                               const Plane& plane, const KernelOf& kernel) {
  ShadowMapGpu scene(ctx, map, g);
  const PlanePush push = push_of(plane);
  const auto fs = compile_fragment(c, kernel, "sample_shadow_pcss", std::string(kPlaneGlsl) + "layout(location = 0) out float o;",
                                   "  ShadowProjData proj = prepare_shadow_proj(plane_world(), plane.normal.xyz, 0);\n"
                                   "  o = sample_shadow_pcss(proj, 0);");
  FragmentKernel k(ctx, "sample_shadow_pcss", vertex_spirv(c), fs, kPcssW, kPcssH, {VK_FORMAT_R32_SFLOAT},
                   {{0, &scene.ubo, true, 0}}, scene.images(), uint32_t(sizeof push));
  k.run(push_bytes(push));
  const auto t = k.target(0);
  return {t.begin(), t.end()};
}

namespace {
// prepare_shadow_proj's allowed set at pixel (x, y) of a plane, in `cascade`.
ref::ShadowProjRange plane_proj(const GlobalUniformData& g, const Plane& plane, uint32_t x, uint32_t y, int cascade) {
  ref::IVec3 dxw, dyw;
  plane_derivatives(plane, x, y, dxw, dyw);
  return ref::prepare_shadow_proj(g, plane_world(plane, x, y), ref::point(plane.normal), dxw, dyw, cascade);
}
}  // namespace

void judge_pcss(Context& ctx, const std::vector<float>& img, const ref::Texture2DArray& map,
                const GlobalUniformData& g, const Plane& plane, Report& rep, uint64_t first_sample,
                const std::string& what) {
  const int bits = sub_texel_bits(ctx);
  // The allowed sets on every core (the reference is the cost: 49 taps of box lookups per
  // pixel), then judged in pixel order.
  std::vector<Interval> sets(size_t(kPcssW) * kPcssH);
  parallel_parts(sets.size(), 256, [&](unsigned, size_t a, size_t b) {
    for (size_t i = a; i < b; ++i) {
      const uint32_t x = uint32_t(i % kPcssW), y = uint32_t(i / kPcssW);
      sets[i] = ref::sample_shadow_pcss(map, g, plane_proj(g, plane, x, y, 0), 0,
                                        glm::vec2(float(x) + 0.5f, float(y) + 0.5f), bits);
    }
  });
  for (uint32_t y = 0; y < kPcssH; ++y)
    for (uint32_t x = 0; x < kPcssW; ++x) {
      const Interval& allowed = sets[size_t(y) * kPcssW + x];
      const float v = img[size_t(y) * kPcssW + x];
      const double by = rep.judge(first_sample + uint64_t(y) * kPcssW + x, 0, {float(x), float(y)}, v, allowed.v,
                                  allowed.lo, allowed.hi);
      if (by > 0) {
        std::ostringstream m;
        m.precision(9);
        m << "sample_shadow_pcss on " << what << ", pixel (" << x << ", " << y << "), " << g.pcss_blocker_samples
          << " blocker and " << g.pcss_pcf_samples << " filter taps, flags " << g.pcss_flags << ": GPU " << v << " ("
          << hex(v) << "), allowed " << range_text(allowed.lo, allowed.hi) << ", outside by " << by;
        rep.fail(m.str(), by);
      }
    }
}

// The transition across a step edge (occluder at columns < 128) for an occluder at height h
// above the receiver: pixels (0 < value < 1) at most P + 1 texels from the edge, where P is
// the clamped penumbra (the Poisson disk lies inside the unit circle, and the bilinear
// footprint adds one texel); beyond that exactly 0 under the occluder and 1 beside it.
Transition transition(const std::vector<float>& img, double penumbra_texels, Report* into, uint64_t first_sample) {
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
        into->judge(first_sample + y * kPcssW + x, 0, {float(x), float(y), float(penumbra_texels)}, v, expected,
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

// ---- blend_cascade_shadow, shadow_distance_fade ---------------------------------------------

// Four cascades, all through the identity matrix, with a different random field in each layer
// (so the cascades disagree, by up to 1, at every pixel), a receiver plane tilted in depth.
// Each pixel keeps its world position (and its PCSS rotation) while draw k moves its view
// depth across one split's blend band, or across the distance fade; between consecutive
// draws the result may change by at most what the ramps allow:
//   |step| <= |dd| / (split * blend_width) + |dd| / (max_distance * fade_width) + 2 eps,
// the cascades' difference being at most 1, and eps the rounding of one evaluation: the ramps
// (d - s (1 - w)) / (s w) cancel to an absolute error of gamma_3 (d + s (1 + w)) / (s w) plus
// 2.5 ULP, and the two mixes of [0, 1] values add 3 roundings of 2^-23 each.

ContinuityResult check_continuity(Context& ctx, Compiler& c, uint32_t mode, const KernelOf& kernel) {
  GlobalUniformData g = shadow_global(4, LightFrame{});
  for (int i = 0; i < 4; ++i) g.cascade_view_proj[i] = glm::mat4(1.0f);
  g.shadow_normal_offset = 0;
  g.shadow_mode = mode;
  g.cascade_light_size_uv = glm::vec4(4.0f / kMapSize);
  g.cascade_pcss_scale = glm::vec4(0.2f);
  const auto map = make_map(MapKind::random_field, 4, 77);
  ShadowMapGpu scene(ctx, map, g);
  Buffer depths = storage_buffer<float>(ctx, kBlendW * kBlendH);
  // A receiver tilted in depth along x (its receiver-plane gradient clamped to 0.01).
  const Plane plane{glm::vec3(-0.75f, -0.75f, 0.5f), glm::vec3(2.0f / 256, 0.0f, 0.0005f), glm::vec3(0.0f, 2.0f / 256, 0.0f),
                    glm::vec3(0.0f, 0.0f, 1.0f), "blend"};
  const PlanePush push = push_of(plane);
  const HarnessBindings io = free_bindings(c, kernel, Stage::fragment);
  const auto fs = compile_fragment(
      c, kernel, "blend_cascade_shadow",
      std::string(kPlaneGlsl) + "layout(std430, set = " + std::to_string(io.set) + ", binding = " + std::to_string(io.in) +
          ") readonly buffer Depths { float view_depth[]; };\n"
          "layout(location = 0) out float o;",
      "  float d = view_depth[uint(gl_FragCoord.y) * " + std::to_string(kBlendW) + "u + uint(gl_FragCoord.x)];\n"
      "  o = blend_cascade_shadow(plane_world(), plane.normal.xyz, d);");
  FragmentKernel k(ctx, "blend_cascade_shadow", vertex_spirv(c), fs, kBlendW, kBlendH, {VK_FORMAT_R32_SFLOAT},
                   {{0, &scene.ubo, true, 0}, {io.in, &depths, false, io.set}}, scene.images(), uint32_t(sizeof push));
  // Each pixel's shadow in each cascade (its position does not move between draws): the
  // allowed sets blend_cascade_shadow's reference combines per view depth.
  const int bits = sub_texel_bits(ctx);
  std::vector<std::array<Interval, 4>> shadow_of(kBlendW * kBlendH);
  parallel_parts(shadow_of.size(), 64, [&](unsigned, size_t a, size_t b) {
    for (size_t i = a; i < b; ++i) {
      const uint32_t x = uint32_t(i % kBlendW), y = uint32_t(i / kBlendW);
      for (int cascade = 0; cascade < 4; ++cascade)
        shadow_of[i][size_t(cascade)] =
            mode == SHADOW_MODE_PCSS
                ? ref::sample_shadow_pcss(map, g, plane_proj(g, plane, x, y, cascade), cascade,
                                          glm::vec2(float(x) + 0.5f, float(y) + 0.5f), bits)
                : ref::sample_shadow_pcf(map, g, plane_world(plane, x, y), ref::point(plane.normal), cascade, bits);
    }
  });
  // Rows in four blocks of 8: the bands of splits 0, 1, 2 and the distance fade; each swept
  // from a quarter band before its start to a quarter band past its end.
  auto sweep = [&](uint32_t x, uint32_t y, uint32_t draw) {
    const uint32_t block = y / 8;
    const double end = block < 3 ? g.cascade_splits[int(block)] : g.shadow_max_distance;
    const double w = block < 3 ? g.shadow_blend_width : g.shadow_distance_fade_width;
    const double lo = end * (1 - 1.25 * w), hi = end * (1 + 0.25 * w);
    return float(lo + (hi - lo) * (draw + (x + 0.5) / kBlendW) / kBlendDraws);
  };
  ContinuityResult res;
  res.rep.judgement.abs_floor = 1;  // a [0, 1] visibility: absolute error near 0
  std::vector<float> previous(kBlendW * kBlendH), prev_depth(kBlendW * kBlendH);
  const double eps = 0x1p-23;
  for (uint32_t draw = 0; draw < kBlendDraws; ++draw) {
    for (uint32_t y = 0; y < kBlendH; ++y)
      for (uint32_t x = 0; x < kBlendW; ++x) depths.as<float>()[y * kBlendW + x] = sweep(x, y, draw);
    k.run(push_bytes(push));
    const auto t = k.target(0);
    for (uint32_t i = 0; i < kBlendW * kBlendH; ++i) {
      const float d = depths.as<float>()[i], v = t[i];
      const float px = float(i % kBlendW), py = float(i / kBlendW);
      if (d >= g.shadow_max_distance) ++res.lit_checked;  // fade to fully lit, exactly (the set is {1})
      const Interval set = ref::blend_cascade_shadow(g, d, shadow_of[i].data());
      if (const double by = res.rep.judge(uint64_t(draw) * kBlendW * kBlendH + i, 0, {px, py, d}, v, set.v, set.lo,
                                          set.hi);
          by > 0) {
        std::ostringstream m;
        m.precision(9);
        m << "blend_cascade_shadow (" << (mode == SHADOW_MODE_PCSS ? "PCSS" : "PCF") << ") at pixel (" << i % kBlendW
          << ", " << i / kBlendW << "), view depth " << d << " (" << hex(d) << "): GPU " << v << " (" << hex(v)
          << "), allowed " << range_text(set.lo, set.hi) << ", outside by " << by;
        res.rep.fail(m.str(), by);
      }
      if (draw == 0) continue;
      const double d0 = prev_depth[i], dd = d - d0, step = std::fabs(double(v) - previous[i]);
      res.largest_step = std::max(res.largest_step, step);
      double allowed = 0, rounding = 0;
      for (int s = 0; s < 3; ++s) {
        const double split = g.cascade_splits[s], w = g.shadow_blend_width;
        allowed += std::fabs(dd) / (split * w);
        rounding += 3 * eps * (d + split * (1 + w)) / (split * w) + 2.5 * eps;
      }
      const double D = g.shadow_max_distance, fw = g.shadow_distance_fade_width;
      allowed += std::fabs(dd) / (D * fw);
      rounding += 3 * eps * (d + D * (1 + fw)) / (D * fw) + 2.5 * eps + 6 * eps;
      allowed += 2 * rounding;
      // The step from the previous draw's value (a failure message for the tests; the values
      // themselves were judged above).
      if (step > allowed) {
        std::ostringstream m;
        m.precision(9);
        m << "blend_cascade_shadow (" << (mode == SHADOW_MODE_PCSS ? "PCSS" : "PCF") << ") at pixel (" << i % kBlendW
          << ", " << i / kBlendW << "): view depth " << d0 << " -> " << d << " changed the shadow " << previous[i]
          << " -> " << v << ", a step of " << step << ", the ramps allow " << allowed;
        res.rep.fail(m.str(), step - allowed);
      }
    }
    std::copy(t.begin(), t.end(), previous.begin());
    std::copy(depths.as<float>().begin(), depths.as<float>().begin() + long(kBlendW * kBlendH), prev_depth.begin());
  }
  return res;
}

}  // namespace sc::scene
