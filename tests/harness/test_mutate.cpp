// Mutation testing (harness/mutate/mutate.h, tools/mutate.cpp): the mutants each operator makes of a
// known body, function bodies and calls found in real library text, and end to end through the
// tool: a seeded sample of the library's mutants scores at least its committed floor, a
// deliberately weakened judge lowers the score, and equivalence is recognised.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "harness/compile/library_config.h"
#include "harness/core/error.h"
#include "harness/mutate/mutate.h"
#include "harness/mutate/scratch.h"
#include "harness/registry/registry.h"
#include "tests/tool_run.h"

#include <nlohmann/json.hpp>

extern char** environ;

namespace sc::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> changes(const std::vector<Mutant>& ms, const std::string& op) {
  std::vector<std::string> out;
  for (const auto& m : ms)
    if (m.op == op) out.push_back(m.before + " -> " + m.after);
  return out;
}

TEST(GlslTokens, SkipCommentsAndPreprocessorLinesAndKeepNumbersWhole) {
  const auto t = glsl_tokens("#define X 1.0 \\\n  + 2.0\n// c\nfloat a = 1.5e-3f /* x */ + .5 + 0x1Fu; a <= b;\n");
  std::vector<std::string> texts;
  for (const auto& k : t) texts.push_back(k.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"float", "a", "=", "1.5e-3f", "+", ".5", "+", "0x1Fu", ";", "a", "<=", "b", ";"}));
  EXPECT_EQ(t[0].line, 4);
}

TEST(GlslFunctions, FindsDefinitionsNotBlocksOrStructs) {
  const std::string text =
      "struct S { float x; };\nlayout(set = 0, binding = 0) uniform U { float y; } u;\n"
      "float f(float a) { if (a > 0.0) { return a; } return g(a); }\nvoid main() { f(1.0); }\n";
  const auto fns = glsl_functions(glsl_tokens(text), "x.glsl");
  ASSERT_EQ(fns.size(), 2u);
  EXPECT_EQ(fns[0].name, "f");
  EXPECT_EQ(fns[0].line, 3);
  EXPECT_EQ(fns[0].calls, (std::set<std::string>{"g"}));
  EXPECT_EQ(fns[1].name, "main");
  const CallGraph g = call_graph(fns);
  EXPECT_EQ(g.reachable({"main"}), (std::set<std::string>{"main", "f"}));  // g is not defined here
}

TEST(Mutants, EachOperatorOnAKnownBody) {
  const std::string text =
      "float f(float a, vec3 v, int n) {\n"
      "    if (a < 0.0) return 0.0;\n"
      "    for (int i = 0; i < n; ++i) a = a * 2.0 - v.x;\n"
      "    return clamp(max(a, 0.5), 0.0, 1.0) + floor(pow(a, 2.0)) + normalize(v).y && b || c;\n"
      "}\n";
  const auto ms = mutants_of(text, "x.glsl");
  EXPECT_EQ(changes(ms, "arith"), (std::vector<std::string>{"* -> /", "- -> +", "+ -> -", "+ -> -"}));
  EXPECT_EQ(changes(ms, "relational"), (std::vector<std::string>{"< -> <=", "< -> >", "< -> <=", "< -> >"}));
  EXPECT_EQ(changes(ms, "logical"), (std::vector<std::string>{"&& -> ||", "|| -> &&"}));
  EXPECT_EQ(changes(ms, "swizzle"), (std::vector<std::string>{"x -> y", "y -> x"}));
  EXPECT_EQ(changes(ms, "call"), (std::vector<std::string>{"max -> min", "floor -> ceil"}));
  EXPECT_EQ(changes(ms, "guard"), (std::vector<std::string>{"clamp(max(a, 0.5), 0.0, 1.0) -> (max(a, 0.5))",
                                                            "max(a, 0.5) -> (a)", "normalize(v) -> (v)"}));
  EXPECT_EQ(changes(ms, "swap"), (std::vector<std::string>{"a, 2.0 -> 2.0, a"}));  // not max's
  EXPECT_EQ(changes(ms, "return"), (std::vector<std::string>{"if (a < 0.0) return 0.0; -> "}));
  const auto constants = changes(ms, "constant");
  for (const char* c : {"0.0 -> 1.0", "0 -> 1", "2.0 -> 2.03125", "2.0 -> 3.0", "0.5 -> 0.5078125", "1.0 -> 1.015625"})
    EXPECT_NE(std::find(constants.begin(), constants.end(), c), constants.end()) << c;
  // Keys tell identical changes of one function apart by their ordinal.
  std::set<std::string> keys;
  for (const auto& m : ms) EXPECT_TRUE(keys.insert(m.key).second) << m.key;
  for (const auto& m : ms) EXPECT_EQ(apply_mutant(text, m).substr(m.offset, m.after.size()), m.after);
}

