// The run of the suite (harness/run/run_session.h): the selection, the worker processes that
// make the device and run the functions, repeats and flakiness.
#include "harness/run/run_session.h"

#include <sys/resource.h>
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
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "harness/core/error.h"
#include "harness/run/result_wire.h"
#include "harness/run/suite_runner.h"
#include "harness/run/worker_process.h"
#include "harness/vulkan/context.h"
#include "harness/vulkan/time_limit.h"

namespace sc {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

double seconds_since_start() {
  using Clock = std::chrono::steady_clock;
  static const Clock::time_point first = Clock::now();
  static const double at_first = seconds_since_process_start();
  return at_first + std::chrono::duration<double>(Clock::now() - first).count();
}

const CodeDeclared& code_declared(const Compiler& compiler) {
  // Never erased: the results of a run point at the functions.
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<CodeDeclared>> made;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = made[compiler.library_root().string()];
  if (!slot) {
    slot = std::make_unique<CodeDeclared>();
    slot->made = declarations_from_code(compiler, Registry::global().functions());
    for (const auto& f : slot->made.functions) slot->registry.add(f);
  }
  return *slot;
}

const CodeDeclared& code_declared_for_run(const Compiler& compiler, size_t derived_samples) {
  static const CodeDeclared none;
  return derived_samples > 0 ? code_declared(compiler) : none;
}

// A typo beside good patterns would otherwise run (and pass) fewer functions than asked for.
void check_filter(const std::string& filter, const Compiler& library, const Registry* also) {
  // Only commas: no pattern at all, which Registry::match reads as "every function".
  if (!filter.empty() && filter.find_first_not_of(',') == std::string::npos)
    throw Error("--filter '" + filter + "' names no pattern: give comma-separated globs (or leave it out for every function)");
  const auto nowhere = also ? also->unmatched(filter, library) : std::vector<std::string>{};
  for (const auto& pattern : Registry::global().unmatched(filter, library))
    if (!also || std::find(nowhere.begin(), nowhere.end(), pattern) != nowhere.end())
      throw Error("--filter pattern '" + pattern + "' matches no function under test (see `shaderconf list`)");
}

std::vector<const FunctionUnderTest*> select_functions(const std::string& filter, const Compiler& library, const Registry& code, bool only,
                                                       const std::vector<std::string>& only_ids) {
  check_filter(filter, library, &code);  // a pattern may select a code-declared function alone
  std::vector<const FunctionUnderTest*> selected;
  for (const Registry* r : {static_cast<const Registry*>(&Registry::global()), &code})
    for (const auto* f : r->match(filter, library))
      if (!only || std::find(only_ids.begin(), only_ids.end(), f->name()) != only_ids.end()) selected.push_back(f);
  return selected;
}

const FunctionUnderTest& the_one_function(const std::vector<const FunctionUnderTest*>& selected, const std::string& filter) {
  if (selected.size() != 1) {
    std::string names;
    for (size_t i = 0; i < selected.size() && i < 5; ++i) names += (i ? ", " : "") + selected[i]->name();
    throw Error("--inputs judges one function, and --filter '" + filter + "' selects " +
                std::to_string(selected.size()) + (selected.size() == 1 ? " function" : " functions") + " (" + names + (selected.size() > 5 ? ", ..." : "") +
                "): name the one function");
  }
  const FunctionUnderTest& f = *selected.front();
  if (!f.generated())
    throw Error("--inputs: " + f.name() + " runs its own scenes, whose values come from a rendered image rather than "
                "inputs: run it whole (--filter " + f.name() + " without --inputs)");
  return f;
}

size_t worst_of(const std::vector<FunctionResult>& reps) {
  auto rank = [](const FunctionResult& r) { return r.verdict == Verdict::pass ? 0 : r.verdict == Verdict::fail ? 1 : 2; };
  size_t w = 0;
  for (size_t k = 1; k < reps.size(); ++k)
    if (rank(reps[k]) > rank(reps[w]) ||
        (rank(reps[k]) == rank(reps[w]) && reps[k].judgement.stats.max_ulp() > reps[w].judgement.stats.max_ulp()))
      w = k;
  return w;
}

void settle(SessionResult& run, const FunctionUnderTest& f, std::vector<FunctionResult> reps) {
  if (reps.empty()) throw Error("settle: " + f.name() + " has no result");
  bool differs = false;
  for (const auto& r : reps) differs = differs || r.verdict != reps.front().verdict;
  if (differs) run.flaky.push_back(f.name());
  FunctionResult r = reps[worst_of(reps)];
  if (r.verdict == Verdict::missing) ++run.missing;
  else if (r.verdict == Verdict::skipped) ++run.skipped;
  else if (!r.passed() || differs) ++run.bad;
  run.results.emplace_back(&f, std::move(r));
  run.repeats.push_back(std::move(reps));
}

FunctionResult not_run(const FunctionUnderTest& f, const Compiler& library, const DeviceInfo& device, const std::string& why) {
  FunctionResult r;
  r.id = f.name();
  r.function = f.function;
  r.file = placed_file(f, library);  // where the worker would have judged it
  r.device = device;
  r.verdict = Verdict::error;
  r.error = why;
  return r;
}

namespace {

// What the worker process tells its parent, one message each (harness/run/worker_process.h):
namespace message {
constexpr char device = 'D';    // the device made: DeviceInfo, validation on, at_device, at_prepared
constexpr char started = 'S';   // function i's run k begins: i, k
constexpr char result = 'R';    // its result: i, k, whether it timed out, the FunctionResult whole
constexpr char end = 'E';       // every function from the worker's first on has run
constexpr char failed = 'X';    // no device: whether an sc::Error, its message
}  // namespace message

// The selected functions' work ahead (WorkAhead, harness/registry/registry.h) on a thread of
// the lowest priority, from the moment the device is made: it runs where the functions before
// them leave a core idle, and yields the core to any of the run's own threads that wants it.
// Joined when the worker is done with it (or goes), whatever is left of it.
class WorkAheadThread {
 public:
  WorkAheadThread(const std::vector<const FunctionUnderTest*>& selected, const Context& ctx) {
    std::vector<const WorkAhead*> work;
    for (const auto* f : selected)
      if (const WorkAhead* w = work_ahead_of(*f)) work.push_back(w);
    if (work.empty()) return;
    thread_ = std::thread([work, &ctx] {
      // Per thread on Linux, and inherited by the threads it starts (the sets' own helpers).
      setpriority(PRIO_PROCESS, pid_t(gettid()), 19);
      for (const WorkAhead* w : work) {
        try {
          (*w)(ctx);
        } catch (...) {
          // Nothing lost: the function computes what it needs itself, and reports its errors.
        }
      }
    });
  }
  ~WorkAheadThread() {
    if (thread_.joinable()) thread_.join();
  }
  WorkAheadThread(const WorkAheadThread&) = delete;
  WorkAheadThread& operator=(const WorkAheadThread&) = delete;

