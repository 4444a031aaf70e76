// One include rule for compiler, cache key and `affected` (harness/compile/includes.h): both include
// forms, relative to the including file first, an include path, cycles named with their chain.
// Each end-to-end test edits a file reached only through one form and sees the verdict change
// with the SPIR-V cache on: before the one resolver, a file reached through `#include <...>`
// was not in the cache key, and D_GGX passed from the cache with PI set to 3.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <thread>

#include "harness/report/affected.h"
#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/compile/includes.h"
#include "harness/vulkan/compute.h"
#include "tests/gpu_test.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

bool contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

TEST(IncludeDirectives, ReadsBothFormsWithTheirLines) {
  const auto d = include_directives(
      "#version 460\n#include \"a.glsl\"\n  #  include <b/c.glsl>\n// #include \"commented.glsl\"\n#include\n");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].header, "a.glsl");
  EXPECT_TRUE(d[0].local);
  EXPECT_EQ(d[0].line, 2);
  EXPECT_EQ(d[1].header, "b/c.glsl");
  EXPECT_FALSE(d[1].local);
  EXPECT_EQ(d[1].line, 3);
}

// "x": the including file's directory, then the root, then the include path; <x>: the root and
// the include path only.
TEST(IncludeResolver, QuotedIsRelativeToTheIncluderFirstAngleIsNot) {
  TempDir t;
  const fs::path root = t.path() / "shaders", extra = t.path() / "include";
  write(root / "common/noise.glsl", "// common/noise\n");
  write(root / "noise.glsl", "// root noise\n");
  write(root / "common/shadow.glsl", "");
  write(extra / "only_here.glsl", "");
  const IncludeResolver r(root, {extra});
  const fs::path shadow = fs::weakly_canonical(root / "common/shadow.glsl");
  EXPECT_EQ(r.resolve({"noise.glsl", true, 1}, shadow)->name, "common/noise.glsl");
  EXPECT_EQ(r.resolve({"noise.glsl", false, 1}, shadow)->name, "noise.glsl");
  EXPECT_EQ(r.resolve({"noise.glsl", true, 1}, {})->name, "noise.glsl");  // a kernel is in no directory
  EXPECT_EQ(r.resolve({"common/noise.glsl", true, 1}, shadow)->name, "common/noise.glsl");
  const auto outside = r.resolve({"only_here.glsl", true, 1}, shadow);
  ASSERT_TRUE(outside);
  EXPECT_EQ(outside->name, fs::weakly_canonical(extra / "only_here.glsl").generic_string());
  EXPECT_FALSE(r.resolve({"missing.glsl", true, 1}, shadow));
}

// The library with brdf.glsl's include of constants.glsl rewritten into another form: D_GGX
// passes, then PI becomes 3 in the one file reached through that form, and D_GGX fails, with
// the cache on. `constants_at` is where constants.glsl lives afterwards (library-relative, or
// in `include_dir`).
struct IncludeForm {
  const char* name;
  const char* directive;  // replaces `#include "common/constants.glsl"` in common/brdf.glsl
  bool in_include_dir;    // constants.glsl moved to <include dir>/himalaya/constants.glsl
};

class IncludeFormChangesTheVerdict : public GpuTest, public ::testing::WithParamInterface<IncludeForm> {};

TEST_P(IncludeFormChangesTheVerdict, WithTheCacheOn) {
  const IncludeForm form = GetParam();
  ScratchLibrary lib;
  TempDir cache, inc;
  lib.replace("common/brdf.glsl", "#include \"common/constants.glsl\"", form.directive);
  fs::path constants = lib.root() / "common/constants.glsl";
  std::vector<fs::path> include_dirs;
  if (form.in_include_dir) {
    const fs::path moved = inc.path() / "himalaya/constants.glsl";
    fs::create_directories(moved.parent_path());
    fs::copy_file(constants, moved);
    fs::remove(constants);
    constants = moved;
    include_dirs.push_back(inc.path());
  }
  const FunctionUnderTest& f = function("D_GGX");
  {
    Compiler c(lib.root(), cache.path(), include_dirs);
    const auto names = c.includes_of(kernel_source(placed(f, c)));
    const std::string expected = form.in_include_dir ? fs::weakly_canonical(constants).generic_string()
                                                     : std::string("common/constants.glsl");
    EXPECT_TRUE(contains(names, expected)) << form.name << ": the include graph misses " << expected;
    const FunctionResult r = run_function(f, c);
    ASSERT_EQ(r.verdict, Verdict::pass) << r.report(f);
    // `affected` follows the same graph: a change of constants.glsl selects D_GGX.
    std::vector<ChangedPath> changed{{ChangedPath::library, expected, {}, fs::weakly_canonical(constants).generic_string()}};
    EXPECT_TRUE(contains(affected_by(include_graph(c, {&f}), changed).ids, "D_GGX")) << form.name;
  }
  std::string text = read_text(constants);
  const auto at = text.find("const float PI ");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, text.find(';', at) - at, "const float PI = 3.0");
  std::ofstream(constants) << text;
  Compiler c(lib.root(), cache.path(), include_dirs);
  const FunctionResult r = run_function(f, c);
  EXPECT_EQ(c.stats().cache_hits, 0u) << form.name << ": the kernel came from the cache after its include changed";
  EXPECT_EQ(r.verdict, Verdict::fail) << form.name << ": PI = 3 in constants.glsl passed\n" << r.report(f);
}

