// The part of the library that lavapipe cannot run, in ray-tracing pipelines (issue 7):
//   - interpolate_hit (rt/pt_common.glsl) in a closest-hit shader, on a real acceleration
//     structure of a few triangles, its vertex and index data read through GeometryInfo's
//     device addresses, judged against the interval port (reference/rt/pt_common.h) at the
//     barycentrics the hardware reported;
//   - every registered function of rt/pt_sampling.glsl in a ray-generation shader, over its
//     whole registered domain, judged by its registered judge (suite/pt_sampling.cpp);
//   - the shaders of both, compiled and run through the SPIR-V validator on any machine.
// On a device without ray-tracing pipelines (lavapipe) the GPU tests skip with one line that
// says what the device lacks; the compile test runs everywhere. Run them on the NVIDIA GPU with
// SHADERCONF_DEVICE=NVIDIA build/tests/test_raytracing.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <iostream>
#include <sstream>

#include "harness/core/error.h"
#include "harness/vulkan/raytracing.h"
#include "harness/compile/spirv_reflect.h"
#include "harness/run/suite_runner.h"
#include "reference/rt/pt_common.h"
#include "reference/common/bindings.h"
#include "suite/pt_common.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

using D3 = glm::dvec3;

// The shared context, created with ray tracing requested: on a device that offers it, the
// extensions and features are enabled; elsewhere the device is the one every test gets.
Context& rt_gpu() { return Context::shared(ContextOptions{.ray_tracing = true}); }

class RayTracing : public GpuTest {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    if (HasFatalFailure()) return;
    const Context& c = rt_gpu();
    if (!c.ray_tracing_enabled())
      GTEST_SKIP() << c.info().name << " offers no ray-tracing pipelines (it lacks " << c.ray_tracing_missing()
                   << "); these tests run on a device that does, e.g. SHADERCONF_DEVICE=NVIDIA";
  }
};

// On any device: the query and the context agree, a device without ray tracing says what it
// lacks, and one with it reports shader-binding-table properties the runner can lay out.
TEST(RayTracingSupport, the_query_and_the_context_agree) {
  const Context& c = rt_gpu();
  const RayTracingSupport s = query_ray_tracing(c.physical_device());
  EXPECT_EQ(s.available, c.ray_tracing_enabled());
  if (!s.available) {
    EXPECT_FALSE(s.missing.empty());
    EXPECT_EQ(s.missing, c.ray_tracing_missing());
    return;
  }
  EXPECT_TRUE(s.missing.empty()) << s.missing;
  const auto& p = s.pipeline;
  EXPECT_GT(p.shaderGroupHandleSize, 0u);
  EXPECT_GE(p.maxRayRecursionDepth, 1u);
  EXPECT_GT(p.shaderGroupBaseAlignment, 0u);
  EXPECT_GT(p.shaderGroupHandleAlignment, 0u);
  EXPECT_GT(s.structures.minAccelerationStructureScratchOffsetAlignment, 0u);
  std::cout << c.info().name << ": shader group handle " << p.shaderGroupHandleSize << " bytes, handle alignment "
            << p.shaderGroupHandleAlignment << ", base alignment " << p.shaderGroupBaseAlignment
            << ", max recursion " << p.maxRayRecursionDepth << ", scratch alignment "
            << s.structures.minAccelerationStructureScratchOffsetAlignment << "\n";
}

// ---- interpolate_hit on an acceleration structure -------------------------------------------

// One record of 32 words per ray, written by the closest-hit or the miss shader.
constexpr uint32_t kRecordWords = 32;
enum Word : uint32_t {
  kStatus = 0,       // 0: neither shader ran, 1: hit, 2: miss
  kPrimitive = 1,    // gl_PrimitiveID
  kCustomIndex = 2,  // gl_InstanceCustomIndexEXT
  kGeometry = 3,     // gl_GeometryIndexEXT
  kInstance = 4,     // gl_InstanceID
  kHitKind = 5,      // gl_HitKindEXT
  kMaterial = 6,     // geometry_infos[custom + geometry].material_buffer_offset
  kBaryX = 7, kBaryY = 8, kHitT = 9,
  kAttributes = 10,  // the 17 scalars of HitAttributes, reference/rt/pt_common.h's order
};
constexpr uint32_t kHit = 1, kMiss = 2;

const char* const kRtIo = R"(
struct ScRay { vec4 origin_tmin; vec4 direction_tmax; };
layout(std430, set = 3, binding = 0) readonly buffer ScRays { ScRay sc_rays[]; };
layout(std430, set = 3, binding = 1) writeonly buffer ScHits { uint sc_hits[]; };
layout(push_constant) uniform ScPush { uint count; } sc_push;
)";

