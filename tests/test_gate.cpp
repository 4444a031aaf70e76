// The pull-request gate (harness/report/gate.h), the affected-test selection (harness/report/affected.h) and,
// end to end through the shaderconf tool, the issue's done-means: a change to brdf.glsl that
// worsens D_GGX's max error fails `gate` with a table naming D_GGX, and `gate --since REV`
// runs only the functions whose kernels include the changed file.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "harness/registry/derived_declarations.h"
#include "harness/registry/registry.h"
#include "harness/report/affected.h"
#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"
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
  // The Markdown section of the function links to its dashboard panel.
  EXPECT_NE(r.markdown("https://ci/dash/index.html").find("#### D\\_GGX in `common/brdf.glsl`: [dashboard panel](https://ci/dash/index.html#fn-D_GGX)"),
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

// Issue 14: a function the judged library does not define is `missing`, not a wrong library.
json missing_record(const std::string& id) {
  json r = record(id, "missing", 0, 0, 0);
  r["failed"] = 0;
  r["error"] = id + " is defined by no file of the library";
  return r;
}

TEST(GateMissing, APassingFunctionThatGoesMissingIsWorse) {
  const GateReport r = gate(base(), results({record("D_GGX", "pass", 2807, 1736), missing_record("Fd_Lambert")}));
  const GateChange* c = find_change(r, "Fd_Lambert", "verdict");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_TRUE(c->worse);
  EXPECT_EQ(c->before, "pass");
  EXPECT_EQ(c->after, "missing");
  EXPECT_NE(c->note.find("defined by no file"), std::string::npos) << c->note;
  EXPECT_TRUE(r.failed());
}

TEST(GateMissing, MissingInTheBaselineAndNowIsNoChange) {
  const json tree = results({record("D_GGX", "pass", 2807, 1736), missing_record("Fd_Lambert")});
  const GateReport r = gate(make_baseline(tree, json()), tree);
  EXPECT_FALSE(r.failed()) << r.table();
  EXPECT_TRUE(r.changes.empty()) << r.table();
  // And a missing function the baseline never had is reported as added, not as worse.
  const GateReport added = gate(base(), results({record("D_GGX", "pass", 2807, 1736), record("Fd_Lambert", "pass", 0, 0),
                                                 missing_record("F_Schlick")}));
  EXPECT_FALSE(added.failed()) << added.table();
  EXPECT_EQ(added.added, std::vector<std::string>{"F_Schlick"});
}

// Issue 26, item 14: a function that went missing was listed as "better": its record's zeros
// "dropped" max and p99.9 from the baseline's. A record that judged nothing (missing,
// skipped, error) is compared by its verdict alone and shows no numbers.
TEST(GateMissing, AFunctionThatJudgedNothingIsNeverBetter) {
  for (const char* v : {"missing", "skipped", "error"}) {
    json gone = missing_record("D_GGX");
    gone["verdict"] = v;
    const GateReport r = gate(base(), results({gone, record("Fd_Lambert", "pass", 0, 0)}));
    EXPECT_EQ(r.better(), 0u) << v << "\n" << r.table();
    for (const auto& c : r.changes) EXPECT_TRUE(c.worse) << v << ": " << c.what << " " << c.before << " -> " << c.after;
    const GateChange* c = find_change(r, "D_GGX", "verdict");
    ASSERT_NE(c, nullptr) << r.table();
    EXPECT_EQ(c->after, v);
    EXPECT_TRUE(r.failed());
    EXPECT_EQ(r.table().find("\nbetter: "), std::string::npos) << r.table();
    // The comment's table shows no number for the side that judged nothing.
    EXPECT_NE(r.markdown("").find("| max ULP | 2807 | **-** |"), std::string::npos) << r.markdown("");
  }
  // Back in the library: the verdict is better; its error is not "worse" than the zeros of a
  // record that measured nothing.
  const json tree = results({missing_record("D_GGX"), record("Fd_Lambert", "pass", 0, 0)});
  const GateReport back = gate(make_baseline(tree, json()), base_results());
  EXPECT_FALSE(back.failed()) << back.table();
  ASSERT_EQ(back.changes.size(), 1u) << back.table();
  EXPECT_EQ(back.changes[0].what, "verdict");
  EXPECT_FALSE(back.changes[0].worse);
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
  // Counted in functions, with the changes beside.
  EXPECT_NE(r.table().find("better: 1 function, 3 changes\n"), std::string::npos) << r.table();
  EXPECT_NE(r.table().find("2 functions compared: 0 worse, 1 better: gate passed"), std::string::npos) << r.table();
  EXPECT_NE(r.markdown("").find("- 2 functions compared: 0 worse, 1 better\n"), std::string::npos) << r.markdown("");
  // Folded: a reviewer looks at what got worse first.
  EXPECT_NE(r.markdown("d.html").find("<details><summary>3 changes better (update the baseline to keep them)</summary>\n\n"
                                      "| function | file | what | baseline | now | change |\n|---|---|---|---|---|---|\n"
                                      "| [D\\_GGX](d.html#fn-D_GGX) | `common/brdf.glsl` | verdict | fail | pass |  |\n"),
            std::string::npos)
      << r.markdown("d.html");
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
    gate(base_results(), base_results(), "b.json");
    FAIL() << "a results file taken as a baseline";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b.json: format: expected \"shaderconf-baseline\""), std::string::npos) << e.what();
  }
}

// Issue 12, item 2: a failing function absent from the baseline was listed as "new" and passed.
TEST(Gate, AFailingNewFunctionFailsTheGate) {
  for (const char* v : {"fail", "error"}) {
    json doc = base_results();
    doc["functions"].push_back(record("F_Schlick", v, 81, 9));
    const GateReport r = gate(base(), doc);
    EXPECT_TRUE(r.failed()) << r.table();
    EXPECT_EQ(r.added, std::vector<std::string>{"F_Schlick"});
    const GateChange* c = find_change(r, "F_Schlick", "verdict");
    ASSERT_NE(c, nullptr) << r.table();
    EXPECT_EQ(c->before, "new");
    EXPECT_EQ(c->after, v);
    EXPECT_NE(c->note.find("not in the baseline"), std::string::npos) << c->note;
  }
  // A flaky new function too.
  json flaky = record("F_Schlick", "fail", 81, 9);
  flaky["flaky"] = true;
  flaky["repeat_verdicts"] = {"pass", "fail"};
  json doc = base_results();
  doc["functions"].push_back(flaky);
  EXPECT_NE(find_change(gate(base(), doc), "F_Schlick", "flaky"), nullptr);
}

// A baseline with no functions passed everything.
TEST(Gate, AnEmptyBaselinePassesNothing) {
  json empty = base();
  empty["functions"] = json::object();
  const GateReport passing = gate(empty, base_results());
  EXPECT_TRUE(passing.failed()) << passing.table();
  ASSERT_EQ(passing.failures.size(), 1u);
  EXPECT_NE(passing.table().find("FAILED: no function of the results was compared"), std::string::npos) << passing.table();
  EXPECT_NE(passing.markdown("d.html").find("**failed:**"), std::string::npos);
  const GateReport failing =
      gate(empty, results({record("D_GGX", "fail", 2807, 1736), record("Fd_Lambert", "pass", 0, 0)}));
  EXPECT_NE(find_change(failing, "D_GGX", "verdict"), nullptr) << failing.table();
}

TEST(Gate, APartialBaselineCannotPassAFailure) {
  const json partial = make_baseline(results({record("D_GGX", "pass", 2807, 1736)}), json());
  const GateReport r = gate(partial, results({record("D_GGX", "pass", 2807, 1736), record("Fd_Lambert", "fail", 9, 9)}));
  EXPECT_TRUE(r.failed()) << r.table();
  EXPECT_NE(find_change(r, "Fd_Lambert", "verdict"), nullptr) << r.table();
}

// A failure recorded with baseline update --accept-failures does not pass the gate either.
TEST(Gate, AKnownFailureStillFailsTheGate) {
  const json b = make_baseline(results({record("D_GGX", "fail", 4000, 2000), record("Fd_Lambert", "pass", 0, 0)}), json());
  const GateReport r = gate(b, results({record("D_GGX", "fail", 4000, 2000), record("Fd_Lambert", "pass", 0, 0)}));
  EXPECT_TRUE(r.failed()) << r.table();
  const GateChange* c = find_change(r, "D_GGX", "verdict");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_NE(c->note.find("failing in the baseline too"), std::string::npos) << c->note;
}

// A selection of unknown names compared 0 functions and passed.
TEST(Gate, ASelectionOfUnknownNamesFails) {
  json doc = base_results();
  doc["selection"] = {{"functions", {"D_GGX", "Fd_Lambert", "D_GGXX"}}};
  GateReport r = gate(base(), doc);
  EXPECT_TRUE(r.failed()) << r.table();
  const GateChange* c = find_change(r, "D_GGXX", "function");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_NE(c->note.find("in neither the results nor the baseline"), std::string::npos) << c->note;
  // Only unknown names: nothing ran, nothing compared.
  json none = results({});
  none["selection"] = {{"functions", {"nope"}}};
  r = gate(base(), none);
  EXPECT_TRUE(r.failed()) << r.table();
  EXPECT_NE(find_change(r, "nope", "function"), nullptr) << r.table();
  EXPECT_FALSE(r.failures.empty());
  // A selected function that is in neither the baseline nor the results is missing even when
  // everything else passes; one in the baseline but not run already was.
  doc["selection"]["functions"] = {"D_GGX"};
  doc["functions"] = {record("D_GGX", "pass", 2807, 1736)};
  EXPECT_FALSE(gate(base(), doc).failed());
}

