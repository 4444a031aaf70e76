// The command line (docs/command-line.md, "Exit status": exit 0 when every function passes, 1 when one fails, 2 on a usage
// or driver error): every usage error, bad number or bad environment variable is exit 2 with
// one line naming what is wrong, and is found before anything runs. Each command below is
// given a quick selection, so that, were it accepted, it would run and exit 0 rather than
// take the test's time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "tests/tool_run.h"

namespace sc::testing {
namespace {

const std::string kQuick = " --filter Fd_Lambert --max-samples 256 --no-validation --history off";

// The tool's own lines, without the "$ command" line run_command puts first.
size_t lines_after_command(const ToolRun& r) {
  const auto first = r.output.find('\n');
  const std::string rest = first == std::string::npos ? "" : r.output.substr(first + 1);
  return size_t(std::count(rest.begin(), rest.end(), '\n'));
}

void expect_usage_error(const std::string& args, const std::string& names, const std::string& env = "") {
  const ToolRun r = run_command(env + (env.empty() ? "" : " ") + tool_path().string() + " " + args);
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_EQ(lines_after_command(r), 1u) << "not one line:\n" << r.output;
  EXPECT_NE(r.output.find(names), std::string::npos) << "does not name " << names << ":\n" << r.output;
  EXPECT_EQ(r.output.find("shaderconf run:"), std::string::npos) << "the suite ran:\n" << r.output;
}

TEST(Cli, UnknownFlagsAndSubcommandsExit2WithOneLine) {
  expect_usage_error("run --no-such-flag" + kQuick, "--no-such-flag");
  expect_usage_error("run --filter", "--filter");  // a missing value
  expect_usage_error("", "subcommand");
  expect_usage_error("history --history /tmp/x.sqlite", "subcommand");
  expect_usage_error("gate --frobnicate" + kQuick, "--frobnicate");
}

// What a bug report needs in one command: the version, the commit the tool was built from,
// and the versions of the compiler and Vulkan it judges with.
TEST(Cli, VersionNamesTheCommitGlslangAndVulkan) {
  const ToolRun r = run_tool("--version");
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("shaderconf 0."), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(commit "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("commit unknown"), std::string::npos) << "built from a git checkout:\n" << r.output;
  EXPECT_NE(r.output.find("glslang 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Vulkan headers 1."), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("loader 1."), std::string::npos) << r.output;
}

TEST(Cli, HelpIsExit0) {
  const ToolRun r = run_tool("run --help");
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("--max-samples"), std::string::npos) << r.output;
}

TEST(Cli, CountsAreCheckedNotWrapped) {
  for (const std::string bad : {"-1", "0", "abc", "1.5", "+3", "", "18446744073709551616"}) {
    expect_usage_error("run --no-validation --history off --filter Fd_Lambert --max-samples '" + bad + "'",
                       "--max-samples");
  }
  for (const std::string bad : {"0", "-2", "x", "1001"})
    expect_usage_error("run" + kQuick + " --repeat '" + bad + "'", "--repeat");
  // mutate's counts by the same rule.
  for (const std::string opt : {"--max", "--max-samples"})
    for (const std::string bad : {"0", "-1", "1.5"})
      expect_usage_error("mutate --filter Fd_Lambert " + opt + " '" + bad + "'", opt);
}

TEST(Cli, EmptyValuesAreRefused) {
  const std::vector<std::string> quick = {"--filter Fd_Lambert", "--history off"};
  for (const std::string opt : {"--library-root", "--device", "--filter", "--output", "--junit", "--history"}) {
    std::string args = "run --max-samples 256 --no-validation";
    for (const auto& q : quick)  // the quick selection, but for the option under test
      if (q.substr(0, q.find(' ')) != opt) args += " " + q;
    expect_usage_error(args + " " + opt + " ''", opt);
  }
  expect_usage_error("list --filter ''", "--filter");
}

// An output the run could not write is refused before the run, not after all its work
// (issue 26, item 10): a file that is no regular file, a directory.
TEST(Cli, UnwritableOutputsAreRefusedBeforeTheRun) {
  expect_usage_error("run --output /proc/version" + kQuick, "--output");
  expect_usage_error("run --junit /tmp" + kQuick, "--junit");
  expect_usage_error("gate --markdown /tmp" + kQuick, "--markdown");
}

TEST(Cli, TheTimeLimitVariableIsChecked) {
  for (const std::string bad : {"abc", "0", "-5", "inf", "nan", "1e400", "30s"})
    expect_usage_error("run" + kQuick, "SHADERCONF_TIMEOUT_S", "SHADERCONF_TIMEOUT_S='" + bad + "'");
}

// An empty SHADERCONF_DEVICE, _LIBRARY_ROOT or _HISTORY is as if unset (`VAR= shaderconf run`
// clears it), and a valid time limit runs. An empty SHADERCONF_DEVICE asks for lavapipe, as an
// unset one does: that part needs lavapipe (issue 26: on a machine whose only driver is another,
// the suite runs with SHADERCONF_DEVICE set, and the other variables are checked on that device).
TEST(Cli, EmptyVariablesAreUnsetAndGoodValuesRun) {
  const ToolRun e = run_command("SHADERCONF_LIBRARY_ROOT='' SHADERCONF_HISTORY='' " + tool_path().string() + " run" + kQuick);
  EXPECT_EQ(e.rc, 0) << e.output;
  if (tool_sees_lavapipe()) {
    const ToolRun r = run_command("SHADERCONF_DEVICE='' SHADERCONF_LIBRARY_ROOT='' SHADERCONF_HISTORY='' " +
                                  tool_path().string() + " run" + kQuick);
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_NE(r.output.find("llvmpipe"), std::string::npos) << "an empty SHADERCONF_DEVICE is lavapipe:\n" << r.output;
  } else {
    std::printf("not checked: an empty SHADERCONF_DEVICE means lavapipe, which the loader does not offer here\n");
  }
  const ToolRun t = run_command("SHADERCONF_TIMEOUT_S=2.5 " + tool_path().string() + " run" + kQuick);
  EXPECT_EQ(t.rc, 0) << t.output;
}

// --timings says where the time to the first result went, stage by stage (issue 17): the
// figures are the machine's, the stages are the tool's.
TEST(Cli, TimingsNameEveryStageOfTheStartUp) {
  const ToolRun r = run_tool("run" + kQuick + " --timings");
  EXPECT_EQ(r.rc, 0) << r.output;
  for (const char* stage : {"start-up: ", " ms to the first result: process and options ", " ms, library ",
                            " ms, Vulkan instance and device ", ", beside it the first function's work ahead ",
                            "then the first function (Fd_Lambert) ", ": set-up ", ", dispatch ", ", judge "})
    EXPECT_NE(r.output.find(stage), std::string::npos) << stage << "\n" << r.output;
  EXPECT_EQ(run_tool("run" + kQuick).output.find("start-up:"), std::string::npos) << "printed without --timings";
}

TEST(Cli, AFilterPatternThatMatchesNothingIsNamed) {
  expect_usage_error("run --max-samples 256 --no-validation --history off --filter 'Fd_Lambert,D_GGXX'", "'D_GGXX'");
  expect_usage_error("list --filter 'D_*,nothing/here.glsl'", "'nothing/here.glsl'");
  const ToolRun ok = run_tool("list --filter 'Fd_Lambert,common/brdf.glsl'");
  EXPECT_EQ(ok.rc, 0) << ok.output;
}

}  // namespace
}  // namespace sc::testing
