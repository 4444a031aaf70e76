#include "harness/vulkan/raytracing.h"

#include <algorithm>
#include <cstring>

#include "harness/core/error.h"
#include "harness/vulkan/submission.h"

namespace sc {

// The KHR entry points, from vkGetDeviceProcAddr (the loader exports none of them).
class RtApi {
 public:
  explicit RtApi(const Context& ctx) {
    if (!ctx.ray_tracing_enabled())
      throw Error("ray tracing is not enabled on " + ctx.info().name + ": " + ctx.ray_tracing_missing());
    VkDevice d = ctx.device();
    load(d, build_sizes, "vkGetAccelerationStructureBuildSizesKHR");
    load(d, create_structure, "vkCreateAccelerationStructureKHR");
    load(d, destroy_structure, "vkDestroyAccelerationStructureKHR");
    load(d, structure_address, "vkGetAccelerationStructureDeviceAddressKHR");
    load(d, cmd_build, "vkCmdBuildAccelerationStructuresKHR");
    load(d, create_pipelines, "vkCreateRayTracingPipelinesKHR");
    load(d, group_handles, "vkGetRayTracingShaderGroupHandlesKHR");
    load(d, cmd_trace, "vkCmdTraceRaysKHR");
  }
  PFN_vkGetAccelerationStructureBuildSizesKHR build_sizes = nullptr;
  PFN_vkCreateAccelerationStructureKHR create_structure = nullptr;
  PFN_vkDestroyAccelerationStructureKHR destroy_structure = nullptr;
  PFN_vkGetAccelerationStructureDeviceAddressKHR structure_address = nullptr;
  PFN_vkCmdBuildAccelerationStructuresKHR cmd_build = nullptr;
  PFN_vkCreateRayTracingPipelinesKHR create_pipelines = nullptr;
  PFN_vkGetRayTracingShaderGroupHandlesKHR group_handles = nullptr;
  PFN_vkCmdTraceRaysKHR cmd_trace = nullptr;