// The tool: a seeded sample of the BRDF file's mutants, each judged and written with its
// outcome; the score is at least the floor (95 %: the judges of these four functions kill every
// mutant of theirs that is not equivalent, the one survivor of the whole file being a reviewed
// case, so a sample at 95 % or below means a judge got weaker).
TEST(MutateTool, ASeededSampleScoresItsFloorAndWritesEveryMutant) {
  TempDir dir;
  const auto out = dir.path() / "mutation.json", junit = dir.path() / "mutation.xml";
  const ToolRun r = run_tool("mutate --filter 'D_GGX,F_Schlick,V_SmithGGX,Fd_Lambert' --seed 7 --max 24 --min-score 95 "
                             "--output " + out.string() + " --junit " + junit.string());
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("mutation score:"), std::string::npos) << r.output;
  const auto doc = nlohmann::json::parse(read_text(out));
  EXPECT_EQ(doc["format"], "shaderconf-mutation");
  EXPECT_EQ(doc["mutants"].size(), 24u);
  EXPECT_EQ(doc["summary"]["mutants"], 24u);
  for (const auto& m : doc["mutants"]) {
    EXPECT_EQ(m["file"], "common/brdf.glsl");
    EXPECT_TRUE(m["outcome"] == "killed" || m["outcome"] == "survived" || m["outcome"] == "equivalent" ||
                m["outcome"] == "stillborn")
        << m.dump();
  }
  EXPECT_NE(read_text(junit).find("<testsuite name=\"shaderconf mutate\" tests=\"24\""), std::string::npos);
}

// The CI guard of the suite's power: the seeded sample of the whole library that
// golden/mutants/floor.json names scores at least its committed floor. The floor is
// lavapipe's, and the sample holds loop-bound mutants that never end: on an NVIDIA H100 the
// killed worker's endless dispatch went on holding the GPU, and the next test process's
// fragment kernel timed out (device run, issue 26), so this runs on lavapipe only.
TEST(MutateTool, TheSeededSampleOfTheLibraryKeepsItsCommittedFloor) {
  SC_SKIP_UNLESS_LAVAPIPE_ENDS_HANGS();
  const auto floor = nlohmann::json::parse(read_text(SHADERCONF_SOURCE_DIR "/golden/mutants/floor.json"));
  ASSERT_EQ(floor["format"], "shaderconf-mutation-floor");
  const std::string args = "mutate --seed " + std::to_string(floor["seed"].get<int>()) + " --max " +
                           std::to_string(floor["max"].get<int>()) + " --min-score " +
                           std::to_string(floor["min_score"].get<double>());
  const ToolRun r = run_tool(args);
  EXPECT_EQ(r.rc, 0) << "the suite lets more wrong changes through than golden/mutants/floor.json allows:\n" << r.output;
}

// A judge that cannot see the change: judged on one sample (the domain's first: NdotH 0 and
// roughness 0, where D_GGX is 0 whatever its roughness terms do), D_GGX's mutants survive and
// the floor fails the run. This is what the score is for. (256 samples were weak enough while
// --max-samples took a fixed stride, which held roughness at 0; spread, they kill all 13.)
TEST(MutateTool, AWeakerJudgeFailsTheFloor) {
  const ToolRun r = run_tool("mutate --filter D_GGX --max-samples 1 --min-score 95");
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_NE(r.output.find("SURVIVED common/brdf.glsl:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is below the floor of 95.0%"), std::string::npos) << r.output;
}

// A mutant that changes nothing the kernel computes is equivalent, proved by its optimised
// SPIR-V: in a scratch library, an unused local whose constant the mutant changes.
TEST(MutateTool, AMutantOfDeadCodeIsEquivalent) {
  TempDir dir;
  std::filesystem::copy(SHADERCONF_SOURCE_DIR "/glsl", dir.path() / "glsl", std::filesystem::copy_options::recursive);
  const auto brdf = dir.path() / "glsl/common/brdf.glsl";
  std::string text = read_text(brdf);
  const std::string at = "vec3 Fd_Lambert(vec3 diffuse_color) {";
  ASSERT_NE(text.find(at), std::string::npos) << text;
  text.replace(text.find(at), at.size(), at + "\n    float sc_unused = 7.0;");
  std::ofstream(brdf) << text;
  const auto out = dir.path() / "m.json";
  const ToolRun r = run_tool("mutate --library-root " + (dir.path() / "glsl").string() + " --filter Fd_Lambert --output " +
                             out.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto doc = nlohmann::json::parse(read_text(out));
  size_t equivalent = 0;
  for (const auto& m : doc["mutants"])
    if (m["before"] == "7.0") {
      EXPECT_EQ(m["outcome"], "equivalent") << m.dump();
      ++equivalent;
    }
  EXPECT_EQ(equivalent, 2u);  // scaled and plus one
}

// Issue 26: nothing passes that was not judged, nothing is left behind.

constexpr const char* kQuickMutate = " --filter F_Schlick --max-samples 4096 --max 3";

// A writable copy of this checkout's glsl/ at dir/glsl, to change.
fs::path library_copy(const fs::path& dir) {
  fs::copy(SHADERCONF_SOURCE_DIR "/glsl", dir / "glsl", fs::copy_options::recursive);
  return dir / "glsl";
}

void write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

void replace_in(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = read_text(file);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " is not in " << file;
  text.replace(at, from.size(), to);
  write_text(file, text);
}

// The scratch directories a run made in `tmp`.
std::vector<fs::path> scratch_dirs(const fs::path& tmp) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(tmp, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().rfind(ScratchLibrary::kPrefix, 0) == 0) out.push_back(it->path());
  return out;
}

