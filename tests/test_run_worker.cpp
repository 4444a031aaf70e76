// `shaderconf run` does its device work in a worker process (harness/run/run_session.h,
// harness/run/worker_process.h) that is killed when a function passes its time limit: a
// dispatch abandoned in the process kept computing on lavapipe's threads and slowed every
// function after it (issue 26, item 9). The results come back whole through the pipe
// (harness/run/result_wire.h). Also the run's checks of item 10/14: a filter of commas only,
// and the time limit's digits.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "harness/core/error.h"
#include "harness/registry/registry.h"
#include "harness/report/results.h"
#include "harness/run/result_wire.h"
#include "harness/run/worker_process.h"
#include "harness/vulkan/compute.h"
#include "tests/gpu_test.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// The result's bytes

SampleFailure sample(uint64_t k) {
  SampleFailure f;
  f.sample = 1000 + k;
  f.component = int(k % 3);
  const float in[] = {0.25f * float(k), -1.5f, 3e-39f, 7.0f};
  f.inputs.assign(in, in + 4);
  f.gpu = 1.0f + float(k);
  f.reference = 0.999 + double(k);
  f.allowed = {0.5f, 2.0f + float(k), k % 2 == 1};
  f.ulps_from_reference = 17 + k;
  f.ulps_outside = k == 0 ? UINT64_MAX : k;
  f.used_pct = 100 + k;
  return f;
}

void expect_same(const SampleFailure& a, const SampleFailure& b, const std::string& where) {
  EXPECT_EQ(a.sample, b.sample) << where;
  EXPECT_EQ(a.component, b.component) << where;
  EXPECT_EQ(a.inputs.n, b.inputs.n) << where;
  EXPECT_EQ(0, std::memcmp(a.inputs.v.data(), b.inputs.v.data(), sizeof a.inputs.v)) << where;
  EXPECT_EQ(std::memcmp(&a.gpu, &b.gpu, sizeof a.gpu), 0) << where;
  EXPECT_EQ(std::memcmp(&a.reference, &b.reference, sizeof a.reference), 0) << where;
  EXPECT_EQ(a.allowed.first, b.allowed.first) << where;
  EXPECT_EQ(a.allowed.last, b.allowed.last) << where;
  EXPECT_EQ(a.allowed.any, b.allowed.any) << where;
  EXPECT_EQ(a.ulps_from_reference, b.ulps_from_reference) << where;
  EXPECT_EQ(a.ulps_outside, b.ulps_outside) << where;
  EXPECT_EQ(a.used_pct, b.used_pct) << where;
}

// A judgement with something in every field: statistics in the exact buckets, the large ones
// and the non-finite, each list, the findings.
Judgement full_judgement(uint64_t seed) {
  Judgement j;
  j.abs_floor = 0.125 * double(seed + 1);
  for (const uint64_t u : std::initializer_list<uint64_t>{0, 1, 2, 3, 4095, 4096, 123456789, uint64_t(1) << 40, UINT64_MAX - 1})
    for (uint64_t k = 0; k <= seed; ++k) {
      j.stats.add_finite(u + k);
      j.width.add_finite(2 * u + k);
      j.usage.add_finite(u / 3);
    }
  j.stats.add_nonfinite_mismatch();
  j.usage.add_nonfinite_mismatch();
  j.values = 11 + seed;
  j.failed = 3 + seed;
  j.failed_nonfinite = 1 + seed;
  j.unconstrained = 5 + seed;
  j.width_values = 7 + seed;
  for (uint64_t k = 0; k < 3; ++k) j.worst.push_back(sample(k + seed));
  for (uint64_t k = 0; k < 5; ++k) j.largest.push_back(sample(10 + k + seed));
  for (uint64_t k = 0; k < 2; ++k) j.closest.push_back(sample(20 + k + seed));
  j.derived_values = seed % 2 == 0;
  j.findings = {"GlobalUBO.sun_dir: offset 16, expected 32", "", "a line\twith a tab and a\nnewline"};
  return j;
}

