# Vulkan: instance and device, buffers and images (one allocator, one submission with a time
# limit), compute, fragment and ray-tracing kernels.
add_library(shaderconf_vulkan STATIC buffer.cpp compute.cpp context.cpp fragment.cpp host_image.cpp image.cpp
                                     ray_tracing_support.cpp raytracing.cpp submission.cpp time_limit.cpp)
shaderconf_target_options(shaderconf_vulkan)
target_link_libraries(shaderconf_vulkan PUBLIC shaderconf_compile Vulkan::Vulkan PRIVATE Threads::Threads)
