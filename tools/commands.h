// The subcommands of `shaderconf`, one file each (tools/<subcommand>.cpp), and what they share
// (tools/options.cpp). Their logic lives in harness/ (the run session, gate, affected, history,
// dashboard, the results and JUnit of a run), where the tests reach it; these files only parse
// options, read and write files and print. tools/main.cpp parses the command line and turns every error into exit 2.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/report/gate.h"
#include "harness/report/terminal.h"
#include "harness/run/derived_judge.h"
#include "harness/run/run_session.h"

namespace sc {
struct Affected;  // harness/report/affected.h
class Registry;  // harness/registry/registry.h
class Compiler;  // harness/compile/compiler.h
}  // namespace sc

namespace sc::tool {

// Options of one suite run, shared by `run`, `gate` and `baseline update`.
struct RunOptions {
  std::string output, library_root, device, filter, junit, history;
  std::string branch;  // --branch: recorded with the run in the history (default: the CI's, else git's)
  std::vector<std::string> include_dirs;  // --include-dir, searched after the library root
  size_t max_samples = 0;
  bool all_samples = false;  // --all-samples: every declared point, not the sample rule's
  // Samples of each function judged by the derived reference as well (harness/run/derived_judge.h).
  size_t derived_samples = kDerivedSamples;
  bool validation = true;
  bool timings = false;  // --timings: where the start-up went
  int repeat = 1;
  // run --against REV (and gate --since REV): each function's GPU values are held against
  // the sets derived from REV's version of its code as well (the differential judge).
  std::string against;
  std::string against_root;  // set by run_suite: REV's library, extracted
  // Set by the caller when the selection is not the user's filter (gate --since).
  std::vector<std::string> only_ids;
  bool only = false;
  // run --inputs: one sample of the one selected function, judged alone (what a report's
  // "reproduce" command gives); parsed by run_suite into input_values.
  std::string inputs;
  std::vector<float> input_values;
};
void add_run_options(CLI::App* cmd, RunOptions& o);

// --color=never|always|auto on a subcommand that prints verdicts (harness/report/terminal.h),
// and the style the choice gives the terminal. The documents written are never styled.
void add_color_option(CLI::App* cmd);
const TerminalStyle& terminal_style();
// A count on the command line: digits only (CLI11 would wrap "-1" around to 2^64 - 1), at
// least 1 (0 would judge nothing, and pass), at most `max`.
CLI::Validator positive_count(uint64_t max);
CLI::Validator count_from(uint64_t min, uint64_t max);  // the same from `min` (0: none is a choice)

// Refuses an option given with an empty value ("--library-root ''", an unset shell variable):
// a mistake, not a request for the default, which is the option left out.
CLI::Validator non_empty();

// An output file (--output, --junit) checked before any work: not empty, not a directory nor
// another non-regular file, and its directory takes a new file (or, where it does not exist
// yet, the nearest directory above it takes new directories). Else a run would do all its
// work and lose it at the end.
CLI::Validator writable_output();

// Runs the suite, prints the table, writes --output and --junit, records the run in the
// history. *doc receives the results document. Returns the exit status of `run`.
int run_suite(const RunOptions& o, nlohmann::json* doc);

// Options of `gate` (tools/gate.cpp), which `ci` (tools/ci.cpp) fills in for the same work.
struct GateOptions {
  RunOptions run;
  std::vector<std::string> files;
  // No default URL: a relative one breaks in a comment on a code host (GateReport::markdown).
  std::string baseline, markdown, dashboard_url, since;
  bool untested = false;  // --untested: fail on a library function added without a test
  // Set by `ci`: --since counts committed changes only (changed_since's committed_only), and
  // these functions are selected beside the affected ones (a change of the baseline), with why.
  bool committed_only = false;
  std::vector<std::string> also_ids, also_reasons;
};
// What the gate found: the report, the results it judged (a fresh run's, or the given file's
// restricted to the selection) and the functions --since selected.
struct GateOutcome {
  GateReport report;
  nlohmann::json results;
  std::vector<std::string> selected;
};
// The gate's work short of its outputs (the table, --markdown, --junit): 0 with *out filled,
// or the exit status of a run that could not be judged (2). Prints what it selects and runs.
int gate_results(GateOptions& o, GateOutcome* out);

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_run_command(CLI::App& app);                    // run
Command add_list_command(CLI::App& app);                   // list
Command add_devices_command(CLI::App& app);                // devices
Command add_gate_command(CLI::App& app);                   // gate
Command add_baseline_command(CLI::App& app);               // baseline update
Command add_affected_command(CLI::App& app);               // affected
Command add_drivers_command(CLI::App& app);                // drivers
std::vector<Command> add_history_commands(CLI::App& app);  // history import, history list
Command add_dashboard_command(CLI::App& app);              // dashboard
Command add_mutate_command(CLI::App& app);                 // mutate
Command add_coverage_command(CLI::App& app);               // coverage
Command add_ci_command(CLI::App& app);                     // ci
Command add_watch_command(CLI::App& app);                  // watch

// The filter's patterns must each select something (harness/run/run_session.h).
using sc::check_filter;
// The functions of the library that no declaration covers, declared from their code (none
// where the run derives nothing, --derived-samples 0); made once per library root and process
// (harness/run/run_session.h), so that the gate's affected functions and its run share them.
inline const Registry& code_declared_functions(const Compiler& compiler, const RunOptions& o) {
  return code_declared_for_run(compiler, o.derived_samples).registry;
}

// Shared by gate, baseline update and affected (tools/options.cpp).
// The baseline of the results' driver: --baseline FILE.json as given, else <dir>/<DRIVER>.json.
std::filesystem::path baseline_file(const std::string& option, const nlohmann::json& results);
// The functions affected by `paths` or by the changes since `since` (its commits alone where
// `committed_only`, harness/report/affected.h), printed with the reasons.
Affected affected_of(const std::string& since, const std::vector<std::string>& paths, const std::string& library_root,
                     const std::vector<std::string>& include_dirs, bool print_reasons, bool committed_only = false);
// Results: the given file, or a fresh run (which prints its table and records its history).
int results_of(const std::vector<std::string>& files, RunOptions& run, nlohmann::json* doc);

// Where things are by default: the checkout the user stands in (harness/core/checkout.h; `-C
// DIR` moves there first), its golden/; no history unless one is named.
std::filesystem::path checkout_dir();
std::filesystem::path default_history();
[[noreturn]] void no_history_named();
nlohmann::json read_json_file(const std::filesystem::path& path);
// --include-dir DIR (repeatable): include directories searched after the library root
// (harness/compile/includes.h); none given: SHADERCONF_INCLUDE_PATH.
void add_include_dir_option(CLI::App* cmd, std::vector<std::string>& dirs);
std::vector<std::filesystem::path> as_paths(const std::vector<std::string>& dirs);

}  // namespace sc::tool
