# The command-line tool: one file per subcommand (tools/commands.h), main.cpp and the options
# they share.
set(version_header ${PROJECT_BINARY_DIR}/generated-include/generated/version.h)
add_custom_target(shaderconf_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${version_header}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${version_header} VERBATIM)

# The tool's code as a library (shaderconf::cli of the installed package), main() included: a
# renderer links it with its own declarations and the suite into its own `shaderconf`
# (examples/consumer/). Objects, as the suite is, so that every subcommand and main() reach the
# executable whole. commands.h, installed with it, includes CLI11 and nlohmann_json: public.
add_library(shaderconf_cli OBJECT main.cpp options.cpp run.cpp list.cpp devices.cpp gate.cpp baseline.cpp affected.cpp
                                  drivers.cpp history.cpp dashboard.cpp mutate.cpp coverage.cpp ci.cpp
                                  watch.cpp)
shaderconf_target_options(shaderconf_cli)
add_dependencies(shaderconf_cli shaderconf_version)
# generated/version.h (main.cpp), in the build tree only: the objects are compiled already.
target_link_libraries(shaderconf_cli PUBLIC shaderconf_harness CLI11::CLI11 nlohmann_json::nlohmann_json
                                     PRIVATE $<BUILD_INTERFACE:shaderconf_generated>)

# The tool: the cli's objects and this project's suite (an object library's objects reach only
# the targets that link it directly, hence both).
add_executable(shaderconf)
shaderconf_target_options(shaderconf)
target_link_libraries(shaderconf PRIVATE shaderconf_cli shaderconf_suite)

# The golden images' tool (imaging/): render, compare, update.
add_executable(shaderconf-golden golden.cpp)
shaderconf_target_options(shaderconf-golden)
target_link_libraries(shaderconf-golden PRIVATE shaderconf_golden CLI11::CLI11)
