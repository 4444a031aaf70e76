add_executable(shaderconf shaderconf.cpp)
target_link_libraries(shaderconf PRIVATE shaderconf_suite shaderconf_harness CLI11::CLI11)