 private:
  std::thread thread_;
};

// The worker process: makes the device and runs the selected functions from `first_index`
// on, `repeat` times each, reporting every run on `fd`. A dispatch that passes its time limit
// cannot be taken back from the device, which keeps computing it: the worker reports the
// timeout and waits to be killed by its parent, which starts a new one at the next function.
int run_worker(int fd, size_t first_index, const std::vector<const FunctionUnderTest*>& selected, Compiler& compiler,
               const SessionOptions& o, int repeat) {
  SuiteOptions options;
  options.max_samples = o.max_samples;
  options.all_samples = o.all_samples;
  options.only_inputs = o.input_values;
  options.derived_samples = o.derived_samples;
  std::optional<Compiler> against;
  if (!o.against_root.empty()) {
    against.emplace(o.against_root, fs::path(), o.include_dirs);
    options.against = &*against;
    options.against_rev = o.against_rev;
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
  // Only the first worker: one restarted after a lost function is forked from the parent,
  // which keeps no sets, and it goes on where the work ahead would hardly be ahead. Started
  // once the first result is sent, not to delay it.
  std::optional<WorkAheadThread> ahead;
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
      if (first_index == 0 && !ahead) ahead.emplace(selected, *ctx);
    }
  send_message(fd, message::end, {});
  return 0;
}

}  // namespace

namespace {

// One run of run_session(), in its named steps: workers started one after another, each
// worker's messages until it ends, is lost or cannot make the device.
class Session {
 public:
  Session(const std::vector<const FunctionUnderTest*>& selected, Compiler& compiler, const SessionOptions& o,
          const SessionCallbacks& callbacks)
      : selected_(selected), compiler_(compiler), o_(o), callbacks_(callbacks), limit_(time_limit_seconds()) {
    run_.repeat = std::max(1, o.repeat);
  }

