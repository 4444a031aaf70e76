// `shaderconf ci`'s decisions that need no device (harness/report/ci_job.h): which functions a
// change of the committed baseline selects, the CI's branch over a detached checkout's, and
// what ci.json says. The job run whole, in a scratch repository, is tests/ci/run_workflow.py.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "harness/report/ci_job.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json baseline_of(std::initializer_list<std::pair<const char*, int>> maxes) {
  json doc = {{"format", "shaderconf-baseline"}, {"version", 1}, {"driver", {{"driver_id", "MESA_LLVMPIPE"}}},
              {"slack", {{"relative", 1.0 / 64}}}, {"functions", json::object()}};
  for (const auto& [id, max] : maxes) doc["functions"][id] = {{"verdict", "pass"}, {"stats", {{"max_ulp", max}}}};
  return doc;
}

TEST(CiJob, ABaselineChangeSelectsTheFunctionsWhoseRecordsItChanged) {
  const json before = baseline_of({{"D_GGX", 2807}, {"V_SmithGGX", 3}, {"F_Schlick", 81}});
  json after = before;
  after["functions"]["V_SmithGGX"]["stats"]["max_ulp"] = 1;  // tightened
  after["functions"].erase("F_Schlick");                      // removed
  after["functions"]["Fd_Lambert"] = {{"verdict", "pass"}};   // added
  const BaselineChange c = baseline_changes(before, after, "ci/MESA_LLVMPIPE.json");
  EXPECT_EQ(c.ids, (std::vector<std::string>{"F_Schlick", "Fd_Lambert", "V_SmithGGX"}));
  ASSERT_EQ(c.reasons.size(), 3u);
  EXPECT_EQ(c.reasons[0], "ci/MESA_LLVMPIPE.json: F_Schlick removed");
  EXPECT_EQ(c.reasons[1], "ci/MESA_LLVMPIPE.json: Fd_Lambert added");
  EXPECT_EQ(c.reasons[2], "ci/MESA_LLVMPIPE.json: V_SmithGGX changed");
  // Nothing changed: nothing selected (D_GGX above is not among them either).
  EXPECT_TRUE(baseline_changes(before, before, "b.json").ids.empty());
}

TEST(CiJob, ANewBaselineOrAnotherSlackSelectsEveryFunctionOfIt) {
  const json doc = baseline_of({{"D_GGX", 2807}, {"V_SmithGGX", 3}});
  const BaselineChange fresh = baseline_changes(nullptr, doc, "b.json");
  EXPECT_EQ(fresh.ids, (std::vector<std::string>{"D_GGX", "V_SmithGGX"}));
  EXPECT_NE(fresh.reasons.at(0).find("a new baseline"), std::string::npos);
  json looser = doc;
  looser["slack"]["relative"] = 0.5;  // every function's allowance changes, none of its records
  const BaselineChange slack = baseline_changes(doc, looser, "b.json");
  EXPECT_EQ(slack.ids, (std::vector<std::string>{"D_GGX", "V_SmithGGX"}));
  EXPECT_NE(slack.reasons.at(0).find("slack"), std::string::npos);
}

// The two trees as `ci` meets them: the library and its baseline directory now, and the
// merge-base's extracted tree; a file added there, one changed, one not JSON.
TEST(CiJob, BaselineChangesSinceAreReadFromBothTreesByTheirPath) {
  TempDir dir;
  auto write = [](const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  };
  const fs::path now = dir.path() / "now", old = dir.path() / "old";
  fs::create_directories(now / "src/shaders");
  fs::create_directories(old / "src/shaders");
  const json was = baseline_of({{"D_GGX", 2807}, {"V_SmithGGX", 3}});
  json is = was;
  is["functions"]["V_SmithGGX"]["stats"]["max_ulp"] = 1;
  write(old / "ci/shaderconf/MESA_LLVMPIPE.json", was.dump());
  write(now / "ci/shaderconf/MESA_LLVMPIPE.json", is.dump(2));  // reformatted and changed
  write(now / "ci/shaderconf/NVIDIA_PROPRIETARY.json", baseline_of({{"F_Schlick", 81}}).dump());
  write(now / "ci/shaderconf/BROKEN.json", "{ not json");
  write(old / "ci/shaderconf/BROKEN.json", "{}");
  const BaselineChange c = baseline_changes_since(now / "ci/shaderconf", now / "src/shaders", old / "src/shaders");
  EXPECT_EQ(c.ids, (std::vector<std::string>{"V_SmithGGX", "F_Schlick"}));
  bool broken_named = false;
  for (const auto& r : c.reasons) broken_named |= r.find("BROKEN.json: not JSON") != std::string::npos;
  EXPECT_TRUE(broken_named) << ::testing::PrintToString(c.reasons);
  // The same tree on both sides: nothing.
  EXPECT_TRUE(baseline_changes_since(now / "ci/shaderconf", now / "src/shaders", now / "src/shaders").ids.empty());
}

TEST(CiJob, ADetachedCheckoutTakesTheCiBranch) {
  CiEnvironment ci;
  ci.branch = "pr/regression";
  json detached = {{"git", {{"commit", "abc"}, {"branch", "HEAD"}, {"dirty", false}}}};
  stamp_ci_origin(detached, ci);
  EXPECT_EQ(detached["git"]["branch"], "pr/regression");
  json on_branch = {{"git", {{"commit", "abc"}, {"branch", "main"}, {"dirty", false}}}};
  stamp_ci_origin(on_branch, ci);
  EXPECT_EQ(on_branch["git"]["branch"], "main") << "a checkout on a branch keeps git's";
}

TEST(CiJob, TheJobRecordStatesTheExitCodeAsItsVerdict) {
  const CiOutputs out = ci_outputs("/tmp/job-out");
  EXPECT_EQ(out.history, fs::path("/tmp/job-out/history.sqlite"));
  EXPECT_EQ(ci_outputs("/tmp/job-out", "/cache/h.sqlite").history, fs::path("/cache/h.sqlite"));
  CiEnvironment ci;
  ci.change_request = "17";
  for (const auto& [rc, verdict] : {std::pair{0, "pass"}, {1, "fail"}, {2, "error"}}) {
    const json j = ci_job_record(ci, "origin/main", out, rc, rc == 1 ? 1 : 0, false, {"V_SmithGGX"}, "");
    EXPECT_EQ(j["verdict"], verdict);
    EXPECT_EQ(j["exit_code"], rc);
  }
  const json j = ci_job_record(ci, "origin/main", out, 0, 0, true, {}, "https://x.github.io/r/pr-17/");
  EXPECT_EQ(j["ci"]["change_request"], "17");
  EXPECT_EQ(j["outputs"]["comment"], "comment.md");
  EXPECT_EQ(j["outputs"]["dashboard"], "dashboard/index.html");
  EXPECT_TRUE(j["nothing_affected"].get<bool>());
}

}  // namespace
}  // namespace sc::testing
