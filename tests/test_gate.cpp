// The pull-request gate (harness/gate.h), the affected-test selection (harness/affected.h) and,
// end to end through the shaderconf tool, the done-means: a change to brdf.glsl that
// worsens D_GGX's max error fails `gate` with a table naming D_GGX, and `gate --since REV`
// runs only the functions whose kernels include the changed file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "harness/affected.h"
#include "harness/error.h"
#include "harness/gate.h"
#include "tests/gpu_test.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A results record as `shaderconf run` writes it, reduced to what the gate reads.
json record(const std::string& id, const std::string& verdict, uint64_t max_ulp, uint64_t p999,
            uint64_t samples = 1u << 20, uint64_t nonfinite = 0) {
  return {{"id", id},
          {"function", id},
          {"file", "common/brdf.glsl"},
          {"samples", samples},
          {"values", samples},
          {"verdict", verdict},
          {"failed", verdict == "pass" ? 0 : 7},
          {"stats", {{"max_ulp", max_ulp}, {"p999_ulp", p999}, {"nonfinite", nonfinite}}},
          {"histogram", {{"bins", {"0", "1"}}, {"counts", {1, 2}}, {"nonfinite", nonfinite}}},
          {"wall_s", 0.25},
          {"worst", json::array()}};
}

json results(std::vector<json> fns) {
  return {{"format", "shaderconf-results"},
          {"version", 1},
          {"created", "2026-12-12T00:00:00Z"},
          {"driver",
           {{"driver_id", "MESA_LLVMPIPE"}, {"driver_name", "llvmpipe"}, {"driver_info", "Mesa 22.3.6"}, {"device", "llvmpipe"}}},
          {"functions", fns}};
}

json base_results() { return results({record("D_GGX", "pass", 2807, 1736), record("Fd_Lambert", "pass", 0, 0)}); }
json base() { return make_baseline(base_results(), json()); }

const GateChange* find_change(const GateReport& r, const std::string& id, const std::string& what) {
  for (const auto& c : r.changes)
    if (c.id == id && c.what == what) return &c;
  return nullptr;
}


TEST(Gate, IdenticalResultsPass) {
  const GateReport r = gate(base(), base_results());
  EXPECT_FALSE(r.failed()) << r.table();
  EXPECT_TRUE(r.changes.empty()) << r.table();
  EXPECT_EQ(r.compared, (std::vector<std::string>{"D_GGX", "Fd_Lambert"}));
  EXPECT_NE(r.table().find("gate passed"), std::string::npos) << r.table();
}

// ceil(2807 / 64) = 44 ULP: 2851 is within the slack, 2852 is not.
TEST(Gate, MaxErrorGrowthBeyondTheSlackFailsAndNamesTheFunction) {
  EXPECT_EQ(GateSlack{}.allowed_growth(2807), 44u);
  EXPECT_EQ(GateSlack{}.allowed_growth(0), 0u);  // an exact function must stay exact
  EXPECT_EQ(GateSlack{}.allowed_growth(3), 1u);
  EXPECT_FALSE(gate(base(), results({record("D_GGX", "pass", 2851, 1736), record("Fd_Lambert", "pass", 0, 0)})).failed());
  const GateReport r = gate(base(), results({record("D_GGX", "pass", 2852, 1736), record("Fd_Lambert", "pass", 0, 0)}));
  ASSERT_TRUE(r.failed());
  const GateChange* c = find_change(r, "D_GGX", "max ULP");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_TRUE(c->worse);
  EXPECT_EQ(c->before, "2807");
  EXPECT_EQ(c->after, "2852");
  EXPECT_EQ(c->note, "+45 ULP, slack 44");
  EXPECT_NE(r.table().find("GATE FAILED"), std::string::npos);
  // The Markdown row links to the function's dashboard panel.
  EXPECT_NE(r.markdown("https://ci/dash/index.html").find("[D\\_GGX](https://ci/dash/index.html#fn-D_GGX)"),
            std::string::npos)
      << r.markdown("https://ci/dash/index.html");
}

