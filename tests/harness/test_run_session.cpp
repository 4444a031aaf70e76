// The run of the suite without the tool (harness/run/run_session.h): the selection with the
// functions declared from the library's code, the repeats and flakiness of fake results, a
// lost function's result, and a small run on lavapipe through its worker process. Also what
// the report makes of a run (harness/report/run_results.h): the results document validates
// against the schema, and the JUnit's outcomes are the run's verdicts.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>

#include "harness/core/error.h"
#include "harness/registry/registry.h"
#include "harness/report/run_results.h"
#include "harness/report/schema.h"
#include "harness/run/run_session.h"
#include "tests/gpu_test.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Whether the loader has the validation layer, asked without making a device (the device
// tool's machines bring the loader alone, without the layer).
bool validation_layer_installed() {
  uint32_t n = 0;
  if (vkEnumerateInstanceLayerProperties(&n, nullptr) != VK_SUCCESS) return false;
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [](const VkLayerProperties& l) { return std::string(l.layerName) == "VK_LAYER_KHRONOS_validation"; });
}

std::vector<std::string> names_of(const std::vector<const FunctionUnderTest*>& fs) {
  std::vector<std::string> out;
  for (const auto* f : fs) out.push_back(f->name());
  return out;
}

// ---------------------------------------------------------------------------------------------
// Selection

TEST(RunSelection, ACodeDeclaredFunctionIsSelectedByItsOwnName) {
  const CodeDeclared& code = code_declared(compiler());
  ASSERT_FALSE(code.made.functions.empty()) << "the library has no function without a declaration to select";
  const std::string name = code.made.functions.front().name();
  ASSERT_EQ(Registry::global().find(name), nullptr) << name << " is registered: not a code-declared function";
  EXPECT_EQ(names_of(select_functions(name, compiler(), code.registry)), std::vector<std::string>{name});
  // Without the code-declared registry the same filter selects nothing, and is refused.
  EXPECT_THROW(select_functions(name, compiler(), Registry()), Error);
  // Every function: the registered ones first, then the code-declared ones.
  const auto all = select_functions("", compiler(), code.registry);
  ASSERT_EQ(all.size(), Registry::global().functions().size() + code.made.functions.size());
  EXPECT_EQ(all.front(), &Registry::global().functions().front());
  EXPECT_EQ(all.back()->name(), code.made.functions.back().name());
}

TEST(RunSelection, OnlyKeepsTheGivenIdsOfTheFilter) {
  const CodeDeclared& code = code_declared(compiler());
  const std::string derived = code.made.functions.front().name();
  EXPECT_EQ(names_of(select_functions("", compiler(), code.registry, true, {"F_Schlick", derived, "no_such_function"})),
            (std::vector<std::string>{"F_Schlick", derived}));
  EXPECT_EQ(names_of(select_functions("D_GGX", compiler(), code.registry, true, {"F_Schlick"})), std::vector<std::string>{});
  EXPECT_EQ(names_of(select_functions("D_GGX,F_Schlick", compiler(), code.registry)), (std::vector<std::string>{"D_GGX", "F_Schlick"}));
}

TEST(RunSelection, APatternThatSelectsNothingOrOnlyCommasIsRefused) {
  const Registry& code = code_declared(compiler()).registry;
  EXPECT_THROW(select_functions("D_GGX,no_such_function_*", compiler(), code), Error);
  EXPECT_THROW(select_functions(",,", compiler(), code), Error);
  EXPECT_NO_THROW(select_functions("D_*", compiler(), code));
}

TEST(RunSelection, TheCodeIsDeclaredOncePerLibraryAndNotForARunThatDerivesNothing) {
  // Another compiler of the same library: the same declarations, not a second making (the
  // gate's affected functions and its run share them).
  const Compiler again(compiler().library_root());
  EXPECT_EQ(&code_declared(again), &code_declared(compiler()));
  EXPECT_EQ(&code_declared_for_run(again, 1), &code_declared(compiler()));
  const CodeDeclared& none = code_declared_for_run(again, 0);
  EXPECT_TRUE(none.made.functions.empty());
  EXPECT_TRUE(none.registry.functions().empty());
}

TEST(RunSelection, InputsNeedOneFunctionThatIsNotAScene) {
  const FunctionUnderTest& d = function("D_GGX");
  EXPECT_EQ(&the_one_function({&d}, "D_GGX"), &d);
  try {
    the_one_function({&d, &function("F_Schlick")}, "D_GGX,F_Schlick");
    ADD_FAILURE() << "two functions were taken for one";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("selects 2 functions (D_GGX, F_Schlick)"), std::string::npos) << e.what();
  }
  const auto scene = std::find_if(Registry::global().functions().begin(), Registry::global().functions().end(),
                                  [](const FunctionUnderTest& f) { return !f.generated(); });
  ASSERT_NE(scene, Registry::global().functions().end());
  EXPECT_THROW(the_one_function({&*scene}, scene->name()), Error);
}