// The payload carries the ray's index to the hit and miss shaders, which write its record.
RayTracingSources interpolate_hit_sources() {
  const std::string head = "#version 460\n#define HIMALAYA_RT\n#include \"common/bindings.glsl\"\n"
                           "#include \"rt/pt_common.glsl\"\n" + std::string(kRtIo);
  RayTracingSources s;
  s.name = "interpolate_hit kernel";
  // The bindless arrays of bindings.glsl at a fixed size: unsized, they make the SPIR-V declare
  // RuntimeDescriptorArray, which needs descriptor indexing, and the harness's devices are
  // created without it (bindings.glsl, "Set 1").
  s.defines = {{"HIMALAYA_BINDLESS_CAPACITY", "1"}};
  s.raygen = head + R"(
layout(location = 0) rayPayloadEXT uint sc_ray_index;
void main() {
    uint i = gl_LaunchIDEXT.x + gl_LaunchIDEXT.y * gl_LaunchSizeEXT.x;
    if (i >= sc_push.count) return;
    ScRay r = sc_rays[i];
    sc_ray_index = i;
    traceRayEXT(tlas, gl_RayFlagsOpaqueEXT, 0xff, 0, 0, 0, r.origin_tmin.xyz, r.origin_tmin.w,
                r.direction_tmax.xyz, r.direction_tmax.w, 0);
}
)";
  s.closest_hit = head + R"(
layout(location = 0) rayPayloadInEXT uint sc_ray_index;
hitAttributeEXT vec2 sc_bary;
void main() {
    int g = gl_InstanceCustomIndexEXT + gl_GeometryIndexEXT;
    HitAttributes h = interpolate_hit(geometry_infos[g], sc_bary, gl_PrimitiveID);
    uint o = sc_ray_index * 32u;
    sc_hits[o + 0u] = 1u;
    sc_hits[o + 1u] = uint(gl_PrimitiveID);
    sc_hits[o + 2u] = uint(gl_InstanceCustomIndexEXT);
    sc_hits[o + 3u] = uint(gl_GeometryIndexEXT);
    sc_hits[o + 4u] = uint(gl_InstanceID);
    sc_hits[o + 5u] = gl_HitKindEXT;
    sc_hits[o + 6u] = geometry_infos[g].material_buffer_offset;
    sc_hits[o + 7u] = floatBitsToUint(sc_bary.x);
    sc_hits[o + 8u] = floatBitsToUint(sc_bary.y);
    sc_hits[o + 9u] = floatBitsToUint(gl_HitTEXT);
    float v[17] = float[17](h.position.x, h.position.y, h.position.z, h.normal.x, h.normal.y, h.normal.z,
                            h.face_normal.x, h.face_normal.y, h.face_normal.z,
                            h.tangent.x, h.tangent.y, h.tangent.z, h.tangent.w,
                            h.uv0.x, h.uv0.y, h.uv1.x, h.uv1.y);
    for (uint k = 0u; k < 17u; ++k) sc_hits[o + 10u + k] = floatBitsToUint(v[k]);
}
)";
  s.miss = "#version 460\n#extension GL_EXT_ray_tracing : require\n" + std::string(kRtIo) + R"(
layout(location = 0) rayPayloadInEXT uint sc_ray_index;
void main() {
    sc_hits[sc_ray_index * 32u] = 2u;
}
)";
  return s;
}

// One geometry in the renderer's layout: PtVertex (56 bytes, scalar), uint32 indices, and
// the material offset its GeometryInfo carries.
struct Geometry {
  std::vector<ref::PtVertex> vertices;
  std::vector<uint32_t> indices;
  uint32_t material_buffer_offset = 0;
};

// The harness builds acceleration structures over any vertex layout: the bytes and a stride.
std::vector<std::vector<RtGeometry>> device_blases(const std::vector<std::vector<Geometry>>& blases) {
  std::vector<std::vector<RtGeometry>> out;
  for (const auto& b : blases) {
    out.emplace_back();
    for (const Geometry& g : b) {
      const auto* bytes = reinterpret_cast<const std::byte*>(g.vertices.data());
      out.back().push_back({{bytes, bytes + g.vertices.size() * sizeof(ref::PtVertex)}, uint32_t(sizeof(ref::PtVertex)), g.indices});
    }
  }
  return out;
}

// bindings.glsl's geometry_infos[] (set 0, binding 5): per geometry of the scene, in its order,
// the device addresses of its buffers and its material offset.
Buffer geometry_infos(Context& ctx, const RayTracingScene& scene, const std::vector<std::vector<Geometry>>& blases) {
  Buffer b = storage_buffer<GPUGeometryInfo>(ctx, scene.geometry_count());
  uint32_t i = 0;
  for (const auto& blas : blases)
    for (const Geometry& g : blas) {
      const RtGeometryAddresses a = scene.addresses(i);
      GPUGeometryInfo info{};
      info.vertex_buffer_address = a.vertices;
      info.index_buffer_address = a.indices;
      info.material_buffer_offset = g.material_buffer_offset;
      b.as<GPUGeometryInfo>()[i++] = info;
    }
  return b;
}

