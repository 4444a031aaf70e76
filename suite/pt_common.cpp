// glsl/rt/pt_common.glsl's interpolate_hit on lavapipe: a compute kernel reads the vertex and
// index data through real buffer device addresses, exactly as the closest-hit shader does
// (GeometryInfo of bindings.glsl, the buffer references of pt_common.glsl), at barycentrics
// chosen here; every one of the 17 scalars of HitAttributes is judged against the interval
// port of reference/rt/pt_common.h. tests/test_raytracing.cpp runs the same function in a real
// closest-hit shader on devices with ray-tracing pipelines, at the barycentrics the hardware
// reports.
//
// Why a compute kernel can include the ray-tracing file: HIMALAYA_RT's declarations need
// GL_EXT_ray_tracing only for `tlas`, which this kernel never reads. glslang still emits the
// acceleration-structure type (without the capability it needs, so the module is invalid);
// strip_dead_code (harness/compile/compiler.h) removes it, and what remains needs Int64 and
// PhysicalStorageBufferAddresses, which lavapipe has.
//
// The scene: three geometries of random triangles (positions in [-10, 10]^3, normals,
// tangents with both handedness signs, uv0 and uv1 distinct), a shared index buffer whose
// triangles reuse vertices in both windings, and degenerate triangles (two equal vertices, three
// collinear ones) whose face normal normalize(0) is unconstrained by the rules while the rest
// of their attributes stay judged. Barycentrics: the corners, edge midpoints, the centroid and
// a random spread inside each triangle, all exact floats with bary.x + bary.y <= 1.
#include <cstring>

#include "harness/compile/compiler.h"
#include "harness/vulkan/compute.h"
#include "harness/registry/declare.h"
#include "suite/pt_common.h"
#include "reference/rt/pt_common.h"
#include "reference/common/bindings.h"
#include "suite/domains.h"

