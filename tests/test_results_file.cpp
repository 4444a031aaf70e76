// write_file_atomically (harness/report/results.h): errors give the real cause, an interrupted write
// leaves the old file and no temporary file, and temporary files of dead writers are swept.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "harness/core/error.h"
#include "harness/report/history.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"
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

// Issue 26, item 8: paths are bytes. With 0xFF in the library root and in a .glsl file's name,
// `run` printed its table, then dump() threw "invalid UTF-8" and the run ended with rc 2: no
// results, no JUnit, no history. Now each path is written as valid UTF-8, its invalid bytes as
// the text \xFF (utf8_text), and the run's three outputs are there and readable.
TEST(NonUtf8Paths, ARunWritesItsResultsJUnitAndHistory) {
  TempDir tmp;
  const std::string ff = "\xff";
  const fs::path root = tmp.path() / ("lib" + ff), out = tmp.path() / ("out" + ff);
  fs::copy(fs::path(SHADERCONF_SOURCE_DIR) / "glsl", root, fs::copy_options::recursive);
  // rotate_y is judged where the library defines it: in a file whose name is not UTF-8.
  fs::rename(root / "common/transform.glsl", root / ("common/transform" + ff + ".glsl"));
  // An untested function in another such file: coverage lists its file (--derived-samples 0:
  // else it is judged from its code, and untested no more).
  std::ofstream(root / ("common/probe" + ff + ".glsl"))
      << "#ifndef PROBE_GLSL\n#define PROBE_GLSL\nfloat probe_weight(float x) { return x; }\n#endif\n";
  fs::create_directory(out);
  const fs::path results = out / "r.json", junit = out / "j.xml", history = out / "h.sqlite";
  const ToolRun r = run_tool("run --library-root '" + root.string() + "' --filter rotate_y --max-samples 4096 --derived-samples 0 --output '" +
                             results.string() + "' --junit '" + junit.string() + "' --history '" + history.string() + "'");
  EXPECT_EQ(r.rc, 0) << r.output;  // rotate_y passes: the verdict, not a write, sets the status

  // The results, through the strict reader the gate uses.
  ASSERT_TRUE(fs::exists(results)) << r.output;
  const nlohmann::json doc = read_results_file(results);
  const std::string root_text = utf8_text(root.string());
  EXPECT_EQ(doc["library_root"], root_text);
  EXPECT_NE(root_text.find("lib\\xFF"), std::string::npos) << root_text;
  ASSERT_EQ(doc["functions"].size(), 1u);
  EXPECT_EQ(doc["functions"][0]["file"], "common/transform\\xFF.glsl");
  EXPECT_EQ(doc["functions"][0]["verdict"], "pass");
  bool listed = false;
  for (const auto& u : doc["coverage"]["untested"]) listed = listed || u["file"] == "common/probe\\xFF.glsl";
  EXPECT_TRUE(listed) << doc["coverage"].dump();

  // The JUnit: UTF-8 as it declares, parsed by an XML parser, the file named as text.
  ASSERT_TRUE(fs::exists(junit)) << r.output;
  const std::string xml = read_text(junit);
  EXPECT_EQ(utf8_text(xml), xml) << "bytes that are not UTF-8 in the JUnit";
  EXPECT_NE(xml.find("transform\\xFF.glsl\""), std::string::npos) << xml;
  const ToolRun parsed = run_command("/usr/bin/python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' '" +
                                     junit.string() + "'");
  EXPECT_EQ(parsed.rc, 0) << parsed.output;

  // The history: the run recorded, its document the results'.
  ASSERT_TRUE(fs::exists(history)) << r.output;
  History h(history, History::Mode::read_only);
  ASSERT_EQ(h.runs().size(), 1u);
  EXPECT_EQ(h.functions(h.runs()[0].id).at(0).file, "common/transform\\xFF.glsl");
  EXPECT_EQ(h.document(h.runs()[0].id)["library_root"], root_text);
}

}  // namespace
}  // namespace sc::testing
