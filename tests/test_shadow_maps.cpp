// glsl/common/shadow.glsl against real shadow maps: synthetic depth maps built here (a step
// edge, a tilted plane, a random field, an occluder floating above a receiver), uploaded as a
// D32 2D-array image with one layer per cascade and bound where bindings.glsl declares it
// (set 2: binding 5 with a GREATER_OR_EQUAL linear comparison sampler, binding 6 the same
// image raw through a nearest sampler), the GlobalUBO filled from GlobalUniformData.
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
// demands that the same check fails, printing the first failure it reports. The mutation
// machinery of tests/mutations.json cannot express these: it runs registered functions,
// whose generated compute kernels bind no images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "harness/fragment.h"
#include "harness/kernel.h"
#include "harness/texture.h"
#include "reference/shadow_sampling.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

constexpr int kMapSize = 256;  // texels per side; a power of two, so texel centres are exact

// ---- Scene: cascades, maps ---------------------------------------------------------------

// One orthographic light frame shared by the cascades (the renderer's CSM: one direction,
// nested boxes): x' = r.(p - c), y' = u.(p - c), d' = f.(p - c) along the light's travel;
// clip = (x' / e, y' / e, 0.5 - d' / range): Reverse-Z, nearer the light is greater.
struct LightFrame {
  glm::dvec3 centre{1.0, 2.0, -3.0};
  glm::dvec3 f, r, u;
  double range = 200;
  LightFrame() {
    f = glm::normalize(glm::dvec3(0.3, -1.0, 0.2));
    r = glm::normalize(glm::cross(f, glm::dvec3(0, 0, 1)));
    u = glm::cross(r, f);
  }
  static double half_extent(int cascade) { return 5.0 * std::ldexp(1.0, cascade); }
  glm::mat4 matrix(int cascade) const {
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
  // The world position whose (u, v, depth) in `cascade` is the given one (in double; the
  // test rounds it to float and the reference re-projects the float).
  glm::dvec3 world_of(int cascade, double su, double sv, double depth) const {
    const double e = half_extent(cascade);
    return centre + r * ((2 * su - 1) * e) + u * ((2 * sv - 1) * e) + f * ((0.5 - depth) * range);
  }
};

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

enum class MapKind { step_edge, tilted_plane, random_field, occluder };
const char* name_of(MapKind k) {
  switch (k) {
    case MapKind::step_edge: return "step-edge";
    case MapKind::tilted_plane: return "tilted-plane";
    case MapKind::random_field: return "random-field";
    case MapKind::occluder: return "occluder";
  }
  return "?";
}

struct Lcg {
  uint32_t s;
  float unit() {  // [0, 1), exactly representable
    s = s * 1664525u + 1013904223u;
    return float(s >> 8) * 0x1p-24f;
  }
  float in(float lo, float hi) { return lo + (hi - lo) * unit(); }
};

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

// The GPU side of a scene: the map as a D32 array, its two samplers, the GlobalUBO.
struct ShadowMapGpu {
  Image image;
  Sampler compare, raw;
  Buffer ubo;
  ShadowMapGpu(const ref::Texture2DArray& map, const GlobalUniformData& g)
      : image(gpu(), {VK_FORMAT_D32_SFLOAT, uint32_t(map.width), uint32_t(map.height), uint32_t(map.layers), true},
              std::as_bytes(std::span(map.texels))),
        compare(gpu(), {VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE,
                        true, VK_COMPARE_OP_GREATER_OR_EQUAL}),
        raw(gpu(), {VK_FILTER_NEAREST}),
        ubo(uniform_buffer(gpu(), sizeof(GlobalUniformData))) {
    std::memcpy(ubo.data(), &g, sizeof g);
  }
  std::vector<ImageBinding> images() const { return {{2, 5, &image, &compare}, {2, 6, &image, &raw}}; }
};

int sub_texel_bits() { return int(gpu().limits().subTexelPrecisionBits); }

// Failures, capped: the first few messages, the count, the worst miss.
struct Report {
  size_t checked = 0, failed = 0;
  double worst = 0;
  std::string first, worst_message;
  void fail(const std::string& message, double by) {
    if (failed++ < 5) first += "  " + message + "\n";
    if (by > worst || failed == 1) {
      worst = by;
      worst_message = message;
    }
  }
  std::string summary(const std::string& what) const {
    std::ostringstream s;
    s << what << ": " << failed << " of " << checked << " values outside the allowed set\n"
      << first << (failed > 5 ? "  ...\n" : "") << "  worst: " << worst_message;
    return s.str();
  }
};

std::string vec_hex(const glm::vec3& v) {
  return "(" + hex(v.x) + ", " + hex(v.y) + ", " + hex(v.z) + ")";
}
std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s.precision(9);
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}
double outside_by(double v, double lo, double hi) { return v < lo ? lo - v : v > hi ? v - hi : 0; }

