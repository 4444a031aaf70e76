include(GoogleTest)

# Test support shared by every test binary.
add_library(shaderconf_test_support STATIC gpu_test.cpp main.cpp)
shaderconf_target_options(shaderconf_test_support)
target_link_libraries(shaderconf_test_support PUBLIC shaderconf_harness GTest::gtest)
target_compile_definitions(shaderconf_test_support PUBLIC SHADERCONF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           PRIVATE SHADERCONF_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/spirv-cache")

# One binary per tests/test_<name>.cpp, labelled <name> (ctest -L brdf): one for each library
# file, plus the harness's own tests (tests/harness/*.cpp, label harness). test_raytracing
# (label raytracing) runs its GPU tests only on a device with ray-tracing pipelines and skips
# them elsewhere; its compile and judge tests run everywhere. ctest runs each
# test in its own process; the SPIR-V cache and Mesa's shader cache keep the per-process
# start-up to one Vulkan instance.
function(shaderconf_test name label)
  add_executable(${name} ${ARGN})
  shaderconf_target_options(${name})
  target_link_libraries(${name} PRIVATE shaderconf_suite shaderconf_test_support)
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${label} TIMEOUT 300
    XML_OUTPUT_DIR ${CMAKE_BINARY_DIR}/test-results)
endfunction()

file(GLOB library_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${library_tests})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "^test_" "" label ${name})
  shaderconf_test(${name} ${label} ${source})
endforeach()

# The golden-image test also needs OpenImageIO (imaging/CMakeLists.txt: shaderconf_golden).
target_link_libraries(test_golden PRIVATE shaderconf_golden)
target_compile_definitions(test_golden PRIVATE SHADERCONF_BINARY_DIR="${CMAKE_BINARY_DIR}")

# The hung-shader test has a binary of its own: after it the device is busy for good.
file(GLOB harness_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/harness/test_*.cpp)
list(FILTER harness_tests EXCLUDE REGEX "test_hang\\.cpp$")
shaderconf_test(test_harness harness ${harness_tests})
target_link_libraries(test_harness PRIVATE shaderconf_derive)  # tests/harness/test_derive.cpp
shaderconf_test(test_hang harness harness/test_hang.cpp)