INSTANTIATE_TEST_SUITE_P(
    Forms, IncludeFormChangesTheVerdict,
    ::testing::Values(IncludeForm{"angle", "#include <common/constants.glsl>", false},
                      IncludeForm{"relative", "#include \"constants.glsl\"", false},
                      IncludeForm{"include_path", "#include <himalaya/constants.glsl>", true}),
    [](const auto& info) { return std::string(info.param.name); });

ShaderSource kernel_including(const std::string& file) {
  return {"kernel test", "#version 460\n#include \"" + file + "\"\nlayout(local_size_x = 1) in;\nvoid main() {}\n",
          Stage::compute, {}};
}

// A file that includes itself before its guard made glslang expand it without end (~100 MB/s
// until the process died). Now the compile fails, naming the chain.
TEST(IncludeCycle, ASelfIncludeBeforeItsGuardIsNamed) {
  TempDir t;
  write(t.path() / "common/a.glsl", "#include \"common/a.glsl\"\n#ifndef A_GLSL\n#define A_GLSL\nfloat a() { return 1.0; }\n#endif\n");
  Compiler c(t.path(), "off");
  try {
    c.compile(kernel_including("common/a.glsl"));
    FAIL() << "a self-including file compiled";
  } catch (const CompileError& e) {
    EXPECT_NE(std::string(e.what()).find("include cycle: common/a.glsl -> common/a.glsl"), std::string::npos) << e.what();
  }
}

TEST(IncludeCycle, AMutualCycleIsNamedWithItsChain) {
  TempDir t;
  write(t.path() / "common/a.glsl", "#include \"b.glsl\"\n#ifndef A_GLSL\n#define A_GLSL\n#endif\n");
  write(t.path() / "common/b.glsl", "#include \"a.glsl\"\n#ifndef B_GLSL\n#define B_GLSL\n#endif\n");
  Compiler c(t.path(), "off");
  try {
    c.compile(kernel_including("common/a.glsl"));
    FAIL() << "an include cycle compiled";
  } catch (const CompileError& e) {
    EXPECT_NE(std::string(e.what()).find("include cycle: common/a.glsl -> common/b.glsl -> common/a.glsl"),
              std::string::npos)
        << e.what();
    // Once: glslang asks again, as a system include, for an include refused as a local one,
    // and the chain was appended twice, run together ("a -> b -> a.glsla -> b -> a").
    const std::string what = e.what();
    EXPECT_EQ(what.find("include cycle: "), what.rfind("include cycle: ")) << what;
    EXPECT_EQ(what.find("common/a.glslcommon"), std::string::npos) << "two chains run together:\n" << what;
  }
}

// Guards first: the second entry of each file is empty, which is no cycle.
TEST(IncludeCycle, GuardedMutualIncludesCompile) {
  TempDir t;
  write(t.path() / "common/a.glsl", "#ifndef A_GLSL\n#define A_GLSL\n#include \"b.glsl\"\nfloat a() { return 1.0; }\n#endif\n");
  write(t.path() / "common/b.glsl", "#ifndef B_GLSL\n#define B_GLSL\n#include \"a.glsl\"\nfloat b() { return 2.0; }\n#endif\n");
  Compiler c(t.path(), "off");
  EXPECT_FALSE(c.compile(kernel_including("common/a.glsl")).empty());
  const auto names = c.includes_of(kernel_including("common/a.glsl").text);
  EXPECT_EQ(names, (std::vector<std::string>{"common/a.glsl", "common/b.glsl"}));
}

TEST(TimeLimit, OneDeadlineForEveryDispatchAndNestedLimitsNeverExtendIt) {
  {
    const TimeLimit outer(1e-3);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(default_timeout_seconds(), 0.0);  // spent: the next wait may not wait at all
    const TimeLimit inner(100.0);
    EXPECT_EQ(default_timeout_seconds(), 0.0);
  }
  EXPECT_FALSE(TimeLimit::active());
  const TimeLimit scope(100.0);
  EXPECT_GT(default_timeout_seconds(), 50.0);
}