ref::PtVertex vertex(glm::vec3 p, glm::vec3 n, glm::vec2 uv0, glm::vec4 t, glm::vec2 uv1) { return {p, n, uv0, t, uv1}; }

// The scene. Object-space coordinates are not dyadic, so that the interpolation rounds.
//   BLAS 0, geometry 0 ("quad"): two counter-clockwise triangles (seen from +z) sharing an
//     edge, indices not in vertex order, z not constant;
//   BLAS 0, geometry 1 ("pair"): triangle 0 counter-clockwise, triangle 1 with its winding
//     reversed (clockwise from +z: its face normal points down);
//   BLAS 1, geometry 0 ("tilted"): one triangle with vertex normals of different lengths and
//     directions, tangents with different handedness (w of vertex 0 is -1), distinct uv0/uv1.
// Instances: 0 = BLAS 0, 1 = BLAS 1, 2 = BLAS 1 rotated by 90 degrees about z and moved (the
// attributes stay in object space, so they must equal instance 1's at the same barycentrics).
// Seen from +z no two triangles overlap, so a ray straight down hits exactly the one aimed at.
std::vector<std::vector<Geometry>> scene_blases() {
  const glm::vec4 t_x(1, 0, 0, 1);
  Geometry quad{{vertex({0.1f, 0.1f, 0.2f}, {0.05f, 0, 1}, {0.05f, 0.05f}, t_x, {0, 0}),
                   vertex({1.9f, 0.15f, 0.2f}, {0, 0.1f, 1}, {0.95f, 0.075f}, t_x, {1, 0}),
                   vertex({0.05f, 1.95f, 0.25f}, {-0.1f, 0, 0.9f}, {0.025f, 0.975f}, t_x, {0, 1}),
                   vertex({2.0f, 2.05f, 0.3f}, {0, 0, 1.1f}, {1.0f, 1.025f}, t_x, {1, 1})},
                  {0, 1, 2, 2, 1, 3}, 7};
  Geometry pair{{vertex({3.1f, 0.2f, -0.1f}, {0, 0, 1}, {0.1f, 0.2f}, {0, 1, 0, 1}, {0.3f, 0.7f}),
                   vertex({4.9f, 0.1f, 0.0f}, {0.2f, 0, 1}, {0.9f, 0.1f}, {0, 1, 0, 1}, {0.6f, 0.1f}),
                   vertex({3.0f, 1.9f, 0.1f}, {0, -0.3f, 1}, {0.0f, 0.95f}, {0, 1, 0, 1}, {0.2f, 0.4f}),
                   vertex({5.0f, 2.0f, 0.05f}, {0, 0, -1}, {1.0f, 1.0f}, {0, 1, 0, -1}, {0.8f, 0.9f})},
                  {0, 1, 2, 1, 2, 3}, 8};
  Geometry tilted{{vertex({6.1f, 0.2f, -0.35f}, {0.3f, -0.2f, 0.9f}, {0.1f, 0.9f}, {0.8f, 0.1f, -0.3f, -1}, {3.25f, -1.5f}),
                     vertex({8.3f, 0.7f, 0.6f}, {-0.5f, 0.1f, 1.3f}, {0.85f, 0.3f}, {0.6f, -0.4f, 0.2f, 1}, {-0.7f, 2.2f}),
                     vertex({6.6f, 2.45f, 0.15f}, {0.05f, 0.6f, 0.7f}, {0.4f, 0.05f}, {1.1f, 0.3f, 0.05f, 1}, {1.9f, 0.33f})},
                    {0, 1, 2}, 9};
  return {{quad, pair}, {tilted}};
}

std::vector<RtInstance> scene_instances() {
  RtInstance a{0}, b{1}, c{1};
  c.transform = {0, -1, 0, 0,  1, 0, 0, 4,  0, 0, 1, 0.5f};  // (x, y, z) -> (-y, x + 4, z + 0.5)
  return {a, b, c};
}

struct Aim {
  bool hit = true;
  uint32_t instance = 0, geometry = 0, primitive = 0;  // geometry: index within the BLAS
  double u = 0, v = 0;                                 // barycentrics aimed at
  glm::vec4 origin_tmin, direction_tmax;
  double t = 0, t_tolerance = 0;                       // the hit distance expected, and how far off
};

D3 to_world(const std::array<float, 12>& m, const D3& p) {
  return {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3], m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
          m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
}

// Barycentric grid spacing. The points aimed at have every weight >= kStep, so a ray's
// intersection is at least kStep (in barycentrics) inside its triangle, and kStep apart from
// the next point of the grid.
constexpr double kStep = 0.05;

