// Compute kernels: typed std430 buffers (harness/vulkan/buffer.h), a uniform buffer, push
// constants, any dispatch size, readback, and a fence wait with a time limit
// (harness/vulkan/time_limit.h).
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <functional>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "harness/vulkan/buffer.h"
#include "harness/vulkan/context.h"
#include "harness/vulkan/image.h"
#include "harness/vulkan/submission.h"
#include "harness/vulkan/time_limit.h"

namespace sc {

// An image descriptor of any kind: a combined image sampler or a storage image, in the
// layout the kernel finds it in.
struct ImageDescriptor {
  uint32_t set, binding;
  VkDescriptorType type;  // COMBINED_IMAGE_SAMPLER or STORAGE_IMAGE
  VkImageView view;
  VkSampler sampler;      // VK_NULL_HANDLE for storage images
  VkImageLayout layout;
  // The element of an array binding (bindings.glsl's textures[N]): the binding gets as many
  // descriptors as its highest element + 1, and each of them must be given.
  uint32_t element = 0;
};
std::vector<ImageDescriptor> descriptors_of(const std::vector<ImageBinding>& images);

// An acceleration-structure descriptor (bindings.glsl's `tlas`), for ray-tracing kernels.
struct AccelerationStructureDescriptor {
  uint32_t set, binding;
  VkAccelerationStructureKHR handle;
};

// Descriptor set layouts, pool and sets for buffers and images, one layout per set index up to
// the highest used (unused ones empty): shared by compute, fragment and image kernels.
class DescriptorSets {
 public:
  DescriptorSets(Context& ctx, const std::vector<BufferBinding>& buffers,
                 const std::vector<ImageBinding>& images, VkShaderStageFlags stages)
      : DescriptorSets(ctx, buffers, descriptors_of(images), stages) {}
  DescriptorSets(Context& ctx, const std::vector<BufferBinding>& buffers,
                 const std::vector<ImageDescriptor>& images, VkShaderStageFlags stages,
                 const std::vector<AccelerationStructureDescriptor>& structures = {});
  ~DescriptorSets();
  DescriptorSets(const DescriptorSets&) = delete;
  DescriptorSets& operator=(const DescriptorSets&) = delete;
  const std::vector<VkDescriptorSetLayout>& layouts() const { return layouts_; }
  void bind(VkCommandBuffer cb, VkPipelineBindPoint point, VkPipelineLayout layout) const;

 private:
  // The constructor's steps: a layout per set index, then the pool and sets, then the writes.
  void create_layout(uint32_t set, const std::vector<BufferBinding>& buffers, const std::vector<ImageDescriptor>& images,
                     const std::vector<AccelerationStructureDescriptor>& structures, VkShaderStageFlags stages);
  void allocate(const std::vector<BufferBinding>& buffers, const std::vector<ImageDescriptor>& images,
                const std::vector<AccelerationStructureDescriptor>& structures);
  void write(const std::vector<BufferBinding>& buffers, const std::vector<ImageDescriptor>& images,
             const std::vector<AccelerationStructureDescriptor>& structures);

  Context& ctx_;
  std::vector<VkDescriptorSetLayout> layouts_;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> sets_;
};

// A pipeline layout over `sets` with one push-constant range of `push_constant_bytes` for
// `stages` (none when 0).
VkPipelineLayout create_pipeline_layout(Context& ctx, const DescriptorSets& sets, VkShaderStageFlags stages,
                                        uint32_t push_constant_bytes);

// Commands recorded around one dispatch, in its command buffer: `before` runs ahead of the
// pipeline's binding (uploads into images), `after` behind the dispatch (readback copies,
// whose transfer writes the closing barrier then makes visible to the host as well).
struct AroundDispatch {
  std::function<void(VkCommandBuffer)> before, after;
};

// The one compute pipeline of the harness: generated kernels, scene kernels and image kernels
// (host_image.h) all dispatch through it.
class ComputeKernel {
 public:
  // `local_size_x` must equal the shader's; invocations are numbered
  //   gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * local_size_x
  // so any count fits under the device's per-dimension workgroup limit.
  ComputeKernel(Context& ctx, std::string name, const std::vector<uint32_t>& spirv,
                std::vector<BufferBinding> bindings, uint32_t push_constant_bytes = 0,
                uint32_t local_size_x = 256, std::vector<ImageBinding> images = {})
      : ComputeKernel(ctx, std::move(name), spirv, bindings, descriptors_of(images), push_constant_bytes,
                      local_size_x) {}
  // Images of any kind (storage images, images in GENERAL layout).
  ComputeKernel(Context& ctx, std::string name, const std::vector<uint32_t>& spirv,
                const std::vector<BufferBinding>& bindings, const std::vector<ImageDescriptor>& images,
                uint32_t push_constant_bytes, uint32_t local_size_x);
  ~ComputeKernel();
  ComputeKernel(const ComputeKernel&) = delete;
  ComputeKernel& operator=(const ComputeKernel&) = delete;

  // Records and submits one dispatch of `invocations`; returns a ticket for wait().
  // At most kInFlight submissions may be outstanding.
  int submit(uint64_t invocations, std::span<const std::byte> push = {}, const AroundDispatch& around = {});
  // Waits for a submission; throws TimeoutError after `timeout_s`.
  void wait(int ticket, double timeout_s = default_timeout_seconds());
  // submit + wait.
  void run(uint64_t invocations, std::span<const std::byte> push = {},
           double timeout_s = default_timeout_seconds(), const AroundDispatch& around = {});

  const std::string& name() const { return name_; }
  static constexpr int kInFlight = 2;

 private:
  // The dispatch grid of `invocations`: x up to the device's limit, then rows of it.
  std::array<uint32_t, 2> grid(uint64_t invocations) const;

  Context& ctx_;
  std::string name_;
  uint32_t local_size_x_, push_bytes_;
  VkShaderModule module_ = VK_NULL_HANDLE;
  DescriptorSets sets_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Submission submission_;
  std::array<uint64_t, kInFlight> sizes_{};
};

// A shader module of `spirv` (its words), destroyed by the caller.
VkShaderModule create_shader_module(Context& ctx, const std::vector<uint32_t>& spirv);

// Push-constant bytes of a trivially copyable value.
template <class T>
std::span<const std::byte> push_bytes(const T& value) {
  return std::as_bytes(std::span<const T, 1>(&value, 1));
}

}  // namespace sc
