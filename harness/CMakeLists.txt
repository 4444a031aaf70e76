# The harness, one static library per stage of a test, each linking only the stages below it
# (tests/layering/check_layers.py holds the include lines to the same order):
#
#   core      errors, the device description (header-only)
#   compile   includes, glslang, the SPIR-V cache and reflection, generated kernel text
#   judge     interval, strict and exact judges, statistics, domains            (no Vulkan)
#   derive    allowed sets derived from a kernel's SPIR-V (issue 27; not yet in `run`) (no Vulkan)
#   registry  what a function under test is, and what came of it                 (no Vulkan)
#   vulkan    context, buffers and images, compute / fragment / ray-tracing kernels
#   run       the suite runner: domain -> dispatch -> readback -> judge
#   report    results files, gate, history, dashboard, JUnit, drivers, affected  (no Vulkan)
#   mutate    the mutation campaign of `shaderconf mutate`: source mutations, each judged by the suite
#
# judge, registry and report never link Vulkan: tests/layering checks that their archives
# reference no vk* symbol.
add_subdirectory(core)
add_subdirectory(compile)
add_subdirectory(mutate)
add_subdirectory(judge)
add_subdirectory(derive)
add_subdirectory(registry)
add_subdirectory(vulkan)
add_subdirectory(run)
add_subdirectory(report)

# Everything above, for the tools, tests and benchmarks on top.
add_library(shaderconf_harness INTERFACE)
target_link_libraries(shaderconf_harness INTERFACE shaderconf_run shaderconf_report shaderconf_mutate)
