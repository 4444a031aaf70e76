// Every library file gets its ctest cases without a stub: tests/CMakeLists.txt makes a binary
// for each file of glsl/ that registers the declarations placed in it (tests/gpu_test.h). What
// a contributor can still forget is the declaration itself: a file that defines functions and
// in which no declaration is placed is judged by nobody's port and has no case of its own
// (issue 29), so the check below fails on it. The functions are the ones the harness itself
// finds (LibraryIndex) and the declarations are placed as a run places them (placed_file), so
// a file counts exactly when placement could judge something in it; a file of declarations
// only (constants) needs none.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/registry/placement.h"
#include "harness/registry/registry.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

// The files of `library` that define a function and in which none of `declared` is placed.
std::vector<std::string> files_without_declarations(const Compiler& library, const std::vector<FunctionUnderTest>& declared) {
  std::set<std::string> defining, placed;
  for (const auto& [name, defs] : library.library_index().all())
    for (const auto& d : defs) defining.insert(d.file);
  for (const auto& f : declared) placed.insert(placed_file(f, library));
  std::vector<std::string> out;
  for (const auto& file : defining)
    if (!placed.count(file)) out.push_back(file);
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

TEST(LibraryStubs, EveryLibraryFileWithFunctionsHasADeclaration) {
  const Compiler library(SHADERCONF_SOURCE_DIR "/glsl", "off");
  const auto missing = files_without_declarations(library, Registry::global().functions());
  EXPECT_TRUE(missing.empty()) << "library files that define functions but in which no function under test is "
                                  "declared (declare them in suite/<stem>.cpp with sc::declare and port them in "
                                  "reference/<dir>/<stem>.h: docs/adding-a-function.md): "
                               << joined(missing);
}

// The check above can fail: a copy of glsl/ with a new file of a function (which it names), one
// in a subdirectory (named as a kernel includes it) and one of declarations only (not named).
TEST(LibraryStubs, AFileWithFunctionsAndNoDeclarationIsNamed) {
  ScratchLibrary lib;
  lib.write("common/forgotten.glsl", "float sc_forgotten(float x) { return 2.0 * x; }\n");
  lib.write("rt/more/also_forgotten.glsl", "#include \"common/brdf.glsl\"\nvec2 sc_twice(vec2 v) { return v + v; }\n");
  lib.write("common/more_constants.glsl", "const float SC_E = 2.71828183;\nstruct ScPair { float a, b; };\n");
  const Compiler library(lib.root(), "off");
  EXPECT_EQ(files_without_declarations(library, Registry::global().functions()),
            (std::vector<std::string>{"common/forgotten.glsl", "rt/more/also_forgotten.glsl"}));
}

}  // namespace
}  // namespace sc::testing
