// shaderconf run: every selected function under test judged on one device, the table printed
// as it goes, then the results file, JUnit and the history. Also the fresh run of `gate` and
// `baseline update` (run_suite).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <future>
#include <map>
#include <memory>
#include <sstream>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/registry/registry.h"
#include "harness/report/affected.h"
#include "harness/report/coverage.h"
#include "harness/report/gate.h"
#include "harness/report/history.h"
#include "harness/report/junit.h"
#include "harness/report/results.h"
#include "harness/run/suite_runner.h"
#include "harness/vulkan/context.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Seconds since this process started (kernel start time; resolution one clock tick).
double seconds_since_process_start() {
  std::ifstream stat("/proc/self/stat");
  std::string s((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  for (int i = 3; i <= 22 && rest >> field; ++i) {
  }
  const double start = std::stod(field) / double(sysconf(_SC_CLK_TCK));
  timespec now{};
  clock_gettime(CLOCK_BOOTTIME, &now);
  return double(now.tv_sec) + double(now.tv_nsec) * 1e-9 - start;
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string compact(uint64_t x) {
  if (x < 100000) return std::to_string(x);
  return fmt("%.3g", double(x));
}

int id_width = 16;  // widened to the longest function id of the run

// Columns: the distance from the reference (max, p99.9), the allowed set's width (median and
// p99, in ULP), how much of it the driver used (p99, percent of the way to the edge), the
// failures of the spec judge, the strict judge's verdict, and the overall verdict.
void print_header() {
  std::printf("%-*s %-20s %8s %8s %7s %13s %6s %8s %-7s %-7s %6s\n", id_width, "function", "file", "samples",
              "max ULP", "p99.9", "width p50/99", "used", "failed", "strict", "verdict", "time");
}

void print_row(const FunctionResult& r) {
  const auto& j = r.judgement;
  const std::string width = compact(j.width.percentile(0.5)) + "/" + compact(j.width.percentile(0.99));
  const std::string used = std::to_string(j.usage.percentile(0.99)) + "%";
  std::printf("%-*s %-20s %8llu %8s %7s %13s %6s %8llu %-7s %-7s %5.2fs\n", id_width, r.id.c_str(), r.file.c_str(),
              (unsigned long long)r.samples, compact(j.stats.max_ulp()).c_str(),
              compact(j.stats.percentile(0.999)).c_str(), width.c_str(), used.c_str(),
              (unsigned long long)j.failed, to_string(r.strict_verdict), to_string(r.verdict), r.wall_s);
  std::fflush(stdout);
}

// The worst of repeated results of one function: error, then fail, then pass; among equals the
// larger max error (the same order as sc::merge_repeats, which merges their records).
size_t worst_of(const std::vector<FunctionResult>& reps) {
  auto rank = [](const FunctionResult& r) { return r.verdict == Verdict::pass ? 0 : r.verdict == Verdict::fail ? 1 : 2; };
  size_t w = 0;
  for (size_t k = 1; k < reps.size(); ++k)
    if (rank(reps[k]) > rank(reps[w]) ||
        (rank(reps[k]) == rank(reps[w]) && reps[k].judgement.stats.max_ulp() > reps[w].judgement.stats.max_ulp()))
      w = k;
  return w;
}

// Whether writing `a` could replace the file `b` (or `b` is `a`'s file): the same file now
// (hard or symbolic links), or the same path once relative parts and symbolic links of the
// directories are resolved (neither need exist yet).
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec)) return true;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return ca == cb || fs::absolute(a, ec).lexically_normal() == cb;
}

// Everything a run is given, checked before anything runs: a usage error is exit 2 and one
// line, never a run that judges something else than what was asked.
void check_run_options(const RunOptions& o) {
  time_limit_seconds();  // SHADERCONF_TIMEOUT_S: the kernel's own rule, checked before the run
  check_filter(o.filter);
  const fs::path history = history_path(o.history, default_history());
  if (history.empty()) return;
  // The results file written over the history would replace every recorded run with JSON
  // (and the next open refuse it); its -wal and -shm hold the latest runs.
  for (const auto& [what, out] : {std::pair{"--output", o.output}, std::pair{"--junit", o.junit}})
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      if (!out.empty() && same_file(out, history.string() + suffix))
        throw Error(std::string(what) + " " + out + " is the history database " + history.string() + suffix +
                        ": give another file for the results (or --history elsewhere)");
}