TEST(Gate, AnExactFunctionThatLosesOneUlpFails) {
  const GateReport r = gate(base(), results({record("D_GGX", "pass", 2807, 1736), record("Fd_Lambert", "pass", 1, 0)}));
  ASSERT_NE(find_change(r, "Fd_Lambert", "max ULP"), nullptr) << r.table();
  EXPECT_TRUE(r.failed());
}

TEST(Gate, P999GrowthFails) {
  const GateReport r = gate(base(), results({record("D_GGX", "pass", 2807, 1800), record("Fd_Lambert", "pass", 0, 0)}));
  const GateChange* c = find_change(r, "D_GGX", "p99.9 ULP");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_EQ(c->note, "+64 ULP, slack 28");
}

TEST(Gate, VerdictChangeToFailOrErrorFails) {
  for (const char* v : {"fail", "error"}) {
    const GateReport r = gate(base(), results({record("D_GGX", v, 2807, 1736), record("Fd_Lambert", "pass", 0, 0)}));
    const GateChange* c = find_change(r, "D_GGX", "verdict");
    ASSERT_NE(c, nullptr) << r.table();
    EXPECT_TRUE(c->worse);
    EXPECT_EQ(c->after, v);
  }
}

TEST(Gate, GainedNonFiniteResultsFail) {
  const GateReport r =
      gate(base(), results({record("D_GGX", "pass", 2807, 1736, 1u << 20, 3), record("Fd_Lambert", "pass", 0, 0)}));
  const GateChange* c = find_change(r, "D_GGX", "non-finite");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_EQ(c->note, "+3 values");
  EXPECT_TRUE(r.failed());
}

TEST(Gate, LostSamplesFail) {
  const GateReport r = gate(base(), results({record("D_GGX", "pass", 2807, 1736, 1000), record("Fd_Lambert", "pass", 0, 0)}));
  ASSERT_NE(find_change(r, "D_GGX", "samples"), nullptr) << r.table();
  EXPECT_TRUE(r.failed());
}

TEST(Gate, ADisappearedFunctionFails) {
  const GateReport r = gate(base(), results({record("D_GGX", "pass", 2807, 1736)}));
  const GateChange* c = find_change(r, "Fd_Lambert", "function");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_EQ(c->after, "missing");
  EXPECT_TRUE(r.failed());
}

// A run with --filter records what it selected: what it did not select is not missing.
TEST(Gate, FunctionsOutsideTheSelectionAreNotRunRatherThanMissing) {
  json doc = results({record("D_GGX", "pass", 2807, 1736)});
  doc["selection"] = {{"filter", "D_GGX"}, {"functions", {"D_GGX"}}};
  const GateReport r = gate(base(), doc);
  EXPECT_FALSE(r.failed()) << r.table();
  EXPECT_EQ(r.not_run, std::vector<std::string>{"Fd_Lambert"});
  // ... but a selected function that is absent is.
  doc["selection"]["functions"] = {"D_GGX", "Fd_Lambert"};
  EXPECT_TRUE(gate(base(), doc).failed());
}

TEST(Gate, ImprovementsAreListedAndDoNotFail) {
  json b = make_baseline(results({record("D_GGX", "fail", 4000, 2000), record("Fd_Lambert", "pass", 0, 0)}), json());
  const GateReport r = gate(b, base_results());
  EXPECT_FALSE(r.failed()) << r.table();
  EXPECT_EQ(r.better(), 3u) << r.table();  // verdict, max, p99.9
  EXPECT_NE(r.table().find("better (3)"), std::string::npos) << r.table();
  EXPECT_NE(r.markdown("d.html").find("| better | [D\\_GGX](d.html#fn-D_GGX)"), std::string::npos) << r.markdown("d.html");
}

