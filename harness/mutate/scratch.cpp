#include "harness/mutate/scratch.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "harness/compile/library_config.h"
#include "harness/core/error.h"

namespace sc {

namespace fs = std::filesystem;

namespace {

std::string read_small_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return in ? s.str() : std::string();
}

// Field 22 of /proc/PID/stat, the start time in clock ticks after boot; empty if none. The
// command name (field 2) is in parentheses and may hold spaces and parentheses itself: the
// fields are counted after its last ')'.
std::string start_time(pid_t pid) {
  const std::string stat = read_small_file("/proc/" + std::to_string(pid) + "/stat");
  const size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return {};
  std::istringstream fields(stat.substr(paren + 1));
  std::string f;
  for (int field = 3; field <= 22; ++field)
    if (!(fields >> f)) return {};
  return f;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string boot_id() { return trimmed(read_small_file("/proc/sys/kernel/random/boot_id")); }

std::string pid_namespace() {
  std::error_code ec;
  const fs::path ns = fs::read_symlink("/proc/self/ns/pid", ec);
  return ec ? std::string() : ns.string();
}

// The record's "key=value" lines.
std::string field(const std::string& record, const std::string& key) {
  std::istringstream in(record);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  return {};
}

// INT, TERM and HUP held back while the directory exists without its janitor: a signal there
// would end the run with nobody to remove it. Delivered when released.
class HeldSignals {
 public:
  HeldSignals() {
    sigset_t held;
    sigemptyset(&held);
    for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&held, s);
    pthread_sigmask(SIG_BLOCK, &held, &before_);
  }
  ~HeldSignals() { release(); }
  void release() {
    if (held_) pthread_sigmask(SIG_SETMASK, &before_, nullptr);
    held_ = false;
  }
  const sigset_t& before() const { return before_; }

 private:
  sigset_t before_;
  bool held_ = true;
};

[[noreturn]] void copy_failed(const std::string& what, const fs::path& p, const std::error_code& ec) {
  throw Error("cannot copy the library to its scratch directory: " + what + " " + p.string() + ": " + ec.message());
}

}  // namespace

std::vector<std::string> copy_regular_tree(const fs::path& from, const fs::path& to) {
  std::vector<std::string> skipped;
  std::error_code ec;
  // Owner read, write and search on every directory (the copy is written into and, at the end,
  // emptied), owner read and write on every file (a mutant is written over it).
  auto make_dir = [&](const fs::path& d) {
    if (!fs::create_directory(d, ec) || ec) copy_failed("cannot make", d, ec);
    fs::permissions(d, fs::perms::owner_all, fs::perm_options::add, ec);
    if (ec) copy_failed("cannot make writable", d, ec);
  };
  make_dir(to);
  fs::path last = from;  // where an error of the walk itself is
  fs::recursive_directory_iterator it(from, fs::directory_options::none, ec);
  if (ec) copy_failed("cannot read", from, ec);
  for (const fs::recursive_directory_iterator end; it != end; it.increment(ec)) {
    if (ec) break;
    last = it->path();
    const fs::path rel = it->path().lexically_relative(from), target = to / rel;
    // The entry itself, not what a link names: the iterator recurses into no linked directory
    // (no follow_directory_symlink). A link to a regular file is copied as that file's
    // content, since `run` reads the library's files through their links and a kernel's
    // include resolves through them: skipping it would make its functions unjudgeable here
    // alone. Links to directories, loops, dangling links, devices and pipes are left out.
    const fs::file_status st = it->symlink_status(ec);
    if (ec) copy_failed("cannot read", it->path(), ec);
    std::error_code target_ec;
    const bool linked_file = fs::is_symlink(st) && fs::is_regular_file(fs::status(it->path(), target_ec)) && !target_ec;
    if (fs::is_directory(st) && it->path().filename() == ".git") {
      it.disable_recursion_pending();  // a repository's objects: no library file, often most of the bytes
    } else if (fs::is_directory(st)) {
      make_dir(target);
    } else if (fs::is_regular_file(st) || linked_file) {
      if (!fs::copy_file(it->path(), target, ec) || ec) copy_failed("cannot copy", it->path(), ec);
      fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::add, ec);
      if (ec) copy_failed("cannot make writable", target, ec);
    } else {
      skipped.push_back(rel.generic_string());
    }
  }
  if (ec) copy_failed("cannot read", last, ec);
  std::sort(skipped.begin(), skipped.end());
  return skipped;
}

std::string owner_record(pid_t pid) {
  const std::string start = start_time(pid), boot = boot_id(), ns = pid_namespace();
  if (start.empty() || boot.empty() || ns.empty()) return {};
  return "pid=" + std::to_string(pid) + "\nstart_time=" + start + "\nboot_id=" + boot + "\npid_namespace=" + ns + "\n";
}

bool owner_is_gone(const std::string& record) {
  const std::string pid = field(record, "pid"), start = field(record, "start_time"), boot = field(record, "boot_id"),
                    ns = field(record, "pid_namespace");
  if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos || start.empty() ||
      boot.empty() || ns.empty())
    return false;  // not a record: cannot tell
  if (boot != boot_id()) return true;       // the machine restarted since
  if (ns != pid_namespace()) return false;  // its pids are not ours to look up
  return start_time(pid_t(std::stol(pid))) != start;  // none, or another process of that pid
}

