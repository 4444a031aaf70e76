include(GoogleTest)

# Test support shared by every test binary.
add_library(shaderconf_test_support STATIC gpu_test.cpp main.cpp)
target_link_libraries(shaderconf_test_support PUBLIC shaderconf_harness GTest::gtest)

# One binary per library file under test, labelled with the file's name (ctest -L brdf), and
# one for the harness's own tests. ctest runs each test in its own process; the SPIR-V cache
# and Mesa's shader cache keep the per-process start-up to one Vulkan instance.
function(shaderconf_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE shaderconf_suite shaderconf_test_support)
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${label} TIMEOUT 300
    XML_OUTPUT_DIR ${CMAKE_BINARY_DIR}/test-results)
endfunction()

shaderconf_test(test_brdf brdf test_brdf.cpp)
shaderconf_test(test_harness harness
  harness/test_stats.cpp harness/test_interval.cpp harness/test_compiler.cpp
  harness/test_kernel.cpp harness/test_context.cpp)
shaderconf_test(test_hang harness harness/test_hang.cpp)
