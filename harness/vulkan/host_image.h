// 2D images for compute kernels: storage images (a kernel writes a real R10G10B10A2_UNORM
// texel, the driver's float-to-UNORM conversion included) and sampled images read with
// texelFetch (the blue-noise texture of rand_pt).
//
// ComputeKernel (compute.h) binds buffers and sampled images (image.h) that stay on the device;
// run_image_kernel is the flow for kernels that write or read images the host must see: each
// image's host copy (a mapped staging buffer) is copied into the image before the dispatch and
// back after it, in the dispatch's own command buffer (AroundDispatch), so a test writes
// texels, dispatches, and reads texels.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "harness/vulkan/compute.h"

namespace sc {

class HostImage {
 public:
  // texel_bytes: the size of one texel of `format` (4 for R10G10B10A2 or R32_SFLOAT).
  HostImage(Context& ctx, VkFormat format, uint32_t width, uint32_t height, uint32_t texel_bytes);
  ~HostImage();
  HostImage(const HostImage&) = delete;
  HostImage& operator=(const HostImage&) = delete;

  VkImage handle() const { return image_; }
  VkImageView view() const { return view_; }
  VkFormat format() const { return format_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  // The host copy, row-major, tightly packed: uploaded before and read back after a dispatch.
  template <class T>
  std::span<T> texels() const { return staging_.as<T>(); }
  const Buffer& staging() const { return staging_; }

 private:
  Context& ctx_;
  VkFormat format_;
  uint32_t width_, height_;
  VkImage image_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  Buffer staging_;
};

struct HostImageBinding {
  uint32_t set, binding;
  HostImage* image;
  bool sampled = false;  // combined image sampler (nearest, for texelFetch); else storage image
  uint32_t element = 0;  // of an array binding (ImageDescriptor::element)
};

// Compiles nothing: runs `spirv` once over `invocations` through a ComputeKernel (local size
// 256) with buffers and images bound, images uploaded before and read back after.
void run_image_kernel(Context& ctx, const std::string& name, const std::vector<uint32_t>& spirv,
                      const std::vector<BufferBinding>& buffers, const std::vector<HostImageBinding>& images,
                      uint64_t invocations, std::span<const std::byte> push = {},
                      double timeout_s = default_timeout_seconds());

}  // namespace sc