std::vector<Aim> aims(const std::vector<std::vector<Geometry>>& blases, const std::vector<RtInstance>& instances) {
  std::vector<Aim> out;
  for (uint32_t i = 0; i < instances.size(); ++i) {
    const auto& geometries = blases[instances[i].blas];
    for (uint32_t g = 0; g < geometries.size(); ++g)
      for (uint32_t p = 0; p < geometries[g].indices.size() / 3; ++p)
        for (int a = 1; a < 20; ++a)
          for (int b = 1; a + b < 20; ++b) {
            Aim aim{true, i, g, p, a * kStep, b * kStep};
            const auto& vs = geometries[g].vertices;
            const auto& ix = geometries[g].indices;
            const D3 p0(vs[ix[3 * p]].position), p1(vs[ix[3 * p + 1]].position), p2(vs[ix[3 * p + 2]].position);
            const D3 w = to_world(instances[i].transform, p0 * (1 - aim.u - aim.v) + p1 * aim.u + p2 * aim.v);
            aim.origin_tmin = glm::vec4(float(w.x), float(w.y), float(w.z + 10), 0.0f);
            aim.direction_tmax = glm::vec4(0, 0, -1, 100);
            // The ray is vertical, so the hit distance is the origin's height above the
            // triangle there. A hit anywhere within the barycentric margin the test allows
            // (kStep / 2 in each weight) changes it by at most that margin times the
            // triangle's rise along its edges (instance transforms here keep z directions);
            // 1e-4 covers the float rounding of the origin (ulp(10) = 2^-20) many times over.
            const D3 q0 = to_world(instances[i].transform, p0), q1 = to_world(instances[i].transform, p1),
                     q2 = to_world(instances[i].transform, p2);
            aim.t = double(aim.origin_tmin.z) - w.z;
            aim.t_tolerance = kStep / 2 * (std::fabs(q1.z - q0.z) + std::fabs(q2.z - q0.z)) + 1e-4;
            out.push_back(aim);
          }
  }
  // Misses: empty space; a ray pointing away from everything; a ray that ends (tmax) above
  // the quad it points at.
  out.push_back({false, 0, 0, 0, 0, 0, {20, 20, 10, 0}, {0, 0, -1, 100}});
  out.push_back({false, 0, 0, 0, 0, 0, {1, 1, 10, 0}, {0, 0, 1, 100}});
  out.push_back({false, 0, 0, 0, 0, 0, {1, 1, 10, 0}, {0, 0, -1, 5}});
  return out;
}

std::string describe_aim(const Aim& a) {
  std::ostringstream s;
  if (!a.hit) s << "miss ray from (" << a.origin_tmin.x << ", " << a.origin_tmin.y << ", " << a.origin_tmin.z
                << ") along z " << a.direction_tmax.z << ", tmax " << a.direction_tmax.w;
  else s << "ray at instance " << a.instance << ", geometry " << a.geometry << ", triangle " << a.primitive
         << ", barycentrics (" << a.u << ", " << a.v << ")";
  return s.str();
}

float word_float(const uint32_t* r, uint32_t w) { return std::bit_cast<float>(r[w]); }

// The GeometryInfo index of a BLAS's geometry 0 (RayTracingScene's custom-index convention).
uint32_t first_geometry(const std::vector<std::vector<Geometry>>& blases, uint32_t blas) {
  uint32_t n = 0;
  for (uint32_t b = 0; b < blas; ++b) n += uint32_t(blases[b].size());
  return n;
}

bool is_reversed(const std::vector<RtInstance>& instances, const Aim& a) {
  return instances[a.instance].blas == 0 && a.geometry == 1 && a.primitive == 1;
}

// Everything the records of the rays say, judged.
struct HitVerdict {
  size_t bad = 0;              // rays whose record is not what was aimed at
  std::string first_bad;       // the first 10 of them, one line each
  int kind_front = -1, kind_reversed = -1;  // gl_HitKindEXT of the other / the reversed triangles
  size_t hits_judged = 0;
  Judgement J;                 // the interpolated values
  // Every input is well conditioned (no zero-length normal, no degenerate triangle), so no
  // allowed set may be "anything": an unconstrained value would pass vacuously.
  bool passed() const {
    return bad == 0 && J.failed == 0 && J.unconstrained == 0 && kind_front >= 0 && kind_reversed >= 0 &&
           kind_front != kind_reversed;
  }
  std::string report() const {
    std::ostringstream s;
    if (bad) s << bad << " rays reported something else than aimed at:\n" << first_bad;
    if (!(kind_front >= 0 && kind_reversed >= 0 && kind_front != kind_reversed))
      s << "the reversed triangle must report the other facing: gl_HitKindEXT " << kind_front
        << " (counter-clockwise) vs " << kind_reversed << " (reversed)\n";
    if (J.unconstrained) s << J.unconstrained << " values had no constraint at all (the interval port allowed anything)\n";
    if (J.failed) {
      s << J.failed << " of " << J.values << " interpolated values outside the allowed set; worst:\n";
      for (const auto& f : J.worst)
        s << "  " << describe_failure("interpolate_hit", {"geometry", "primitive", "bary.x", "bary.y"}, f) << "  ("
          << ref::hit_attribute_name(f.component) << ")\n";
      if (J.failed > J.worst.size()) s << "and " << J.failed - J.worst.size() << " other values failed\n";
    }
    return s.str();
  }
};