std::string listing(const std::vector<fs::path>& paths) {
  std::string s;
  for (const auto& p : paths) {
    s += ' ';
    s += p.string();
  }
  return s.empty() ? " (none)" : s;
}

// The line of `output` that starts with `start`, or "".
std::string line_starting(const std::string& output, const std::string& start) {
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(start, 0) == 0) return line;
  return {};
}

// An environment variable set for one test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* v = std::getenv(name)) before_ = v;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (before_) setenv(name_, before_->c_str(), 1);
    else unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> before_;
};

// A record of this process with one field changed.
std::string with_field(std::string record, const std::string& key, const std::string& value) {
  const size_t at = record.find(key + "=");
  EXPECT_NE(at, std::string::npos) << record;
  const size_t end = record.find('\n', at);
  return record.replace(at, end - at, key + "=" + value);
}

std::string field_of(const std::string& record, const std::string& key) {
  return line_starting(record, key + "=").substr(key.size() + 1);
}

// The record of a process that has ended (and was reaped).
std::string record_of_an_ended_process() {
  const pid_t child = fork();
  if (child == 0) {
    pause();
    _exit(0);
  }
  const std::string record = owner_record(child);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  return record;
}

// The copy holds the library's regular files and directories and nothing else: no link is
// followed (a linked directory outside the tree, a loop) and none is copied; a linked file
// is copied as the file it names (as `run` reads it), a pipe not at all; what is left out
// is listed. fs::copy(recursive), which the copy was, follows them:
// `docs` would hold outside/, and the loop failed the run.
TEST(ScratchCopy, HoldsRegularFilesAndDirectoriesAndFollowsNoLink) {
  TempDir dir;
  const fs::path src = dir.path() / "src", copy = dir.path() / "copy";
  write_text(src / "common/a.glsl", "float f(float x) { return x + 1.0; }\n");
  write_text(src / "notes.txt", "kept\n");
  write_text(dir.path() / "outside/deep/big.bin", std::string(4096, 'x'));
  fs::create_directory_symlink(dir.path() / "outside", src / "docs");
  fs::create_directory_symlink(".", src / "loop");
  fs::create_symlink("a.glsl", src / "common/a_link.glsl");
  fs::create_symlink("nowhere", src / "dangling");
  ASSERT_EQ(mkfifo((src / "fifo").c_str(), 0644), 0);
  write_text(src / ".git/objects/pack", std::string(4096, 'p'));
  const auto skipped = copy_regular_tree(src, copy);
  EXPECT_EQ(skipped, (std::vector<std::string>{"dangling", "docs", "fifo", "loop"}));
  std::set<std::string> entries;
  for (const auto& e : fs::recursive_directory_iterator(copy)) {
    const auto st = e.symlink_status();
    EXPECT_TRUE(fs::is_directory(st) || fs::is_regular_file(st)) << e.path();
    entries.insert(e.path().lexically_relative(copy).generic_string());
  }
  // A linked file is copied as its content, as `run` reads it; no .git.
  EXPECT_EQ(entries, (std::set<std::string>{"common", "common/a.glsl", "common/a_link.glsl", "notes.txt"}));
  EXPECT_EQ(read_text(copy / "common/a.glsl"), "float f(float x) { return x + 1.0; }\n");
  EXPECT_EQ(read_text(copy / "common/a_link.glsl"), "float f(float x) { return x + 1.0; }\n");
}

// A read-only tree is mutated by a user who is not root: every file and directory of the copy
// is writable by its owner (fs::copy kept the 0444 and 0555). The tests run as root, whom a
// mode does not stop, so the modes are what is checked.
TEST(ScratchCopy, EveryFileAndDirectoryIsWritableByItsOwner) {
  TempDir dir;
  const fs::path src = dir.path() / "src", copy = dir.path() / "copy";
  write_text(src / "common/a.glsl", "float f(float x) { return x; }\n");
  write_text(src / "b.glsl", "float g(float x) { return x; }\n");
  const auto read_only = fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read;
  const auto read_only_dir = read_only | fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec;
  fs::permissions(src / "common/a.glsl", read_only);
  fs::permissions(src / "b.glsl", read_only);
  fs::permissions(src / "common", read_only_dir);
  fs::permissions(src, read_only_dir);
  copy_regular_tree(src, copy);
  fs::permissions(src, fs::perms::owner_all, fs::perm_options::add);  // for TempDir to remove it
  fs::permissions(src / "common", fs::perms::owner_all, fs::perm_options::add);
  auto check = [](const fs::path& p) {
    const auto mode = fs::status(p).permissions();
    EXPECT_NE(mode & fs::perms::owner_write, fs::perms::none) << p;
    EXPECT_NE(mode & fs::perms::owner_read, fs::perms::none) << p;
    if (fs::is_directory(p)) {
      EXPECT_NE(mode & fs::perms::owner_exec, fs::perms::none) << p;
    }
  };
  check(copy);
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(copy)) {
    check(e.path());
    ++n;
  }
  EXPECT_EQ(n, 3u);
}

