cmake_minimum_required(VERSION 3.25)
project(shaderconf LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Vulkan structs are written `VkFoo x{VK_STRUCTURE_TYPE_FOO}`: the rest zero-initialised on
# purpose, which -Wmissing-field-initializers would flag 700 times.
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# Every dependency is a Debian package (tools/bootstrap installs them).
find_package(Vulkan REQUIRED)
# glslang 12's export links glslang::SPIRV to plain SPIRV-Tools targets: find those first.
find_package(SPIRV-Tools REQUIRED)
find_package(SPIRV-Tools-opt REQUIRED)
find_package(glslang REQUIRED)
find_package(glm REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)  # the run history (harness/history.cpp)

# The library under test; kernels include its files relative to this root unless
# --library-root / SHADERCONF_LIBRARY_ROOT points at another checkout.
set(SHADERCONF_DEFAULT_LIBRARY_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/glsl")
# SPIR-V cache inside the build tree by default, so a fresh clone starts clean.
set(SHADERCONF_DEFAULT_CACHE_DIR "${CMAKE_CURRENT_BINARY_DIR}/spirv-cache")

add_subdirectory(reference)
add_subdirectory(harness)
add_subdirectory(tools)
add_subdirectory(bench)

enable_testing()
add_subdirectory(tests)
