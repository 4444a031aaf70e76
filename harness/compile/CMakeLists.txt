# GLSL to SPIR-V: include resolution, glslang, the SPIR-V cache, reflection of the SPIR-V, the
# generated kernels' text.
add_library(shaderconf_compile STATIC compiler.cpp glsl_source.cpp includes.cpp kernel_source.cpp library_config.cpp library_index.cpp spirv_reflect.cpp)
shaderconf_target_options(shaderconf_compile)
target_link_libraries(shaderconf_compile
  PUBLIC shaderconf_core
  PRIVATE nlohmann_json::nlohmann_json
  PRIVATE glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits SPIRV-Tools-opt SPIRV-Tools-static)
