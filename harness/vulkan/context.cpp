#include "harness/vulkan/context.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>

#include "harness/core/error.h"
#include "harness/vulkan/ray_tracing_support.h"

namespace sc {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr const char* kInstallHint =
    "install Mesa lavapipe (Vulkan on the CPU) with `apt-get install mesa-vulkan-drivers "
    "libvulkan1`, or run tools/bootstrap, which installs everything the project needs";

std::unique_ptr<Context>& shared_slot() {
  static std::unique_ptr<Context> slot;
  return slot;
}
ContextOptions& shared_options() {
  static ContextOptions options;
  return options;
}
// Contexts abandoned by renew_shared(): never destroyed.
bool& abandoned_any() {
  static bool any = false;
  return any;
}

bool env_false(const char* name) {
  const char* v = std::getenv(name);
  return v && (std::strcmp(v, "0") == 0 || std::strcmp(v, "off") == 0 ||
               std::strcmp(v, "false") == 0);
}

// When the caller has not asked for another device, let the loader see only lavapipe's ICD:
// instance creation drops from ~84 ms to ~64 ms (../shared/docs/lavapipe.md).
void restrict_loader_to_lavapipe() {
  if (std::getenv("VK_DRIVER_FILES") || std::getenv("VK_ICD_FILENAMES")) return;
  for (const char* dir : {"/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d"}) {
    const std::string path = std::string(dir) + "/lvp_icd.x86_64.json";
    if (std::filesystem::exists(path)) {
      setenv("VK_DRIVER_FILES", path.c_str(), 0);
      return;
    }
  }
}

std::string version_string(uint32_t v) {
  std::ostringstream s;
  s << VK_API_VERSION_MAJOR(v) << '.' << VK_API_VERSION_MINOR(v) << '.' << VK_API_VERSION_PATCH(v);
  return s.str();
}

DeviceInfo describe(VkPhysicalDevice pd) {
  VkPhysicalDeviceFloatControlsProperties controls{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FLOAT_CONTROLS_PROPERTIES};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES, &controls};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(pd, &props);
  DeviceInfo info;
  info.name = props.properties.deviceName;
  info.driver_name = driver.driverName;
  info.driver_info = driver.driverInfo;
  info.driver_id = driver_id_name(driver.driverID);
  info.signed_zero_inf_nan_preserve_float32 = controls.shaderSignedZeroInfNanPreserveFloat32;
  info.api_version = version_string(props.properties.apiVersion);
  const uint32_t v = props.properties.driverVersion;
  std::ostringstream s;
  if (driver.driverID == VK_DRIVER_ID_NVIDIA_PROPRIETARY)  // NVIDIA packs 10.8.8.6 bits
    s << (v >> 22) << '.' << ((v >> 14) & 0xff) << '.' << ((v >> 6) & 0xff);
  else
    s << VK_API_VERSION_MAJOR(v) << '.' << VK_API_VERSION_MINOR(v) << '.'
      << VK_API_VERSION_PATCH(v);
  info.driver_version = s.str();
  return info;
}

VkInstance create_instance_with(bool validation, VkResult* result) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "shaderconf";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers, extensions;
  if (validation) {
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  *result = vkCreateInstance(&ci, nullptr, &instance);
  return instance;
}

