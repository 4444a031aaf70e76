# Golden images: the shadow functions rendered on the suite's scenes, compared with the
# committed images (golden/). Apart from the harness: OpenImageIO's shared libraries are not
# needed by `shaderconf run` (nor present on the device machine).
# Debian's OpenImageIO::OpenImageIO target names /usr/include/opencv4 among its include
# directories, which exists only with libopencv-dev (hundreds of MB the project never uses), and
# CMake refuses a target whose include directory is missing: link the libraries it imports.
get_target_property(oiio_lib OpenImageIO::OpenImageIO IMPORTED_LOCATION_NONE)
get_target_property(oiio_util_lib OpenImageIO::OpenImageIO_Util IMPORTED_LOCATION_NONE)
add_library(shaderconf_golden STATIC golden.cpp shadow_images.cpp)
shaderconf_target_options(shaderconf_golden)
target_link_libraries(shaderconf_golden PUBLIC shaderconf_suite shaderconf_report ${oiio_lib} ${oiio_util_lib})