// What one run judged: per selected function its worst result, every repeat, and the flaky.
struct SuiteRun {
  RunInfo info;
  Context* ctx = nullptr;  // the device of the last function (a hung one is replaced)
  std::vector<std::pair<const FunctionUnderTest*, FunctionResult>> results;
  std::vector<std::vector<FunctionResult>> repeats;
  std::vector<std::string> flaky;
  int bad = 0;      // functions that did not pass, or are flaky
  int missing = 0;  // declared, but the library does not define them (not a failure)
  int skipped = 0;  // use a built-in of a stage the kernels lack (not a failure)
  int repeat = 1;
  // Where the start-up goes (issue 17), in seconds since the process started: the run's
  // options parsed and its functions selected, the library opened (root, shaderconf.json),
  // the Vulkan instance and device made (and the validation layer loaded), the first result.
  double at_run = 0, at_library = 0, at_device = 0;
  double at_prepared = 0;  // the first function's work ahead done (on this thread, beside the device's)
};

// One line: the start-up as consecutive stages (the device and the first function's work
// ahead side by side), then what the first function did after both.
std::string startup_breakdown(const SuiteRun& run) {
  char buf[640];
  const auto ms = [](double s) { return s * 1e3; };
  if (run.results.empty()) return "";
  const FunctionResult& f = run.results.front().second;
  const double both = std::max(run.at_device, run.at_prepared);
  std::snprintf(buf, sizeof buf,
                "start-up: %.0f ms to the first result: process and options %.0f ms, library %.0f ms, Vulkan instance "
                "and device %.0f ms%s, beside it the first function's work ahead %.0f ms (placement, domain, kernels, "
                "the judges' reference values and allowed sets), then the first function (%s) %.0f ms: set-up %.0f, "
                "dispatch %.0f, judge %.0f",
                ms(run.info.startup_s), ms(run.at_run), ms(run.at_library - run.at_run), ms(run.at_device - run.at_library),
                run.ctx && run.ctx->validation_enabled() ? " (validation layer on)" : "",
                ms(run.at_prepared - run.at_library), f.id.c_str(), ms(run.info.startup_s - both), ms(f.setup_s),
                ms(f.dispatch_s), ms(f.judge_s));
  return buf;
}

std::vector<const FunctionUnderTest*> selected_functions(const RunOptions& o) {
  std::vector<const FunctionUnderTest*> selected;
  for (const auto* f : Registry::global().match(o.filter))
    if (!o.only || std::find(o.only_ids.begin(), o.only_ids.end(), f->name()) != o.only_ids.end()) selected.push_back(f);
  return selected;
}

// The result of a function that could not run at all: listed with why.
FunctionResult not_run(const FunctionUnderTest& f, const DeviceInfo& device, const std::string& why) {
  FunctionResult r;
  r.id = f.name();
  r.function = f.function;
  r.file = f.file;
  r.device = device;
  r.verdict = Verdict::error;
  r.error = why;
  return r;
}

