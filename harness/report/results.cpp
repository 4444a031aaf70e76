#include "harness/report/results.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/report/schema.h"

namespace sc {

namespace {

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"max_ulp", s.max_ulp()},          {"mean_ulp", s.mean_ulp()},
          {"p50_ulp", s.percentile(0.5)},    {"p99_ulp", s.percentile(0.99)},
          {"p999_ulp", s.percentile(0.999)}, {"nonfinite", s.nonfinite()}};
}

nlohmann::json histogram_json(const UlpHistogram& h) {
  nlohmann::json bins = nlohmann::json::array(), counts = nlohmann::json::array();
  for (int i = 0; i < UlpHistogram::kFiniteBins; ++i) {
    bins.push_back(UlpHistogram::label(i));
    counts.push_back(h.finite[size_t(i)]);
  }
  return {{"bins", bins}, {"counts", counts}, {"nonfinite", h.nonfinite}};
}

nlohmann::json device_json(const DeviceInfo& d) {
  nlohmann::json out = {{"device", d.name},
                        {"driver_name", d.driver_name},
                        {"driver_info", d.driver_info},
                        {"driver_version", d.driver_version},
                        {"driver_id", d.driver_id},
                        {"api_version", d.api_version}};
  make_utf8(out);  // the driver's own strings (see to_json)
  return out;
}

// The record as built, before to_json makes its text valid UTF-8.
nlohmann::json record_of(const FunctionResult& r, const FunctionUnderTest& f) {
  const Judgement& j = r.judgement;
  const auto names = f.input_names();
  auto samples_json = [&](const std::vector<SampleFailure>& list, bool with_usage = false) {
  nlohmann::json worst = nlohmann::json::array();
  for (const auto& w : list) {
    // A list, in the order of the signature: an object's keys come back sorted from the JSON
    // library, and a comment that quoted V_SmithGGX(NdotL=..., NdotV=...) in that order named
    // the arguments in an order the function does not take them in (issue 28). `bits` is the
    // value exactly; `value` the same in decimal for a reader (null where not finite).
    nlohmann::json in = nlohmann::json::array();
    for (size_t i = 0; i < w.inputs.size() && i < names.size(); ++i)
      in.push_back({{"name", names[i]}, {"bits", hex(w.inputs[i])}, {"value", w.inputs[i]}});
    worst.push_back({{"sample", w.sample},
                     {"component", w.component},
                     {"inputs", in},
                     {"gpu", hex(w.gpu)},
                     {"reference", w.reference},
                     {"allowed", {hex(w.allowed.first), hex(w.allowed.last)}},
                     {"ulps_from_reference", w.ulps_from_reference},
                     {"ulps_outside", w.ulps_outside}});
    if (with_usage) worst.back()["used_pct"] = w.used_pct;
  }
  return worst;
  };
  // The differential judge: only where it ran (run --against, gate --since).
  const auto against_json = [&](const DerivedJudgement& a) -> nlohmann::json {
    if (!a.verdict) return nullptr;
    nlohmann::json worst = samples_json(a.gpu.worst);
    for (size_t i = 0; i < worst.size() && i < a.current_sets.size(); ++i)
      worst[i]["current_allowed"] = a.current_sets[i].any
                                        ? nlohmann::json("any")
                                        : nlohmann::json({hex(a.current_sets[i].first), hex(a.current_sets[i].last)});
    return {{"verdict", to_string(a.verdict)}, {"note", a.note},          {"samples", a.samples},
            {"values", a.gpu.values},         {"failed", a.gpu.failed}, {"worst", worst}};
  };
  return {{"function", r.function},
          {"id", r.id},
          {"file", r.file},
          {"driver", r.device.driver_name + " " + r.device.driver_info},
          {"device", r.device.name},
          {"samples", r.samples},
          {"values", j.values},
          {"stats", stats_json(j.stats)},
          {"abs_floor", j.abs_floor},
          {"histogram", histogram_json(j.stats.histogram())},
          {"allowed",
           {{"judge", "interval"},
            {"width_p50_ulp", j.width.percentile(0.5)},
            {"width_p99_ulp", j.width.percentile(0.99)},
            {"width_max_ulp", j.width.max_ulp()},
            {"width_sample_stride", Judgement::kWidthStride},
            {"width_values", j.width_values},
            {"unconstrained", j.unconstrained}}},
          {"used",
           {{"p50_pct", j.usage.percentile(0.5)},
            {"p99_pct", j.usage.percentile(0.99)},
            {"max_pct", j.usage.max_ulp()}}},
          {"failed", j.failed},
          {"failed_nonfinite", j.failed_nonfinite},
          {"spec_verdict", to_string(r.spec_verdict)},
          {"strict",
           {{"verdict", to_string(r.strict_verdict)},
            {"note", r.strict_note},
            {"values", r.strict.values},
            {"failed", r.strict.failed},
            {"worst", samples_json(r.strict.worst)}}},
          {"derived",
           {{"verdict", to_string(r.derived.verdict)},
            {"note", r.derived.note},
            {"samples", r.derived.samples},
            {"underived", r.derived.underived},
            {"values", r.derived.gpu.values},
            {"failed", r.derived.gpu.failed},
            {"unconstrained", r.derived.gpu.unconstrained},
            {"width_p50_ulp", r.derived.gpu.width.percentile(0.5)},
            {"width_p99_ulp", r.derived.gpu.width.percentile(0.99)},
            {"worst", samples_json(r.derived.gpu.worst)},
            {"port",
             {{"verdict", to_string(r.derived.port)},
              {"values", r.derived.port_values.values},
              {"failed", r.derived.port_values.failed},
              {"worst", samples_json(r.derived.port_values.worst)}}}}},
          {"judged_by", r.judged_by()},
          {"against", against_json(r.against)},
          {"worst", samples_json(j.worst)},
          {"largest_errors", samples_json(j.largest)},
          {"closest_to_edge", samples_json(j.closest, true)},
          {"findings", j.findings},
          {"verdict", to_string(r.verdict)},
          {"error", r.error},
          {"wall_s", r.wall_s},
          {"compile_s", r.compile_s},
          {"setup_s", r.setup_s},
          {"dispatch_s", r.dispatch_s},
          {"judge_s", r.judge_s}};
}

}  // namespace

