// What a person sees, beside what the documents say (issue 28): the code host's links from the
// CI's environment (harness/report/code_host.h), colour on a terminal that NO_COLOR and
// --color turn off and on (harness/report/terminal.h), plurals, and `run --inputs`, the
// command a report gives to reproduce one value. The documents a command writes (results,
// JUnit, Markdown) never hold an escape code, whatever --color says.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "harness/report/code_host.h"
#include "harness/report/gate.h"
#include "harness/report/terminal.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// An environment of the given variables only.
EnvLookup env_of(std::map<std::string, std::string> vars) {
  return [vars](const std::string& name) -> std::optional<std::string> {
    const auto it = vars.find(name);
    if (it == vars.end() || it->second.empty()) return std::nullopt;
    return it->second;
  };
}

const std::string kHead = "1111111111111111111111111111111111111111";
const std::string kMerge = "2222222222222222222222222222222222222222";

// Under `pull_request` GITHUB_SHA is the merge commit GitHub made; the head the reviewer reads
// is the event's pull_request.head.sha.
TEST(CodeHost, GitHubPullRequestsLinkTheHeadNotTheMergeCommit) {
  TempDir tmp;
  const fs::path event = tmp.path() / "event.json";
  std::ofstream(event) << json{{"pull_request", {{"number", 7}, {"head", {{"sha", kHead}}}}}}.dump();
  const CodeHost h = code_host_from_environment(env_of({{"GITHUB_SERVER_URL", "https://github.com/"},
                                                        {"GITHUB_REPOSITORY", "owner/renderer"},
                                                        {"GITHUB_SHA", kMerge},
                                                        {"GITHUB_EVENT_PATH", event.string()}}));
  EXPECT_EQ(h.kind, CodeHost::Kind::github);
  EXPECT_EQ(h.head_sha, kHead);
  EXPECT_EQ(h.note, "");
  EXPECT_EQ(h.commit_url(), "https://github.com/owner/renderer/commit/" + kHead);
  EXPECT_EQ(h.file_url("glsl/common/brdf.glsl", 40), "https://github.com/owner/renderer/blob/" + kHead + "/glsl/common/brdf.glsl#L40");
  EXPECT_EQ(h.file_url("glsl/a b#c.glsl", 0), "https://github.com/owner/renderer/blob/" + kHead + "/glsl/a%20b%23c.glsl");
  // Never outside the repository, never an absolute path.
  EXPECT_EQ(h.file_url("../elsewhere.glsl", 1), "");
  EXPECT_EQ(h.file_url("/etc/passwd", 1), "");
  EXPECT_EQ(h.file_url("", 1), "");

  // A push: no pull request in the event, GITHUB_SHA is the commit built.
  std::ofstream(event) << json{{"ref", "refs/heads/main"}}.dump();
  EXPECT_EQ(code_host_from_environment(env_of({{"GITHUB_SERVER_URL", "https://github.com"},
                                               {"GITHUB_REPOSITORY", "owner/renderer"},
                                               {"GITHUB_SHA", kMerge},
                                               {"GITHUB_EVENT_PATH", event.string()}}))
                .head_sha,
            kMerge);
  // An event file that cannot be read: GITHUB_SHA, and the note says so.
  const CodeHost unreadable = code_host_from_environment(env_of({{"GITHUB_SERVER_URL", "https://github.com"},
                                                                {"GITHUB_REPOSITORY", "owner/renderer"},
                                                                {"GITHUB_SHA", kMerge},
                                                                {"GITHUB_EVENT_PATH", (tmp.path() / "none.json").string()}}));
  EXPECT_EQ(unreadable.head_sha, kMerge);
  EXPECT_NE(unreadable.note.find("cannot be read: the commit linked is GITHUB_SHA"), std::string::npos) << unreadable.note;
  std::ofstream(event) << "{not json";
  EXPECT_NE(code_host_from_environment(env_of({{"GITHUB_SERVER_URL", "https://github.com"},
                                               {"GITHUB_REPOSITORY", "o/r"},
                                               {"GITHUB_SHA", kMerge},
                                               {"GITHUB_EVENT_PATH", event.string()}}))
                .note.find("is not a JSON event"),
            std::string::npos);
}

