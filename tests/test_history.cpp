// The run history (harness/history.h): a run is recorded whole or not at all, even when the
// process dies half-way, and two processes writing at once leave a sound database with both
// writers' runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "harness/error.h"
#include "harness/history.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json run_doc(const std::string& created, uint64_t ggx_max, int functions = 4) {
  json fns = json::array();
  for (int i = 0; i < functions; ++i) {
    const std::string id = i == 0 ? "D_GGX" : "F" + std::to_string(i);
    fns.push_back({{"id", id},
                   {"function", id},
                   {"file", "common/brdf.glsl"},
                   {"samples", 1 << 20},
                   {"values", 1 << 20},
                   {"verdict", "pass"},
                   {"failed", 0},
                   {"stats", {{"max_ulp", i == 0 ? ggx_max : 3}, {"p999_ulp", 2}, {"p99_ulp", 1}, {"p50_ulp", 0},
                              {"mean_ulp", 0.25}, {"nonfinite", 0}}},
                   {"histogram", {{"bins", {"0", "1", "2"}}, {"counts", {5, 6, 7}}, {"nonfinite", 0}}}});
  }
  return {{"format", "shaderconf-results"},
          {"version", 1},
          {"created", created},
          {"git", {{"commit", "0123456789abcdef"}, {"branch", "main"}, {"dirty", false}}},
          {"driver", {{"driver_id", "MESA_LLVMPIPE"}, {"driver_name", "llvmpipe"}, {"driver_info", "Mesa 22.3.6"},
                      {"driver_version", "0.0.1"}, {"device", "llvmpipe (LLVM 15.0.6, 256 bits)"}}},
          {"functions", fns}};
}

TEST(History, RecordsARunAndReadsItBack) {
  TempDir tmp;
  History h(tmp.path() / "sub" / "h.sqlite");
  const auto rec = h.record(run_doc("2026-12-12T10:00:00Z", 2807), "run");
  EXPECT_FALSE(rec.duplicate);
  const auto runs = h.runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].commit, "0123456789abcdef");
  EXPECT_EQ(runs[0].branch, "main");
  EXPECT_EQ(runs[0].driver_key, "MESA_LLVMPIPE");
  EXPECT_EQ(runs[0].driver_info, "Mesa 22.3.6");
  EXPECT_EQ(runs[0].device, "llvmpipe (LLVM 15.0.6, 256 bits)");
  EXPECT_EQ(runs[0].created, "2026-12-12T10:00:00Z");
  const auto fns = h.functions(rec.run_id);
  ASSERT_EQ(fns.size(), 4u);
  EXPECT_EQ(fns[0].id, "D_GGX");
  EXPECT_EQ(fns[0].max_ulp, 2807u);
  EXPECT_EQ(fns[0].counts, (std::vector<uint64_t>{5, 6, 7}));
  EXPECT_EQ(fns[0].bins, (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_EQ(h.integrity_check(), "ok");
}

TEST(History, TheSameDocumentIsRecordedOnce) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  const auto a = h.record(run_doc("2026-12-12T10:00:00Z", 2807), "a.json");
  const auto b = h.record(run_doc("2026-12-12T10:00:00Z", 2807), "copy-of-a.json");
  EXPECT_TRUE(b.duplicate);
  EXPECT_EQ(a.run_id, b.run_id);
  EXPECT_EQ(h.runs().size(), 1u);
}

TEST(History, AnExceptionHalfWayLeavesNoPartialRecord) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  h.record(run_doc("2026-12-12T10:00:00Z", 2807), "run");
  EXPECT_THROW(h.record(run_doc("2026-12-12T11:00:00Z", 2900), "run",
                        [](size_t i) {
                          if (i == 1) throw Error("interrupted");
                        }),
               Error);
  EXPECT_EQ(h.runs().size(), 1u);
  EXPECT_EQ(h.all_functions().size(), 4u);
  // And the connection is usable again.
  h.record(run_doc("2026-12-12T12:00:00Z", 2900), "run");
  EXPECT_EQ(h.runs().size(), 2u);
}