// The owner of a scratch directory is a process by pid and start time: a pid that now names
// another process (another start time), or a record of another boot, is gone; this process is
// not; one of another pid namespace, or no record, cannot be told and is not gone.
TEST(ScratchOwner, APidOfAnotherStartOrBootIsGoneAndThisProcessIsNot) {
  const std::string me = owner_record(getpid());
  ASSERT_FALSE(me.empty()) << "no /proc here";
  EXPECT_EQ(field_of(me, "pid"), std::to_string(getpid())) << me;
  EXPECT_FALSE(owner_is_gone(me)) << me;
  EXPECT_TRUE(owner_is_gone(with_field(me, "start_time", field_of(me, "start_time") + "1"))) << "a recycled pid";
  EXPECT_TRUE(owner_is_gone(with_field(me, "boot_id", "00000000-0000-0000-0000-000000000000"))) << "another boot";
  EXPECT_FALSE(owner_is_gone(with_field(me, "pid_namespace", "pid:[1]"))) << "another pid namespace";
  EXPECT_TRUE(owner_is_gone(record_of_an_ended_process()));
  EXPECT_FALSE(owner_is_gone("not a record"));
  EXPECT_FALSE(owner_is_gone(""));
}

// The next run removes what a SIGKILLed run left (where its janitor was killed too): the copies
// whose owner is gone, and those without an owner a day after they were made; never a
// live run's, one just made (its owner not yet written), one of another pid namespace, nor
// anything not named shaderconf-mutate-* or not a directory.
TEST(ScratchLibrary, TheSweepRemovesOnlyTheCopiesOfRunsThatNoLongerRun) {
  TempDir tmp;
  const std::string me = owner_record(getpid());
  ASSERT_FALSE(me.empty());
  auto make = [&](const std::string& name, const std::optional<std::string>& record) {
    const fs::path d = tmp.path() / name;
    fs::create_directories(d / "library/common");
    write_text(d / "library/common/a.glsl", "float f(float x) { return x; }\n");
    if (record) write_text(d / ScratchLibrary::kOwnerFile, *record);
    return d;
  };
  const std::string p = ScratchLibrary::kPrefix;
  make(p + "ended", record_of_an_ended_process());
  make(p + "recycled", with_field(me, "start_time", field_of(me, "start_time") + "1"));
  make(p + "rebooted", with_field(me, "boot_id", "00000000-0000-0000-0000-000000000000"));
  const fs::path old = make(p + "old-no-owner", std::nullopt);
  fs::last_write_time(old, fs::file_time_type::clock::now() - std::chrono::hours(25));
  make(p + "live", me);
  make(p + "just-made", std::nullopt);
  make(p + "other-namespace", with_field(me, "pid_namespace", "pid:[1]"));
  make("not-a-scratch", record_of_an_ended_process());
  fs::create_directory_symlink(make("target", record_of_an_ended_process()), tmp.path() / (p + "link"));
  write_text(tmp.path() / (p + "file"), "a file\n");

  std::set<std::string> removed;
  for (const auto& d : remove_stale_scratch(tmp.path())) removed.insert(d.filename().string());
  EXPECT_EQ(removed, (std::set<std::string>{p + "ended", p + "recycled", p + "rebooted", p + "old-no-owner"}));
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp.path())) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{p + "live", p + "just-made", p + "other-namespace", "not-a-scratch", "target",
                                         p + "link", p + "file"}));
}