// With the validation layer where `validation` asks for it and it is installed; whether it is
// in *with_layer. Asked for and missing, the layer (or the debug-utils extension it brings)
// makes vkCreateInstance fail, and the instance is made again without: the layer's presence
// is not asked first (vkEnumerateInstanceLayerProperties), which read every layer manifest
// once more before the instance and cost the first result ~3 ms.
VkInstance create_instance(bool validation, bool* with_layer) {
  VkResult r = VK_SUCCESS;
  VkInstance instance = create_instance_with(validation, &r);
  if (validation && (r == VK_ERROR_LAYER_NOT_PRESENT || r == VK_ERROR_EXTENSION_NOT_PRESENT)) {
    validation = false;
    instance = create_instance_with(false, &r);
  }
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    throw NoDriverError(std::string("no Vulkan driver found (vkCreateInstance: ") +
                        vk_result_name(r) + "): " + kInstallHint);
  vk_check(r, "vkCreateInstance");
  *with_layer = validation;
  return instance;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  uint32_t n = 0;
  vk_check(vkEnumeratePhysicalDevices(instance, &n, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(n);
  vk_check(vkEnumeratePhysicalDevices(instance, &n, devices.data()), "vkEnumeratePhysicalDevices");
  return devices;
}

}  // namespace

const char* driver_id_name(VkDriverId id) {
  switch (id) {
    case VK_DRIVER_ID_MESA_LLVMPIPE: return "MESA_LLVMPIPE";
    case VK_DRIVER_ID_NVIDIA_PROPRIETARY: return "NVIDIA_PROPRIETARY";
    case VK_DRIVER_ID_AMD_PROPRIETARY: return "AMD_PROPRIETARY";
    case VK_DRIVER_ID_MESA_RADV: return "MESA_RADV";
    case VK_DRIVER_ID_INTEL_OPEN_SOURCE_MESA: return "INTEL_OPEN_SOURCE_MESA";
    case VK_DRIVER_ID_INTEL_PROPRIETARY_WINDOWS: return "INTEL_PROPRIETARY_WINDOWS";
    case VK_DRIVER_ID_MOLTENVK: return "MOLTENVK";
    default: return "OTHER";
  }
}


std::string Context::prepare_environment(const ContextOptions& options) {
  std::string selector = options.device;
  if (selector.empty())
    if (const char* e = std::getenv("SHADERCONF_DEVICE")) selector = e;
  if (selector.empty()) restrict_loader_to_lavapipe();
  return selector;
}

Context::Context(const ContextOptions& options) {
  const std::string selector = prepare_environment(options);
  instance_ = create_instance(options.validation && !env_false("SHADERCONF_VALIDATION"), &validation_);
  if (validation_) create_messenger();
  choose_device(selector);
  choose_queue_family();
  create_device(options);
}

// Validation messages into messages_ (take_validation_messages).
void Context::create_messenger() {
  auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
  VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
  mi.pfnUserCallback = &Context::on_message;
  mi.pUserData = this;
  if (create) vk_check(create(instance_, &mi, nullptr, &messenger_), "debug messenger");
}

// The device `selector` names (an index or a substring of its name or driver); empty:
// lavapipe, else a NoDriverError listing what the loader offers.
void Context::choose_device(const std::string& selector) {
  const auto devices = physical_devices(instance_);
  if (devices.empty()) {
    vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
    throw NoDriverError(std::string("no Vulkan device found: ") + kInstallHint);
  }
  std::vector<DeviceInfo> infos;
  for (auto d : devices) infos.push_back(describe(d));

  int chosen = -1;
  if (selector.empty()) {
    for (size_t i = 0; i < infos.size(); ++i)
      if (infos[i].is_lavapipe()) { chosen = int(i); break; }
    if (chosen < 0) {
      std::string names;
      for (size_t i = 0; i < infos.size(); ++i)
        names += "\n  " + std::to_string(i) + ": " + infos[i].label();
      throw NoDriverError("Mesa lavapipe (driver MESA_LLVMPIPE) not found: " +
                          std::string(kInstallHint) +
                          "; or choose one of these devices with --device / SHADERCONF_DEVICE:" +
                          names);
    }
  } else {
    char* end = nullptr;
    const long index = std::strtol(selector.c_str(), &end, 10);
    if (end && *end == '\0' && index >= 0 && size_t(index) < infos.size()) chosen = int(index);
    for (size_t i = 0; chosen < 0 && i < infos.size(); ++i)
      if (infos[i].name.find(selector) != std::string::npos ||
          infos[i].driver_name.find(selector) != std::string::npos)
        chosen = int(i);
    if (chosen < 0) {
      std::string names;
      for (size_t i = 0; i < infos.size(); ++i)
        names += "\n  " + std::to_string(i) + ": " + infos[i].label();
      throw Error("no Vulkan device matches '" + selector + "'; devices:" + names);
    }
  }
  physical_ = devices[size_t(chosen)];
  info_ = infos[size_t(chosen)];
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(physical_, &props);
  limits_ = props.limits;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
}

// A queue family with both graphics and compute (fragment and compute kernels share it).
void Context::choose_queue_family() {
  uint32_t nq = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, nullptr);
  std::vector<VkQueueFamilyProperties> families(nq);
  vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, families.data());
  bool found = false;
  for (uint32_t i = 0; i < nq && !found; ++i)
    if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) &&
        (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)) {
      queue_family_ = i;
      found = true;
    }
  if (!found) throw Error("device " + info_.name + " has no graphics+compute queue");
}