TEST(Gate, NewFunctionsAreReportedWithoutFailing) {
  json doc = base_results();
  doc["functions"].push_back(record("F_Schlick", "pass", 81, 9));
  const GateReport r = gate(base(), doc);
  EXPECT_FALSE(r.failed());
  EXPECT_EQ(r.added, std::vector<std::string>{"F_Schlick"});
  EXPECT_NE(r.table().find("baseline update"), std::string::npos);
}

TEST(Gate, TheBaselineMayStateItsOwnSlack) {
  json b = base();
  b["slack"]["relative"] = 0.5;
  EXPECT_FALSE(gate(b, results({record("D_GGX", "pass", 4000, 1736), record("Fd_Lambert", "pass", 0, 0)})).failed());
}

TEST(Gate, RejectsDocumentsOfTheWrongKind) {
  try {
    gate(base_results(), base_results());
    FAIL() << "a results file taken as a baseline";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a shaderconf baseline"), std::string::npos) << e.what();
  }
}

TEST(Gate, DriverKeyNamesTheBaselineFile) {
  EXPECT_EQ(driver_key(base_results()), "MESA_LLVMPIPE");
  EXPECT_EQ(driver_key(json{{"driver", {{"driver_id", "OTHER"}, {"driver_name", "Some GPU/2"}}}}), "OTHER_Some_GPU_2");
}

TEST(Baseline, KeepsStatisticsDropsTimingsAndInputs) {
  const json b = base();
  EXPECT_EQ(b["format"], "shaderconf-baseline");
  const json& d = b["functions"]["D_GGX"];
  EXPECT_EQ(d["stats"]["max_ulp"], 2807);
  EXPECT_TRUE(d.contains("histogram"));
  EXPECT_FALSE(d.contains("wall_s"));
  EXPECT_FALSE(d.contains("worst"));
}

TEST(Baseline, UpdateFromAFilteredRunKeepsTheRestAndSaysWhatChanged) {
  json doc = results({record("D_GGX", "pass", 2900, 1736)});
  doc["selection"] = {{"functions", {"D_GGX"}}};
  const json prev = base();
  const json next = make_baseline(doc, prev);
  EXPECT_EQ(next["functions"]["Fd_Lambert"], prev["functions"]["Fd_Lambert"]);
  EXPECT_EQ(describe_baseline_update(prev, next), std::vector<std::string>{"D_GGX: max ULP 2807 -> 2900"});
  // A full run without a function removes it, and says so.
  const json full = make_baseline(results({record("D_GGX", "pass", 2807, 1736)}), prev);
  EXPECT_EQ(describe_baseline_update(prev, full), std::vector<std::string>{"Fd_Lambert: removed from the baseline"});
  EXPECT_TRUE(describe_baseline_update(prev, make_baseline(base_results(), prev)).empty());
}

TEST(Flakes, AVerdictThatDiffersBetweenTwoRunsOfOneCommitIsFlaky) {
  const json a = base_results();
  const json b = results({record("D_GGX", "fail", 2807, 1736), record("Fd_Lambert", "pass", 0, 0)});
  const auto f = flakes(a, b);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].id, "D_GGX");
  EXPECT_EQ(f[0].what, "flaky");
  EXPECT_TRUE(f[0].worse);
  EXPECT_TRUE(flakes(a, a).empty());
  // Statistics of a deterministic grid that move are flaky too.
  EXPECT_EQ(flakes(a, results({record("D_GGX", "pass", 2808, 1736), record("Fd_Lambert", "pass", 0, 0)})).size(), 1u);
}

TEST(Flakes, RepeatedRunsWithDifferentVerdictsMergeIntoAFlakyFailure) {
  const json m = merge_repeats({record("D_GGX", "pass", 2807, 1736), record("D_GGX", "fail", 9000, 1736)});
  EXPECT_TRUE(m["flaky"].get<bool>());
  EXPECT_EQ(m["verdict"], "fail");
  EXPECT_EQ(m["stats"]["max_ulp"], 9000);
  EXPECT_EQ(m["repeat_verdicts"], json({"pass", "fail"}));
  EXPECT_FALSE(merge_repeats({record("D_GGX", "pass", 2807, 1736), record("D_GGX", "pass", 2807, 1736)})["flaky"].get<bool>());
  // Never silently passed: even a flaky record whose worst verdict were "pass" fails the gate.
  json flaky_pass = record("D_GGX", "pass", 2807, 1736);
  flaky_pass["flaky"] = true;
  flaky_pass["repeat_verdicts"] = {"pass", "error"};
  const GateReport r = gate(base(), results({flaky_pass, record("Fd_Lambert", "pass", 0, 0)}));
  ASSERT_NE(find_change(r, "D_GGX", "flaky"), nullptr) << r.table();
  EXPECT_TRUE(r.failed());
}

