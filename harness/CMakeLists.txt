# The harness: compile, dispatch, judge. A library; the command-line tool and the tests link it.
add_library(shaderconf_harness STATIC
  context.cpp compiler.cpp kernel.cpp
  stats.cpp judge.cpp domain.cpp registry.cpp suite.cpp results.cpp)
target_include_directories(shaderconf_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(shaderconf_harness PRIVATE
  SHADERCONF_DEFAULT_LIBRARY_ROOT="${SHADERCONF_DEFAULT_LIBRARY_ROOT}"
  SHADERCONF_DEFAULT_CACHE_DIR="${SHADERCONF_DEFAULT_CACHE_DIR}")
target_link_libraries(shaderconf_harness
  PUBLIC Vulkan::Vulkan shaderconf_reference nlohmann_json::nlohmann_json
  PRIVATE glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits Threads::Threads)

# The suite's definitions (one file per library file), as objects so that their static
# registrations are never dropped by the linker.
add_library(shaderconf_suite OBJECT ${PROJECT_SOURCE_DIR}/suite/brdf.cpp)
target_link_libraries(shaderconf_suite PUBLIC shaderconf_harness)