// Runs every selected function `repeat` times, printing a row per run. A hung dispatch loses
// its device to this process: the rest of the suite runs on a new one (the hung one keeps a
// core busy until the process ends; the runner's buffers belong to it and are abandoned).
SuiteRun run_functions(const std::vector<const FunctionUnderTest*>& selected, Compiler& compiler, const RunOptions& o) {
  SuiteRun run;
  run.repeat = std::max(1, o.repeat);
  SuiteOptions options;
  options.max_samples = o.max_samples;
  // The Vulkan instance and device take ~0.1 s, most of it the loader and the driver's and the
  // validation layer's libraries being loaded and initialised, on one core (issue 17). The
  // first function's work that needs no device (placement, domain, kernels, the judges'
  // reference values and allowed sets) is done meanwhile on this thread, the tables only until
  // the device is ready: F_Schlick's (three components, both judges) took 0.2-0.4 s, and
  // finishing them then made its first result later than preparing nothing.
  const ContextOptions context_options{o.device, o.validation};
  Context::prepare_environment(context_options);
  std::atomic<bool> device_ready{false};
  std::future<Context*> made = std::async(std::launch::async, [&] {
    struct Ready {  // set however the device's making ends, a throw included
      std::atomic<bool>& flag;
      ~Ready() { flag.store(true, std::memory_order_release); }
    } ready{device_ready};
    Context* ctx = &Context::shared(context_options);
    run.at_device = seconds_since_process_start();
    return ctx;
  });
  std::optional<PreparedRun> first;
  if (!selected.empty())
    first = SuiteRunner::prepare(*selected.front(), compiler, options,
                                 [&] { return !device_ready.load(std::memory_order_acquire); });
  run.at_prepared = seconds_since_process_start();
  run.ctx = made.get();  // a device that cannot be made throws here, as before
  run.info.library_root = compiler.library_root().string();
  auto runner = std::make_unique<SuiteRunner>(*run.ctx, compiler, options);

  const DeviceInfo& device = run.ctx->info();
  std::printf("shaderconf run: %zu functions on %s (%s), library %s%s\n", selected.size(), device.name.c_str(),
              (device.driver_name + " " + device.driver_info).c_str(), run.info.library_root.c_str(),
              run.repeat > 1 ? (", each run " + std::to_string(run.repeat) + " times").c_str() : "");
  for (const auto* f : selected) id_width = std::max(id_width, int(f->name().size()));
  print_header();
  const bool tty = isatty(fileno(stderr));
  std::string no_device;  // set when a hung device could not be replaced
  for (size_t i = 0; i < selected.size(); ++i) {
    const auto* f = selected[i];
    std::vector<FunctionResult> reps;
    if (!runner) {  // every function is still listed, with why it did not run
      reps.push_back(not_run(*f, run.ctx->info(), no_device));
      print_row(reps.back());
    }
    for (int k = 0; k < run.repeat && runner; ++k) {
      if (tty) std::fprintf(stderr, "[%zu/%zu] %s ...\r", i + 1, selected.size(), f->name().c_str());
      FunctionResult r = i == 0 && k == 0 && first ? runner->run(*std::move(first)) : runner->run(*f);
      if (i == 0 && k == 0) run.info.startup_s = seconds_since_process_start();
      if (tty) std::fprintf(stderr, "\033[K");
      for (const auto& m : run.ctx->take_validation_messages()) {
        r.verdict = Verdict::error;
        r.error += "validation layer: " + m + "\n";
      }
      print_row(r);
      reps.push_back(std::move(r));
      if (run.ctx->poisoned()) {
        std::fprintf(stderr, "shaderconf: %s timed out; the device is replaced for the rest of the run\n",
                     f->name().c_str());
        runner.reset();
        try {
          run.ctx = &Context::renew_shared();
          runner = std::make_unique<SuiteRunner>(*run.ctx, compiler, options);
        } catch (const Error& e) {
          no_device = std::string("not run: the device was replaced after ") + f->name() +
                      " timed out, and a new one could not be made: " + e.what();
        }
        break;  // no repeat of a function that hangs: its verdict is already "error"
      }
    }
    bool differs = false;
    for (const auto& r : reps) differs = differs || r.verdict != reps.front().verdict;
    if (differs) run.flaky.push_back(f->name());
    FunctionResult r = reps[worst_of(reps)];
    if (r.verdict == Verdict::missing) ++run.missing;
    else if (r.verdict == Verdict::skipped) ++run.skipped;
    else if (!r.passed() || differs) ++run.bad;
    run.results.emplace_back(f, std::move(r));
    run.repeats.push_back(std::move(reps));
  }
  return run;
}

