#include "harness/vulkan/host_image.h"

#include <memory>

#include <algorithm>
#include <functional>
#include <map>

#include "harness/core/error.h"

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

}  // namespace

void run_image_kernel(Context& ctx, const std::string& name, const std::vector<uint32_t>& spirv,
                      const std::vector<BufferBinding>& buffers, const std::vector<HostImageBinding>& images,
                      uint64_t invocations, std::span<const std::byte> push, double timeout_s) {
  VkDevice dev = ctx.device();
  // Everything created here is destroyed at the end of the call, in reverse order.
  std::vector<std::function<void()>> cleanup;
  struct Cleanup {
    std::vector<std::function<void()>>& c;
    ~Cleanup() { for (auto it = c.rbegin(); it != c.rend(); ++it) (*it)(); }
  } guard{cleanup};

  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = spirv.size() * 4;
  mi.pCode = spirv.data();
  VkShaderModule module;
  vk_check(vkCreateShaderModule(dev, &mi, nullptr, &module), "vkCreateShaderModule");
  cleanup.push_back([=] { vkDestroyShaderModule(dev, module, nullptr); });

  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = si.minFilter = VK_FILTER_NEAREST;
  si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  VkSampler sampler;
  vk_check(vkCreateSampler(dev, &si, nullptr, &sampler), "vkCreateSampler");
  cleanup.push_back([=] { vkDestroySampler(dev, sampler, nullptr); });

  // Storage images, or sampled ones read with texelFetch, all in GENERAL (they are uploaded
  // and read back around the dispatch).
  std::vector<ImageDescriptor> descriptors;
  for (const auto& b : images)
    descriptors.push_back({b.set, b.binding,
                           b.sampled ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                           b.image->view(), b.sampled ? sampler : VK_NULL_HANDLE, VK_IMAGE_LAYOUT_GENERAL, b.element});
  auto sets = std::make_unique<DescriptorSets>(ctx, buffers, descriptors, VK_SHADER_STAGE_COMPUTE_BIT);
  VkPushConstantRange pr{VK_SHADER_STAGE_COMPUTE_BIT, 0, uint32_t(push.size())};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = uint32_t(sets->layouts().size());
  pli.pSetLayouts = sets->layouts().data();
  pli.pushConstantRangeCount = push.empty() ? 0 : 1;
  pli.pPushConstantRanges = &pr;
  VkPipelineLayout pipeline_layout;
  vk_check(vkCreatePipelineLayout(dev, &pli, nullptr, &pipeline_layout), "vkCreatePipelineLayout");
  cleanup.push_back([=] { vkDestroyPipelineLayout(dev, pipeline_layout, nullptr); });
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module;
  ci.stage.pName = "main";
  ci.layout = pipeline_layout;
  VkPipeline pipeline;
  vk_check(vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline), "vkCreateComputePipelines");
  cleanup.push_back([=] { vkDestroyPipeline(dev, pipeline, nullptr); });

  VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  cpi.queueFamilyIndex = ctx.queue_family();
  VkCommandPool cmd_pool;
  vk_check(vkCreateCommandPool(dev, &cpi, nullptr, &cmd_pool), "vkCreateCommandPool");
  cleanup.push_back([=] { vkDestroyCommandPool(dev, cmd_pool, nullptr); });
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = cmd_pool;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = 1;
  VkCommandBuffer cb;
  vk_check(vkAllocateCommandBuffers(dev, &cai, &cb), "vkAllocateCommandBuffers");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(cb, &bi), "vkBeginCommandBuffer");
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
  vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
  sets->bind(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout);
  if (!push.empty()) vkCmdPushConstants(cb, pipeline_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, uint32_t(push.size()), push.data());
  const uint64_t groups = (invocations + 255) / 256;
  const uint64_t max_x = ctx.limits().maxComputeWorkGroupCount[0];
  const uint64_t gx = std::max<uint64_t>(1, std::min(groups, max_x)), gy = (groups + gx - 1) / gx;
  if (invocations) vkCmdDispatch(cb, uint32_t(gx), uint32_t(gy), 1);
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
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  vk_check(vkEndCommandBuffer(cb), "vkEndCommandBuffer");

  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence;
  vk_check(vkCreateFence(dev, &fi, nullptr, &fence), "vkCreateFence");
  cleanup.push_back([=] { vkDestroyFence(dev, fence, nullptr); });
  try {
    ctx.submit_and_wait(cb, fence, timeout_s, "kernel " + name);
  } catch (const TimeoutError&) {
    cleanup.clear();  // nothing may be destroyed while the device still runs the kernel
    (void)sets.release();
    throw;
  }
}

}  // namespace sc
