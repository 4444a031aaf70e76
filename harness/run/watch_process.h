// A `shaderconf watch` process seen from outside, as its user sees it: started with its output
// on a pipe, read line by line, ended (SIGTERM) with this object. The watch test
// (tests/test_watch.cpp) and the latency benchmark (bench/bench_watch.cpp) drive it so.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace sc {

class WatchProcess {
 public:
  // `tool`: the shaderconf executable; `env`: variables set for it alone. stderr joins stdout.
  WatchProcess(const std::string& tool, const std::vector<std::string>& args,
               const std::vector<std::pair<std::string, std::string>>& env = {});
  ~WatchProcess();
  WatchProcess(const WatchProcess&) = delete;
  WatchProcess& operator=(const WatchProcess&) = delete;

  bool running() const;  // not ended (a compile error must not end it)
  // The lines read up to and including the first that starts with `prefix` (`line`), waiting
  // at most `timeout`; found false, with what was read, where the process ended first or the
  // time ran out.
  struct Lines {
    bool found = false;
    std::string text, line;
  };
  Lines until(const std::string& prefix, std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace sc