// ---------------------------------------------------------------------------------------------
// Repeats and flakiness, on results made up here

FunctionResult result_of(const FunctionUnderTest& f, Verdict v, uint64_t max_ulp = 0) {
  FunctionResult r;
  r.id = f.name();
  r.function = f.function;
  r.file = placed_file(f, compiler());
  r.verdict = v;
  r.spec_verdict = v;
  r.samples = 16;
  r.judgement.values = r.samples;
  r.judgement.stats.add_finite(max_ulp);
  if (v == Verdict::fail) r.judgement.failed = 1;
  return r;
}

TEST(RunRepeats, TheWorstIsAnErrorThenAFailThenTheLargerError) {
  const FunctionUnderTest& f = function("D_GGX");
  EXPECT_EQ(worst_of({result_of(f, Verdict::pass, 3), result_of(f, Verdict::pass, 7), result_of(f, Verdict::pass, 5)}), 1u);
  EXPECT_EQ(worst_of({result_of(f, Verdict::pass, 9), result_of(f, Verdict::fail, 2), result_of(f, Verdict::fail, 4)}), 2u);
  EXPECT_EQ(worst_of({result_of(f, Verdict::fail, 9), result_of(f, Verdict::error, 0), result_of(f, Verdict::pass, 99)}), 1u);
  EXPECT_EQ(worst_of({result_of(f, Verdict::pass, 1)}), 0u);
}

TEST(RunRepeats, AVerdictThatDiffersIsFlakyAndNeverAPass) {
  const FunctionUnderTest &d = function("D_GGX"), &v = function("V_SmithGGX"), &s = function("F_Schlick");
  SessionResult run;
  run.repeat = 3;
  settle(run, d, {result_of(d, Verdict::pass, 1), result_of(d, Verdict::pass, 2), result_of(d, Verdict::pass, 1)});
  settle(run, v, {result_of(v, Verdict::pass, 1), result_of(v, Verdict::fail, 8), result_of(v, Verdict::pass, 1)});
  settle(run, s, {result_of(s, Verdict::missing), result_of(s, Verdict::missing), result_of(s, Verdict::missing)});
  EXPECT_EQ(run.flaky, std::vector<std::string>{"V_SmithGGX"});
  EXPECT_EQ(run.bad, 1);
  EXPECT_EQ(run.missing, 1);
  EXPECT_EQ(run.skipped, 0);
  ASSERT_EQ(run.results.size(), 3u);
  ASSERT_EQ(run.repeats.size(), 3u);
  EXPECT_EQ(run.results[0].first, &d);
  EXPECT_EQ(run.results[0].second.judgement.stats.max_ulp(), 2u);  // the worst of three passes
  EXPECT_EQ(run.results[1].second.verdict, Verdict::fail);          // the fail kept, not the passes
  EXPECT_EQ(run.repeats[1].size(), 3u);
  // Passes all, but the verdicts differ: flaky and bad, though no repeat failed outright.
  SessionResult other;
  settle(other, d, {result_of(d, Verdict::pass), result_of(d, Verdict::skipped)});
  EXPECT_EQ(other.flaky, std::vector<std::string>{"D_GGX"});
  EXPECT_EQ(other.bad + other.skipped, 1);
  EXPECT_THROW(settle(other, d, {}), Error);
}

TEST(RunRepeats, ALostFunctionIsAnErrorThatSaysWhy) {
  const FunctionUnderTest& f = function("F_Schlick");
  DeviceInfo device;
  device.driver_id = "MESA_LLVMPIPE";
  const FunctionResult r = not_run(f, compiler(), device, "the worker process died");
  EXPECT_EQ(r.id, "F_Schlick");
  EXPECT_EQ(r.file, "common/brdf.glsl");
  EXPECT_EQ(r.verdict, Verdict::error);
  EXPECT_EQ(r.error, "the worker process died");
  EXPECT_EQ(r.device.driver_id, "MESA_LLVMPIPE");
  EXPECT_FALSE(r.passed());
}

// ---------------------------------------------------------------------------------------------
// The report of a run: results document, JUnit, the outputs' checks

DeviceInfo lavapipe_info() {
  DeviceInfo d;
  d.name = "llvmpipe (LLVM 15.0.6, 256 bits)";
  d.driver_name = "llvmpipe";
  d.driver_info = "Mesa 22.3.6 (LLVM 15.0.6)";
  d.driver_version = "0.0.1";
  d.api_version = "1.3.230";
  d.driver_id = "MESA_LLVMPIPE";
  return d;
}

