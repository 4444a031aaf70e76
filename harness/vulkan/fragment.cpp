#include "harness/vulkan/fragment.h"

#include <cstdio>

#include "harness/core/error.h"

namespace sc {

std::string fullscreen_triangle_vertex_source() {
  return "#version 460\n"
         "void main() {\n"
         "    // (-1,-1), (3,-1), (-1,3): one triangle whose clipped part is the whole viewport.\n"
         "    vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);\n"
         "    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);\n"
         "}\n";
}

namespace {

uint32_t components(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R32_SFLOAT: return 1;
    case VK_FORMAT_R32G32_SFLOAT: return 2;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 4;
    default: throw Error("fragment kernel targets must be R32, RG32 or RGBA32 float");
  }
}

}  // namespace

FragmentKernel::FragmentKernel(Context& ctx, std::string name, const std::vector<uint32_t>& vertex_spirv,
                               const std::vector<uint32_t>& fragment_spirv, uint32_t width, uint32_t height,
                               std::vector<VkFormat> targets, std::vector<BufferBinding> buffers,
                               std::vector<ImageBinding> images, uint32_t push_constant_bytes)
    : ctx_(ctx), name_(std::move(name)), width_(width), height_(height), push_bytes_(push_constant_bytes),
      formats_(std::move(targets)), sets_(ctx, buffers, images, VK_SHADER_STAGE_FRAGMENT_BIT), submission_(ctx) {
  vs_ = create_shader_module(ctx, vertex_spirv);
  fs_ = create_shader_module(ctx, fragment_spirv);
  create_render_pass();
  create_targets();
  layout_ = create_pipeline_layout(ctx, sets_, VK_SHADER_STAGE_FRAGMENT_BIT, push_constant_bytes);
  create_pipeline();
}

// Colour attachments, cleared, left in TRANSFER_SRC for the readback copy.
void FragmentKernel::create_render_pass() {
  std::vector<VkAttachmentDescription> att;
  std::vector<VkAttachmentReference> refs;
  for (size_t i = 0; i < formats_.size(); ++i) {
    VkAttachmentDescription a{};
    a.format = formats_[i];
    a.samples = VK_SAMPLE_COUNT_1_BIT;
    a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    a.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    att.push_back(a);
    refs.push_back({uint32_t(i), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL});
  }
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = uint32_t(refs.size());
  sub.pColorAttachments = refs.data();
  VkSubpassDependency dep{};
  dep.srcSubpass = 0;
  dep.dstSubpass = VK_SUBPASS_EXTERNAL;
  dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  dep.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dep.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rp.attachmentCount = uint32_t(att.size());
  rp.pAttachments = att.data();
  rp.subpassCount = 1;
  rp.pSubpasses = &sub;
  rp.dependencyCount = 1;
  rp.pDependencies = &dep;
  vk_check(vkCreateRenderPass(ctx_.device(), &rp, nullptr, &pass_), "vkCreateRenderPass");
}

// One image, view and readback buffer per target, and the framebuffer over the views.
void FragmentKernel::create_targets() {
  VkDevice dev = ctx_.device();
  for (VkFormat f : formats_) {
    VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = f;
    ci.extent = {width_, height_, 1};
    ci.mipLevels = ci.arrayLayers = 1;
    ci.samples = VK_SAMPLE_COUNT_1_BIT;
    ci.tiling = VK_IMAGE_TILING_OPTIMAL;
    ci.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    VkImage img;
    vk_check(vkCreateImage(dev, &ci, nullptr, &img), "vkCreateImage");
    images_.push_back(img);
    memories_.push_back(ctx_.bind_image_memory(img, "a fragment kernel's target"));
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = f;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view;
    vk_check(vkCreateImageView(dev, &vi, nullptr, &view), "vkCreateImageView");
    views_.push_back(view);
    readback_.emplace_back(ctx_, VkDeviceSize(width_) * height_ * components(f) * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  }
  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = pass_;
  fb.attachmentCount = uint32_t(views_.size());
  fb.pAttachments = views_.data();
  fb.width = width_;
  fb.height = height_;
  fb.layers = 1;
  vk_check(vkCreateFramebuffer(dev, &fb, nullptr, &framebuffer_), "vkCreateFramebuffer");
}

// The full-screen triangle's pipeline: no vertex input, no culling, the viewport the targets'
// size, every component of every target written.
void FragmentKernel::create_pipeline() {
  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vs_;
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = fs_;
  stages[1].pName = "main";
  VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkViewport vp{0, 0, float(width_), float(height_), 0, 1};
  VkRect2D sc{{0, 0}, {width_, height_}};
  VkPipelineViewportStateCreateInfo vs{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vs.viewportCount = 1;
  vs.pViewports = &vp;
  vs.scissorCount = 1;
  vs.pScissors = &sc;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  std::vector<VkPipelineColorBlendAttachmentState> blend(formats_.size());
  for (auto& b : blend)
    b.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = uint32_t(blend.size());
  cb.pAttachments = blend.data();
  VkGraphicsPipelineCreateInfo gp{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  gp.stageCount = 2;
  gp.pStages = stages;
  gp.pVertexInputState = &vin;
  gp.pInputAssemblyState = &ia;
  gp.pViewportState = &vs;
  gp.pRasterizationState = &rs;
  gp.pMultisampleState = &ms;
  gp.pColorBlendState = &cb;
  gp.layout = layout_;
  gp.renderPass = pass_;
  vk_check(vkCreateGraphicsPipelines(ctx_.device(), VK_NULL_HANDLE, 1, &gp, nullptr, &pipeline_),
           "vkCreateGraphicsPipelines");
}

FragmentKernel::~FragmentKernel() {
  if (ctx_.poisoned()) return;
  VkDevice dev = ctx_.device();
  vkDestroyPipeline(dev, pipeline_, nullptr);
  vkDestroyPipelineLayout(dev, layout_, nullptr);
  vkDestroyFramebuffer(dev, framebuffer_, nullptr);
  for (auto v : views_) vkDestroyImageView(dev, v, nullptr);
  for (auto i : images_) vkDestroyImage(dev, i, nullptr);
  for (auto m : memories_) vkFreeMemory(dev, m, nullptr);
  vkDestroyRenderPass(dev, pass_, nullptr);
  vkDestroyShaderModule(dev, vs_, nullptr);
  vkDestroyShaderModule(dev, fs_, nullptr);
}

void FragmentKernel::run(std::span<const std::byte> push, double timeout_s) {
  if (push.size() != push_bytes_) throw Error("fragment kernel " + name_ + ": wrong push-constant size");
  VkCommandBuffer cb = submission_.begin();
  std::vector<VkClearValue> clears(formats_.size());
  for (auto& c : clears) c.color = {{0, 0, 0, 0}};
  VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rb.renderPass = pass_;
  rb.framebuffer = framebuffer_;
  rb.renderArea = {{0, 0}, {width_, height_}};
  rb.clearValueCount = uint32_t(clears.size());
  rb.pClearValues = clears.data();
  vkCmdBeginRenderPass(cb, &rb, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  sets_.bind(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_);
  if (push_bytes_) vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, push_bytes_, push.data());
  vkCmdDraw(cb, 3, 1, 0, 0);
  vkCmdEndRenderPass(cb);
  for (size_t i = 0; i < images_.size(); ++i) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width_, height_, 1};
    vkCmdCopyImageToBuffer(cb, images_[i], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_[i].handle(), 1, &region);
  }
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  submission_.run(0, timeout_s, "fragment kernel " + name_);
}

std::span<const float> FragmentKernel::target(size_t i) const { return readback_.at(i).as<const float>(); }

}  // namespace sc