HitVerdict judge_hits(const std::vector<std::vector<Geometry>>& blases, const std::vector<RtInstance>& instances,
                      const std::vector<Aim>& rays, std::span<const uint32_t> records) {
  HitVerdict out;
  out.J.abs_floor = 1.0;  // statistics of unit-vector components and [0, 1] values in absolute error
  std::vector<const Geometry*> geometry;  // in GeometryInfo order
  for (const auto& b : blases)
    for (const auto& g : b) geometry.push_back(&g);
  const auto fail = [&](const Aim& a, const std::string& what) {
    if (++out.bad <= 10) out.first_bad += "  " + describe_aim(a) + ": " + what + "\n";
  };
  for (uint32_t i = 0; i < rays.size(); ++i) {
    const Aim& a = rays[i];
    const uint32_t* r = records.data() + size_t(i) * kRecordWords;
    if (r[kStatus] != (a.hit ? kHit : kMiss)) {
      fail(a, r[kStatus] == 0 ? "neither the closest-hit nor the miss shader wrote its record"
              : r[kStatus] == kHit ? "hit (instance " + std::to_string(r[kInstance]) + ", triangle " +
                                         std::to_string(r[kPrimitive]) + ") where it should miss"
                                   : "missed");
      continue;
    }
    if (!a.hit) continue;
    // What the hit reports: exact integers, and the GeometryInfo that interpolate_hit read.
    const uint32_t first = first_geometry(blases, instances[a.instance].blas);
    const Geometry& aimed = blases[instances[a.instance].blas][a.geometry];
    if (r[kInstance] != a.instance || r[kCustomIndex] != first || r[kGeometry] != a.geometry ||
        r[kPrimitive] != a.primitive || r[kMaterial] != aimed.material_buffer_offset) {
      fail(a, "GPU reports gl_InstanceID " + std::to_string(r[kInstance]) + ", gl_InstanceCustomIndexEXT " +
                  std::to_string(r[kCustomIndex]) + " (expected " + std::to_string(first) + "), gl_GeometryIndexEXT " +
                  std::to_string(r[kGeometry]) + ", gl_PrimitiveID " + std::to_string(r[kPrimitive]) +
                  ", material_buffer_offset " + std::to_string(r[kMaterial]) + " (expected " +
                  std::to_string(aimed.material_buffer_offset) + ")");
      continue;
    }
    const float bx = word_float(r, kBaryX), by = word_float(r, kBaryY);
    // Vulkan bounds no precision for the intersection itself. What is checked is that the
    // hardware reports the point aimed at, in the attribute convention (weights of vertices
    // 1 and 2): closer to it than half the grid spacing, which leaves no other grid point,
    // and no swap of the two weights, within reach.
    // gl_HitTEXT checks the instance transforms (instance 2 is rotated and raised).
    const float t = word_float(r, kHitT);
    if (!(std::fabs(bx - a.u) < kStep / 2 && std::fabs(by - a.v) < kStep / 2 && std::fabs(t - a.t) <= a.t_tolerance))
      fail(a, "hit attribute (" + std::to_string(bx) + ", " + std::to_string(by) + "), gl_HitTEXT " +
                  std::to_string(t) + " (expected " + std::to_string(a.t) + " +- " + std::to_string(a.t_tolerance) +
                  "): not the point aimed at");
    const bool reversed = is_reversed(instances, a);
    int& kind = reversed ? out.kind_reversed : out.kind_front;
    if (kind < 0) kind = int(r[kHitKind]);
    if (uint32_t(kind) != r[kHitKind])
      fail(a, "gl_HitKindEXT " + std::to_string(r[kHitKind]) + " differs from " + std::to_string(kind) +
                  " of the other " + (reversed ? "reversed" : "counter-clockwise") + " triangles");

    // The interpolation, at the GPU's own barycentrics (suite/pt_common.h).
    const uint32_t g = first + a.geometry;
    float gpu[ref::HitAttributes<float>::kScalars];
    for (int c = 0; c < ref::HitAttributes<float>::kScalars; ++c) gpu[c] = word_float(r, kAttributes + uint32_t(c));
    judge_interpolate_hit(out.J, i, geometry[g]->vertices, geometry[g]->indices, g, int(a.primitive), {bx, by}, gpu);
    ++out.hits_judged;
  }
  return out;
}

