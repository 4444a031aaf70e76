// shaderconf run: every selected function under test judged on one device (harness/run/run_session.h),
// the table printed as it goes, then the results file and JUnit (harness/report/run_results.h)
// and the history. Also the fresh run of `gate` and `baseline update` (run_suite).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/history.h"
#include "harness/registry/placement.h"
#include "harness/report/run_results.h"
#include "harness/run/run_session.h"
#include "harness/vulkan/time_limit.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

using nlohmann::json;

std::string compact(uint64_t x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", double(x));
  return x < 100000 ? std::to_string(x) : buf;
}

// The function and file columns: as wide as the longest id and file of the run (set before
// the first row, from the selected functions), so that a long name keeps its row in line.
int id_width = 16, file_width = 20;

// Columns: the distance from the reference (max, p99.9), the allowed set's width (median and
// p99, in ULP), how much of it the driver used (p99, percent of the way to the edge), the
// failures of the spec judge, the strict judge's verdict, the derived reference's (`code`:
// the GPU against the sets derived from the code; "port!" where the port's own value lies
// outside them, the code and its port computing different maths; "n/d" not derivable), and
// the overall verdict.
void print_header() {
  std::printf("%-*s %-*s %8s %8s %7s %13s %6s %8s %-7s %-7s %-7s %6s\n", id_width, "function", file_width, "file", "samples",
              "max ULP", "p99.9", "width p50/99", "used", "failed", "strict", "code", "verdict", "time");
}

const char* code_column(const FunctionResult& r) {
  if (r.derived.port == Verdict::fail) return "port!";
  if (r.derived.verdict == Verdict::skipped) return r.derived.note.rfind("not derivable", 0) == 0 ? "n/d" : "skipped";
  return to_string(r.derived.verdict);
}

// `tty`: standard error shows the function running, whose line the row clears first.
void print_row(const FunctionResult& r, bool tty) {
  if (tty) std::fprintf(stderr, "\033[K");
  // A function with no port: its statistics are the derived judge's (the reference the code
  // in double, the widths the derived sets').
  const auto& j = r.spec_verdict || !r.derived.verdict ? r.judgement : r.derived.gpu;
  const std::string width = compact(j.width.percentile(0.5)) + "/" + compact(j.width.percentile(0.99));
  const std::string used = std::to_string(j.usage.percentile(0.99)) + "%";
  // The verdict columns coloured (terminal_style), padded outside the colour.
  const TerminalStyle& style = terminal_style();
  std::printf("%-*s %-*s %8llu %8s %7s %13s %6s %8llu %s %s %s %5.2fs\n", id_width, r.id.c_str(), file_width,
              r.file.c_str(), (unsigned long long)r.samples, compact(j.stats.max_ulp()).c_str(),
              compact(j.stats.percentile(0.999)).c_str(), width.c_str(), used.c_str(), (unsigned long long)j.failed,
              style.verdict(to_string(r.strict_verdict), 7).c_str(), style.verdict(code_column(r), 7).c_str(),
              style.verdict(to_string(r.verdict), 7).c_str(), r.wall_s);
  std::fflush(stdout);
}

void print_summary(const SessionResult& run, const RunInfo& info) {
  const TerminalStyle& style = terminal_style();
  for (const auto& [f, r] : run.results)
    if (!r.passed() && !r.not_judged()) std::printf("\n%s %s\n", style.verdict("FAILED").c_str(), r.report(*f).c_str());
  for (const auto& [f, r] : run.results)
    if (r.verdict == Verdict::missing) std::printf("%s %s: %s\n", style.verdict("MISSING").c_str(), r.id.c_str(), r.error.c_str());
  for (const auto& [f, r] : run.results)
    if (r.verdict == Verdict::skipped) std::printf("%s %s: %s\n", style.verdict("SKIPPED").c_str(), r.id.c_str(), r.error.c_str());
  for (const auto& id : run.flaky)
    std::printf("\n%s %s: its verdict differs between %d identical runs (never counted as a pass)\n",
                style.verdict("FLAKY").c_str(), id.c_str(), run.repeat);
  if (!run.results.empty() && run.results.front().second.strict_verdict == Verdict::skipped)
    std::printf("\nstrict judge skipped: %s\n", run.results.front().second.strict_note.c_str());
  const size_t passed = run.results.size() - size_t(run.bad + run.missing + run.skipped);
  std::string line = count_of(run.results.size(), "function") + ", " + std::to_string(passed) + " passed, " +
                     std::to_string(run.bad) + " not";
  if (run.missing) line += ", " + std::to_string(run.missing) + " missing from the library";
  if (run.skipped) line += ", " + std::to_string(run.skipped) + " skipped (another stage, or not derivable)";
  std::printf("\n%s; %.2f s (first result %.2f s after start)\n", line.c_str(), info.wall_s, info.startup_s);
}

// The history is a record, not the result: a database that cannot be written is reported and
// the run's status stands.
void record_in_history(const json& doc, const RunOptions& o) {
  const auto history = history_path(o.history, default_history());
  if (history.empty()) return;
  try {
    std::printf("history: %s (run %lld)\n", history.c_str(), record_run(doc, history, o.branch));
  } catch (const Error& e) {
    std::fprintf(stderr, "shaderconf: not recorded in the history: %s\n", e.what());
  }
}

}  // namespace

