#include "harness/vulkan/compute.h"

#include <algorithm>
#include <cstdio>

#include "harness/core/error.h"

namespace sc {

std::vector<ImageDescriptor> descriptors_of(const std::vector<ImageBinding>& images) {
  std::vector<ImageDescriptor> d;
  for (const auto& i : images)
    d.push_back({i.set, i.binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, i.image->view(),
                 i.sampler->handle(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, i.element});
  return d;
}

namespace {

VkDescriptorType buffer_type(const BufferBinding& b) {
  return b.uniform ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

}  // namespace

DescriptorSets::DescriptorSets(Context& ctx, const std::vector<BufferBinding>& buffers,
                               const std::vector<ImageDescriptor>& images, VkShaderStageFlags stages,
                               const std::vector<AccelerationStructureDescriptor>& structures)
    : ctx_(ctx) {
  uint32_t n_sets = 0;
  for (const auto& b : buffers) n_sets = std::max(n_sets, b.set + 1);
  for (const auto& i : images) n_sets = std::max(n_sets, i.set + 1);
  for (const auto& a : structures) n_sets = std::max(n_sets, a.set + 1);
  for (uint32_t set = 0; set < n_sets; ++set) create_layout(set, buffers, images, structures, stages);
  if (n_sets == 0) return;
  allocate(buffers, images, structures);
  write(buffers, images, structures);
}

void DescriptorSets::create_layout(uint32_t set, const std::vector<BufferBinding>& buffers,
                                   const std::vector<ImageDescriptor>& images,
                                   const std::vector<AccelerationStructureDescriptor>& structures,
                                   VkShaderStageFlags stages) {
  std::vector<VkDescriptorSetLayoutBinding> lb;
  for (const auto& b : buffers)
    if (b.set == set) lb.push_back({b.binding, buffer_type(b), 1, stages, nullptr});
  for (const auto& i : images) {
    if (i.set != set) continue;
    // The elements of one array binding share its layout binding.
    const auto same = std::find_if(lb.begin(), lb.end(), [&](const auto& l) { return l.binding == i.binding; });
    if (same == lb.end()) lb.push_back({i.binding, i.type, i.element + 1, stages, nullptr});
    else same->descriptorCount = std::max(same->descriptorCount, i.element + 1);
  }
  for (const auto& a : structures)
    if (a.set == set) lb.push_back({a.binding, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, stages, nullptr});
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = uint32_t(lb.size());
  li.pBindings = lb.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  vk_check(vkCreateDescriptorSetLayout(ctx_.device(), &li, nullptr, &layout), "vkCreateDescriptorSetLayout");
  layouts_.push_back(layout);
}

// A pool sized for exactly these descriptors, and one set per layout from it.
void DescriptorSets::allocate(const std::vector<BufferBinding>& buffers, const std::vector<ImageDescriptor>& images,
                              const std::vector<AccelerationStructureDescriptor>& structures) {
  const auto n_uniform = uint32_t(std::count_if(buffers.begin(), buffers.end(), [](const auto& b) { return b.uniform; }));
  const auto n_storage = uint32_t(buffers.size()) - n_uniform;
  std::vector<VkDescriptorPoolSize> sizes;
  if (n_storage) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, n_storage});
  if (n_uniform) sizes.push_back({VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, n_uniform});
  for (const VkDescriptorType t : {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE}) {
    const auto n = uint32_t(std::count_if(images.begin(), images.end(), [t](const ImageDescriptor& i) { return i.type == t; }));
    if (n) sizes.push_back({t, n});
  }
  if (!structures.empty())
    sizes.push_back({VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, uint32_t(structures.size())});
  const auto n_sets = uint32_t(layouts_.size());
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = n_sets;
  dpi.poolSizeCount = uint32_t(sizes.size());
  dpi.pPoolSizes = sizes.data();
  vk_check(vkCreateDescriptorPool(ctx_.device(), &dpi, nullptr, &pool_), "vkCreateDescriptorPool");
  sets_.resize(n_sets);
  VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dai.descriptorPool = pool_;
  dai.descriptorSetCount = n_sets;
  dai.pSetLayouts = layouts_.data();
  vk_check(vkAllocateDescriptorSets(ctx_.device(), &dai, sets_.data()), "vkAllocateDescriptorSets");
}

void DescriptorSets::write(const std::vector<BufferBinding>& buffers, const std::vector<ImageDescriptor>& images,
                           const std::vector<AccelerationStructureDescriptor>& structures) {
  std::vector<VkDescriptorBufferInfo> binfo(buffers.size());
  std::vector<VkDescriptorImageInfo> iinfo(images.size());
  std::vector<VkWriteDescriptorSetAccelerationStructureKHR> ainfo(structures.size());
  std::vector<VkWriteDescriptorSet> writes;
  for (size_t i = 0; i < buffers.size(); ++i) {
    binfo[i] = {buffers[i].buffer->handle(), 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = sets_[buffers[i].set];
    w.dstBinding = buffers[i].binding;
    w.descriptorCount = 1;
    w.descriptorType = buffer_type(buffers[i]);
    w.pBufferInfo = &binfo[i];
    writes.push_back(w);
  }
  for (size_t i = 0; i < images.size(); ++i) {
    iinfo[i] = {images[i].sampler, images[i].view, images[i].layout};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = sets_[images[i].set];
    w.dstBinding = images[i].binding;
    w.dstArrayElement = images[i].element;
    w.descriptorCount = 1;
    w.descriptorType = images[i].type;
    w.pImageInfo = &iinfo[i];
    writes.push_back(w);
  }
  for (size_t i = 0; i < structures.size(); ++i) {
    ainfo[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR, nullptr, 1, &structures[i].handle};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, &ainfo[i]};
    w.dstSet = sets_[structures[i].set];
    w.dstBinding = structures[i].binding;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
    writes.push_back(w);
  }
  vkUpdateDescriptorSets(ctx_.device(), uint32_t(writes.size()), writes.data(), 0, nullptr);
}

DescriptorSets::~DescriptorSets() {
  if (ctx_.poisoned()) return;
  if (pool_) vkDestroyDescriptorPool(ctx_.device(), pool_, nullptr);
  for (auto l : layouts_) vkDestroyDescriptorSetLayout(ctx_.device(), l, nullptr);
}

void DescriptorSets::bind(VkCommandBuffer cb, VkPipelineBindPoint point, VkPipelineLayout layout) const {
  if (!sets_.empty())
    vkCmdBindDescriptorSets(cb, point, layout, 0, uint32_t(sets_.size()), sets_.data(), 0, nullptr);
}

VkPipelineLayout create_pipeline_layout(Context& ctx, const DescriptorSets& sets, VkShaderStageFlags stages,
                                        uint32_t push_constant_bytes) {
  VkPushConstantRange pr{stages, 0, push_constant_bytes};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = uint32_t(sets.layouts().size());
  pli.pSetLayouts = sets.layouts().data();
  pli.pushConstantRangeCount = push_constant_bytes ? 1 : 0;
  pli.pPushConstantRanges = &pr;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  vk_check(vkCreatePipelineLayout(ctx.device(), &pli, nullptr, &layout), "vkCreatePipelineLayout");
  return layout;
}

VkShaderModule create_shader_module(Context& ctx, const std::vector<uint32_t>& spirv) {
  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = spirv.size() * 4;
  mi.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  vk_check(vkCreateShaderModule(ctx.device(), &mi, nullptr, &module), "vkCreateShaderModule");
  return module;
}

ComputeKernel::ComputeKernel(Context& ctx, std::string name, const std::vector<uint32_t>& spirv,
                             const std::vector<BufferBinding>& bindings, const std::vector<ImageDescriptor>& images,
                             uint32_t push_constant_bytes, uint32_t local_size_x)
    : ctx_(ctx), name_(std::move(name)), local_size_x_(local_size_x), push_bytes_(push_constant_bytes),
      sets_(ctx, bindings, images, VK_SHADER_STAGE_COMPUTE_BIT), submission_(ctx, kInFlight) {
  module_ = create_shader_module(ctx, spirv);
  layout_ = create_pipeline_layout(ctx, sets_, VK_SHADER_STAGE_COMPUTE_BIT, push_constant_bytes);
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module_;
  ci.stage.pName = "main";
  ci.layout = layout_;
  vk_check(vkCreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_),
           "vkCreateComputePipelines");
}