// The affected-test selection on a hand-made include graph.
TEST(Affected, FollowsTheIncludeGraph) {
  const std::vector<KernelIncludes> graph = {
      {"D_GGX", "common/brdf.glsl", {"common/brdf.glsl", "common/constants.glsl"}},
      {"noise2", "common/noise.glsl", {"common/noise.glsl"}},
      {"shade", "rt/shade.glsl", {"common/constants.glsl", "common/brdf.glsl", "rt/shade.glsl"}},
  };
  auto lib = [](const std::string& p) { return ChangedPath{ChangedPath::library, p, {}}; };
  Affected a = affected_by(graph, {lib("common/brdf.glsl")});
  EXPECT_EQ(a.ids, (std::vector<std::string>{"D_GGX", "shade"}));
  EXPECT_EQ(a.labels, (std::vector<std::string>{"brdf", "shade"}));
  EXPECT_EQ(a.filter(), "D_GGX,shade");
  EXPECT_EQ(a.ctest_regex(), "\\.(D_GGX|shade)(_|$)");
  EXPECT_EQ(a.label_regex(), "^(brdf|shade)$");
  EXPECT_FALSE(a.all);
  EXPECT_EQ(affected_by(graph, {lib("common/noise.glsl")}).ids, std::vector<std::string>{"noise2"});
  EXPECT_TRUE(affected_by(graph, {lib("common/unused.glsl")}).ids.empty());
  EXPECT_EQ(affected_by(graph, {lib("common/constants.glsl")}).ids.size(), 2u);

  // Repository paths: the library prefix, the C++ side of a file by its stem, the harness.
  EXPECT_EQ(classify_repo_path("glsl/common/brdf.glsl", "glsl").kind, ChangedPath::library);
  EXPECT_EQ(classify_repo_path("glsl/common/brdf.glsl", "glsl").path, "common/brdf.glsl");
  EXPECT_EQ(affected_by(graph, {classify_repo_path("reference/noise.h", "glsl")}).ids, std::vector<std::string>{"noise2"});
  EXPECT_EQ(affected_by(graph, {classify_repo_path("tests/test_noise.cpp", "glsl")}).ids, std::vector<std::string>{"noise2"});
  EXPECT_EQ(affected_by(graph, {classify_repo_path("suite/brdf.cpp", "glsl")}).ids, std::vector<std::string>{"D_GGX"});
  const Affected h = affected_by(graph, {classify_repo_path("harness/judge.cpp", "glsl")});
  EXPECT_TRUE(h.all);
  EXPECT_EQ(h.ids.size(), 3u);
  EXPECT_TRUE(affected_by(graph, {classify_repo_path("reference/interval.h", "glsl")}).all);
  EXPECT_TRUE(affected_by(graph, {classify_repo_path("README.md", "glsl")}).ids.empty());
  EXPECT_TRUE(affected_by(graph, {classify_repo_path("tools/gate.cpp", "glsl")}).ids.empty());
}