int run_suite(const RunOptions& o, json* doc_out) {
  const double at_run = seconds_since_start();
  // Everything a run is given, checked before anything runs: a usage error is exit 2 and one
  // line, never a run that judges something else than what was asked. The filter is checked
  // once the library is open (select_functions): a pattern may name a code-declared function.
  time_limit_seconds();  // SHADERCONF_TIMEOUT_S: the kernel's own rule, checked before the run
  check_apart_from_history({{"--output", o.output}, {"--junit", o.junit}}, history_path(o.history, default_history()));
  const auto t0 = std::chrono::steady_clock::now();
  RunInfo info;
  info.started = iso_time_now();
  Compiler compiler(o.library_root, {}, as_paths(o.include_dirs));
  info.library_root = compiler.library_root().string();
  SessionOptions session{o.device, o.validation, o.max_samples, o.derived_samples, {}, {}, {}, as_paths(o.include_dirs), o.repeat};
  session.all_samples = o.all_samples;
  // run --against REV: REV's library, extracted for the run (removed at its end).
  std::optional<RevisionTree> revision;
  if (!o.against.empty()) {
    revision.emplace(o.against, compiler.library_root());
    session.against_root = revision->library_root();
    session.against_rev = o.against + " (" + revision->commit().substr(0, 12) + ")";
  }
  const CodeDeclared& code = code_declared_for_run(compiler, o.derived_samples);
  const RunSelection selection{o.filter, select_functions(o.filter, compiler, code.registry, o.only, o.only_ids), o.max_samples,
                               o.inputs, o.only};
  const auto& selected = selection.functions;
  if (selected.empty()) {
    std::fprintf(stderr, "shaderconf: no function matches '%s' (see `shaderconf list`)\n", o.filter.c_str());
    return 2;
  }
  // One input of one function: the command a report gives to reproduce a value.
  if (!o.inputs.empty()) session.input_values = inputs_from_text(o.inputs, the_one_function(selected, o.filter).input_names());
  const double at_library = seconds_since_start();
  for (const auto* f : selected) {
    id_width = std::max(id_width, int(f->name().size()));
    file_width = std::max(file_width, int(placed_file(*f, compiler).size()));
  }
  const bool tty = isatty(fileno(stderr));
  // The commit is only written at the end: git is asked once the first result is printed, at
  // the lowest priority (GitInfoAhead). Asked while the worker made the Vulkan instance, even
  // at nice 19, its shell and git processes put the first result 10-15 ms later: on this
  // machine's two cores, anything running beside the instance's making slows it.
  std::optional<GitInfoAhead> git_ahead;
  SessionCallbacks print;
  print.device_made = [&](const SessionResult& run) {
    const DeviceInfo& d = run.device;
    std::printf("shaderconf run: %s on %s (%s), library %s%s\n", count_of(selected.size(), "function").c_str(), d.name.c_str(),
                (d.driver_name + " " + d.driver_info).c_str(), info.library_root.c_str(),
                run.repeat > 1 ? (", each run " + std::to_string(run.repeat) + " times").c_str() : "");
    print_header();
    std::fflush(stdout);  // where stdout is a pipe (CI), the run is seen to have begun
  };
  print.started = [&](size_t i) {
    if (tty) std::fprintf(stderr, "[%zu/%zu] %s ...\r", i + 1, selected.size(), selected[i]->name().c_str());
  };
  print.result = [&](const FunctionResult& r) {
    print_row(r, tty);
    if (!git_ahead) git_ahead.emplace(compiler.library_root());
  };
  print.notice = [](const std::string& line) { std::fprintf(stderr, "shaderconf: %s\n", line.c_str()); };
  SessionResult run = run_session(selected, compiler, session, print);
  info.startup_s = run.startup.first_result;
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_summary(run, info);
  if (o.timings) std::printf("%s\n", startup_breakdown(run, at_run, at_library).c_str());
  const Coverage coverage = coverage_of_run(compiler.library_index(), code.made, run.results);
  std::printf("%s\n", coverage.summary().c_str());
  // Moved, not copied: a result carries its judges' histograms, and copying the suite's cost
  // 140 ms of fresh pages, more than half of what the run took after its last function.
  const RunRecord record{info, run.device, std::move(run.results), std::move(run.repeats), run.flaky, run.repeat};
  const GitInfo git = git_ahead ? git_ahead->get() : git_info(compiler.library_root());
  json doc = results_of_run(record, selection, git, &coverage);
  if (!o.output.empty()) {
    write_file_atomically(o.output, doc.dump(2) + "\n");
    std::printf("results: %s\n", o.output.c_str());
  }
  if (!o.junit.empty()) {
    write_file_atomically(o.junit, junit_of_run(record, doc, selection, compiler, git));
    std::printf("junit: %s\n", o.junit.c_str());
  }
  // One given input is a probe, not a run of the suite: the dashboard's latest would show a
  // function judged on one sample.
  if (o.inputs.empty()) record_in_history(doc, o);
  else if (!history_path(o.history, default_history()).empty()) std::printf("history: not recorded (a run of --inputs)\n");
  if (doc_out) *doc_out = std::move(doc);
  return run.bad ? 1 : 0;
}

Command add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "run every function under test, print the table, write the results file");
  cmd->add_option("--output,-o", o->output, "results file (JSON)")->check(writable_output());
  // Only on `run`: a gate or a baseline of one sample would compare nothing that matters.
  cmd->add_option("--inputs", o->inputs,
                  "judge one sample of the one function --filter selects: NAME=VALUE,... (or the values in the "
                  "order of `shaderconf list --inputs`), each a float's bits in hex (0x3f000000) or a number; what a "
                  "report's \"reproduce\" command gives")
      ->check(non_empty());
  add_run_options(cmd, *o);
  return {cmd, [o] { return run_suite(*o, nullptr); }};
}

}  // namespace sc::tool
