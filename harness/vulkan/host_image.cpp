#include "harness/vulkan/host_image.h"

#include "harness/core/error.h"
#include "harness/vulkan/image.h"

namespace sc {

HostImage::HostImage(Context& ctx, VkFormat format, uint32_t width, uint32_t height, uint32_t texel_bytes)
    : ctx_(ctx), format_(format), width_(width), height_(height),
      staging_(ctx, VkDeviceSize(width) * height * texel_bytes,
               VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT) {
  VkImageCreateInfo ii{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ii.imageType = VK_IMAGE_TYPE_2D;
  ii.format = format;
  ii.extent = {width, height, 1};
  ii.mipLevels = 1;
  ii.arrayLayers = 1;
  ii.samples = VK_SAMPLE_COUNT_1_BIT;
  ii.tiling = VK_IMAGE_TILING_OPTIMAL;
  ii.usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
             VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  vk_check(vkCreateImage(ctx.device(), &ii, nullptr, &image_), "vkCreateImage");
  memory_ = ctx.bind_image_memory(image_, "an image");
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = image_;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vk_check(vkCreateImageView(ctx.device(), &vi, nullptr, &view_), "vkCreateImageView");
}

HostImage::~HostImage() {
  if (ctx_.poisoned()) return;
  vkDestroyImageView(ctx_.device(), view_, nullptr);
  vkDestroyImage(ctx_.device(), image_, nullptr);
  vkFreeMemory(ctx_.device(), memory_, nullptr);
}

namespace {

void barrier(VkCommandBuffer cb, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src,
             VkAccessFlags dst, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = src;
  b.dstAccessMask = dst;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cb, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

// Each image's host copy into the image, in GENERAL for the dispatch (storage images and
// sampled ones read with texelFetch alike).
void upload(VkCommandBuffer cb, const std::vector<HostImageBinding>& images) {
  for (const auto& b : images) {
    const HostImage& im = *b.image;
    barrier(cb, im.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
            VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {im.width(), im.height(), 1};
    vkCmdCopyBufferToImage(cb, im.staging().handle(), im.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
    barrier(cb, im.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL,
            VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT,
            VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  }
}

// What the dispatch left in each image, back into its host copy.
void read_back(VkCommandBuffer cb, const std::vector<HostImageBinding>& images) {
  for (const auto& b : images) {
    const HostImage& im = *b.image;
    barrier(cb, im.handle(), VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
            VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
            VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {im.width(), im.height(), 1};
    vkCmdCopyImageToBuffer(cb, im.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, im.staging().handle(), 1, &copy);
  }
}

}  // namespace

void run_image_kernel(Context& ctx, const std::string& name, const std::vector<uint32_t>& spirv,
                      const std::vector<BufferBinding>& buffers, const std::vector<HostImageBinding>& images,
                      uint64_t invocations, std::span<const std::byte> push, double timeout_s) {
  // Sampled images are read with texelFetch: nearest, clamped, as a sampler must be given.
  Sampler nearest(ctx, {VK_FILTER_NEAREST});
  std::vector<ImageDescriptor> descriptors;
  for (const auto& b : images)
    descriptors.push_back({b.set, b.binding,
                           b.sampled ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                           b.image->view(), b.sampled ? nearest.handle() : VK_NULL_HANDLE, VK_IMAGE_LAYOUT_GENERAL,
                           b.element});
  // On a timeout the kernel, its descriptors and the sampler are left to the poisoned context
  // (their destructors skip it): the device may still be running the dispatch.
  ComputeKernel kernel(ctx, name, spirv, buffers, descriptors, uint32_t(push.size()), 256);
  kernel.run(invocations, push, timeout_s,
             {[&](VkCommandBuffer cb) { upload(cb, images); }, [&](VkCommandBuffer cb) { read_back(cb, images); }});
}

}  // namespace sc
