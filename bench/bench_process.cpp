// Whole processes people wait for (issue 30), timed from outside as a user or CI sees them:
// the whole suite's `run`, and the pull-request gate of a change to common/brdf.glsl. Each has
// the floor beside it in bench-table (BM_ProcessVulkanInstanceFloor, of the same run; the first
// row's also in turn with it, BM_ProcessFirstRowBesideFloor). The
// validation layer is on where installed, as in a user's run. One untimed run first, so that
// the SPIR-V cache and Mesa's shader cache are warm, as in a CI job that keeps them.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/spawn_tool.h"

namespace {

using sc::bench::exit_status;
using sc::bench::Spawn;
using sc::bench::spawn_tool;

namespace fs = std::filesystem;

// Runs the tool with `args` in `dir`, its output to /dev/null; its exit status, or -1.
int run_tool(const std::vector<std::string>& args, const fs::path& dir = fs::current_path()) {
  return exit_status(spawn_tool({args, dir}));
}

// Runs the tool with `args`, its standard output on a pipe read here: its exit status, and
// the seconds from the fork to the first row of `run`'s table (the line after its header,
// "function ..."), as the user sees the first result appear; -1 where none came. Timed from
// outside because the run's own startup_s counts from the process's start time in
// /proc/self/stat, which is in clock ticks (10 ms here): it overstates by up to a tick.
struct TimedRun {
  int rc = -1;
  double first_row_s = -1;
};
// `stop_at_first_row`: the tool is killed there (its exit status is then not asked for).
TimedRun run_tool_timed(const std::vector<std::string>& args, bool stop_at_first_row = false) {
  int fds[2];
  // Close-on-exec: the tool holds only its standard output (dup2 clears the flag on it).
  if (pipe2(fds, O_CLOEXEC) != 0) return {};
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = spawn_tool({args, {}, fds[1]});
  close(fds[1]);
  TimedRun r;
  std::string line;
  bool header = false;
  char buf[4096];
  for (ssize_t got; (got = read(fds[0], buf, sizeof buf)) > 0;)
    for (ssize_t i = 0; i < got; ++i) {
      if (buf[i] != '\n') {
        line += buf[i];
        continue;
      }
      if (header && r.first_row_s < 0) {
        r.first_row_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (stop_at_first_row) {
          kill(pid, SIGKILL);
          break;
        }
      }
      header = header || line.rfind("function ", 0) == 0;
      line.clear();
    }
  close(fds[0]);
  r.rc = exit_status(pid);
  return r;
}

int sh(const std::string& cmd) { return std::system(cmd.c_str()); }

struct Scratch {
  fs::path dir;
  Scratch() {
    char t[] = "/tmp/shaderconf-bench-XXXXXX";
    dir = mkdtemp(t);
  }
  ~Scratch() { fs::remove_all(dir); }
};

double seconds_field(const fs::path& results, const char* key) {
  std::ifstream f(results);
  return nlohmann::json::parse(f)["summary"][key].get<double>();
}

// `shaderconf run` of the whole suite (every function of glsl/, ported and code-declared), as
// the README's main job runs it; counters: its first result as the run reports it
// (startup_s) and as its output shows it, timed from the fork (run_tool_timed).
void BM_ProcessWholeSuite(benchmark::State& state) {
  Scratch s;
  const std::string out = (s.dir / "r.json").string();
  const std::vector<std::string> args{"run", "--library-root", SHADERCONF_SOURCE_DIR "/glsl", "--output", out,
                                      "--history", "off"};
  if (run_tool(args) != 0) return state.SkipWithError("the warm-up run did not pass");
  double first = 0, row = 0;
  for (auto _ : state) {
    const TimedRun r = run_tool_timed(args);
    if (r.rc != 0 || r.first_row_s < 0) return state.SkipWithError("the whole suite did not pass");
    first += seconds_field(out, "startup_s");
    row += r.first_row_s;
  }
  state.counters["start_to_first_result_s"] = first / double(state.iterations());
  state.counters["fork_to_first_row_s"] = row / double(state.iterations());
}
BENCHMARK(BM_ProcessWholeSuite)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The whole suite's first row and the instance floor, in turn: each iteration starts the floor
// (`shaderconf devices`, the loader given lavapipe alone and the validation layer, as
// BM_ProcessVulkanInstanceFloor) and times it to its exit, then starts the whole suite's `run`
// and times it to its table's first row, and kills it there (its worker goes with it:
// PR_SET_PDEATHSIG). In turn, because the floor drifts by more than the figure's margin
// between benchmarks of one record (101 to 120 ms within one session here), and each process
// starts from the same state: not after a whole suite's 2.4 s of load, as BM_ProcessWholeSuite's
// second and third. Counters: the medians of both and of their difference per iteration.
void BM_ProcessFirstRowBesideFloor(benchmark::State& state) {
  Scratch s;
  const std::string out = (s.dir / "r.json").string();
  const std::vector<std::string> args{"run", "--library-root", SHADERCONF_SOURCE_DIR "/glsl", "--output", out,
                                      "--history", "off"};
  if (run_tool(args) != 0) return state.SkipWithError("the warm-up run did not pass");
  std::vector<double> floor, row, gap;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = spawn_tool({{"devices"}, {}, -1, Spawn::Layer::on});
    if (exit_status(pid) != 0) return state.SkipWithError("shaderconf devices failed");
    floor.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const TimedRun r = run_tool_timed(args, true);
    if (r.first_row_s < 0) return state.SkipWithError("the whole suite printed no row");
    row.push_back(r.first_row_s);
    gap.push_back(row.back() - floor.back());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  };
  state.counters["floor_s"] = median(floor);
  state.counters["first_row_s"] = median(row);
  state.counters["first_row_over_floor_s"] = median(gap);
}
BENCHMARK(BM_ProcessFirstRowBesideFloor)->Unit(benchmark::kMillisecond)->Iterations(15)->UseRealTime();