// A file is a path, bytes on Linux, and an error may quote one; the driver's strings are the
// driver's. What the documents are built from is written as valid UTF-8 (schema.h, utf8_text),
// so that dump() cannot throw on it at the end of a run and lose the run's results.
nlohmann::json to_json(const FunctionResult& r, const FunctionUnderTest& f) {
  nlohmann::json record = record_of(r, f);
  make_utf8(record);
  return record;
}

nlohmann::json results_document(
    const RunInfo& run, const DeviceInfo& device,
    const std::vector<std::pair<const FunctionUnderTest*, FunctionResult>>& results) {
  nlohmann::json fns = nlohmann::json::array();
  int passed = 0, failed = 0, errors = 0, missing = 0, skipped = 0;
  for (const auto& [f, r] : results) {
    fns.push_back(to_json(r, *f));
    (r.verdict == Verdict::pass      ? passed
     : r.verdict == Verdict::fail    ? failed
     : r.verdict == Verdict::missing ? missing
     : r.verdict == Verdict::skipped ? skipped
                                     : errors)++;
  }
  return {{"format", "shaderconf-results"},
          {"version", kResultsVersion},
          {"created", run.started},
          {"library_root", utf8_text(run.library_root)},
          {"driver", device_json(device)},
          {"glslang", Compiler::glslang_version()},
          {"summary",
           {{"functions", results.size()},
            {"passed", passed},
            {"missing", missing},
            {"skipped", skipped},
            {"failed", failed},
            {"errors", errors},
            {"wall_s", run.wall_s},
            {"startup_s", run.startup_s}}},
          {"functions", fns}};
}

