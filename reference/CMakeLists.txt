# Header-only C++/GLM port of the library and the numerics it is judged with:
#   numerics/  ULP, Interval and its built-ins, lanes, the strict float, branches
#   texture/   Vulkan texture sampling and BC5 decoding, as allowed ranges
#   common/ rt/  one header per GLSL file of the library, at the same path
add_library(shaderconf_reference INTERFACE)
target_include_directories(shaderconf_reference INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                          $<INSTALL_INTERFACE:${SHADERCONF_INSTALL_INCLUDEDIR}>)
target_compile_features(shaderconf_reference INTERFACE cxx_std_20)
target_link_libraries(shaderconf_reference INTERFACE glm::glm)
# Floating point as written, in every file that includes these headers. GCC contracts a*b + c
# into an fma in C++ wherever the target has one (-ffp-contract=fast is its default outside
# ISO C), which would change the float mirror of the strict judge (numerics/strict.h) and break
# the error-free transformations the interval code rounds with (TwoSum, Dekker's product:
# numerics/interval.h).
target_compile_options(shaderconf_reference INTERFACE -ffp-contract=off)
# The lanes of numerics/interval_lanes.h are compiled for AVX2 and AVX-512 beside the
# consumer's own instruction set (target pragmas, numerics/lanes_each_level.h): nothing of
# this machine's goes to the installed package, whose consumers build with their own -march.
# GCC notes at every 32- and 64-byte vector of those levels that its argument ABI differs from
# the baseline's; no such vector crosses from one level to another (lanes_each_level.h), and
# the note would be a warning in every file that judges on lanes.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(shaderconf_reference INTERFACE -Wno-psabi)
endif()
