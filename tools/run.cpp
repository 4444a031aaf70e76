// shaderconf run: every selected function under test judged on one device, the table printed
// as it goes, then the results file, JUnit and the history. Also the fresh run of `gate` and
// `baseline update` (run_suite). The device work is done in a worker process, which a function
// past its time limit takes down with it (run_functions).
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
#include <optional>
#include <sstream>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/registry/registry.h"
#include "harness/report/affected.h"
#include "harness/report/coverage.h"
#include "harness/report/gate.h"
#include "harness/report/history.h"
#include "harness/registry/derived_declarations.h"
#include "harness/report/junit.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"
#include "harness/run/result_wire.h"
#include "harness/run/suite_runner.h"
#include "harness/run/worker_process.h"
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

// The same clock, from the first call on, in any process forked after it: a worker's own
// start time is its fork, and its stages are told in the run's time.
double seconds_since_start() {
  using Clock = std::chrono::steady_clock;
  static const Clock::time_point first = Clock::now();
  static const double at_first = seconds_since_process_start();
  return at_first + std::chrono::duration<double>(Clock::now() - first).count();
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

void print_row(const FunctionResult& r) {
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
  // The filter is checked once the library is open (selected_functions): a pattern may name a
  // function of the library that only derivation judges.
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
  DeviceInfo device;           // as the worker process made it (the parent has no device)
  bool validation_on = false;  // the validation layer loaded there
  std::vector<std::pair<const FunctionUnderTest*, FunctionResult>> results;
  std::vector<std::vector<FunctionResult>> repeats;
  std::vector<std::string> flaky;
  int bad = 0;      // functions that did not pass, or are flaky
  int missing = 0;  // declared, but the library does not define them (not a failure)
  int skipped = 0;  // a built-in of a stage the kernels lack, or no port and not derivable (not a failure)
  int repeat = 1;
  // Where the start-up goes (issue 17), in seconds since the process started: the run's
  // options parsed and its functions selected, the library opened (root, shaderconf.json),
  // the Vulkan instance and device made (and the validation layer loaded), the first result.
  double at_run = 0, at_library = 0, at_device = 0;
  double at_prepared = 0;  // the first function's work ahead done (in the worker, beside the device's)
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
                run.validation_on ? " (validation layer on)" : "", ms(run.at_prepared - run.at_library), f.id.c_str(),
                ms(run.info.startup_s - both), ms(f.setup_s), ms(f.dispatch_s), ms(f.judge_s));
  return buf;
}

// The functions of the library no declaration covers, declared from their signatures and
// judged by derivation alone (harness/registry/derived_declarations.h), with the registry a
// filter selects them from; none where the run derives nothing (--derived-samples 0). Made
// once and kept for the process: the results point at them.
struct CodeDeclared {
  DerivedDeclarations made;
  Registry registry;
};
const CodeDeclared& code_declared(const Compiler& compiler, const RunOptions& o) {
  static const CodeDeclared code = [&] {
    CodeDeclared c;
    if (o.derived_samples > 0) c.made = declarations_from_code(compiler, Registry::global().functions());
    for (const auto& f : c.made.functions) c.registry.add(f);
    return c;
  }();
  return code;
}

}  // namespace

const Registry& code_declared_functions(const Compiler& compiler, const RunOptions& o) {
  return code_declared(compiler, o).registry;
}

