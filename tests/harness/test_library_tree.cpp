// Library trees laid out in ways this repository's glsl/ is not (issue 26, item 14): code in
// `#if 0`, files that are links looping onto each other, an include directory that is the
// whole file system, a relative XDG_CACHE_HOME, a branch behind main, a Latin-1 branch name,
// --max-samples. Each ends in a correct result or one clear error, never a lost run.
#include <gtest/gtest.h>

#include <set>

#include <algorithm>
#include <cstdlib>
#include <optional>

#include "harness/compile/glsl_source.h"
#include "harness/compile/includes.h"
#include "harness/compile/library_index.h"
#include "harness/core/checkout.h"
#include "harness/core/error.h"
#include "harness/report/affected.h"
#include "harness/report/schema.h"
#include "tests/gpu_test.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> function_names(const std::string& text) {
  std::vector<std::string> names;
  for (const auto& f : glsl_functions(glsl_tokens(text), "x.glsl")) names.push_back(f.name);
  return names;
}

// A definition in an `#if 0` group is never compiled: `coverage` listed it as untested and
// mutate drew mutants from it. Only a literal decides; every other condition is the kernel's.
TEST(ConstantConditionals, DeadGroupsDefineNothingAndLiveOnesStay) {
  const std::string text =
      "#ifndef GUARD\n#define GUARD\n"
      "float live_a() { return 1.0; }\n"
      "#if 0\nfloat dead_a() { return 2.0; }\n#if FOO\nfloat dead_nested() { return 0.0; }\n#endif\n"
      "#else\nfloat live_else() { return 3.0; }\n#endif\n"
      "#if 1\nfloat live_one() { return 4.0; }\n#else\nfloat dead_else() { return 5.0; }\n#endif\n"
      "#  if false // off for now\nfloat dead_false() { return 6.0; }\n#elif 1\nfloat live_elif() { return 7.0; }\n"
      "#else\nfloat dead_after_elif() { return 8.0; }\n#endif\n"
      "#if 0\nfloat dead_b() { return 9.0; }\n#elif defined(BAR)\nfloat live_unknown_elif() { return 1.0; }\n#endif\n"
      "#ifdef BAZ\nfloat live_ifdef() { return 1.0; }\n#else\nfloat live_ifdef_else() { return 1.0; }\n#endif\n"
      "#endif\n";
  EXPECT_EQ(function_names(text),
            (std::vector<std::string>{"live_a", "live_else", "live_one", "live_elif", "live_unknown_elif", "live_ifdef",
                                      "live_ifdef_else"}));
}

TEST(ConstantConditionals, TheLibraryIndexOmitsDeadDefinitions) {
  TempDir t;
  write_library_file(t.path() / "common/a.glsl", "float kept() { return 1.0; }\n#if 0\nfloat disabled() { return 2.0; }\n#endif\n");
  const LibraryIndex index{IncludeResolver(t.path())};
  EXPECT_EQ(index.all().count("kept"), 1u);
  EXPECT_EQ(index.all().count("disabled"), 0u) << "a function inside #if 0 is indexed";
}

// Two library files that are links to each other are no files: before, the index's walk threw
// on the loop (ELOOP) and the whole run ended in an error.
TEST(LibraryTree, FilesThatLinkToEachOtherAreSkipped) {
  TempDir t;
  write_library_file(t.path() / "common/real.glsl", "float real_one() { return 1.0; }\n");
  fs::create_symlink("b.glsl", t.path() / "common/a.glsl");
  fs::create_symlink("a.glsl", t.path() / "common/b.glsl");
  fs::create_symlink("nowhere.glsl", t.path() / "common/dangling.glsl");
  const LibraryIndex index{IncludeResolver(t.path())};
  EXPECT_EQ(index.all().count("real_one"), 1u);
  EXPECT_EQ(index.files(), 1u);
}

// `--include-dir /` walked the whole file system, /proc included, for minutes.
TEST(LibraryTree, TheFileSystemsRootIsNoIncludeDirectory) {
  TempDir t;
  write_library_file(t.path() / "common/a.glsl", "float a() { return 1.0; }\n");
  try {
    const LibraryIndex index{IncludeResolver(t.path(), {"/"})};
    FAIL() << "the file system's root was walked as an include directory";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("root of the file system"), std::string::npos) << e.what();
  }
  const ToolRun r = run_tool("coverage --library-root " + t.path().string() + " --include-dir /");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("root of the file system"), std::string::npos) << r.output;
}