// The real include graph: every kernel includes its own file and what that file includes.
TEST(Affected, TheCompilersIncludeGraphOfTheRegisteredFunctions) {
  std::vector<const FunctionUnderTest*> all;
  for (const auto& f : Registry::global().functions()) all.push_back(&f);
  const auto graph = include_graph(compiler(), all);
  const auto ggx = std::find_if(graph.begin(), graph.end(), [](const auto& k) { return k.id == "D_GGX"; });
  ASSERT_NE(ggx, graph.end());
  EXPECT_NE(std::find(ggx->includes.begin(), ggx->includes.end(), "common/brdf.glsl"), ggx->includes.end());
  EXPECT_NE(std::find(ggx->includes.begin(), ggx->includes.end(), "common/constants.glsl"), ggx->includes.end());
  const Affected a = affected_by(graph, classify_paths({"common/brdf.glsl"}, compiler().library_root()));
  for (const auto& k : graph) {
    const bool includes = std::find(k.includes.begin(), k.includes.end(), "common/brdf.glsl") != k.includes.end();
    EXPECT_EQ(std::find(a.ids.begin(), a.ids.end(), k.id) != a.ids.end(), includes) << k.id;
  }
  EXPECT_NE(std::find(a.labels.begin(), a.labels.end(), "brdf"), a.labels.end());
}

// --- End to end, through the tool ------------------------------------------------------

// The done-means: a baseline of the unchanged library; brdf.glsl changed so that D_GGX
// evaluates d = NdotH^2 a2 - NdotH^2 + 1 (cancellation near NdotH = 1: still inside the
// allowed set, but the max error grows some 300-fold); `gate` fails and its table and
// Markdown name D_GGX's max error.
TEST(GateTool, WorseningDGgxMaxErrorInBrdfGlslFailsTheGate) {
  ScratchLibrary lib;
  TempDir tmp;
  const std::string common = " --library-root " + lib.root().string() + " --baseline " + (tmp.path() / "baseline").string() +
                             " --history off --filter D_GGX";
  const ToolRun made = run_tool("baseline update" + common);
  ASSERT_EQ(made.rc, 0) << made.output;
  EXPECT_NE(made.output.find("D_GGX: added"), std::string::npos) << made.output;
  ASSERT_TRUE(fs::exists(tmp.path() / "baseline" / "MESA_LLVMPIPE.json")) << made.output;

  const ToolRun same = run_tool("gate" + common);
  ASSERT_EQ(same.rc, 0) << "the unchanged library must pass its own baseline:\n" << same.output;

  lib.replace("common/brdf.glsl", "float d  = NdotH * NdotH * (a2 - 1.0) + 1.0;",
              "float d  = NdotH * NdotH * a2 - NdotH * NdotH + 1.0;");
  const fs::path md = tmp.path() / "gate.md";
  const ToolRun worse = run_tool("gate" + common + " --markdown " + md.string() + " --dashboard-url dash/index.html");
  EXPECT_EQ(worse.rc, 1) << worse.output;
  const auto at = worse.output.find("WORSE");
  ASSERT_NE(at, std::string::npos) << worse.output;
  const std::string table = worse.output.substr(at);
  EXPECT_NE(table.find("D_GGX     common/brdf.glsl  max ULP"), std::string::npos) << table;
  EXPECT_NE(table.find("GATE FAILED"), std::string::npos) << table;
  const std::string markdown = read_text(md);
  EXPECT_NE(markdown.find("| **worse** | [D\\_GGX](dash/index.html#fn-D_GGX) | `common/brdf.glsl` | max ULP | 2807"),
            std::string::npos)
      << markdown;
}