namespace {

// The temporary files being written, for the signal handler: fixed slots (a handler may not
// allocate or lock), each free (0), being filled (1) or holding a path to remove (2).
constexpr size_t kTempSlots = 16;
struct TempSlot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
TempSlot temp_slots[kTempSlots];
static_assert(std::atomic<int>::is_always_lock_free);

TempSlot* register_temp(const std::string& path) {
  if (path.size() >= PATH_MAX) return nullptr;
  for (auto& s : temp_slots) {
    int expected = 0;
    if (!s.state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(s.path, path.c_str(), path.size() + 1);
    s.state.store(2);
    return &s;
  }
  return nullptr;  // more writers at once than slots: that file is only swept later
}

void unregister_temp(TempSlot* s) {
  if (s) s->state.store(0);
}

extern "C" void remove_temps_and_die(int sig) {
  for (auto& s : temp_slots)
    if (s.state.load() == 2) unlink(s.path);
  // SA_RESETHAND restored the default action; the signal, blocked while this runs, is
  // delivered again on return and ends the process with the status it would have had.
  raise(sig);
}

// Temporary files of `target` left by processes of this machine that no longer run.
void sweep_stale_temps(const std::filesystem::path& target) {
  namespace fs = std::filesystem;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = pid_t(std::stol(digits));
    if (pid != getpid() && kill(pid, 0) == -1 && errno == ESRCH) {
      std::error_code rm;
      fs::remove(it->path(), rm);
    }
  }
}

// 0, or the errno of the write that failed.
int write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t w = write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) return errno;
    p += w;
    n -= size_t(w);
  }
  return 0;
}

// `err` is read before the message is built, which may allocate and so change errno.
[[noreturn]] void fail_write(const std::string& what, const std::string& tmp, int err, int fd, TempSlot* slot) {
  if (fd >= 0) close(fd);
  unlink(tmp.c_str());
  unregister_temp(slot);
  throw Error(what + ": " + std::strerror(err));
}

}  // namespace

void remove_temporary_files_on_signal() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;  // nohup: stays ignored
    struct sigaction sa {};
    sa.sa_handler = remove_temps_and_die;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(sig, &sa, nullptr);
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::string& content,
                           const std::function<void()>& after_partial_write) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  sweep_stale_temps(path);
  const std::string tmp = path.string() + ".tmp." + std::to_string(getpid());
  // Registered before it exists, so that no moment has the file on disk and unknown to the
  // handler; removing a file not yet created does no harm.
  TempSlot* slot = register_temp(tmp);
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (const int err = fd < 0 ? errno : 0) fail_write("cannot create " + tmp, tmp, err, -1, slot);
  const size_t half = after_partial_write ? content.size() / 2 : content.size();
  if (const int err = write_all(fd, content.data(), half)) fail_write("cannot write " + tmp, tmp, err, fd, slot);
  if (after_partial_write) after_partial_write();
  if (const int err = write_all(fd, content.data() + half, content.size() - half))
    fail_write("cannot write " + tmp, tmp, err, fd, slot);
  // On the disk before the rename: otherwise a power loss could leave the new name on an
  // empty file. close() reports errors of delayed writes (NFS, a full disk) too.
  if (const int err = fsync(fd) != 0 ? errno : 0) fail_write("cannot write " + tmp, tmp, err, fd, slot);
  if (const int err = close(fd) != 0 ? errno : 0) fail_write("cannot write " + tmp, tmp, err, -1, slot);
  if (const int err = rename(tmp.c_str(), path.c_str()) != 0 ? errno : 0)
    fail_write("cannot rename " + tmp + " to " + path.string(), tmp, err, -1, slot);
  unregister_temp(slot);
}

std::string iso_time_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace sc
