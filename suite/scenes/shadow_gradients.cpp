// prepare_shadow_proj on receiver planes; see suite/scenes/shadow_checks.h.
#include "suite/scenes/shadow_checks.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "harness/vulkan/fragment.h"

namespace sc::scene {
namespace {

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

}  // namespace

void check_gradients(const SceneRun& run, const Plane& plane, bool expect_clamped, const glm::mat4* light_matrix) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(4, light);
  if (light_matrix)
    for (int i = 0; i < 4; ++i) g.cascade_view_proj[i] = *light_matrix;
  const auto map = make_map(MapKind::random_field, 4, 1);
  ShadowMapGpu scene(run.ctx, map, g);
  // The plane comes in push constants, not a storage buffer: lavapipe's helper invocations
  // (the lanes of a quad outside the triangle, which the derivatives need) read 0 from
  // storage buffers, so along the diagonal where it splits the full-screen triangle's clipped
  // rectangle in two, derivatives of positions read from a buffer are garbage (measured: dFdy
  // of a plane off by 0.6 world units in the quads on the diagonal). The renderer's positions
  // are interpolated inputs, which helpers do have.
  const PlanePush push = push_of(plane);
  const auto fs = compile_fragment(
      run, "prepare_shadow_proj on " + plane.name,
      std::string(kPlaneGlsl) + "layout(location = 0) out vec4 o; layout(location = 1) out float depth;",
      "  vec3 wp = plane_world();\n"
      "  int cascade = min((int(gl_FragCoord.x) + 1) / " + std::to_string(kCascadeColumns) + ", 3);\n"
      "  ShadowProjData p = prepare_shadow_proj(wp, plane.normal.xyz, cascade);\n"
      "  o = vec4(p.shadow_uv, p.dz_du, p.dz_dv); depth = p.ref_depth;");
  FragmentKernel k(run.ctx, "prepare_shadow_proj", vertex_spirv(run.compiler), fs, kGradW, kGradH,
                   {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32_SFLOAT}, {{0, &scene.ubo, true, 0}}, scene.images(),
                   uint32_t(sizeof push));
  k.run(push_bytes(push));
  const auto o = k.target(0), depth = k.target(1);
  Judgement J = check_judgement(run);
  for (uint32_t y = 0; y < kGradH; ++y)
    for (uint32_t x = 0; x < kGradW; ++x) {
      ref::IVec3 dxw, dyw;
      plane_derivatives(plane, x, y, dxw, dyw);
      const int cascade = cascade_of_column(x);
      const auto grad = ref::receiver_plane_gradient(g, dxw, dyw, cascade);
      // An edge-on plane (no footprint) has no slope to solve for: the function's is exactly 0.
      const glm::dvec2 exact =
          grad.zero ? glm::dvec2(0.0) : analytic_gradient(g.cascade_view_proj[cascade], plane.ax, plane.ay);
      const glm::dvec2 exact_clamped = glm::clamp(exact, glm::dvec2(-double(0.01f)), glm::dvec2(double(0.01f)));
      const float* px = &o[(size_t(y) * kGradW + x) * 4];
      const Interval* comp[2] = {&grad.du, &grad.dv};
      const std::vector<float> in{float(x), float(y), float(cascade)};
      const uint64_t sample = uint64_t(y) * kGradW + x;
      for (int a = 0; a < 2; ++a) {
        const float v = px[2 + a];
        if (grad.det_ambiguous) {  // the solve's determinant may be 0: anything goes
          J.record(sample, 2 + a, in.data(), 3, v, exact_clamped[a], AllowedFloats{-INFINITY, INFINITY, true});
          continue;
        }
        // A clamped slope is exactly +-0.01 (the clamp is exact); otherwise the solve's set.
        const double lo = expect_clamped ? exact_clamped[a] : comp[a]->lo;
        const double hi = expect_clamped ? exact_clamped[a] : comp[a]->hi;
        judge_value(J, sample, 2 + a, in, v, exact_clamped[a], lo, hi);
        // The analytic slope must itself be inside the allowed set: the set is centred on it.
        if (comp[a]->lo > exact_clamped[a] || exact_clamped[a] > comp[a]->hi) {
          std::ostringstream m;
          m.precision(9);
          m << "prepare_shadow_proj on the " << plane.name << " plane at pixel (" << x << ", " << y << "), cascade "
            << cascade << ": the analytic slope " << (a ? "dz_dv " : "dz_du ") << exact[a]
            << (expect_clamped ? " (clamped to 0.01)" : "") << " lies outside the allowed set [" << comp[a]->lo
            << ", " << comp[a]->hi << "] (from derivatives of rounded positions)";
          fail_property(J, m.str());
        }
      }
      // shadow_uv and ref_depth: the pixel's own (rounded) position through its cascade.
      const auto p = ref::shadow_project(g, plane_world(plane, x, y), ref::point(plane.normal), cascade);
      const float got[3] = {px[0], px[1], depth[size_t(y) * kGradW + x]};
      for (int a = 0; a < 3; ++a) {
        const Interval pa = p[a].closed();
        judge_value(J, sample, a == 2 ? 4 : a, in, got[a], pa.v, pa.lo, pa.hi);
      }
    }
  run.into.merge(J);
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

}  // namespace sc::scene
