// The benchmarks' way to start the tool as a process: posix_spawn, never fork. A fork copies
// the page tables of the benchmark process, which the end-to-end benchmarks before it leave
// at gigabytes: in one bench-table record the instance floor read 166 ms in a process benchmark
// run after them against 103 ms in one run before, the fork's copy timed as the tool's. A spawn
// (vfork and exec) costs the same whatever the parent holds.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "harness/core/error.h"
#include "harness/vulkan/context.h"

extern char** environ;

namespace sc::bench {

struct Spawn {
  std::vector<std::string> args;  // after the tool's path
  std::filesystem::path dir;      // empty: this process's
  int out = -1;                   // standard output: a descriptor, or -1 for /dev/null
  // The environment of a floor process: the validation layer enabled through the loader's
  // VK_INSTANCE_LAYERS (or removed), and the loader given lavapipe alone, as `run` gives it.
  enum class Layer { inherit, on, off } layer = Layer::inherit;
};

// Starts the tool; its pid. Standard error goes to /dev/null.
inline pid_t spawn_tool(const Spawn& s) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!s.dir.empty()) posix_spawn_file_actions_addchdir_np(&fa, s.dir.c_str());
  if (s.out >= 0) posix_spawn_file_actions_adddup2(&fa, s.out, 1);
  else posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (s.layer == Spawn::Layer::inherit || std::strncmp(*e, "VK_INSTANCE_LAYERS=", 19) != 0) env.emplace_back(*e);
  if (s.layer != Spawn::Layer::inherit) {
    if (s.layer == Spawn::Layer::on) env.emplace_back("VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation");
    // The ICD `run` restricts the loader to: prepare_environment sets it in this process (where
    // nothing names one), from where it is copied and taken back.
    const bool had = std::getenv("VK_DRIVER_FILES") != nullptr;
    Context::prepare_environment({"", s.layer == Spawn::Layer::on});
    if (const char* d = std::getenv("VK_DRIVER_FILES"); d && !had) {
      env.push_back(std::string("VK_DRIVER_FILES=") + d);
      unsetenv("VK_DRIVER_FILES");
    }
  }
  std::vector<char*> argv{const_cast<char*>(SHADERCONF_TOOL)}, envp;
  for (const auto& a : s.args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, SHADERCONF_TOOL, &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw Error(std::string("cannot start ") + SHADERCONF_TOOL + ": " + std::strerror(rc));
  return pid;
}

// Its exit status once it ends, or -1 where it did not exit (a signal).
inline int exit_status(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace sc::bench