namespace {

std::vector<const FunctionUnderTest*> selected_functions(const RunOptions& o, const Registry& code) {
  check_filter(o.filter, &code);  // a pattern may select a code-declared function alone
  std::vector<const FunctionUnderTest*> selected;
  for (const Registry* r : {static_cast<const Registry*>(&Registry::global()), &code})
    for (const auto* f : r->match(o.filter))
      if (!o.only || std::find(o.only_ids.begin(), o.only_ids.end(), f->name()) != o.only_ids.end()) selected.push_back(f);
  return selected;
}

// The result of a function that could not run at all, or whose run was lost: listed with why.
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

// What the worker process tells its parent, one message each (harness/run/worker_process.h):
namespace message {
constexpr char device = 'D';    // the device made: DeviceInfo, validation on, at_device, at_prepared
constexpr char started = 'S';   // function i's run k begins: i, k
constexpr char result = 'R';    // its result: i, k, whether it timed out, the FunctionResult whole
constexpr char end = 'E';       // every function from the worker's first on has run
constexpr char failed = 'X';    // no device: whether an sc::Error, its message
}  // namespace message

// The worker process: makes the device and runs the selected functions from `first_index`
// on, `repeat` times each, reporting every run on `fd`. A dispatch that passes its time limit
// cannot be taken back from the device, which keeps computing it: the worker reports the
// timeout and waits to be killed by its parent, which starts a new one at the next function.
int run_worker(int fd, size_t first_index, const std::vector<const FunctionUnderTest*>& selected, Compiler& compiler,
               const RunOptions& o, int repeat) {
  SuiteOptions options;
  options.max_samples = o.max_samples;
  options.only_inputs = o.input_values;
  options.derived_samples = o.derived_samples;
  std::optional<Compiler> against;
  if (!o.against_root.empty()) {
    against.emplace(o.against_root, fs::path(), as_paths(o.include_dirs));
    options.against = &*against;
    options.against_rev = o.against;
  }
  // The Vulkan instance and device take ~0.1 s, most of it the loader and the driver's and the
  // validation layer's libraries being loaded and initialised, on one core (issue 17). The
  // first function's work that needs no device (placement, domain, kernels, the judges'
  // reference values and allowed sets) is done meanwhile on this thread, the tables only until
  // the device is ready: F_Schlick's (three components, both judges) took 0.2-0.4 s, and
  // finishing them then made its first result later than preparing nothing.
  const ContextOptions context_options{o.device, o.validation};
  Context::prepare_environment(context_options);
  std::atomic<bool> device_ready{false};
  double at_device = 0;
  std::future<Context*> made = std::async(std::launch::async, [&] {
    struct Ready {  // set however the device's making ends, a throw included
      std::atomic<bool>& flag;
      ~Ready() { flag.store(true, std::memory_order_release); }
    } ready{device_ready};
    Context* ctx = &Context::shared(context_options);
    at_device = seconds_since_start();
    return ctx;
  });
  std::optional<PreparedRun> first;
  if (first_index == 0 && !selected.empty())
    first = SuiteRunner::prepare(*selected.front(), compiler, options,
                                 [&] { return !device_ready.load(std::memory_order_acquire); });
  const double at_prepared = seconds_since_start();
  Context* ctx = nullptr;
  try {
    ctx = made.get();
  } catch (const std::exception& e) {  // the parent says it, as a run in one process did
    WireWriter w;
    w.boolean(dynamic_cast<const Error*>(&e) != nullptr);
    w.text(e.what());
    send_message(fd, message::failed, w.bytes());
    return 2;
  }
  {
    WireWriter w;
    put(w, ctx->info());
    w.boolean(ctx->validation_enabled());
    w.f64(at_device);
    w.f64(at_prepared);
    send_message(fd, message::device, w.bytes());
  }
  SuiteRunner runner(*ctx, compiler, options);
  for (size_t i = first_index; i < selected.size(); ++i)
    for (int k = 0; k < repeat; ++k) {
      WireWriter s;
      s.u64(i);
      s.u64(uint64_t(k));
      send_message(fd, message::started, s.bytes());
      FunctionResult r = i == 0 && k == 0 && first ? runner.run(*std::move(first)) : runner.run(*selected[i]);
      for (const auto& m : ctx->take_validation_messages()) {
        r.verdict = Verdict::error;
        r.error += "validation layer: " + m + "\n";
      }
      const bool timed_out = ctx->poisoned();
      WireWriter w;
      w.u64(i);
      w.u64(uint64_t(k));
      w.boolean(timed_out);
      put(w, r);
      send_message(fd, message::result, w.bytes());
      if (timed_out)
        for (;;) pause();  // the parent kills this process, and the dispatch with it
    }
  send_message(fd, message::end, {});
  return 0;
}

// Runs every selected function `repeat` times, printing a row per run. The device work is
// done in a worker process (run_worker); this one never touches Vulkan. A function that
// passes its time limit (the worker says so, or stays silent past twice the limit) or crashes
// the worker is that function's `error`: the worker is killed with every thread of its device,
// and a new one goes on at the next function. `while_the_device_is_made` runs here once the
// first worker is started, beside its start-up.
SuiteRun run_functions(const std::vector<const FunctionUnderTest*>& selected, Compiler& compiler, const RunOptions& o,
                       std::function<void()> while_the_device_is_made) {
  SuiteRun run;
  run.repeat = std::max(1, o.repeat);
  run.info.library_root = compiler.library_root().string();
  for (const auto* f : selected) {
    id_width = std::max(id_width, int(f->name().size()));
    file_width = std::max(file_width, int(f->file.size()));
  }
  const double limit = time_limit_seconds();
  const bool tty = isatty(fileno(stderr));

  bool have_device = false;
  std::string no_device;             // set when a new worker could not make the device
  std::vector<FunctionResult> reps;  // the runs so far of the function running now
  auto add = [&](FunctionResult r) {
    if (run.results.empty() && reps.empty()) run.info.startup_s = seconds_since_start();
    if (tty) std::fprintf(stderr, "\033[K");
    print_row(r);
    reps.push_back(std::move(r));
  };
  auto finish = [&](size_t i) {
    const auto* f = selected[i];
    bool differs = false;
    for (const auto& r : reps) differs = differs || r.verdict != reps.front().verdict;
    if (differs) run.flaky.push_back(f->name());
    FunctionResult r = reps[worst_of(reps)];
    if (r.verdict == Verdict::missing) ++run.missing;
    else if (r.verdict == Verdict::skipped) ++run.skipped;
    else if (!r.passed() || differs) ++run.bad;
    run.results.emplace_back(f, std::move(r));
    run.repeats.push_back(std::move(reps));
    reps.clear();
  };
  // A function whose worker was lost: its error, and the line that says the run goes on.
  auto lost = [&](size_t i, const std::string& error, const std::string& what) {
    add(not_run(*selected[i], run.device, error));
    std::fprintf(stderr, "shaderconf: %s%s\n", what.c_str(),
                 i + 1 < selected.size() ? "; the device work is restarted in a new worker process at the next function"
                                         : "");
    finish(i);
  };

  size_t next = 0;
  while (next < selected.size()) {
    if (!no_device.empty()) {  // every function is still listed, with why it did not run
      for (; next < selected.size(); ++next) {
        add(not_run(*selected[next], run.device, no_device));
        finish(next);
      }
      break;
    }
    WorkerProcess worker = WorkerProcess::start(
        [&, first_index = next](int fd) { return run_worker(fd, first_index, selected, compiler, o, run.repeat); });
    if (while_the_device_is_made) std::exchange(while_the_device_is_made, nullptr)();
    bool device_made = false;
    constexpr size_t none = SIZE_MAX;
    size_t running = none;  // the function whose run the worker has begun
    // The worker is never silent for long: it reports each run's start and result, and its
    // own limit ends every dispatch wait at `limit`. Silent for twice that, it is stuck where
    // nothing else stops it (a compile, a judge, the driver's start-up): it is killed.
    const auto silence = std::chrono::duration_cast<WorkerProcess::Clock::duration>(std::chrono::duration<double>(2 * limit));
    for (bool more = true; more;) {
      WorkerMessage m;
      const auto got = worker.next(m, WorkerProcess::Clock::now() + silence);
      if (got != WorkerProcess::Got::message) {
        const bool silent = got == WorkerProcess::Got::deadline;
        if (silent) worker.kill();
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3g", limit);
        const std::string how = silent ? std::string("silent for twice the time limit of ") + buf + " s, killed"
                                       : describe_wait_status(worker.wait());
        if (!device_made) {
          if (!have_device) throw Error("the worker process that makes the device ended before it did (" + how + ")");
          no_device = "not run: the device work was restarted after " + selected[next - 1]->name() +
                      ", and its new worker process ended before it made the device (" + how + ")";
          break;
        }
        if (running == none && next == selected.size()) break;  // after the last result: nothing lost
        // Running a function, or between two (its loss is then the next one's): that
        // function's error, and the run goes on after it.
        const size_t i = running != none ? running : next;
        const std::string name = selected[i]->name(), pid = std::to_string(worker.pid());
        if (silent)
          lost(i,
               "time limit: " + name + " did not finish within its time limit of " + buf +
                   " s (SHADERCONF_TIMEOUT_S; one limit for the whole function, every dispatch of it): its worker "
                   "process gave no result in twice that time and was killed",
               name + " did not finish within twice its time limit; its worker process " + pid + " was killed");
        else
          lost(i, "the worker process died running " + name + " (" + how + "): a crash of the driver or of the harness",
               "the worker process " + pid + " died running " + name + " (" + how + ")");
        next = i + 1;
        break;
      }
      WireReader in(m.payload);
      switch (m.type) {
        case message::failed: {
          const bool harness_error = in.boolean();
          const std::string why = in.text();
          worker.wait();
          if (!have_device) {  // the device cannot be made: the run ends as it always did
            if (harness_error) throw Error(why);
            throw std::runtime_error(why);
          }
          no_device = "not run: the device work was restarted after " + selected[next - 1]->name() +
                      ", and a new device could not be made: " + why;
          more = false;
          break;
        }
        case message::device:
          get(in, run.device);
          run.validation_on = in.boolean();
          device_made = true;
          if (!have_device) {
            run.at_device = in.f64();
            run.at_prepared = in.f64();
            have_device = true;
            const DeviceInfo& device = run.device;
            std::printf("shaderconf run: %s on %s (%s), library %s%s\n", count_of(selected.size(), "function").c_str(), device.name.c_str(),
                        (device.driver_name + " " + device.driver_info).c_str(), run.info.library_root.c_str(),
                        run.repeat > 1 ? (", each run " + std::to_string(run.repeat) + " times").c_str() : "");
            print_header();
            std::fflush(stdout);  // where stdout is a pipe (CI), the run is seen to have begun
          }
          break;
        case message::started:
          running = size_t(in.u64());
          if (tty) std::fprintf(stderr, "[%zu/%zu] %s ...\r", running + 1, selected.size(), selected[running]->name().c_str());
          break;
        case message::result: {
          const size_t i = size_t(in.u64());
          const int k = int(in.u64());
          const bool timed_out = in.boolean();
          FunctionResult r;
          get(in, r);
          running = none;
          add(std::move(r));
          if (timed_out) {  // no repeat of a function that hangs: its verdict is already "error"
            worker.kill();
            std::fprintf(stderr,
                         "shaderconf: %s timed out; its worker process %d was killed, and its device work with it%s\n",
                         selected[i]->name().c_str(), int(worker.pid()),
                         i + 1 < selected.size() ? "; the device work is restarted in a new worker process at the next function" : "");
            finish(i);
            next = i + 1;
            more = false;
          } else if (k + 1 == run.repeat) {
            finish(i);
            next = i + 1;
          }
          break;
        }
        case message::end:
          worker.wait();
          more = false;
          break;
        default:
          throw Error(std::string("the worker process sent an unknown message '") + m.type + "'");
      }
    }
  }
  return run;
}

void print_summary(const SuiteRun& run) {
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
  std::printf("\n%s; %.2f s (first result %.2f s after start)\n", line.c_str(), run.info.wall_s, run.info.startup_s);
}

// The results document, with the keys added since its first version (the file's keys only
// grow): what was selected, so that the gate can tell a function that disappeared from one
// that was not asked for; the commit; the repeats.
json results_of_run(const SuiteRun& run, const std::vector<const FunctionUnderTest*>& selected, const RunOptions& o,
                    const GitInfo& git) {
  json doc = results_document(run.info, run.device, run.results);
  json ids = json::array();
  for (const auto* f : selected) ids.push_back(f->name());
  doc["selection"] = {{"filter", o.filter}, {"functions", ids}, {"max_samples", o.max_samples}};
  if (!o.inputs.empty()) doc["selection"]["inputs"] = o.inputs;  // one given sample, not the domain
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
  const DeviceInfo& device = run.device;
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
      c.message = r.summary();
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
    const auto rec = h.record(doc, "run", run_origin(o.branch));
    std::printf("history: %s (run %lld)\n", history.c_str(), (long long)rec.run_id);
  } catch (const Error& e) {
    std::fprintf(stderr, "shaderconf: not recorded in the history: %s\n", e.what());
  }
}

}  // namespace