TEST(TimeLimit, AMalformedEnvironmentVariableIsAnError) {
  for (const char* bad : {"abc", "0", "-1", "inf", "nan", "30s", "1e300"}) {
    setenv("SHADERCONF_TIMEOUT_S", bad, 1);
    EXPECT_THROW(time_limit_seconds(), Error) << "SHADERCONF_TIMEOUT_S='" << bad << "'";
  }
  setenv("SHADERCONF_TIMEOUT_S", "2.5", 1);
  EXPECT_EQ(time_limit_seconds(), 2.5);
  setenv("SHADERCONF_TIMEOUT_S", "", 1);  // empty is unset
  EXPECT_EQ(time_limit_seconds(), 30.0);
  unsetenv("SHADERCONF_TIMEOUT_S");
  EXPECT_EQ(time_limit_seconds(), 30.0);
}

// `affected` maps suite/<stem>.cpp, reference/<stem>.h and tests/test_<stem>.cpp to the
// functions of the library file <stem>.glsl. A companion named after one library file that
// declares another's functions selects the wrong ones: suite/pt_common.cpp held the nine
// sampling functions of rt/pt_sampling.glsl, so a change to it selected interpolate_hit and
// `gate --since` skipped the nine. Every declaration in suite/<stem>.cpp whose stem is a
// library file's must be placed in a file with that stem. A declaration names its function,
// `.function = "D_GGX"`, and placement its file: the names are read from the source, the
// files from glsl/.
TEST(AffectedCompanions, ASuiteFileNamedAfterALibraryFileDeclaresOnlyItsFunctions) {
  const fs::path suite = fs::path(SHADERCONF_SOURCE_DIR) / "suite";
  const Compiler library(fs::path(SHADERCONF_SOURCE_DIR) / "glsl", "off");
  std::set<std::string> library_stems;
  for (const auto& f : Registry::global().functions()) library_stems.insert(fs::path(placed_file(f, library)).stem().string());
  static const std::regex named(R"re(\.function\s*=\s*"([^"]+)")re");
  size_t checked = 0, companions = 0;
  for (const auto& e : fs::directory_iterator(suite)) {
    if (e.path().extension() != ".cpp" || !library_stems.count(e.path().stem().string())) continue;
    ++companions;
    const std::string text = read_text(e.path());
    size_t here = 0;
    for (std::sregex_iterator it(text.begin(), text.end(), named), end; it != end; ++it, ++here) {
      const std::string function = (*it)[1].str();
      size_t declared = 0;
      for (const auto& f : Registry::global().functions()) {
        if (f.function != function) continue;
        ++declared;
        const std::string file = placed_file(f, library);
        EXPECT_EQ(fs::path(file).stem(), e.path().stem()) << e.path().filename() << " declares " << f.name() << ", which glsl/ places in " << file;
      }
      EXPECT_GT(declared, 0u) << e.path().filename() << " names " << function << ", which no declaration has";
    }
    EXPECT_GT(here, 0u) << e.path().filename() << " names no function: the pattern above no longer reads it";
    checked += here;
  }
  EXPECT_GE(companions, 8u);
  EXPECT_GE(checked, companions);
  // And the mapping itself: the sampling functions' companion selects them, and only them.
  const auto c = classify_repo_path("suite/pt_sampling.cpp", "glsl");
  ASSERT_EQ(c.kind, ChangedPath::companion);
  std::vector<KernelIncludes> graph;
  for (const auto& f : Registry::global().functions()) graph.push_back({f.name(), placed_file(f, library), {placed_file(f, library)}});
  const Affected a = affected_by(graph, {c});
  EXPECT_TRUE(contains(a.ids, "sample_ggx_vndf"));
  EXPECT_FALSE(contains(a.ids, "interpolate_hit"));
}

// The tree mirrors the library (docs/development.md, "Layout"): every file of suite/ and every port of
// reference/common and reference/rt is named after a library file that has functions under
// test, and every such library file has both. A file named after nothing (the old
// suite/shadow_maps.cpp) is a companion `affected` maps to no function.
TEST(AffectedCompanions, EverySuiteFileAndPortIsNamedAfterALibraryFile) {
  const fs::path root(SHADERCONF_SOURCE_DIR);
  const Compiler glsl(root / "glsl", "off");
  std::set<std::string> library;  // "common/brdf"
  for (const auto& f : Registry::global().functions()) {
    const fs::path file = placed_file(f, glsl);
    library.insert((file.parent_path() / file.stem()).string());
  }
  std::set<std::string> suite_stems, ports;
  for (const auto& e : fs::directory_iterator(root / "suite"))
    if (e.path().extension() == ".cpp") suite_stems.insert(e.path().stem().string());
  for (const char* dir : {"common", "rt"})
    for (const auto& e : fs::directory_iterator(root / "reference" / dir)) ports.insert(std::string(dir) + "/" + e.path().stem().string());
  for (const auto& s : suite_stems)
    EXPECT_TRUE(std::any_of(library.begin(), library.end(), [&](const std::string& l) { return fs::path(l).filename() == s; }))
        << "suite/" << s << ".cpp is named after no library file with functions under test";
  for (const auto& l : library) {
    EXPECT_TRUE(suite_stems.count(fs::path(l).filename().string())) << l << ".glsl has no suite/" << fs::path(l).filename().string() << ".cpp";
    EXPECT_TRUE(ports.count(l)) << l << ".glsl has no port reference/" << l << ".h";
  }
  for (const auto& p : ports)
    EXPECT_TRUE(fs::exists(root / "glsl" / (p + ".glsl")))
        << "reference/" << p << ".h is named after no file of glsl/";
}

class SuiteErrors : public GpuTest {};

// An exception from a judge thread other than sc::Error ended the process; now it is this
// function's error.
TEST_F(SuiteErrors, AnExceptionInAJudgeThreadIsTheFunctionsError) {
  const FunctionUnderTest& f = function("D_GGX");
  SuiteRunner runner(gpu(), compiler());
  const JudgeFn throwing = [](const float*, const float*, uint64_t first, size_t, Judgement&) {
    if (first > 0) throw std::out_of_range("a judge read past its table");
  };
  const FunctionResult r = runner.run(f, f.kernel().domain(), throwing);
  EXPECT_EQ(r.verdict, Verdict::error);
  EXPECT_NE(r.error.find("a judge read past its table"), std::string::npos) << r.error;
}

// A function removed from its library file: the error names the file it was expected in, not
// only the generated kernel's line.
TEST_F(SuiteErrors, ARemovedFunctionNamesItsLibraryFile) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "float D_GGX(", "float D_GGX_renamed(");
  Compiler c(lib.root(), "off");
  const FunctionUnderTest& f = function("D_GGX");
  const FunctionResult r = run_function(f, c);
  // Not an error of the harness: the library lacks it (issue 14). The gate still fails on it
  // against a baseline where it passed (GateMissing.APassingFunctionThatGoesMissingIsWorse).
  EXPECT_EQ(r.verdict, Verdict::missing);
  EXPECT_NE(r.error.find("D_GGX is defined by no file of the library (" + lib.root().string()), std::string::npos) << r.error;
}

