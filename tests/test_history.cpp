// The run history (harness/report/history.h): a run is recorded whole or not at all, even when the
// process dies half-way, and two processes writing at once leave a sound database with both
// writers' runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <grp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <optional>

#include "harness/core/error.h"
#include "harness/report/history.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json run_doc(const std::string& created, uint64_t ggx_max, int functions = 4) {
  json fns = json::array();
  for (int i = 0; i < functions; ++i) {
    // Names from a table: GCC 12 misreads "F" + std::to_string(i), inlined here, as an
    // overlapping memcpy (-Werror=restrict, GCC bug 105329).
    static const char* const kIds[] = {"D_GGX", "F1", "F2", "F3", "F4", "F5", "F6", "F7"};
    const std::string id = kIds[size_t(i) % std::size(kIds)];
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


// A history of three runs, closed (the WAL checkpointed into the file), then page 2 (the
// root of table runs) overwritten with garbage.
fs::path corrupt_history(const fs::path& dir) {
  const fs::path db = dir / "corrupt.sqlite";
  {
    History h(db);
    for (int i = 0; i < 3; ++i) h.record(run_doc("2026-12-12T1" + std::to_string(i) + ":00:00Z", 2807), "run");
  }
  EXPECT_FALSE(fs::exists(db.string() + "-wal")) << "the last connection was to checkpoint the WAL";
  std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(4096);
  const std::string garbage(512, '\xa5');
  f.write(garbage.data(), std::streamsize(garbage.size()));
  return db;
}

std::string bytes_of(const fs::path& p) { return read_text(p); }

TEST(History, ACorruptDatabaseIsRefusedNamingItsPath) {
  TempDir tmp;
  const fs::path db = corrupt_history(tmp.path());
  const std::string before = bytes_of(db);
  for (auto mode : {History::Mode::create, History::Mode::read_only}) {
    try {
      History h(db, mode);
      FAIL() << "opened a corrupt database";
    } catch (const HistoryCorrupt& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(db.string()), std::string::npos) << m;
      EXPECT_NE(m.find("corrupt"), std::string::npos) << m;
      EXPECT_NE(m.find("Move it aside"), std::string::npos) << m;
    }
  }
  EXPECT_EQ(bytes_of(db), before) << "the corrupt database was written to";
}

std::string pragma(const fs::path& db, const char* sql) {
  sqlite3* c = nullptr;
  EXPECT_EQ(sqlite3_open(db.c_str(), &c), SQLITE_OK);
  std::string out;
  char* err = nullptr;
  sqlite3_exec(
      c, sql,
      [](void* o, int, char** v, char**) {
        *static_cast<std::string*>(o) += v[0] ? v[0] : "";
        return 0;
      },
      &out, &err);
  if (err) out += err;
  sqlite3_free(err);
  sqlite3_close(c);
  return out;
}

// An index that no longer matches its table (here its definition rewritten under it, as a
// damaged index page would leave it): every page is sound, so quick_check passes, and only
// the full check sees it.
TEST(History, AnIndexThatDisagreesWithItsTableIsRefused) {
  TempDir tmp;
  const fs::path db = tmp.path() / "h.sqlite";
  { History(db).record(run_doc("2026-12-12T10:00:00Z", 2807), "run"); }
  pragma(db,
         "PRAGMA writable_schema=ON; UPDATE sqlite_master SET sql = 'CREATE INDEX function_results_by_id ON "
         "function_results(file, run_id)' WHERE name = 'function_results_by_id'");
  ASSERT_EQ(pragma(db, "PRAGMA quick_check"), "ok") << "the damage was to be invisible to quick_check";
  EXPECT_THROW(History h(db, History::Mode::read_only), HistoryCorrupt);
  EXPECT_THROW(History h(db), HistoryCorrupt);
}

