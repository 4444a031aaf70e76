// Images and samplers for kernels: 2D and 2D-array images of float, UNORM, D32 depth and BC5
// formats uploaded from C++ data, and samplers (nearest / linear, clamp-to-edge / border,
// optional depth comparison such as GREATER_OR_EQUAL for Reverse-Z).
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <span>

#include "harness/vulkan/context.h"

namespace sc {

struct ImageDesc {
  VkFormat format = VK_FORMAT_R32_SFLOAT;
  uint32_t width = 1, height = 1, layers = 1;
  bool array = false;  // a 2D-array view (sampler2DArray, sampler2DArrayShadow) even for one layer
};

// Bytes per texel, or per 4x4 block for block-compressed formats.
size_t format_bytes(VkFormat f);
bool format_is_block_compressed(VkFormat f);
bool format_is_depth(VkFormat f);

class Image {
 public:
  // Uploads `texels`, layer after layer, rows tightly packed (block rows for BC formats).
  Image(Context& ctx, const ImageDesc& desc, std::span<const std::byte> texels);
  ~Image();
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;
  // The image's texels replaced by `texels` (the constructor's layout and size). The device
  // must be done with the image: every dispatch or draw that read it waited for.
  void upload(std::span<const std::byte> texels);
  VkImageView view() const { return view_; }
  const ImageDesc& desc() const { return desc_; }

 private:
  Context& ctx_;
  ImageDesc desc_;
  VkImage image_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
};

struct SamplerDesc {
  VkFilter filter = VK_FILTER_NEAREST;
  VkSamplerAddressMode address = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  VkBorderColor border = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
  bool compare = false;
  VkCompareOp compare_op = VK_COMPARE_OP_GREATER_OR_EQUAL;  // Reverse-Z: lit when ref >= texel
};

class Sampler {
 public:
  Sampler(Context& ctx, const SamplerDesc& desc);
  ~Sampler();
  Sampler(const Sampler&) = delete;
  Sampler& operator=(const Sampler&) = delete;
  VkSampler handle() const { return sampler_; }
  const SamplerDesc& desc() const { return desc_; }

 private:
  Context& ctx_;
  SamplerDesc desc_;
  VkSampler sampler_ = VK_NULL_HANDLE;
};

// A combined image sampler at (set, binding), as the library declares them.
struct ImageBinding {
  uint32_t set, binding;
  const Image* image;
  const Sampler* sampler;
  uint32_t element = 0;  // of an array binding (ImageDescriptor::element)
};

}  // namespace sc