  SessionResult run() {
    while (next_ < selected_.size()) {
      if (!no_device_.empty()) {  // every function is still listed, with why it did not run
        list_not_run();
        break;
      }
      run_one_worker();
    }
    return std::move(run_);
  }

 private:
  static constexpr size_t kNone = SIZE_MAX;

  void add(FunctionResult r) {
    if (run_.results.empty() && reps_.empty()) run_.startup.first_result = seconds_since_start();
    if (callbacks_.result) callbacks_.result(r);
    reps_.push_back(std::move(r));
  }
  void finish(size_t i) {
    settle(run_, *selected_[i], std::move(reps_));
    reps_.clear();
  }
  // After function i's loss, whether the run goes on.
  std::string goes_on(size_t i) const {
    return i + 1 < selected_.size() ? "; the device work is restarted in a new worker process at the next function" : "";
  }
  void notice(const std::string& line) const {
    if (callbacks_.notice) callbacks_.notice(line);
  }
  // A function whose worker was lost: its error, and the line that says the run goes on.
  void lost(size_t i, const std::string& error, const std::string& what) {
    add(not_run(*selected_[i], compiler_, run_.device, error));
    notice(what + goes_on(i));
    finish(i);
  }
  void list_not_run() {
    for (; next_ < selected_.size(); ++next_) {
      add(not_run(*selected_[next_], compiler_, run_.device, no_device_));
      finish(next_);
    }
  }

  // A worker from function next_ on, its messages until it is done with.
  void run_one_worker() {
    WorkerProcess worker = WorkerProcess::start([&, first_index = next_](int fd) {
      return run_worker(fd, first_index, selected_, compiler_, o_, run_.repeat);
    });
    if (next_ == 0 && callbacks_.worker_started) callbacks_.worker_started();
    device_made_ = false;
    running_ = kNone;
    // The worker is never silent for long: it reports each run's start and result, and its
    // own limit ends every dispatch wait at `limit`. Silent for twice that, it is stuck where
    // nothing else stops it (a compile, a judge, the driver's start-up): it is killed.
    const auto silence =
        std::chrono::duration_cast<WorkerProcess::Clock::duration>(std::chrono::duration<double>(2 * limit_));
    for (bool more = true; more;) {
      WorkerMessage m;
      const auto got = worker.next(m, WorkerProcess::Clock::now() + silence);
      more = got == WorkerProcess::Got::message ? take(worker, m) : (worker_gone(worker, got), false);
    }
  }

  // The worker ended or stayed silent: the function it was running (or the next one) is lost,
  // or, before a device, the run ends or lists the rest as not run.
  void worker_gone(WorkerProcess& worker, WorkerProcess::Got got) {
    const bool silent = got == WorkerProcess::Got::deadline;
    if (silent) worker.kill();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", limit_);
    const std::string how = silent ? std::string("silent for twice the time limit of ") + buf + " s, killed"
                                   : describe_wait_status(worker.wait());
    if (!device_made_) {
      if (!have_device_) throw Error("the worker process that makes the device ended before it did (" + how + ")");
      no_device_ = "not run: the device work was restarted after " + selected_[next_ - 1]->name() +
                   ", and its new worker process ended before it made the device (" + how + ")";
      return;
    }
    if (running_ == kNone && next_ == selected_.size()) return;  // after the last result: nothing lost
    // Running a function, or between two (its loss is then the next one's): that function's
    // error, and the run goes on after it.
    const size_t i = running_ != kNone ? running_ : next_;
    const std::string name = selected_[i]->name(), pid = std::to_string(worker.pid());
    if (silent)
      lost(i,
           "time limit: " + name + " did not finish within its time limit of " + buf +
               " s (SHADERCONF_TIMEOUT_S; one limit for the whole function, every dispatch of it): its worker "
               "process gave no result in twice that time and was killed",
           name + " did not finish within twice its time limit; its worker process " + pid + " was killed");
    else
      lost(i, "the worker process died running " + name + " (" + how + "): a crash of the driver or of the harness",
           "the worker process " + pid + " died running " + name + " (" + how + ")");
    next_ = i + 1;
  }

