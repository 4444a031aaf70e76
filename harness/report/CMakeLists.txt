# What a run leaves: results files and their schema, baselines and the gate, the run history
# and its dashboard, JUnit, the driver matrix, `affected`. Reads and writes results; no Vulkan.
add_library(shaderconf_report STATIC affected.cpp ci_env.cpp ci_job.cpp code_host.cpp coverage.cpp dashboard.cpp drivers.cpp gate.cpp gate_render.cpp
                                     history.cpp junit.cpp terminal.cpp
                                     results.cpp results_model.cpp schema.cpp
                                     run_results.cpp)
shaderconf_target_options(shaderconf_report)
target_link_libraries(shaderconf_report PUBLIC shaderconf_registry nlohmann_json::nlohmann_json PRIVATE SQLite::SQLite3)
