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
# Floating point as written. GCC contracts a*b + c into an fma in C++ wherever the target has
# one (-ffp-contract=fast is its default outside ISO C), which would change the float mirror of
# the strict judge (reference/strict.h) and break the error-free transformations the interval
# code rounds with (TwoSum, Dekker's product: reference/interval.h).
add_compile_options(-ffp-contract=off)
# The instruction set: by default the highest x86-64 level this machine runs, for the interval
# judge's lanes (reference/interval_lanes.h: 8 samples at once with AVX-512, 4 with AVX2). The
# results do not depend on it (no contraction, libm picks its code at run time either way).
# A build for another machine names a level it has: -DSHADERCONF_ARCH=x86-64-v3 (or x86-64).
set(SHADERCONF_ARCH "auto" CACHE STRING "-march of the build: auto (this machine's x86-64 level) or a level")
if(SHADERCONF_ARCH STREQUAL "auto")
  try_run(arch_run arch_compiled ${CMAKE_BINARY_DIR}/arch-probe ${CMAKE_SOURCE_DIR}/tools/arch_level.cpp
          RUN_OUTPUT_VARIABLE arch_level)
  string(STRIP "${arch_level}" arch_level)
  set(SHADERCONF_ARCH_LEVEL "${arch_level}")
else()
  set(SHADERCONF_ARCH_LEVEL "${SHADERCONF_ARCH}")
endif()
if(SHADERCONF_ARCH_LEVEL)
  add_compile_options(-march=${SHADERCONF_ARCH_LEVEL})
  message(STATUS "shaderconf: -march=${SHADERCONF_ARCH_LEVEL}")
endif()
set(SHADERCONF_ARCH_LEVEL "${SHADERCONF_ARCH_LEVEL}" CACHE INTERNAL "the -march the build uses (tools/device-pack)")

# AddressSanitizer and UndefinedBehaviorSanitizer, for a build tree of their own
# (tools/bootstrap sanitize, build-sanitize/). -fno-sanitize-recover=all: a UBSan report ends
# the process, so it fails the test or run instead of scrolling by. -fno-sanitize=vptr:
# Debian's glslang is built without RTTI (libglslang.a has no typeinfo symbol at all), and the
# vptr check names the typeinfo of each polymorphic class it checks: with it, a program using
# glslang::TShader and TProgram fails to link ("undefined reference to `typeinfo for
# glslang::TShader'", glslang-dev 12.0.0-2, 2026-12-18). float-cast-overflow: GCC's
# -fsanitize=undefined leaves out the check of a float converted to an integer it does not fit
# (undefined behaviour, and the way a count read from a forged results file used to become
# 2^64 - 1).
option(SHADERCONF_SANITIZE "build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SHADERCONF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-sanitize=vptr
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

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
