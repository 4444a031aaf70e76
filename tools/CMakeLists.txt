add_executable(shaderconf shaderconf.cpp)
target_link_libraries(shaderconf PRIVATE shaderconf_suite shaderconf_harness CLI11::CLI11)

# Golden images, kept apart from the harness: OpenImageIO's shared libraries are not needed by
# `shaderconf run` (nor present on the device machine).
# Debian's OpenImageIO::OpenImageIO target names /usr/include/opencv4 among its include
# directories, which exists only with libopencv-dev (hundreds of MB the project never uses), and
# CMake refuses a target whose include directory is missing: link the libraries it imports.
get_target_property(oiio_lib OpenImageIO::OpenImageIO IMPORTED_LOCATION_NONE)
get_target_property(oiio_util_lib OpenImageIO::OpenImageIO_Util IMPORTED_LOCATION_NONE)
add_library(shaderconf_golden STATIC ${PROJECT_SOURCE_DIR}/harness/golden/golden.cpp)
target_link_libraries(shaderconf_golden PUBLIC shaderconf_harness ${oiio_lib} ${oiio_util_lib})
target_compile_definitions(shaderconf_golden PRIVATE SHADERCONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(shaderconf-golden golden.cpp)
target_link_libraries(shaderconf-golden PRIVATE shaderconf_suite shaderconf_golden CLI11::CLI11)
