// Vulkan instance and device for running kernels.
//
// Lavapipe (driverID MESA_LLVMPIPE) is the default; another device is chosen by a name
// substring or an index, from ContextOptions::device or the SHADERCONF_DEVICE variable. The
// Khronos validation layer is on whenever it is installed (SHADERCONF_VALIDATION=0 turns it
// off); its messages are collected, and a test that caused one fails.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "harness/core/device_info.h"

namespace sc {

struct ContextOptions {
  std::string device;      // name substring or index; empty: SHADERCONF_DEVICE, then lavapipe
  bool validation = true;  // when the layer is installed
  // Ray-tracing pipelines (harness/vulkan/raytracing.h): the device gets VK_KHR_acceleration_structure,
  // VK_KHR_ray_tracing_pipeline, VK_KHR_deferred_host_operations and their features where it
  // offers all of them, and nothing more where it does not (lavapipe). Off by default, so the
  // suite's devices are created as they always were.
  bool ray_tracing = false;
  // robustBufferAccess where the device offers it: an access outside a buffer reads a value
  // of the buffer or zero instead of being undefined. The suite never needs it (a library
  // that indexes out of bounds is wrong however the device reads it); `mutate` does, because
  // a mutant of an index or a loop bound makes lavapipe's compiled shader read or write
  // outside its buffer and take the whole process down.
  bool robust_buffer_access = false;
};


class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // One context per process, created on first use: instance and device creation cost
  // 64-84 ms on lavapipe, paid once however many functions a process tests.
  static Context& shared(const ContextOptions& options = {});
  // What the constructor sets in the process environment before the loader reads it (the
  // loader restricted to lavapipe's ICD unless another device is asked for). A caller that
  // makes the Context on another thread calls it first, on its own: setenv while another
  // thread calls getenv is a data race in glibc. Returns the device selector (the option,
  // else SHADERCONF_DEVICE; empty: lavapipe).
  static std::string prepare_environment(const ContextOptions& options);
  static bool shared_exists();
  // After a hung dispatch poisoned the shared context: a new one, made with the options of
  // the first, takes its place, so that the rest of a suite can run. The poisoned one is
  // abandoned, never destroyed (its device may still be executing the dispatch, and
  // destroying it would wait for that), and the process leaves with _exit (exit_process()).
  // Everything made on the old context must be dropped first, without destroying it either
  // (Buffer and the kernels skip their destruction on a poisoned context).
  static Context& renew_shared();

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  const DeviceInfo& info() const { return info_; }
  const VkPhysicalDeviceLimits& limits() const { return limits_; }
  bool validation_enabled() const { return validation_; }
  // Whether the device was created with ray-tracing pipelines (ContextOptions::ray_tracing and
  // the device offers them); if not, why, as one line of text.
  bool ray_tracing_enabled() const { return ray_tracing_; }
  const std::string& ray_tracing_missing() const { return ray_tracing_missing_; }

  // Whether bufferDeviceAddress was enabled (where the device offers it): storage buffers then
  // carry SHADER_DEVICE_ADDRESS usage, which interpolate_hit's GeometryInfo pointers need.
  bool buffer_device_address() const { return buffer_device_address_; }

  uint32_t find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags wanted) const;
  // Memory for `image`, allocated and bound: a device-local type where one matches, else any
  // type that matches. Throws sc::Error naming `what` when none does: a driver handed
  // UINT32_MAX as the type index fails obscurely or crashes (the image, fragment and texture
  // code each had a copy of this, and two of them did not check).
  VkDeviceMemory bind_image_memory(VkImage image, const std::string& what);
  // Validation messages (warnings and errors) since the last call.
  std::vector<std::string> take_validation_messages();

  // A dispatch timed out: the device may still be executing it. Destroying the device (or
  // letting Mesa join its threads at exit) would then hang, so a poisoned context is never
  // destroyed and the process should leave with _exit (see exit_process()).
  void poison() { poisoned_ = true; }
  bool poisoned() const { return poisoned_; }

  // Lists the devices the loader sees, one "index: name (driver)" per line.
  static std::vector<std::string> list_devices();

 private:
  // The constructor's steps, in order.
  void create_messenger();
  void choose_device(const std::string& selector);
  void choose_queue_family();
  void create_device(const ContextOptions& options);
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT*,
                                                   void*);
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  DeviceInfo info_;
  VkPhysicalDeviceLimits limits_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  bool validation_ = false;
  bool ray_tracing_ = false;
  bool buffer_device_address_ = false;
  std::string ray_tracing_missing_ = "not requested (ContextOptions::ray_tracing)";
  bool poisoned_ = false;
  std::mutex messages_mutex_;
  std::vector<std::string> messages_;
};

// Flushes stdout/stderr and ends the process with `code`; skips static destructors when the
// shared context is poisoned by a hung dispatch.
[[noreturn]] void exit_process(int code);

// For --version: the Vulkan headers built against (VK_HEADER_VERSION_COMPLETE) and the
// instance version the loader offers (vkEnumerateInstanceVersion), as "1.3.239".
std::string vulkan_header_version();
std::string vulkan_loader_version();

// "VK_ERROR_DEVICE_LOST" for a VkResult.
const char* vk_result_name(VkResult r);
void vk_check(VkResult r, const char* what);
// The results file's name of a driver: "MESA_LLVMPIPE", "NVIDIA_PROPRIETARY"; "OTHER".
const char* driver_id_name(VkDriverId id);

}  // namespace sc
