# sc::Error and the device description: plain data every layer shares.
add_library(shaderconf_core INTERFACE)
# Headers are included from the root ("harness/core/error.h"): this checkout's, or the installed
# <prefix>/include/shaderconf (CMakeLists.txt, the install block).
target_include_directories(shaderconf_core INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                     $<INSTALL_INTERFACE:${SHADERCONF_INSTALL_INCLUDEDIR}>)
# The headers are C++20 (designated initializers, concepts): a consumer of the installed package
# gets the standard with them, whatever its own default.
target_compile_features(shaderconf_core INTERFACE cxx_std_20)
