# A renderer's own conformance tool, built against the installed shaderconf package: its
# functions under test (tonemap.cpp: the declaration and the C++ port of shaders/common/
# tonemap.glsl) beside shaderconf's own suite, with shaderconf's command line.
#
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<shaderconf prefix>
#   cmake --build build-consumer
#   build-consumer/consumer-shaderconf run --library-root examples/consumer/shaders --filter reinhard_luma
cmake_minimum_required(VERSION 3.25)
project(shaderconf_consumer LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The package brings the C++ standard, the include paths and the compile options its headers
# need (-ffp-contract=off) with its targets, and nothing of the machine that built it: this
# file's -march is the renderer's choice (the judge's lanes take AVX2 or AVX-512 at run time
# where the CPU has them, whatever it is).
find_package(shaderconf 0.5 CONFIG REQUIRED)

add_executable(consumer-shaderconf tonemap.cpp)
# shaderconf::cli is the tool (main() and every subcommand), shaderconf::suite the project's
# own declarations; both are object libraries, linked directly so that their objects, and the
# static registrations in them, are in the executable.
target_link_libraries(consumer-shaderconf PRIVATE shaderconf::cli shaderconf::suite)