// The copy is made in $TMPDIR, names its owner, points its shaderconf.json's include
// directories where the original's resolve (one beside the tree stays there, one inside it is
// the copy's), and is gone when it is destroyed. A copy that fails leaves nothing: a throwing
// constructor runs no destructor, and the copy that failed used to stay.
TEST(ScratchLibrary, SitsInTmpdirNamesItsOwnerAndLeavesNothing) {
  TempDir dir;
  const fs::path tmp = dir.path() / "tmp", lib = dir.path() / "lib";
  fs::create_directories(tmp);
  fs::create_directories(dir.path() / "beside");
  fs::create_directories(lib / "inner");
  write_text(lib / "common/a.glsl", "float f(float x) { return x; }\n");
  write_text(lib / "shaderconf.json",
             R"({"format": "shaderconf-library", "version": 1, "include_dirs": ["../beside", "inner"],
                 "exclude": {"g": "kept as it was"}})");
  const ScopedEnv env("TMPDIR", tmp.string());
  const fs::path root = fs::weakly_canonical(lib);
  const LibraryConfig config = LibraryConfig::read(root);
  fs::path made;
  {
    const ScratchLibrary scratch(root, config);
    made = scratch.dir();
    EXPECT_TRUE(fs::equivalent(made.parent_path(), tmp)) << made;
    EXPECT_EQ(made.filename().string().rfind(ScratchLibrary::kPrefix, 0), 0u) << made;
    const std::string owner = read_text(made / ScratchLibrary::kOwnerFile);
    EXPECT_EQ(field_of(owner, "pid"), std::to_string(getpid())) << owner;
    EXPECT_FALSE(owner_is_gone(owner));
    EXPECT_TRUE(scratch.skipped().empty());
    const LibraryConfig copied = LibraryConfig::read(scratch.library());
    EXPECT_EQ(copied.include_dirs, (std::vector<fs::path>{fs::weakly_canonical(dir.path() / "beside"),
                                                           fs::weakly_canonical(scratch.library() / "inner")}));
    EXPECT_EQ(copied.excluded, config.excluded);
    EXPECT_EQ(read_text(scratch.library() / "common/a.glsl"), "float f(float x) { return x; }\n");
  }
  EXPECT_FALSE(fs::exists(made)) << made;
  EXPECT_THROW(ScratchLibrary(dir.path() / "no-such-library", LibraryConfig{}), Error);
  EXPECT_TRUE(scratch_dirs(tmp).empty()) << listing(scratch_dirs(tmp));
}

