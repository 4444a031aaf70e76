# The judges: a GPU value against the set the precision rules allow (reference/numerics), the
# strict, exact and circular judges, ULP statistics, the input domains. No Vulkan.
add_library(shaderconf_judge STATIC circular.cpp domain.cpp judge.cpp stats.cpp)
shaderconf_target_options(shaderconf_judge)
target_link_libraries(shaderconf_judge PUBLIC shaderconf_core shaderconf_reference PRIVATE Threads::Threads)