void print_summary(const SuiteRun& run) {
  for (const auto& [f, r] : run.results)
    if (!r.passed() && !r.not_judged()) std::printf("\nFAILED %s\n", r.report(*f).c_str());
  for (const auto& [f, r] : run.results)
    if (r.verdict == Verdict::missing) std::printf("MISSING %s: %s\n", r.id.c_str(), r.error.c_str());
  for (const auto& [f, r] : run.results)
    if (r.verdict == Verdict::skipped) std::printf("SKIPPED %s: %s\n", r.id.c_str(), r.error.c_str());
  for (const auto& id : run.flaky)
    std::printf("\nFLAKY %s: its verdict differs between %d identical runs (never counted as a pass)\n", id.c_str(),
                run.repeat);
  if (!run.results.empty() && run.results.front().second.strict_verdict == Verdict::skipped)
    std::printf("\nstrict judge skipped: %s\n", run.results.front().second.strict_note.c_str());
  std::printf("\n%zu functions, %zu passed, %d not%s%s; %.2f s (first result %.2f s after start)\n", run.results.size(),
              run.results.size() - size_t(run.bad + run.missing + run.skipped), run.bad,
              run.missing ? (", " + std::to_string(run.missing) + " missing from the library").c_str() : "",
              run.skipped ? (", " + std::to_string(run.skipped) + " skipped (another stage)").c_str() : "",
              run.info.wall_s, run.info.startup_s);
}

// The results document, with the keys added since its first version (the file's keys only
// grow): what was selected, so that the gate can tell a function that disappeared from one
// that was not asked for; the commit; the repeats.
json results_of_run(const SuiteRun& run, const std::vector<const FunctionUnderTest*>& selected, const RunOptions& o,
                    const GitInfo& git) {
  json doc = results_document(run.info, run.ctx->info(), run.results);
  json ids = json::array();
  for (const auto* f : selected) ids.push_back(f->name());
  doc["selection"] = {{"filter", o.filter}, {"functions", ids}, {"max_samples", o.max_samples}};
  doc["git"] = {{"commit", git.commit}, {"branch", git.branch}, {"dirty", git.dirty}};
  doc["repeat"] = run.repeat;
  doc["summary"]["flaky"] = run.flaky.size();
  if (run.repeat > 1)
    for (size_t i = 0; i < run.repeats.size(); ++i) {
      std::vector<json> records;
      for (const auto& r : run.repeats[i]) records.push_back(to_json(r, *run.results[i].first));
      doc["functions"][i] = merge_repeats(records);
    }
  return doc;
}

// One suite named after the driver (two drivers' reports in one CI view do not collide), file
// and line for annotations, flaky as a failure of its own type, and every registered function
// that this run did not select as skipped (harness/report/junit.h).
std::string junit_of_run(const SuiteRun& run, const json& doc, const std::vector<const FunctionUnderTest*>& selected,
                         const Compiler& compiler, const RunOptions& o, const GitInfo& git) {
  const std::string key = driver_key(doc);
  const DeviceInfo& device = run.ctx->info();
  JUnitSuite suite{"shaderconf " + key, run.info.started, {}};
  suite.properties = {{"driver", key},
                      {"driver_name", device.driver_name},
                      {"driver_info", device.driver_info},
                      {"device", device.name},
                      {"commit", git.commit},
                      {"dirty", git.dirty ? "true" : "false"},
                      {"library_root", run.info.library_root},
                      {"filter", o.filter}};
  // The file and line of each definition, from the index the run placed the functions by.
  const auto where = [&](const std::string& function, const std::string& file) -> std::pair<std::string, int> {
    int line = 0;
    for (const auto& d : compiler.library_index().definitions(function))
      if (d.file == file) line = d.line;
    return {repository_relative(compiler.library_root() / file, file), line};
  };
  std::vector<JUnitCase> cases;
  for (size_t i = 0; i < run.results.size(); ++i) {
    const auto& [f, r] = run.results[i];
    const bool is_flaky = std::find(run.flaky.begin(), run.flaky.end(), f->name()) != run.flaky.end();
    const auto [file, line] = where(f->function, r.file);
    JUnitCase c{junit_classname(r.file), r.id, r.wall_s, is_flaky ? "flaky" : to_string(r.verdict), "", "", file, line};
    if (r.not_judged()) {
      c.outcome = "skipped";
      c.message = std::string(to_string(r.verdict)) + ": " + r.error;
    } else if (is_flaky) {
      c.message = "flaky: the verdict differs between " + std::to_string(run.repeat) + " identical runs";
      for (const auto& rep : run.repeats[i]) c.details += std::string(to_string(rep.verdict)) + "\n";
    } else if (!r.passed()) {
      c.message = r.verdict == Verdict::error ? r.error : std::to_string(r.judgement.failed) + " values outside the allowed set";
      c.details = r.report(*f);
    }
    cases.push_back(std::move(c));
  }
  for (const auto& f : Registry::global().functions()) {
    if (std::find(selected.begin(), selected.end(), &f) != selected.end()) continue;
    const auto [file, line] = where(f.function, f.file);
    cases.push_back({junit_classname(f.file), f.name(), 0, "skipped",
                     o.only ? "not run: not selected by this run (--filter '" + o.filter + "', --since)"
                            : "not run: not selected by --filter '" + o.filter + "'",
                     "", file, line});
  }
  return junit_xml(suite, cases);
}