// The process is killed (SIGKILL: no destructor, no rollback, no close) after two of four
// function rows are written: the next connection finds the first run only.
TEST(History, AProcessKilledHalfWayLeavesNoPartialRecord) {
  TempDir tmp;
  const fs::path db = tmp.path() / "h.sqlite";
  { History(db).record(run_doc("2026-12-12T10:00:00Z", 2807), "run"); }
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    History h(db);
    h.record(run_doc("2026-12-12T11:00:00Z", 2900), "run", [](size_t i) {
      if (i == 1) raise(SIGKILL);
    });
    _exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the child was to die half-way; status " << status;
  History h(db);
  EXPECT_EQ(h.integrity_check(), "ok");
  ASSERT_EQ(h.runs().size(), 1u);
  EXPECT_EQ(h.runs()[0].created, "2026-12-12T10:00:00Z");
  EXPECT_EQ(h.all_functions().size(), 4u);
}

// Two processes record 20 runs each at once; every transaction sleeps inside itself so that the
// other writer must wait on the lock (busy timeout) rather than fail.
TEST(History, TwoConcurrentWritersBothSucceed) {
  TempDir tmp;
  const fs::path db = tmp.path() / "h.sqlite";
  { History init(db); }
  constexpr int kRuns = 20;
  int go[2];
  ASSERT_EQ(pipe(go), 0);
  pid_t kids[2];
  for (int w = 0; w < 2; ++w) {
    kids[w] = fork();
    ASSERT_GE(kids[w], 0);
    if (kids[w] == 0) {
      close(go[1]);
      char c;
      if (read(go[0], &c, 1) != 0) _exit(3);  // the parent closes the pipe: both start together
      try {
        History h(db);
        for (int i = 0; i < kRuns; ++i) {
          char created[64];
          std::snprintf(created, sizeof created, "2026-12-12T%02d:%02d:00Z", w, i);
          h.record(run_doc(created, 2807 + uint64_t(i)), "writer " + std::to_string(w),
                   [](size_t) { usleep(2000); });
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "writer %d: %s\n", w, e.what());
        _exit(1);
      }
      _exit(0);
    }
  }
  close(go[0]);
  close(go[1]);
  for (int w = 0; w < 2; ++w) {
    int status = 0;
    ASSERT_EQ(waitpid(kids[w], &status, 0), kids[w]);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "writer " << w << " failed (see its stderr above)";
  }
  History h(db);
  EXPECT_EQ(h.integrity_check(), "ok");
  EXPECT_EQ(h.runs().size(), size_t(2 * kRuns));
  EXPECT_EQ(h.all_functions().size(), size_t(2 * kRuns * 4));
}

TEST(History, PathOptionEnvironmentAndOff) {
  unsetenv("SHADERCONF_HISTORY");
  EXPECT_EQ(history_path("", "/b/history.sqlite"), fs::path("/b/history.sqlite"));
  EXPECT_EQ(history_path("/x.sqlite", "/b/history.sqlite"), fs::path("/x.sqlite"));
  EXPECT_TRUE(history_path("off", "/b/history.sqlite").empty());
  setenv("SHADERCONF_HISTORY", "/env.sqlite", 1);
  EXPECT_EQ(history_path("", "/b/history.sqlite"), fs::path("/env.sqlite"));
  setenv("SHADERCONF_HISTORY", "off", 1);
  EXPECT_TRUE(history_path("", "/b/history.sqlite").empty());
  unsetenv("SHADERCONF_HISTORY");
}

TEST(History, UnopenableDatabaseNamesItsPath) {
  try {
    History h("/proc/no-such-dir/h.sqlite");
    FAIL() << "opened a database under /proc";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/no-such-dir/h.sqlite"), std::string::npos) << e.what();
  }
}

// `shaderconf history import`: files from other machines, each once.
TEST(HistoryTool, ImportRecordsEachFileOnce) {
  TempDir tmp;
  const fs::path a = tmp.path() / "a.json", b = tmp.path() / "b.json", db = tmp.path() / "h.sqlite";
  std::ofstream(a) << run_doc("2026-12-12T10:00:00Z", 2807).dump();
  std::ofstream(b) << run_doc("2026-12-12T11:00:00Z", 2808).dump();
  const ToolRun r = run_tool("history --history " + db.string() + " import " + a.string() + " " + b.string() + " " + a.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find(a.string() + ": already recorded as run 1"), std::string::npos) << r.output;
  EXPECT_EQ(History(db).runs().size(), 2u);
  const ToolRun list = run_tool("history --history " + db.string() + " list");
  EXPECT_NE(list.output.find("0123456789"), std::string::npos) << list.output;
  const ToolRun bad = run_tool("history --history " + db.string() + " import " + (tmp.path() / "missing.json").string());
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.output.find("cannot read"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace sc::testing