// A function under test that fails on the unmutated library judges none of its mutants: they
// are unjudged, its row and the library have no score, and the floor fails with the reason;
// the JUnit has an error for the function, and the results a null score. (It was 100 %,
// exit 0, and failures="0".)
TEST(MutateTool, AFunctionThatFailsOnTheLibraryJudgesNothingAndFailsTheFloor) {
  TempDir dir;
  const fs::path lib = library_copy(dir.path());
  replace_in(lib / "common/brdf.glsl", "pow(1.0 - VdotH, 5.0)", "(pow(1.0 - VdotH, 5.0) + 0.25)");
  const auto out = dir.path() / "m.json", junit = dir.path() / "m.xml";
  const ToolRun r = run_tool("mutate --library-root " + lib.string() + kQuickMutate + " --min-score 50 --output " +
                             out.string() + " --junit " + junit.string());
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_NE(r.output.find("note: F_Schlick does not pass on the unmutated library (fail: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the floor of 50.0% is not met: functions under test that do not pass on the unmutated library "
                          "judge no mutant: F_Schlick (fail)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the floor of 50.0% is not met: the mutation score is undefined (nothing judged: 3 unjudged"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("100.0%"), std::string::npos) << r.output;
  const std::string row = line_starting(r.output, "common/brdf.glsl       F_Schlick");
  ASSERT_FALSE(row.empty()) << r.output;
  EXPECT_EQ(row.substr(row.find_last_not_of(' ')), "-") << "the row has no score: " << row << "\n" << r.output;

  const auto doc = nlohmann::json::parse(read_text(out));
  EXPECT_TRUE(doc["summary"]["score"].is_null()) << doc["summary"].dump();
  EXPECT_EQ(doc["summary"]["unjudged"], 3u);
  ASSERT_EQ(doc["functions"].size(), 1u);
  EXPECT_TRUE(doc["functions"][0]["score"].is_null()) << doc["functions"][0].dump();
  for (const auto& m : doc["mutants"]) EXPECT_EQ(m["outcome"], "unjudged") << m.dump();
  ASSERT_EQ(doc["not_judging"].size(), 1u) << doc["not_judging"].dump();
  EXPECT_EQ(doc["not_judging"][0]["function"], "F_Schlick");
  EXPECT_EQ(doc["not_judging"][0]["verdict"], "fail");

  const std::string xml = read_text(junit);
  EXPECT_NE(xml.find("<testcase classname=\"common.brdf\" name=\"F_Schlick\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("type=\"not-judged\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("errors=\"2\""), std::string::npos) << "F_Schlick and the score:\n" << xml;
}

// An empty library has no mutant: 0 of 0 is no score, and fails even a floor of 0 (it was
// "0 of 0 (100.0%)" and exit 0).
TEST(MutateTool, AnEmptyLibraryHasNoScoreAndFailsTheFloor) {
  TempDir dir;
  fs::create_directories(dir.path() / "empty");
  const auto out = dir.path() / "m.json", junit = dir.path() / "m.xml";
  const ToolRun r = run_tool("mutate --library-root " + (dir.path() / "empty").string() +
                             " --filter F_Schlick --min-score 0 --output " + out.string() + " --junit " + junit.string());
  EXPECT_EQ(r.rc, 1) << r.output;
  const std::string why = "nothing judged: the library has no function body to mutate";
  EXPECT_NE(r.output.find("mutation score: undefined (" + why + "); 0 equivalent, 0 stillborn, 0 unjudged"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the floor of 0.0% is not met: the mutation score is undefined (" + why + ")"), std::string::npos)
      << r.output;
  const auto doc = nlohmann::json::parse(read_text(out));
  EXPECT_TRUE(doc["summary"]["score"].is_null()) << doc["summary"].dump();
  EXPECT_EQ(doc["summary"]["nothing_judged"], why);
  const std::string xml = read_text(junit);
  EXPECT_NE(xml.find("name=\"mutation score\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("type=\"not-judged\""), std::string::npos) << xml;
}

// A library holding a linked directory outside it, a link loop and a linked file: the copy
// follows no linked directory and says so, holds the linked file as a file, the run goes on,
// and $TMPDIR is left as it was. (The loop failed the run with exit 2, and the copy was made
// in /tmp whatever TMPDIR said.)
TEST(MutateTool, TheScratchCopyFollowsNoLinkAndLeavesNothingInTmpdir) {
  TempDir dir;
  const fs::path lib = library_copy(dir.path()), tmp = dir.path() / "tmp";
  fs::create_directories(tmp);
  write_text(dir.path() / "outside/doc/index.html", "<p>not the library's</p>\n");
  fs::create_directory_symlink(dir.path() / "outside", lib / "docs");
  fs::create_directory_symlink(".", lib / "loop");
  write_text(dir.path() / "outside/extra.glsl", "float extra_linked(float x) { return x; }\n");
  fs::create_symlink(dir.path() / "outside/extra.glsl", lib / "common/extra_link.glsl");
  const ToolRun r = run_command("TMPDIR=" + tmp.string() + " " + tool_path().string() + " mutate --library-root " +
                                lib.string() + kQuickMutate);
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("note: the scratch copy leaves out 2 entries that are no regular file or directory (links to "
                          "directories, broken or looping links, pipes, devices: docs, loop)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("mutation score: "), std::string::npos) << r.output;
  EXPECT_TRUE(scratch_dirs(tmp).empty()) << listing(scratch_dirs(tmp));
}

// The tool started as `shaderconf ARGS` with TMPDIR=tmp in a process group of its own (a
// terminal's job), its output in `log`.
pid_t start_tool(const std::string& args, const fs::path& tmp, const fs::path& log) {
  // Made before fork(): the child only execs.
  const std::string cmd = "exec " + tool_path().string() + " " + args + " >" + log.string() + " 2>&1";
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("TMPDIR=", 0) != 0) env.push_back(*e);
  env.push_back("TMPDIR=" + tmp.string());
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (int s : {SIGINT, SIGTERM, SIGHUP}) signal(s, SIG_DFL);
    execve(argv[0], const_cast<char* const*>(argv), envp.data());
    _exit(127);
  }
  return pid;
}

// SIGINT and SIGHUP (a terminal's Ctrl-C and hangup, sent to the run's process group), SIGTERM
// (a cancelled CI job) and SIGKILL end a run while its worker writes into the copy (its SPIR-V
// cache is there): the copy is gone after it, removed by the janitor, which neither the
// group's signal nor the run's death ends. (It stayed, in /tmp.)
TEST(MutateTool, TheScratchCopyIsRemovedWhenTheRunIsSignalled) {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGKILL}) {
    SCOPED_TRACE(strsignal(sig));
    TempDir dir;
    const fs::path tmp = dir.path() / "tmp", log = dir.path() / "log";
    fs::create_directories(tmp);
    const pid_t pid = start_tool("mutate --filter D_GGX,F_Schlick --max-samples 4096", tmp, log);
    ASSERT_GT(pid, 0);
    bool writing = false, ended = false;
    int status = 0;
    for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
         !writing && !ended && std::chrono::steady_clock::now() < until;) {
      for (const auto& d : scratch_dirs(tmp)) writing = writing || fs::exists(d / "spirv-cache");
      ended = !writing && waitpid(pid, &status, WNOHANG) == pid;
      if (!writing) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!writing) {
      if (!ended) kill(-pid, SIGKILL), waitpid(pid, &status, 0);
      FAIL() << "the run " << (ended ? "ended" : "made no copy with a SPIR-V cache in $TMPDIR") << " before it was "
             << "signalled:\n" << read_text(log);
    }
    ASSERT_EQ(kill(sig == SIGINT || sig == SIGHUP ? -pid : pid, sig), 0);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status << "\n" << read_text(log);
    std::vector<fs::path> left = scratch_dirs(tmp);
    for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
         !left.empty() && std::chrono::steady_clock::now() < until; left = scratch_dirs(tmp))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_TRUE(left.empty()) << "left after the signal:" << listing(left) << "\n" << read_text(log);
  }
}

