// Include hygiene of the library (../shared/spec/interface.md, "File layout of the library"):
//   - every file in glsl/ compiles on its own, with only the prerequisites the interface page
//     names for it, in a stage it is meant for;
//   - every file compiles when included twice (its include guard, named after the file);
//   - every combination of the spec's usage table compiles in its stage, each subset of a
//     row too, and each row with every file included twice.
// Every module is also run through the SPIR-V validator (Vulkan 1.2): the ray-tracing stages
// cannot run on lavapipe, so for them this is the check there is.
//
// The files are discovered, not listed: a file of the table that does not exist yet (another
// engineer may be writing it) skips the combinations that name it, with a message saying
// which file is missing; a new file is picked up without editing this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "harness/core/error.h"
#include "harness/compile/spirv_reflect.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

// The files of the library, relative to its root, sorted.
std::vector<std::string> library_files() {
  std::vector<std::string> out;
  const fs::path root = compiler().library_root();
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".glsl")
      out.push_back(fs::relative(e.path(), root).generic_string());
  std::sort(out.begin(), out.end());
  return out;
}

bool exists(const std::string& file) { return fs::exists(compiler().library_root() / file); }

// What a file needs before it (interface.md, column "needs first"), and the stage it is
// compiled alone in: shadow.glsl's prepare_shadow_proj uses dFdx / dFdy (fragment stage
// only, lavapipe has no compute derivatives); rt/ is written for ray-tracing stages
// (payloads, tlas), with HIMALAYA_RT before bindings.glsl. Everything else is stage-free
// and compiled as a compute shader, the stage the harness runs it in.
struct Prerequisites {
  Stage stage = Stage::compute;
  bool rt = false;
  std::vector<std::string> before;
};
Prerequisites prerequisites_of(const std::string& file) {
  if (file == "common/depth.glsl") return {Stage::compute, false, {"common/bindings.glsl"}};
  if (file == "common/shadow.glsl") return {Stage::fragment, false, {"common/bindings.glsl"}};
  if (file.rfind("rt/", 0) == 0) return {Stage::raygen, true, {"common/bindings.glsl"}};
  return {};
}

std::string shader(const std::vector<std::string>& includes) {
  std::ostringstream s;
  s << "#version 460\n";
  for (const auto& f : includes) s << "#include \"" << f << "\"\n";
  s << "void main() {}\n";
  return s.str();
}

// Compiles and validates; "" on success, else the compiler's or the validator's message.
std::string compile_and_validate(const std::string& name, const std::vector<std::string>& includes, Stage stage,
                                 bool rt) {
  std::vector<std::pair<std::string, std::string>> defines;
  if (rt) defines.emplace_back("HIMALAYA_RT", "");
  try {
    const auto words = compiler().compile({name, shader(includes), stage, defines});
    const std::string v = spirv::validate_vulkan_1_2(words);
    return v.empty() ? "" : "SPIR-V validator: " + v;
  } catch (const CompileError& e) {
    return e.what();
  }
}

std::string describe(const std::vector<std::string>& includes, Stage stage, bool rt) {
  std::string s = std::string(stage_name(stage)) + " stage" + (rt ? ", HIMALAYA_RT" : "") + ":";
  for (const auto& f : includes) s += " " + f;
  return s;
}

// ---- every file alone, and twice ------------------------------------------------------------

// One test over all files (not one per file): the files are discovered when the test runs,
// so ctest's list, fixed at build time, never goes stale when a file is added.
TEST(IncludeHygiene, every_file_compiles_on_its_own_with_its_prerequisites) {
  for (const auto& file : library_files()) {
    const Prerequisites p = prerequisites_of(file);
    std::vector<std::string> inc = p.before;
    inc.push_back(file);
    EXPECT_EQ(compile_and_validate("hygiene alone", inc, p.stage, p.rt), "") << describe(inc, p.stage, p.rt);
  }
}

TEST(IncludeHygiene, every_file_compiles_when_included_twice) {
  for (const auto& file : library_files()) {
    const Prerequisites p = prerequisites_of(file);
    std::vector<std::string> inc = p.before;
    inc.push_back(file);
    inc.push_back(file);
    for (const auto& b : p.before) inc.push_back(b);  // the prerequisites again, after it
    EXPECT_EQ(compile_and_validate("hygiene twice", inc, p.stage, p.rt), "") << describe(inc, p.stage, p.rt);
  }
}

// interface.md: "Every file has an include guard named after it (BRDF_GLSL, PT_COMMON_GLSL)".
TEST(IncludeHygiene, every_file_has_the_include_guard_named_after_it) {
  for (const auto& file : library_files()) {
    std::ifstream in(compiler().library_root() / file);
    std::stringstream s;
    s << in.rdbuf();
    std::string guard = fs::path(file).stem().string() + "_GLSL";
    for (char& c : guard) c = char(std::toupper(static_cast<unsigned char>(c)));
    const std::string text = s.str();
    const auto ifndef = text.find("#ifndef " + guard + "\n");
    EXPECT_NE(ifndef, std::string::npos) << file << " lacks #ifndef " << guard;
    if (ifndef != std::string::npos) {
      EXPECT_NE(text.find("#define " + guard + "\n", ifndef), std::string::npos) << file << " lacks #define " << guard;
    }
  }
}