TEST_F(RayTracing, interpolate_hit_on_an_acceleration_structure_matches_the_reference) {
  Context& ctx = rt_gpu();
  const auto blases = scene_blases();
  const auto instances = scene_instances();
  RayTracingScene scene(ctx, device_blases(blases), instances);
  Buffer infos = geometry_infos(ctx, scene, blases);
  for (uint32_t b = 0; b < blases.size(); ++b) ASSERT_EQ(scene.first_geometry(b), first_geometry(blases, b));
  const std::vector<Aim> rays = aims(blases, instances);
  const uint32_t n = uint32_t(rays.size());

  Buffer ray_buffer = storage_buffer<glm::vec4>(ctx, 2 * size_t(n));
  for (uint32_t i = 0; i < n; ++i) {
    ray_buffer.as<glm::vec4>()[2 * i] = rays[i].origin_tmin;
    ray_buffer.as<glm::vec4>()[2 * i + 1] = rays[i].direction_tmax;
  }
  Buffer hits = storage_buffer<uint32_t>(ctx, size_t(n) * kRecordWords);
  std::memset(hits.data(), 0, hits.size());
  RayTracingKernel kernel(ctx, "interpolate_hit", compile_ray_tracing(compiler(), interpolate_hit_sources()),
                          {{5, &infos, false, 0}, {0, &ray_buffer, false, 3}, {1, &hits, false, 3}},
                          {{0, 4, scene.tlas()}}, sizeof(uint32_t));
  const uint32_t width = 64;
  kernel.run(width, (n + width - 1) / width, push_bytes(n));

  const HitVerdict v = judge_hits(blases, instances, rays, hits.as<uint32_t>());
  EXPECT_TRUE(v.passed()) << "on " << ctx.info().name << ":\n" << v.report();
  EXPECT_GT(v.hits_judged, 1000u);
  std::cout << "interpolate_hit on " << ctx.info().name << ": " << v.hits_judged << " hits, " << v.J.values
            << " values, max " << v.J.stats.max_ulp() << " ULP from the reference (absolute below 1), p99.9 "
            << v.J.stats.percentile(0.999) << "; allowed set median " << v.J.width.percentile(0.5) << " / max "
            << v.J.width.max_ulp() << " ULP wide; gl_HitKindEXT " << v.kind_front << " counter-clockwise, "
            << v.kind_reversed << " reversed\n";
}

// The judge itself, without a device: a CPU model of the three shaders (the float port in
// the written order, the barycentrics aimed at, the facing from the winding) must pass it,
// and each slip a driver or the library could make must fail it.
enum class Slip { none, weights_swapped, normal_not_normalized, face_normal_flipped, tangent_w_of_vertex_1,
                  uv_channels_swapped, same_hit_kind, miss_not_written, wrong_geometry_info,
                  instance_transform_ignored };

std::vector<uint32_t> model_records(const std::vector<std::vector<Geometry>>& blases,
                                    const std::vector<RtInstance>& instances, const std::vector<Aim>& rays, Slip slip) {
  std::vector<uint32_t> out(rays.size() * kRecordWords, 0);
  for (size_t i = 0; i < rays.size(); ++i) {
    const Aim& a = rays[i];
    uint32_t* r = out.data() + i * kRecordWords;
    if (!a.hit) {
      if (slip != Slip::miss_not_written) r[kStatus] = kMiss;
      continue;
    }
    const uint32_t first = first_geometry(blases, instances[a.instance].blas);
    const Geometry& g = blases[instances[a.instance].blas][a.geometry];
    r[kStatus] = kHit;
    r[kPrimitive] = a.primitive;
    r[kCustomIndex] = first;
    r[kGeometry] = a.geometry;
    r[kInstance] = a.instance;
    r[kHitKind] = slip == Slip::same_hit_kind || !is_reversed(instances, a) ? 0xFEu : 0xFFu;
    r[kMaterial] = g.material_buffer_offset + (slip == Slip::wrong_geometry_info ? 1 : 0);
    const glm::vec2 bary(float(a.u), float(a.v));
    r[kBaryX] = std::bit_cast<uint32_t>(bary.x);
    r[kBaryY] = std::bit_cast<uint32_t>(bary.y);
    // A TLAS built without instance 2's transform: that instance's hits come 0.5 farther.
    const double t_shift = slip == Slip::instance_transform_ignored && a.instance == 2 ? 0.5 : 0.0;
    r[kHitT] = std::bit_cast<uint32_t>(float(a.t + t_shift));
    const uint32_t* ix = &g.indices[3 * a.primitive];
    const ref::PtVertex &v0 = g.vertices[ix[0]], &v1 = g.vertices[ix[1]], &v2 = g.vertices[ix[2]];
    auto h = ref::interpolate_hit<float>(v0, v1, v2, slip == Slip::weights_swapped ? glm::vec2(bary.y, bary.x) : bary);
    if (slip == Slip::normal_not_normalized) h.normal = v0.normal * (1 - bary.x - bary.y) + v1.normal * bary.x + v2.normal * bary.y;
    if (slip == Slip::face_normal_flipped) h.face_normal = -h.face_normal;
    if (slip == Slip::tangent_w_of_vertex_1) h.tangent.w = v1.tangent.w;
    if (slip == Slip::uv_channels_swapped) std::swap(h.uv0, h.uv1);
    for (int c = 0; c < ref::HitAttributes<float>::kScalars; ++c) r[kAttributes + uint32_t(c)] = std::bit_cast<uint32_t>(h[c]);
  }
  return out;
}