TEST(Gate, ABaselineOfAnotherDriverIsAnError) {
  json other = base_results();
  other["driver"]["driver_id"] = "NVIDIA_PROPRIETARY";
  try {
    gate(base(), other, "b/MESA_LLVMPIPE.json", "nvidia.json");
    FAIL() << "a baseline of another driver was compared";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b/MESA_LLVMPIPE.json is the baseline of driver MESA_LLVMPIPE, nvidia.json are of "
                                         "driver NVIDIA_PROPRIETARY"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(flakes(base_results(), other), Error);
}

json timed(json r, double dispatch_s) {
  r["dispatch_s"] = dispatch_s;
  return r;
}

// Issue 12, item 6: an endless loop in D_GGX took 20.3 s instead of 0.49 s on lavapipe, and
// passed. The rule (gate.h): worse when now > 8 x baseline + 0.5 s.
TEST(Gate, ADispatchTimeFarBeyondTheBaselineIsWorse) {
  const json b = make_baseline(results({timed(record("D_GGX", "pass", 2807, 1736), 0.49), record("Fd_Lambert", "pass", 0, 0)}), json());
  EXPECT_DOUBLE_EQ(b["functions"]["D_GGX"]["dispatch_s"].get<double>(), 0.49);
  EXPECT_DOUBLE_EQ(time_limit(0.49, 1, 1), 8 * 0.49 + 0.5);
  auto run = [&](double now) {
    return gate(b, results({timed(record("D_GGX", "pass", 2807, 1736), now), timed(record("Fd_Lambert", "pass", 0, 0), 30)}));
  };
  const GateReport slow = run(20.3);
  EXPECT_TRUE(slow.failed()) << slow.table();
  const GateChange* c = find_change(slow, "D_GGX", "time");
  ASSERT_NE(c, nullptr) << slow.table();
  EXPECT_EQ(c->before, "0.49 s");
  EXPECT_EQ(c->after, "20 s");
  EXPECT_NE(c->note.find("41.4x"), std::string::npos) << c->note;
  // Noise of a loaded machine (3x) and a bit beyond is not; Fd_Lambert's baseline has no time.
  EXPECT_FALSE(run(1.5).failed()) << run(1.5).table();
  EXPECT_FALSE(run(4.4).failed());
  EXPECT_TRUE(run(4.43).failed());
  // Twice the samples may take twice the time.
  const GateReport more = gate(b, results({timed(record("D_GGX", "pass", 2807, 1736, 2u << 20), 8.0), record("Fd_Lambert", "pass", 0, 0)}));
  EXPECT_EQ(find_change(more, "D_GGX", "time"), nullptr) << more.table();
}

// The baseline diff stays quiet: a time within a factor of 2 is kept as it was.
TEST(Baseline, RecordsDispatchTimesAndKeepsThemWithinAFactorOfTwo) {
  const json prev = make_baseline(results({timed(record("D_GGX", "pass", 2807, 1736), 0.49)}), json());
  const json noisy = make_baseline(results({timed(record("D_GGX", "pass", 2807, 1736), 0.9)}), prev);
  EXPECT_DOUBLE_EQ(noisy["functions"]["D_GGX"]["dispatch_s"].get<double>(), 0.49);
  EXPECT_EQ(noisy, prev);
  EXPECT_TRUE(describe_baseline_update(prev, noisy).empty());
  EXPECT_DOUBLE_EQ(make_baseline(results({timed(record("D_GGX", "pass", 2807, 1736), 0.25)}), prev)["functions"]["D_GGX"]["dispatch_s"].get<double>(), 0.49);
  const json slower = make_baseline(results({timed(record("D_GGX", "pass", 2807, 1736), 1.2)}), prev);
  EXPECT_DOUBLE_EQ(slower["functions"]["D_GGX"]["dispatch_s"].get<double>(), 1.2);
  EXPECT_EQ(describe_baseline_update(prev, slower), std::vector<std::string>{"D_GGX: dispatch 0.49 s -> 1.2 s"});
  // A baseline written before times were recorded gains them, and says so.
  const json untimed = make_baseline(results({record("D_GGX", "pass", 2807, 1736)}), json());
  EXPECT_EQ(describe_baseline_update(untimed, prev), std::vector<std::string>{"D_GGX: dispatch time recorded (0.49 s)"});
}

// ceil(x * relative) of a count near 2^64 is 2^64 as a double, and x + slack wrapped around.
TEST(Gate, SlackNearTheTopOfTheRangeNeitherOverflowsNorWraps) {
  GateSlack all{1.0};
  EXPECT_EQ(all.allowed_growth(UINT64_MAX), UINT64_MAX);
  json b = make_baseline(results({record("D_GGX", "pass", uint64_t(1) << 63, 1736)}), json());
  b["slack"]["relative"] = 1.0;
  const GateReport r = gate(b, results({record("D_GGX", "pass", (uint64_t(1) << 63) + 5, 1736)}));
  EXPECT_EQ(find_change(r, "D_GGX", "max ULP"), nullptr) << r.table();
  const GateReport top = gate(base(), results({record("D_GGX", "pass", UINT64_MAX, 1736), record("Fd_Lambert", "pass", 0, 0)}));
  EXPECT_NE(find_change(top, "D_GGX", "max ULP"), nullptr) << top.table();
}

// The validation runs inside the gate too: a forged document cannot reach the comparison.
TEST(Gate, ValidatesBothDocuments) {
  json doc = base_results();
  doc["functions"][0]["stats"]["max_ulp"] = "abc";
  EXPECT_THROW(gate(base(), doc), Error);
  doc = base_results();
  doc["functions"][1]["failed"] = 1047066;  // "pass" with failures
  EXPECT_THROW(gate(base(), doc), Error);
  doc = base_results();
  doc["functions"].push_back(record("D_GGX", "pass", 0, 0));
  EXPECT_THROW(gate(base(), doc), Error);
  json b = base();
  b["slack"] = "x";
  EXPECT_THROW(gate(b, base_results()), Error);
  EXPECT_THROW(make_baseline(json::array(), json()), Error);
  EXPECT_THROW(flakes(base_results(), json("x")), Error);
}

TEST(Gate, MarkdownEscapesTextFromTheResults) {
  json doc = base_results();
  doc["driver"]["driver_info"] = "Mesa | <img src=x> [a](b)\n# title";
  doc["driver"]["driver_name"] = "llvm`pipe";
  json odd = record("F_new", "fail", 1, 1);
  odd["file"] = "common/x`|y.glsl";
  odd["worst"] = json::array({{{"inputs", {{"a|b", "0x1`"}}}, {"gpu", "<b>"}, {"reference", 1.0}, {"allowed", {"0x0", "0x1"}}}});
  doc["functions"].push_back(odd);
  const std::string md = gate(base(), doc).markdown("d.html");
  EXPECT_NE(md.find("Mesa \\| \\<img"), std::string::npos) << md;
  EXPECT_EQ(md.find("[a](b)"), std::string::npos) << md;
  EXPECT_EQ(md.find("\n# title"), std::string::npos) << md;
  EXPECT_NE(md.find("llvm\\`pipe"), std::string::npos) << md;
  EXPECT_NE(md.find("#### F\\_new in common/x\\`\\|y.glsl: [dashboard panel](d.html#fn-F_new)\n"), std::string::npos) << md;
  // A call holding a backtick cannot be a code span: escaped text. A GPU value without one is a
  // code span, where nothing is read as Markdown.
  EXPECT_NE(md.find("- input: F\\_new(a\\|b=0x1\\`)\n- GPU: `<b>`"), std::string::npos) << md;
  EXPECT_NE(md.find("(`MESA_LLVMPIPE`)"), std::string::npos) << md;
}

// The pull-request comment from documents written by hand: the first line, the per-function
// change, the worst failing input in hex, the short commit, the baseline relative to its
// checkout, what is better, new or not run folded.
TEST(Gate, MarkdownLeadsWithTheWorseFunctionsAndTheirWorstInput) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "checkout" / ".git");
  const fs::path bpath = tmp.path() / "checkout" / "golden" / "baseline" / "MESA_LLVMPIPE.json";
  json doc = results({record("D_GGX", "fail", 9000, 1736), record("Fd_Lambert", "pass", 0, 0)});
  doc["functions"][0]["failed"] = 7;
  doc["functions"][0]["worst"] = json::array({{{"sample", 5},
                                               {"component", 0},
                                               {"inputs", {{"NdotH", "0x39a3ebf2"}, {"roughness", "0x33800000"}}},
                                               {"gpu", "0x26a2f986"},
                                               {"reference", 4.01763627e-30},
                                               {"allowed", {"0x0ea2f900", "0x0ea2fa00"}},
                                               {"ulps_from_reference", 402653185},
                                               {"ulps_outside", 402653162}}});
  doc["git"] = {{"commit", "0123456789abcdef0123456789abcdef01234567"}, {"branch", "main"}, {"dirty", true}};
  json b = base();
  b["functions"]["V_SmithGGX"] = b["functions"]["Fd_Lambert"];
  b["functions"]["V_SmithGGX"]["id"] = b["functions"]["V_SmithGGX"]["function"] = "V_SmithGGX";
  doc["selection"] = {{"functions", {"D_GGX", "Fd_Lambert"}}};
  const GateReport rep = gate(b, doc, bpath.string());
  const std::string md = rep.markdown("https://ci.example/dash/index.html");
  EXPECT_EQ(md.substr(0, md.find('\n')), "### shaderconf gate failed: 1 function got worse (D\\_GGX)") << md;
  EXPECT_NE(md.find("- commit: `0123456789ab` with uncommitted changes"), std::string::npos) << md;
  EXPECT_NE(md.find("- baseline: `golden/baseline/MESA_LLVMPIPE.json`;"), std::string::npos) << md;
  EXPECT_EQ(md.find(tmp.path().string()), std::string::npos) << md;
  EXPECT_NE(md.find("[dashboard panel](https://ci.example/dash/index.html#fn-D_GGX)"), std::string::npos) << md;
  EXPECT_NE(md.find("| verdict | pass | **fail** |\n| max ULP | 2807 | **9000** |\n| p99.9 ULP | 1736 | 1736 |\n"
                    "| failed values | 0 | **7** |\n"),
            std::string::npos)
      << md;
  // Each value in hex and decimal, the rule it broke, the set it left, how to reproduce it.
  EXPECT_NE(md.find("Worst input (outside the allowed set):\n\n"
                    "- input: `D_GGX(NdotH=0x39a3ebf2 (0.000312655757), roughness=0x33800000 (5.96046448e-08))`\n"
                    "- GPU: `0x26a2f986 (1.13086416e-15)`, allowed set [`0x0ea2f900 (4.01758616e-30)`, "
                    "`0x0ea2fa00 (4.01768246e-30)`]; reference 4.01763627e-30, 402653185 ULP from the reference\n"
                    "- rule broken: the GPU value lies outside the allowed set of the port's reference under precision.md\n"
                    "- reproduce this input: `shaderconf run --filter D_GGX --inputs "
                    "NdotH=0x39a3ebf2,roughness=0x33800000`\n"
                    "- the whole function: `shaderconf run --filter D_GGX`\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("<details><summary>1 function not run (outside this run's selection)</summary>\n\n- V\\_SmithGGX\n"),
            std::string::npos)
      << md;
  // Fd_Lambert passed and is unchanged: never mentioned outside the lists.
  EXPECT_EQ(md.find("Fd\\_Lambert"), std::string::npos) << md;

  // A gate that passes says so first.
  const std::string ok = gate(base(), base_results()).markdown("");
  EXPECT_EQ(ok.substr(0, ok.find('\n')), "### shaderconf gate passed: 2 functions compared, none worse") << ok;
  EXPECT_NE(ok.find("- baseline: given in memory;"), std::string::npos) << ok;
}

// Issue 27: a D_GGX whose code and port compute different maths (the run's derived reference)
// is named as that in the comment, before the port's count it causes, with the input where
// they differ; a driver outside the code's own sets is named as the driver's.
TEST(Gate, TheCommentSaysWhetherTheCodeAndItsPortOrTheDriverDisagreed) {
  json doc = results({record("D_GGX", "fail", 9000, 1736), record("Fd_Lambert", "pass", 0, 0)});
  doc["functions"][0]["failed"] = 7;
  doc["functions"][0]["derived"] = {
      {"verdict", "pass"}, {"values", 4096}, {"failed", 0}, {"worst", json::array()},
      {"port",
       {{"verdict", "fail"}, {"values", 4096}, {"failed", 2952},
        {"worst", json::array({{{"sample", 77}, {"component", 0},
                                {"inputs", {{"NdotH", "0x3f7ff000"}, {"roughness", "0x3e800000"}}},
                                {"gpu", "0x40a00000"}, {"reference", 5.0}, {"allowed", {"0x40a00800", "0x40a00900"}},
                                {"ulps_from_reference", 0}, {"ulps_outside", 2048}}})}}}};
  const std::string md = gate(base(), doc).markdown("");
  const size_t maths = md.find("the code and its port compute different maths on 2952 of 4096 values");
  const size_t port = md.find("7 of ");
  EXPECT_NE(maths, std::string::npos) << md;
  EXPECT_LT(maths, port) << md;
  EXPECT_NE(md.find("Worst input where the code and its port differ (\"GPU\" is the port's value):\n\n"
                    "- input: `D_GGX(NdotH=0x3f7ff000 (0.999755859), roughness=0x3e800000 (0.25))`\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- rule broken: the port's exact value (\"GPU\" here) lies outside the set derived from the code's "
                    "SPIR-V: the code and its port compute different maths\n"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("the driver is outside the rules"), std::string::npos) << md;

  doc["functions"][0]["derived"]["port"] = {{"verdict", "pass"}, {"values", 4096}, {"failed", 0}};
  doc["functions"][0]["derived"]["verdict"] = "fail";
  doc["functions"][0]["derived"]["failed"] = 12;
  const std::string md2 = gate(base(), doc).markdown("");
  EXPECT_NE(md2.find("12 of 4096 values outside the sets derived from the code (the driver is outside the rules"),
            std::string::npos)
      << md2;
  EXPECT_EQ(md2.find("compute different maths"), std::string::npos) << md2;
}

// Issue 16: the gate's JUnit (gate --junit) carries the gate's verdicts: a function worse than
// its baseline is a failure that says what changed and gives the worst input, even where the
// run's own verdict would be a pass; what the run did not select is skipped; the suite is
// named after the driver (two drivers' reports do not collide) with the commit as a property.
TEST(Gate, JUnitOfTheGateNamesTheWorseFunctionWhatChangedAndItsWorstInput) {
  json doc = results({record("D_GGX", "pass", 9000, 1736), record("Fd_Lambert", "pass", 0, 0)});
  doc["functions"][0]["largest_errors"] = json::array({{{"sample", 5},
                                                        {"component", 0},
                                                        {"inputs", {{"NdotH", "0x39a3ebf2"}, {"roughness", "0x33800000"}}},
                                                        {"gpu", "0x26a2f986"},
                                                        {"reference", 4.01763627e-30},
                                                        {"ulps_from_reference", 9000}}});
  doc["git"] = {{"commit", "0123456789abcdef0123456789abcdef01234567"}, {"branch", "main"}, {"dirty", false}};
  json b = base();
  b["functions"]["V_SmithGGX"] = b["functions"]["Fd_Lambert"];
  b["functions"]["V_SmithGGX"]["id"] = b["functions"]["V_SmithGGX"]["function"] = "V_SmithGGX";
  doc["selection"] = {{"functions", {"D_GGX", "Fd_Lambert"}}};
  const std::string x = gate(b, doc).junit("2026-12-20T10:00:00Z");
  EXPECT_NE(x.find("<testsuite name=\"shaderconf gate MESA_LLVMPIPE\""), std::string::npos) << x;
  EXPECT_NE(x.find("<property name=\"commit\" value=\"0123456789abcdef0123456789abcdef01234567\"/>"), std::string::npos) << x;
  const size_t at = x.find("name=\"D_GGX\"");
  ASSERT_NE(at, std::string::npos) << x;
  const std::string d = x.substr(at, x.find("</testcase>", at) - at);
  EXPECT_NE(d.find("<failure message=\"worse than the baseline: max ULP 2807 -&gt; 9000"), std::string::npos) << d;
  EXPECT_NE(d.find("worst input: D_GGX(NdotH=0x39a3ebf2 (0.000312655757), roughness=0x33800000 (5.96046448e-08)): GPU "
                   "0x26a2f986 (1.13086416e-15)"),
            std::string::npos)
      << d;
  EXPECT_NE(d.find("reproduce: shaderconf run --filter D_GGX --inputs NdotH=0x39a3ebf2,roughness=0x33800000\n"),
            std::string::npos)
      << d;
  EXPECT_NE(x.find("classname=\"common.brdf\" name=\"D_GGX\""), std::string::npos) << x;
  const size_t v = x.find("name=\"V_SmithGGX\"");
  ASSERT_NE(v, std::string::npos) << x;
  EXPECT_NE(x.substr(v, x.find("</testcase>", v) - v).find("<skipped"), std::string::npos) << x;
  const size_t l = x.find("name=\"Fd_Lambert\"");
  ASSERT_NE(l, std::string::npos) << x;
  EXPECT_EQ(x.substr(l, x.find("testcase", l + 1) - l).find("<failure"), std::string::npos) << x;
}

// Issue 28: the gate's artefacts are its verdicts. A JUnit that a CI reader shows green for a
// red job is the worst defect of a gate: the JUnit of each report has a failure or an error
// exactly when the gate fails, every function that got worse is a failing testcase of it, and
// the Markdown's first line says the same.
void expect_artefacts_agree(const GateReport& r, const std::string& what) {
  const std::string x = r.junit("2026-12-20T10:00:00Z");
  const size_t at = x.find("<testsuite ");
  ASSERT_NE(at, std::string::npos) << what << "\n" << x;
  const std::string suite = x.substr(at, x.find('>', at) - at);
  const int failing = std::stoi(attribute(suite, "failures")) + std::stoi(attribute(suite, "errors"));
  EXPECT_EQ(failing > 0, r.failed()) << what << "\n" << r.table() << x;
  for (const auto& c : r.changes) {
    if (!c.worse) continue;
    const std::string tc = testcase_of(x, c.id);
    EXPECT_TRUE(tc.find("<failure ") != std::string::npos || tc.find("<error ") != std::string::npos)
        << what << ": " << c.id << " got worse (" << c.what << ") and is no failing testcase:\n" << x;
  }
  const std::string md = r.markdown("");
  EXPECT_EQ(md.rfind("### shaderconf gate failed", 0) == 0, r.failed()) << what << "\n" << md;
}

TEST(GateArtefacts, AFailingGateHasAFailingJUnitAndEachWorseFunctionATestcase) {
  json unknown = base_results();
  unknown["selection"] = {{"functions", {"D_GGX", "Fd_Lambert", "D_GGXX"}}};
  json nothing_known = results({});
  nothing_known["selection"] = {{"functions", {"nope"}}};
  json empty = base();
  empty["functions"] = json::object();
  const std::vector<std::pair<std::string, GateReport>> reports = {
      {"identical results", gate(base(), base_results())},
      {"max error grown", gate(base(), results({record("D_GGX", "pass", 2852, 1736), record("Fd_Lambert", "pass", 0, 0)}))},
      {"a function gone", gate(base(), results({record("D_GGX", "pass", 2807, 1736)}))},
      {"a failing new function",
       gate(base(), results({record("D_GGX", "pass", 2807, 1736), record("Fd_Lambert", "pass", 0, 0),
                             record("F_Schlick", "fail", 81, 9)}))},
      // A mistyped name among known ones: in neither document, so in neither side's records.
      {"an unknown function selected", gate(base(), unknown)},
      {"only unknown functions selected", gate(base(), nothing_known)},
      {"an empty baseline", gate(empty, base_results())},
  };
  for (const auto& [what, r] : reports) expect_artefacts_agree(r, what);
}

// Issue 28: every case had time="0". A case's time is its function's wall time in this run
// (the results' wall_s), and the suite's their sum; a function this run did not run took none.
TEST(GateArtefacts, JUnitTimesAreEachFunctionsWallTimeInTheRun) {
  json doc = results({record("D_GGX", "pass", 2807, 1736), record("Fd_Lambert", "pass", 0, 0)});
  doc["functions"][0]["wall_s"] = 1.5;
  json b = base();
  b["functions"]["V_SmithGGX"] = b["functions"]["Fd_Lambert"];
  b["functions"]["V_SmithGGX"]["id"] = b["functions"]["V_SmithGGX"]["function"] = "V_SmithGGX";
  doc["selection"] = {{"functions", {"D_GGX", "Fd_Lambert"}}};
  const std::string x = gate(b, doc).junit("t");
  EXPECT_EQ(attribute(testcase_of(x, "D_GGX"), "time"), "1.5") << x;
  EXPECT_EQ(attribute(testcase_of(x, "Fd_Lambert"), "time"), "0.25") << x;
  EXPECT_EQ(attribute(testcase_of(x, "V_SmithGGX"), "time"), "0") << x;
  EXPECT_NE(x.find("<testsuite name=\"shaderconf gate MESA_LLVMPIPE\" tests=\"3\" failures=\"0\" errors=\"0\" "
                   "skipped=\"1\" time=\"1.75\""),
            std::string::npos)
      << x;
}

// Issue 28: `file` was relative to the library, which an annotator resolves against the
// repository, and a function whose file was renamed was reported at the baseline's old path.
// The results' library_root places the file in its repository; the results' file, where the
// function is defined now, wins over the baseline's everywhere (table, comment, JUnit).
TEST(GateArtefacts, FilesAreTheCurrentOnesRelativeToTheRepository) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "renderer" / ".git");
  json before = base_results();
  before["functions"][0]["file"] = "common/old_brdf.glsl";
  const json b = make_baseline(before, json());
  json doc = results({record("D_GGX", "pass", 2900, 1736), record("Fd_Lambert", "pass", 0, 0)});
  doc["library_root"] = (tmp.path() / "renderer" / "shaders").string();
  const GateReport r = gate(b, doc);
  const GateChange* c = find_change(r, "D_GGX", "max ULP");
  ASSERT_NE(c, nullptr) << r.table();
  EXPECT_EQ(c->file, "common/brdf.glsl");
  EXPECT_EQ(r.table().find("old_brdf"), std::string::npos) << r.table();
  const std::string md = r.markdown("");
  // The comment names the file as the repository has it, as its link does (issue 28).
  EXPECT_NE(md.find("#### D\\_GGX in `shaders/common/brdf.glsl`"), std::string::npos) << md;
  EXPECT_EQ(md.find("old_brdf"), std::string::npos) << md;
  const std::string x = r.junit("t");
  const std::string ggx = testcase_of(x, "D_GGX");
  EXPECT_EQ(attribute(ggx, "file"), "shaders/common/brdf.glsl") << x;
  EXPECT_EQ(attribute(ggx, "classname"), "common.brdf") << x;
  EXPECT_EQ(x.find("old_brdf"), std::string::npos) << x;
  // Results from elsewhere (their library_root is not on this machine): the library's path.
  doc["library_root"] = "/nonexistent/renderer/shaders";
  EXPECT_EQ(attribute(testcase_of(gate(b, doc).junit("t"), "D_GGX"), "file"), "common/brdf.glsl");
}

