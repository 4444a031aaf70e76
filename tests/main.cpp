// main() of every test binary: registers the registry-driven tests, runs, and leaves the
// process without tearing down a device that a hung dispatch may still occupy.
#include <gtest/gtest.h>

#include "harness/vulkan/context.h"
#include "tests/gpu_test.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  sc::testing::register_library_file_tests();
  const int rc = RUN_ALL_TESTS();
  sc::exit_process(rc);
}