# The published JSON Schemas (schema/) against real output: the committed results and
# baselines of both drivers, a fresh small run and the baseline made from it; and the schema
# must reject the wrong documents of issue 12. Debian's python3-jsonschema, through
# /usr/bin/python3 explicitly (a python3 earlier on PATH, e.g. pyenv's, may lack it).
file(GLOB golden_results ${PROJECT_SOURCE_DIR}/golden/results/*.json)
file(GLOB golden_baselines ${PROJECT_SOURCE_DIR}/golden/baseline/*.json)
set(schema_baseline_args)
foreach(b ${golden_baselines})
  list(APPEND schema_baseline_args --baseline ${b})
endforeach()
add_test(NAME SchemaFile.ResultsAndBaselinesOfRealRuns
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schema.py
          --schema-dir ${PROJECT_SOURCE_DIR}/schema --tool $<TARGET_FILE:shaderconf>
          ${schema_baseline_args} ${golden_results})
set_tests_properties(SchemaFile.ResultsAndBaselinesOfRealRuns PROPERTIES LABELS schema TIMEOUT 300)

# The documentation (README.md, docs/): a measurement in it is generated, never typed, and a
# command it shows exists. The derived-widths table is the one tools/derived-widths makes from
# the committed lavapipe results, the performance table of docs/performance.md the one
# tools/bench-table makes from the committed benchmark runs (bench/results/), the mutation
# scores the ones tools/mutation-table makes from the recorded mutate runs. Every
# `shaderconf ...` of a code block or span names a subcommand and options of the built tool's
# live --help (tests/docs/check_commands.py), a planted wrong page is refused, and
# docs/command-line.md names every option the tool has.
add_test(NAME Docs.DerivedWidthsTableIsGenerated
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/derived-widths ${PROJECT_SOURCE_DIR}/golden/results/MESA_LLVMPIPE.json
          --check ${PROJECT_SOURCE_DIR}/docs/derived-reference.md)
file(GLOB bench_results CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/results/*.json)
add_test(NAME Docs.PerformanceTableIsGenerated
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/bench-table table ${bench_results}
          --check ${PROJECT_SOURCE_DIR}/docs/performance.md)
# The mutation scores (ports, derived reference alone) from the newest recorded pair of runs.
add_test(NAME Docs.MutationTableIsGenerated
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/mutation-table table --latest ${PROJECT_SOURCE_DIR}/bench/results/mutate
          --check ${PROJECT_SOURCE_DIR}/docs/mutation-testing.md)
file(GLOB docs_pages CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
add_test(NAME Docs.CommandsInTheDocsExist
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_commands.py --tool $<TARGET_FILE:shaderconf>
          --bootstrap ${PROJECT_SOURCE_DIR}/tools/bootstrap ${PROJECT_SOURCE_DIR}/README.md ${docs_pages})
add_test(NAME Docs.CommandLinePageNamesEveryOption
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_commands.py --tool $<TARGET_FILE:shaderconf>
          --bootstrap ${PROJECT_SOURCE_DIR}/tools/bootstrap --reference ${PROJECT_SOURCE_DIR}/docs/command-line.md
          ${PROJECT_SOURCE_DIR}/docs/command-line.md)
add_test(NAME Docs.AWrongCommandIsCaught
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_commands.py --tool $<TARGET_FILE:shaderconf>
          --bootstrap ${PROJECT_SOURCE_DIR}/tools/bootstrap
          --expect-problem "no subcommand 'rnu'" --expect-problem "takes no option --untestd"
          --expect-problem "baseline update` takes no option --acept-failures"
          --expect-problem "history import` takes no option --brnach" --expect-problem "no command ['bild']"
          --expect-problem "takes no option --max-sample" --expect-problem "takes no option --min-scor"
          --expect-problem "dashboard` takes no option --ouput"
          --reference ${CMAKE_CURRENT_SOURCE_DIR}/docs/wrong-commands.md --expect-problem "names no --timings of `shaderconf run`"
          ${CMAKE_CURRENT_SOURCE_DIR}/docs/wrong-commands.md)
set_tests_properties(Docs.DerivedWidthsTableIsGenerated Docs.PerformanceTableIsGenerated Docs.MutationTableIsGenerated Docs.CommandsInTheDocsExist
                     Docs.CommandLinePageNamesEveryOption Docs.AWrongCommandIsCaught PROPERTIES LABELS docs)

# The layering of the tree (docs/development.md, "Layout"): no include crosses a layer upward or sideways
# (tests/layering/check_layers.py over every #include line), and the archives of the layers
# that must not need Vulkan (judge, registry, report) reference no vk* symbol.
find_program(SHADERCONF_NM nm REQUIRED)
add_test(NAME Layering.IncludesGoOnlyDownward
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME Layering.JudgeRegistryAndReportNeedNoVulkan
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py --root ${PROJECT_SOURCE_DIR}
          --nm ${SHADERCONF_NM} --vulkan-archive $<TARGET_FILE:shaderconf_vulkan> --no-vulkan $<TARGET_FILE:shaderconf_judge> $<TARGET_FILE:shaderconf_derive> $<TARGET_FILE:shaderconf_registry>
          $<TARGET_FILE:shaderconf_report>)
add_test(NAME Layering.TheCheckCatchesPlantedSlips
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py --self-test)
set_tests_properties(Layering.IncludesGoOnlyDownward Layering.JudgeRegistryAndReportNeedNoVulkan
                     Layering.TheCheckCatchesPlantedSlips PROPERTIES LABELS layering)

# The example CI workflows a renderer repository copies (examples/ci/): they parse, and name
# only subcommands and options the built tool has and commands the bootstrap has; a planted
# mistyped copy of each is refused.
add_test(NAME CiWorkflow.GithubActionsNamesOnlyCommandsThatExist
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ci/check_workflow.py --tool $<TARGET_FILE:shaderconf>
          --bootstrap ${PROJECT_SOURCE_DIR}/tools/bootstrap ${PROJECT_SOURCE_DIR}/examples/ci/github-actions.yml)
add_test(NAME CiWorkflow.GitlabCiNamesOnlyCommandsThatExist
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ci/check_workflow.py --tool $<TARGET_FILE:shaderconf>
          --bootstrap ${PROJECT_SOURCE_DIR}/tools/bootstrap ${PROJECT_SOURCE_DIR}/examples/ci/gitlab-ci.yml)
add_test(NAME CiWorkflow.AMistypedCommandIsCaught
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ci/check_workflow.py --tool $<TARGET_FILE:shaderconf>
          --bootstrap ${PROJECT_SOURCE_DIR}/tools/bootstrap --expect-problem "no command ['bild']"
          --expect-problem "takes no option --untestd" ${CMAKE_CURRENT_SOURCE_DIR}/ci/wrong-workflow.yml)
add_test(NAME CiWorkflow.AMistypedGitlabCommandIsCaught
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ci/check_workflow.py --tool $<TARGET_FILE:shaderconf>
          --bootstrap ${PROJECT_SOURCE_DIR}/tools/bootstrap --expect-problem "takes no option --output-dri"
          --expect-problem "takes no option --dashbord-url" ${CMAKE_CURRENT_SOURCE_DIR}/ci/wrong-gitlab-ci.yml)
# The same workflows run (tests/ci/run_workflow.py): their steps in order with the CI's
# environment, in a scratch renderer repository, through a regression, an untested function,
# a stage file alone, the baseline alone, a branch behind main and a second run; exit code,
# JUnit, comment and results must agree (about 25 s here). A planted broken copy (the gate's
# status swallowed, no --untested, no history kept) must be caught.
add_test(NAME CiWorkflow.TheExampleWorkflowsRunInARendererRepository
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ci/run_workflow.py --tool $<TARGET_FILE:shaderconf>
          --source-dir ${PROJECT_SOURCE_DIR} --work-dir ${CMAKE_BINARY_DIR}/ci-workflow-test/examples
          --github ${PROJECT_SOURCE_DIR}/examples/ci/github-actions.yml
          --github-publish ${PROJECT_SOURCE_DIR}/examples/ci/github-actions-publish.yml
          --gitlab ${PROJECT_SOURCE_DIR}/examples/ci/gitlab-ci.yml)
add_test(NAME CiWorkflow.ABrokenWorkflowIsCaught
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ci/run_workflow.py --tool $<TARGET_FILE:shaderconf>
          --source-dir ${PROJECT_SOURCE_DIR} --work-dir ${CMAKE_BINARY_DIR}/ci-workflow-test/broken
          --github ${CMAKE_CURRENT_SOURCE_DIR}/ci/broken-github-actions.yml
          --cases regression --cases untested --expect-broken regression --expect-broken untested)
set_tests_properties(CiWorkflow.GithubActionsNamesOnlyCommandsThatExist CiWorkflow.GitlabCiNamesOnlyCommandsThatExist
                     CiWorkflow.AMistypedCommandIsCaught CiWorkflow.AMistypedGitlabCommandIsCaught
                     CiWorkflow.TheExampleWorkflowsRunInARendererRepository CiWorkflow.ABrokenWorkflowIsCaught
                     PROPERTIES LABELS ci TIMEOUT 300)

# The installed package (docs/your-tree.md, "Your own functions and ports"): `cmake --install` of this
# tree into build/package-test/prefix, no source or build path in any installed file, and
# examples/consumer built against the prefix alone, its tool passing its own function on its
# own tree, and the run and the gate failing a wrong version of it. The consumer compiles its
# one file and links (the whole test: about 7 s here).
add_test(NAME Package.InstallBuildAndJudgeAConsumer
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.py
          --source-dir ${PROJECT_SOURCE_DIR} --build-dir ${CMAKE_BINARY_DIR}
          --work-dir ${CMAKE_BINARY_DIR}/package-test --cmake ${CMAKE_COMMAND}
          --generator "${CMAKE_GENERATOR}" --cxx-compiler ${CMAKE_CXX_COMPILER})
set_tests_properties(Package.InstallBuildAndJudgeAConsumer PROPERTIES LABELS package TIMEOUT 300)