TEST(RayTracingShaders, the_hit_judge_passes_a_float_model_of_the_shaders_and_fails_each_slip) {
  const auto blases = scene_blases();
  const auto instances = scene_instances();
  const auto rays = aims(blases, instances);
  const HitVerdict good = judge_hits(blases, instances, rays, model_records(blases, instances, rays, Slip::none));
  EXPECT_TRUE(good.passed()) << good.report();
  EXPECT_EQ(good.hits_judged, rays.size() - 3);
  EXPECT_EQ(good.J.values, good.hits_judged * ref::HitAttributes<float>::kScalars);
  std::cout << "float model: " << good.J.values << " values, max " << good.J.stats.max_ulp()
            << " ULP from the reference; allowed set median " << good.J.width.percentile(0.5) << " / max "
            << good.J.width.max_ulp() << " ULP wide\n";
  for (Slip slip : {Slip::weights_swapped, Slip::normal_not_normalized, Slip::face_normal_flipped,
                    Slip::tangent_w_of_vertex_1, Slip::uv_channels_swapped, Slip::same_hit_kind,
                    Slip::miss_not_written, Slip::wrong_geometry_info, Slip::instance_transform_ignored}) {
    const HitVerdict v = judge_hits(blases, instances, rays, model_records(blases, instances, rays, slip));
    EXPECT_FALSE(v.passed()) << "slip " << int(slip) << " went unnoticed";
  }
}

// ---- the sampling functions in a ray-generation shader ----------------------------------------

struct Push {
  uint32_t base, count;
};
constexpr uint32_t kLaunchWidth = 1024;

