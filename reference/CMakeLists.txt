# Header-only C++/GLM port of the library: one header per GLSL file, templated on the scalar.
add_library(shaderconf_reference INTERFACE)
target_include_directories(shaderconf_reference INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(shaderconf_reference INTERFACE glm::glm)