// A function that hangs: the rest of the suite still runs, on a new device, and the summary,
// the results file and the JUnit file list every function. D_GGX loops until lavapipe's
// 65,535-iteration cut, 2^20 invocations of it, tens of seconds: past the 2 s limit.
TEST(SuiteGoesOn, AfterATimeoutEveryFunctionIsListed) {
  SC_SKIP_UNLESS_LAVAPIPE_ENDS_HANGS();
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "float D_GGX(float NdotH, float roughness) {",
              "float D_GGX(float NdotH, float roughness) {\n"
              "    float sc_x = NdotH;\n"
              "    while (sc_x >= 0.0) sc_x = sc_x * 1.0000001 + roughness + 1.0;\n"
              "    if (sc_x < -1.0) return sc_x;\n");
  TempDir out;
  const auto results = out.path() / "results.json", junit = out.path() / "junit.xml";
  const ToolRun r = run_command("SHADERCONF_TIMEOUT_S=2 SHADERCONF_CACHE_DIR=off " + tool_path().string() +
                                " run --library-root " + lib.root().string() +
                                " --filter 'D_GGX,Fd_Lambert,F_Schlick' --history off --output " + results.string() +
                                " --junit " + junit.string());
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_NE(r.output.find("time limit: D_GGX did not finish within its time limit of 2 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 functions, 2 passed, 1 not"), std::string::npos) << r.output;
  const std::string doc = read_text(results), xml = read_text(junit);
  for (const char* id : {"D_GGX", "Fd_Lambert", "F_Schlick"}) {
    EXPECT_NE(doc.find(std::string("\"id\": \"") + id + "\""), std::string::npos) << id << "\n" << doc.substr(0, 2000);
    EXPECT_NE(xml.find(std::string("name=\"") + id + "\""), std::string::npos) << id << "\n" << xml;
  }
}

}  // namespace
}  // namespace sc::testing
