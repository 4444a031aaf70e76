# Small wrong changes of the library's function bodies (shaderconf mutate): text in, text out.
add_library(shaderconf_mutate STATIC mutate.cpp)
shaderconf_target_options(shaderconf_mutate)
target_link_libraries(shaderconf_mutate PUBLIC shaderconf_compile)