void expect_same(const Judgement& a, const Judgement& b, const std::string& where) {
  EXPECT_EQ(a.abs_floor, b.abs_floor) << where;
  EXPECT_EQ(b.allowed_log, nullptr) << where;
  EXPECT_TRUE(ErrorStatsWire::identical(a.stats, b.stats)) << where << ": stats";
  EXPECT_TRUE(ErrorStatsWire::identical(a.width, b.width)) << where << ": width";
  EXPECT_TRUE(ErrorStatsWire::identical(a.usage, b.usage)) << where << ": usage";
  EXPECT_EQ(a.values, b.values) << where;
  EXPECT_EQ(a.failed, b.failed) << where;
  EXPECT_EQ(a.failed_nonfinite, b.failed_nonfinite) << where;
  EXPECT_EQ(a.unconstrained, b.unconstrained) << where;
  EXPECT_EQ(a.width_values, b.width_values) << where;
  for (const auto& [list, x, y] : {std::tuple{"worst", &a.worst, &b.worst}, std::tuple{"largest", &a.largest, &b.largest},
                                   std::tuple{"closest", &a.closest, &b.closest}}) {
    ASSERT_EQ(x->size(), y->size()) << where << ": " << list;
    for (size_t i = 0; i < x->size(); ++i) expect_same((*x)[i], (*y)[i], where + ": " + list + "[" + std::to_string(i) + "]");
  }
  EXPECT_EQ(a.derived_values, b.derived_values) << where;
  EXPECT_EQ(a.findings, b.findings) << where;
}

