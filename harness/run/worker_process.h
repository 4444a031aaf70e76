// A forked worker process that reports on a pipe, and can be stopped: `shaderconf run` does
// its device work in one (harness/run/run_session.h). A dispatch that passes its time limit cannot be
// cancelled in Vulkan, and a device abandoned in the process kept computing on the driver's
// threads (lavapipe: six timeouts, 8 -> 50 threads at 190 % CPU, and the functions after them
// slower, into failures of the dispatch-time gate); a worker killed with SIGKILL takes its
// device and every thread of it along.
//
// The parent must not have started a thread when it forks (the child would inherit locks held
// by threads it does not have), and never touches Vulkan itself.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace sc {

// One framed message of a worker: a type letter and its bytes.
struct WorkerMessage {
  char type = 0;
  std::string payload;
};

// Writes one message to the pipe, whole (a worker's end). Throws sc::Error where the parent
// is gone.
void send_message(int fd, char type, std::string_view payload);

class WorkerProcess {
 public:
  using Clock = std::chrono::steady_clock;
  // Forks. The child runs body(fd) with the pipe's write end, then leaves with its return value
  // (exit_process); an exception out of body is printed and is exit 2. The child dies with the
  // parent (PR_SET_PDEATHSIG): a cancelled run leaves no worker computing behind.
  static WorkerProcess start(const std::function<int(int fd)>& body);
  WorkerProcess(WorkerProcess&& o) noexcept;
  WorkerProcess& operator=(WorkerProcess&& o) = delete;
  ~WorkerProcess();  // kills and reaps a worker still running

  enum class Got { message, ended, deadline };
  // The next message, waiting at most until `deadline` (none: as long as it takes). `ended`:
  // the worker closed its end (it exited or died); wait() then says how.
  Got next(WorkerMessage& m, std::optional<Clock::time_point> deadline = std::nullopt);
  // SIGKILL, then reaped: when it returns, the process and all its threads are gone.
  void kill();
  // Reaps the worker (after `ended`); its wait status (sys/wait.h).
  int wait();
  pid_t pid() const { return pid_; }
  bool reaped() const { return reaped_; }

 private:
  WorkerProcess(pid_t pid, int fd) : pid_(pid), fd_(fd) {}
  pid_t pid_ = -1;
  int fd_ = -1;
  bool reaped_ = false;
  int status_ = 0;
  std::string buffer_;  // bytes read but not yet a whole message
};

// "signal 11 (Segmentation fault)" or "exit status 2": how a worker ended, from its status.
std::string describe_wait_status(int status);

}  // namespace sc