TEST(CodeHost, GitLabLinksTheMergeRequestsSourceElseTheCommit) {
  const CodeHost mr = code_host_from_environment(env_of({{"CI_PROJECT_URL", "https://gitlab.example/group/renderer"},
                                                         {"CI_COMMIT_SHA", kMerge},
                                                         {"CI_MERGE_REQUEST_SOURCE_BRANCH_SHA", kHead}}));
  EXPECT_EQ(mr.kind, CodeHost::Kind::gitlab);
  EXPECT_EQ(mr.head_sha, kHead);
  EXPECT_EQ(mr.commit_url(), "https://gitlab.example/group/renderer/-/commit/" + kHead);
  EXPECT_EQ(mr.file_url("shaders/x.glsl", 3), "https://gitlab.example/group/renderer/-/blob/" + kHead + "/shaders/x.glsl#L3");
  EXPECT_EQ(code_host_from_environment(env_of({{"CI_PROJECT_URL", "https://gitlab.example/g/r"}, {"CI_COMMIT_SHA", kMerge}}))
                .head_sha,
            kMerge);
}

TEST(CodeHost, OutsideCiOrWithWrongValuesNothingIsLinked) {
  const CodeHost none = code_host_from_environment(env_of({}));
  EXPECT_EQ(none.kind, CodeHost::Kind::none);
  EXPECT_FALSE(none.linked());
  EXPECT_EQ(none.commit_url(), "");
  EXPECT_EQ(none.file_url("glsl/a.glsl", 1), "");
  // A SHA that is not one, a page that is not http(s): not linked, and why.
  const CodeHost bad = code_host_from_environment(
      env_of({{"GITHUB_SERVER_URL", "https://github.com"}, {"GITHUB_REPOSITORY", "o/r"}, {"GITHUB_SHA", "main; rm -rf"}}));
  EXPECT_FALSE(bad.linked());
  EXPECT_NE(bad.note.find("is not a SHA"), std::string::npos) << bad.note;
  const CodeHost page = code_host_from_environment(env_of({{"CI_PROJECT_URL", "javascript:alert(1)"}, {"CI_COMMIT_SHA", kHead}}));
  EXPECT_FALSE(page.linked());
  EXPECT_NE(page.note.find("is not an http(s) URL"), std::string::npos) << page.note;
  const CodeHost no_sha = code_host_from_environment(env_of({{"GITHUB_SERVER_URL", "https://github.com"}, {"GITHUB_REPOSITORY", "o/r"}}));
  EXPECT_FALSE(no_sha.linked());
  EXPECT_EQ(no_sha.note, "no commit in the GitHub environment: nothing is linked");
}

// https://no-color.org: a non-empty NO_COLOR turns colour off; a command-line choice overrides it.
TEST(Terminal, ColourFollowsTheChoiceTheTerminalNoColorAndTerm) {
  const auto env = [](std::map<std::string, std::string> v) { return env_of(std::move(v)); };
  EXPECT_TRUE(color_wanted(ColorChoice::automatic, true, env({{"TERM", "xterm-256color"}})));
  EXPECT_FALSE(color_wanted(ColorChoice::automatic, false, env({{"TERM", "xterm-256color"}})));  // a pipe, a file
  EXPECT_FALSE(color_wanted(ColorChoice::automatic, true, env({{"TERM", "xterm"}, {"NO_COLOR", "1"}})));
  EXPECT_FALSE(color_wanted(ColorChoice::automatic, true, env({{"TERM", "xterm"}, {"NO_COLOR", "0"}})));  // any value
  EXPECT_TRUE(color_wanted(ColorChoice::automatic, true, env({{"TERM", "xterm"}, {"NO_COLOR", ""}})));   // empty: unset
  EXPECT_FALSE(color_wanted(ColorChoice::automatic, true, env({{"TERM", "dumb"}})));
  EXPECT_TRUE(color_wanted(ColorChoice::always, false, env({{"NO_COLOR", "1"}, {"TERM", "dumb"}})));
  EXPECT_FALSE(color_wanted(ColorChoice::never, true, env({{"TERM", "xterm"}})));
  EXPECT_EQ(color_choice_named("auto"), ColorChoice::automatic);
  EXPECT_EQ(color_choice_named("always"), ColorChoice::always);
  EXPECT_EQ(color_choice_named("never"), ColorChoice::never);
  EXPECT_EQ(color_choice_named("yes"), std::nullopt);
}