// Every field of a result, each set to something no default gives, arrives as it was sent:
// what the parent prints, writes and gates is what the worker measured.
TEST(RunWorker, AResultCrossesThePipeWhole) {
  const FunctionUnderTest& f = *Registry::global().find("D_GGX");
  FunctionResult r;
  r.id = "D_GGX";
  r.function = "D_GGX";
  r.file = "common/brdf.glsl";
  r.device = {"llvmpipe (LLVM 15.0.6, 256 bits)", "llvmpipe", "Mesa 22.3.6 (LLVM 15.0.6)", "0.0.1", "1.3.230",
              "MESA_LLVMPIPE", true};
  r.samples = 1048576;
  r.judgement = full_judgement(0);
  r.strict = full_judgement(1);
  r.verdict = Verdict::fail;
  r.spec_verdict = Verdict::pass;
  r.strict_verdict = Verdict::fail;
  r.strict_note = "a note";
  r.derived.verdict = Verdict::pass;
  r.derived.note = "not derivable: OpLoopMerge in a (f.glsl:3) on 2 samples";
  r.derived.samples = 4096;
  r.derived.underived = 2;
  r.derived.gpu = full_judgement(2);
  r.derived.port = Verdict::fail;
  r.derived.port_values = full_judgement(3);
  r.error = std::string("an error with a NUL \0 inside", 28);
  r.wall_s = 1.25;
  r.compile_s = 0.125;
  r.setup_s = 0.0625;
  r.dispatch_s = 0.5;
  r.judge_s = 0.25;

  const std::string bytes = result_to_bytes(r);
  const FunctionResult back = result_from_bytes(bytes);
  EXPECT_EQ(back.id, r.id);
  EXPECT_EQ(back.function, r.function);
  EXPECT_EQ(back.file, r.file);
  EXPECT_EQ(back.device.name, r.device.name);
  EXPECT_EQ(back.device.driver_name, r.device.driver_name);
  EXPECT_EQ(back.device.driver_info, r.device.driver_info);
  EXPECT_EQ(back.device.driver_version, r.device.driver_version);
  EXPECT_EQ(back.device.api_version, r.device.api_version);
  EXPECT_EQ(back.device.driver_id, r.device.driver_id);
  EXPECT_EQ(back.device.signed_zero_inf_nan_preserve_float32, r.device.signed_zero_inf_nan_preserve_float32);
  EXPECT_EQ(back.samples, r.samples);
  expect_same(r.judgement, back.judgement, "judgement");
  expect_same(r.strict, back.strict, "strict");
  EXPECT_EQ(back.verdict, r.verdict);
  EXPECT_EQ(back.spec_verdict, r.spec_verdict);
  EXPECT_EQ(back.strict_verdict, r.strict_verdict);
  EXPECT_EQ(back.strict_note, r.strict_note);
  EXPECT_EQ(back.derived.verdict, r.derived.verdict);
  EXPECT_EQ(back.derived.note, r.derived.note);
  EXPECT_EQ(back.derived.samples, r.derived.samples);
  EXPECT_EQ(back.derived.underived, r.derived.underived);
  expect_same(r.derived.gpu, back.derived.gpu, "derived.gpu");
  EXPECT_EQ(back.derived.port, r.derived.port);
  expect_same(r.derived.port_values, back.derived.port_values, "derived.port_values");
  EXPECT_EQ(back.error, r.error);
  EXPECT_EQ(back.wall_s, r.wall_s);
  EXPECT_EQ(back.compile_s, r.compile_s);
  EXPECT_EQ(back.setup_s, r.setup_s);
  EXPECT_EQ(back.dispatch_s, r.dispatch_s);
  EXPECT_EQ(back.judge_s, r.judge_s);
  // And what the consumers make of it: the record of the results file, the failure report.
  EXPECT_EQ(to_json(back, f).dump(), to_json(r, f).dump());
  EXPECT_EQ(back.report(f), r.report(f));

  // An unset optional verdict stays unset (a function that did not run).
  FunctionResult empty;
  const FunctionResult empty_back = result_from_bytes(result_to_bytes(empty));
  EXPECT_FALSE(empty_back.spec_verdict.has_value());
  EXPECT_FALSE(empty_back.strict_verdict.has_value());
  EXPECT_FALSE(empty_back.derived.verdict.has_value());
  EXPECT_FALSE(empty_back.derived.port.has_value());
  EXPECT_EQ(to_json(empty_back, f).dump(), to_json(empty, f).dump());
  expect_same(empty.judgement, empty_back.judgement, "empty judgement");
  FunctionResult half = r;
  half.strict = Judgement{};
  half.strict.stats.add_nonfinite_mismatch();
  const FunctionResult half_back = result_from_bytes(result_to_bytes(half));
  expect_same(half.strict, half_back.strict, "strict of non-finite values alone");
  expect_same(half.judgement, half_back.judgement, "judgement beside it");

  // Bytes cut short (a worker killed while it wrote) are an error, never a result.
  for (size_t n : {size_t(0), size_t(7), bytes.size() / 2, bytes.size() - 1})
    EXPECT_THROW(result_from_bytes(std::string_view(bytes).substr(0, n)), Error) << n << " bytes";
  EXPECT_THROW(result_from_bytes(bytes + "x"), Error);
}

// ---------------------------------------------------------------------------------------------
// The worker process

bool running(pid_t pid) { return fs::exists("/proc/" + std::to_string(pid)); }

