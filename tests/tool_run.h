// Test support for tests that drive the shaderconf tool as CI does: a temporary directory, the
// tool run with its output captured, a file read whole.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace sc::testing {

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/shaderconf-test-XXXXXX";
    const char* d = mkdtemp(tmpl);
    if (!d) throw std::runtime_error("mkdtemp failed");
    path_ = d;
  }
  ~TempDir() {
    std::error_code ec;
    if (!std::getenv("SHADERCONF_KEEP_TEST_DIRS")) std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The tool of this build tree: SHADERCONF_TOOL, else <build>/tools/shaderconf beside this
// test binary's <build>/tests/.
inline std::filesystem::path tool_path() {
  if (const char* t = std::getenv("SHADERCONF_TOOL")) return t;
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() / "tools" / "shaderconf";
}

// Where test artefacts (screenshots) go: <build>/test-results, beside ctest's JUnit files.
inline std::filesystem::path test_results_dir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() / "test-results";
}

struct ToolRun {
  int rc = -1;
  std::string output;  // stdout and stderr, with the command line first
};

inline ToolRun run_command(const std::string& cmd) {
  ToolRun r;
  r.output = "$ " + cmd + "\n";
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int status = pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

inline ToolRun run_tool(const std::string& args) { return run_command(tool_path().string() + " " + args); }

// Whether the loader gives the tool lavapipe when no device is asked for (SHADERCONF_DEVICE
// unset): the tests that check lavapipe's own behaviour (an empty SHADERCONF_DEVICE means
// lavapipe) skip on a machine whose only driver is another one (issue 26: an NVIDIA machine),
// with the reason, rather than fail there for reasons of their own. Asked once per process.
inline bool tool_sees_lavapipe() {
  static const bool seen = [] {
    const ToolRun r = run_command("env -u SHADERCONF_DEVICE " + tool_path().string() + " devices");
    return r.rc == 0 && r.output.find("llvmpipe") != std::string::npos;
  }();
  return seen;
}

// A file of a test's library tree, with its directories.
inline void write_library_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// Whether the tests run on lavapipe: SHADERCONF_DEVICE unset or empty (run's default), or
// naming it. A test whose shader never ends needs it: lavapipe cuts a loop at 65,535
// iterations and its threads end with the process that is killed, while on the NVIDIA H200 a
// killed process's endless dispatch went on holding the GPU, and every fragment kernel of the
// test processes after it timed out (device run, issue 26).
inline bool suite_runs_on_lavapipe() {
  const char* d = std::getenv("SHADERCONF_DEVICE");
  if (!d || !*d) return true;
  std::string s(d);
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s.find("llvmpipe") != std::string::npos || s.find("lavapipe") != std::string::npos;
}
#define SC_SKIP_UNLESS_LAVAPIPE_ENDS_HANGS()                                                                       \
  if (!::sc::testing::suite_runs_on_lavapipe())                                                                    \
  GTEST_SKIP() << "a shader that never ends is stopped only on lavapipe (its loop cut, its threads killed with "  \
                  "the process); on SHADERCONF_DEVICE=" << std::getenv("SHADERCONF_DEVICE")                      \
               << " it would hold the GPU for every test after it"

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// JUnit XML as a CI reader takes it apart (the gate's and the run's reports): the
// <testcase ...> element (up to its end) of the case named `name`, or "".
inline std::string testcase_of(const std::string& xml, const std::string& name) {
  const auto at = xml.find("name=\"" + name + "\"");
  if (at == std::string::npos) return {};
  const auto begin = xml.rfind("<testcase ", at);
  const auto self_closed = xml.find("/>", at), open_end = xml.find('>', at);
  const auto end = open_end != std::string::npos && open_end == self_closed + 1
                       ? self_closed + 2
                       : xml.find("</testcase>", at) + std::string("</testcase>").size();
  return begin == std::string::npos ? std::string() : xml.substr(begin, end - begin);
}

// The value of attribute `name` of an element's start tag (as written, escaped), or "".
inline std::string attribute(const std::string& element, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(element, m, std::regex(" " + name + "=\"([^\"]*)\""))) return {};
  return m[1];
}

}  // namespace sc::testing
