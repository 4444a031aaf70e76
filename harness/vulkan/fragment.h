// Fragment kernels: a full-screen triangle into offscreen float targets, so that gl_FragCoord,
// dFdx/dFdy and helper invocations behave as in the renderer. Inputs come from the same
// buffers (and images) as compute kernels; each pixel is one sample, its results written to
// one or more R32 / RGBA32 float colour attachments and read back.
#pragma once

#include <string>
#include <vector>

#include "harness/vulkan/compute.h"
#include "harness/vulkan/submission.h"

namespace sc {

// The vertex shader: one triangle covering the viewport, no vertex buffers.
std::string fullscreen_triangle_vertex_source();

class FragmentKernel {
 public:
  FragmentKernel(Context& ctx, std::string name, const std::vector<uint32_t>& vertex_spirv,
                 const std::vector<uint32_t>& fragment_spirv, uint32_t width, uint32_t height,
                 std::vector<VkFormat> targets, std::vector<BufferBinding> buffers = {},
                 std::vector<ImageBinding> images = {}, uint32_t push_constant_bytes = 0);
  ~FragmentKernel();
  FragmentKernel(const FragmentKernel&) = delete;
  FragmentKernel& operator=(const FragmentKernel&) = delete;

  // Draws once and reads every target back; throws TimeoutError after `timeout_s`.
  void run(std::span<const std::byte> push = {}, double timeout_s = default_timeout_seconds());
  // Target i after run(): height rows of width texels, row 0 at gl_FragCoord.y = 0.5,
  // components per texel as the format has (1 for R32, 4 for RGBA32).
  std::span<const float> target(size_t i) const;
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }

 private:
  // The constructor's steps, in order (the layout between the targets and the pipeline).
  void create_render_pass();
  void create_targets();
  void create_pipeline();

  Context& ctx_;
  std::string name_;
  uint32_t width_, height_, push_bytes_;
  std::vector<VkFormat> formats_;
  DescriptorSets sets_;
  VkShaderModule vs_ = VK_NULL_HANDLE, fs_ = VK_NULL_HANDLE;
  VkRenderPass pass_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
  std::vector<VkImage> images_;
  std::vector<VkDeviceMemory> memories_;
  std::vector<VkImageView> views_;
  std::vector<Buffer> readback_;
  Submission submission_;
};

}  // namespace sc
