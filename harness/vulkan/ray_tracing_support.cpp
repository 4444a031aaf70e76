#include "harness/vulkan/ray_tracing_support.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "harness/vulkan/context.h"

namespace sc {
namespace {

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

}  // namespace

RayTracingSupport query_ray_tracing(VkPhysicalDevice pd) {
  RayTracingSupport s;
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(pd, &props);
  if (props.apiVersion < VK_API_VERSION_1_2) {
    s.missing = "Vulkan 1.2 (the device offers " + std::to_string(VK_API_VERSION_MAJOR(props.apiVersion)) + "." +
                std::to_string(VK_API_VERSION_MINOR(props.apiVersion)) + ")";
    return s;
  }
  uint32_t n = 0;
  vk_check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr), "vkEnumerateDeviceExtensionProperties");
  std::vector<VkExtensionProperties> extensions(n);
  vk_check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, extensions.data()), "vkEnumerateDeviceExtensionProperties");
  std::vector<std::string> missing;
  for (const char* name : kRayTracingExtensions)
    if (std::none_of(extensions.begin(), extensions.end(),
                     [name](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; }))
      missing.push_back(name);
  if (!missing.empty()) {
    s.missing = "the device extension" + std::string(missing.size() > 1 ? "s " : " ") + join(missing);
    return s;
  }
  // The feature structures of the extensions are only queried once the extensions are known
  // to be there.
  VkPhysicalDeviceRayTracingPipelineFeaturesKHR rt{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
  VkPhysicalDeviceAccelerationStructureFeaturesKHR as{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR, &rt};
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &as};
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12};
  vkGetPhysicalDeviceFeatures2(pd, &f2);
  if (!f12.bufferDeviceAddress) missing.push_back("bufferDeviceAddress");
  if (!as.accelerationStructure) missing.push_back("accelerationStructure");
  if (!rt.rayTracingPipeline) missing.push_back("rayTracingPipeline");
  if (!missing.empty()) {
    s.missing = "the feature" + std::string(missing.size() > 1 ? "s " : " ") + join(missing);
    return s;
  }
  s.structures.pNext = nullptr;
  s.pipeline.pNext = &s.structures;
  VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &s.pipeline};
  vkGetPhysicalDeviceProperties2(pd, &p2);
  s.pipeline.pNext = nullptr;
  s.available = true;
  return s;
}

}  // namespace sc
