# Small wrong changes of the library's function bodies (shaderconf mutate): text in, text out;
# the scratch copy of the library they are applied to; and the campaign that judges each one
# with the suite (it runs the suite, so it stands over run and report).
add_library(shaderconf_mutate STATIC mutate.cpp scratch.cpp campaign.cpp campaign_report.cpp judging.cpp)
shaderconf_target_options(shaderconf_mutate)
target_link_libraries(shaderconf_mutate PUBLIC shaderconf_compile shaderconf_run shaderconf_report nlohmann_json::nlohmann_json)