TEST(Gate, RepositoryRelativePathsAreNeverAbsolute) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "top" / ".git");
  EXPECT_EQ(repository_relative(tmp.path() / "top" / "golden" / "b.json"), "golden/b.json");
  EXPECT_EQ(repository_relative(tmp.path() / "top" / "a" / ".." / "b.json"), "b.json");
  // Outside any checkout (/tmp has none above it): the fallback, else the file name.
  EXPECT_EQ(repository_relative(tmp.path() / "x" / "b.json"), "b.json");
  EXPECT_EQ(repository_relative(tmp.path() / "x" / "b.json", "x/b.json"), "x/b.json");
}

TEST(Gate, DriverKeyNamesTheBaselineFile) {
  EXPECT_EQ(driver_key(base_results()), "MESA_LLVMPIPE");
  EXPECT_EQ(driver_key(json{{"driver", {{"driver_id", "OTHER"}, {"driver_name", "Some GPU/2"}}}}), "OTHER_Some_GPU_2");
  // Issue 12, item 4: only ever [A-Za-z0-9_]+, whatever the document says.
  EXPECT_THROW(driver_key(json{{"driver", {{"driver_id", "../../escaped"}}}}), Error);
  EXPECT_THROW(driver_key(json{{"driver", "x"}}), Error);
  EXPECT_EQ(driver_key(json{{"driver", {{"driver_id", "OTHER"}, {"driver_name", "../../x"}}}}), "OTHER_______x");
  EXPECT_EQ(driver_key(json{{"driver", {{"driver_name", ""}}}}), "OTHER_unknown");
  EXPECT_EQ(driver_key(json{{"driver", {{"driver_name", std::string(500, 'a')}}}}).size(), 6u + 64u);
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
  // Never silently passed: a flaky record fails the gate, and one whose verdict claims
  // "pass" although a repeat did not is not a results record at all.
  json flaky = record("D_GGX", "error", 2807, 1736);
  flaky["flaky"] = true;
  flaky["repeat_verdicts"] = {"pass", "error"};
  const GateReport r = gate(base(), results({flaky, record("Fd_Lambert", "pass", 0, 0)}));
  ASSERT_NE(find_change(r, "D_GGX", "flaky"), nullptr) << r.table();
  EXPECT_TRUE(r.failed());
  json flaky_pass = flaky;
  flaky_pass["verdict"] = "pass";
  flaky_pass["failed"] = 0;
  EXPECT_THROW(gate(base(), results({flaky_pass, record("Fd_Lambert", "pass", 0, 0)})), Error);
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
  EXPECT_EQ(affected_by(graph, {classify_repo_path("reference/common/noise.h", "glsl")}).ids, std::vector<std::string>{"noise2"});
  EXPECT_EQ(affected_by(graph, {classify_repo_path("tests/test_noise.cpp", "glsl")}).ids, std::vector<std::string>{"noise2"});
  EXPECT_EQ(affected_by(graph, {classify_repo_path("suite/brdf.cpp", "glsl")}).ids, std::vector<std::string>{"D_GGX"});
  const Affected h = affected_by(graph, {classify_repo_path("harness/judge/judge.cpp", "glsl")});
  EXPECT_TRUE(h.all);
  EXPECT_EQ(h.ids.size(), 3u);
  EXPECT_TRUE(affected_by(graph, {classify_repo_path("reference/numerics/interval.h", "glsl")}).all);
  EXPECT_TRUE(affected_by(graph, {classify_repo_path("README.md", "glsl")}).ids.empty());
  EXPECT_TRUE(affected_by(graph, {classify_repo_path("tools/gate.cpp", "glsl")}).ids.empty());
  // The stage folders: a port mirrors its GLSL file's path; the scenes, the texture-sampling
  // model and the generators of the library's data judge more than one file.
  EXPECT_EQ(affected_by(graph, {classify_repo_path("reference/rt/shade.h", "glsl")}).ids, std::vector<std::string>{"shade"});
  for (const char* shared : {"suite/scenes/shadow_scene.cpp", "reference/texture/sampling.h", "tools/generators/gen_sobol.cpp",
                             "imaging/golden.cpp", "harness/judge/judge.cpp"})
    EXPECT_TRUE(affected_by(graph, {classify_repo_path(shared, "glsl")}).all) << shared;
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

// The issue's done-means: a baseline of the unchanged library; brdf.glsl changed so that D_GGX
// evaluates d = NdotH^2 a2 - NdotH^2 + 1 (cancellation near NdotH = 1: still inside the
// allowed set, but the max error grows some 300-fold); `gate` fails and its table and
// Markdown name D_GGX's max error. The pull-request comment (issue 16) leads with the one
// worse function, its change and its largest error in hex, names the baseline by its path in
// the repository (here a checkout in the temporary directory), folds the brdf.glsl functions
// this run did not select, and links the dashboard only where --dashboard-url says where.
TEST(GateTool, WorseningDGgxMaxErrorInBrdfGlslFailsTheGate) {
  ScratchLibrary lib;
  TempDir tmp;
  const fs::path repo = tmp.path() / "repo", bdir = repo / "golden" / "baseline";
  fs::create_directories(repo / ".git");
  const std::string lib_opts = " --library-root " + lib.root().string() + " --baseline " + bdir.string() + " --history off";
  const std::string common = lib_opts + " --filter D_GGX";
  const ToolRun made = run_tool("baseline update" + lib_opts + " --filter common/brdf.glsl");
  ASSERT_EQ(made.rc, 0) << made.output;
  EXPECT_NE(made.output.find("D_GGX: added"), std::string::npos) << made.output;
  ASSERT_TRUE(fs::exists(bdir / "MESA_LLVMPIPE.json")) << made.output;
  // The max error the baseline recorded for the unchanged D_GGX (2616 ULP on lavapipe with the
  // sample rule's points), which the report quotes as the old value.
  const std::string base_max =
      std::to_string(json::parse(read_text(bdir / "MESA_LLVMPIPE.json"))["functions"]["D_GGX"]["stats"]["max_ulp"].get<uint64_t>());

  const ToolRun same = run_tool("gate" + common);
  ASSERT_EQ(same.rc, 0) << "the unchanged library must pass its own baseline:\n" << same.output;

  lib.replace("common/brdf.glsl", "float d  = NdotH * NdotH * (a2 - 1.0) + 1.0;",
              "float d  = NdotH * NdotH * a2 - NdotH * NdotH + 1.0;");
  const fs::path md = tmp.path() / "gate.md", res = tmp.path() / "worse.json";
  const ToolRun worse = run_tool("gate" + common + " -o " + res.string() + " --markdown " + md.string() +
                                 " --dashboard-url dash/index.html");
  EXPECT_EQ(worse.rc, 1) << worse.output;
  const auto at = worse.output.find("WORSE");
  ASSERT_NE(at, std::string::npos) << worse.output;
  const std::string table = worse.output.substr(at);
  EXPECT_NE(table.find("D_GGX     common/brdf.glsl  max ULP"), std::string::npos) << table;
  EXPECT_NE(table.find("GATE FAILED"), std::string::npos) << table;

  const std::string markdown = read_text(md);
  EXPECT_EQ(markdown.substr(0, markdown.find('\n')), "### shaderconf gate failed: 1 function got worse (D\\_GGX)")
      << markdown;
  // The file and the line of the definition (the scratch library has no repository: its path
  // in the library; no CI environment here: no link).
  const size_t heading = markdown.find("#### D\\_GGX in `common/brdf.glsl:");
  ASSERT_NE(heading, std::string::npos) << markdown;
  EXPECT_NE(markdown.find("`: [dashboard panel](dash/index.html#fn-D_GGX)\n", heading), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| verdict | pass | **fail** |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| max ULP | " + base_max + " | **"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("- **max ULP** " + base_max + " -> "), std::string::npos) << markdown;
  // The worst input of this run's record, in hex, as the results file has it. This change
  // stays inside the allowed sets, so the spec judge's worst[] is empty and the strict judge's
  // (lavapipe as written against the float port) holds the worst value.
  const json doc = json::parse(read_text(res));
  ASSERT_TRUE(doc["functions"][0]["worst"].empty()) << doc["functions"][0].dump().substr(0, 2000);
  ASSERT_FALSE(doc["functions"][0]["strict"]["worst"].empty()) << doc["functions"][0].dump().substr(0, 2000);
  const json& big = doc["functions"][0]["strict"]["worst"][0];
  // In the signature's order, D_GGX(NdotH, roughness), each value in hex and decimal.
  const auto in = recorded_inputs(big);
  ASSERT_EQ(in.size(), 2u) << big.dump();
  EXPECT_EQ(in[0].first, "NdotH");
  EXPECT_EQ(in[1].first, "roughness");
  const std::string input = "Worst input of the strict judge (differs from the formula as written):\n\n- input: `D_GGX(NdotH=" +
                            hex_and_decimal(in[0].second) + ", roughness=" + hex_and_decimal(in[1].second) +
                            ")`\n- GPU: `" + hex_and_decimal(big["gpu"].get<std::string>()) + "`, allowed set [`" +
                            hex_and_decimal(big["allowed"][0].get<std::string>()) + "`, `" +
                            hex_and_decimal(big["allowed"][1].get<std::string>()) + "`]";
  EXPECT_NE(markdown.find(input), std::string::npos) << input << "\n" << markdown;
  EXPECT_NE(markdown.find(std::to_string(big["ulps_from_reference"].get<uint64_t>()) + " ULP from the reference"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("- baseline: `golden/baseline/MESA_LLVMPIPE.json`;"), std::string::npos) << markdown;
  EXPECT_EQ(markdown.find(tmp.path().string()), std::string::npos) << "an absolute machine path:\n" << markdown;
  EXPECT_NE(markdown.find("- commit: not recorded"), std::string::npos) << markdown;  // the scratch library has no git
  EXPECT_NE(markdown.find("<details><summary>3 functions not run (outside this run's selection)</summary>\n\n"),
            std::string::npos)
      << markdown;
  for (const char* id : {"- V\\_SmithGGX\n", "- F\\_Schlick\n", "- Fd\\_Lambert\n"})
    EXPECT_NE(markdown.find(id), std::string::npos) << id << "\n" << markdown;
  EXPECT_NE(markdown.find("\n</details>"), std::string::npos) << markdown;

  // Without --dashboard-url nothing is linked (a relative link breaks on a code host), and the
  // comment says what to give.
  const fs::path md2 = tmp.path() / "plain.md";
  const ToolRun plain = run_tool("gate " + res.string() + " --baseline " + bdir.string() + " --markdown " + md2.string());
  EXPECT_EQ(plain.rc, 1) << plain.output;
  const std::string unlinked = read_text(md2);
  EXPECT_EQ(unlinked.find("]("), std::string::npos) << unlinked;
  EXPECT_NE(unlinked.find("dashboard: not linked; give `shaderconf gate --dashboard-url URL`"), std::string::npos)
      << unlinked;
}

// The scratch library as a git checkout of its own (`first`: made one) with everything in it
// committed, for `gate --since`.
bool commit_all(const ScratchLibrary& lib, const std::string& message, bool first = false) {
  const std::string git = "git -C " + lib.root().string() + " -c user.name=shaderconf -c user.email=t@example.invalid ";
  return std::system(((first ? git + "init -q && " : "") + git + "add -A && " + git + "commit -qm " + message).c_str()) == 0;
}

// What a run records of the library's checkout (GitInfoAhead, asked after its first result):
// the commit and branch, and whether a tracked file differs; nothing outside a checkout.
TEST(GitInfo, TheCommitBranchAndChangesOfTheLibrarysCheckout) {
  ScratchLibrary lib;
  ASSERT_TRUE(commit_all(lib, "base", true));
  const GitInfo clean = GitInfoAhead(lib.root()).get();
  EXPECT_EQ(clean.commit.size(), 40u) << clean.commit;
  EXPECT_FALSE(clean.branch.empty());
  EXPECT_FALSE(clean.dirty);
  lib.replace("common/brdf.glsl", "return a2 / (PI * d * d);", "return a2 / (PI * 1.001 * d * d);");
  GitInfoAhead asked(lib.root());
  const GitInfo changed = asked.get();
  EXPECT_EQ(changed.commit, clean.commit);
  EXPECT_TRUE(changed.dirty);
  EXPECT_TRUE(asked.get().dirty) << "asked once, answered the same again";
  TempDir none;
  EXPECT_TRUE(git_info(none.path()).commit.empty());
  // And the run's results say so.
  const fs::path out = none.path() / "r.json";
  const ToolRun r = run_tool("run --filter F_Schlick --max-samples 256 --history off --library-root " +
                             lib.root().string() + " -o " + out.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const json doc = json::parse(read_text(out));
  EXPECT_EQ(doc["git"]["commit"], clean.commit) << doc["git"].dump();
  EXPECT_EQ(doc["git"]["dirty"], true) << doc["git"].dump();
}

// Issue 27, the differential gate: `gate --since HEAD` on a change that writes F_Schlick's
// pow(x, 5.0) as products and scales D_GGX's PI by 1.001 says, function by function in the
// comment and the results, that the first is within the rules of the old code and the second
// changes the maths, with its worst input and both sets. Neither is a failure of the gate by
// itself; D_GGX fails it against the baseline, as before.
TEST(GateTool, SinceTellsARefactorFromAChangeOfTheMaths) {
  ScratchLibrary lib;
  TempDir tmp;
  ASSERT_TRUE(commit_all(lib, "base", true));
  const std::string common = " --library-root " + lib.root().string() + " --baseline " + (tmp.path() / "b").string() +
                             " --history off --max-samples 4096";
  const ToolRun made = run_tool("baseline update" + common + " --filter common/brdf.glsl");
  ASSERT_EQ(made.rc, 0) << made.output;
  lib.replace("common/brdf.glsl", "pow(1.0 - VdotH, 5.0)",
              "((1.0 - VdotH) * (1.0 - VdotH) * (1.0 - VdotH) * (1.0 - VdotH) * (1.0 - VdotH))");
  lib.replace("common/brdf.glsl", "return a2 / (PI * d * d);", "return a2 / (PI * 1.001 * d * d);");
  const fs::path md = tmp.path() / "c.md", out = tmp.path() / "r.json";
  const ToolRun r = run_tool("gate --since HEAD --markdown " + md.string() + " -o " + out.string() + common);
  EXPECT_EQ(r.rc, 1) << r.output;  // D_GGX is worse than its baseline
  const std::string text = read_text(md);
  EXPECT_NE(text.find("#### Against the code at HEAD\n"), std::string::npos) << text;
  EXPECT_NE(text.find("- `F_Schlick`: within the rules of the old code"), std::string::npos) << text;
  EXPECT_NE(text.find("- `D_GGX`: **changes the maths**: "), std::string::npos) << text;
  EXPECT_NE(text.find("old code's set ["), std::string::npos) << text;
  EXPECT_NE(text.find("current code's ["), std::string::npos) << text;
  const json doc = json::parse(read_text(out));
  std::map<std::string, json> fns;
  for (const auto& f : doc["functions"]) fns[f["id"].get<std::string>()] = f;
  ASSERT_TRUE(fns.count("F_Schlick") && fns.count("D_GGX")) << doc.dump();
  EXPECT_EQ(fns["F_Schlick"]["against"]["verdict"], "pass") << fns["F_Schlick"]["against"].dump();
  EXPECT_EQ(fns["F_Schlick"]["verdict"], "pass");
  EXPECT_EQ(fns["D_GGX"]["against"]["verdict"], "fail") << fns["D_GGX"]["against"].dump();
  // run --against names the same revision the same way.
  const ToolRun ra = run_tool("run --against HEAD --filter F_Schlick --max-samples 4096 --history off --library-root " +
                              lib.root().string() + " -o " + (tmp.path() / "ra.json").string());
  ASSERT_EQ(ra.rc, 0) << ra.output;
  const json rd = json::parse(read_text(tmp.path() / "ra.json"));
  EXPECT_EQ(rd["functions"][0]["against"]["note"].get<std::string>().rfind("within the rules of HEAD (", 0), 0u)
      << rd["functions"][0]["against"].dump();
}

// `gate --since HEAD~1` in a checkout whose last commit changed only brdf.glsl (a comment)
// and added a file no kernel includes: it runs exactly the functions whose kernels include
// brdf.glsl, and they pass.
TEST(GateTool, SinceRunsOnlyTheFunctionsWhoseKernelsIncludeTheChangedFile) {
  ScratchLibrary lib;
  TempDir tmp;
  ASSERT_TRUE(commit_all(lib, "base", true));
  const std::string common = " --library-root " + lib.root().string() + " --baseline " + (tmp.path() / "b").string() +
                             " --history off";
  const ToolRun made = run_tool("baseline update" + common + " --filter common/brdf.glsl");
  ASSERT_EQ(made.rc, 0) << made.output;

  lib.replace("common/brdf.glsl", "float D_GGX(", "// A comment.\nfloat D_GGX(");
  // No function in it: a function would be declared from its code, and its kernel include it.
  lib.write("common/unrelated.glsl", "const float UNRELATED = 1.0;\n");
  ASSERT_TRUE(commit_all(lib, "change"));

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
  std::vector<FunctionUnderTest> all = Registry::global().functions();
  for (auto& f : declarations_from_code(c, Registry::global().functions()).functions) all.push_back(std::move(f));
  for (const auto& f : all) {
    const Placement p = place(f, c);
    if (p.kind != Placement::judged) continue;
    const auto inc = c.includes_of(kernel_source(p.f));
    if (std::find(inc.begin(), inc.end(), "common/brdf.glsl") != inc.end()) expected.push_back(f.name());
  }
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(ran, expected) << r.output;
}

// A function with no port is judged by its code's sets; a change to it is affected like any
// other's, and the gate judges it (by its code, and against the code at the revision).
TEST(GateTool, SinceJudgesAChangedFunctionThatHasNoPort) {
  ScratchLibrary lib;
  TempDir tmp;
  ASSERT_TRUE(commit_all(lib, "base", true));
  const std::string common = " --library-root " + lib.root().string() + " --baseline " + (tmp.path() / "b").string() +
                             " --history off";
  const ToolRun made = run_tool("baseline update" + common + " --filter luminance,D_GGX");
  ASSERT_EQ(made.rc, 0) << made.output;
  lib.replace("rt/pt_sampling.glsl", "vec3(0.2126, 0.7152, 0.0722)", "vec3(0.2126, 0.7152 * 1.001, 0.0722)");
  const ToolRun aff = run_tool("affected --since HEAD --library-root " + lib.root().string());
  ASSERT_EQ(aff.rc, 0) << aff.output;
  EXPECT_NE(aff.output.find("luminance"), std::string::npos) << aff.output;
  const fs::path out = tmp.path() / "r.json";
  const ToolRun r = run_tool("gate --since HEAD -o " + out.string() + common);
  EXPECT_EQ(r.output.find("nothing affected"), std::string::npos) << r.output;
  const json doc = json::parse(read_text(out));
  const json* lum = nullptr;
  for (const auto& f : doc["functions"])
    if (f["id"] == "luminance") lum = &f;
  ASSERT_NE(lum, nullptr) << r.output;
  EXPECT_EQ((*lum)["judged_by"], "code") << lum->dump();
  EXPECT_EQ((*lum)["against"]["verdict"], "fail") << (*lum)["against"].dump();  // 0.7152 * 1.001 changes the maths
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

// Issue 12, item 4: `baseline update` wrote outside the baseline directory for a driver_id of
// "../../escaped", and `gate` read a baseline the results file chose.
TEST(GateTool, ADriverIdCannotLeadOutOfTheBaselineDirectory) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "a" / "b" / "baseline";
  fs::create_directories(dir);
  json doc = base_results();
  doc["driver"]["driver_id"] = "../../escaped";
  const fs::path res = tmp.path() / "r.json";
  std::ofstream(res) << doc.dump();
  for (const std::string cmd : {"baseline update ", "gate "}) {
    const ToolRun r = run_tool(cmd + res.string() + " --baseline " + dir.string());
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_NE(r.output.find(res.string() + ": driver.driver_id: expected a Vulkan driver ID"), std::string::npos) << r.output;
  }
  for (const auto& e : fs::recursive_directory_iterator(tmp.path()))
    EXPECT_NE(e.path().filename(), "escaped.json") << e.path();
  EXPECT_TRUE(fs::is_empty(dir));
}

// Issue 12, item 5: valid JSON of the wrong shape aborted gate, baseline update and drivers
// (exit 134); so did a directory given as the file.
TEST(GateTool, DocumentsOfTheWrongShapeExitWithTwoAndAClearLine) {
  TempDir tmp;
  const fs::path bl = tmp.path() / "baseline";
  const fs::path good = tmp.path() / "good.json";
  std::ofstream(good) << base_results().dump();
  ASSERT_EQ(run_tool("baseline update " + good.string() + " --baseline " + bl.string()).rc, 0);
  json driver_x = base_results();
  driver_x["driver"] = "x";
  const std::vector<std::pair<std::string, std::string>> docs = {
      {"[]", "top level: expected an object"},
      {"\"shaderconf-results\"", "top level: expected an object"},
      {driver_x.dump(), "driver: expected an object, got \"x\""},
  };
  std::vector<fs::path> files;
  for (size_t i = 0; i < docs.size(); ++i) {
    files.push_back(tmp.path() / ("bad" + std::to_string(i) + ".json"));
    std::ofstream(files.back()) << docs[i].first;
  }
  files.push_back(tmp.path() / "dir.json");
  fs::create_directory(files.back());
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string expected = i < docs.size() ? files[i].string() + ": " + docs[i].second : files[i].string() + ": is a directory";
    for (const std::string cmd : {"gate ", "baseline update ", "drivers "}) {
      const ToolRun r = run_tool(cmd + files[i].string() + (cmd == "drivers " ? "" : " --baseline " + bl.string()));
      EXPECT_EQ(r.rc, 2) << r.output;
      EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
    }
  }
  // A baseline with a string slack.
  const fs::path bfile = bl / "MESA_LLVMPIPE.json";
  json b = json::parse(read_text(bfile));
  b["slack"] = "x";
  std::ofstream(bfile) << b.dump();
  const ToolRun r = run_tool("gate " + good.string() + " --baseline " + bl.string());
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find(bfile.string() + ": slack: expected an object, got \"x\""), std::string::npos) << r.output;
}

// Issue 26, items 10 and 14: `--baseline ''` read the default directory, `--since ''` gated
// without a selection; an empty value is a mistake (an unset variable), not the default.
TEST(GateTool, AnEmptyBaselineOrSinceIsRefused) {
  TempDir tmp;
  const fs::path res = tmp.path() / "r.json", bl = tmp.path() / "b";
  std::ofstream(res) << base_results().dump();
  ASSERT_EQ(run_tool("baseline update " + res.string() + " --baseline " + bl.string()).rc, 0);
  ASSERT_EQ(run_tool("gate " + res.string() + " --baseline " + bl.string()).rc, 0);
  for (const std::string& args : std::vector<std::string>{" --baseline ''", " --baseline " + bl.string() + " --since ''"}) {
    const ToolRun r = run_tool("gate " + res.string() + args);
    EXPECT_EQ(r.rc, 2) << r.output;
    const std::string said = r.output.substr(r.output.find('\n') + 1);  // after the command line
    EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << said;
    EXPECT_NE(said.find("an empty value"), std::string::npos) << said;
  }
}

// Issue 26, item 7: `untested` as an object passed `gate --untested` with a function added
// without a test; a line that is a string gave nlohmann's type_error, naming no file.
TEST(GateTool, CoverageOfTheWrongShapeIsAnErrorNotAPass) {
  TempDir tmp;
  const fs::path res = tmp.path() / "r.json", bl = tmp.path() / "b";
  json doc = base_results();
  doc["coverage"] = {{"defined", 3}, {"tested", 2}, {"untested", {{{"function", "luminance"}, {"file", "common/brdf.glsl"}, {"line", 9}}}}};
  std::ofstream(res) << doc.dump();
  ASSERT_EQ(run_tool("baseline update " + res.string() + " --baseline " + bl.string()).rc, 0);
  ASSERT_EQ(run_tool("gate " + res.string() + " --baseline " + bl.string() + " --untested").rc, 0);
  // A function added without a test, listed the right way: the gate fails.
  doc["coverage"]["untested"].push_back({{"function", "new_fn"}, {"file", "common/brdf.glsl"}, {"line", 40}});
  std::ofstream(res) << doc.dump();
  const ToolRun added = run_tool("gate " + res.string() + " --baseline " + bl.string() + " --untested");
  EXPECT_EQ(added.rc, 1) << added.output;
  EXPECT_NE(added.output.find("new_fn"), std::string::npos) << added.output;
  // The same as an object, and with a line that is not a number: refused, naming file and key.
  for (const auto& [untested, expected] :
       std::vector<std::pair<json, std::string>>{
           {{{"function", "new_fn"}, {"file", "common/brdf.glsl"}, {"line", 40}}, "coverage.untested: expected an array, got an object"},
           {{{{"function", "new_fn"}, {"file", "common/brdf.glsl"}, {"line", "x"}}},
            "coverage.untested[0].line: expected a non-negative integer, got \"x\""}}) {
    doc["coverage"]["untested"] = untested;
    std::ofstream(res) << doc.dump();
    const ToolRun r = run_tool("gate " + res.string() + " --baseline " + bl.string() + " --untested");
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_NE(r.output.find(res.string() + ": " + expected), std::string::npos) << expected << "\n" << r.output;
    EXPECT_EQ(r.output.find("type_error"), std::string::npos) << r.output;
  }
}


// Issue 28: with --untested, a function added without a test failed the gate (exit 1) while
// its JUnit said failures="0" and had no testcase for it: a CI reader showed the job green.
TEST(GateTool, AFunctionAddedWithoutATestIsAFailingTestcaseOfTheJUnit) {
  TempDir tmp;
  const fs::path res = tmp.path() / "r.json", bl = tmp.path() / "b", junit = tmp.path() / "gate.xml",
                 md = tmp.path() / "gate.md";
  json doc = base_results();
  doc["coverage"] = {{"defined", 3}, {"tested", 2}, {"untested", {{{"function", "luminance"}, {"file", "common/brdf.glsl"}, {"line", 9}}}}};
  std::ofstream(res) << doc.dump();
  ASSERT_EQ(run_tool("baseline update " + res.string() + " --baseline " + bl.string()).rc, 0);
  doc["coverage"]["untested"].push_back({{"function", "new_fn"}, {"file", "common/brdf.glsl"}, {"line", 40}});
  std::ofstream(res) << doc.dump();
  const ToolRun r = run_tool("gate " + res.string() + " --baseline " + bl.string() + " --untested --junit " +
                             junit.string() + " --markdown " + md.string());
  ASSERT_EQ(r.rc, 1) << r.output;
  const std::string x = read_text(junit);
  const std::string suite = x.substr(x.find("<testsuite "), x.find('>', x.find("<testsuite ")) - x.find("<testsuite "));
  EXPECT_GE(std::stoi(attribute(suite, "failures")), 1) << x;
  const std::string tc = testcase_of(x, "new_fn");
  ASSERT_FALSE(tc.empty()) << x;
  const size_t f = tc.find("<failure message=\"");
  ASSERT_NE(f, std::string::npos) << tc;
  const std::string message = tc.substr(f, tc.find('"', f + 18) - f);
  EXPECT_NE(message.find("no test"), std::string::npos) << message;
  EXPECT_NE(message.find("common/brdf.glsl:40"), std::string::npos) << message;
  EXPECT_EQ(attribute(tc, "file"), "common/brdf.glsl") << tc;
  EXPECT_EQ(attribute(tc, "line"), "40") << tc;
  // The baseline's own untested function is not gated; the functions under test pass.
  EXPECT_TRUE(testcase_of(x, "luminance").empty()) << x;
  EXPECT_EQ(testcase_of(x, "D_GGX").find("<failure"), std::string::npos) << x;
  const std::string comment = read_text(md);
  EXPECT_EQ(comment.substr(0, comment.find('\n')), "### shaderconf gate failed: 1 function got worse (new\\_fn)") << comment;
  // It has no records to compare: where it is defined, not "- -> untested" and a table of dashes.
  EXPECT_NE(comment.find("#### new\\_fn in `common/brdf.glsl:40`\n\n- **no test**: new\\_fn is defined at "
                         "`common/brdf.glsl:40`, new since the baseline; no declaration of the suite covers it and it was "
                         "not judged from its code. To judge it: add a declaration (a port) to the suite, or where only "
                         "the ranges of its inputs are wanting, a \"domains\" entry in the library's shaderconf.json"),
            std::string::npos)
      << comment;
  EXPECT_EQ(comment.find("-> untested"), std::string::npos) << comment;
  EXPECT_EQ(comment.find("| baseline | now |"), std::string::npos) << comment;
}

// Issue 28: no case carried a line. The gate indexes the library (the results' library_root,
// else --library-root) and gives each case the file, relative to the repository, and the
// line of the function's definition as it is now: a function that moved to another file since
// the baseline is reported where it is, not where the baseline saw it.
TEST(GateTool, JUnitCasesCarryTheFileAndLineOfTheCurrentDefinition) {
  TempDir tmp;
  const fs::path repo = tmp.path() / "renderer", lib = repo / "shaders";
  fs::create_directories(repo / ".git");
  write_library_file(lib / "common" / "brdf.glsl",
                     "// Specular terms.\n#define PI 3.14159265\n\nfloat D_GGX(float NdotH, float roughness) {\n"
                     "    float a2 = roughness * roughness;\n    float d = NdotH * NdotH * (a2 - 1.0) + 1.0;\n"
                     "    return a2 / (PI * d * d);\n}\n");
  write_library_file(lib / "common" / "diffuse.glsl",
                     "// Moved here from brdf.glsl.\n\nfloat Fd_Lambert() {\n    return 1.0 / 3.14159265;\n}\n");
  const fs::path res = tmp.path() / "r.json", bl = tmp.path() / "b", junit = tmp.path() / "gate.xml";
  std::ofstream(res) << base_results().dump();  // both functions in common/brdf.glsl
  ASSERT_EQ(run_tool("baseline update " + res.string() + " --baseline " + bl.string()).rc, 0);
  json doc = results({record("D_GGX", "pass", 2807, 1736)});
  doc["selection"] = {{"functions", {"D_GGX"}}};
  doc["library_root"] = lib.string();
  std::ofstream(res) << doc.dump();
  const ToolRun r = run_tool("gate " + res.string() + " --baseline " + bl.string() + " --junit " + junit.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string x = read_text(junit);
  const std::string ggx = testcase_of(x, "D_GGX"), lambert = testcase_of(x, "Fd_Lambert");
  EXPECT_EQ(attribute(ggx, "file"), "shaders/common/brdf.glsl") << x;
  EXPECT_EQ(attribute(ggx, "line"), "4") << x;
  EXPECT_EQ(attribute(lambert, "file"), "shaders/common/diffuse.glsl") << x;
  EXPECT_EQ(attribute(lambert, "line"), "3") << x;
  EXPECT_NE(lambert.find("<skipped"), std::string::npos) << x;
}

// Issue 28: `gate --since` that found nothing affected exited 0 and wrote nothing, so the
// failing comment of an earlier push stayed up on the pull request. Now the Markdown, the
// JUnit and the results of "nothing affected: passed" replace the earlier ones; the results
// are a run that selected nothing (with its driver, commit and coverage), and --untested
// still finds a function added without a test in a file no kernel includes.
TEST(GateTool, NothingAffectedSinceARevisionStillWritesEveryOutput) {
  ScratchLibrary lib;
  TempDir tmp;
  ASSERT_TRUE(commit_all(lib, "base", true));
  const std::string common = " --library-root " + lib.root().string() + " --baseline " + (tmp.path() / "b").string() +
                             " --history off";
  const ToolRun made = run_tool("baseline update" + common + " --filter Fd_Lambert");
  ASSERT_EQ(made.rc, 0) << made.output;
  lib.write("common/unrelated.glsl", "float unrelated() { return 1.0; }\n");
  ASSERT_TRUE(commit_all(lib, "change"));

  const fs::path md = tmp.path() / "gate.md", junit = tmp.path() / "gate.xml", res = tmp.path() / "r.json";
  for (const auto& p : {md, junit, res}) std::ofstream(p) << "### shaderconf gate failed: an earlier push\n";
  const ToolRun r = run_tool("gate --since HEAD~1 -o " + res.string() + " --markdown " + md.string() + " --junit " +
                             junit.string() + common);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("nothing affected"), std::string::npos) << r.output;
  const std::string comment = read_text(md);
  EXPECT_EQ(comment.substr(0, comment.find('\n')), "### shaderconf gate passed: nothing affected since HEAD~1") << comment;
  const std::string x = read_text(junit);
  EXPECT_NE(x.find("failures=\"0\" errors=\"0\""), std::string::npos) << x;
  const std::string lambert = testcase_of(x, "Fd_Lambert");
  EXPECT_NE(lambert.find("<skipped message=\"not run: not affected by the changes since HEAD~1"), std::string::npos) << x;
  const json doc = json::parse(read_text(res));
  EXPECT_EQ(doc["format"], "shaderconf-results");
  EXPECT_TRUE(doc["functions"].empty()) << doc.dump(1).substr(0, 1000);
  EXPECT_EQ(doc["selection"]["functions"], json::array());
  EXPECT_FALSE(doc["driver"].value("driver_name", "").empty()) << doc.dump(1).substr(0, 1000);
  EXPECT_TRUE(doc.contains("coverage"));

  const fs::path junit2 = tmp.path() / "untested.xml";
  const ToolRun u = run_tool("gate --since HEAD~1 --untested --junit " + junit2.string() + common);
  EXPECT_EQ(u.rc, 1) << u.output;
  const std::string tc = testcase_of(read_text(junit2), "unrelated");
  EXPECT_NE(tc.find("<failure message=\"no test"), std::string::npos) << read_text(junit2);
  EXPECT_NE(tc.find("common/unrelated.glsl:1"), std::string::npos) << tc;
}

}  // namespace
}  // namespace sc::testing

