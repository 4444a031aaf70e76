# The harness: compile, dispatch, judge. A library; the command-line tool and the tests link it.
file(GLOB harness_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shaderconf_harness STATIC ${harness_sources})
target_include_directories(shaderconf_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(shaderconf_harness PRIVATE
  SHADERCONF_DEFAULT_LIBRARY_ROOT="${SHADERCONF_DEFAULT_LIBRARY_ROOT}"
  SHADERCONF_DEFAULT_CACHE_DIR="${SHADERCONF_DEFAULT_CACHE_DIR}")
target_link_libraries(shaderconf_harness
  PUBLIC Vulkan::Vulkan shaderconf_reference nlohmann_json::nlohmann_json
  PRIVATE glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          SPIRV-Tools-opt SPIRV-Tools-static Threads::Threads SQLite::SQLite3)

# The suite's definitions (suite/<library file>.cpp), as objects so that their static
# registrations are never dropped by the linker.
file(GLOB suite_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/suite/*.cpp)
add_library(shaderconf_suite OBJECT ${suite_sources})
target_link_libraries(shaderconf_suite PUBLIC shaderconf_harness)
