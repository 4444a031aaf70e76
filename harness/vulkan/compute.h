// Compute kernels: typed std430 buffers, a uniform buffer, push constants, any dispatch size,
// readback, and a fence wait with a time limit.
//
// Memory is host-visible and mapped for the buffer's lifetime: lavapipe has a single memory
// type (device-local, host-visible, coherent, cached), so a staging copy would only add time
// (../shared/docs/lavapipe.md). On a discrete GPU the same code reads device memory over the
// bus, which is slower but keeps one code path.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "harness/vulkan/context.h"
#include "harness/vulkan/image.h"

namespace sc {

class Buffer {
 public:
  Buffer() = default;
  // host_visible = false: device-local memory, never mapped (data() is null), for what only
  // the device touches: acceleration structures and their build scratch (harness/vulkan/raytracing.h).
  Buffer(Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage, bool host_visible = true);
  ~Buffer();
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  void* data() const { return mapped_; }
  template <class T>
  std::span<T> as() const {
    return {static_cast<T*>(mapped_), size_t(size_ / sizeof(T))};
  }
  VkDeviceAddress device_address() const;

 private:
  void release();
  Context* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

// Creates a storage buffer of `count` elements of T (std430: T's layout must match).
template <class T>
Buffer storage_buffer(Context& ctx, size_t count) {
  return Buffer(ctx, VkDeviceSize(count ? count : 1) * sizeof(T),
                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
}
Buffer uniform_buffer(Context& ctx, size_t bytes);

struct BufferBinding {
  uint32_t binding;
  const Buffer* buffer;
  bool uniform = false;         // uniform buffer instead of storage buffer
  uint32_t set = 0;
};

// The time limit of one function under test: SHADERCONF_TIMEOUT_S seconds, else (unset or
// empty) 30 s. A value that is not a number of seconds in (0, 86400] throws sc::Error naming
// the variable (a typo must not silently give the default).
double time_limit_seconds();

// While a TimeLimit lives, every dispatch of this thread shares its one deadline: a function
// that dispatches many chunks (or a scene function that dispatches many kernels) gets
// `seconds` in all, not per dispatch. A loop that lavapipe ends after 65,535 iterations would
// otherwise finish each chunk within a per-chunk limit and pass, only slower.
class TimeLimit {
 public:
  explicit TimeLimit(double seconds);
  ~TimeLimit();
  TimeLimit(const TimeLimit&) = delete;
  TimeLimit& operator=(const TimeLimit&) = delete;
  static bool active();

 private:
  double previous_deadline_;
};

// How long a dispatch may wait now: what is left of the active TimeLimit (at least 0), else
// time_limit_seconds().
double default_timeout_seconds();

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
  Context& ctx_;
  std::vector<VkDescriptorSetLayout> layouts_;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> sets_;
};

// A pipeline layout over `sets` with one push-constant range of `push_constant_bytes` for
// `stages` (none when 0).
VkPipelineLayout create_pipeline_layout(Context& ctx, const DescriptorSets& sets, VkShaderStageFlags stages,
                                        uint32_t push_constant_bytes);

class ComputeKernel {
 public:
  // `local_size_x` must equal the shader's; invocations are numbered
  //   gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * local_size_x
  // so any count fits under the device's per-dimension workgroup limit.
  ComputeKernel(Context& ctx, std::string name, const std::vector<uint32_t>& spirv,
                std::vector<BufferBinding> bindings, uint32_t push_constant_bytes = 0,
                uint32_t local_size_x = 256, std::vector<ImageBinding> images = {});
  ~ComputeKernel();
  ComputeKernel(const ComputeKernel&) = delete;
  ComputeKernel& operator=(const ComputeKernel&) = delete;

  // Records and submits one dispatch of `invocations`; returns a ticket for wait().
  // At most kInFlight submissions may be outstanding.
  int submit(uint64_t invocations, std::span<const std::byte> push = {});
  // Waits for a submission; throws TimeoutError after `timeout_s`.
  void wait(int ticket, double timeout_s = default_timeout_seconds());
  // submit + wait.
  void run(uint64_t invocations, std::span<const std::byte> push = {},
           double timeout_s = default_timeout_seconds());

  const std::string& name() const { return name_; }
  static constexpr int kInFlight = 2;

 private:
  Context& ctx_;
  std::string name_;
  uint32_t local_size_x_, push_bytes_;
  VkShaderModule module_ = VK_NULL_HANDLE;
  DescriptorSets sets_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  std::array<VkCommandBuffer, kInFlight> commands_{};
  std::array<VkFence, kInFlight> fences_{};
  std::array<bool, kInFlight> busy_{};
  std::array<uint64_t, kInFlight> sizes_{};
};

// Push-constant bytes of a trivially copyable value.
template <class T>
std::span<const std::byte> push_bytes(const T& value) {
  return std::as_bytes(std::span<const T, 1>(&value, 1));
}

}  // namespace sc