// A compute kernel over vec4 records, with the scene's UBO and shadow map bound.
std::vector<float> run_compute(Compiler& c, const std::string& name, const std::string& body, const ShadowMapGpu& scene,
                               const std::vector<float>& records, size_t n, size_t out_per_sample) {
  const std::string src = "#version 460\n#define HIMALAYA_STAGE_FREE\n#include \"common/bindings.glsl\"\n"
                          "#include \"common/shadow.glsl\"\nlayout(local_size_x = 64) in;\n"
                          "layout(std430, set = 3, binding = 0) readonly buffer In { vec4 q[]; };\n"
                          "layout(std430, set = 3, binding = 1) writeonly buffer Out { float r[]; };\n"
                          "layout(push_constant) uniform P { uint n; } p;\n"
                          "void main() { uint i = gl_GlobalInvocationID.x; if (i >= p.n) return;\n" + body + "\n}\n";
  const auto spirv = c.compile({name, src, Stage::compute, {}});
  Buffer in = storage_buffer<float>(gpu(), records.size());
  Buffer out = storage_buffer<float>(gpu(), n * out_per_sample);
  std::memcpy(in.data(), records.data(), records.size() * sizeof(float));
  ComputeKernel k(gpu(), name, spirv, {{0, &scene.ubo, true, 0}, {0, &in, false, 3}, {1, &out, false, 3}}, 4, 64,
                  scene.images());
  const uint32_t count = uint32_t(n);
  k.run(n, push_bytes(count));
  const auto o = out.as<float>();
  return {o.begin(), o.begin() + long(n * out_per_sample)};
}

const std::vector<uint32_t>& vertex_spirv() {
  static const auto v = compiler().compile({"fullscreen triangle", fullscreen_triangle_vertex_source(), Stage::vertex, {}});
  return v;
}

std::string fragment_source(const std::string& decls, const std::string& body) {
  return "#version 460\n#include \"common/bindings.glsl\"\n#include \"common/shadow.glsl\"\n" + decls +
         "\nvoid main() {\n" + body + "\n}\n";
}

// ---- sample_shadow_pcf ---------------------------------------------------------------------

// Receivers at random (u, v) of a random cascade, at depths across the map's range, with
// random normals facing the light (the normal offset moves them 1.5 texels along it).
Report check_pcf(Compiler& c, MapKind kind, int cascades, int radius, size_t n, uint32_t seed) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(cascades, light);
  g.shadow_pcf_radius = uint32_t(radius);
  const auto map = make_map(kind, 4, seed);
  ShadowMapGpu scene(map, g);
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
  const auto out = run_compute(c, "sample_shadow_pcf on a shadow map",
                               "vec4 a = q[2 * i], b = q[2 * i + 1]; r[i] = sample_shadow_pcf(a.xyz, b.xyz, int(a.w));",
                               scene, rec, n, 1);
  Report rep;
  const int bits = sub_texel_bits();
  for (size_t i = 0; i < n; ++i) {
    ++rep.checked;
    const Interval allowed = ref::sample_shadow_pcf(map, g, wp[i], nrm[i], cas[i], bits);
    const double by = outside_by(out[i], allowed.lo, allowed.hi);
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
        const Report r = check_pcf(compiler(), kind, cascades, radius, 384, uint32_t(17 + cascades * 4 + radius));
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
    const Report r = check_pcf(mutated, MapKind::random_field, 2, radius, 384, 5);
    EXPECT_GT(r.failed, r.checked / 4) << "radius " << radius << ": a shifted PCF grid went unnoticed";
    std::printf("shifted PCF grid, radius %d: %s\n", radius, r.summary("sample_shadow_pcf").c_str());
  }
}