// The tests above must see at least the files this checkout has always had; an empty
// discovery (wrong root) would otherwise pass vacuously.
TEST(IncludeHygiene, discovers_the_library) {
  const auto files = library_files();
  for (const char* f : {"common/constants.glsl", "common/bindings.glsl", "common/brdf.glsl"})
    EXPECT_NE(std::find(files.begin(), files.end(), f), files.end()) << f;
}

// ---- the usage table ----------------------------------------------------------------------

// ../shared/spec/common-shader-library.txt, "Usage Patterns", with the forward shader's
// transform.glsl; ray tracing is compiled in both stages that include pt_common.
struct Usage {
  const char* name;
  Stage stage;
  bool rt;
  std::vector<std::string> files;
};
const std::vector<Usage>& usage_table() {
  static const std::vector<Usage> t{
      {"vertex", Stage::vertex, false, {"common/bindings.glsl"}},
      {"fragment", Stage::fragment, false,
       {"common/bindings.glsl", "common/normal.glsl", "common/brdf.glsl", "common/shadow.glsl",
        "common/transform.glsl"}},
      {"compute", Stage::compute, false, {"common/bindings.glsl", "common/constants.glsl", "common/noise.glsl"}},
      {"raygen", Stage::raygen, true, {"common/bindings.glsl", "rt/pt_common.glsl"}},
      {"closest_hit", Stage::closest_hit, true, {"common/bindings.glsl", "rt/pt_common.glsl"}},
  };
  return t;
}

// Skips (with the names) when a file of the combination is not in the library yet.
#define SC_SKIP_IF_MISSING(files)                                                          \
  do {                                                                                     \
    std::string missing;                                                                   \
    for (const auto& f : files)                                                            \
      if (!exists(f)) missing += (missing.empty() ? "" : ", ") + f;                         \
    if (!missing.empty()) GTEST_SKIP() << "not in the library yet: " << missing;           \
  } while (0)

class UsageRow : public ::testing::TestWithParam<Usage> {};

TEST_P(UsageRow, compiles_in_its_stage) {
  const Usage& u = GetParam();
  SC_SKIP_IF_MISSING(u.files);
  EXPECT_EQ(compile_and_validate("hygiene usage", u.files, u.stage, u.rt), "") << describe(u.files, u.stage, u.rt);
}

TEST_P(UsageRow, compiles_with_every_file_included_twice) {
  const Usage& u = GetParam();
  SC_SKIP_IF_MISSING(u.files);
  std::vector<std::string> inc = u.files;
  inc.insert(inc.end(), u.files.begin(), u.files.end());
  EXPECT_EQ(compile_and_validate("hygiene usage twice", inc, u.stage, u.rt), "") << describe(inc, u.stage, u.rt);
}

// Every non-empty subset of the row, in the row's order, with each member's prerequisites
// put first: a shader that includes only some of the files must not depend on the others.
// Subsets naming a missing file are left out; the test says how many.
TEST_P(UsageRow, every_subset_compiles) {
  const Usage& u = GetParam();
  const size_t n = u.files.size();
  size_t compiled = 0, left_out = 0;
  for (uint32_t mask = 1; mask < (1u << n); ++mask) {
    std::vector<std::string> inc;
    bool missing = false;
    for (size_t i = 0; i < n; ++i) {
      if (!(mask & (1u << i))) continue;
      missing |= !exists(u.files[i]);
      for (const auto& b : prerequisites_of(u.files[i]).before)
        if (std::find(inc.begin(), inc.end(), b) == inc.end()) inc.push_back(b);
      if (std::find(inc.begin(), inc.end(), u.files[i]) == inc.end()) inc.push_back(u.files[i]);
    }
    if (missing) {
      ++left_out;
      continue;
    }
    ++compiled;
    EXPECT_EQ(compile_and_validate("hygiene subset", inc, u.stage, u.rt), "") << describe(inc, u.stage, u.rt);
  }
  if (compiled == 0) GTEST_SKIP() << "every subset names a file that is not in the library yet";
  if (left_out) std::cout << "[   NOTE   ] " << left_out << " subsets left out: they name files not in the library yet\n";
}

std::string usage_name(const ::testing::TestParamInfo<Usage>& info) { return info.param.name; }
INSTANTIATE_TEST_SUITE_P(Spec, UsageRow, ::testing::ValuesIn(usage_table()), usage_name);

// The checker itself: a file whose guard is broken fails the twice-test, and a shader the
// validator rejects is reported, so neither test above can pass vacuously.
TEST(IncludeHygiene, a_missing_guard_and_invalid_spirv_are_caught) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "#ifndef BRDF_GLSL", "#ifndef BRDF_GLSL_NOT_DEFINED");
  Compiler scratch(lib.root());
  EXPECT_THROW(scratch.compile({"guard", shader({"common/brdf.glsl", "common/brdf.glsl"}), Stage::compute, {}}),
               CompileError);
  auto words = compiler().compile({"valid", shader({"common/brdf.glsl"}), Stage::compute, {}});
  EXPECT_EQ(spirv::validate_vulkan_1_2(words), "");
  // Drop the OpMemoryModel (opcode 14): a module without one is invalid.
  for (size_t i = 5; i < words.size(); i += words[i] >> 16)
    if ((words[i] & 0xffffu) == 14) {
      words.erase(words.begin() + long(i), words.begin() + long(i + (words[i] >> 16)));
      break;
    }
  EXPECT_NE(spirv::validate_vulkan_1_2(words), "");
}

}  // namespace
}  // namespace sc::testing