// The tool run as a user who is not root: as nobody where the tests run as root, whom no mode
// stops (the command's prefix, and that user's uid), or as the tests' own user. None where
// there is no setpriv, or nobody cannot start the tool (a build below a directory of root's).
std::optional<std::pair<std::string, uid_t>> as_user_not_root() {
  if (geteuid() != 0) return std::pair{std::string(), geteuid()};
  const std::string setpriv = "/usr/bin/setpriv --reuid=65534 --regid=65534 --clear-groups ";
  static const bool nobody_starts_the_tool =
      fs::exists("/usr/bin/setpriv") && run_command(setpriv + tool_path().string() + " --version").rc == 0;
  if (!nobody_starts_the_tool) return std::nullopt;
  return std::pair{setpriv, uid_t(65534)};
}

// A directory that user reaches (TempDir's is its owner's alone).
void open_to_all(const fs::path& dir) {
  fs::permissions(dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                           fs::perms::others_exec);
}

// A read-only tree (a package, a checkout on a read-only mount) is mutated by a user who is not
// root. The copy kept its modes, and could not even be made: the directories copied read-only
// took no files.
TEST(MutateTool, AReadOnlyTreeIsMutatedByAUserWhoIsNotRoot) {
  const auto user = as_user_not_root();
  if (!user) GTEST_SKIP() << "the tool cannot be run here as a user who is not root (no setpriv, or nobody cannot start it)";
  TempDir dir;
  open_to_all(dir.path());
  const fs::path lib = library_copy(dir.path()), tmp = dir.path() / "tmp";
  fs::create_directories(tmp);
  fs::permissions(tmp, fs::perms::all);
  const auto write = fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write;
  for (const auto& e : fs::recursive_directory_iterator(lib)) fs::permissions(e.path(), write, fs::perm_options::remove);
  fs::permissions(lib, write, fs::perm_options::remove);
  const ToolRun r = run_command("TMPDIR=" + tmp.string() + " " + user->first + tool_path().string() +
                                " mutate --library-root " + lib.string() + kQuickMutate);
  fs::permissions(lib, fs::perms::owner_write, fs::perm_options::add);  // for TempDir to remove it
  for (const auto& e : fs::recursive_directory_iterator(lib))
    fs::permissions(e.path(), fs::perms::owner_write, fs::perm_options::add);
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("mutation score: "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("does not pass on the unmutated library"), std::string::npos) << r.output;
  EXPECT_TRUE(scratch_dirs(tmp).empty()) << listing(scratch_dirs(tmp));
}

// The processes whose parent is `pid` (/proc/*/stat, field 4).
std::vector<pid_t> children_of(pid_t pid) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (fs::directory_iterator it("/proc", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = read_text(it->path() / "stat");
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream rest(stat.substr(paren + 1));
    std::string state;
    pid_t ppid = 0;
    if (rest >> state >> ppid && ppid == pid) out.push_back(pid_t(std::stol(name)));
  }
  return out;
}