void Context::create_device(const ContextOptions& options) {
  // Enable what the library's kernels may use, where the device has it.
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12};
  vkGetPhysicalDeviceFeatures2(physical_, &f2);
  VkPhysicalDeviceVulkan12Features want12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  want12.bufferDeviceAddress = f12.bufferDeviceAddress;
  want12.scalarBlockLayout = f12.scalarBlockLayout;
  want12.shaderFloat16 = f12.shaderFloat16;
  want12.storageBuffer8BitAccess = f12.storageBuffer8BitAccess;
  VkPhysicalDeviceFeatures2 want{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &want12};
  want.features.shaderFloat64 = f2.features.shaderFloat64;
  want.features.shaderInt64 = f2.features.shaderInt64;
  want.features.textureCompressionBC = f2.features.textureCompressionBC;
  want.features.imageCubeArray = f2.features.imageCubeArray;
  want.features.robustBufferAccess = options.robust_buffer_access ? f2.features.robustBufferAccess : VK_FALSE;

  // Ray-tracing pipelines, on request and only where the device offers all they need: the
  // extensions and features are chained in front of the Vulkan 1.2 features; a device
  // without them (lavapipe) is created exactly as without the request.
  std::vector<const char*> extensions;
  VkPhysicalDeviceAccelerationStructureFeaturesKHR want_as{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
  VkPhysicalDeviceRayTracingPipelineFeaturesKHR want_rt{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
  if (options.ray_tracing) {
    const RayTracingSupport rt = query_ray_tracing(physical_);
    ray_tracing_missing_ = rt.missing;
    if (rt.available) {
      extensions.assign(kRayTracingExtensions.begin(), kRayTracingExtensions.end());
      want_as.accelerationStructure = VK_TRUE;
      want_rt.rayTracingPipeline = VK_TRUE;
      want_as.pNext = &want_rt;
      want12.pNext = &want_as;
      want12.bufferDeviceAddress = VK_TRUE;  // query_ray_tracing checked that it is offered
      ray_tracing_ = true;
    }
  }

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qi.queueFamilyIndex = queue_family_;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &want};
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  di.enabledExtensionCount = uint32_t(extensions.size());
  di.ppEnabledExtensionNames = extensions.data();
  vk_check(vkCreateDevice(physical_, &di, nullptr, &device_), "vkCreateDevice");
  buffer_device_address_ = want12.bufferDeviceAddress == VK_TRUE;
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
}

