# sc::Error and the device description: plain data every layer shares.
add_library(shaderconf_core INTERFACE)
target_include_directories(shaderconf_core INTERFACE ${PROJECT_SOURCE_DIR})