namespace sc {

void judge_interpolate_hit(Judgement& into, uint64_t sample, std::span<const ref::PtVertex> vertices,
                           std::span<const uint32_t> indices, uint32_t geometry, int primitive, glm::vec2 bary,
                           const float* gpu) {
  const auto value = ref::interpolate_hit<long double>(vertices, indices, {(long double)bary.x, (long double)bary.y},
                                                       primitive);
  const auto allowed = ref::interpolate_hit<Interval>(vertices, indices, {Interval(bary.x), Interval(bary.y)}, primitive);
  const float inputs[4] = {float(geometry), float(primitive), bary.x, bary.y};
  for (int c = 0; c < ref::HitAttributes<float>::kScalars; ++c)
    into.record_sampling_width(sample, c, inputs, 4, gpu[c], double(value[c]), allowed_floats(allowed[c]));
}

namespace {

using domains::Lcg;

struct HitScene {
  std::vector<std::vector<ref::PtVertex>> vertices;  // per geometry
  std::vector<std::vector<uint32_t>> indices;
};

HitScene hit_scene() {
  HitScene s;
  Lcg rng{2024};
  for (int g = 0; g < 3; ++g) {
    std::vector<ref::PtVertex> v(48);
    for (auto& x : v) {
      x.position = {rng.in(-10, 10), rng.in(-10, 10), rng.in(-10, 10)};
      x.normal = {rng.in(-1, 1), rng.in(-1, 1), rng.in(-1, 1)};
      x.uv0 = {rng.in(0, 1), rng.in(0, 1)};
      x.tangent = {rng.in(-1, 1), rng.in(-1, 1), rng.in(-1, 1), rng.unit() < 0.5f ? -1.0f : 1.0f};
      x.uv1 = {rng.in(-2, 2), rng.in(-2, 2)};
    }
    // Collinear: vertex 47 on the segment 45-46 (the midpoint, exact in float for these).
    v[47].position = (v[45].position + v[46].position) * 0.5f;
    std::vector<uint32_t> ix;
    for (uint32_t t = 0; t < 40; ++t) {
      const uint32_t a = (t * 7) % 45, b = (t * 7 + 11) % 45, c = (t * 7 + 23) % 45;
      if (t % 2) ix.insert(ix.end(), {a, c, b});  // the other winding
      else ix.insert(ix.end(), {a, b, c});
    }
    ix.insert(ix.end(), {3, 3, 9});     // two equal vertices
    ix.insert(ix.end(), {45, 46, 47});  // collinear
    s.vertices.push_back(std::move(v));
    s.indices.push_back(std::move(ix));
  }
  return s;
}

std::vector<glm::vec2> barycentrics(Lcg& rng) {
  std::vector<glm::vec2> b = {{0, 0}, {1, 0}, {0, 1}, {0.5f, 0}, {0, 0.5f}, {0.5f, 0.5f}, {1 / 3.0f, 1 / 3.0f}};
  while (b.size() < 64) {
    float x = rng.unit(), y = rng.unit();
    if (x + y > 1) { x = 1 - x; y = 1 - y; }  // exact: x, y in [0, 1) with 24-bit fractions
    b.push_back({x, y});
  }
  return b;
}

const char* kKernel = R"(layout(local_size_x = 256) in;
layout(std430, set = 3, binding = 0) readonly buffer In { vec4 q[]; };  // geometry, primitive, bary
layout(std430, set = 3, binding = 1) writeonly buffer Out { float r[]; };
layout(push_constant) uniform P { uint count; } p;
void main() {
  uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;
  if (i >= p.count) return;
  vec4 a = q[i];
  HitAttributes h = interpolate_hit(geometry_infos[uint(a.x)], a.zw, int(a.y));
  float v[17] = float[17](h.position.x, h.position.y, h.position.z, h.normal.x, h.normal.y, h.normal.z,
                          h.face_normal.x, h.face_normal.y, h.face_normal.z, h.tangent.x, h.tangent.y,
                          h.tangent.z, h.tangent.w, h.uv0.x, h.uv0.y, h.uv1.x, h.uv1.y);
  for (int c = 0; c < 17; ++c) r[i * 17u + uint(c)] = v[c];
}
)";

void interpolate_hit_scene(const SceneRun& run) {
  const HitScene scene = hit_scene();
  const size_t geometries = scene.vertices.size();
  std::vector<Buffer> vbufs, ibufs;
  Buffer infos = storage_buffer<GPUGeometryInfo>(run.ctx, geometries);
  for (size_t g = 0; g < geometries; ++g) {
    vbufs.emplace_back(run.ctx, scene.vertices[g].size() * sizeof(ref::PtVertex), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    std::memcpy(vbufs.back().data(), scene.vertices[g].data(), scene.vertices[g].size() * sizeof(ref::PtVertex));
    ibufs.emplace_back(run.ctx, scene.indices[g].size() * sizeof(uint32_t), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    std::memcpy(ibufs.back().data(), scene.indices[g].data(), scene.indices[g].size() * sizeof(uint32_t));
    GPUGeometryInfo info{vbufs.back().device_address(), ibufs.back().device_address(), uint32_t(g), 0};
    std::memcpy(static_cast<std::byte*>(infos.data()) + g * sizeof info, &info, sizeof info);
  }
  Lcg rng{99};
  std::vector<float> records;
  for (size_t g = 0; g < geometries; ++g)
    for (size_t t = 0; t < scene.indices[g].size() / 3; ++t)
      for (const glm::vec2& b : barycentrics(rng)) records.insert(records.end(), {float(g), float(t), b.x, b.y});
  const size_t n = records.size() / 4;
  Buffer in = storage_buffer<float>(run.ctx, records.size());
  std::memcpy(in.data(), records.data(), records.size() * sizeof(float));
  Buffer out = storage_buffer<float>(run.ctx, n * 17);
  const auto spirv = strip_dead_code(run.compiler.compile(run.kernel("interpolate_hit kernel", kKernel)));
  ComputeKernel k(run.ctx, "interpolate_hit", spirv, {{5, &infos, false, 0}, {0, &in, false, 3}, {1, &out, false, 3}},
                  4);
  const uint32_t count = uint32_t(n);
  k.run(n, push_bytes(count));
  const float* gpu = out.as<float>().data();
  for (size_t i = 0; i < n; ++i) {
    const float* x = &records[i * 4];
    const uint32_t g = uint32_t(x[0]);
    judge_interpolate_hit(run.into, i, scene.vertices[g], scene.indices[g], g, int(x[1]), {x[2], x[3]},
                          gpu + i * ref::HitAttributes<float>::kScalars);
  }
}

// Components [0-2] position [3-5] normal [6-8] face_normal [9-12] tangent [13-14] uv0 [15-16] uv1.
SC_REGISTER_FUNCTION(declare<
                     GlslStruct<"HitAttributes", ref::HitAttributes<float>::kScalars>(float, float, glm::vec2)>(
    {"geometry", "primitive", "bary"}, scene_function(interpolate_hit_scene), {
    .function = "interpolate_hit",
    .abs_floor = 1,
    .includes = {"common/bindings.glsl"},
    .domain_note = "compute kernel through real buffer device addresses (GeometryInfo at set 0 binding 5): 3 "
                   "geometries x 42 triangles (both windings, two degenerate) x 64 barycentrics (corners, edge "
                   "midpoints, centroid, random); components [0-2] position [3-5] normal [6-8] face_normal [9-12] "
                   "tangent [13-14] uv0 [15-16] uv1",
    .defines = {{"HIMALAYA_RT", "1"}, {"HIMALAYA_BINDLESS_CAPACITY", "1"}},
}));

}  // namespace
}  // namespace sc