ComputeKernel::~ComputeKernel() {
  if (ctx_.poisoned()) return;  // the device may still run a hung dispatch of this pipeline
  VkDevice dev = ctx_.device();
  for (uint32_t i = 0; i < kInFlight; ++i)
    if (submission_.busy(i)) (void)submission_.wait(i, 1e9);
  vkDestroyPipeline(dev, pipeline_, nullptr);
  vkDestroyPipelineLayout(dev, layout_, nullptr);
  vkDestroyShaderModule(dev, module_, nullptr);
}

std::array<uint32_t, 2> ComputeKernel::grid(uint64_t invocations) const {
  const uint64_t groups = (invocations + local_size_x_ - 1) / local_size_x_;
  const uint64_t max_x = ctx_.limits().maxComputeWorkGroupCount[0];
  const uint64_t gx = groups < max_x ? (groups ? groups : 1) : max_x;
  const uint64_t gy = (groups + gx - 1) / gx;
  if (gy > ctx_.limits().maxComputeWorkGroupCount[1])
    throw Error("kernel " + name_ + ": " + std::to_string(invocations) + " invocations exceed the device's grid");
  return {uint32_t(gx), uint32_t(gy)};
}

int ComputeKernel::submit(uint64_t invocations, std::span<const std::byte> push, const AroundDispatch& around) {
  const int slot = submission_.free_slot();
  if (slot < 0) throw Error("kernel " + name_ + ": more than 2 submissions in flight");
  if (push.size() != push_bytes_)
    throw Error("kernel " + name_ + ": push constants of " + std::to_string(push.size()) +
                " bytes, layout has " + std::to_string(push_bytes_));
  const auto [gx, gy] = grid(invocations);
  VkCommandBuffer cb = submission_.begin(uint32_t(slot));
  if (around.before) around.before(cb);
  vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  sets_.bind(cb, VK_PIPELINE_BIND_POINT_COMPUTE, layout_);
  if (push_bytes_) vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push.data());
  if (invocations) vkCmdDispatch(cb, gx, gy, 1);
  if (around.after) around.after(cb);
  // Make the shader's writes (and the readback copies after it) visible to the host reading
  // the mapped memory.
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | (around.after ? VK_ACCESS_TRANSFER_WRITE_BIT : 0);
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  const VkPipelineStageFlags src =
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | (around.after ? VK_PIPELINE_STAGE_TRANSFER_BIT : 0);
  vkCmdPipelineBarrier(cb, src, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  submission_.submit(uint32_t(slot));
  sizes_[size_t(slot)] = invocations;
  return slot;
}

void ComputeKernel::wait(int ticket, double timeout_s) {
  if (ticket < 0 || ticket >= kInFlight || !submission_.busy(uint32_t(ticket)))
    throw Error("kernel " + name_ + ": bad ticket");
  if (!submission_.wait(uint32_t(ticket), timeout_s))
    throw TimeoutError("kernel " + name_ + " did not finish within its time limit of " + seconds_text(timeout_s) +
                       " s (" + std::to_string(sizes_[size_t(ticket)]) +
                       " invocations); the device is left running it and the process will exit "
                       "without tearing it down");
}

void ComputeKernel::run(uint64_t invocations, std::span<const std::byte> push, double timeout_s,
                        const AroundDispatch& around) {
  wait(submit(invocations, push, around), timeout_s);
}

}  // namespace sc
