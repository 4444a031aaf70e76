// What the subcommands share: the run options, the checks of option values, where things are
// by default, reading JSON, and the results, baseline and affected functions several of them
// work from (tools/commands.h).
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

#include "harness/compile/compiler.h"
#include "harness/core/checkout.h"
#include "harness/core/error.h"
#include "harness/registry/derived_declarations.h"
#include "harness/registry/registry.h"
#include "harness/report/affected.h"
#include "harness/report/gate.h"
#include "harness/report/run_results.h"
#include "harness/report/schema.h"
#include "tools/commands.h"

namespace sc::tool {

namespace fs = std::filesystem;
using nlohmann::json;

CLI::Validator count_from(uint64_t min, uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& s) -> std::string {
        const std::string why = "'" + s + "' is not a count: give a whole number from " + std::to_string(min) +
                                " to " + std::to_string(max);
        if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos) return why;
        errno = 0;
        const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
        return errno == ERANGE || v < min || v > max ? why : std::string();
      },
      min ? "N>0" : "N>=0", "COUNT");
}

CLI::Validator positive_count(uint64_t max) { return count_from(1, max); }

CLI::Validator non_empty() {
  return CLI::Validator(
      [](std::string& s) { return s.empty() ? std::string("an empty value: leave the option out for the default") : std::string(); },
      "", "NONEMPTY");
}

CLI::Validator writable_output() {
  return CLI::Validator([](std::string& s) { return why_not_writable(s); }, "", "WRITABLE");
}

void add_include_dir_option(CLI::App* cmd, std::vector<std::string>& dirs) {
  cmd->add_option("--include-dir", dirs,
                  "include directory searched after the library root, for #include \"x\" and <x> (repeatable; default: "
                  "SHADERCONF_INCLUDE_PATH)")
      ->allow_extra_args(false)  // one directory per --include-dir: what follows is not swallowed
      ->check(non_empty())
      ->check(CLI::ExistingDirectory);
}

std::vector<std::filesystem::path> as_paths(const std::vector<std::string>& dirs) {
  return {dirs.begin(), dirs.end()};
}

namespace {
// One choice for the process: one subcommand runs, and its --color says it.
ColorChoice color_choice = ColorChoice::automatic;
}  // namespace

void add_color_option(CLI::App* cmd) {
  cmd->add_option_function<std::string>(
         "--color",
         [](const std::string& v) {
           if (const auto c = color_choice_named(v)) color_choice = *c;
         },
         "colour the verdicts: never, always, or auto (the default: where standard output is a terminal, "
         "NO_COLOR is unset or empty and TERM is not dumb)")
      ->check(CLI::IsMember({"never", "always", "auto"}));
}

const TerminalStyle& terminal_style() {
  // Decided when first asked, after the command line is parsed.
  static const TerminalStyle style{color_wanted(color_choice, isatty(STDOUT_FILENO) == 1)};
  return style;
}

void add_run_options(CLI::App* cmd, RunOptions& o) {
  add_color_option(cmd);
  cmd->add_option("--library-root", o.library_root,
                  "root of the library to judge (default: SHADERCONF_LIBRARY_ROOT, then the glsl/ of the checkout you stand in)")
      ->check(non_empty());
  add_include_dir_option(cmd, o.include_dirs);
  cmd->add_option("--device", o.device, "Vulkan device: name substring or index (default: SHADERCONF_DEVICE, then lavapipe)")
      ->check(non_empty());
  cmd->add_option("--filter", o.filter, "comma-separated globs over function names and files, e.g. 'D_*,common/brdf.glsl'")
      ->check(non_empty());
  cmd->add_option("--max-samples", o.max_samples, "judge N samples of each domain, spread evenly over it (quick runs; N >= 1)")
      ->check(positive_count(uint64_t(std::numeric_limits<int64_t>::max())));
  cmd->add_flag("--all-samples", o.all_samples,
                "judge every point each domain declares, not the sample rule's thinned grid (docs/judging.md); "
                "for the full histograms of a nightly run");
  cmd->add_option("--derived-samples", o.derived_samples,
                  "judge N samples of each function, spread evenly, by the sets derived from its own code as well "
                  "(0: not at all)")
      ->check(count_from(0, uint64_t(std::numeric_limits<int64_t>::max())));
  cmd->add_option("--against", o.against,
                  "also judge each function's GPU values against the sets derived from its code at this git revision "
                  "(where the branch left it): within the rules of the old code, or a change of its maths")
      ->check(non_empty());
  cmd->add_flag("--no-validation", [&o](int64_t) { o.validation = false; }, "do not load the validation layer");
  cmd->add_flag("--timings", o.timings,
                "print where the time to the first result went (process, library, Vulkan, the first function's stages)");
  cmd->add_option("--junit", o.junit, "also write JUnit XML, one testcase per function")->check(writable_output());
  cmd->add_option("--history", o.history,
                  "record the run in this history database (default: SHADERCONF_HISTORY; none: not recorded; 'off': none)")
      ->check(non_empty());
  cmd->add_option("--branch", o.branch,
                  "the branch the history records the run under (default: the CI's, GITHUB_HEAD_REF/GITHUB_REF_NAME or "
                  "CI_MERGE_REQUEST_SOURCE_BRANCH_NAME/CI_COMMIT_REF_NAME, else git's)")
      ->check(non_empty());
  cmd->add_option("--repeat", o.repeat, "run each function N times; a verdict that differs is reported as flaky")
      ->check(positive_count(1000));
}

