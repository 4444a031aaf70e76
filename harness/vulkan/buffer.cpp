#include "harness/vulkan/buffer.h"

#include <sys/mman.h>

#include "harness/core/error.h"

namespace sc {

Buffer::Buffer(Context& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage, bool host_visible)
    : ctx_(&ctx), size_(bytes) {
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = bytes;
  bi.usage = usage;
  // Only where the feature is on: the usage bit without it is invalid usage.
  if ((usage & VK_BUFFER_USAGE_STORAGE_BUFFER_BIT) && ctx.buffer_device_address())
    bi.usage |= VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  vk_check(vkCreateBuffer(ctx.device(), &bi, nullptr, &buffer_), "vkCreateBuffer");
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
  const auto visible = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  uint32_t type = UINT32_MAX;
  if (host_visible) {
    type = ctx.find_memory_type(req.memoryTypeBits, visible | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    if (type == UINT32_MAX) type = ctx.find_memory_type(req.memoryTypeBits, visible);
    if (type == UINT32_MAX) throw Error("no host-visible coherent memory for a buffer");
  } else {
    type = ctx.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (type == UINT32_MAX) type = ctx.find_memory_type(req.memoryTypeBits, 0);
    if (type == UINT32_MAX) throw Error("no memory type for a device-local buffer");
  }
  VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
  flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  if (bi.usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) ai.pNext = &flags;
  vk_check(vkAllocateMemory(ctx.device(), &ai, nullptr, &memory_), "vkAllocateMemory");
  vk_check(vkBindBufferMemory(ctx.device(), buffer_, memory_, 0), "vkBindBufferMemory");
  if (host_visible) vk_check(vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
  // On a CPU device the mapped memory is ordinary process memory, touched first when the
  // domain is written into it: measured on the CI machine kind, filling a fresh 8 MiB input
  // takes 22-50 ms and filling it again 2.5-4.5 ms, so the page faults are most of a small
  // run's set-up. Transparent huge pages (2 MiB faults instead of 4 KiB; "madvise" mode is the
  // common default) take most of them away. Advice only: an error (no THP, a kernel without
  // it) changes nothing, and a GPU's mapped memory is left alone.
  if (host_visible && ctx.info().is_lavapipe() && size_ >= (size_t(2) << 20)) {
    const uintptr_t page = 4096, begin = (uintptr_t(mapped_) + page - 1) & ~(page - 1),
                    end = (uintptr_t(mapped_) + size_) & ~(page - 1);
    if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = o.ctx_; buffer_ = o.buffer_; memory_ = o.memory_; size_ = o.size_; mapped_ = o.mapped_;
    o.ctx_ = nullptr; o.buffer_ = VK_NULL_HANDLE; o.memory_ = VK_NULL_HANDLE; o.mapped_ = nullptr;
    o.size_ = 0;
  }
  return *this;
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
  if (!ctx_ || ctx_->poisoned()) return;
  if (buffer_) vkDestroyBuffer(ctx_->device(), buffer_, nullptr);
  if (memory_) vkFreeMemory(ctx_->device(), memory_, nullptr);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
}

VkDeviceAddress Buffer::device_address() const {
  if (!ctx_->buffer_device_address())
    throw Error("device " + ctx_->info().name + " has no bufferDeviceAddress: buffer pointers (GeometryInfo) cannot be made");
  VkBufferDeviceAddressInfo info{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
  info.buffer = buffer_;
  return vkGetBufferDeviceAddress(ctx_->device(), &info);
}

Buffer uniform_buffer(Context& ctx, size_t bytes) {
  return Buffer(ctx, VkDeviceSize(bytes ? bytes : 16), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
}

}  // namespace sc