TEST(Terminal, VerdictsInTheirColoursAndPaddingOutsideTheColour) {
  const TerminalStyle on{true}, off{false};
  EXPECT_EQ(on.verdict("pass"), "\033[32mpass\033[0m");
  EXPECT_EQ(on.verdict("fail"), "\033[31mfail\033[0m");
  EXPECT_EQ(on.verdict("error"), "\033[31merror\033[0m");
  EXPECT_EQ(on.verdict("WORSE"), "\033[33mWORSE\033[0m");
  EXPECT_EQ(on.verdict("untested"), "\033[33muntested\033[0m");
  EXPECT_EQ(on.verdict("GATE FAILED"), "\033[31mGATE FAILED\033[0m");
  EXPECT_EQ(on.verdict("gate passed"), "\033[32mgate passed\033[0m");
  EXPECT_EQ(on.verdict("SURVIVED"), "\033[31mSURVIVED\033[0m");  // a mutant no test kills
  EXPECT_EQ(on.verdict("1234"), "1234");  // not a verdict: plain
  EXPECT_EQ(on.verdict("pass", 7), "\033[32mpass\033[0m   ");
  EXPECT_EQ(off.verdict("pass", 7), "pass   ");
  EXPECT_EQ(off.verdict("fail"), "fail");
  EXPECT_EQ(count_of(0, "function"), "0 functions");
  EXPECT_EQ(count_of(1, "function"), "1 function");
  EXPECT_EQ(count_of(2, "function"), "2 functions");
  EXPECT_EQ(count_of(1, "sample"), "1 sample");
  EXPECT_EQ(count_of(1, "rule broken", "rules broken"), "1 rule broken");
  EXPECT_EQ(count_of(3, "rule broken", "rules broken"), "3 rules broken");
}

// A gate that failed, written by hand: a function worse than its baseline, with a worst input.
struct Documents {
  fs::path results, baseline;
};
Documents failing_gate(const fs::path& dir) {
  const auto record = [](const std::string& verdict, uint64_t max_ulp) {
    return json{{"id", "V_SmithGGX"},
                {"function", "V_SmithGGX"},
                {"file", "common/brdf.glsl"},
                {"samples", 64},
                {"values", 64},
                {"verdict", verdict},
                {"failed", verdict == "pass" ? 0 : 1},
                {"stats", {{"max_ulp", max_ulp}, {"p999_ulp", max_ulp}, {"nonfinite", 0}}},
                {"worst", json::array({{{"inputs", json::parse(R"([{"name": "NdotV", "bits": "0x3f000000", "value": 0.5},
                                                                  {"name": "NdotL", "bits": "0x3e800000", "value": 0.25},
                                                                  {"name": "roughness", "bits": "0x3f400000", "value": 0.75}])")},
                                        {"gpu", "0x40000000"},
                                        {"reference", 1.0},
                                        {"allowed", {"0x3f7fffff", "0x3f800001"}},
                                        {"ulps_from_reference", 8388608},
                                        {"ulps_outside", 8388607}}})}};
  };
  const auto doc = [&](const std::string& verdict, uint64_t max_ulp) {
    return json{{"format", "shaderconf-results"},
                {"version", 2},
                {"driver", {{"driver_id", "MESA_LLVMPIPE"}, {"driver_name", "llvmpipe"}, {"driver_info", "Mesa"}, {"device", "llvmpipe"}}},
                {"functions", {record(verdict, max_ulp)}}};
  };
  Documents d{dir / "results.json", dir / "baseline"};
  std::ofstream(dir / "before.json") << doc("pass", 1).dump();
  const ToolRun b = run_tool("baseline update " + (dir / "before.json").string() + " --baseline " + d.baseline.string());
  EXPECT_EQ(b.rc, 0) << b.output;
  std::ofstream(d.results) << doc("fail", 8388608).dump();
  return d;
}

bool has_escape(const std::string& s) { return s.find('\033') != std::string::npos; }