class SamplingInRaygen : public RayTracing {
 public:
  explicit SamplingInRaygen(const FunctionUnderTest* f) : f_(f) {}
  void TestBody() override {
    Context& ctx = rt_gpu();
    const FunctionUnderTest f = placed(*f_);
    const GeneratedKernel& k = f.kernel();
    const Domain domain = k.domain();
    const uint64_t n = domain.size();
    const int win = f.input_width(), wout = f.output_width();
    const auto shaders = compile_ray_tracing(compiler(), {"raygen kernel " + f.name(), raygen_kernel_source(f), "", "", {}});
    Buffer in = storage_buffer<float>(ctx, size_t(n) * size_t(win));
    Buffer out = storage_buffer<float>(ctx, size_t(n) * size_t(wout));
    domain.fill(0, size_t(n), in.as<float>());
    // The library-declared data the function reads (the Sobol table), then the harness's I/O.
    std::vector<BoundData> data = k.bound ? k.bound() : std::vector<BoundData>{};
    std::vector<Buffer> owned;
    owned.reserve(data.size());
    std::vector<BufferBinding> bindings;
    for (const auto& d : data) {
      owned.push_back(d.uniform ? uniform_buffer(ctx, d.bytes.size())
                                : Buffer(ctx, d.bytes.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
      std::memcpy(owned.back().data(), d.bytes.data(), d.bytes.size());
      bindings.push_back({d.binding, &owned.back(), d.uniform, d.set});
    }
    bindings.push_back({0, &in, false, kHarnessSet});
    bindings.push_back({1, &out, false, kHarnessSet});
    RayTracingKernel kernel(ctx, f.name() + " (raygen)", shaders, bindings, {}, sizeof(Push));
    kernel.run(kLaunchWidth, uint32_t((n + kLaunchWidth - 1) / kLaunchWidth), push_bytes(Push{0, uint32_t(n)}));

    FunctionResult r;
    r.id = f.name();
    r.function = f.function;
    r.file = f.file;
    r.device = ctx.info();
    r.samples = n;
    r.judgement.abs_floor = f.abs_floor;
    judge_parallel(k.judge, in.as<float>().data(), out.as<float>().data(), win, wout, 0, n, r.judgement);
    r.verdict = r.judgement.passed() ? Verdict::pass : Verdict::fail;
    r.spec_verdict = r.verdict;
    r.strict_verdict = Verdict::skipped;
    r.strict_note = "the strict judge is lavapipe's alone";
    EXPECT_TRUE(r.judgement.passed()) << "in a ray-generation shader: " << r.report(f);
    EXPECT_EQ(r.judgement.values, n * uint64_t(wout));
    EXPECT_EQ(r.judgement.stats.count() + r.judgement.unconstrained, r.judgement.values);
  }

 private:
  const FunctionUnderTest* f_;
};

std::vector<const FunctionUnderTest*> sampling_functions() {
  std::vector<const FunctionUnderTest*> out;
  for (const auto& f : Registry::global().functions())
    if (placed_file(f, compiler()) == "rt/pt_sampling.glsl" && f.generated()) out.push_back(&f);  // scene functions run their own kernels
  return out;
}

// One test per registered function of rt/pt_sampling.glsl: RayTracingSampling.<function>.
void register_sampling_tests() {
  for (const FunctionUnderTest* f : sampling_functions())
    ::testing::RegisterTest("RayTracingSampling", f->name().c_str(), nullptr, nullptr, __FILE__, __LINE__,
                            [f]() -> RayTracing* { return new SamplingInRaygen(f); });
}
const bool registered [[maybe_unused]] = add_test_registrar(&register_sampling_tests);

// ---- the shaders, on any machine ---------------------------------------------------------------

// Every shader above compiles for its stage and passes the SPIR-V validator (Vulkan 1.2),
// without a device: on lavapipe this is the check they get.
TEST(RayTracingShaders, compile_and_pass_the_spirv_validator_without_a_ray_tracing_device) {
  std::vector<std::pair<std::string, std::vector<uint32_t>>> modules;
  const RayTracingShaders hit = compile_ray_tracing(compiler(), interpolate_hit_sources());
  modules.push_back({"interpolate_hit raygen", hit.raygen});
  modules.push_back({"interpolate_hit miss", hit.miss});
  modules.push_back({"interpolate_hit closest hit", hit.closest_hit});
  const auto functions = sampling_functions();
  EXPECT_GE(functions.size(), 8u) << "the sampling functions of suite/pt_sampling.cpp";
  for (const FunctionUnderTest* f : functions)
    modules.push_back({f->name() + " raygen",
                       compile_ray_tracing(compiler(), {"raygen kernel " + f->name(), raygen_kernel_source(placed(*f)), "", "", {}}).raygen});
  for (const auto& [name, words] : modules) {
    ASSERT_FALSE(words.empty()) << name;
    EXPECT_EQ(spirv::validate_vulkan_1_2(words), "") << name;
  }
}

// The scene is what the tests above assume: no two triangles overlap seen from +z (a ray
// straight down hits the one aimed at), the reversed triangle is clockwise and every other
// counter-clockwise, and the instances' custom indices follow the GeometryInfo order.
TEST(RayTracingShaders, the_test_scene_is_what_the_test_assumes) {
  const auto blases = scene_blases();
  const auto instances = scene_instances();
  struct Tri { D3 a, b, c; bool reversed; };
  std::vector<Tri> tris;
  for (uint32_t i = 0; i < instances.size(); ++i) {
    const auto& geometries = blases[instances[i].blas];
    for (uint32_t g = 0; g < geometries.size(); ++g)
      for (uint32_t p = 0; p < geometries[g].indices.size() / 3; ++p) {
        const auto& vs = geometries[g].vertices;
        const auto& ix = geometries[g].indices;
        const auto w = [&](int k) { return to_world(instances[i].transform, D3(vs[ix[3 * p + k]].position)); };
        tris.push_back({w(0), w(1), w(2), instances[i].blas == 0 && g == 1 && p == 1});
      }
  }
  const auto orient = [](const D3& a, const D3& b, const D3& c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); };
  for (const auto& t : tris) EXPECT_EQ(orient(t.a, t.b, t.c) < 0, t.reversed);
  // Every aimed point lies inside its own triangle only (projected on z = 0).
  const auto inside = [&](const Tri& t, const D3& p) {
    const double s = orient(t.a, t.b, t.c) < 0 ? -1 : 1;
    return s * orient(t.a, t.b, p) > 0 && s * orient(t.b, t.c, p) > 0 && s * orient(t.c, t.a, p) > 0;
  };
  for (const Aim& a : aims(blases, instances)) {
    if (!a.hit) continue;  // the misses are off the geometry by direction or tmax, or in empty space
    const D3 p(a.origin_tmin.x, a.origin_tmin.y, 0);
    int count = 0;
    for (const auto& t : tris) count += inside(t, p);
    EXPECT_EQ(count, a.hit ? 1 : 0) << describe_aim(a);
  }
}

}  // namespace
}  // namespace sc::testing
