// main() of every test binary: registers the registry-driven tests, runs, and leaves the
// process without tearing down a device that a hung dispatch may still occupy.
#include <gtest/gtest.h>

#include <cstdlib>

#include "harness/vulkan/context.h"
#include "tests/gpu_test.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // The tests' SPIR-V cache is the build tree's (a fresh clone starts cold, as CI should), and
  // the library they judge is this checkout's glsl/ wherever ctest starts them; both can be
  // overridden from outside. The tools the tests start inherit both.
  setenv("SHADERCONF_CACHE_DIR", SHADERCONF_TEST_CACHE_DIR, 0);
  if (const char* root = std::getenv("SHADERCONF_LIBRARY_ROOT"); !root || !*root)
    setenv("SHADERCONF_LIBRARY_ROOT", SHADERCONF_SOURCE_DIR "/glsl", 1);
  sc::testing::register_library_file_tests();
  const int rc = RUN_ALL_TESTS();
  sc::exit_process(rc);
}