// Killed whole, its janitor with it (a container stopped with SIGKILL), a run leaves its copy;
// the next run removes it, as results' temporary files of dead writers are, and says so.
TEST(MutateTool, TheNextRunRemovesTheCopyOfARunKilledWithItsJanitor) {
  TempDir dir;
  const fs::path tmp = dir.path() / "tmp", log = dir.path() / "log";
  fs::create_directories(tmp);
  fs::create_directories(dir.path() / "empty");
  const pid_t pid = start_tool("mutate --filter D_GGX,F_Schlick --max-samples 4096", tmp, log);
  ASSERT_GT(pid, 0);
  std::vector<fs::path> made;
  int status = 0;
  bool ended = false;
  for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
       made.empty() && !ended && std::chrono::steady_clock::now() < until;) {
    for (const auto& d : scratch_dirs(tmp))
      if (fs::exists(d / ScratchLibrary::kOwnerFile)) made.push_back(d);
    ended = made.empty() && waitpid(pid, &status, WNOHANG) == pid;
    if (made.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!ended) {
    for (const pid_t child : children_of(pid)) kill(child, SIGKILL);  // the janitor, and the worker if it runs
    kill(-pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  ASSERT_EQ(made.size(), 1u) << "no copy with an owner in $TMPDIR while the run ran:" << listing(made) << "\n"
                             << read_text(log);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(fs::exists(made[0])) << "the janitor ran after all: nothing left to sweep";
  const ToolRun r = run_command("TMPDIR=" + tmp.string() + " " + tool_path().string() + " mutate --library-root " +
                                (dir.path() / "empty").string() + " --filter F_Schlick");
  EXPECT_NE(r.output.find("note: removed " + made[0].string() + ", the scratch copy of a mutate run that no longer runs"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(scratch_dirs(tmp).empty()) << listing(scratch_dirs(tmp));
}

// A failure while the copy is made (a file the user cannot read) leaves no directory, neither
// in $TMPDIR nor in /tmp (where the copy that failed used to stay). The tool runs as a user
// who is not root, whom a mode stops from reading.
TEST(MutateTool, ASetUpFailureLeavesNoScratchCopy) {
  const auto user = as_user_not_root();
  if (!user) GTEST_SKIP() << "the tool cannot be run here as a user who is not root (no setpriv, or nobody cannot start it)";
  const auto& [as_user, uid] = *user;
  TempDir dir;
  open_to_all(dir.path());
  const fs::path lib = dir.path() / "lib", tmp = dir.path() / "tmp", secret = lib / "common/secret.glsl";
  write_text(lib / "common/brdf.glsl", read_text(SHADERCONF_SOURCE_DIR "/glsl/common/brdf.glsl"));
  write_text(secret, "float s(float x) { return x; }\n");
  fs::permissions(secret, fs::perms::none);
  fs::create_directories(tmp);
  fs::permissions(tmp, fs::perms::all);
  const auto started = fs::file_time_type::clock::now() - std::chrono::seconds(1);
  const ToolRun r = run_command("TMPDIR=" + tmp.string() + " " + as_user + tool_path().string() +
                                " mutate --library-root " + lib.string() + " --filter F_Schlick");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("cannot copy the library to its scratch directory: cannot copy " + secret.string()),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(scratch_dirs(tmp).empty()) << listing(scratch_dirs(tmp));
  for (const auto& d : scratch_dirs("/tmp")) {
    struct stat st {};
    std::error_code ec;
    if (lstat(d.c_str(), &st) == 0 && st.st_uid == uid && fs::last_write_time(d, ec) >= started)
      ADD_FAILURE() << "left in /tmp: " << d;
  }
}

// `run` and `mutate` read the library's shaderconf.json alike: a relative include directory
// names a place beside the original tree, where a file its library includes is. `mutate`
// resolved it against its copy (no such directory there), and failed.
TEST(MutateTool, RelativeIncludeDirsAreResolvedAgainstTheOriginalTree) {
  TempDir dir;
  const fs::path lib = library_copy(dir.path());
  write_text(dir.path() / "third_party/sc_beside.glsl", "// beside the library, found through its include_dirs\n#define SC_BESIDE 1\n");
  replace_in(lib / "common/brdf.glsl", "#include \"common/constants.glsl\"",
             "#include \"common/constants.glsl\"\n#include \"sc_beside.glsl\"");
  write_text(lib / "shaderconf.json", R"({"format": "shaderconf-library", "version": 1, "include_dirs": ["../third_party"]})");
  const ToolRun run = run_tool("run --library-root " + lib.string() + " --filter F_Schlick --max-samples 4096");
  EXPECT_EQ(run.rc, 0) << run.output;
  const ToolRun r = run_tool("mutate --library-root " + lib.string() + kQuickMutate);
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("mutation score: "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("does not pass on the unmutated library"), std::string::npos) << r.output;
}

// Every option is checked before any work: each of these is refused with one line and exit 2,
// and no mutant runs (no "shaderconf mutate:" line). The shard and score checks let them
// through; an empty filter or output was taken as none; an unwritable --output and a --junit
// naming a directory were refused only after every mutant had run.
TEST(MutateTool, EveryOptionIsCheckedBeforeAnyWork) {
  TempDir dir;
  write_text(dir.path() / "a-file", "x\n");
  fs::create_directories(dir.path() / "a-dir");
  const std::string file = (dir.path() / "a-file").string(), adir = (dir.path() / "a-dir").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--filter F_Schlick --shard 1/-4", "'1/-4' is not K/N"},
      {"--filter F_Schlick --shard ''", "'' is not K/N"},
      {"--filter F_Schlick --shard 0/2", "'0/2' is not K/N"},
      {"--filter F_Schlick --shard 3/2", "'3/2' is not K/N"},
      {"--filter F_Schlick --shard 1/2x", "'1/2x' is not K/N"},
      {"--filter ''", "an empty value"},
      {"--filter NoSuchFunction", "--filter pattern 'NoSuchFunction' matches no function under test"},
      {"--filter F_Schlick --output ''", "an empty value"},
      {"--filter F_Schlick --junit ''", "an empty value"},
      {"--filter F_Schlick --equivalent ''", "an empty value"},
      {"--filter F_Schlick --device ''", "an empty value"},
      {"--filter F_Schlick --min-score nan", "'nan' is not a percentage from 0 to 100"},
      {"--filter F_Schlick --min-score inf", "'inf' is not a percentage from 0 to 100"},
      {"--filter F_Schlick --min-score 101", "'101' is not a percentage from 0 to 100"},
      {"--filter F_Schlick --output /proc/version", "cannot write '/proc/version'"},
      {"--filter F_Schlick --junit " + adir, "'" + adir + "' is a directory"},
      {"--filter F_Schlick --output " + file + "/x.json", "cannot write '" + file + "/x.json': " + file + " is not a directory"},
  };
  for (const auto& [args, message] : cases) {
    const ToolRun r = run_tool("mutate " + args);
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << "expected: " << message << "\n" << r.output;
    EXPECT_EQ(r.output.find("shaderconf mutate:"), std::string::npos) << "work started:\n" << r.output;
    const std::string said = r.output.substr(r.output.find('\n') + 1);
    EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << "one line:\n" << r.output;
  }
}

}  // namespace
}  // namespace sc::testing