// A worker that goes silent is given up at the deadline, killed and reaped: nothing of it is
// left. One that crashes ends its pipe, and its status names the signal. One that finishes
// delivers every message before its end.
TEST(RunWorker, AWorkerIsKilledAtItsDeadlineAndACrashNamesItsSignal) {
  WorkerProcess silent = WorkerProcess::start([](int fd) {
    send_message(fd, 'S', "begun");
    for (;;) pause();
    return 0;
  });
  WorkerMessage m;
  ASSERT_EQ(silent.next(m), WorkerProcess::Got::message);
  EXPECT_EQ(m.type, 'S');
  EXPECT_EQ(m.payload, "begun");
  const auto t0 = WorkerProcess::Clock::now();
  EXPECT_EQ(silent.next(m, t0 + std::chrono::milliseconds(200)), WorkerProcess::Got::deadline);
  EXPECT_GE(WorkerProcess::Clock::now() - t0, std::chrono::milliseconds(200));
  ASSERT_TRUE(running(silent.pid()));
  silent.kill();
  EXPECT_FALSE(running(silent.pid())) << "pid " << silent.pid() << " is still there (not killed or not reaped)";
  EXPECT_EQ(describe_wait_status(silent.wait()), "signal 9 (Killed)");

  WorkerProcess crash = WorkerProcess::start([](int) {
    raise(SIGSEGV);
    return 0;
  });
  EXPECT_EQ(crash.next(m), WorkerProcess::Got::ended);
  EXPECT_EQ(describe_wait_status(crash.wait()), "signal 11 (Segmentation fault)");

  const std::string big(1 << 20, 'x');  // more than a pipe holds: read while it is written
  WorkerProcess done = WorkerProcess::start([&](int fd) {
    send_message(fd, 'R', big);
    send_message(fd, 'E', {});
    return 3;
  });
  ASSERT_EQ(done.next(m), WorkerProcess::Got::message);
  EXPECT_EQ(m.type, 'R');
  EXPECT_EQ(m.payload, big);
  ASSERT_EQ(done.next(m), WorkerProcess::Got::message);
  EXPECT_EQ(m.type, 'E');
  EXPECT_EQ(done.next(m), WorkerProcess::Got::ended);
  EXPECT_EQ(describe_wait_status(done.wait()), "exit status 3");
}

// ---------------------------------------------------------------------------------------------
// `shaderconf run` with functions that hang

// The tool started with its output read line by line as it comes (a pipe), its pid known: the
// worker processes are its children.
class LiveRun {
 public:
  explicit LiveRun(const std::string& cmd) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe");
    std::fflush(stdout);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], 1);
      dup2(fds[1], 2);
      close(fds[0]);
      close(fds[1]);
      execl("/bin/sh", "sh", "-c", ("exec env " + cmd).c_str(), static_cast<char*>(nullptr));  // env: the tool keeps the pid
      _exit(127);
    }
    close(fds[1]);
    out_ = fdopen(fds[0], "r");
    output_ = "$ " + cmd + "\n";
  }
  ~LiveRun() {
    if (pid_ > 0 && rc_ < 0) {
      kill(pid_, SIGKILL);
      wait();
    }
  }
  // The next line, without its newline; false at the end.
  bool line(std::string& l) {
    char* p = nullptr;
    size_t cap = 0;
    const ssize_t n = getline(&p, &cap, out_);
    if (n > 0) l.assign(p, size_t(n) - (p[n - 1] == '\n'));
    std::free(p);
    if (n > 0) output_ += l + "\n";
    return n > 0;
  }
  // The tool's child processes now.
  std::vector<pid_t> children() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/task/" + std::to_string(pid_) + "/children");
    std::vector<pid_t> out;
    for (pid_t p; in >> p;) out.push_back(p);
    return out;
  }
  int wait() {
    std::string rest;
    while (line(rest)) {
    }
    if (out_) fclose(out_);
    out_ = nullptr;
    int status = 0;
    waitpid(pid_, &status, 0);
    rc_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return rc_;
  }
  const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  std::string output_;
  int rc_ = -1;
};