namespace sc::testing {
namespace {

// Issue 28: V_SmithGGX(NdotV, NdotL, roughness) was quoted V_SmithGGX(NdotL=..., NdotV=...): the
// results kept a value's inputs in a JSON object, whose keys the JSON library sorts. From the
// writer (results.cpp) through the reader (recorded_inputs) to the comment, the JUnit and the
// dashboard's data (worst_samples), the inputs keep the order of the signature.
TEST(GateInputs, TheSignaturesOrderHoldsFromTheWriterToEveryArtefact) {
  const FunctionUnderTest* f = Registry::global().find("V_SmithGGX");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(f->input_names(), (std::vector<std::string>{"NdotV", "NdotL", "roughness"}));
  FunctionResult r;
  r.id = r.function = "V_SmithGGX";
  r.file = "common/brdf.glsl";
  r.device.name = "llvmpipe";
  r.device.driver_id = "MESA_LLVMPIPE";
  r.samples = 4;
  r.judgement.values = 4;
  r.judgement.failed = 1;
  r.verdict = Verdict::fail;
  r.spec_verdict = Verdict::fail;
  SampleFailure w;
  const float in[3] = {0.5f, 0.25f, 0.75f};  // NdotV, NdotL, roughness
  w.inputs.assign(in, in + 3);
  w.gpu = 2.0f;
  w.reference = 1.0;
  w.allowed = {0.9f, 1.1f};
  w.ulps_from_reference = 8388608;
  w.ulps_outside = 7549747;
  r.judgement.worst.push_back(w);
  const json doc = results_document(RunInfo{}, r.device, {{f, r}});
  const json& inputs = doc["functions"][0]["worst"][0]["inputs"];
  ASSERT_TRUE(inputs.is_array()) << inputs.dump();
  EXPECT_EQ(inputs, json::parse(R"([{"bits": "0x3f000000", "name": "NdotV", "value": 0.5},
                                    {"bits": "0x3e800000", "name": "NdotL", "value": 0.25},
                                    {"bits": "0x3f400000", "name": "roughness", "value": 0.75}])"));
  // Through text, as a file is read back: an array keeps its order where an object did not.
  const json back = parse_json_strictly(doc.dump(2), "results.json");
  EXPECT_EQ(doc["version"], 2);
  EXPECT_NO_THROW(validate_results(back, "results.json"));
  const std::vector<std::pair<std::string, std::string>> order = {
      {"NdotV", "0x3f000000"}, {"NdotL", "0x3e800000"}, {"roughness", "0x3f400000"}};
  EXPECT_EQ(recorded_inputs(back["functions"][0]["worst"][0]), order);
  // The dashboard's data is this reader's (harness/report/dashboard.cpp reads worst_samples).
  const auto samples = worst_samples(back["functions"][0], 3);
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].inputs, order);