int run_suite(const RunOptions& o, json* doc_out) {
  const double at_run = seconds_since_start();
  check_run_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = iso_time_now();
  Compiler compiler(o.library_root, {}, as_paths(o.include_dirs));
  // run --against REV: REV's library, extracted for the run (removed at its end).
  std::optional<RevisionTree> revision;
  RunOptions with_revision = o;
  if (!o.against.empty()) {
    revision.emplace(o.against, compiler.library_root());
    with_revision.against_root = revision->library_root().string();
    with_revision.against = o.against + " (" + revision->commit().substr(0, 12) + ")";
  }
  const CodeDeclared& code = code_declared(compiler, o);
  const DerivedDeclarations& from_code = code.made;
  const auto selected = selected_functions(o, code.registry);
  if (selected.empty()) {
    std::fprintf(stderr, "shaderconf: no function matches '%s' (see `shaderconf list`)\n", o.filter.c_str());
    return 2;
  }
  if (!o.inputs.empty()) {
    // One input of one function: the command a report gives to reproduce a value.
    if (selected.size() != 1) {
      std::string names;
      for (size_t i = 0; i < selected.size() && i < 5; ++i) names += (i ? ", " : "") + selected[i]->name();
      throw Error("--inputs judges one function, and --filter '" + o.filter + "' selects " +
                  count_of(selected.size(), "function") + " (" + names + (selected.size() > 5 ? ", ..." : "") +
                  "): name the one function");
    }
    const FunctionUnderTest& f = *selected.front();
    if (f.scene)
      throw Error("--inputs: " + f.name() + " runs its own scenes, whose values come from a rendered image rather than "
                  "inputs: run it whole (--filter " + f.name() + " without --inputs)");
    with_revision.input_values = inputs_from_text(o.inputs, f.input_names());
  }
  const double at_library = seconds_since_start();
  // The commit is only written at the end, but asking git for it takes a shell and two git
  // processes (~15 ms): asked here while the first worker makes the Vulkan instance, rather
  // than on a thread (the worker is forked from a process without threads).
  GitInfo git;
  SuiteRun run = run_functions(selected, compiler, with_revision, [&] { git = git_info(compiler.library_root()); });
  run.at_run = at_run;
  run.at_library = at_library;
  run.info.started = started;
  run.info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_summary(run);
  if (o.timings) std::printf("%s\n", startup_breakdown(run).c_str());

  // Judged by derivation counts as tested; what could not be declared, or was not derivable,
  // stays untested with the reason.
  std::vector<FunctionUnderTest> covering = Registry::global().functions();
  for (const auto& f : from_code.functions) {
    const auto it = std::find_if(run.results.begin(), run.results.end(), [&](const auto& p) { return p.first->name() == f.name(); });
    if (it == run.results.end() || it->second.verdict != Verdict::skipped) covering.push_back(f);
  }
  Coverage coverage = coverage_of(compiler.library_index(), covering);
  for (auto& u : coverage.untested) {
    for (const auto& r : from_code.refused)
      if (r.function == u.function) u.why = r.why;
    for (const auto& [f, r] : run.results)
      if (f->function == u.function && r.verdict == Verdict::skipped) u.why = r.error;
  }
  std::printf("%s\n", coverage.summary().c_str());
  json doc = results_of_run(run, selected, o, git);
  doc["coverage"] = coverage.to_json();
  make_utf8(doc);  // the git branch and the paths are the user's bytes (schema.h, utf8_text)
  if (!o.output.empty()) {
    write_file_atomically(o.output, doc.dump(2) + "\n");
    std::printf("results: %s\n", o.output.c_str());
  }
  if (!o.junit.empty()) {
    write_file_atomically(o.junit, junit_of_run(run, doc, selected, compiler, o, git));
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
