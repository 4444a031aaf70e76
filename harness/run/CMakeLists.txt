# The suite runner: a function's domain into a buffer, its kernel compiled and dispatched in
# chunks, each chunk judged while the next one runs; the worker process `shaderconf run` does
# that in (it can be killed at a function's time limit) and the results it hands back whole.
add_library(shaderconf_run STATIC suite_runner.cpp worker_process.cpp result_wire.cpp derived_judge.cpp watch.cpp run_session.cpp
                                   watch_process.cpp)
shaderconf_target_options(shaderconf_run)
target_link_libraries(shaderconf_run PUBLIC shaderconf_registry shaderconf_vulkan shaderconf_derive)
