// write_file_atomically (harness/report/results.h): errors give the real cause, an interrupted write
// leaves the old file and no temporary file, and temporary files of dead writers are swept.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "harness/core/error.h"
#include "harness/report/results.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string error_of(const fs::path& path) {
  try {
    write_file_atomically(path, "{}\n");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(WriteFileAtomically, ErrorsGiveTheRealCause) {
  TempDir tmp;
  // The rename fails: the target is a directory that is not empty.
  fs::create_directories(tmp.path() / "results.json" / "inside");
  const std::string rename = error_of(tmp.path() / "results.json");
  EXPECT_NE(rename.find("cannot rename"), std::string::npos) << rename;
  EXPECT_NE(rename.find("Is a directory"), std::string::npos) << rename;
  EXPECT_EQ(rename.find("Success"), std::string::npos) << rename;
  // The temporary file cannot be created: its directory is a file.
  std::ofstream(tmp.path() / "file") << "x";
  const std::string create = error_of(tmp.path() / "file" / "results.json");
  EXPECT_NE(create.find("Not a directory"), std::string::npos) << create;
  EXPECT_EQ(names_in(tmp.path()), (std::vector<std::string>{"file", "results.json"})) << "a temporary file was left";
}

// A child writes half of a new version, then gets SIGTERM (as from `kill` or CI's timeout):
// it dies of the signal, the old file is intact and no temporary file is left.
TEST(WriteFileAtomically, ASignalHalfWayLeavesTheOldFileAndNoTemporary) {
  for (int sig : {SIGTERM, SIGINT}) {
    TempDir tmp;
    const fs::path target = tmp.path() / "results.json";
    write_file_atomically(target, "old\n");
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      remove_temporary_files_on_signal();
      try {
        write_file_atomically(target, std::string(1 << 20, 'n'), [sig] { raise(sig); });
      } catch (...) {
      }
      _exit(0);  // not reached: the signal ends the process
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    EXPECT_EQ(read_text(target), "old\n");
    EXPECT_EQ(names_in(tmp.path()), (std::vector<std::string>{"results.json"})) << "signal " << sig;
  }
}

// A writer killed with SIGKILL runs no handler: its temporary file goes with the next write
// of the same path, once that pid is gone; a live writer's stays.
TEST(WriteFileAtomically, TemporaryFilesOfDeadWritersAreSwept) {
  TempDir tmp;
  const fs::path target = tmp.path() / "results.json";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    write_file_atomically(target, std::string(1 << 16, 'k'), [] { raise(SIGKILL); });
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);  // reaped: the pid is free
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  const std::string dead = "results.json.tmp." + std::to_string(child);
  const std::string alive = "results.json.tmp." + std::to_string(getppid());
  ASSERT_EQ(names_in(tmp.path()), (std::vector<std::string>{dead})) << "the killed writer left no temporary file to sweep";
  std::ofstream(tmp.path() / alive) << "in flight";
  write_file_atomically(target, "new\n");
  EXPECT_EQ(names_in(tmp.path()), (std::vector<std::string>{"results.json", alive}));
  EXPECT_EQ(read_text(target), "new\n");
}

}  // namespace
}  // namespace sc::testing
