#include "harness/vulkan/compute.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cerrno>
#include <chrono>
#include <cstring>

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

double time_limit_seconds() {
  const char* e = std::getenv("SHADERCONF_TIMEOUT_S");
  if (!e || !*e) return 30.0;  // empty is unset, as for every SHADERCONF_ variable
  // Digits, and a fraction after a point: strtod alone also took ' 5', '0x10' and '1e1'.
  const std::string_view text(e);
  const size_t point = text.find('.');
  const auto digits = [](std::string_view d) { return !d.empty() && d.find_first_not_of("0123456789") == d.npos; };
  if (!digits(text.substr(0, point)) || (point != text.npos && !digits(text.substr(point + 1))))
    throw Error("SHADERCONF_TIMEOUT_S='" + std::string(e) + "' is not a number of seconds in (0, 86400] (digits, e.g. 30 or 2.5)");
  char* end = nullptr;
  errno = 0;
  const double t = std::strtod(e, &end);
  // At most a day: the limit becomes nanoseconds in a uint64_t for vkWaitForFences, and a
  // limit of 1e300 s would overflow that conversion (undefined behaviour).
  if (end == e || *end != '\0' || errno != 0 || !std::isfinite(t) || t <= 0 || t > 86400)
    throw Error("SHADERCONF_TIMEOUT_S='" + std::string(e) + "' is not a number of seconds in (0, 86400]");
  return t;
}

namespace {
// The deadline of the innermost TimeLimit of this thread, in steady-clock seconds; 0: none.
thread_local double active_deadline = 0;
double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

TimeLimit::TimeLimit(double seconds) : previous_deadline_(active_deadline) {
  const double deadline = steady_seconds() + seconds;
  // A nested limit never extends the outer one.
  active_deadline = previous_deadline_ > 0 ? std::min(previous_deadline_, deadline) : deadline;
}
TimeLimit::~TimeLimit() { active_deadline = previous_deadline_; }
bool TimeLimit::active() { return active_deadline > 0; }

double default_timeout_seconds() {
  if (active_deadline > 0) return std::max(0.0, active_deadline - steady_seconds());
  return time_limit_seconds();
}

std::vector<ImageDescriptor> descriptors_of(const std::vector<ImageBinding>& images) {
  std::vector<ImageDescriptor> d;
  for (const auto& i : images)
    d.push_back({i.set, i.binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, i.image->view(),
                 i.sampler->handle(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, i.element});
  return d;
}

DescriptorSets::DescriptorSets(Context& ctx, const std::vector<BufferBinding>& buffers,
                               const std::vector<ImageDescriptor>& images, VkShaderStageFlags stages,
                               const std::vector<AccelerationStructureDescriptor>& structures)
    : ctx_(ctx) {
  VkDevice dev = ctx.device();
  uint32_t n_sets = 0, n_storage = 0, n_uniform = 0;
  for (const auto& b : buffers) {
    n_sets = std::max(n_sets, b.set + 1);
    (b.uniform ? n_uniform : n_storage)++;
  }
  for (const auto& i : images) n_sets = std::max(n_sets, i.set + 1);
  for (const auto& a : structures) n_sets = std::max(n_sets, a.set + 1);
  auto buffer_type = [](const BufferBinding& b) {
    return b.uniform ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  };
  for (uint32_t set = 0; set < n_sets; ++set) {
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
    vk_check(vkCreateDescriptorSetLayout(dev, &li, nullptr, &layout), "vkCreateDescriptorSetLayout");
    layouts_.push_back(layout);
  }
  if (n_sets == 0) return;
  std::vector<VkDescriptorPoolSize> sizes;
  if (n_storage) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, n_storage});
  if (n_uniform) sizes.push_back({VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, n_uniform});
  for (const VkDescriptorType t : {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE}) {
    const auto n = uint32_t(std::count_if(images.begin(), images.end(), [t](const ImageDescriptor& i) { return i.type == t; }));
    if (n) sizes.push_back({t, n});
  }
  if (!structures.empty())
    sizes.push_back({VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, uint32_t(structures.size())});
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = n_sets;
  dpi.poolSizeCount = uint32_t(sizes.size());
  dpi.pPoolSizes = sizes.data();
  vk_check(vkCreateDescriptorPool(dev, &dpi, nullptr, &pool_), "vkCreateDescriptorPool");
  sets_.resize(n_sets);
  VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dai.descriptorPool = pool_;
  dai.descriptorSetCount = n_sets;
  dai.pSetLayouts = layouts_.data();
  vk_check(vkAllocateDescriptorSets(dev, &dai, sets_.data()), "vkAllocateDescriptorSets");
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
  vkUpdateDescriptorSets(dev, uint32_t(writes.size()), writes.data(), 0, nullptr);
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

ComputeKernel::ComputeKernel(Context& ctx, std::string name, const std::vector<uint32_t>& spirv,
                             std::vector<BufferBinding> bindings, uint32_t push_constant_bytes,
                             uint32_t local_size_x, std::vector<ImageBinding> images)
    : ctx_(ctx), name_(std::move(name)), local_size_x_(local_size_x), push_bytes_(push_constant_bytes),
      sets_(ctx, bindings, images, VK_SHADER_STAGE_COMPUTE_BIT) {
  VkDevice dev = ctx.device();
  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = spirv.size() * 4;
  mi.pCode = spirv.data();
  vk_check(vkCreateShaderModule(dev, &mi, nullptr, &module_), "vkCreateShaderModule");

  layout_ = create_pipeline_layout(ctx, sets_, VK_SHADER_STAGE_COMPUTE_BIT, push_constant_bytes);

  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module_;
  ci.stage.pName = "main";
  ci.layout = layout_;
  vk_check(vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_),
           "vkCreateComputePipelines");

  VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  cpi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  cpi.queueFamilyIndex = ctx.queue_family();
  vk_check(vkCreateCommandPool(dev, &cpi, nullptr, &command_pool_), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = command_pool_;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = kInFlight;
  vk_check(vkAllocateCommandBuffers(dev, &cai, commands_.data()), "vkAllocateCommandBuffers");
  for (auto& f : fences_) {
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    vk_check(vkCreateFence(dev, &fi, nullptr, &f), "vkCreateFence");
  }
}

ComputeKernel::~ComputeKernel() {
  if (ctx_.poisoned()) return;  // the device may still run a hung dispatch of this pipeline
  VkDevice dev = ctx_.device();
  for (int i = 0; i < kInFlight; ++i)
    if (busy_[size_t(i)]) vkWaitForFences(dev, 1, &fences_[size_t(i)], VK_TRUE, UINT64_MAX);
  for (auto f : fences_) vkDestroyFence(dev, f, nullptr);
  vkDestroyCommandPool(dev, command_pool_, nullptr);
  vkDestroyPipeline(dev, pipeline_, nullptr);
  vkDestroyPipelineLayout(dev, layout_, nullptr);
  vkDestroyShaderModule(dev, module_, nullptr);
}

int ComputeKernel::submit(uint64_t invocations, std::span<const std::byte> push) {
  int slot = -1;
  for (int i = 0; i < kInFlight; ++i)
    if (!busy_[size_t(i)]) { slot = i; break; }
  if (slot < 0) throw Error("kernel " + name_ + ": more than 2 submissions in flight");
  if (push.size() != push_bytes_)
    throw Error("kernel " + name_ + ": push constants of " + std::to_string(push.size()) +
                " bytes, layout has " + std::to_string(push_bytes_));
  const uint64_t groups = (invocations + local_size_x_ - 1) / local_size_x_;
  const uint64_t max_x = ctx_.limits().maxComputeWorkGroupCount[0];
  const uint64_t gx = groups < max_x ? (groups ? groups : 1) : max_x;
  const uint64_t gy = (groups + gx - 1) / gx;
  if (gy > ctx_.limits().maxComputeWorkGroupCount[1])
    throw Error("kernel " + name_ + ": " + std::to_string(invocations) + " invocations exceed the device's grid");

  VkCommandBuffer cb = commands_[size_t(slot)];
  vk_check(vkResetCommandBuffer(cb, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(cb, &bi), "vkBeginCommandBuffer");
  vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  sets_.bind(cb, VK_PIPELINE_BIND_POINT_COMPUTE, layout_);
  if (push_bytes_) vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push.data());
  if (invocations) vkCmdDispatch(cb, uint32_t(gx), uint32_t(gy), 1);
  // Make the shader's writes visible to the host reading the mapped memory.
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                       &mb, 0, nullptr, 0, nullptr);
  vk_check(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cb;
  vk_check(vkQueueSubmit(ctx_.queue(), 1, &si, fences_[size_t(slot)]), "vkQueueSubmit");
  busy_[size_t(slot)] = true;
  sizes_[size_t(slot)] = invocations;
  return slot;
}

void ComputeKernel::wait(int ticket, double timeout_s) {
  const size_t i = size_t(ticket);
  if (ticket < 0 || ticket >= kInFlight || !busy_[i]) throw Error("kernel " + name_ + ": bad ticket");
  const uint64_t ns = uint64_t(timeout_s * 1e9);
  const VkResult r = vkWaitForFences(ctx_.device(), 1, &fences_[i], VK_TRUE, ns);
  if (r == VK_TIMEOUT) {
    ctx_.poison();
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g", timeout_s);
    throw TimeoutError("kernel " + name_ + " did not finish within its time limit of " + buf +
                       " s (" + std::to_string(sizes_[i]) +
                       " invocations); the device is left running it and the process will exit "
                       "without tearing it down");
  }
  vk_check(r, "vkWaitForFences");
  vk_check(vkResetFences(ctx_.device(), 1, &fences_[i]), "vkResetFences");
  busy_[i] = false;
}

void ComputeKernel::run(uint64_t invocations, std::span<const std::byte> push, double timeout_s) {
  wait(submit(invocations, push), timeout_s);
}

}  // namespace sc