  // One message of the worker; whether more are to come from it.
  bool take(WorkerProcess& worker, const WorkerMessage& m) {
    WireReader in(m.payload);
    switch (m.type) {
      case message::failed: return device_failed(worker, in);
      case message::device:
        device(in);
        return true;
      case message::started:
        running_ = size_t(in.u64());
        if (callbacks_.started) callbacks_.started(running_);
        return true;
      case message::result: return result(worker, in);
      case message::end:
        worker.wait();
        return false;
      default:
        throw Error(std::string("the worker process sent an unknown message '") + m.type + "'");
    }
  }

  bool device_failed(WorkerProcess& worker, WireReader& in) {
    const bool harness_error = in.boolean();
    const std::string why = in.text();
    worker.wait();
    if (!have_device_) {  // the device cannot be made: the run ends as it always did
      if (harness_error) throw Error(why);
      throw std::runtime_error(why);
    }
    no_device_ = "not run: the device work was restarted after " + selected_[next_ - 1]->name() +
                 ", and a new device could not be made: " + why;
    return false;
  }

  void device(WireReader& in) {
    get(in, run_.device);
    run_.validation_on = in.boolean();
    device_made_ = true;
    if (have_device_) return;
    run_.startup.at_device = in.f64();
    run_.startup.at_prepared = in.f64();
    have_device_ = true;
    if (callbacks_.device_made) callbacks_.device_made(run_);
  }

  bool result(WorkerProcess& worker, WireReader& in) {
    const size_t i = size_t(in.u64());
    const int k = int(in.u64());
    const bool timed_out = in.boolean();
    FunctionResult r;
    get(in, r);
    running_ = kNone;
    add(std::move(r));
    if (timed_out) {  // no repeat of a function that hangs: its verdict is already "error"
      worker.kill();
      notice(selected_[i]->name() + " timed out; its worker process " + std::to_string(worker.pid()) +
             " was killed, and its device work with it" + goes_on(i));
      finish(i);
      next_ = i + 1;
      return false;
    }
    if (k + 1 == run_.repeat) {
      finish(i);
      next_ = i + 1;
    }
    return true;
  }

  const std::vector<const FunctionUnderTest*>& selected_;
  Compiler& compiler_;
  const SessionOptions& o_;
  const SessionCallbacks& callbacks_;
  const double limit_;
  SessionResult run_;
  bool have_device_ = false;
  std::string no_device_;             // set when a new worker could not make the device
  std::vector<FunctionResult> reps_;  // the runs so far of the function running now
  size_t next_ = 0;                   // the first function no worker has finished with
  bool device_made_ = false;          // by the current worker
  size_t running_ = kNone;            // the function whose run the current worker has begun
};

}  // namespace

SessionResult run_session(const std::vector<const FunctionUnderTest*>& selected, Compiler& compiler,
                          const SessionOptions& o, const SessionCallbacks& callbacks) {
  return Session(selected, compiler, o, callbacks).run();
}


std::string startup_breakdown(const SessionResult& run, double at_run, double at_library) {
  char buf[640];
  const auto ms = [](double s) { return s * 1e3; };
  if (run.results.empty()) return "";
  const FunctionResult& f = run.results.front().second;
  const Startup& t = run.startup;
  const double both = std::max(t.at_device, t.at_prepared);
  std::snprintf(buf, sizeof buf,
                "start-up: %.0f ms to the first result: process and options %.0f ms, library %.0f ms, Vulkan instance "
                "and device %.0f ms%s, beside it the first function's work ahead %.0f ms (placement, domain, kernels, "
                "the judges' reference values and allowed sets), then the first function (%s) %.0f ms: set-up %.0f, "
                "dispatch %.0f, judge %.0f",
                ms(t.first_result), ms(at_run), ms(at_library - at_run), ms(t.at_device - at_library),
                run.validation_on ? " (validation layer on)" : "", ms(t.at_prepared - at_library), f.id.c_str(),
                ms(t.first_result - both), ms(f.setup_s), ms(f.dispatch_s), ms(f.judge_s));
  return buf;
}

}  // namespace sc
