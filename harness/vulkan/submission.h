// One-shot command submission: a command pool with a command buffer and a fence per slot,
// recorded, submitted and waited for with a time limit. Every kind of kernel (compute,
// fragment, ray tracing) and every upload records through it, so the wait, the timeout and
// what a timeout leaves behind are one code path.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "harness/vulkan/context.h"
#include "harness/vulkan/time_limit.h"

namespace sc {

class Submission {
 public:
  // `slots` command buffers, each with its fence: a kernel that keeps two dispatches in
  // flight uses two, everything else one.
  explicit Submission(Context& ctx, uint32_t slots = 1);
  // Waits for what is still in flight, unless the context is poisoned: then the device may
  // still be running a hung submission, and nothing it uses may be destroyed.
  ~Submission();
  Submission(const Submission&) = delete;
  Submission& operator=(const Submission&) = delete;

  uint32_t slots() const { return uint32_t(commands_.size()); }
  // The first free slot, or -1 when all are in flight.
  int free_slot() const;
  bool busy(uint32_t slot) const { return busy_.at(slot); }
  // Resets the slot's command buffer and begins it for one submission.
  VkCommandBuffer begin(uint32_t slot = 0);
  // Ends the slot's command buffer and submits it with its fence.
  void submit(uint32_t slot = 0);
  // Waits at most `timeout_s` for the slot's submission. Returns false on a timeout, having
  // poisoned the context (the caller throws TimeoutError with its own account of the work);
  // true when it finished (the fence is then reset and the slot free).
  bool wait(uint32_t slot, double timeout_s);
  // submit and wait; a timeout throws TimeoutError naming `what` and the limit.
  void run(uint32_t slot, double timeout_s, const std::string& what);

 private:
  Context& ctx_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::vector<VkCommandBuffer> commands_;
  std::vector<VkFence> fences_;
  std::vector<bool> busy_;
};

// Records `record` into a one-shot command buffer, submits it and waits at most `timeout_s`;
// on a timeout the context is poisoned and TimeoutError names `what`. For uploads and builds
// that happen once (images, acceleration structures) and for kernels that own no submission.
void submit_and_wait(Context& ctx, const std::function<void(VkCommandBuffer)>& record,
                     const std::string& what = "an upload", double timeout_s = default_timeout_seconds());

// "2.5" for a limit in seconds, as the timeout messages write it.
std::string seconds_text(double s);

}  // namespace sc
