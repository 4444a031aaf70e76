#include "harness/vulkan/submission.h"

#include <algorithm>
#include <cstdio>

#include "harness/core/error.h"

namespace sc {

Submission::Submission(Context& ctx, uint32_t slots)
    : ctx_(ctx), commands_(slots), fences_(slots), busy_(slots, false) {
  VkDevice dev = ctx.device();
  VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  cpi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  cpi.queueFamilyIndex = ctx.queue_family();
  vk_check(vkCreateCommandPool(dev, &cpi, nullptr, &pool_), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = pool_;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = slots;
  vk_check(vkAllocateCommandBuffers(dev, &cai, commands_.data()), "vkAllocateCommandBuffers");
  for (auto& f : fences_) {
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    vk_check(vkCreateFence(dev, &fi, nullptr, &f), "vkCreateFence");
  }
}

Submission::~Submission() {
  if (ctx_.poisoned()) return;
  VkDevice dev = ctx_.device();
  for (size_t i = 0; i < fences_.size(); ++i)
    if (busy_[i]) vkWaitForFences(dev, 1, &fences_[i], VK_TRUE, UINT64_MAX);
  for (auto f : fences_)
    if (f) vkDestroyFence(dev, f, nullptr);
  if (pool_) vkDestroyCommandPool(dev, pool_, nullptr);
}

int Submission::free_slot() const {
  for (size_t i = 0; i < busy_.size(); ++i)
    if (!busy_[i]) return int(i);
  return -1;
}

VkCommandBuffer Submission::begin(uint32_t slot) {
  VkCommandBuffer cb = commands_.at(slot);
  vk_check(vkResetCommandBuffer(cb, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(cb, &bi), "vkBeginCommandBuffer");
  return cb;
}

void Submission::submit(uint32_t slot) {
  VkCommandBuffer cb = commands_.at(slot);
  vk_check(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cb;
  vk_check(vkQueueSubmit(ctx_.queue(), 1, &si, fences_[slot]), "vkQueueSubmit");
  busy_[slot] = true;
}

bool Submission::wait(uint32_t slot, double timeout_s) {
  if (!busy_.at(slot)) throw Error("a wait for a command buffer that was not submitted");
  const VkResult r = vkWaitForFences(ctx_.device(), 1, &fences_[slot], VK_TRUE, uint64_t(std::max(0.0, timeout_s) * 1e9));
  if (r == VK_TIMEOUT) {
    ctx_.poison();
    return false;
  }
  vk_check(r, "vkWaitForFences");
  vk_check(vkResetFences(ctx_.device(), 1, &fences_[slot]), "vkResetFences");
  busy_[slot] = false;
  return true;
}

void Submission::run(uint32_t slot, double timeout_s, const std::string& what) {
  submit(slot);
  if (!wait(slot, timeout_s))
    throw TimeoutError(what + " did not finish within its time limit of " + seconds_text(timeout_s) + " s");
}

void submit_and_wait(Context& ctx, const std::function<void(VkCommandBuffer)>& record, const std::string& what,
                     double timeout_s) {
  Submission once(ctx);
  record(once.begin());
  once.run(0, timeout_s, what);
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", s);
  return buf;
}

}  // namespace sc
