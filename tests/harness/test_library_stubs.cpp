// Every library file that defines a function has a test binary that declares it
// (SC_TEST_LIBRARY_FILE in a tests/test_<name>.cpp): that stub is what turns the file's
// registered functions into ctest cases. A file without one is judged by `shaderconf run` but
// silently gets no ctest (issue 29), so the check below fails on it. The functions are the
// ones the harness itself finds (LibraryIndex), so a file counts exactly when placement could
// judge something in it; a file of declarations only (constants, the bindings' blocks) needs none.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "harness/compile/includes.h"
#include "harness/compile/library_index.h"
#include "harness/core/error.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

// The library files SC_TEST_LIBRARY_FILE names in the test sources of `tests` (test_*.cpp,
// where tests/CMakeLists.txt makes one binary each).
std::set<std::string> stubbed_files(const fs::path& tests) {
  static const std::regex stub(R"re(SC_TEST_LIBRARY_FILE\(\s*"([^"]+)")re");
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(tests)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name.rfind("test_", 0) != 0 || e.path().extension() != ".cpp") continue;
    std::ifstream in(e.path());
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    for (std::sregex_iterator it(s.begin(), s.end(), stub), end; it != end; ++it) files.insert((*it)[1].str());
  }
  return files;
}

// The files of the library at `root` that define a function and that no stub of `tests` names.
std::vector<std::string> files_without_stub(const fs::path& root, const fs::path& tests) {
  const LibraryIndex index{IncludeResolver(root)};
  std::set<std::string> defining;
  for (const auto& [name, defs] : index.all())
    for (const auto& d : defs) defining.insert(d.file);
  const std::set<std::string> stubbed = stubbed_files(tests);
  std::vector<std::string> missing;
  for (const auto& f : defining)
    if (!stubbed.count(f)) missing.push_back(f);
  return missing;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

TEST(LibraryStubs, EveryLibraryFileWithFunctionsHasATestStub) {
  const fs::path source = SHADERCONF_SOURCE_DIR;
  const auto missing = files_without_stub(source / "glsl", source / "tests");
  EXPECT_TRUE(missing.empty()) << "library files with functions but no SC_TEST_LIBRARY_FILE in tests/test_*.cpp "
                                  "(add tests/test_<name>.cpp with the stub, as tests/test_brdf.cpp has): "
                               << joined(missing);
}

// The check above can fail: a scratch library of a file with a stub, one without (which it
// names), one of declarations only and a stub in a file that is not a test source (neither
// named), and a file in a subdirectory, named as a kernel includes it.
TEST(LibraryStubs, AFileWithFunctionsAndNoStubIsNamed) {
  const fs::path dir = fs::temp_directory_path() / ("sc-library-stubs-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto write = [&](const fs::path& p, const std::string& text) {
    fs::create_directories((dir / p).parent_path());
    std::ofstream(dir / p) << text;
  };
  write("lib/common/tested.glsl", "float tested(float x) { return x; }\n");
  write("lib/common/forgotten.glsl", "float forgotten(float x) { return 2.0 * x; }\n");
  write("lib/common/constants.glsl", "const float PI = 3.14159265;\nstruct S { float a; };\n");
  write("lib/rt/also_forgotten.glsl", "#include \"common/tested.glsl\"\nvec2 twice(vec2 v) { return v + v; }\n");
  write("tests/test_tested.cpp", "SC_TEST_LIBRARY_FILE( \"common/tested.glsl\", \"Tested\");\n");
  write("tests/helper.cpp", "SC_TEST_LIBRARY_FILE(\"common/forgotten.glsl\", \"NotATestBinary\");\n");
  const auto missing = files_without_stub(dir / "lib", dir / "tests");
  fs::remove_all(dir);
  EXPECT_EQ(missing, (std::vector<std::string>{"common/forgotten.glsl", "rt/also_forgotten.glsl"}));
}

}  // namespace
}  // namespace sc::testing
