#include "harness/vulkan/image.h"

#include <cstring>

#include "harness/core/error.h"
#include "harness/vulkan/buffer.h"
#include "harness/vulkan/submission.h"

namespace sc {

size_t format_bytes(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R8_UNORM: return 1;
    case VK_FORMAT_R8G8_UNORM: return 2;
    case VK_FORMAT_R8G8B8A8_UNORM: case VK_FORMAT_A2B10G10R10_UNORM_PACK32:
    case VK_FORMAT_R32_SFLOAT: case VK_FORMAT_D32_SFLOAT: return 4;
    case VK_FORMAT_R32G32_SFLOAT: return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    case VK_FORMAT_BC5_UNORM_BLOCK: case VK_FORMAT_BC5_SNORM_BLOCK: return 16;  // per 4x4 block
    default: throw Error("texture format " + std::to_string(int(f)) + " not supported by the harness");
  }
}

bool format_is_block_compressed(VkFormat f) {
  return f == VK_FORMAT_BC5_UNORM_BLOCK || f == VK_FORMAT_BC5_SNORM_BLOCK;
}
bool format_is_depth(VkFormat f) { return f == VK_FORMAT_D32_SFLOAT; }

namespace {

struct Upload {
  VkImage image;
  VkBuffer staging;
  const ImageDesc* desc;
  VkImageAspectFlags aspect;
};

void record_upload(VkCommandBuffer cb, const Upload& u) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = u.image;
  b.subresourceRange = {u.aspect, 0, 1, 0, u.desc->layers};
  b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                       nullptr, 0, nullptr, 1, &b);
  VkBufferImageCopy region{};
  region.imageSubresource = {u.aspect, 0, 0, u.desc->layers};
  region.imageExtent = {u.desc->width, u.desc->height, 1};
  vkCmdCopyBufferToImage(cb, u.staging, u.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  b.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                       nullptr, 0, nullptr, 1, &b);
}

}  // namespace

namespace {

VkImageAspectFlags aspect_of(VkFormat f) {
  return format_is_depth(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

void check_upload_size(const ImageDesc& desc, size_t bytes) {
  const size_t expected = format_is_block_compressed(desc.format)
                              ? size_t((desc.width + 3) / 4) * ((desc.height + 3) / 4) * desc.layers * 16
                              : size_t(desc.width) * desc.height * desc.layers * format_bytes(desc.format);
  if (bytes != expected)
    throw Error("image upload of " + std::to_string(bytes) + " bytes, the image needs " + std::to_string(expected));
}

}  // namespace

Image::Image(Context& ctx, const ImageDesc& desc, std::span<const std::byte> texels) : ctx_(ctx), desc_(desc) {
  const VkImageAspectFlags aspect = aspect_of(desc.format);
  check_upload_size(desc, texels.size());
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = desc.format;
  ci.extent = {desc.width, desc.height, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = desc.layers;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  vk_check(vkCreateImage(ctx.device(), &ci, nullptr, &image_), "vkCreateImage");
  memory_ = ctx.bind_image_memory(image_, "a texture");
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = image_;
  vi.viewType = (desc.array || desc.layers > 1) ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D;
  vi.format = desc.format;
  vi.subresourceRange = {aspect, 0, 1, 0, desc.layers};
  vk_check(vkCreateImageView(ctx.device(), &vi, nullptr, &view_), "vkCreateImageView");
  upload(texels);
}

void Image::upload(std::span<const std::byte> texels) {
  check_upload_size(desc_, texels.size());
  Buffer staging(ctx_, texels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
  std::memcpy(staging.data(), texels.data(), texels.size());
  // From UNDEFINED: the copy writes every texel of every layer, so nothing of the old contents
  // needs keeping.
  const Upload u{image_, staging.handle(), &desc_, aspect_of(desc_.format)};
  submit_and_wait(ctx_, [&](VkCommandBuffer cb) { record_upload(cb, u); });
}

Image::~Image() {
  if (ctx_.poisoned()) return;
  vkDestroyImageView(ctx_.device(), view_, nullptr);
  vkDestroyImage(ctx_.device(), image_, nullptr);
  vkFreeMemory(ctx_.device(), memory_, nullptr);
}

Sampler::Sampler(Context& ctx, const SamplerDesc& desc) : ctx_(ctx), desc_(desc) {
  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = si.minFilter = desc.filter;
  si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  si.addressModeU = si.addressModeV = si.addressModeW = desc.address;
  si.borderColor = desc.border;
  si.compareEnable = desc.compare ? VK_TRUE : VK_FALSE;
  si.compareOp = desc.compare_op;
  si.maxLod = 0.0f;
  vk_check(vkCreateSampler(ctx.device(), &si, nullptr, &sampler_), "vkCreateSampler");
}

Sampler::~Sampler() {
  if (!ctx_.poisoned()) vkDestroySampler(ctx_.device(), sampler_, nullptr);
}

}  // namespace sc
