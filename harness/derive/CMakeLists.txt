# The derived reference (issue 27): a function's allowed sets computed from the SPIR-V of its
# generated kernel, in the interval arithmetic of reference/numerics. No Vulkan.
add_library(shaderconf_derive STATIC derive.cpp)
shaderconf_target_options(shaderconf_derive)
target_link_libraries(shaderconf_derive
  PUBLIC shaderconf_core shaderconf_compile shaderconf_reference
  PRIVATE glslang::SPIRV SPIRV-Tools-opt SPIRV-Tools-static)
