# The functions under test (the suite registers them) and the result of running one. No
# Vulkan: the report layer reads both.
add_library(shaderconf_registry STATIC placement.cpp registry.cpp result.cpp derived_declarations.cpp)
shaderconf_target_options(shaderconf_registry)
target_link_libraries(shaderconf_registry PUBLIC shaderconf_compile shaderconf_judge)
