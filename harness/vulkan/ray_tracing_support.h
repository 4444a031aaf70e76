// Whether a device offers ray-tracing pipelines, and if not what it lacks: asked by the
// context before it creates the device (ContextOptions::ray_tracing enables them only where
// they are offered), and by the ray-tracing scene for its alignments. Apart from
// raytracing.h, so that the context does not depend on the pipelines built on top of it.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <string>

namespace sc {

// The device extensions a ray-tracing pipeline needs on a Vulkan 1.2 device (the others of
// their dependency lists, buffer device address, descriptor indexing, SPIR-V 1.4 and float
// controls, are core in 1.2).
inline constexpr std::array<const char*, 3> kRayTracingExtensions = {
    VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME, VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME,
    VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME};

struct RayTracingSupport {
  bool available = false;
  std::string missing;  // "" when available; else what the device lacks, one line
  // Valid when available:
  VkPhysicalDeviceRayTracingPipelinePropertiesKHR pipeline{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_PROPERTIES_KHR};
  VkPhysicalDeviceAccelerationStructurePropertiesKHR structures{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR};
};
// Vulkan 1.2, the three extensions, and the features bufferDeviceAddress,
// accelerationStructure and rayTracingPipeline.
RayTracingSupport query_ray_tracing(VkPhysicalDevice device);

}  // namespace sc