// A loop that lavapipe's cut of 65,535 iterations does not end in time: the inner loop is cut,
// the outer one goes on for as many again, over 2^20 invocations (minutes).
void make_hang(ScratchLibrary& lib, const std::string& signature, const std::string& start, const std::string& ret) {
  lib.replace("common/brdf.glsl", signature,
              signature + "\n    float sc_x = " + start +
                  ";\n"
                  "    while (sc_x >= 0.0) {\n"
                  "        float sc_y = sc_x;\n"
                  "        while (sc_y >= 0.0) sc_y = sc_y * 1.0000001 + 1.0;\n"
                  "        sc_x = sc_x * 1.0000001 + (sc_y < -1.0 ? 2.0 : 1.0);\n"
                  "    }\n"
                  "    if (sc_x < -1.0) return " + ret + ";\n");
}
void hang_d_ggx(ScratchLibrary& lib) {
  make_hang(lib, "float D_GGX(float NdotH, float roughness) {", "NdotH + roughness", "sc_x");
}

json function_record(const json& doc, const std::string& id) {
  for (const auto& f : doc.at("functions"))
    if (f.at("id") == id) return f;
  ADD_FAILURE() << id << " is not in the results";
  return json::object();
}

json read_json(const fs::path& p) { return json::parse(read_text(p)); }

std::string quick_env() { return "SHADERCONF_CACHE_DIR=off "; }

// Three functions hang before a normal one. Each hung worker is killed, and gone with every
// thread of it when the tool says so: before, the three abandoned dispatches kept computing
// on lavapipe's threads, in the same process, and the normal function's dispatch took 3.6
// times as long. That is checked by the processes, not by the dispatch's time (a timed
// assertion fails on a loaded machine and passes a slow leak): no hung worker is running when
// its line comes, and the normal function after them passes with its statistics the same as
// alone.
TEST(RunWorker, AfterHangsNoHungWorkerIsLeftAndTheNextFunctionIsJudgedAsAlone) {
  SC_SKIP_UNLESS_LAVAPIPE_ENDS_HANGS();
  ScratchLibrary lib;
  hang_d_ggx(lib);
  make_hang(lib, "float V_SmithGGX(float NdotV, float NdotL, float roughness) {", "NdotV + roughness", "sc_x");
  make_hang(lib, "vec3 Fd_Lambert(vec3 diffuse_color) {", "diffuse_color.x", "vec3(sc_x)");
  lib.replace("common/transform.glsl", "vec3 rotate_y(vec3 d, float s, float c) {",
              "vec3 rotate_y(vec3 d, float s, float c) {\n"
              "    float sc_w = d.y;\n"
              "    for (int sc_i = 0; sc_i < 200; ++sc_i) sc_w = sc_w * 0.999 + s;\n"
              "    if (sc_w == 1234.5) return vec3(0.0);\n");
  TempDir out;
  const std::string run = quick_env() + "SHADERCONF_TIMEOUT_S=2 " + tool_path().string() + " run --library-root " +
                          lib.root().string() + " --history off";
  const ToolRun alone = run_command(run + " --filter rotate_y --output " + (out.path() / "alone.json").string());
  ASSERT_EQ(alone.rc, 0) << alone.output;

  LiveRun hung(run + " --filter 'D_GGX,V_SmithGGX,Fd_Lambert,rotate_y' --output " + (out.path() / "hung.json").string());
  std::vector<std::string> killed;
  for (std::string l; hung.line(l);) {
    const std::string mark = " timed out; its worker process ";
    const size_t at = l.find(mark);
    if (at == std::string::npos) continue;
    const pid_t pid = std::atoi(l.c_str() + at + mark.size());
    killed.push_back(l.substr(std::strlen("shaderconf: "), at - std::strlen("shaderconf: ")));
    // Said once the worker is killed and reaped: it must be gone, every thread of it.
    EXPECT_FALSE(running(pid)) << "the worker " << pid << " of " << killed.back() << " is still there:\n" << l;
    EXPECT_NE(l.find("the device work is restarted in a new worker process at the next function"), std::string::npos) << l;
  }
  ASSERT_EQ(hung.wait(), 1) << hung.output();
  EXPECT_EQ(killed, (std::vector<std::string>{"D_GGX", "V_SmithGGX", "Fd_Lambert"})) << hung.output();
  EXPECT_NE(hung.output().find("4 functions, 1 passed, 3 not"), std::string::npos) << hung.output();

  const json doc = read_json(out.path() / "hung.json");
  for (const char* id : {"D_GGX", "V_SmithGGX", "Fd_Lambert"}) {
    const json f = function_record(doc, id);
    EXPECT_EQ(f.value("verdict", ""), "error") << id;
    EXPECT_NE(f.value("error", "").find(std::string("time limit: ") + id + " did not finish within its time limit of 2 s"),
              std::string::npos) << f.value("error", "");
  }
  const json after = function_record(doc, "rotate_y"), before = function_record(read_json(out.path() / "alone.json"), "rotate_y");
  EXPECT_EQ(after.value("verdict", ""), "pass") << hung.output();
  for (const char* key : {"samples", "stats", "histogram", "strict"})
    EXPECT_EQ(after.value(key, json()), before.value(key, json())) << "rotate_y's " << key << " after the hangs";
}