Context::~Context() {
  if (poisoned_) return;  // a hung dispatch may still be running: never join it
  if (device_) vkDestroyDevice(device_, nullptr);
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

Context& Context::shared(const ContextOptions& options) {
  auto& slot = shared_slot();
  if (!slot) {
    shared_options() = options;
    slot = std::make_unique<Context>(options);
    // Destroyed by an exit handler registered now, after the driver was loaded: exit runs its
    // handlers in reverse order, so this one runs before the driver's own clean-up. As a plain
    // static (registered before the driver loaded) the device was destroyed after NVIDIA's
    // driver had torn itself down, and every program segfaulted on its way out.
    std::atexit([] { shared_slot().reset(); });
  }
  return *slot;
}

bool Context::shared_exists() { return bool(shared_slot()); }

Context& Context::renew_shared() {
  auto& slot = shared_slot();
  if (slot && !slot->poisoned()) return *slot;
  if (slot) {
    (void)slot.release();  // abandoned on purpose: see the header
    abandoned_any() = true;
  }
  slot = std::make_unique<Context>(shared_options());
  return *slot;
}

uint32_t Context::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags wanted) const {
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
    if ((type_bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & wanted) == wanted)
      return i;
  return UINT32_MAX;
}

VkDeviceMemory Context::bind_image_memory(VkImage image, const std::string& what) {
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device_, image, &req);
  uint32_t type = find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (type == UINT32_MAX) type = find_memory_type(req.memoryTypeBits, 0);
  if (type == UINT32_MAX) throw Error("no memory type of " + info_.name + " can hold " + what);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  vk_check(vkAllocateMemory(device_, &ai, nullptr, &memory), ("vkAllocateMemory (" + what + ")").c_str());
  const VkResult bound = vkBindImageMemory(device_, image, memory, 0);
  if (bound != VK_SUCCESS) vkFreeMemory(device_, memory, nullptr);
  vk_check(bound, "vkBindImageMemory");
  return memory;
}

std::vector<std::string> Context::take_validation_messages() {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  std::vector<std::string> out;
  out.swap(messages_);
  return out;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_message(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* self = static_cast<Context*>(user);
  std::string msg = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error: "
                                                                                : "warning: ";
  msg += data && data->pMessage ? data->pMessage : "(no text)";
  std::lock_guard<std::mutex> lock(self->messages_mutex_);
  self->messages_.push_back(std::move(msg));
  return VK_FALSE;
}

std::vector<std::string> Context::list_devices() {
  bool with_layer = false;
  VkInstance instance = create_instance(false, &with_layer);
  std::vector<std::string> out;
  const auto devices = physical_devices(instance);
  for (size_t i = 0; i < devices.size(); ++i)
    out.push_back(std::to_string(i) + ": " + describe(devices[i]).label());
  vkDestroyInstance(instance, nullptr);
  return out;
}

void exit_process(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (abandoned_any() || (Context::shared_exists() && Context::shared().poisoned())) _exit(code);
  std::exit(code);
}

const char* vk_result_name(VkResult r) {
  switch (r) {
#define SC_CASE(x) case x: return #x;
    SC_CASE(VK_SUCCESS) SC_CASE(VK_NOT_READY) SC_CASE(VK_TIMEOUT) SC_CASE(VK_INCOMPLETE)
    SC_CASE(VK_ERROR_OUT_OF_HOST_MEMORY) SC_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    SC_CASE(VK_ERROR_INITIALIZATION_FAILED) SC_CASE(VK_ERROR_DEVICE_LOST)
    SC_CASE(VK_ERROR_MEMORY_MAP_FAILED) SC_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    SC_CASE(VK_ERROR_EXTENSION_NOT_PRESENT) SC_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    SC_CASE(VK_ERROR_INCOMPATIBLE_DRIVER) SC_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    SC_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED) SC_CASE(VK_ERROR_UNKNOWN)
#undef SC_CASE
    default: return "VkResult(?)";
  }
}

void vk_check(VkResult r, const char* what) {
  if (r != VK_SUCCESS)
    throw Error(std::string(what) + " failed: " + vk_result_name(r) + " (" + std::to_string(r) +
                ")");
}

std::string vulkan_header_version() { return version_string(VK_HEADER_VERSION_COMPLETE); }

std::string vulkan_loader_version() {
  uint32_t v = 0;
  if (vkEnumerateInstanceVersion(&v) != VK_SUCCESS) return "unknown";
  return version_string(v);
}

}  // namespace sc
