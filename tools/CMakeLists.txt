# The command-line tool: one file per subcommand (tools/commands.h), main.cpp and the options
# they share.
set(version_header ${PROJECT_BINARY_DIR}/generated-include/generated/version.h)
add_custom_target(shaderconf_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${version_header}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${version_header} VERBATIM)

add_executable(shaderconf main.cpp options.cpp run.cpp list.cpp devices.cpp gate.cpp baseline.cpp affected.cpp
                          drivers.cpp history.cpp dashboard.cpp mutate.cpp coverage.cpp)
shaderconf_target_options(shaderconf)
add_dependencies(shaderconf shaderconf_version)
target_link_libraries(shaderconf PRIVATE shaderconf_suite shaderconf_harness CLI11::CLI11)

# The golden images' tool (imaging/): render, compare, update.
add_executable(shaderconf-golden golden.cpp)
shaderconf_target_options(shaderconf-golden)
target_link_libraries(shaderconf-golden PRIVATE shaderconf_golden CLI11::CLI11)
