// Whole processes people wait for (issue 30), timed from outside as a user or CI sees them:
// the whole suite's `run`, and the pull-request gate of a change to common/brdf.glsl. Each has
// the floor beside it in bench-table (BM_ProcessVulkanInstanceFloor, of the same run). The
// validation layer is on where installed, as in a user's run. One untimed run first, so that
// the SPIR-V cache and Mesa's shader cache are warm, as in a CI job that keeps them.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Starts the tool with `args` in `dir`, its standard error to /dev/null and its standard
// output to `out` (a descriptor; -1: /dev/null).
pid_t start_tool(const std::vector<std::string>& args, const fs::path& dir, int out) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(126);
    if (!freopen("/dev/null", "w", stderr)) _exit(126);
    if (out >= 0 ? dup2(out, 1) < 0 : !freopen("/dev/null", "w", stdout)) _exit(126);
    std::vector<char*> argv{const_cast<char*>(SHADERCONF_TOOL)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(SHADERCONF_TOOL, argv.data());
    _exit(127);
  }
  return pid;
}

int exit_status(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs the tool with `args` in `dir`, its output to /dev/null; its exit status, or -1.
int run_tool(const std::vector<std::string>& args, const fs::path& dir = fs::current_path()) {
  return exit_status(start_tool(args, dir, -1));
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
TimedRun run_tool_timed(const std::vector<std::string>& args) {
  int fds[2];
  // Close-on-exec: the tool holds only its standard output (dup2 clears the flag on it).
  if (pipe2(fds, O_CLOEXEC) != 0) return {};
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = start_tool(args, fs::current_path(), fds[1]);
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
      if (header && r.first_row_s < 0)
        r.first_row_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
