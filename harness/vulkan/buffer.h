// Buffers for kernels: storage, uniform and transfer buffers in host-visible memory mapped for
// the buffer's lifetime, and device-local ones for what only the device touches.
//
// Memory is host-visible and mapped: lavapipe has a single memory type (device-local,
// host-visible, coherent, cached), so a staging copy would only add time
// (../shared/docs/lavapipe.md). On a discrete GPU the same code reads device memory over the
// bus, which is slower but keeps one code path.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <span>

#include "harness/vulkan/context.h"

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

}  // namespace sc
