add_executable(shaderconf shaderconf.cpp)
target_link_libraries(shaderconf PRIVATE shaderconf_suite shaderconf_harness CLI11::CLI11)

# gate, baseline, affected, history, dashboard: the committed baselines and golden images live
# in the source tree, the run history in the build tree.
target_compile_definitions(shaderconf PRIVATE
  SHADERCONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHADERCONF_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_sources(shaderconf PRIVATE gate.cpp history.cpp dashboard.cpp mutate.cpp)

# The Poisson disks of glsl/common/shadow.glsl: `gen_poisson --write glsl/common/shadow.glsl`.
add_executable(gen_poisson gen_poisson.cpp)
target_link_libraries(gen_poisson PRIVATE shaderconf_reference)

# Generated data of rt/pt_sampling.glsl (tools/gen_sobol.cpp, tools/gen_blue_noise.cpp): the
# Sobol direction numbers from Boost's Joe-Kuo table and the void-and-cluster blue-noise
# texture, written as headers into the build tree at build time (never committed) and
# visible to the suite and the tests as "generated/....h".
find_package(Boost REQUIRED)
add_executable(gen_sobol gen_sobol.cpp)
target_link_libraries(gen_sobol PRIVATE Boost::headers)
add_executable(gen_blue_noise gen_blue_noise.cpp)
set(shaderconf_generated_dir ${PROJECT_BINARY_DIR}/generated-include)
add_custom_command(OUTPUT ${shaderconf_generated_dir}/generated/sobol_directions.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${shaderconf_generated_dir}/generated
  COMMAND gen_sobol ${shaderconf_generated_dir}/generated/sobol_directions.h
  DEPENDS gen_sobol VERBATIM)
add_custom_command(OUTPUT ${shaderconf_generated_dir}/generated/blue_noise.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${shaderconf_generated_dir}/generated
  COMMAND gen_blue_noise ${shaderconf_generated_dir}/generated/blue_noise.h
  DEPENDS gen_blue_noise VERBATIM)
add_custom_target(shaderconf_generated_data DEPENDS
  ${shaderconf_generated_dir}/generated/sobol_directions.h ${shaderconf_generated_dir}/generated/blue_noise.h)
add_dependencies(shaderconf_suite shaderconf_generated_data)
target_include_directories(shaderconf_suite PUBLIC ${shaderconf_generated_dir})
target_link_libraries(shaderconf_suite PUBLIC Boost::headers)

# Golden images, kept apart from the harness: OpenImageIO's shared libraries are not needed by
# `shaderconf run` (nor present on the device machine).
# Debian's OpenImageIO::OpenImageIO target names /usr/include/opencv4 among its include
# directories, which exists only with libopencv-dev (hundreds of MB the project never uses), and
# CMake refuses a target whose include directory is missing: link the libraries it imports.
get_target_property(oiio_lib OpenImageIO::OpenImageIO IMPORTED_LOCATION_NONE)
get_target_property(oiio_util_lib OpenImageIO::OpenImageIO_Util IMPORTED_LOCATION_NONE)
add_library(shaderconf_golden STATIC ${PROJECT_SOURCE_DIR}/harness/golden/golden.cpp
                                     ${PROJECT_SOURCE_DIR}/harness/golden/shadow_images.cpp)
target_link_libraries(shaderconf_golden PUBLIC shaderconf_harness ${oiio_lib} ${oiio_util_lib})
target_compile_definitions(shaderconf_golden PRIVATE SHADERCONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(shaderconf-golden golden.cpp)
target_link_libraries(shaderconf-golden PRIVATE shaderconf_suite shaderconf_golden CLI11::CLI11)