// Three functions run twice: D_GGX passes, V_SmithGGX is flaky, F_Schlick fails.
struct MadeUpRun {
  RunRecord record;
  RunSelection selection;
  MadeUpRun() {
    SessionResult run;
    run.repeat = 2;
    const FunctionUnderTest &d = function("D_GGX"), &v = function("V_SmithGGX"), &s = function("F_Schlick");
    settle(run, d, {result_of(d, Verdict::pass, 1), result_of(d, Verdict::pass, 2)});
    settle(run, v, {result_of(v, Verdict::pass, 1), result_of(v, Verdict::fail, 9)});
    settle(run, s, {result_of(s, Verdict::fail, 5), result_of(s, Verdict::fail, 6)});
    record = {RunInfo{compiler().library_root().string(), "2026-12-24T03:00:00Z", 1.5, 0.25}, lavapipe_info(),
              run.results, run.repeats, run.flaky, run.repeat};
    for (auto& [f, r] : record.results) r.device = record.device;
    for (auto& reps : record.repeats)
      for (auto& r : reps) r.device = record.device;
    selection = {"D_GGX,V_SmithGGX,F_Schlick", {&d, &v, &s}, 1000, "", false};
  }
};

TEST(RunResults, TheDocumentOfARunValidatesAndCountsItsRepeats) {
  const MadeUpRun made;
  const GitInfo git{"0123456789abcdef0123456789abcdef01234567", "main", true};
  const json doc = results_of_run(made.record, made.selection, git);
  EXPECT_NO_THROW(validate_results(doc, "results_of_run")) << doc.dump(2).substr(0, 2000);
  EXPECT_EQ(doc["repeat"], 2);
  EXPECT_EQ(doc["summary"]["flaky"], 1);
  EXPECT_EQ(doc["selection"]["functions"], json({"D_GGX", "V_SmithGGX", "F_Schlick"}));
  EXPECT_EQ(doc["selection"]["max_samples"], 1000);
  EXPECT_FALSE(doc["selection"].contains("inputs"));
  EXPECT_EQ(doc["git"]["commit"], git.commit);
  ASSERT_EQ(doc["functions"].size(), 3u);
  EXPECT_EQ(doc["functions"][1]["verdict"], "fail");  // the flaky function's worst
  // A document the schema refuses is caught by the same check (the test can fail).
  json broken = doc;
  broken["functions"][0]["verdict"] = "passed";
  EXPECT_THROW(validate_results(broken, "broken"), Error);
  // With one given input and the coverage: both recorded.
  RunSelection probe = made.selection;
  probe.inputs = "NdotH=0.5,roughness=0.25";
  const Coverage coverage = coverage_of_run(compiler().library_index(), code_declared(compiler()).made, made.record.results);
  const json with = results_of_run(made.record, probe, git, &coverage);
  EXPECT_EQ(with["selection"]["inputs"], probe.inputs);
  EXPECT_EQ(with["coverage"], coverage.to_json());
  EXPECT_NO_THROW(validate_results(with, "with coverage"));
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(RunResults, TheJUnitOfARunAgreesWithItsVerdicts) {
  const MadeUpRun made;
  const GitInfo git{"abc", "main", false};
  const json doc = results_of_run(made.record, made.selection, git);
  const std::string xml =
      junit_of_run(made.record, doc, made.selection, compiler(), git);
  const size_t registered = Registry::global().functions().size();
  EXPECT_EQ(count(xml, "<testcase "), registered);  // the three run, and every other registered one skipped
  EXPECT_EQ(count(xml, "<failure"), 2u) << xml.substr(0, 3000);  // F_Schlick failed, V_SmithGGX flaky
  EXPECT_EQ(count(xml, "type=\"flaky\""), 1u);
  EXPECT_EQ(count(xml, "<skipped"), registered - 3);
  EXPECT_EQ(count(xml, "not run: not selected by --filter "), registered - 3);
  EXPECT_NE(xml.find("testsuite name=\"shaderconf MESA_LLVMPIPE\""), std::string::npos);
  // D_GGX's case carries no failure: the text between its testcase and the next has none.
  const size_t d = xml.find("name=\"D_GGX\"");
  ASSERT_NE(d, std::string::npos);
  const std::string d_case = xml.substr(d, xml.find("<testcase ", d) - d);
  EXPECT_EQ(d_case.find("<failure"), std::string::npos) << d_case;
  // The line of the definition, from the library's index.
  EXPECT_TRUE(std::regex_search(d_case, std::regex("line=\"[1-9][0-9]*\""))) << d_case;
  // A selection that is not the filter alone (gate --since) says so for the rest.
  RunSelection since = made.selection;
  since.only = true;
  const std::string xml_since = junit_of_run(made.record, doc, since, compiler(), git);
  EXPECT_EQ(count(xml_since, "--since)"), registered - 3);
}

TEST(RunResults, AnOutputOverTheHistoryIsRefused) {
  TempDir tmp;
  const fs::path history = tmp.path() / "history.db";
  EXPECT_THROW(check_apart_from_history({{"--output", history.string()}}, history), Error);
  EXPECT_THROW(check_apart_from_history({{"--junit", (tmp.path() / "." / "history.db-wal").string()}}, history), Error);
  fs::create_directories(tmp.path() / "sub");
  fs::create_symlink(tmp.path(), tmp.path() / "sub" / "up");
  EXPECT_THROW(check_apart_from_history({{"--output", (tmp.path() / "sub" / "up" / "history.db").string()}}, history), Error);
  EXPECT_NO_THROW(check_apart_from_history({{"--output", (tmp.path() / "results.json").string()}, {"--junit", ""}}, history));
  EXPECT_NO_THROW(check_apart_from_history({{"--output", history.string()}}, fs::path()));
  try {
    check_apart_from_history({{"--junit", history.string()}}, history);
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--junit " + history.string() + " is the history database", 0), 0u) << e.what();
  }
}

TEST(RunResults, AnOutputThatCannotBeWrittenIsSaidBeforeTheRun) {
  TempDir tmp;
  EXPECT_EQ(why_not_writable((tmp.path() / "results.json").string()), "");
  EXPECT_EQ(why_not_writable((tmp.path() / "new" / "dir" / "results.json").string()), "");
  EXPECT_NE(why_not_writable(tmp.path().string()).find("is a directory"), std::string::npos);
  EXPECT_NE(why_not_writable("").find("empty"), std::string::npos);
  std::ofstream(tmp.path() / "file") << "x";
  EXPECT_NE(why_not_writable((tmp.path() / "file" / "results.json").string()).find("is not a directory"), std::string::npos);
  EXPECT_FALSE(fs::exists(tmp.path() / "new")) << "the check made directories";
  if (geteuid() != 0) {  // root writes anywhere
    fs::create_directories(tmp.path() / "locked");
    chmod((tmp.path() / "locked").c_str(), 0500);
    EXPECT_NE(why_not_writable((tmp.path() / "locked" / "r.json").string()).find("cannot create a file"), std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// A run on lavapipe, through its worker process (no Vulkan in this process: the worker is
// forked, and this test binary's process must not have a device of its own for it)

TEST(RunSession, TwoFunctionsRunTwiceEachThroughTheWorker) {
  ASSERT_FALSE(Context::shared_exists()) << "this process has a device: run this test alone (ctest does)";
  const std::vector<const FunctionUnderTest*> selected{&function("D_GGX"), &function("F_Schlick")};
  SessionOptions options;
  options.max_samples = 4096;
  options.derived_samples = 256;
  options.repeat = 2;
  std::vector<std::string> seen;
  std::vector<size_t> started;
  int devices = 0, worker_started = 0;
  SessionCallbacks callbacks;
  callbacks.worker_started = [&] { ++worker_started; };
  callbacks.device_made = [&](const SessionResult& run) {
    ++devices;
    EXPECT_FALSE(run.device.driver_id.empty());
    EXPECT_TRUE(run.results.empty()) << "the device is told before any result";
  };
  callbacks.started = [&](size_t i) { started.push_back(i); };
  callbacks.result = [&](const FunctionResult& r) { seen.push_back(r.id); };
  callbacks.notice = [](const std::string& line) { ADD_FAILURE() << "a worker was lost: " << line; };
  const SessionResult run = run_session(selected, compiler(), options, callbacks);
  EXPECT_EQ(worker_started, 1);
  EXPECT_EQ(devices, 1);
  EXPECT_EQ(started, (std::vector<size_t>{0, 0, 1, 1}));
  EXPECT_EQ(seen, (std::vector<std::string>{"D_GGX", "D_GGX", "F_Schlick", "F_Schlick"}));
  EXPECT_EQ(run.validation_on, validation_layer_installed()) << "the validation layer stays on in tests where installed";
  ASSERT_EQ(run.results.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(run.results[i].first, selected[i]);
    EXPECT_EQ(run.results[i].second.verdict, Verdict::pass) << run.results[i].second.report(*selected[i]);
    EXPECT_LE(run.results[i].second.samples, 4096u) << "max_samples reached the worker";
    ASSERT_EQ(run.repeats[i].size(), 2u);
  }
  EXPECT_TRUE(run.flaky.empty());
  EXPECT_EQ(run.bad, 0);
  EXPECT_GT(run.startup.first_result, run.startup.at_device);
  EXPECT_GT(run.startup.at_device, 0);
  const std::string line = startup_breakdown(run, 0, 0);
  EXPECT_NE(line.find("the first function (D_GGX)"), std::string::npos) << line;
  if (run.validation_on) {
    EXPECT_NE(line.find("(validation layer on)"), std::string::npos) << line;
  }
}

}  // namespace
}  // namespace sc::testing