TEST(LibraryTree, ADirectoryOfTooManyEntriesIsNamed) {
  TempDir t;
  write_library_file(t.path() / "lib/common/a.glsl", "float a() { return 1.0; }\n");
  // The limit lowered to 100 (kMaxEntries' 200,001 directories would take the test half a
  // minute): 101 empty directories.
  const fs::path big = t.path() / "big";
  fs::create_directories(big);
  for (size_t i = 0; i <= 100; ++i) fs::create_directory(big / std::to_string(i));
  EXPECT_NO_THROW(LibraryIndex(IncludeResolver(t.path() / "lib", {big}), 102));
  try {
    const LibraryIndex index(IncludeResolver(t.path() / "lib", {big}), 100);
    FAIL() << "an include directory of more than its limit of entries was walked";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds more than"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(big.string()), std::string::npos) << e.what();
  }
}

// The XDG Base Directory Specification: a relative XDG_CACHE_HOME is invalid and ignored. It
// put the SPIR-V cache inside whatever directory the tool was started in.
TEST(CacheDirectory, ARelativeXdgCacheHomeIsIgnored) {
  const auto saved = [](const char* name) {
    const char* v = std::getenv(name);
    return v ? std::optional<std::string>(v) : std::nullopt;
  };
  const auto cache = saved("SHADERCONF_CACHE_DIR"), xdg = saved("XDG_CACHE_HOME"), home = saved("HOME");
  unsetenv("SHADERCONF_CACHE_DIR");
  setenv("HOME", "/home/someone", 1);
  setenv("XDG_CACHE_HOME", "relative/cache", 1);
  EXPECT_EQ(default_cache_dir(), fs::path("/home/someone/.cache/shaderconf/spirv"));
  setenv("XDG_CACHE_HOME", "/var/cache/x", 1);
  EXPECT_EQ(default_cache_dir(), fs::path("/var/cache/x/shaderconf/spirv"));
  const auto restore = [](const char* name, const std::optional<std::string>& v) {
    if (v) setenv(name, v->c_str(), 1);
    else unsetenv(name);
  };
  restore("SHADERCONF_CACHE_DIR", cache);
  restore("XDG_CACHE_HOME", xdg);
  restore("HOME", home);
}

// `--since main` on a branch that is behind main: what the branch changed, not main's own
// changes since the branch point (issue 28). Against main itself, a.glsl, which only main
// changed, was listed too.
TEST(ChangedSince, ABranchBehindMainIsDiffedFromTheMergeBase) {
  TempDir t;
  const fs::path repo = t.path() / "renderer";
  write_library_file(repo / "glsl/common/a.glsl", "float a() { return 1.0; }\n");
  write_library_file(repo / "glsl/common/b.glsl", "float b() { return 2.0; }\n");
  const std::string git = "git -C " + repo.string() + " -c user.name=t -c user.email=t@example.invalid ";
  const auto sh = [](const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); };
  ASSERT_EQ(sh(git + "init -q -b main && " + git + "add -A && " + git + "commit -qm base"), 0);
  ASSERT_EQ(sh(git + "checkout -qb feature"), 0);
  write_library_file(repo / "glsl/common/b.glsl", "float b() { return 3.0; }\n");
  ASSERT_EQ(sh(git + "commit -qam 'feature changes b'"), 0);
  ASSERT_EQ(sh(git + "checkout -q main"), 0);
  write_library_file(repo / "glsl/common/a.glsl", "float a() { return 4.0; }\n");
  ASSERT_EQ(sh(git + "commit -qam 'main changes a'"), 0);
  ASSERT_EQ(sh(git + "checkout -q feature"), 0);

  std::vector<std::string> changed;
  for (const auto& c : changed_since("main", repo / "glsl")) changed.push_back(c.path);
  EXPECT_EQ(changed, std::vector<std::string>{"common/b.glsl"});

  // No common history (an orphan branch): a clear error, not a diff against everything.
  ASSERT_EQ(sh(git + "checkout -q --orphan lonely && " + git + "commit -qm lonely"), 0);
  try {
    changed_since("main", repo / "glsl");
    FAIL() << "a branch with no common ancestor was diffed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no common ancestor"), std::string::npos) << e.what();
  }
}

