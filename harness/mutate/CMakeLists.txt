# Small wrong changes of the library's function bodies (shaderconf mutate): text in, text out;
# and the scratch copy of the library they are applied to.
add_library(shaderconf_mutate STATIC mutate.cpp scratch.cpp)
shaderconf_target_options(shaderconf_mutate)
target_link_libraries(shaderconf_mutate PUBLIC shaderconf_compile PRIVATE nlohmann_json::nlohmann_json)