TEST(History, AFileThatIsNotSQLiteIsRefusedAndKept) {
  TempDir tmp;
  const fs::path db = tmp.path() / "h.sqlite";
  const std::string json_text = run_doc("2026-12-12T10:00:00Z", 2807).dump(2);
  std::ofstream(db) << json_text;
  for (auto mode : {History::Mode::create, History::Mode::read_only}) {
    try {
      History h(db, mode);
      FAIL() << "opened a JSON file as the history";
    } catch (const HistoryCorrupt& e) {
      EXPECT_NE(std::string(e.what()).find("is not an SQLite database"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(db.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(bytes_of(db), json_text);
  EXPECT_FALSE(fs::exists(db.string() + "-wal"));
}

TEST(History, AnotherProgramsDatabaseIsNotWrittenInto) {
  TempDir tmp;
  const fs::path db = tmp.path() / "other.sqlite";
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "CREATE TABLE notes (t TEXT); INSERT INTO notes VALUES (1)", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(other);
  const std::string before = bytes_of(db);
  EXPECT_THROW(History h(db), HistoryCorrupt);
  EXPECT_EQ(bytes_of(db), before);
}

TEST(History, ReadOnlyNeverCreatesADatabase) {
  TempDir tmp;
  const fs::path db = tmp.path() / "typo" / "h.sqlite";
  try {
    History h(db, History::Mode::read_only);
    FAIL() << "opened a history that does not exist";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no history at " + db.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(db.parent_path()));
  // And a history that exists reads back in read-only mode (WAL included).
  const fs::path real = tmp.path() / "h.sqlite";
  { History(real).record(run_doc("2026-12-12T10:00:00Z", 2807), "run"); }
  EXPECT_EQ(History(real, History::Mode::read_only).runs().size(), 1u);
}

// Issue 26, item 10: `history list` and `dashboard` needed write access to the history's
// directory. SQLite reads a WAL database through its -shm index, which a reader makes beside the
// file when the last writer has closed: in a directory the user may not write to that failed
// ("attempt to write a readonly database"). Root ignores permissions, so where the tests run as
// root the reading is done as nobody (uid 65534, setpriv for the tool, setuid in a child for
// the library); as another user the directory's mode alone makes it read-only.
constexpr uid_t kNobody = 65534;

std::string as_reader(const std::string& cmd) {
  return geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " + cmd : cmd;
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// tmp/ro/h.sqlite with one run (WAL mode, its writer closed: no -wal or -shm left), the file
// 0444 and its directory 0555; the modes are given back at the end, so that TempDir can remove
// it as any user.
struct ReadOnlyHistory {
  explicit ReadOnlyHistory(const fs::path& tmp, const char* name = "ro") : dir(tmp / name), db(dir / "h.sqlite") {
    fs::permissions(tmp, fs::perms(0755));  // the reader must reach it (mkdtemp makes 0700)
    { History(db).record(run_doc("2026-12-12T10:00:00Z", 2807), "run"); }
  }
  void lock() {
    fs::permissions(db, fs::perms(0444));
    fs::permissions(dir, fs::perms(0555));
  }
  void unlock() {
    std::error_code ec;
    fs::permissions(dir, fs::perms(0755), ec);
    fs::permissions(db, fs::perms(0644), ec);
  }
  ~ReadOnlyHistory() { unlock(); }
  fs::path dir, db;
};

// `body` in a child process that reads as the user above; its exit status (0: every check held).
int as_reader_in_child(const std::function<int()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (geteuid() == 0 && (setgroups(0, nullptr) != 0 || setgid(kNobody) != 0 || setuid(kNobody) != 0)) _exit(90);
    int rc = 91;
    try {
      rc = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      rc = 92;
    }
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(HistoryTool, ListAndDashboardReadAHistoryInAReadOnlyDirectory) {
  TempDir tmp;
  ReadOnlyHistory h(tmp.path());
  h.lock();
  const std::string before = bytes_of(h.db);
  const fs::path dash = tmp.path() / "dash";
  fs::create_directory(dash);
  fs::permissions(dash, fs::perms(0777));
  const ToolRun list = run_command(as_reader(tool_path().string() + " history --history " + h.db.string() + " list"));
  EXPECT_EQ(list.rc, 0) << list.output;
  EXPECT_NE(list.output.find("2026-12-12T10:00:00Z"), std::string::npos) << list.output;
  const std::string golden = std::string(SHADERCONF_SOURCE_DIR) + "/golden";
  const ToolRun page = run_command(as_reader(tool_path().string() + " dashboard --history " + h.db.string() + " --output " +
                                             dash.string() + " --golden " + golden + " --baseline " + golden + "/baseline"));
  EXPECT_EQ(page.rc, 0) << page.output;
  EXPECT_TRUE(fs::exists(dash / "index.html")) << page.output;
  // Nothing was written beside the database, and the database is as it was.
  EXPECT_EQ(names_in(h.dir), std::vector<std::string>{"h.sqlite"});
  EXPECT_EQ(bytes_of(h.db), before);
}

// Which way the library reads: through SQLite's -shm index (locks, safe beside writers) where it
// can make one, as an immutable file only where it cannot.
TEST(History, ReadOnlyReadsAsAnImmutableFileOnlyWhereItMust) {
  TempDir tmp;
  // Where the directory is writable (a history of its own: a read-only reader leaves the index
  // it made behind, and a later reader would use it).
  const ReadOnlyHistory writable(tmp.path(), "rw");
  EXPECT_FALSE(History(writable.db, History::Mode::read_only).immutable());
  // A directory name that an SQLite URI must escape ('?' ends the path, '%' starts an escape)
  // and that is not UTF-8.
  ReadOnlyHistory h(tmp.path(), "ro?%25\xff#");
  h.lock();
  const int rc = as_reader_in_child([&] {
    History r(h.db, History::Mode::read_only);
    if (!r.immutable()) return 1;
    if (r.runs().size() != 1 || r.functions(r.runs()[0].id).size() != 4) return 2;
    return r.integrity_check() == "ok" ? 0 : 3;
  });
  EXPECT_EQ(rc, 0) << "1: read through the index, 2: not the recorded run, 3: integrity_check failed";
  EXPECT_EQ(names_in(h.dir), std::vector<std::string>{"h.sqlite"});
}

// A history whose -wal holds a run not yet in the database (its writer was killed) cannot be
// read as an immutable file, which would leave that run out without a word: it is refused.
TEST(History, ARunStillInTheWalIsNotLeftOutByAnImmutableRead) {
  TempDir tmp;
  ReadOnlyHistory h(tmp.path());
  const pid_t writer = fork();
  if (writer == 0) {
    History w(h.db);
    w.record(run_doc("2026-12-12T11:00:00Z", 2900), "run");
    raise(SIGKILL);  // no close: the run stays in the -wal
  }
  int status = 0;
  waitpid(writer, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GT(fs::file_size(h.db.string() + "-wal"), 0u);
  fs::remove(h.db.string() + "-shm");  // the index a reader would have to make again
  h.lock();
  const int rc = as_reader_in_child([&] {
    try {
      History r(h.db, History::Mode::read_only);
      return 1;
    } catch (const Error& e) {
      return std::string(e.what()).find(h.db.string() + "-wal holds changes not yet in the database") != std::string::npos ? 0
                                                                                                                            : 2;
    }
  });
  EXPECT_EQ(rc, 0) << "1: read (and left the second run out), 2: another error";
  // Where the index can be made, both runs are read.
  h.unlock();
  EXPECT_EQ(History(h.db, History::Mode::read_only).runs().size(), 2u);
}

// Issue 26, item 8: a results document with a path that is not UTF-8 threw from dump() and
// was not recorded. It is recorded with those bytes as text (utf8_text).
TEST(History, ANameThatIsNotUtf8IsRecordedAsText) {
  TempDir tmp;
  json doc = run_doc("2026-12-12T10:00:00Z", 2807);
  doc["library_root"] = "/tmp/lib\xff";
  doc["functions"][0]["file"] = "common/brdf\xff.glsl";
  History h(tmp.path() / "h.sqlite");
  const auto rec = h.record(doc, "results\xfe.json");
  EXPECT_FALSE(rec.duplicate);
  EXPECT_EQ(h.runs().at(0).source, "results\\xFE.json");
  EXPECT_EQ(h.functions(rec.run_id).at(0).file, "common/brdf\\xFF.glsl");
  EXPECT_EQ(h.document(rec.run_id)["library_root"], "/tmp/lib\\xFF");
  EXPECT_TRUE(h.record(doc, "results\xfe.json").duplicate);  // the same document, the same digest
}

TEST(HistoryTool, ListDashboardAndImportRefuseACorruptHistory) {
  TempDir tmp;
  const fs::path db = corrupt_history(tmp.path());
  const std::string before = bytes_of(db);
  const fs::path a = tmp.path() / "a.json";
  std::ofstream(a) << run_doc("2026-12-12T20:00:00Z", 2807).dump();
  for (const std::string& args : {"history --history " + db.string() + " list",
                                 "history --history " + db.string() + " import " + a.string(),
                                 "dashboard --history " + db.string() + " --output " + (tmp.path() / "dash").string()}) {
    const ToolRun r = run_tool(args);
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_NE(r.output.find(db.string() + " is corrupt"), std::string::npos) << r.output;
  }
  EXPECT_EQ(bytes_of(db), before);
  EXPECT_FALSE(fs::exists(tmp.path() / "dash" / "index.html"));
}

TEST(HistoryTool, ListAndDashboardOnAMissingPathCreateNothing) {
  TempDir tmp;
  const fs::path db = tmp.path() / "mistyped.sqlite";
  const ToolRun list = run_tool("history --history " + db.string() + " list");
  EXPECT_EQ(list.rc, 2) << list.output;
  EXPECT_NE(list.output.find("no history at " + db.string()), std::string::npos) << list.output;
  const ToolRun dash = run_tool("dashboard --history " + db.string() + " --output " + (tmp.path() / "d").string());
  EXPECT_EQ(dash.rc, 2) << dash.output;
  EXPECT_NE(dash.output.find("no history at " + db.string()), std::string::npos) << dash.output;
  EXPECT_FALSE(fs::exists(db));
}

TEST(HistoryTool, ImportOfTheWrongShapeIsAnErrorNotACrash) {
  TempDir tmp;
  const fs::path db = tmp.path() / "h.sqlite";
  json bad_driver = run_doc("2026-12-12T10:00:00Z", 2807);
  bad_driver["driver"] = "x";
  for (const std::string& text : {std::string("[1, 2]"), std::string("\"shaderconf-results\""), bad_driver.dump()}) {
    const fs::path f = tmp.path() / "bad.json";
    std::ofstream(f) << text;
    const ToolRun r = run_tool("history --history " + db.string() + " import " + f.string());
    EXPECT_EQ(r.rc, 2) << r.output;
  }
  const ToolRun dir = run_tool("history --history " + db.string() + " import " + tmp.path().string());
  EXPECT_EQ(dir.rc, 2) << dir.output;
  EXPECT_NE(dir.output.find("is a directory"), std::string::npos) << dir.output;
}

// --output naming the history (directly, relatively, through a symbolic link or a hard link)
// is refused before anything runs, for `run` and the commands that run the suite; the
// history keeps its runs. Each command is given a quick selection, so that without the check
// it would run and pass instead of hanging the test.
TEST(HistoryTool, OutputThatIsTheHistoryIsRefused) {
  TempDir tmp;
  const fs::path db = tmp.path() / "h.sqlite";
  { History(db).record(run_doc("2026-12-12T10:00:00Z", 2807), "run"); }
  fs::create_directory(tmp.path() / "sub");
  fs::create_symlink(db, tmp.path() / "link.json");
  const std::string quick = " --filter Fd_Lambert --max-samples 256 --no-validation --history " + db.string();
  const std::string cd = "cd " + (tmp.path() / "sub").string() + " && " + tool_path().string() + " ";
  for (const std::string& cmd : {tool_path().string() + " run" + quick + " --output " + db.string(),
                                cd + "run" + quick + " --output ../sub/../h.sqlite",
                                tool_path().string() + " run" + quick + " --output " + (tmp.path() / "link.json").string(),
                                tool_path().string() + " run" + quick + " --output " + db.string() + "-wal",
                                tool_path().string() + " run" + quick + " --junit " + db.string(),
                                tool_path().string() + " gate" + quick + " -o " + db.string(),
                                tool_path().string() + " baseline update" + quick + " --junit " + db.string()}) {
    const ToolRun r = run_command(cmd);
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_NE(r.output.find("is the history database"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("shaderconf run:"), std::string::npos) << "the suite ran:\n" << r.output;
  }
  History h(db, History::Mode::read_only);
  EXPECT_EQ(h.runs().size(), 1u);
  EXPECT_EQ(h.integrity_check(), "ok");
}

// A run with a corrupt history still writes its results and keeps its exit status; the
// history is left as it was.
TEST(HistoryTool, ARunWithACorruptHistoryWritesItsResults) {
  TempDir tmp;
  const fs::path db = corrupt_history(tmp.path());
  const std::string before = bytes_of(db);
  const fs::path out = tmp.path() / "results.json";
  const ToolRun r = run_tool("run --filter Fd_Lambert --max-samples 4096 --no-validation --history " + db.string() +
                             " --output " + out.string());
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("not recorded in the history: the history " + db.string() + " is corrupt"), std::string::npos)
      << r.output;
  EXPECT_TRUE(json::parse(read_text(out)).is_object());
  EXPECT_EQ(bytes_of(db), before);
}


// --- where a run comes from: branch, pull request, commit links (issue 28) --------------

// A history as version 1 wrote it: runs without the origin columns of version 2.
fs::path version_1_history(const fs::path& dir) {
  const fs::path db = dir / "v1.sqlite";
  {
    History h(db);
    h.record(run_doc("2026-12-12T10:00:00Z", 2807), "run");
  }
  sqlite3* raw = nullptr;
  EXPECT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(raw,
                         "ALTER TABLE runs DROP COLUMN commit_link; ALTER TABLE runs DROP COLUMN change_request; "
                         "PRAGMA user_version=1",
                         nullptr, nullptr, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(raw);
  sqlite3_close(raw);
  return db;
}

int user_version(const fs::path& db) {
  sqlite3* raw = nullptr;
  sqlite3_open(db.c_str(), &raw);
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(raw, "PRAGMA user_version", -1, &s, nullptr);
  const int v = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_int(s, 0) : -1;
  sqlite3_finalize(s);
  sqlite3_close(raw);
  return v;
}

// A history written before runs had an origin is read as it is (a reader never writes it), and
// the next writer adds the columns: its old runs keep their branch and get no link.
TEST(History, AVersion1HistoryIsReadAndMigratedByTheNextWriter) {
  TempDir tmp;
  const fs::path db = version_1_history(tmp.path());
  ASSERT_EQ(user_version(db), 1);
  {
    const History reader(db, History::Mode::read_only);
    const auto runs = reader.runs();
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_EQ(runs[0].branch, "main");
    EXPECT_EQ(runs[0].commit_link, "");
  }
  EXPECT_EQ(user_version(db), 1) << "a reader migrated the file";
  History writer(db);
  EXPECT_EQ(user_version(db), 2);
  RunOrigin origin;
  origin.branch = "feature";
  origin.change_request = "7";
  origin.commit_link = "https://example.org/r/commit/{commit}";
  writer.record(run_doc("2026-12-12T11:00:00Z", 2900), "run", origin);
  const auto runs = writer.runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].branch, "main");
  EXPECT_EQ(commit_url(runs[0]), "") << "recorded before links were";
  EXPECT_EQ(runs[1].branch, "feature");
  EXPECT_EQ(runs[1].change_request, "7");
  EXPECT_EQ(commit_url(runs[1]), "https://example.org/r/commit/0123456789abcdef");
  EXPECT_EQ(writer.integrity_check(), "ok");
}

// The CI's branch over git's: a pull request's checkout is a detached merge commit.
TEST(History, TheOriginComesFromTheOptionThenTheCIsEnvironment) {
  using Env = std::map<std::string, std::string>;
  auto from = [](const Env& env, const std::string& option = {}) {
    return run_origin(option, [&env](const char* name) -> const char* {
      const auto it = env.find(name);
      return it == env.end() ? nullptr : it->second.c_str();
    });
  };
  TempDir tmp;
  const fs::path event = tmp.path() / "event.json";
  std::ofstream(event) << R"({"pull_request": {"number": 12, "head": {"sha": "abcdef0123456", "repo": {"full_name": "o/renderer"}}}})";
  const Env github = {{"GITHUB_ACTIONS", "true"}, {"GITHUB_REPOSITORY", "o/renderer"}, {"GITHUB_SERVER_URL", "https://github.com"},
                      {"GITHUB_SHA", "0123456789abcdef"}};
  Env pr_env = github;
  pr_env.insert({{"GITHUB_HEAD_REF", "fix-ggx"}, {"GITHUB_REF_NAME", "12/merge"}, {"GITHUB_EVENT_NAME", "pull_request"},
                 {"GITHUB_BASE_REF", "main"}, {"GITHUB_EVENT_PATH", event.string()}});
  const RunOrigin pr = from(pr_env);
  EXPECT_EQ(pr.branch, "fix-ggx");
  EXPECT_EQ(pr.change_request, "12");
  EXPECT_EQ(pr.commit_link, "https://github.com/o/renderer/commit/{commit}");
  Env push_env = github;
  push_env.insert({{"GITHUB_REF_NAME", "main"}, {"GITHUB_EVENT_NAME", "push"}});
  const RunOrigin push = from(push_env);
  EXPECT_EQ(push.branch, "main");
  EXPECT_EQ(push.change_request, "");
  EXPECT_EQ(push.commit_link, "https://github.com/o/renderer/commit/{commit}");
  const RunOrigin mr = from({{"GITLAB_CI", "true"}, {"CI_MERGE_REQUEST_SOURCE_BRANCH_NAME", "fix-ggx"},
                             {"CI_COMMIT_REF_NAME", "fix-ggx"}, {"CI_MERGE_REQUEST_IID", "3"}, {"CI_COMMIT_SHA", "0123456789abcdef"},
                             {"CI_PROJECT_URL", "https://gitlab.example.org/g/renderer/"}});
  EXPECT_EQ(mr.branch, "fix-ggx");
  EXPECT_EQ(mr.change_request, "3");
  EXPECT_EQ(mr.commit_link, "https://gitlab.example.org/g/renderer/-/commit/{commit}");
  EXPECT_EQ(from(Env{}).branch, "") << "no CI: the document's branch stands";
  EXPECT_EQ(from(Env{}).commit_link, "");
  EXPECT_EQ(from(push_env, "release").branch, "release") << "--branch wins";
}

// A detached checkout's git branch ("HEAD") is no branch; the origin's branch is recorded over
// the document's, and `history import --branch` and `history list` carry it.
TEST(HistoryTool, ImportRecordsTheBranchGivenAndListShowsIt) {
  TempDir tmp;
  const fs::path a = tmp.path() / "a.json", b = tmp.path() / "b.json", db = tmp.path() / "h.sqlite";
  json detached = run_doc("2026-12-12T10:00:00Z", 2807);
  detached["git"]["branch"] = "HEAD";
  std::ofstream(a) << detached.dump();
  std::ofstream(b) << run_doc("2026-12-12T11:00:00Z", 2808).dump();
  {
    History h(db);
    h.record(detached, "a.json");
  }
  EXPECT_EQ(History(db).runs().at(0).branch, "");
  const ToolRun r = run_command("env -u GITHUB_ACTIONS -u GITHUB_REPOSITORY -u GITLAB_CI -u CI_PROJECT_URL " +
                                tool_path().string() + " history --history " + db.string() + " import --branch release-2 " +
                                b.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto runs = History(db).runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[1].branch, "release-2") << "over the file's main";
  const ToolRun list = run_tool("history --history " + db.string() + " list");
  EXPECT_NE(list.output.find("release-2"), std::string::npos) << list.output;
}


// A run's rendered golden images are kept with it, bytes as they were; a run that is not
// recorded takes none, and a history from before the table reads as having none.
TEST(History, ARunKeepsItsRenderedImages) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  const auto rec = h.record(run_doc("2026-12-12T10:00:00Z", 2807), "run");
  HistoryImage im;
  im.name = "D_GGX_heatmap";
  im.function = "D_GGX";
  im.sidecar = {{"format", "shaderconf-golden-image"}, {"name", "D_GGX_heatmap"}, {"views", json::array()}};
  im.file = "D_GGX_heatmap_ulp.png";
  im.bytes = std::string("\x89PNG\r\n\x1a\n\0\0\xff", 11);
  h.record_images(rec.run_id, {im});
  h.record_images(rec.run_id, {im});  // again: replaced, not doubled
  const auto back = h.images(rec.run_id);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].bytes, im.bytes) << "every byte, the NULs included";
  EXPECT_EQ(back[0].function, "D_GGX");
  EXPECT_EQ(back[0].sidecar["name"], "D_GGX_heatmap");
  EXPECT_TRUE(h.images(rec.run_id + 1).empty());
  EXPECT_THROW(h.record_images(rec.run_id + 1, {im}), Error);
  EXPECT_EQ(h.integrity_check(), "ok");

  const fs::path old = version_1_history(tmp.path());
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(old.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "DROP TABLE run_images", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  EXPECT_TRUE(History(old, History::Mode::read_only).images(1).empty());
  EXPECT_TRUE(History(old).images(1).empty()) << "the writer created the table";
}

}  // namespace
}  // namespace sc::testing