// A git branch is the user's bytes too: one named "caf\xe9" (Latin-1) ended the run with
// nlohmann's invalid-UTF-8 exception after the table, with no results file (issue 26, item 8).
TEST(NonUtf8Branch, TheRunKeepsItsResults) {
  TempDir t;
  const fs::path repo = t.path() / "renderer", results = t.path() / "r.json";
  for (const char* f : {"common/brdf.glsl", "common/constants.glsl"}) {
    fs::create_directories((repo / "glsl" / f).parent_path());
    fs::copy_file(fs::path(SHADERCONF_SOURCE_DIR) / "glsl" / f, repo / "glsl" / f);
  }
  const std::string git = "git -C " + repo.string() + " -c user.name=t -c user.email=t@example.invalid ";
  ASSERT_EQ(std::system((git + "init -q -b $(printf 'caf\\351') && " + git + "add -A && " + git + "commit -qm base").c_str()),
            0);
  // SHADERCONF_SOURCE_GIT (the device bundle's commit) would stand for the repository's own.
  const ToolRun r = run_command("env -u SHADERCONF_SOURCE_GIT SHADERCONF_LIBRARY_ROOT= " + tool_path().string() + " -C " + repo.string() +
                                " run --filter Fd_Lambert --max-samples 256 --history off --output " + results.string());
  EXPECT_EQ(r.rc, 0) << r.output;
  const nlohmann::json doc = read_results_file(results);  // the strict reader: valid UTF-8 throughout
  EXPECT_EQ(doc.at("git").at("branch"), "caf\\xE9");
}

// `--max-samples N` takes N samples spread evenly over the domain, not its first N: D_GGX's
// domain is NdotH x roughness with roughness fastest, so its first 65,536 samples were 64
// values of NdotH near 0, where d = NdotH^2 (a2 - 1) + 1 is ~1 whatever a2 is, and a D_GGX with
// `a2 + 1.0` passed there (issue 28). The same change fails the whole domain.
TEST(MaxSamples, AreSpreadOverTheDomainNotItsCorner) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "(a2 - 1.0)", "(a2 + 1.0)");
  TempDir t;
  const fs::path out = t.path() / "r.json";
  const ToolRun r = run_tool("run --library-root " + lib.root().string() +
                             " --filter D_GGX --all-samples --max-samples 65536 --history off --output " + out.string());
  EXPECT_EQ(r.rc, 1) << "a wrong D_GGX passed 65,536 samples:\n" << r.output;
  const nlohmann::json doc = read_results_file(out);
  ASSERT_EQ(doc.at("functions").size(), 1u);
  EXPECT_EQ(doc["functions"][0].at("samples"), 65536);
  // The unchanged library still passes the same spread.
  const ToolRun ok = run_tool("run --filter D_GGX --all-samples --max-samples 65536 --history off");
  EXPECT_EQ(ok.rc, 0) << ok.output;
}

// Nor at a fixed stride: 4096 of V_SmithGGX's 2^20 samples at stride 256 all had roughness 0
// (its fastest factor has a radix that divides 256), where `(1.0 + a2)` for `(1.0 - a2)`
// changes nothing, and the wrong V_SmithGGX passed (found by `mutate --reference derived`).
TEST(MaxSamples, AreNotAFixedStrideThatHoldsAFactorStill) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "float ggxV = NdotL * sqrt(NdotV * NdotV * (1.0 - a2) + a2);",
              "float ggxV = NdotL * sqrt(NdotV * NdotV * (1.0 + a2) + a2);");
  const ToolRun r = run_tool("run --library-root " + lib.root().string() +
                             " --filter V_SmithGGX --all-samples --max-samples 4096 --history off");
  EXPECT_EQ(r.rc, 1) << "a wrong V_SmithGGX passed 4096 samples:\n" << r.output;
  std::set<uint64_t> offsets;
  for (uint64_t k = 0; k < 4096; ++k) offsets.insert(spread_index(k, 4096, 1 << 20) % 128);
  EXPECT_EQ(offsets.size(), 128u);
}

}  // namespace
}  // namespace sc::testing
