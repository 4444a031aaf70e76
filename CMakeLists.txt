cmake_minimum_required(VERSION 3.25)
project(shaderconf VERSION 0.5.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Compile options of the project's own targets (shaderconf_target_options), not global ones:
# a dependency built with add_subdirectory, or a probe, gets none of them.
add_library(shaderconf_options INTERFACE)
# Vulkan structs are written `VkFoo x{VK_STRUCTURE_TYPE_FOO}`: the rest zero-initialised on
# purpose, which -Wmissing-field-initializers would flag 700 times.
target_compile_options(shaderconf_options INTERFACE -Wall -Wextra -Wno-missing-field-initializers)
# CI builds with warnings as errors (tools/bootstrap test): a clean build has none, so a new one
# is a real one.
option(SHADERCONF_WERROR "treat warnings as errors" OFF)
if(SHADERCONF_WERROR)
  target_compile_options(shaderconf_options INTERFACE -Werror)
endif()
# Build-tree only: the warnings and -march are how this project builds, not usage requirements
# of the installed package (a static library's private link items are exported, and would
# otherwise drag this target into shaderconf::; the installed reference carries the options a
# consumer needs, reference/CMakeLists.txt).
function(shaderconf_target_options target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:shaderconf_options>)
endfunction()
# The instruction set of the code: x86-64-v2 (SSE4.2), which every x86-64 CPU of the last
# fifteen years runs. The interval judge's lanes take AVX2 or AVX-512 where the CPU has them,
# chosen when the program runs (reference/numerics/lanes_level.h): their code for those levels
# is compiled in beside the baseline's, so one build, and the installed package, run on any
# machine from x86-64-v2 and as fast as a -march=native build where AVX-512 is. The results do
# not depend on the level (no contraction; libm picks its code at run time either way).
# -DSHADERCONF_ARCH=native (or a level) builds for one machine's instruction set instead.
set(SHADERCONF_ARCH "x86-64-v2" CACHE STRING "-march of the build's code (the lanes' levels above it are chosen at run time)")
if(SHADERCONF_ARCH STREQUAL "auto")  # the former default: this machine's level for everything
  set_property(CACHE SHADERCONF_ARCH PROPERTY VALUE "x86-64-v2")
  set(SHADERCONF_ARCH "x86-64-v2")
endif()
if(SHADERCONF_ARCH)
  target_compile_options(shaderconf_options INTERFACE -march=${SHADERCONF_ARCH})
  message(STATUS "shaderconf: -march=${SHADERCONF_ARCH}, lanes up to AVX-512 at run time")
endif()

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
  target_compile_options(shaderconf_options INTERFACE -fsanitize=address,undefined,float-cast-overflow
                         -fno-sanitize-recover=all -fno-sanitize=vptr -fno-omit-frame-pointer)
  target_link_options(shaderconf_options INTERFACE -fsanitize=address,undefined,float-cast-overflow)
endif()

# Every dependency is a Debian package (tools/bootstrap installs them).
find_package(Vulkan REQUIRED)
# glslang 12's export links glslang::SPIRV to plain SPIRV-Tools targets: find those first.
find_package(SPIRV-Tools REQUIRED)
find_package(SPIRV-Tools-opt REQUIRED)
find_package(glslang REQUIRED)
find_package(glm REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)  # the run history (harness/report/history.cpp)
find_package(Boost REQUIRED)    # the Sobol table's generator (tools/generators/gen_sobol.cpp)
# The tests (GoogleTest, ctest) and the benchmarks (Google Benchmark) only where asked for:
# -DBUILD_TESTING=OFF builds the tool alone.
include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()

# No source-tree or build-tree path is compiled into the tool or the harness: the library, the
# baselines and the golden files are those of the checkout the user stands in
# (harness/core/checkout.h), so an installed binary, or one run inside another repository,
# never acts on this tree silently.

# Where the installed package puts things (cmake --install; the block at the end): the headers
# under <prefix>/include/shaderconf, keeping their include paths ("harness/registry/declare.h").
# Set before the targets, whose include directories name it.
include(GNUInstallDirs)
set(SHADERCONF_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/shaderconf)
set(SHADERCONF_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/shaderconf)

# The route of one test, bottom to top (docs/development.md, "Layout"): the reference maths, the harness's
# stages, the suite's declarations of the library's functions, the golden images, the tools.
add_subdirectory(reference)
add_subdirectory(harness)
add_subdirectory(tools/generators)
add_subdirectory(suite)
add_subdirectory(imaging)
add_subdirectory(tools)
if(BUILD_TESTING)
  add_subdirectory(bench)
  add_subdirectory(tests)
endif()

# The installed package (docs/your-tree.md, "Your own functions and ports"): the tool, the harness's
# libraries, their headers and the reference port's, and find_package(shaderconf CONFIG) with
# the targets shaderconf::harness, ::reference, ::suite and ::cli, so that a renderer builds its
# own `shaderconf` with its own functions under test beside this suite (examples/consumer/,
# checked by tests/package/check_package.py). Not installed: the tests, the benchmarks,
# shaderconf-golden and imaging/ (this checkout's golden images), the generators and the
# device tools, which serve this repository only.
set(shaderconf_exported_names
  shaderconf_core core  shaderconf_reference reference  shaderconf_compile compile
  shaderconf_mutate mutate  shaderconf_judge judge  shaderconf_registry registry
  shaderconf_derive derive  shaderconf_vulkan vulkan  shaderconf_run run  shaderconf_report report
  shaderconf_harness harness  shaderconf_suite suite  shaderconf_cli cli  shaderconf shaderconf)
set(shaderconf_exported_targets)
while(shaderconf_exported_names)
  list(POP_FRONT shaderconf_exported_names target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  list(APPEND shaderconf_exported_targets ${target})
endwhile()
# The suite and the tool's code are object files, installed as such: a consumer's executable
# links them whole, so the suite's static registrations (SC_REGISTER_FUNCTION) and the tool's
# main() are there without the linker choosing.
install(TARGETS ${shaderconf_exported_targets} EXPORT shaderconfTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/shaderconf)
install(DIRECTORY harness reference suite DESTINATION ${SHADERCONF_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES tools/commands.h DESTINATION ${SHADERCONF_INSTALL_INCLUDEDIR}/tools)
# The generated headers (tools/generators/) that an installed header includes, and only those:
# the suite's own files use the Sobol and blue-noise tables, but its objects are compiled
# already. Read from the headers at configure time; tests/package checks that every quoted
# include of an installed header resolves inside the installed tree.
file(GLOB_RECURSE shaderconf_installed_headers CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/harness/*.h ${PROJECT_SOURCE_DIR}/reference/*.h ${PROJECT_SOURCE_DIR}/suite/*.h
  ${PROJECT_SOURCE_DIR}/tools/commands.h)
set(shaderconf_installed_generated)
foreach(header ${shaderconf_installed_headers})
  file(STRINGS ${header} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"generated/[^\"]+\"")
  foreach(line ${lines})
    string(REGEX REPLACE ".*\"generated/([^\"]+)\".*" "\\1" name "${line}")
    list(APPEND shaderconf_installed_generated ${PROJECT_BINARY_DIR}/generated-include/generated/${name})
  endforeach()
endforeach()
list(REMOVE_DUPLICATES shaderconf_installed_generated)
if(shaderconf_installed_generated)
  install(FILES ${shaderconf_installed_generated} DESTINATION ${SHADERCONF_INSTALL_INCLUDEDIR}/generated)
endif()

include(CMakePackageConfigHelpers)
install(EXPORT shaderconfTargets NAMESPACE shaderconf:: DESTINATION ${SHADERCONF_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/shaderconfConfig.cmake.in ${PROJECT_BINARY_DIR}/shaderconfConfig.cmake
  INSTALL_DESTINATION ${SHADERCONF_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the declaration API (harness/registry/declare.h).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/shaderconfConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/shaderconfConfig.cmake ${PROJECT_BINARY_DIR}/shaderconfConfigVersion.cmake
  DESTINATION ${SHADERCONF_INSTALL_CMAKEDIR})
# The licence travels with the package (MIT: its notice must be included in copies).
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/shaderconf)
