// Ray-tracing pipelines: the part of the library that lavapipe cannot run (rt/pt_common.glsl's
// interpolate_hit, and the sampling maths called from a ray-generation shader), run where a
// device offers VK_KHR_ray_tracing_pipeline.
//
//   query_ray_tracing   does a device offer ray-tracing pipelines, and if not, what it lacks
//   RayTracingScene     bottom-level acceleration structures built from vertex and index
//                       buffers in the renderer's layout (56-byte scalar PtVertex, uint
//                       indices), a top-level one over instances of them, and the
//                       GeometryInfo buffer of bindings.glsl (set 0, binding 5) holding the
//                       real device addresses of those vertex and index buffers
//   RayTracingKernel    a raygen / miss / closest-hit pipeline, its shader binding table,
//                       vkCmdTraceRaysKHR over a width x height grid, with a time limit
//
// The context must be created with ContextOptions::ray_tracing (the extensions and features
// are enabled only on request, and only where the device has them). Every KHR entry point is
// loaded with vkGetDeviceProcAddr: the loader exports none of them.
//
// Memory: vertex, index, instance, GeometryInfo, shader-binding-table and I/O buffers are
// host-visible and mapped (harness/vulkan/compute.h); acceleration structures and their scratch are
// device-local, since nothing on the host reads them.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/vulkan/context.h"
#include "harness/vulkan/ray_tracing_support.h"
#include "harness/vulkan/compute.h"

namespace sc {


// One geometry of a bottom-level acceleration structure: a triangle list.
// The vertex layout is the library's (the caller's), not the harness's: vertex_stride bytes
// per vertex, its position three floats at offset 0 (VK_FORMAT_R32G32B32_SFLOAT).
struct RtGeometry {
  std::vector<std::byte> vertices;
  uint32_t vertex_stride = 0;
  std::vector<uint32_t> indices;      // three per triangle
};

// The device addresses of one geometry's vertex and index buffers, for the library's own
// per-geometry records (the renderer's GeometryInfo: tests/test_raytracing.cpp builds it).
struct RtGeometryAddresses {
  VkDeviceAddress vertices = 0, indices = 0;
};

// An instance of a bottom-level structure in the top-level one.
struct RtInstance {
  uint32_t blas = 0;  // index into the scene's bottom-level structures
  // Object to world, row-major 3 x 4 (VkTransformMatrixKHR).
  std::array<float, 12> transform = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
};

class RtApi;

class RayTracingScene {
 public:
  // Builds every BLAS (one per entry of `blases`, each of its geometries opaque), then the
  // TLAS over `instances`, in one submission, and waits for it. Instance i gets
  // instanceCustomIndex = first_geometry(instances[i].blas), the renderer's convention that
  // makes geometry_infos[gl_InstanceCustomIndexEXT + gl_GeometryIndexEXT] the GeometryInfo
  // of the geometry hit; SBT record offset 0, mask 0xff, culling disabled.
  RayTracingScene(Context& ctx, const std::vector<std::vector<RtGeometry>>& blases,
                  const std::vector<RtInstance>& instances, double timeout_s = default_timeout_seconds());
  ~RayTracingScene();
  RayTracingScene(const RayTracingScene&) = delete;
  RayTracingScene& operator=(const RayTracingScene&) = delete;

  VkAccelerationStructureKHR tlas() const { return tlas_; }
  // Per geometry: BLAS 0's geometries first, in order.
  RtGeometryAddresses addresses(uint32_t geometry) const;
  uint32_t first_geometry(uint32_t blas) const { return first_geometry_.at(blas); }
  uint32_t geometry_count() const { return uint32_t(geometry_buffers_.size() / 2); }

 private:
  // The constructor's steps, in order; Build holds what the submission reads.
  struct Build;
  void upload_geometries(const std::vector<std::vector<RtGeometry>>& blases);
  VkAccelerationStructureKHR create_structure(Build& build, VkAccelerationStructureBuildGeometryInfoKHR& info,
                                              const std::vector<uint32_t>& counts);
  void add_bottom_levels(Build& build, const std::vector<std::vector<RtGeometry>>& blases);
  void add_top_level(Build& build, const std::vector<RtInstance>& instances);
  void submit(Build& build, double timeout_s);

  Context& ctx_;
  std::unique_ptr<RtApi> api_;
  std::vector<Buffer> geometry_buffers_;  // vertex, index, vertex, index, ...
  std::vector<uint32_t> first_geometry_;
  std::vector<Buffer> structure_buffers_;
  std::vector<VkAccelerationStructureKHR> blas_;
  VkAccelerationStructureKHR tlas_ = VK_NULL_HANDLE;
};

// SPIR-V of the three stages; miss and closest_hit may be empty (a ray-generation shader that
// traces no ray). The ray-generation shader is group 0, the miss shader group 1 (miss index
// 0), the closest-hit shader a triangle hit group (hit record 0: traceRayEXT with
// sbtRecordOffset 0 and sbtRecordStride 0 reaches it from every instance and geometry).
struct RayTracingShaders {
  std::vector<uint32_t> raygen, miss, closest_hit;
};
// GLSL of the three stages, compiled by the project's compiler (includes against the library
// root, SPIR-V cache). Empty text: no such stage.
struct RayTracingSources {
  std::string name;  // shown in compile errors
  std::string raygen, miss, closest_hit;
  std::vector<std::pair<std::string, std::string>> defines;
};
RayTracingShaders compile_ray_tracing(Compiler& compiler, const RayTracingSources& sources);

class RayTracingKernel {
 public:
  RayTracingKernel(Context& ctx, std::string name, const RayTracingShaders& shaders,
                   std::vector<BufferBinding> buffers,
                   std::vector<AccelerationStructureDescriptor> structures = {},
                   uint32_t push_constant_bytes = 0);
  ~RayTracingKernel();
  RayTracingKernel(const RayTracingKernel&) = delete;
  RayTracingKernel& operator=(const RayTracingKernel&) = delete;

  // vkCmdTraceRaysKHR(width, height, 1), then the shaders' writes made visible to the host;
  // waits, throws TimeoutError after timeout_s (the context is then poisoned, as for compute).
  void run(uint32_t width, uint32_t height, std::span<const std::byte> push = {},
           double timeout_s = default_timeout_seconds());
  const std::string& name() const { return name_; }

 private:
  // The constructor's steps after the layout.
  uint32_t create_pipeline(const RayTracingShaders& shaders);
  void create_binding_table(uint32_t groups, bool has_miss, bool has_hit);

  Context& ctx_;
  std::string name_;
  std::unique_ptr<RtApi> api_;
  uint32_t push_bytes_;
  VkShaderStageFlags stages_ = 0;
  std::vector<VkShaderModule> modules_;
  DescriptorSets sets_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Buffer sbt_;
  VkStridedDeviceAddressRegionKHR raygen_{}, miss_{}, hit_{}, callable_{};
  uint32_t max_width_ = 0, max_height_ = 0;
  uint64_t max_invocations_ = 0;
};

}  // namespace sc