// --color on `gate`: the table on the terminal in colour where asked, never the comment or the
// JUnit; NO_COLOR turns auto off, and --color=always overrides it.
TEST(TerminalTool, GateColoursItsTableAndNeverItsDocuments) {
  TempDir tmp;
  const Documents d = failing_gate(tmp.path());
  const fs::path md = tmp.path() / "comment.md", junit = tmp.path() / "gate.xml";
  const std::string gate = "gate " + d.results.string() + " --baseline " + d.baseline.string() + " --markdown " +
                           md.string() + " --junit " + junit.string();
  for (const std::string color : {"always", "never", "auto"}) {
    const ToolRun r = run_command("env -u NO_COLOR " + tool_path().string() + " " + gate + " --color=" + color);
    ASSERT_EQ(r.rc, 1) << r.output;  // the verdict is the same whatever the colour
    // Through a pipe, auto is plain.
    EXPECT_EQ(has_escape(r.output), color == "always") << color << "\n" << r.output;
    EXPECT_FALSE(has_escape(read_text(md))) << color;
    EXPECT_FALSE(has_escape(read_text(junit))) << color;
    EXPECT_NE(read_text(junit).find("failures=\"1\""), std::string::npos) << read_text(junit);
  }
  const ToolRun always = run_tool(gate + " --color=always");
  EXPECT_NE(always.output.find("\033[33mWORSE\033[0m: 1 function, 3 rules broken"), std::string::npos) << always.output;
  EXPECT_NE(always.output.find("\033[31mGATE FAILED\033[0m"), std::string::npos) << always.output;
  EXPECT_TRUE(has_escape(run_command("NO_COLOR=1 " + tool_path().string() + " " + gate + " --color=always").output));
  EXPECT_FALSE(has_escape(run_command("NO_COLOR=1 " + tool_path().string() + " " + gate).output));
  // Every subcommand that prints verdicts takes it, and refuses another word.
  for (const std::string& cmd : {gate, std::string("run"), std::string("baseline update")}) {
    const ToolRun wrong = run_tool(cmd + " --color=sometimes");
    EXPECT_EQ(wrong.rc, 2) << wrong.output;
    EXPECT_NE(wrong.output.find("--color: sometimes not in {never,always,auto}"), std::string::npos) << wrong.output;
  }
  // The comment quotes the inputs in the signature's order, with the command that reproduces it.
  const std::string comment = read_text(md);
  EXPECT_NE(comment.find("`V_SmithGGX(NdotV=0x3f000000 (0.5), NdotL=0x3e800000 (0.25), roughness=0x3f400000 (0.75))`"),
            std::string::npos)
      << comment;
  EXPECT_NE(comment.find("--filter V_SmithGGX --inputs NdotV=0x3f000000,NdotL=0x3e800000,roughness=0x3f400000`"),
            std::string::npos)
      << comment;
}

// The comment's links come from the CI's environment when `gate` writes it.
TEST(TerminalTool, GatesCommentLinksFromTheCiEnvironment) {
  TempDir tmp;
  const Documents d = failing_gate(tmp.path());
  const fs::path md = tmp.path() / "comment.md", event = tmp.path() / "event.json";
  std::ofstream(event) << json{{"pull_request", {{"head", {{"sha", kHead}}}}}}.dump();
  const std::string gate = tool_path().string() + " gate " + d.results.string() + " --baseline " + d.baseline.string() +
                           " --markdown " + md.string();
  const ToolRun r = run_command("env GITHUB_SERVER_URL=https://github.com GITHUB_REPOSITORY=owner/renderer GITHUB_SHA=" +
                                kMerge + " GITHUB_EVENT_PATH=" + event.string() + " " + gate);
  ASSERT_EQ(r.rc, 1) << r.output;
  EXPECT_NE(read_text(md).find("- commit: [`111111111111`](https://github.com/owner/renderer/commit/" + kHead + ")"),
            std::string::npos)
      << read_text(md);
  const ToolRun plain = run_command("env -u GITHUB_SERVER_URL -u CI_PROJECT_URL " + gate);
  ASSERT_EQ(plain.rc, 1) << plain.output;
  EXPECT_EQ(read_text(md).find("](http"), std::string::npos) << read_text(md);
}

