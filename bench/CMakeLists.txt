# Benchmarks, run by hand (not by ctest): build/bench/bench_shaderconf
add_executable(bench_shaderconf bench_shaderconf.cpp bench_watch.cpp bench_process.cpp)
shaderconf_target_options(bench_shaderconf)
target_link_libraries(bench_shaderconf PRIVATE shaderconf_suite shaderconf_harness benchmark::benchmark)
target_compile_definitions(bench_shaderconf PRIVATE SHADERCONF_TOOL="$<TARGET_FILE:shaderconf>"
                           SHADERCONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_shaderconf shaderconf)