  json b = make_baseline(results({record("V_SmithGGX", "pass", 1, 1)}), json());
  b["functions"]["V_SmithGGX"]["file"] = "common/brdf.glsl";
  const GateReport rep = gate(b, back);
  const std::string call = "V_SmithGGX(NdotV=0x3f000000 (0.5), NdotL=0x3e800000 (0.25), roughness=0x3f400000 (0.75))";
  const std::string md = rep.markdown("");
  EXPECT_NE(md.find("- input: `" + call + "`\n"), std::string::npos) << md;
  EXPECT_NE(md.find("--inputs NdotV=0x3f000000,NdotL=0x3e800000,roughness=0x3f400000`"), std::string::npos) << md;
  EXPECT_NE(md.find("- GPU: `0x40000000 (2)`, allowed set [`0x3f666666 (0.899999976)`, `0x3f8ccccd (1.10000002)`]"),
            std::string::npos)
      << md;
  const std::string x = rep.junit("2026-12-20T10:00:00Z");
  EXPECT_NE(x.find("worst input: " + call + ": GPU 0x40000000 (2)"), std::string::npos) << x;
}

// A results file of version 1 (the history keeps them, `history import` reads them) still
// reads: its inputs come back in the only order it kept.
TEST(GateInputs, AVersionOneDocumentStillReads) {
  json doc = results({record("D_GGX", "fail", 9000, 1736)});
  ASSERT_EQ(doc["version"], 1);
  doc["functions"][0]["worst"] = json::array({{{"inputs", {{"roughness", "0x33800000"}, {"NdotH", "0x39a3ebf2"}}},
                                               {"gpu", "0x26a2f986"}, {"reference", 1.0}, {"allowed", {"0x0", "0x1"}}}});
  EXPECT_NO_THROW(validate_results(doc, "old.json"));
  EXPECT_EQ(recorded_inputs(doc["functions"][0]["worst"][0]),
            (std::vector<std::pair<std::string, std::string>>{{"NdotH", "0x39a3ebf2"}, {"roughness", "0x33800000"}}));
}