// The run's table and summary on a terminal; its results file and JUnit plain.
TEST(TerminalTool, RunColoursItsTableAndNeverItsFiles) {
  if (!tool_sees_lavapipe()) GTEST_SKIP() << "the loader gives the tool no lavapipe";
  TempDir tmp;
  const fs::path out = tmp.path() / "r.json", junit = tmp.path() / "r.xml";
  const std::string run = "run --filter Fd_Lambert --max-samples 64 --history off --output " + out.string() + " --junit " +
                          junit.string();
  const ToolRun on = run_tool(run + " --color=always");
  ASSERT_EQ(on.rc, 0) << on.output;
  EXPECT_NE(on.output.find("\033[32mpass\033[0m"), std::string::npos) << on.output;
  EXPECT_NE(on.output.find("1 function, 1 passed, 0 not"), std::string::npos) << on.output;
  EXPECT_FALSE(has_escape(read_text(out)));
  EXPECT_FALSE(has_escape(read_text(junit)));
  const ToolRun off = run_tool(run + " --color=never");
  ASSERT_EQ(off.rc, 0) << off.output;
  EXPECT_FALSE(has_escape(off.output)) << off.output;
}

// `run --inputs`: the value a report quotes, judged again alone. A run of 4096 samples gives
// D_GGX's largest errors; each, run by its inputs as the comment's command gives them, comes
// back as the same GPU value with one sample judged.
TEST(TerminalTool, RunInputsReproducesARecordedValue) {
  if (!tool_sees_lavapipe()) GTEST_SKIP() << "the loader gives the tool no lavapipe";
  TempDir tmp;
  const fs::path all = tmp.path() / "all.json", one = tmp.path() / "one.json";
  const ToolRun r = run_tool("run --filter D_GGX --max-samples 4096 --history off --output " + all.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const json record = json::parse(read_text(all))["functions"][0];
  ASSERT_FALSE(record["largest_errors"].empty()) << record.dump().substr(0, 2000);
  const json& value = record["largest_errors"][0];
  const auto inputs = recorded_inputs(value);
  const std::string cmd = reproduce_command("", "MESA_LLVMPIPE", "", "D_GGX", inputs);
  ASSERT_EQ(cmd.rfind("shaderconf run ", 0), 0u) << cmd;
  const ToolRun again = run_tool(cmd.substr(std::string("shaderconf ").size()) + " --history off --output " + one.string());
  ASSERT_EQ(again.rc, 0) << again.output;
  const json judged = json::parse(read_text(one));
  EXPECT_EQ(judged["selection"]["inputs"].get<std::string>().find("NdotH="), 0u) << judged["selection"].dump();
  const json& f = judged["functions"][0];
  EXPECT_EQ(f["samples"], 1) << f.dump().substr(0, 2000);
  ASSERT_FALSE(f["largest_errors"].empty()) << f.dump().substr(0, 2000);
  EXPECT_EQ(recorded_inputs(f["largest_errors"][0]), inputs);
  EXPECT_EQ(f["largest_errors"][0]["gpu"], value["gpu"]) << f["largest_errors"][0].dump() << "\n" << value.dump();
  EXPECT_EQ(f["stats"]["max_ulp"], value["ulps_from_reference"]);
}

TEST(TerminalTool, RunInputsNamesWhatIsWrong) {
  const ToolRun two = run_tool("run --filter 'D_GGX,Fd_Lambert' --inputs 0.5,0.5 --history off");
  EXPECT_EQ(two.rc, 2) << two.output;
  EXPECT_NE(two.output.find("--inputs judges one function, and --filter 'D_GGX,Fd_Lambert' selects 2 functions"),
            std::string::npos)
      << two.output;
  const ToolRun count = run_tool("run --filter D_GGX --inputs 0.5 --history off");
  EXPECT_EQ(count.rc, 2) << count.output;
  EXPECT_NE(count.output.find("--inputs gives 1 value, the function takes 2 inputs (NdotH, roughness)"), std::string::npos)
      << count.output;
  const ToolRun name = run_tool("run --filter D_GGX --inputs NdotL=0.5,roughness=1 --history off");
  EXPECT_EQ(name.rc, 2) << name.output;
  EXPECT_NE(name.output.find("the function has no input 'NdotL'; it takes (NdotH, roughness)"), std::string::npos)
      << name.output;
  // Only `run` takes it: a gate or a baseline of one sample would compare nothing that matters.
  EXPECT_EQ(run_tool("gate --inputs 0.5,0.5").rc, 2);
}

// `shaderconf list --inputs`: the names --inputs takes, in the signature's order.
TEST(TerminalTool, ListInputsInTheSignaturesOrder) {
  const ToolRun r = run_tool("list --inputs --filter V_SmithGGX");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("V_SmithGGX: NdotV NdotL roughness\n"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sc::testing