// The pull request of one BRDF change: a renderer-like checkout (glsl/ committed in a scratch
// git repository) whose common/brdf.glsl gains a comment, and `gate --since HEAD` against the
// committed lavapipe baseline, outputs included (results, JUnit, Markdown comment). Every
// function whose kernel includes brdf.glsl is affected (15 on this repository).
void BM_ProcessGateSinceBrdfChange(benchmark::State& state) {
  Scratch s;
  const fs::path repo = s.dir / "renderer";
  fs::create_directories(repo);
  fs::copy(SHADERCONF_SOURCE_DIR "/glsl", repo / "glsl", fs::copy_options::recursive);
  const std::string git = "git -C " + repo.string() + " -c user.name=bench -c user.email=bench@localhost ";
  if (sh(git + "init -q") || sh(git + "add -A") || sh(git + "commit -q -m base"))
    return state.SkipWithError("git could not make the scratch repository");
  {
    std::ofstream brdf(repo / "glsl" / "common" / "brdf.glsl", std::ios::app);
    brdf << "\n// A comment: the pull request's change.\n";
  }
  const fs::path out = s.dir / "out";
  fs::create_directories(out);
  const std::vector<std::string> args{"gate", "--since", "HEAD", "--library-root", (repo / "glsl").string(),
                                      "--baseline", SHADERCONF_SOURCE_DIR "/golden/baseline", "--history", "off",
                                      "--output", (out / "results.json").string(), "--junit",
                                      (out / "gate.xml").string(), "--markdown", (out / "comment.md").string()};
  if (run_tool(args, repo) != 0) return state.SkipWithError("the warm-up gate did not pass");
  for (auto _ : state) {
    if (run_tool(args, repo) != 0) return state.SkipWithError("the gate did not pass");
  }
  std::ifstream f(out / "results.json");
  state.counters["functions"] = double(nlohmann::json::parse(f)["functions"].size());
}
BENCHMARK(BM_ProcessGateSinceBrdfChange)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

}  // namespace
