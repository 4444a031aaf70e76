// The device a run judged, as the results file names it: plain data, so that the layers that
// read and write results (harness/report) need no Vulkan. Filled by the context
// (harness/vulkan/context.cpp) from the physical device's properties.
#pragma once

#include <string>

namespace sc {

struct DeviceInfo {
  std::string name;            // VkPhysicalDeviceProperties::deviceName
  std::string driver_name;     // VkPhysicalDeviceDriverProperties::driverName
  std::string driver_info;     // driverInfo (Mesa: "Mesa 22.3.6 (LLVM 15.0.6)")
  std::string driver_version;  // decoded driverVersion
  std::string api_version;
  std::string driver_id;       // VkDriverId by its name without the prefix: "MESA_LLVMPIPE"
  bool signed_zero_inf_nan_preserve_float32 = false;  // the strict judge's execution mode
  bool is_lavapipe() const { return driver_id == "MESA_LLVMPIPE"; }
  std::string label() const { return name + " / " + driver_name + " " + driver_info; }   // "llvmpipe (LLVM 15.0.6, 256 bits) / llvmpipe Mesa 22.3.6"
};

}  // namespace sc
