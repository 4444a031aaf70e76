// One run of the suite, as `shaderconf run`, `gate` and `baseline update` do it: the functions
// a filter selects (the registered ones and those declared from the library's code), each run
// `repeat` times in a worker process that makes the device (harness/run/worker_process.h), the
// worst of the repeats kept, a verdict that differs between them flaky, and a function whose
// worker was lost (past its time limit, a crash) listed as not run with why. The run prints
// nothing: what it judges is handed, result by result, to the caller's callbacks (the tool
// prints its table from them). What the results document and the JUnit make of a run is the
// report's (harness/report/run_results.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/core/device_info.h"
#include "harness/registry/derived_declarations.h"
#include "harness/registry/registry.h"
#include "harness/run/derived_judge.h"

namespace sc {

// Seconds since this process started (its kernel start time, to one clock tick), on a clock
// that a process forked after the first call goes on with: a worker's stages are told in the
// run's time.
double seconds_since_start();

// The functions of a library no declaration of the suite covers, declared from their
// signatures (harness/registry/derived_declarations.h), with the registry a filter selects
// them from. Made once per library root and kept for the process: results point at them, and
// the gate's affected functions and its run share one making (it reads the whole index).
struct CodeDeclared {
  DerivedDeclarations made;
  Registry registry;
};
const CodeDeclared& code_declared(const Compiler& compiler);
// What a run selects from: the above, or none where the run derives nothing (derived_samples 0).
const CodeDeclared& code_declared_for_run(const Compiler& compiler, size_t derived_samples);

// The filter's patterns must each select something (see `shaderconf list`): from the
// registered functions, or from `also` (the functions declared from the library's code).
// Only commas is no pattern at all; either is an sc::Error.
void check_filter(const std::string& filter, const Compiler& library, const Registry* also = nullptr);

// The functions a run judges, in the registry's order then the code-declared ones': those
// `filter` matches, and of them only `only_ids` where `only` (gate --since). Checks the filter.
std::vector<const FunctionUnderTest*> select_functions(const std::string& filter, const Compiler& library, const Registry& code,
                                                       bool only = false, const std::vector<std::string>& only_ids = {});
// `run --inputs` judges one function on one sample: the one `selected` holds, which must have
// inputs (not a scene); else an sc::Error that says why.
const FunctionUnderTest& the_one_function(const std::vector<const FunctionUnderTest*>& selected,
                                          const std::string& filter);

struct SessionOptions {
  std::string device;      // ContextOptions::device
  bool validation = true;  // ContextOptions::validation
  size_t max_samples = 0;
  size_t derived_samples = kDerivedSamples;
  std::vector<float> input_values;  // one sample of the one function (run --inputs)
  // The differential judge (SuiteOptions::against): a library extracted at a revision.
  std::filesystem::path against_root;
  std::string against_rev;
  std::vector<std::filesystem::path> include_dirs;  // for the library at that revision
  int repeat = 1;
  bool all_samples = false;  // SuiteOptions::all_samples
};

// Where the start-up goes (issue 17), in seconds since the process started: the Vulkan
// instance and device made, the first function's work ahead done (in the worker, beside the
// device), the first result.
struct Startup {
  double at_device = 0, at_prepared = 0, first_result = 0;
};

// What one run judged: per selected function its worst result, every repeat, and the flaky.
struct SessionResult {
  DeviceInfo device;           // as the worker process made it (the parent has no device)
  bool validation_on = false;  // the validation layer loaded there
  std::vector<std::pair<const FunctionUnderTest*, FunctionResult>> results;
  std::vector<std::vector<FunctionResult>> repeats;  // beside results, in the order they were run
  std::vector<std::string> flaky;
  int repeat = 1;
  int bad = 0;      // functions that did not pass, or are flaky
  int missing = 0;  // declared, but the library does not define them (not a failure)
  int skipped = 0;  // a built-in of a stage the kernels lack, or no port and not derivable (not a failure)
  Startup startup;
};

// The worst of repeated results of one function: error, then fail, then pass; among equals the
// larger max error (the order sc::merge_repeats merges their records in).
size_t worst_of(const std::vector<FunctionResult>& reps);
// Adds function f's runs to `run`: its worst result, flaky where the verdicts differ, counted.
void settle(SessionResult& run, const FunctionUnderTest& f, std::vector<FunctionResult> reps);
// The result of a function that could not run at all, or whose run was lost: an error with why.
FunctionResult not_run(const FunctionUnderTest& f, const Compiler& library, const DeviceInfo& device, const std::string& why);

// What the caller is told as the run goes; each may be empty.
struct SessionCallbacks {
  std::function<void()> worker_started;  // once, the first worker started: beside its device's making
  std::function<void(const SessionResult&)> device_made;  // the first device: run.device set
  std::function<void(size_t index)> started;               // function `index` of the selection begins a run
  std::function<void(const FunctionResult&)> result;      // every run's result, as it comes
  // A worker lost or killed, and whether the run goes on: one line, for standard error.
  std::function<void(const std::string&)> notice;
};

// Runs every selected function `repeat` times. The device work is done in worker processes;
// this one never touches Vulkan. A function that passes its time limit (the worker says so,
// or stays silent for twice the limit) or crashes the worker is that function's `error`: the
// worker is killed with every thread of its device, and a new one goes on at the next
// function; one that cannot make the device then leaves the rest not run. The first device
// that cannot be made ends the run: its sc::Error (or std::runtime_error) is thrown.
SessionResult run_session(const std::vector<const FunctionUnderTest*>& selected, Compiler& compiler,
                          const SessionOptions& options, const SessionCallbacks& callbacks = {});

// One line: the start-up as consecutive stages (the device and the first function's work
// ahead side by side), then what the first function did after both; "" for a run of nothing.
// `at_run`: the caller's options parsed, `at_library`: its library opened and its functions
// selected (seconds_since_start).
std::string startup_breakdown(const SessionResult& run, double at_run, double at_library);

}  // namespace sc
