# The suite: one file per GLSL file of the library, named after it, declaring its functions
# under test (SC_REGISTER_FUNCTION); scenes/ holds the synthetic shadow-map scenes. Objects,
# so that their static registrations are never dropped by the linker.
file(GLOB suite_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.cpp)
add_library(shaderconf_suite OBJECT ${suite_sources})
shaderconf_target_options(shaderconf_suite)
# The generated tables (tools/generators) and Boost reach the tests that include them through the
# suite, in the build tree only: the installed suite's objects are compiled already, and no
# installed header includes either.
target_link_libraries(shaderconf_suite PUBLIC shaderconf_run $<BUILD_INTERFACE:shaderconf_generated>
                                              $<BUILD_INTERFACE:Boost::headers>)
