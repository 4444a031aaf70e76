// `shaderconf watch` (issue 30) as a user meets it: a watch process on a scratch copy of the
// library, its file edited the ways editors save. A wrong constant gets its function's verdict
// (fail) and leaves a function of another file alone; a syntax error gets the compiler's
// message with the file and line; the fix is judged again (pass), the process still running.
// Nothing here is timed: a line is waited for until ctest's limit, and its content is checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "harness/run/watch_process.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

// The watch process of this build tree; a line is waited for far past ctest's limit.
struct Watch : WatchProcess {
  explicit Watch(const std::vector<std::string>& args) : WatchProcess(tool_path().string(), args) {}
  Lines until(const std::string& prefix) { return WatchProcess::until(prefix, std::chrono::minutes(10)); }
};

// An editor's save that writes a new file and renames it over the old one (IN_MOVED_TO).
void save_by_rename(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.parent_path() / (".watch-test-" + file.filename().string() + ".tmp");
  write_library_file(tmp, text);
  fs::rename(tmp, file);
}

// vim's save with a backup: the original renamed away (IN_MOVED_FROM), the new text written
// in its place (IN_CLOSE_WRITE), the backup removed.
void save_like_vim(const fs::path& file, const std::string& text) {
  const fs::path backup = file.string() + "~";
  fs::rename(file, backup);
  write_library_file(file, text);
  fs::remove(backup);
}

std::string replaced(std::string text, const std::string& what, const std::string& with) {
  const size_t at = text.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  if (at != std::string::npos) text.replace(at, what.size(), with);
  return text;
}

TEST(Watch, ASaveIsJudgedACompileErrorNamesItsLineAndTheFixIsJudgedAgain) {
  const TempDir dir;
  const fs::path lib = dir.path() / "lib";
  fs::copy(fs::path(SHADERCONF_SOURCE_DIR) / "glsl", lib, fs::copy_options::recursive);
  const fs::path brdf = lib / "common" / "brdf.glsl";
  const std::string original = read_text(brdf);
  // Two functions of common/brdf.glsl and one of a file that does not include it.
  Watch watch({"watch", "--library-root", lib.string(), "--filter", "D_GGX,Fd_Lambert,linearize_depth_near_1_far_10",
               "--quick-only", "--color=never"});
  const auto started = watch.until("watching ");
  ASSERT_TRUE(started.found) << started.text;

  // 1. A wrong constant in Fd_Lambert (README's failure): its quick verdict fails, D_GGX's
  // (same file) passes, and the depth function is not judged.
  save_by_rename(brdf, replaced(original, "diffuse_color * INV_PI", "diffuse_color * 0.3183"));
  const auto wrong = watch.until("done ");
  ASSERT_TRUE(wrong.found) << wrong.text;
  EXPECT_NE(wrong.text.find("saved common/brdf.glsl: 2 functions affected"), std::string::npos) << wrong.text;
  EXPECT_NE(wrong.text.find("quick Fd_Lambert"), std::string::npos) << wrong.text;
  EXPECT_NE(wrong.text.find("common/brdf.glsl"), std::string::npos) << wrong.text;
  const auto lambert = wrong.text.substr(wrong.text.find("quick Fd_Lambert"));
  EXPECT_NE(lambert.substr(0, lambert.find('\n')).find(": fail"), std::string::npos) << wrong.text;
  const auto ggx = wrong.text.find("quick D_GGX");
  ASSERT_NE(ggx, std::string::npos) << wrong.text;
  EXPECT_NE(wrong.text.substr(ggx, wrong.text.find('\n', ggx) - ggx).find(": pass"), std::string::npos) << wrong.text;
  EXPECT_EQ(wrong.text.find("linearize_depth"), std::string::npos) << "a function of depth.glsl re-judged:\n" << wrong.text;

  // 2. A syntax error on a line of its own in D_GGX's body: the compiler's message, with that
  // file and line, and the process goes on.
  const std::string anchor = "    float a2 = a * a;\n";
  std::string broken = replaced(original, anchor, anchor + "    float broken = ;\n");
  const size_t line = size_t(std::count(broken.begin(), broken.begin() + long(broken.find("float broken")), '\n')) + 1;
  save_like_vim(brdf, broken);
  const auto error = watch.until("done ");
  ASSERT_TRUE(error.found) << error.text;
  EXPECT_NE(error.text.find("quick D_GGX"), std::string::npos) << error.text;
  EXPECT_NE(error.text.find("error"), std::string::npos) << error.text;
  EXPECT_NE(error.text.find("common/brdf.glsl:" + std::to_string(line) + ":"), std::string::npos)
      << "no file:line common/brdf.glsl:" << line << " in:\n" << error.text;
  EXPECT_TRUE(watch.running()) << "watch ended on a compile error";

  // 3. The fix (the original file, written in place): judged again, both pass.
  write_library_file(brdf, original);
  const auto fixed = watch.until("done ");
  ASSERT_TRUE(fixed.found) << fixed.text;
  for (const std::string id : {"D_GGX", "Fd_Lambert"}) {
    const auto at = fixed.text.find("quick " + id);
    ASSERT_NE(at, std::string::npos) << fixed.text;
    EXPECT_NE(fixed.text.substr(at, fixed.text.find('\n', at) - at).find(": pass"), std::string::npos) << fixed.text;
  }
  EXPECT_NE(fixed.line.find("2 functions, 2 passed, 0 not"), std::string::npos) << fixed.text;
}

// A change to a file no watched kernel includes selects nothing, and says so.
TEST(Watch, AFileNoKernelIncludesSelectsNothing) {
  const TempDir dir;
  const fs::path lib = dir.path() / "lib";
  fs::copy(fs::path(SHADERCONF_SOURCE_DIR) / "glsl", lib, fs::copy_options::recursive);
  Watch watch({"watch", "--library-root", lib.string(), "--filter", "Fd_Lambert", "--quick-only", "--color=never"});
  ASSERT_TRUE(watch.until("watching ").found);
  const fs::path depth = lib / "common" / "depth.glsl";
  write_library_file(depth, read_text(depth) + "\n// a comment\n");
  const auto change = watch.until("done ");
  ASSERT_TRUE(change.found) << change.text;
  EXPECT_NE(change.text.find("saved common/depth.glsl: 0 functions affected"), std::string::npos) << change.text;
  EXPECT_EQ(change.text.find("quick "), std::string::npos) << change.text;
}

}  // namespace
}  // namespace sc::testing
