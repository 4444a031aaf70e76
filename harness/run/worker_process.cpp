#include "harness/run/worker_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>

#include "harness/core/error.h"
#include "harness/vulkan/context.h"

namespace sc {

namespace {

// A message on the pipe: its type letter, its length (native byte order: the reader is the
// same binary) and its bytes.
constexpr size_t kHeader = 1 + sizeof(uint64_t);

void write_all(int fd, const char* p, size_t n) {
  while (n) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) throw Error(std::string("a worker cannot report to its parent: ") + std::strerror(errno));
    p += k;
    n -= size_t(k);
  }
}

}  // namespace

void send_message(int fd, char type, std::string_view payload) {
  char header[kHeader];
  header[0] = type;
  const uint64_t n = payload.size();
  std::memcpy(header + 1, &n, sizeof n);
  // One buffer, one write where the pipe takes it: a small message is never split around a
  // kill.
  std::string frame(header, kHeader);
  frame.append(payload);
  write_all(fd, frame.data(), frame.size());
}

WorkerProcess WorkerProcess::start(const std::function<int(int fd)>& body) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw Error(std::string("cannot make a worker's pipe: ") + std::strerror(errno));
  // What the parent printed so far is printed once, not again by the child at its exit.
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    throw Error(std::string("cannot start a worker process: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    close(fds[0]);
    // A parent that is killed takes its worker along (the worker's dispatches would otherwise
    // go on computing, with nobody to read them).
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(2);  // the parent died before the line above
    int rc = 2;
    try {
      rc = body(fds[1]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "shaderconf: worker process: %s\n", e.what());
    }
    close(fds[1]);
    exit_process(rc);
  }
  close(fds[1]);
  return WorkerProcess(pid, fds[0]);
}

WorkerProcess::WorkerProcess(WorkerProcess&& o) noexcept
    : pid_(o.pid_), fd_(o.fd_), reaped_(o.reaped_), status_(o.status_), buffer_(std::move(o.buffer_)) {
  o.pid_ = -1;
  o.fd_ = -1;
}

WorkerProcess::~WorkerProcess() {
  if (pid_ > 0 && !reaped_) kill();
  if (fd_ >= 0) close(fd_);
}

WorkerProcess::Got WorkerProcess::next(WorkerMessage& m, std::optional<Clock::time_point> deadline) {
  for (;;) {
    if (buffer_.size() >= kHeader) {
      uint64_t n = 0;
      std::memcpy(&n, buffer_.data() + 1, sizeof n);
      if (buffer_.size() - kHeader >= n) {
        m.type = buffer_[0];
        m.payload = buffer_.substr(kHeader, size_t(n));
        buffer_.erase(0, kHeader + size_t(n));
        return Got::message;
      }
    }
    if (fd_ < 0) return Got::ended;
    int timeout_ms = -1;
    if (deadline) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(*deadline - Clock::now()).count();
      if (left <= 0) return Got::deadline;
      timeout_ms = int(std::min<long long>(left, 1 << 30));
    }
    pollfd p{fd_, POLLIN, 0};
    const int ready = poll(&p, 1, timeout_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) throw Error(std::string("cannot wait for the worker process: poll: ") + std::strerror(errno));
    if (ready == 0) continue;  // the deadline, checked above
    char chunk[1 << 16];
    const ssize_t k = ::read(fd_, chunk, sizeof chunk);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {  // closed: the worker exited or died (an unfinished message is dropped)
      close(fd_);
      fd_ = -1;
      buffer_.clear();
      return Got::ended;
    }
    buffer_.append(chunk, size_t(k));
  }
}

void WorkerProcess::kill() {
  if (pid_ <= 0 || reaped_) return;
  ::kill(pid_, SIGKILL);
  wait();
}

int WorkerProcess::wait() {
  if (pid_ <= 0 || reaped_) return status_;
  while (waitpid(pid_, &status_, 0) < 0 && errno == EINTR) {
  }
  reaped_ = true;
  if (fd_ >= 0) {
    close(fd_);
    fd_ = -1;
  }
  return status_;
}

std::string describe_wait_status(int status) {
  if (WIFSIGNALED(status))
    return "signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  return "wait status " + std::to_string(status);
}

}  // namespace sc