TEST(GateInputs, HexAndDecimal) {
  EXPECT_EQ(hex_and_decimal("0x3f000000"), "0x3f000000 (0.5)");
  EXPECT_EQ(hex_and_decimal("0x80000000"), "0x80000000 (-0)");
  EXPECT_EQ(hex_and_decimal("0x7f800000"), "0x7f800000 (inf)");
  EXPECT_EQ(hex_and_decimal("0x00000001"), "0x00000001 (1.40129846e-45)");
  EXPECT_EQ(hex_and_decimal("<b>"), "<b>");        // not bits: as it is
  EXPECT_EQ(hex_and_decimal("0x1234567890"), "0x1234567890");  // more than 32 bits
  EXPECT_EQ(hex_and_decimal(""), "");
}

// run --inputs: what a reproduce command gives, back to the floats judged.
TEST(GateInputs, InputsFromTextTakeNamesInAnyOrderOrPositions) {
  const std::vector<std::string> names = {"NdotV", "NdotL", "roughness"};
  EXPECT_EQ(inputs_from_text("NdotV=0x3f000000,NdotL=0x3e800000,roughness=0x3f400000", names),
            (std::vector<float>{0.5f, 0.25f, 0.75f}));
  EXPECT_EQ(inputs_from_text("roughness=0.75,NdotV=0.5,NdotL=0x3e800000", names), (std::vector<float>{0.5f, 0.25f, 0.75f}));
  EXPECT_EQ(inputs_from_text("0.5,0.25,0x3f400000", names), (std::vector<float>{0.5f, 0.25f, 0.75f}));
  // -0 and a denormal keep their bits.
  const auto z = inputs_from_text("0x80000000,0x00000001,1", names);
  EXPECT_EQ(std::bit_cast<uint32_t>(z[0]), 0x80000000u);
  EXPECT_EQ(std::bit_cast<uint32_t>(z[1]), 1u);
  const auto error = [&](const std::string& text) {
    try {
      inputs_from_text(text, names);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("0.5,0.25"), "--inputs gives 2 values, the function takes 3 inputs (NdotV, NdotL, roughness)");
  EXPECT_EQ(error("NdotV=0.5,NdotL=0.25,rough=1"), "--inputs: the function has no input 'rough'; it takes (NdotV, NdotL, roughness)");
  EXPECT_EQ(error("NdotV=0.5,NdotV=0.25,roughness=1"), "--inputs: NdotV is given twice");
  EXPECT_NE(error("NdotV=0.5,0.25,1").find("names some values and not others"), std::string::npos);
  EXPECT_NE(error("0.5,0.25,abc").find("roughness='abc' is not a float"), std::string::npos);
  EXPECT_NE(error("0.5,0.25,0x1g").find("roughness='0x1g' is not a float"), std::string::npos);
  EXPECT_NE(error("0.5,0.25,1e99").find("is not a float"), std::string::npos);  // out of float range
  EXPECT_NE(error("0.5,,1").find("NdotL='' is not a float"), std::string::npos);
}

TEST(GateInputs, TheReproduceCommandQuotesWordsAndNamesAnotherDriversDevice) {
  const std::vector<std::pair<std::string, std::string>> in = {{"NdotH", "0x3f000000"}, {"roughness", "0x3e800000"}};
  EXPECT_EQ(reproduce_command("", "MESA_LLVMPIPE", "llvmpipe (LLVM 15.0.6, 256 bits)", "D_GGX", in),
            "shaderconf run --filter D_GGX --inputs NdotH=0x3f000000,roughness=0x3e800000");
  EXPECT_EQ(reproduce_command("", "NVIDIA_PROPRIETARY", "NVIDIA H100 80GB HBM3", "D_GGX", {}),
            "shaderconf run --device 'NVIDIA H100 80GB HBM3' --filter D_GGX");
  EXPECT_EQ(reproduce_command("", "OTHER_x", "it's", "f", {}), "shaderconf run --device 'it'\\''s' --filter f");
  // The library root relative to its repository, "." where it is the repository's top.
  TempDir tmp;
  fs::create_directories(tmp.path() / "renderer" / ".git");
  fs::create_directories(tmp.path() / "renderer" / "shaders");
  EXPECT_EQ(reproduce_command((tmp.path() / "renderer" / "shaders").string(), "MESA_LLVMPIPE", "", "f", {}),
            "shaderconf run --library-root shaders --filter f");
  EXPECT_EQ(reproduce_command((tmp.path() / "renderer").string(), "MESA_LLVMPIPE", "", "f", {}),
            "shaderconf run --library-root . --filter f");
}

// The file and line at the change's head commit, and the commit, linked where the CI's
// environment says where they are; plain text where it does not.
TEST(GateInputs, TheCommentLinksTheFileLineAndCommitAtTheHead) {
  json doc = results({record("D_GGX", "fail", 9000, 1736), record("Fd_Lambert", "pass", 0, 0)});
  doc["git"] = {{"commit", "0123456789abcdef0123456789abcdef01234567"}, {"branch", "HEAD"}, {"dirty", false}};
  GateReport rep = gate(base(), doc);
  rep.functions["D_GGX"].path = "glsl/common/brdf.glsl";
  rep.functions["D_GGX"].line = 40;
  const std::string head = "fedcba9876543210fedcba9876543210fedcba98";
  CodeHost host;
  host.kind = CodeHost::Kind::github;
  host.web = "https://github.com/owner/renderer";
  host.head_sha = head;
  const std::string md = rep.markdown("", host);
  EXPECT_NE(md.find("- commit: [`fedcba987654`](https://github.com/owner/renderer/commit/" + head +
                    ") (the change's head; the job judged its checkout `0123456789ab`, the merge of the change into its "
                    "target)\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("#### D\\_GGX in [`glsl/common/brdf.glsl:40`](https://github.com/owner/renderer/blob/" + head +
                    "/glsl/common/brdf.glsl#L40)\n"),
            std::string::npos)
      << md;
  host.kind = CodeHost::Kind::gitlab;
  host.web = "https://gitlab.example/group/renderer";
  const std::string gl = rep.markdown("", host);
  EXPECT_NE(gl.find("(https://gitlab.example/group/renderer/-/blob/" + head + "/glsl/common/brdf.glsl#L40)"), std::string::npos)
      << gl;
  EXPECT_NE(gl.find("(https://gitlab.example/group/renderer/-/commit/" + head + ")"), std::string::npos) << gl;
  // No CI: plain text, no link.
  const std::string plain = rep.markdown("");
  EXPECT_EQ(plain.find("](http"), std::string::npos) << plain;
  EXPECT_NE(plain.find("- commit: `0123456789ab`\n"), std::string::npos) << plain;
  EXPECT_NE(plain.find("#### D\\_GGX in `glsl/common/brdf.glsl:40`\n"), std::string::npos) << plain;
  // A CI environment that could not say where: plain text, and why.
  CodeHost broken;
  broken.kind = CodeHost::Kind::github;
  broken.note = "no commit in the GitHub environment: nothing is linked";
  EXPECT_NE(rep.markdown("", broken).find("- links: none (no commit in the GitHub environment: nothing is linked)\n"),
            std::string::npos);
}

// Issue 28: the terminal printed "WORSE (3)" for one function that broke three rules.
TEST(GateInputs, TheTerminalCountsFunctionsAndFitsLongNames) {
  json b = make_baseline(results({record("a_function_name_longer_than_any_column_of_the_table", "pass", 10, 10),
                                  record("D_GGX", "pass", 2807, 1736)}),
                         json());
  json now = results({record("a_function_name_longer_than_any_column_of_the_table", "fail", 900, 900),
                      record("D_GGX", "pass", 2807, 1736)});
  const GateReport r = gate(b, now);
  ASSERT_EQ(r.worse(), 3u) << r.table();  // verdict, max, p99.9
  const std::string t = r.table();
  EXPECT_NE(t.find("WORSE: 1 function, 3 rules broken\n"), std::string::npos) << t;
  EXPECT_EQ(t.find("WORSE (3)"), std::string::npos) << t;
  EXPECT_NE(t.find("2 functions compared: 1 worse, 0 better: GATE FAILED"), std::string::npos) << t;
  // The header's columns start where the rows' do.
  const size_t h = t.find("  function");
  ASSERT_NE(h, std::string::npos) << t;
  const std::string header = t.substr(h, t.find('\n', h) - h);
  const size_t row_at = t.find("\n  a_function_name_longer", h) + 1;
  const std::string row = t.substr(row_at, t.find('\n', row_at) - row_at);
  EXPECT_EQ(header.find("file"), row.find("common/brdf.glsl")) << t;
  EXPECT_EQ(header.find("what"), row.find("verdict")) << t;
  // One rule broken is "1 rule broken"; nothing better is no better line.
  const GateReport one = gate(base(), results({record("D_GGX", "pass", 9000, 1736), record("Fd_Lambert", "pass", 0, 0)}));
  EXPECT_NE(one.table().find("WORSE: 1 function, 1 rule broken\n"), std::string::npos) << one.table();
}

}  // namespace
}  // namespace sc::testing
