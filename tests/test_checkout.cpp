// One checkout at a time (docs/your-tree.md, "Which tree is judged"): with no --library-root,
// every subcommand acts on the checkout it is started in (or the one `-C DIR` names), never on
// the tree the tool was built from. Each test starts the tool with SHADERCONF_LIBRARY_ROOT
// cleared, so only the checkout decides.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "tests/tool_run.h"

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

const std::string kNoRoot = "SHADERCONF_LIBRARY_ROOT= ";
const std::string kQuick = " --filter D_GGX --max-samples 256 --no-validation --history off";

// A checkout of another repository: a .git, a glsl/ holding only brdf.glsl (and what it
// includes), no golden/.
fs::path make_checkout(const fs::path& dir) {
  fs::create_directories(dir / ".git");
  fs::create_directories(dir / "glsl" / "common");
  for (const char* f : {"common/brdf.glsl", "common/constants.glsl"})
    fs::copy_file(fs::path(SHADERCONF_SOURCE_DIR) / "glsl" / f, dir / "glsl" / f);
  return dir;
}

// Outside any checkout, and without a library named, nothing is judged: the message says
// where it looked and what to give, instead of judging the tree the tool was built from.
TEST(Checkout, NoCheckoutAndNoLibraryIsAnErrorNotThisTree) {
  TempDir tmp;
  const ToolRun r = run_command("cd " + tmp.path().string() + " && " + kNoRoot + tool_path().string() + " run" + kQuick);
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("no library to judge: " + tmp.path().string() + " has no glsl/"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--library-root"), std::string::npos) << r.output;
  const std::string said = r.output.substr(r.output.find('\n') + 1);  // without the command line
  EXPECT_EQ(said.find(SHADERCONF_SOURCE_DIR), std::string::npos) << "fell back to the build's source tree:\n" << r.output;
  for (const std::string cmd : {"coverage", "affected glsl/common/brdf.glsl"}) {
    const ToolRun c = run_command("cd " + tmp.path().string() + " && " + kNoRoot + tool_path().string() + " " + cmd);
    EXPECT_EQ(c.rc, 2) << c.output;
    EXPECT_NE(c.output.find("no library to judge"), std::string::npos) << c.output;
  }
}

// Started in a subdirectory of another checkout (or pointed at it with -C), the tool judges
// that checkout's glsl/, and gates against that checkout's golden/baseline/, which it lacks.
TEST(Checkout, TheCheckoutStoodInIsTheOneJudgedAndGated) {
  TempDir tmp;
  const fs::path co = make_checkout(tmp.path() / "renderer");
  fs::create_directories(co / "src" / "deep");
  const fs::path results = tmp.path() / "r.json";
  const ToolRun r = run_command("cd " + (co / "src" / "deep").string() + " && " + kNoRoot + tool_path().string() +
                                " run" + kQuick + " --output " + results.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto doc = nlohmann::json::parse(read_text(results));
  EXPECT_EQ(doc["library_root"], (co / "glsl").string());
  ASSERT_EQ(doc["functions"].size(), 1u);
  EXPECT_EQ(doc["functions"][0]["verdict"], "pass");

  const ToolRun g = run_command(kNoRoot + tool_path().string() + " -C " + co.string() + " gate " + results.string());
  EXPECT_EQ(g.rc, 2) << g.output;
  EXPECT_NE(g.output.find("no baseline for driver"), std::string::npos) << g.output;
  EXPECT_NE(g.output.find((co / "golden" / "baseline").string()), std::string::npos) << g.output;

  const ToolRun d = run_command(kNoRoot + tool_path().string() + " -C " + co.string() + " drivers");
  EXPECT_EQ(d.rc, 2) << d.output;
  EXPECT_NE(d.output.find((co / "golden" / "results").string()), std::string::npos) << d.output;

  // -C is read first, as git's is: the same run from elsewhere judges the same tree.
  const ToolRun c = run_command("cd / && " + kNoRoot + tool_path().string() + " -C " + co.string() + " run" + kQuick);
  EXPECT_EQ(c.rc, 0) << c.output;
  EXPECT_NE(c.output.find((co / "glsl").string()), std::string::npos) << c.output;
}

// No history is written unless one is named: an ad-hoc run leaves nothing behind, and the
// dashboard says what to give.
TEST(Checkout, NoHistoryUnlessOneIsNamed) {
  TempDir tmp;
  const fs::path co = make_checkout(tmp.path() / "renderer");
  const std::string quick = " --filter D_GGX --max-samples 256 --no-validation";
  const ToolRun r = run_command("cd " + co.string() + " && SHADERCONF_HISTORY= " + kNoRoot + tool_path().string() + " run" + quick);
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(r.output.find("history:"), std::string::npos) << r.output;
  const ToolRun d = run_command("cd " + co.string() + " && SHADERCONF_HISTORY= " + tool_path().string() + " dashboard -o " +
                                (tmp.path() / "dash").string());
  EXPECT_EQ(d.rc, 2) << d.output;
  EXPECT_NE(d.output.find("no history named"), std::string::npos) << d.output;
  const fs::path db = tmp.path() / "h.sqlite";
  const ToolRun n = run_command("cd " + co.string() + " && " + kNoRoot + tool_path().string() + " run" + quick +
                                " --history " + db.string());
  ASSERT_EQ(n.rc, 0) << n.output;
  EXPECT_NE(n.output.find("history: " + db.string()), std::string::npos) << n.output;
  EXPECT_TRUE(fs::exists(db));
}

}  // namespace
}  // namespace sc::testing
