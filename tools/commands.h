// The subcommands beyond `run`, each in its own file (gate.cpp: gate, baseline, affected;
// history.cpp: history; dashboard.cpp: dashboard). Their logic lives in harness/ (gate,
// affected, history, dashboard, junit), where the tests reach it; these files only parse
// options, read and write files and print.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sc::tool {

// Options of one suite run, shared by `run`, `gate` and `baseline update`.
struct RunOptions {
  std::string output, library_root, device, filter, junit, history;
  std::vector<std::string> include_dirs;  // --include-dir, searched after the library root
  size_t max_samples = 0;
  bool validation = true;
  int repeat = 1;
  // Set by the caller when the selection is not the user's filter (gate --since).
  std::vector<std::string> only_ids;
  bool only = false;
};
void add_run_options(CLI::App* cmd, RunOptions& o);
// A count on the command line: digits only (CLI11 would wrap "-1" around to 2^64 - 1), at
// least 1 (0 would judge nothing, and pass), at most `max`.
CLI::Validator positive_count(uint64_t max);

// Refuses an option given with an empty value ("--library-root ''", an unset shell variable):
// a mistake, not a request for the default, which is the option left out.
CLI::Validator non_empty();

// Runs the suite, prints the table, writes --output and --junit, records the run in the
// history. *doc receives the results document. Returns the exit status of `run`.
int run_suite(const RunOptions& o, nlohmann::json* doc);

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

std::vector<Command> add_gate_commands(CLI::App& app);       // gate, baseline update, affected, drivers
std::vector<Command> add_history_commands(CLI::App& app);    // history import, history list
std::vector<Command> add_dashboard_commands(CLI::App& app);  // dashboard
std::vector<Command> add_mutate_commands(CLI::App& app);     // mutate (tools/mutate.cpp)

// Where things are by default: the source tree's golden/ and the build tree's history.
std::filesystem::path source_dir();
std::filesystem::path default_history();
nlohmann::json read_json_file(const std::filesystem::path& path);
// --include-dir DIR (repeatable): include directories searched after the library root
// (harness/includes.h); none given: SHADERCONF_INCLUDE_PATH.
void add_include_dir_option(CLI::App* cmd, std::vector<std::string>& dirs);
std::vector<std::filesystem::path> as_paths(const std::vector<std::string>& dirs);

}  // namespace sc::tool