// ---- prepare_shadow_proj -----------------------------------------------------------------

// A plane through `origin` with world steps `ax`, `ay` per pixel: world_pos = origin +
// x ax + y ay at pixel centre (x, y), computed in the shader. Its depth gradient in the UV of
// a cascade is analytic: project the steps through the cascade matrix (J, dz) and solve
// J^T g = dz, in double.
struct Plane {
  glm::vec3 origin, ax, ay, normal;
  std::string name;
};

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

Report check_gradients(Compiler& c, const Plane& plane, bool expect_clamped = false) {
  const LightFrame light;
  const GlobalUniformData g = shadow_global(4, light);
  const auto map = make_map(MapKind::random_field, 4, 1);
  ShadowMapGpu scene(map, g);
  // The plane comes in push constants, not a storage buffer: lavapipe's helper invocations
  // (the lanes of a quad outside the triangle, which the derivatives need) read 0 from
  // storage buffers, so along the diagonal where it splits the full-screen triangle's clipped
  // rectangle in two, derivatives of positions read from a buffer are garbage (measured: dFdy
  // of a plane off by 0.6 world units in the quads on the diagonal). The renderer's positions
  // are interpolated inputs, which helpers do have.
  struct PlanePush {
    glm::vec4 origin, ax, ay, normal;
  } push{glm::vec4(plane.origin, 0), glm::vec4(plane.ax, 0), glm::vec4(plane.ay, 0), glm::vec4(plane.normal, 0)};
  const std::string src = fragment_source(
      "layout(push_constant) uniform PlaneData { vec4 origin, ax, ay, normal; } plane;\n"
      "layout(location = 0) out vec4 o; layout(location = 1) out float depth;",
      "  vec3 wp = plane.origin.xyz + gl_FragCoord.x * plane.ax.xyz + gl_FragCoord.y * plane.ay.xyz;\n"
      "  int cascade = min((int(gl_FragCoord.x) + 1) / " + std::to_string(kCascadeColumns) + ", 3);\n"
      "  ShadowProjData p = prepare_shadow_proj(wp, plane.normal.xyz, cascade);\n"
      "  o = vec4(p.shadow_uv, p.dz_du, p.dz_dv); depth = p.ref_depth;");
  const auto fs = c.compile({"prepare_shadow_proj on " + plane.name, src, Stage::fragment, {}});
  FragmentKernel k(gpu(), "prepare_shadow_proj", vertex_spirv(), fs, kGradW, kGradH,
                   {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32_SFLOAT}, {{0, &scene.ubo, true, 0}}, scene.images(),
                   uint32_t(sizeof push));
  k.run(push_bytes(push));
  const auto o = k.target(0), depth = k.target(1);
  // The world position of pixel (x, y) as the shader computes it: a polynomial segment of the
  // Interval scalar (any order, each + and * correctly rounded).
  auto world = [&](uint32_t x, uint32_t y) {
    ref::IVec3 w;
    for (int i = 0; i < 3; ++i)
      w[i] = (Interval(plane.origin[i]) + Interval(x + 0.5) * Interval(plane.ax[i]) + Interval(y + 0.5) * Interval(plane.ay[i]))
                 .closed();
    return w;
  };
  auto unite = [](const Interval& a, const Interval& b) {
    return Interval::range(std::min(a.lo, b.lo), std::max(a.hi, b.hi), a.v);
  };
  Report rep;
  for (uint32_t y = 0; y < kGradH; ++y)
    for (uint32_t x = 0; x < kGradW; ++x) {
      // dFdx / dFdy: the difference of the quad's two columns (rows), each a correctly rounded
      // subtraction of two rounded positions (precision.md); coarse derivatives may use either
      // row (column) of the quad, so the allowed derivative is the union over both.
      const uint32_t x0 = x & ~1u, y0 = y & ~1u;
      ref::IVec3 dxw, dyw;
      for (int i = 0; i < 3; ++i) {
        dxw[i] = unite((world(x0 + 1, y0)[i] - world(x0, y0)[i]).closed(),
                       (world(x0 + 1, y0 + 1)[i] - world(x0, y0 + 1)[i]).closed());
        dyw[i] = unite((world(x0, y0 + 1)[i] - world(x0, y0)[i]).closed(),
                       (world(x0 + 1, y0 + 1)[i] - world(x0 + 1, y0)[i]).closed());
      }
      const int cascade = cascade_of_column(x);
      const auto grad = ref::receiver_plane_gradient(g, dxw, dyw, cascade);
      const glm::dvec2 exact = analytic_gradient(g.cascade_view_proj[cascade], plane.ax, plane.ay);
      const glm::dvec2 exact_clamped = glm::clamp(exact, glm::dvec2(-double(0.01f)), glm::dvec2(double(0.01f)));
      const float* px = &o[(size_t(y) * kGradW + x) * 4];
      const bool spans = cascade_of_column(x0) != cascade_of_column(x0 + 1);
      const Interval* comp[2] = {&grad.du, &grad.dv};
      for (int a = 0; a < 2; ++a) {
        ++rep.checked;
        const float v = px[2 + a];
        double by = grad.det_ambiguous ? 0 : outside_by(v, comp[a]->lo, comp[a]->hi);
        // The analytic slope must itself be inside the allowed set: the set is centred on it.
        if (!grad.det_ambiguous && outside_by(exact_clamped[a], comp[a]->lo, comp[a]->hi) > 0) by = std::max(by, 1e-30);
        if (expect_clamped && std::fabs(v) != 0.01f) by = std::max(by, double(std::fabs(std::fabs(v) - 0.01f)));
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
        ++rep.checked;
        const Interval pa = p[a].closed();
        const double by = outside_by(got[a], pa.lo, pa.hi);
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
Plane steep_plane() {
  const LightFrame l;
  return {glm::vec3(l.centre), glm::vec3(l.r * 0.05 - l.f * 0.05), glm::vec3(l.u * 0.05 + l.f * 0.05),
          glm::vec3(-l.f), "steep"};
}

// Receiver-plane gradients of tilted planes against their analytic slopes, within what
// derivatives of rounded positions allow (the Interval solve of reference/shadow_sampling.h
// over the derivative boxes); shadow_uv and ref_depth against the projection. The quads that
// span two cascades (columns 14-15, 30-31, 46-47) are included: shadow.glsl differentiates the
// world position and projects the derivative through the pixel's own cascade, so the gradient
// there is that cascade's slope, not garbage and not zero (see the report).
TEST_F(ShadowMaps, prepare_shadow_proj_gradients_match_the_analytic_slopes) {
  for (const auto& plane : gradient_planes()) {
    const Report r = check_gradients(compiler(), plane);
    EXPECT_EQ(r.failed, 0u) << r.summary("prepare_shadow_proj");
  }
}

// Slopes beyond SHADOW_MAX_RECEIVER_PLANE_GRADIENT come back as exactly +-0.01 (clamp is exact).
TEST_F(ShadowMaps, prepare_shadow_proj_clamps_gradients_at_0_01) {
  const Report r = check_gradients(compiler(), steep_plane(), true);
  EXPECT_EQ(r.failed, 0u) << r.summary("prepare_shadow_proj");
}

// A wrong sign in the solve (the u numerator negated) fails, naming the pixel and the miss.
TEST_F(ShadowMaps, a_wrong_sign_in_the_receiver_plane_solve_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "grad = vec2(dy.y * dx.z - dx.y * dy.z,", "grad = vec2(dx.y * dy.z - dy.y * dx.z,");
  Compiler mutated(lib.root());
  const Report r = check_gradients(mutated, gradient_planes()[0]);
  EXPECT_GT(r.failed, r.checked / 10) << "a sign error in the receiver-plane solve went unnoticed";
  std::printf("receiver-plane sign error: %s\n", r.summary("prepare_shadow_proj").c_str());
}

// ---- blocker_search ------------------------------------------------------------------------

Report check_blockers(Compiler& c, MapKind kind, int cascades, uint32_t taps, size_t n, uint32_t seed) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(cascades, light);
  g.pcss_blocker_samples = taps;
  const auto map = make_map(kind, 4, seed);
  ShadowMapGpu scene(map, g);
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
    rec.insert(rec.end(), {proj[i].shadow_uv.x, proj[i].shadow_uv.y, proj[i].ref_depth, proj[i].dz_du, proj[i].dz_dv,
                           rot[i], float(cas[i]), 0.0f});
  }
  const auto out = run_compute(c, "blocker_search on a shadow map",
                               "vec4 a = q[2 * i], b = q[2 * i + 1]; ShadowProjData pr;\n"
                               "pr.shadow_uv = a.xy; pr.ref_depth = a.z; pr.dz_du = a.w; pr.dz_dv = b.x;\n"
                               "float avg, num; blocker_search(pr, int(b.z), b.y, avg, num);\n"
                               "r[2 * i] = avg; r[2 * i + 1] = num;",
                               scene, rec, n, 2);
  Report rep;
  size_t with_blockers = 0, unambiguous = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto b = ref::blocker_search(map, g, proj[i], cas[i], rot[i]);
    const float avg = out[2 * i], num = out[2 * i + 1];
    with_blockers += b.count_lo > 0;
    unambiguous += !b.ambiguous;
    rep.checked += 2;
    const double by_n = outside_by(num, b.count_lo, b.count_hi);
    const double by_avg = num == 0 ? (avg == 0 ? 0 : std::fabs(avg)) : outside_by(avg, b.avg_lo, b.avg_hi);
    if (by_n > 0 || by_avg > 0 || num != std::floor(num)) {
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
  EXPECT_GT(with_blockers, n / 4) << name_of(kind) << ": too few receivers with blockers";
  EXPECT_GT(unambiguous, n / 2) << name_of(kind) << ": too many taps decided by rounding";
  return rep;
}

// The count is exact (a float integer) and equal to the reference's wherever every tap's
// verdict is clear of rounding; the average depth of the blockers within sum / n's rounding.
TEST_F(ShadowMaps, blocker_search_counts_and_averages_the_blockers) {
  for (MapKind kind : {MapKind::occluder, MapKind::random_field, MapKind::step_edge})
    for (int cascades : {1, 4})
      for (uint32_t taps : {32u, 16u}) {
        const Report r = check_blockers(compiler(), kind, cascades, taps, 1024, 11 + taps + uint32_t(cascades));
        EXPECT_EQ(r.failed, 0u) << r.summary("blocker_search");
      }
}

// The blocker test inverted (`stored > receiver` turned into `stored <= receiver`) fails.
TEST_F(ShadowMaps, an_inverted_blocker_test_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "if (stored > receiver) {", "if (stored <= receiver) {");
  Compiler mutated(lib.root());
  const Report r = check_blockers(mutated, MapKind::occluder, 4, 32, 512, 3);
  EXPECT_GT(r.failed, r.checked / 8) << "an inverted blocker test went unnoticed";
  std::printf("inverted blocker test: %s\n", r.summary("blocker_search").c_str());
}