 private:
  template <class F>
  static void load(VkDevice d, F& f, const char* name) {
    f = reinterpret_cast<F>(vkGetDeviceProcAddr(d, name));
    if (!f) throw Error(std::string("vkGetDeviceProcAddr(") + name + ") returned no function");
  }
};

namespace {

VkDeviceAddress align_up(VkDeviceAddress x, VkDeviceSize alignment) {
  return alignment > 1 ? (x + alignment - 1) / alignment * alignment : x;
}

void memory_barrier(VkCommandBuffer cb, VkPipelineStageFlags src_stage, VkAccessFlags src,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst) {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = src;
  mb.dstAccessMask = dst;
  vkCmdPipelineBarrier(cb, src_stage, dst_stage, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

// A buffer whose device address is rounded up to `alignment` inside it: Vulkan guarantees a
// buffer's address only the alignment of its memory requirements, while scratch memory, the
// instance array and shader binding tables have alignments of their own.
struct AlignedBuffer {
  Buffer buffer;
  VkDeviceAddress address = 0;  // aligned
  VkDeviceSize offset = 0;      // of `address` inside the buffer
  AlignedBuffer(Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage, VkDeviceSize alignment, bool host_visible)
      : buffer(ctx, bytes + std::max<VkDeviceSize>(alignment, 1), usage | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
               host_visible) {
    const VkDeviceAddress base = buffer.device_address();
    address = align_up(base, alignment);
    offset = address - base;
  }
  std::byte* data() const { return static_cast<std::byte*>(buffer.data()) + offset; }
};

}  // namespace


RayTracingShaders compile_ray_tracing(Compiler& compiler, const RayTracingSources& src) {
  RayTracingShaders out;
  const auto compile = [&](const std::string& text, Stage stage, std::vector<uint32_t>& into) {
    if (!text.empty())
      into = compiler.compile({src.name + " (" + stage_name(stage) + ")", text, stage, src.defines});
  };
  compile(src.raygen, Stage::raygen, out.raygen);
  compile(src.miss, Stage::miss, out.miss);
  compile(src.closest_hit, Stage::closest_hit, out.closest_hit);
  return out;
}

// ---- Acceleration structures -------------------------------------------------------------

// What the builds of one scene need until their submission finished: the build infos, their
// geometries and ranges, the scratch and the instance array.
struct RayTracingScene::Build {
  VkDeviceSize scratch_alignment = 0;
  std::vector<AlignedBuffer> scratch;
  std::vector<std::vector<VkAccelerationStructureGeometryKHR>> geometries;
  std::vector<std::vector<VkAccelerationStructureBuildRangeInfoKHR>> ranges;
  std::vector<VkAccelerationStructureBuildGeometryInfoKHR> bottom;
  std::unique_ptr<AlignedBuffer> instances;
  VkAccelerationStructureGeometryKHR top_geometry{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
  VkAccelerationStructureBuildGeometryInfoKHR top{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
  VkAccelerationStructureBuildRangeInfoKHR top_range{};
};

RayTracingScene::RayTracingScene(Context& ctx, const std::vector<std::vector<RtGeometry>>& blases,
                                 const std::vector<RtInstance>& instances, double timeout_s)
    : ctx_(ctx), api_(std::make_unique<RtApi>(ctx)) {
  if (blases.empty() || instances.empty()) throw Error("a ray-tracing scene needs a BLAS and an instance");
  Build build;
  build.scratch_alignment =
      query_ray_tracing(ctx.physical_device()).structures.minAccelerationStructureScratchOffsetAlignment;
  build.scratch.reserve(blases.size() + 1);
  upload_geometries(blases);
  add_bottom_levels(build, blases);
  add_top_level(build, instances);
  submit(build, timeout_s);
}

// Vertex and index buffers (read by the BLAS build and, through GeometryInfo's device
// addresses, by interpolate_hit).
void RayTracingScene::upload_geometries(const std::vector<std::vector<RtGeometry>>& blases) {
  const VkBufferUsageFlags input_usage = VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR |
                                         VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
  uint32_t geometry_count = 0;
  for (size_t b = 0; b < blases.size(); ++b) {
    if (blases[b].empty()) throw Error("BLAS " + std::to_string(b) + " has no geometry");
    first_geometry_.push_back(geometry_count);
    for (const RtGeometry& g : blases[b]) {
      const std::string where = "BLAS " + std::to_string(b) + ", geometry " + std::to_string(&g - blases[b].data());
      if (g.indices.empty() || g.indices.size() % 3 != 0)
        throw Error(where + ": the index count must be a positive multiple of 3");
      if (g.vertex_stride < 3 * sizeof(float) || g.vertices.empty() || g.vertices.size() % g.vertex_stride != 0)
        throw Error(where + ": the vertex bytes must be a positive multiple of a stride of at least 12 bytes");
      const size_t vertex_count = g.vertices.size() / g.vertex_stride;
      for (uint32_t i : g.indices)
        if (i >= vertex_count) throw Error(where + ": index " + std::to_string(i) + " past the vertices");
      geometry_buffers_.emplace_back(ctx_, g.vertices.size(), input_usage);
      std::memcpy(geometry_buffers_.back().data(), g.vertices.data(), g.vertices.size());
      geometry_buffers_.emplace_back(ctx_, g.indices.size() * sizeof(uint32_t), input_usage);
      std::memcpy(geometry_buffers_.back().data(), g.indices.data(), g.indices.size() * sizeof(uint32_t));
      ++geometry_count;
    }
  }
}

// Creates the structure of `info` (its sizes from the primitive counts) and its scratch.
VkAccelerationStructureKHR RayTracingScene::create_structure(Build& build, VkAccelerationStructureBuildGeometryInfoKHR& info,
                                                             const std::vector<uint32_t>& counts) {
  VkDevice dev = ctx_.device();
  VkAccelerationStructureBuildSizesInfoKHR sizes{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
  api_->build_sizes(dev, VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &info, counts.data(), &sizes);
  structure_buffers_.emplace_back(ctx_, sizes.accelerationStructureSize,
                                  VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR |
                                      VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                                  false);
  VkAccelerationStructureCreateInfoKHR ci{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR};
  ci.buffer = structure_buffers_.back().handle();
  ci.offset = 0;
  ci.size = sizes.accelerationStructureSize;
  ci.type = info.type;
  VkAccelerationStructureKHR handle = VK_NULL_HANDLE;
  vk_check(api_->create_structure(dev, &ci, nullptr, &handle), "vkCreateAccelerationStructureKHR");
  // Scratch: device-local storage, its address aligned to
  // minAccelerationStructureScratchOffsetAlignment. One per build, so that the BLAS builds
  // of one command never share scratch memory.
  build.scratch.emplace_back(ctx_, sizes.buildScratchSize, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, build.scratch_alignment,
                             false);
  info.dstAccelerationStructure = handle;
  info.scratchData.deviceAddress = build.scratch.back().address;
  return handle;
}

// Bottom level: one triangle geometry per RtGeometry, positions at offset 0 of the 56-byte
// vertex, uint indices, no transform.
void RayTracingScene::add_bottom_levels(Build& build, const std::vector<std::vector<RtGeometry>>& blases) {
  auto& geometries = build.geometries;
  auto& ranges = build.ranges;
  auto& builds = build.bottom;
  geometries.resize(blases.size());
  ranges.resize(blases.size());
  builds.resize(blases.size());
  size_t next = 0;
  for (size_t b = 0; b < blases.size(); ++b) {
    std::vector<uint32_t> counts;
    for (const RtGeometry& g : blases[b]) {
      const uint32_t k = uint32_t(next++);
      VkAccelerationStructureGeometryKHR geo{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
      geo.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
      geo.flags = VK_GEOMETRY_OPAQUE_BIT_KHR;  // no any-hit shader
      VkAccelerationStructureGeometryTrianglesDataKHR& t = geo.geometry.triangles;
      t.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR;
      t.vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;  // mandatory as a vertex format for builds
      t.vertexData.deviceAddress = geometry_buffers_[2 * k].device_address();
      t.vertexStride = g.vertex_stride;
      t.maxVertex = uint32_t(g.vertices.size() / g.vertex_stride - 1);
      t.indexType = VK_INDEX_TYPE_UINT32;
      t.indexData.deviceAddress = geometry_buffers_[2 * k + 1].device_address();
      t.transformData.deviceAddress = 0;
      geometries[b].push_back(geo);
      const uint32_t triangles = uint32_t(g.indices.size() / 3);
      ranges[b].push_back({triangles, 0, 0, 0});
      counts.push_back(triangles);
    }
    VkAccelerationStructureBuildGeometryInfoKHR& info = builds[b];
    info = {VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
    info.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
    info.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
    info.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
    info.geometryCount = uint32_t(geometries[b].size());
    info.pGeometries = geometries[b].data();
    blas_.push_back(create_structure(build, info, counts));
  }
}

// Top level: the instance array, 16-byte aligned (VkAccelerationStructureGeometryInstancesDataKHR).
void RayTracingScene::add_top_level(Build& build, const std::vector<RtInstance>& instances) {
  VkDevice dev = ctx_.device();
  build.instances = std::make_unique<AlignedBuffer>(ctx_, instances.size() * sizeof(VkAccelerationStructureInstanceKHR),
                                                    VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR,
                                                    16, true);
  AlignedBuffer& instance_buffer = *build.instances;
  for (size_t i = 0; i < instances.size(); ++i) {
    const RtInstance& in = instances[i];
    if (in.blas >= blas_.size()) throw Error("instance " + std::to_string(i) + " names BLAS " + std::to_string(in.blas));
    VkAccelerationStructureInstanceKHR vi{};
    std::memcpy(&vi.transform.matrix[0][0], in.transform.data(), sizeof vi.transform.matrix);
    if (first_geometry_[in.blas] > 0xffffffu) throw Error("more geometries than a 24-bit instance custom index holds");
    vi.instanceCustomIndex = first_geometry_[in.blas];
    vi.mask = 0xff;
    vi.instanceShaderBindingTableRecordOffset = 0;
    vi.flags = VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR;
    VkAccelerationStructureDeviceAddressInfoKHR ai{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR};
    ai.accelerationStructure = blas_[in.blas];
    vi.accelerationStructureReference = api_->structure_address(dev, &ai);
    std::memcpy(instance_buffer.data() + i * sizeof vi, &vi, sizeof vi);
  }
  VkAccelerationStructureGeometryKHR& top = build.top_geometry;
  top.geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
  top.geometry.instances.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR;
  top.geometry.instances.arrayOfPointers = VK_FALSE;
  top.geometry.instances.data.deviceAddress = instance_buffer.address;
  VkAccelerationStructureBuildGeometryInfoKHR& top_info = build.top;
  top_info.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
  top_info.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
  top_info.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
  top_info.geometryCount = 1;
  top_info.pGeometries = &top;
  tlas_ = create_structure(build, top_info, {uint32_t(instances.size())});
  build.top_range = {uint32_t(instances.size()), 0, 0, 0};
}

// One submission: every BLAS, a barrier (the TLAS build reads them), the TLAS, a barrier
// that makes it visible to the ray-tracing stages of later submissions.
void RayTracingScene::submit(Build& build, double timeout_s) {
  std::vector<const VkAccelerationStructureBuildRangeInfoKHR*> range_pointers;
  for (const auto& r : build.ranges) range_pointers.push_back(r.data());
  const VkAccelerationStructureBuildRangeInfoKHR* top_range_pointer = &build.top_range;
  submit_and_wait(ctx_, [&](VkCommandBuffer cb) {
    api_->cmd_build(cb, uint32_t(build.bottom.size()), build.bottom.data(), range_pointers.data());
    memory_barrier(cb, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                   VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR,
                   VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                   VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR);
    api_->cmd_build(cb, 1, &build.top, &top_range_pointer);
    memory_barrier(cb, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                   VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR,
                   VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR);
  }, "the acceleration-structure build", timeout_s);
}

RtGeometryAddresses RayTracingScene::addresses(uint32_t geometry) const {
  if (geometry >= geometry_count()) throw Error("no geometry " + std::to_string(geometry) + " in the ray-tracing scene");
  return {geometry_buffers_[2 * geometry].device_address(), geometry_buffers_[2 * geometry + 1].device_address()};
}

RayTracingScene::~RayTracingScene() {
  if (ctx_.poisoned()) return;
  VkDevice dev = ctx_.device();
  if (tlas_) api_->destroy_structure(dev, tlas_, nullptr);
  for (auto b : blas_) api_->destroy_structure(dev, b, nullptr);
}

// ---- Pipeline, shader binding table, trace ------------------------------------------------

namespace {

VkShaderStageFlags stages_of(const RayTracingShaders& s) {
  if (s.raygen.empty()) throw Error("a ray-tracing kernel needs a ray-generation shader");
  VkShaderStageFlags f = VK_SHADER_STAGE_RAYGEN_BIT_KHR;
  if (!s.miss.empty()) f |= VK_SHADER_STAGE_MISS_BIT_KHR;
  if (!s.closest_hit.empty()) f |= VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR;
  return f;
}

}  // namespace

RayTracingKernel::RayTracingKernel(Context& ctx, std::string name, const RayTracingShaders& shaders,
                                   std::vector<BufferBinding> buffers,
                                   std::vector<AccelerationStructureDescriptor> structures,
                                   uint32_t push_constant_bytes)
    : ctx_(ctx), name_(std::move(name)), api_(std::make_unique<RtApi>(ctx)), push_bytes_(push_constant_bytes),
      stages_(stages_of(shaders)), sets_(ctx, buffers, std::vector<ImageDescriptor>{}, stages_, structures) {
  layout_ = create_pipeline_layout(ctx, sets_, stages_, push_constant_bytes);
  const uint32_t groups = create_pipeline(shaders);
  create_binding_table(groups, !shaders.miss.empty(), !shaders.closest_hit.empty());
  const auto& lim = ctx.limits();
  max_width_ = uint32_t(std::min<uint64_t>(uint64_t(lim.maxComputeWorkGroupCount[0]) * lim.maxComputeWorkGroupSize[0], UINT32_MAX));
  max_height_ = uint32_t(std::min<uint64_t>(uint64_t(lim.maxComputeWorkGroupCount[1]) * lim.maxComputeWorkGroupSize[1], UINT32_MAX));
  max_invocations_ = query_ray_tracing(ctx.physical_device()).pipeline.maxRayDispatchInvocationCount;
}

// The stages' modules and the pipeline; returns its group count. Groups: 0 ray generation,
// then the miss shader, then the triangle hit group.
uint32_t RayTracingKernel::create_pipeline(const RayTracingShaders& shaders) {
  VkDevice dev = ctx_.device();
  std::vector<VkPipelineShaderStageCreateInfo> stages;
  const auto add_stage = [&](const std::vector<uint32_t>& code, VkShaderStageFlagBits stage) {
    modules_.push_back(create_shader_module(ctx_, code));
    VkPipelineShaderStageCreateInfo si{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    si.stage = stage;
    si.module = modules_.back();
    si.pName = "main";
    stages.push_back(si);
    return uint32_t(stages.size() - 1);
  };
  const auto group = [](VkRayTracingShaderGroupTypeKHR type, uint32_t general, uint32_t closest_hit) {
    VkRayTracingShaderGroupCreateInfoKHR g{VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
    g.type = type;
    g.generalShader = general;
    g.closestHitShader = closest_hit;
    g.anyHitShader = VK_SHADER_UNUSED_KHR;
    g.intersectionShader = VK_SHADER_UNUSED_KHR;
    return g;
  };
  std::vector<VkRayTracingShaderGroupCreateInfoKHR> groups;
  groups.push_back(group(VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR,
                         add_stage(shaders.raygen, VK_SHADER_STAGE_RAYGEN_BIT_KHR), VK_SHADER_UNUSED_KHR));
  const bool has_miss = !shaders.miss.empty(), has_hit = !shaders.closest_hit.empty();
  if (has_miss)
    groups.push_back(group(VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR,
                           add_stage(shaders.miss, VK_SHADER_STAGE_MISS_BIT_KHR), VK_SHADER_UNUSED_KHR));
  if (has_hit)
    groups.push_back(group(VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR, VK_SHADER_UNUSED_KHR,
                           add_stage(shaders.closest_hit, VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR)));

  VkRayTracingPipelineCreateInfoKHR ci{VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
  ci.stageCount = uint32_t(stages.size());
  ci.pStages = stages.data();
  ci.groupCount = uint32_t(groups.size());
  ci.pGroups = groups.data();
  ci.maxPipelineRayRecursionDepth = 1;  // raygen traces, the hit and miss shaders do not
  ci.layout = layout_;
  vk_check(api_->create_pipelines(dev, VK_NULL_HANDLE, VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_),
           "vkCreateRayTracingPipelinesKHR");
  return uint32_t(groups.size());
}

// The shader binding table. Each region starts at a multiple of shaderGroupBaseAlignment;
// records inside a region are shaderGroupHandleSize rounded up to shaderGroupHandleAlignment
// apart; the ray-generation region's size equals its stride.
void RayTracingKernel::create_binding_table(uint32_t groups, bool has_miss, bool has_hit) {
  VkDevice dev = ctx_.device();
  const auto props = query_ray_tracing(ctx_.physical_device()).pipeline;
  const uint32_t handle_size = props.shaderGroupHandleSize;
  const VkDeviceSize base_alignment = std::max<VkDeviceSize>(props.shaderGroupBaseAlignment, 1);
  const VkDeviceSize record = align_up(handle_size, std::max<VkDeviceSize>(props.shaderGroupHandleAlignment, 1));
  const VkDeviceSize raygen_stride = align_up(record, base_alignment);
  if (raygen_stride > props.maxShaderGroupStride)
    throw Error("shader binding table: a stride of " + std::to_string(raygen_stride) + " exceeds maxShaderGroupStride");
  std::vector<uint8_t> handles(size_t(groups) * handle_size);
  vk_check(api_->group_handles(dev, pipeline_, 0, groups, handles.size(), handles.data()),
           "vkGetRayTracingShaderGroupHandlesKHR");
  const VkDeviceSize miss_offset = raygen_stride;
  const VkDeviceSize hit_offset = miss_offset + (has_miss ? align_up(record, base_alignment) : 0);
  const VkDeviceSize total = hit_offset + (has_hit ? record : 0);
  AlignedBuffer table(ctx_, total, VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR, base_alignment, true);
  std::memset(table.data(), 0, total);
  uint32_t next_group = 0;
  const auto put = [&](VkDeviceSize offset) {
    std::memcpy(table.data() + offset, handles.data() + size_t(next_group++) * handle_size, handle_size);
  };
  put(0);
  raygen_ = {table.address, raygen_stride, raygen_stride};
  if (has_miss) {
    put(miss_offset);
    miss_ = {table.address + miss_offset, record, record};
  }
  if (has_hit) {
    put(hit_offset);
    hit_ = {table.address + hit_offset, record, record};
  }
  sbt_ = std::move(table.buffer);
}

RayTracingKernel::~RayTracingKernel() {
  if (ctx_.poisoned()) return;
  VkDevice dev = ctx_.device();
  if (pipeline_) vkDestroyPipeline(dev, pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
  for (auto m : modules_) vkDestroyShaderModule(dev, m, nullptr);
}

void RayTracingKernel::run(uint32_t width, uint32_t height, std::span<const std::byte> push, double timeout_s) {
  if (push.size() != push_bytes_)
    throw Error("ray-tracing kernel " + name_ + ": push constants of " + std::to_string(push.size()) +
                " bytes, layout has " + std::to_string(push_bytes_));
  // vkCmdTraceRaysKHR's limits on the launch size.
  if (width > max_width_ || height > max_height_ || uint64_t(width) * height > max_invocations_)
    throw Error("ray-tracing kernel " + name_ + ": a launch of " + std::to_string(width) + " x " +
                std::to_string(height) + " exceeds the device's limits");
  submit_and_wait(ctx_, [&](VkCommandBuffer cb) {
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipeline_);
    sets_.bind(cb, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, layout_);
    if (push_bytes_) vkCmdPushConstants(cb, layout_, stages_, 0, push_bytes_, push.data());
    if (width && height) api_->cmd_trace(cb, &raygen_, &miss_, &hit_, &callable_, width, height, 1);
    // The shaders' storage writes, visible to the host reading the mapped memory.
    memory_barrier(cb, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR, VK_ACCESS_SHADER_WRITE_BIT,
                   VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  }, "ray-tracing kernel " + name_ + " (" + std::to_string(width) + " x " + std::to_string(height) + " rays)", timeout_s);
}

}  // namespace sc