std::filesystem::path checkout_dir() { return current_checkout(); }
// None: a run is recorded only where a history is asked for (--history, SHADERCONF_HISTORY,
// as CI does), so ad-hoc runs of a developer's edits do not become the dashboard's latest.
std::filesystem::path default_history() { return {}; }
void no_history_named() {
  throw Error("no history named: give --history PATH (or set SHADERCONF_HISTORY)");
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error("cannot read " + path.string() + ": it is a directory");
  std::ifstream in(path);
  if (!in) throw Error("cannot read " + path.string() + ": " + std::strerror(errno));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path.string() + " is not JSON: " + e.what());
  }
}

// The baseline of the results' driver. Its name comes from the results file, so it is
// checked to be a plain file name in the baseline directory: driver_key() gives only
// [A-Za-z0-9_]+, and this refuses anything else (a "../../escaped" driver_id would otherwise
// have written outside it). A --baseline FILE.json is the user's choice and used as given.
fs::path baseline_file(const std::string& option, const json& results) {
  fs::path p = option.empty() ? checkout_dir() / "golden" / "baseline" : fs::path(option);
  if (p.extension() == ".json") return p;
  const std::string key = driver_key(results);
  const fs::path name = key + ".json";
  if (key.empty() || key.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") !=
                         std::string::npos || name.has_parent_path() || name != name.filename())
    throw Error("driver key " + json(key).dump(-1, ' ', false, json::error_handler_t::replace) + " cannot name a file in the baseline directory " + p.string());
  return p / name;
}

// The functions affected by `paths` or by the changes since `since`, printed with the reasons.
Affected affected_of(const std::string& since, const std::vector<std::string>& paths, const std::string& library_root,
                     const std::vector<std::string>& include_dirs, bool print_reasons, bool committed_only) {
  const Compiler compiler(library_root, {}, as_paths(include_dirs));
  std::vector<ChangedPath> changed = since.empty() ? classify_paths(paths, compiler.library_root())
                                                   : changed_since(since, compiler.library_root(), committed_only);
  // The functions declared from their code too: a change to a function with no port is judged
  // by its derived sets, so it must be affected like any other. Declared once per library for
  // the process: the gate's run after this selects from the same (code_declared).
  const DerivedDeclarations& from_code = code_declared(compiler).made;
  std::vector<const FunctionUnderTest*> all;
  for (const auto& f : Registry::global().functions()) all.push_back(&f);
  for (const auto& f : from_code.functions) all.push_back(&f);
  Affected a = affected_by(include_graph(compiler, all), changed);
  if (print_reasons) {
    std::printf("changed%s (%zu paths, library %s):\n", since.empty() ? "" : (" since " + since).c_str(), changed.size(),
                compiler.library_root().c_str());
    for (const auto& r : a.reasons) std::printf("  %s\n", r.c_str());
  }
  return a;
}

// Results: the given file, or a fresh run (which prints its table and records its history).
int results_of(const std::vector<std::string>& files, RunOptions& run, json* doc) {
  if (!files.empty()) {
    *doc = read_results_file(files.front());
    return 0;
  }
  const int rc = run_suite(run, doc);
  return rc == 2 ? 2 : 0;  // a failing function is the gate's to judge; a usage error is not
}

}  // namespace sc::tool