// ---- sample_shadow_pcss ------------------------------------------------------------------

// PCSS scenes in the simplest light frame: the identity cascade matrix (uv = world.xy * 0.5 +
// 0.5, depth = world.z), one screen pixel per texel along u (256 pixels), a flat receiver at
// depth 0.3 (receiver-plane gradient 0), normal offset 0, cascade_pcss_scale 1: the
// penumbra is (avg_blocker - 0.3) UV, clamped to [1, 64] texels.
constexpr uint32_t kPcssW = 256, kPcssH = 32;
constexpr float kReceiver = 0.3f, kFloor = 0.1f;
constexpr uint32_t kPcssFlagBlockerEarlyOut = 1u << 0;  // PCSS_FLAG_BLOCKER_EARLY_OUT of shadow.glsl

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

std::vector<float> render_pcss(const ref::Texture2DArray& map, const GlobalUniformData& g) {
  ShadowMapGpu scene(map, g);
  const std::string src = fragment_source(
      "layout(location = 0) out float o;",
      "  vec3 wp = vec3(gl_FragCoord.x * (2.0 / " + std::to_string(kPcssW) + ".0) - 1.0, gl_FragCoord.y * (2.0 / " +
          std::to_string(kMapSize) + ".0) - 1.0, " + std::to_string(kReceiver) + ");\n"
          "  ShadowProjData proj = prepare_shadow_proj(wp, vec3(0.0, 0.0, 1.0), 0);\n"
          "  o = sample_shadow_pcss(proj, 0);");
  const auto fs = compiler().compile({"sample_shadow_pcss", src, Stage::fragment, {}});
  FragmentKernel k(gpu(), "sample_shadow_pcss", vertex_spirv(), fs, kPcssW, kPcssH, {VK_FORMAT_R32_SFLOAT},
                   {{0, &scene.ubo, true, 0}}, scene.images());
  k.run();
  const auto t = k.target(0);
  return {t.begin(), t.end()};
}

