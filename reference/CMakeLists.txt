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
# The installed package's consumers compile with the -march this build's libraries were compiled
# with (the build tree's own targets have it from shaderconf_options): the lane count of
# numerics/interval_lanes.h follows the instruction set (8 with AVX-512, 4 with AVX2), and a
# consumer's reference port instantiates the same inline lane code as the installed judge, which
# must not have two layouts in one program.
if(SHADERCONF_ARCH_LEVEL)
  target_compile_options(shaderconf_reference INTERFACE $<INSTALL_INTERFACE:-march=${SHADERCONF_ARCH_LEVEL}>)
endif()