// The history is a record, not the result: a database that cannot be written is reported and
// the run's status stands.
void record_in_history(const json& doc, const RunOptions& o) {
  const auto history = history_path(o.history, default_history());
  if (history.empty()) return;
  try {
    History h(history);
    const auto rec = h.record(doc, "run");
    std::printf("history: %s (run %lld)\n", history.c_str(), (long long)rec.run_id);
  } catch (const Error& e) {
    std::fprintf(stderr, "shaderconf: not recorded in the history: %s\n", e.what());
  }
}

}  // namespace

int run_suite(const RunOptions& o, json* doc_out) {
  const double at_run = seconds_since_process_start();
  check_run_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = iso_time_now();
  const auto selected = selected_functions(o);
  if (selected.empty()) {
    std::fprintf(stderr, "shaderconf: no function matches '%s' (see `shaderconf list`)\n", o.filter.c_str());
    return 2;
  }
  Compiler compiler(o.library_root, {}, as_paths(o.include_dirs));
  const double at_library = seconds_since_process_start();
  // The commit is only written at the end, but asking git for it takes a shell and two git
  // processes (~15 ms): they run while the Vulkan instance is made, a single-threaded wait.
  std::future<GitInfo> git_of_library =
      std::async(std::launch::async, [root = compiler.library_root()] { return git_info(root); });
  SuiteRun run = run_functions(selected, compiler, o);
  run.at_run = at_run;
  run.at_library = at_library;
  run.info.started = started;
  run.info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_summary(run);
  if (o.timings) std::printf("%s\n", startup_breakdown(run).c_str());

  const Coverage coverage = coverage_of(compiler.library_index(), Registry::global().functions());
  std::printf("%s\n", coverage.summary().c_str());
  const GitInfo git = git_of_library.get();
  json doc = results_of_run(run, selected, o, git);
  doc["coverage"] = coverage.to_json();
  if (!o.output.empty()) {
    write_file_atomically(o.output, doc.dump(2) + "\n");
    std::printf("results: %s\n", o.output.c_str());
  }
  if (!o.junit.empty()) {
    write_file_atomically(o.junit, junit_of_run(run, doc, selected, compiler, o, git));
    std::printf("junit: %s\n", o.junit.c_str());
  }
  record_in_history(doc, o);
  if (doc_out) *doc_out = std::move(doc);
  return run.bad ? 1 : 0;
}

Command add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "run every function under test, print the table, write the results file");
  cmd->add_option("--output,-o", o->output, "results file (JSON)")->check(non_empty());
  add_run_options(cmd, *o);
  return {cmd, [o] { return run_suite(*o, nullptr); }};
}

}  // namespace sc::tool