// The tool's worker, once the run has begun (its header printed): the child that runs the
// tool's own binary (the tool also starts git, briefly).
pid_t worker_of(LiveRun& run) {
  for (std::string l; run.line(l);)
    if (l.rfind("function ", 0) == 0) {
      std::vector<pid_t> workers;
      std::error_code ec;
      for (const pid_t p : run.children())
        if (fs::equivalent(fs::read_symlink("/proc/" + std::to_string(p) + "/exe", ec), tool_path(), ec)) workers.push_back(p);
      if (workers.size() == 1) return workers.front();
      ADD_FAILURE() << "the tool has " << workers.size() << " worker processes, not one";
      return -1;
    }
  ADD_FAILURE() << "the run ended before its header:\n" << run.output();
  return -1;
}

// A worker that crashes (a driver's fault in a shader) is the error of the function it ran,
// with the signal; the run goes on in a new worker, repeats included.
TEST(RunWorker, AWorkerThatCrashesIsItsFunctionsErrorAndTheRunGoesOn) {
  SC_SKIP_UNLESS_LAVAPIPE_ENDS_HANGS();  // D_GGX is made to hang
  ScratchLibrary lib;
  hang_d_ggx(lib);  // holds the worker in D_GGX while the signal comes
  TempDir out;
  LiveRun run(quick_env() + "SHADERCONF_TIMEOUT_S=60 " + tool_path().string() + " run --library-root " +
              lib.root().string() + " --history off --filter 'D_GGX,rotate_y' --repeat 2 --output " +
              (out.path() / "r.json").string());
  const pid_t worker = worker_of(run);
  ASSERT_GT(worker, 0);
  ASSERT_EQ(kill(worker, SIGSEGV), 0);
  EXPECT_EQ(run.wait(), 1) << run.output();
  EXPECT_NE(run.output().find("the worker process " + std::to_string(worker) +
                              " died running D_GGX (signal 11 (Segmentation fault)); the device work is restarted"),
            std::string::npos) << run.output();
  EXPECT_NE(run.output().find("2 functions, 1 passed, 1 not"), std::string::npos) << run.output();
  const json doc = read_json(out.path() / "r.json");
  EXPECT_EQ(doc.value("repeat", 0), 2);
  const json d = function_record(doc, "D_GGX");
  EXPECT_EQ(d.value("verdict", ""), "error");
  EXPECT_NE(d.value("error", "").find("the worker process died running D_GGX (signal 11 (Segmentation fault))"),
            std::string::npos) << d.dump(1);
  EXPECT_EQ(function_record(doc, "rotate_y").value("verdict", ""), "pass");
  size_t rows = 0;
  for (size_t at = run.output().find("\nrotate_y "); at != std::string::npos; at = run.output().find("\nrotate_y ", at + 1)) ++rows;
  EXPECT_EQ(rows, 2u) << "rotate_y is run twice (--repeat 2) by the new worker:\n" << run.output();
}