// No texel nearer the light than the receiver: no blocker, exactly 1 (lit) everywhere.
TEST_F(ShadowMaps, sample_shadow_pcss_without_blockers_is_lit) {
  const auto img = render_pcss(column_map(0, 0, 0), pcss_global(0.3f, 0));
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
  const auto with = render_pcss(map, pcss_global(2.0f / kMapSize, kPcssFlagBlockerEarlyOut));
  const auto without = render_pcss(map, pcss_global(2.0f / kMapSize, 0));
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

// The transition across a step edge (occluder at columns < 128) for an occluder at height h
// above the receiver: pixels (0 < value < 1) at most P + 1 texels from the edge, where P is
// the clamped penumbra (the Poisson disk lies inside the unit circle, and the bilinear
// footprint adds one texel); beyond that exactly 0 under the occluder and 1 beside it.
struct Transition {
  double half_width = 0;  // texels from the edge to the farthest partial pixel
  size_t beyond = 0;      // partial (or wrong) pixels farther than P + 1 from the edge
  std::string first_beyond;
};
Transition transition(const std::vector<float>& img, double penumbra_texels) {
  Transition t;
  for (uint32_t y = 0; y < kPcssH; ++y)
    for (uint32_t x = 0; x < kPcssW; ++x) {
      const float v = img[size_t(y) * kPcssW + x];
      const double d = std::fabs(x + 0.5 - 128.0);
      const bool partial = v > 0.0f && v < 1.0f;
      if (partial) t.half_width = std::max(t.half_width, d);
      const float expected = x < 128 ? 0.0f : 1.0f;
      if (d > penumbra_texels + 1.0 + 1e-3 && v != expected && t.beyond++ == 0) {
        std::ostringstream m;
        m << "pixel (" << x << ", " << y << "), " << d << " texels from the edge: GPU " << v << ", expected exactly "
          << expected << " beyond the penumbra of " << penumbra_texels << " texels + 1";
        t.first_beyond = m.str();
      }
    }
  return t;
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
    const auto img = render_pcss(column_map(0, 128, float(kReceiver + h)), g);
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
    const auto a = render_pcss(column_map(0, 128, float(kReceiver + h1)), g);
    const auto b = render_pcss(column_map(0, 128, float(kReceiver + h2)), g);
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
constexpr uint32_t kBlendW = 64, kBlendH = 32, kBlendDraws = 48;

struct ContinuityResult {
  Report rep;
  size_t lit_checked = 0;
  double largest_step = 0;
};

ContinuityResult check_continuity(Compiler& c, uint32_t mode) {
  GlobalUniformData g = shadow_global(4, LightFrame{});
  for (int i = 0; i < 4; ++i) g.cascade_view_proj[i] = glm::mat4(1.0f);
  g.shadow_normal_offset = 0;
  g.shadow_mode = mode;
  g.cascade_light_size_uv = glm::vec4(4.0f / kMapSize);
  g.cascade_pcss_scale = glm::vec4(0.2f);
  const auto map = make_map(MapKind::random_field, 4, 77);
  ShadowMapGpu scene(map, g);
  Buffer depths = storage_buffer<float>(gpu(), kBlendW * kBlendH);
  const std::string src = fragment_source(
      "layout(std430, set = 3, binding = 0) readonly buffer Depths { float view_depth[]; };\n"
      "layout(location = 0) out float o;",
      "  vec3 wp = vec3(gl_FragCoord.xy * (2.0 / 256.0) - 1.0 + 0.25, 0.5 + 0.0005 * gl_FragCoord.x);\n"
      "  float d = view_depth[uint(gl_FragCoord.y) * " + std::to_string(kBlendW) + "u + uint(gl_FragCoord.x)];\n"
      "  o = blend_cascade_shadow(wp, vec3(0.0, 0.0, 1.0), d);");
  const auto fs = c.compile({"blend_cascade_shadow", src, Stage::fragment, {}});
  FragmentKernel k(gpu(), "blend_cascade_shadow", vertex_spirv(), fs, kBlendW, kBlendH, {VK_FORMAT_R32_SFLOAT},
                   {{0, &scene.ubo, true, 0}, {0, &depths, false, 3}}, scene.images());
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
  std::vector<float> previous(kBlendW * kBlendH), prev_depth(kBlendW * kBlendH);
  const double eps = 0x1p-23;
  for (uint32_t draw = 0; draw < kBlendDraws; ++draw) {
    for (uint32_t y = 0; y < kBlendH; ++y)
      for (uint32_t x = 0; x < kBlendW; ++x) depths.as<float>()[y * kBlendW + x] = sweep(x, y, draw);
    k.run();
    const auto t = k.target(0);
    for (uint32_t i = 0; i < kBlendW * kBlendH; ++i) {
      const float d = depths.as<float>()[i], v = t[i];
      if (d >= g.shadow_max_distance) {  // fade to fully lit, exactly
        ++res.lit_checked;
        ++res.rep.checked;
        if (v != 1.0f) {
          std::ostringstream m;
          m << "blend_cascade_shadow at pixel (" << i % kBlendW << ", " << i / kBlendW << "), view depth " << d
            << " >= shadow_max_distance: GPU " << v << ", expected exactly 1";
          res.rep.fail(m.str(), std::fabs(1.0 - v));
        }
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
      ++res.rep.checked;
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

TEST_F(ShadowMaps, blend_cascade_shadow_is_continuous_across_every_split_and_fades_to_lit) {
  for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS}) {
    const auto r = check_continuity(compiler(), mode);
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
    const auto r = check_continuity(mutated, mode);
    EXPECT_GT(r.rep.failed, 0u) << "a reversed cross-fade went unnoticed";
    std::printf("reversed cross-fade: %s\n", r.rep.summary("blend_cascade_shadow").c_str());
  }
}

}  // namespace
}  // namespace sc::testing
