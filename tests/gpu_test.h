// Test support: one Vulkan context and one compiler per test process, a fixture that fails
// any test during which the validation layer spoke, and the registry-driven test of every
// function under test of a library file.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/vulkan/context.h"
#include "harness/registry/placement.h"
#include "harness/registry/registry.h"
#include "harness/run/suite_runner.h"

namespace sc::testing {

Context& gpu();
Compiler& compiler();  // the default library root and cache
FunctionResult run_function(const FunctionUnderTest& f, Compiler& with = compiler());
// Runs f's kernel on the given inputs (f.input_width() floats each), returns the GPU outputs.
std::vector<float> evaluate(const FunctionUnderTest& f, const std::vector<float>& inputs,
                            Compiler& with = compiler());
const FunctionUnderTest& function(const std::string& id);  // the registered one
// `f` as the library `in` places it (its file filled), for a test that makes f's kernel
// itself; the runner places what it is given. Throws where the library does not judge it.
FunctionUnderTest placed(const FunctionUnderTest& f, const Compiler& in = compiler());

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;  // a validation message is a failure of this test
};

// Declares that this test binary tests every registered function that the tests' library
// (compiler()) places in `file`: one gtest per function, named <suite>.<function>. Written by
// tests/CMakeLists.txt alone, for the binary of each library file (SC_TEST_LIBRARY_FILE in
// the source it generates): no test source names a library file.
bool add_library_file(const std::string& file, const std::string& suite);
void register_library_file_tests();  // called by main() before RUN_ALL_TESTS
// Registers a callback that main() runs before RUN_ALL_TESTS, for tests made from data
// (::testing::RegisterTest); call at namespace scope.
bool add_test_registrar(void (*registrar)());

// A copy of this checkout's glsl/ in a temporary directory, for tests that change the library.
class ScratchLibrary {
 public:
  ScratchLibrary();
  ~ScratchLibrary();
  const std::filesystem::path& root() const { return root_; }
  // Replaces the first occurrence of `from` in `file`; fails the test if it is not there.
  void replace(const std::string& file, const std::string& from, const std::string& to);
  void write(const std::string& file, const std::string& text);

 private:
  std::filesystem::path root_;
};

}  // namespace sc::testing

#define SC_TEST_LIBRARY_FILE(file, suite) \
  static const bool SC_CONCAT(sc_library_file_, __LINE__) [[maybe_unused]] = \
      ::sc::testing::add_library_file(file, suite)