// `gate --since HEAD~1` in a checkout whose last commit changed only brdf.glsl (a comment)
// and added a file no kernel includes: it runs exactly the functions whose kernels include
// brdf.glsl, and they pass.
TEST(GateTool, SinceRunsOnlyTheFunctionsWhoseKernelsIncludeTheChangedFile) {
  ScratchLibrary lib;
  TempDir tmp;
  const std::string git = "git -C " + lib.root().string() + " -c user.name=shaderconf -c user.email=t@example.invalid ";
  ASSERT_EQ(std::system((git + "init -q && " + git + "add -A && " + git + "commit -qm base").c_str()), 0);
  const std::string common = " --library-root " + lib.root().string() + " --baseline " + (tmp.path() / "b").string() +
                             " --history off";
  const ToolRun made = run_tool("baseline update" + common + " --filter common/brdf.glsl");
  ASSERT_EQ(made.rc, 0) << made.output;

  lib.replace("common/brdf.glsl", "float D_GGX(", "// A comment.\nfloat D_GGX(");
  lib.write("common/unrelated.glsl", "float unrelated() { return 1.0; }\n");
  ASSERT_EQ(std::system((git + "add -A && " + git + "commit -qm change").c_str()), 0);

  const ToolRun aff = run_tool("affected --since HEAD~1 --library-root " + lib.root().string());
  ASSERT_EQ(aff.rc, 0) << aff.output;
  EXPECT_NE(aff.output.find("common/unrelated.glsl: included by no kernel"), std::string::npos) << aff.output;
  // brdf, and the labels of any other library file whose kernels include brdf.glsl.
  EXPECT_NE(aff.output.find("ctest -L '^(brdf"), std::string::npos) << aff.output;

  const fs::path out = tmp.path() / "since.json";
  const ToolRun r = run_tool("gate --since HEAD~1 -o " + out.string() + common);
  EXPECT_EQ(r.rc, 0) << r.output;
  const json doc = json::parse(read_text(out));
  std::vector<std::string> ran;
  for (const auto& f : doc["functions"]) ran.push_back(f["id"]);
  std::vector<std::string> expected;
  Compiler c(lib.root());
  for (const auto& f : Registry::global().functions()) {
    const auto inc = c.includes_of(kernel_source(f));
    if (std::find(inc.begin(), inc.end(), "common/brdf.glsl") != inc.end()) expected.push_back(f.name());
  }
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(ran, expected) << r.output;
}

TEST(GateTool, WithoutABaselineForTheDriverItSaysHowToMakeOne) {
  TempDir tmp;
  const fs::path res = tmp.path() / "r.json";
  std::ofstream(res) << base_results().dump();
  const ToolRun r = run_tool("gate " + res.string() + " --baseline " + (tmp.path() / "none").string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.output.find("no baseline for driver MESA_LLVMPIPE"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("shaderconf baseline update"), std::string::npos) << r.output;
}

// Two results files of one commit whose verdicts differ: the gate reports the flake.
TEST(GateTool, TwoResultsFilesOfOneCommitAreCheckedForFlakes) {
  TempDir tmp;
  const fs::path a = tmp.path() / "a.json", b = tmp.path() / "b.json", bl = tmp.path() / "b";
  std::ofstream(a) << base_results().dump();
  std::ofstream(b) << results({record("D_GGX", "fail", 2807, 1736), record("Fd_Lambert", "pass", 0, 0)}).dump();
  ASSERT_EQ(run_tool("baseline update " + a.string() + " --baseline " + bl.string()).rc, 0);
  EXPECT_EQ(run_tool("gate " + a.string() + " " + a.string() + " --baseline " + bl.string()).rc, 0);
  const ToolRun r = run_tool("gate " + a.string() + " " + b.string() + " --baseline " + bl.string());
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_NE(r.output.find("flaky"), std::string::npos) << r.output;
}

// The committed baseline of lavapipe: present, a baseline, and of the functions of brdf.glsl.
TEST(GateTool, TheCommittedLavapipeBaselineExists) {
  const fs::path p = fs::path(compiler().library_root()).parent_path() / "golden" / "baseline" / "MESA_LLVMPIPE.json";
  ASSERT_TRUE(fs::exists(p)) << p << " is missing: `shaderconf baseline update` on lavapipe makes it";
  const json b = json::parse(read_text(p));
  EXPECT_EQ(b["format"], "shaderconf-baseline");
  EXPECT_EQ(b["driver"]["driver_id"], "MESA_LLVMPIPE");
  for (const char* id : {"D_GGX", "V_SmithGGX", "F_Schlick", "Fd_Lambert"}) EXPECT_TRUE(b["functions"].contains(id)) << id;
}

}  // namespace
}  // namespace sc::testing
