# Generators of the library's data. gen_poisson writes the Poisson disks into
# glsl/common/shadow.glsl (`gen_poisson --write glsl/common/shadow.glsl`); gen_sobol and
# gen_blue_noise write, at build time, the Sobol direction numbers (from Boost's Joe-Kuo table)
# and the void-and-cluster blue-noise texture of rt/pt_sampling.glsl as headers into the build
# tree (never committed), which the suite and the tests include as "generated/....h".
add_executable(gen_poisson gen_poisson.cpp)
shaderconf_target_options(gen_poisson)
target_link_libraries(gen_poisson PRIVATE shaderconf_reference)

add_executable(gen_sobol gen_sobol.cpp)
shaderconf_target_options(gen_sobol)
target_link_libraries(gen_sobol PRIVATE Boost::headers)
add_executable(gen_blue_noise gen_blue_noise.cpp)
shaderconf_target_options(gen_blue_noise)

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
add_library(shaderconf_generated INTERFACE)
add_dependencies(shaderconf_generated shaderconf_generated_data)
target_include_directories(shaderconf_generated INTERFACE ${shaderconf_generated_dir})