// A worker that stops reporting (stuck outside a dispatch wait, where its own limit does not
// reach: here stopped by a signal) is killed by the tool at twice the time limit.
TEST(RunWorker, AWorkerThatGoesSilentIsKilledAtTwiceTheLimit) {
  SC_SKIP_UNLESS_LAVAPIPE_ENDS_HANGS();  // D_GGX is made to hang
  ScratchLibrary lib;
  hang_d_ggx(lib);
  TempDir out;
  LiveRun run(quick_env() + "SHADERCONF_TIMEOUT_S=2 " + tool_path().string() + " run --library-root " +
              lib.root().string() + " --history off --filter 'D_GGX,rotate_y' --output " + (out.path() / "r.json").string());
  const pid_t worker = worker_of(run);
  ASSERT_GT(worker, 0);
  ASSERT_EQ(kill(worker, SIGSTOP), 0);
  EXPECT_EQ(run.wait(), 1) << run.output();
  EXPECT_FALSE(running(worker));
  EXPECT_NE(run.output().find("D_GGX did not finish within twice its time limit; its worker process " +
                              std::to_string(worker) + " was killed"),
            std::string::npos) << run.output();
  const json d = function_record(read_json(out.path() / "r.json"), "D_GGX");
  EXPECT_NE(d.value("error", "").find("gave no result in twice that time and was killed"), std::string::npos) << d.dump(1);
  EXPECT_EQ(function_record(read_json(out.path() / "r.json"), "rotate_y").value("verdict", ""), "pass");
}

// ---------------------------------------------------------------------------------------------
// Item 10/14: the run's options and variables

size_t lines_after_command(const ToolRun& r) {
  size_t n = 0;
  for (size_t at = r.output.find('\n'); at != std::string::npos && at + 1 < r.output.size(); at = r.output.find('\n', at + 1))
    ++n;
  return n;
}

void expect_usage_error(const std::string& cmd, const std::string& names) {
  const ToolRun r = run_command(cmd);
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_EQ(lines_after_command(r), 1u) << "not one line:\n" << r.output;
  EXPECT_NE(r.output.find(names), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("shaderconf run:"), std::string::npos) << "the suite ran:\n" << r.output;
}

// A filter of commas names no pattern, which selected every function.
TEST(RunWorker, AFilterOfCommasIsRefused) {
  for (const char* filter : {",", ",,,"}) {
    expect_usage_error(tool_path().string() + " run --max-samples 256 --history off --filter '" + filter + "'", "--filter");
    expect_usage_error(tool_path().string() + " list --filter '" + std::string(filter) + "'", "--filter");
  }
}

// The time limit is digits with an optional fraction: strtod also took a leading space, hex
// and exponents.
TEST(RunWorker, TheTimeLimitIsDigits) {
  for (const char* bad : {" 5", "5 ", "0x10", "1e1", "+5", "-5", ".5", "5.", "2.5.1", "٣"}) {
    setenv("SHADERCONF_TIMEOUT_S", bad, 1);
    EXPECT_THROW(time_limit_seconds(), Error) << "SHADERCONF_TIMEOUT_S='" << bad << "'";
  }
  for (const auto& [good, seconds] : {std::pair{"5", 5.0}, std::pair{"2.5", 2.5}, std::pair{"0.25", 0.25}, std::pair{"86400", 86400.0}}) {
    setenv("SHADERCONF_TIMEOUT_S", good, 1);
    EXPECT_EQ(time_limit_seconds(), seconds) << good;
  }
  unsetenv("SHADERCONF_TIMEOUT_S");
  for (const std::string& bad : {std::string(" 5"), std::string("0x10")})
    expect_usage_error("SHADERCONF_TIMEOUT_S='" + bad + "' " + tool_path().string() +
                           " run --filter Fd_Lambert --max-samples 256 --history off",
                       "SHADERCONF_TIMEOUT_S='" + bad + "'");
}

}  // namespace
}  // namespace sc::testing