std::vector<fs::path> remove_stale_scratch(const fs::path& tmp) {
  std::vector<fs::path> removed;
  const std::string prefix = ScratchLibrary::kPrefix;
  std::error_code ec;
  for (fs::directory_iterator it(tmp, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code e;
    if (name.compare(0, prefix.size(), prefix) != 0 || !fs::is_directory(it->symlink_status(e))) continue;
    const fs::path owner = it->path() / ScratchLibrary::kOwnerFile;
    bool stale = false;
    if (fs::exists(owner, e)) {
      stale = owner_is_gone(read_small_file(owner));
    } else {
      const auto made = fs::last_write_time(it->path(), e);
      // A run writes its owner a moment after making the directory: one without is a copy of an
      // older shaderconf, which wrote none, and may still run; after a day it is taken as left.
      stale = !e && fs::file_time_type::clock::now() - made > std::chrono::hours(24);
    }
    if (stale && fs::remove_all(it->path(), e) != static_cast<std::uintmax_t>(-1) && !e) removed.push_back(it->path());
  }
  return removed;
}

ScratchLibrary::ScratchLibrary(const fs::path& library, const LibraryConfig& config) {
  std::error_code ec;
  const fs::path tmp = fs::temp_directory_path(ec);
  if (ec) throw Error("no directory for the scratch copy: " + ec.message() + " (TMPDIR names none?)");
  owner_ = getpid();
  HeldSignals held;
  std::string name = (tmp / (std::string(kPrefix) + "XXXXXX")).string();
  if (!mkdtemp(name.data()))
    throw Error("cannot make a scratch directory in " + tmp.string() + ": " + std::strerror(errno));
  dir_ = name;
  try {
    start_janitor();
    // Written whole under another name and renamed: the sweep reads a complete record or none.
    const std::string record = owner_record(owner_);
    const fs::path part = dir_ / (std::string(kOwnerFile) + ".part");
    {
      std::ofstream out(part, std::ios::binary);
      out << record;
      if (!out.flush()) throw Error("cannot write " + part.string());
    }
    fs::rename(part, dir_ / kOwnerFile);
    held.release();  // from here a signal ends the run and the janitor removes the directory

    skipped_ = copy_regular_tree(library, this->library());
    // The copy's shaderconf.json names its include directories as the original's resolve. It
    // is written from the file the original's configuration was read from, a link included.
    if (!config.path.empty()) {
      const fs::path copy = this->library() / LibraryConfig::kFileName;
      nlohmann::json doc = nlohmann::json::parse(read_small_file(config.path));
      nlohmann::json dirs = nlohmann::json::array();
      for (const fs::path& d : config.include_dirs) {
        const fs::path rel = d.lexically_relative(library);
        const bool inside = !rel.empty() && *rel.begin() != "..";
        dirs.push_back((inside ? this->library() / rel : d).lexically_normal().string());
      }
      if (doc.contains("include_dirs")) doc["include_dirs"] = dirs;
      std::erase(skipped_, std::string(LibraryConfig::kFileName));
      fs::remove(copy, ec);
      std::ofstream out(copy, std::ios::binary | std::ios::trunc);
      out << doc.dump(2) << "\n";
      if (!out.flush()) throw Error("cannot write " + copy.string());
    }
  } catch (...) {
    remove();
    throw;
  }
}

ScratchLibrary::~ScratchLibrary() { remove(); }

void ScratchLibrary::start_janitor() {
  int sv[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw Error(std::string("cannot start the scratch directory's janitor: socketpair: ") + std::strerror(errno));
  // Everything the child needs is made before fork(): after it, only async-signal-safe calls.
  // rm is tried a few times: a worker killed with the run may still be ending.
  const std::string script = "read x; [ \"$x\" = done ] && exit 0; "
                             "for i in 1 2 3 4 5; do rm -rf -- \"$1\" 2>/dev/null && exit 0; sleep 1; done; exit 1";
  const std::string dir = dir_.string();
  const char* argv[] = {"/bin/sh", "-c", script.c_str(), "sh", dir.c_str(), nullptr};
  sigset_t unblocked;
  sigemptyset(&unblocked);
  const pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;
    close(sv[0]);
    close(sv[1]);
    throw Error(std::string("cannot start the scratch directory's janitor: fork: ") + std::strerror(err));
  }
  if (pid == 0) {
    setsid();
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &ignore, nullptr);
    pthread_sigmask(SIG_SETMASK, &unblocked, nullptr);
    dup2(sv[1], 0);
    const int null = open("/dev/null", O_RDWR);
    if (null >= 0) {
      dup2(null, 1);
      dup2(null, 2);
    }
    close_range(3, ~0u, 0);  // holds no pipe of the run's open (a reader would wait for it)
    if (chdir("/") != 0) _exit(127);
    execv(argv[0], const_cast<char* const*>(argv));
    _exit(127);
  }
  close(sv[1]);
  janitor_ = pid;
  janitor_socket_ = sv[0];
}

void ScratchLibrary::in_forked_child() const {
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != owner_) _exit(2);  // the parent died before the line above
  if (janitor_socket_ >= 0) close(janitor_socket_);
}

void ScratchLibrary::remove() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
  if (janitor_socket_ >= 0) {
    // "done" only where the directory is gone; else the janitor tries in its turn.
    if (!ec && !fs::exists(dir_, ec)) send(janitor_socket_, "done\n", 5, MSG_NOSIGNAL);
    close(janitor_socket_);
    janitor_socket_ = -1;
  }
  if (janitor_ > 0) {
    while (waitpid(janitor_, nullptr, 0) < 0 && errno == EINTR) {
    }
    janitor_ = -1;
  }
}

}  // namespace sc
