#include "harness/report/history.h"

#include <sqlite3.h>

#include <cstdio>
#include <cstdlib>

#include "harness/core/error.h"
#include "harness/report/ci_env.h"
#include "harness/report/code_host.h"
#include "harness/report/schema.h"
#include "harness/report/gate.h"
#include "harness/report/results.h"
#include "harness/report/results_model.h"

namespace sc {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Bumped when the schema changes; tables and columns are only ever added to, so that a
// history written by an older shaderconf keeps working: 2 added runs.commit_link and
// runs.change_request (History::migrate adds them to a history of version 1) and the table
// run_images (kSchema creates it in any history).
constexpr int kSchemaVersion = 2;

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS runs (
  id INTEGER PRIMARY KEY,
  digest TEXT NOT NULL UNIQUE,
  source TEXT NOT NULL,
  commit_id TEXT NOT NULL,
  branch TEXT NOT NULL,
  dirty INTEGER NOT NULL,
  driver_key TEXT NOT NULL,
  driver_name TEXT NOT NULL,
  driver_info TEXT NOT NULL,
  driver_version TEXT NOT NULL,
  device TEXT NOT NULL,
  created TEXT NOT NULL,
  recorded TEXT NOT NULL,
  document TEXT NOT NULL,
  commit_link TEXT NOT NULL DEFAULT '',
  change_request TEXT NOT NULL DEFAULT ''
);
CREATE TABLE IF NOT EXISTS function_results (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  id TEXT NOT NULL,
  function TEXT NOT NULL,
  file TEXT NOT NULL,
  verdict TEXT NOT NULL,
  flaky INTEGER NOT NULL,
  samples INTEGER NOT NULL,
  value_count INTEGER NOT NULL,
  failed INTEGER NOT NULL,
  nonfinite INTEGER NOT NULL,
  max_ulp INTEGER NOT NULL,
  p50_ulp INTEGER NOT NULL,
  p99_ulp INTEGER NOT NULL,
  p999_ulp INTEGER NOT NULL,
  mean_ulp REAL NOT NULL,
  histogram TEXT NOT NULL,
  PRIMARY KEY (run_id, id)
);
CREATE INDEX IF NOT EXISTS function_results_by_id ON function_results(id, run_id);
CREATE TABLE IF NOT EXISTS run_images (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  function TEXT NOT NULL,
  sidecar TEXT NOT NULL,
  file TEXT NOT NULL,
  bytes BLOB NOT NULL,
  PRIMARY KEY (run_id, name, file)
);
)sql";

// FNV-1a, 64 bits, of the document as nlohmann dumps it (keys sorted, so stable).
std::string digest_of(const json& doc) {
  uint64_t h = 1469598103934665603ull;
  // The replacing handler is a last net only: record() makes every string valid UTF-8 first,
  // and a valid document dumps the same with any handler, so digests do not change.
  for (unsigned char c : doc.dump(-1, ' ', false, json::error_handler_t::replace)) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return buf;
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw Error(std::string("history: cannot prepare '") + sql + "': " + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), int(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, int64_t v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Statement& blob(int i, const std::string& v) {
    sqlite3_bind_blob(s_, i, v.data(), int(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  std::string blob(int i) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(s_, i));
    return p ? std::string(p, size_t(sqlite3_column_bytes(s_, i))) : std::string();
  }
  Statement& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  bool step() {  // true: a row
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(std::string("history: ") + sqlite3_errmsg(db_));
  }
  std::string text(int i) const {
    const auto* t = sqlite3_column_text(s_, i);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  int64_t integer(int i) const { return sqlite3_column_int64(s_, i); }
  double real(int i) const { return sqlite3_column_double(s_, i); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

uint64_t u64(const json& j, const char* k) {
  const auto it = j.find(k);
  return it != j.end() && it->is_number() ? it->get<uint64_t>() : 0;
}

const char* kFunctionColumns =
    "run_id, id, function, file, verdict, flaky, samples, value_count, failed, nonfinite, max_ulp, p50_ulp, "
    "p99_ulp, p999_ulp, mean_ulp, histogram";

HistoryFunction function_row(const Statement& s) {
  HistoryFunction f;
  f.run_id = s.integer(0);
  f.id = s.text(1);
  f.function = s.text(2);
  f.file = s.text(3);
  f.verdict = s.text(4);
  f.flaky = s.integer(5) != 0;
  f.samples = uint64_t(s.integer(6));
  f.values = uint64_t(s.integer(7));
  f.failed = uint64_t(s.integer(8));
  f.nonfinite = uint64_t(s.integer(9));
  f.max_ulp = uint64_t(s.integer(10));
  f.p50_ulp = uint64_t(s.integer(11));
  f.p99_ulp = uint64_t(s.integer(12));
  f.p999_ulp = uint64_t(s.integer(13));
  f.mean_ulp = s.real(14);
  const json h = json::parse(s.text(15), nullptr, false);
  if (h.is_object()) {
    for (const auto& b : h.value("bins", json::array())) f.bins.push_back(b.get<std::string>());
    for (const auto& c : h.value("counts", json::array())) f.counts.push_back(c.get<uint64_t>());
    f.hist_nonfinite = u64(h, "nonfinite");
  }
  return f;
}

// An SQLite URI for `path` opened immutable: absolute, and every byte outside the unreserved
// set percent-encoded ('?' and '#' would end the path, '%' start an escape; the bytes of a
// name that is not UTF-8 pass through as their own escapes, which SQLite decodes to the same
// bytes).
std::string immutable_uri(const fs::path& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  std::string uri = "file:";
  for (unsigned char c : (ec ? path : abs).string()) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '/' ||
                       c == '-' || c == '_' || c == '.' || c == '~';
    if (plain) {
      uri += char(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      uri += buf;
    }
  }
  return uri + "?mode=ro&immutable=1";
}

// git rev-parse --abbrev-ref prints "HEAD" for a detached checkout (every pull request's CI
// checkout): no branch, rather than a branch named HEAD that every such run would share.
std::string branch_name(const std::string& b) { return b == "HEAD" ? std::string() : b; }

// The histogram column: the record's histogram as JSON text, which function_row reads back
// ("{}" for a record without one).
std::string histogram_text(const std::optional<RecordHistogram>& h) {
  if (!h) return "{}";
  return json{{"bins", h->bins}, {"counts", h->counts}, {"nonfinite", h->nonfinite}}.dump(-1, ' ', false,
                                                                                         json::error_handler_t::replace);
}

// The run's row: where it comes from and the whole document, stored as its text.
int64_t insert_run(sqlite3* db, const json& results, const ResultsDocument& doc, const std::string& source,
                   const std::string& digest, const RunOrigin& origin) {
  const DocumentGit g = doc.git.value_or(DocumentGit{});
  Statement run(db,
                "INSERT INTO runs (digest, source, commit_id, branch, dirty, driver_key, driver_name, driver_info, "
                "driver_version, device, created, recorded, document, commit_link, change_request) "
                "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  run.bind(1, digest)
      .bind(2, source)
      .bind(3, g.commit)
      .bind(4, utf8_text(origin.branch.empty() ? branch_name(g.branch) : origin.branch))
      .bind(5, int64_t(g.dirty))
      .bind(6, driver_key(doc.driver))
      .bind(7, doc.driver.driver_name)
      .bind(8, doc.driver.driver_info)
      .bind(9, doc.driver.driver_version)
      .bind(10, doc.driver.device)
      .bind(11, doc.created)
      .bind(12, iso_time_now())
      .bind(13, results.dump(-1, ' ', false, json::error_handler_t::replace))
      .bind(14, utf8_text(origin.commit_link))
      .bind(15, utf8_text(origin.change_request));
  run.step();
  return sqlite3_last_insert_rowid(db);
}

// One row per function record, the model's fields.
void insert_functions(sqlite3* db, int64_t run_id, const ResultsDocument& doc,
                      const std::function<void(size_t)>& after_function) {
  const std::string sql = std::string("INSERT INTO function_results (") + kFunctionColumns +
                          ") VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)";
  size_t n = 0;
  for (const FunctionRecord& f : doc.functions) {
    Statement row(db, sql.c_str());
    row.bind(1, run_id)
        .bind(2, f.id)
        .bind(3, f.function)
        .bind(4, f.file)
        .bind(5, std::string(to_string(f.verdict)))
        .bind(6, int64_t(f.flaky))
        .bind(7, int64_t(f.samples))
        .bind(8, int64_t(f.values))
        .bind(9, int64_t(f.failed))
        .bind(10, int64_t(f.stats.nonfinite))
        .bind(11, int64_t(f.stats.max_ulp))
        .bind(12, int64_t(f.stats.p50_ulp))
        .bind(13, int64_t(f.stats.p99_ulp))
        .bind(14, int64_t(f.stats.p999_ulp))
        .bind(15, f.stats.mean_ulp)
        .bind(16, histogram_text(f.histogram));
    row.step();
    if (after_function) after_function(n);
    ++n;
  }
}

}  // namespace

std::string commit_url(const HistoryRun& run) {
  const auto at = run.commit_link.find("{commit}");
  if (run.commit.empty() || at == std::string::npos) return {};
  return run.commit_link.substr(0, at) + run.commit + run.commit_link.substr(at + 8);
}

RunOrigin run_origin(const std::string& branch_option, const std::function<const char*(const char*)>& env) {
  const CiEnvironment ci = ci_environment(env);
  RunOrigin o;
  o.branch = branch_option.empty() ? ci.branch : branch_option;
  o.change_request = ci.change_request;
  // The code host's own commit URL, with a placeholder where the commit goes: one rule for
  // the comment's links and the dashboard's.
  CodeHost host = code_host_from_environment([&env](const std::string& name) -> std::optional<std::string> {
    const char* v = env ? env(name.c_str()) : std::getenv(name.c_str());
    if (!v || !*v) return std::nullopt;
    return std::string(v);
  });
  host.head_sha = "{commit}";
  o.commit_link = host.commit_url();
  return o;
}

fs::path history_path(const std::string& option, const fs::path& default_path) {
  std::string p = option;
  if (p.empty())
    if (const char* env = std::getenv("SHADERCONF_HISTORY")) p = env;
  if (p.empty()) return default_path;
  if (p == "off") return {};
  return p;
}

History::History(const fs::path& path, Mode mode) : path_(path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (mode == Mode::read_only && !fs::exists(st))
    throw Error("no history at " + path.string() + ": `shaderconf run` or `shaderconf history import` records one");
  if (fs::exists(st) && !fs::is_regular_file(st)) throw Error("the history " + path.string() + " is not a file");
  if (mode == Mode::create && path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  const int flags = mode == Mode::create ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READONLY;
  open(path.c_str(), flags);
  if (mode == Mode::read_only && !can_read()) {
    // A WAL database is read through its -shm index, which a reader creates beside the file
    // when it is missing (after the last writer closed): where the directory is read-only to
    // this user that fails ("attempt to write a readonly database") and `history list` and
    // `dashboard` could not read a history they only read. Read the file alone then, as
    // immutable (no -shm, no locks). That is sound only when the file holds every committed
    // run: a -wal with frames in it holds runs not yet checkpointed into the file, which
    // immutable would silently leave out, and a non-empty -journal (a database in rollback
    // mode, written by something else) the pages of a write a crash cut short, so both cases
    // are refused. (Immutable also takes no lock: a writer with access to the directory,
    // another user, checkpointing while this reads could show as a corrupt page; a directory
    // nobody can write into has no such writer.)
    sqlite3_close(db_);
    db_ = nullptr;
    for (const char* suffix : {"-wal", "-journal"}) {
      const fs::path beside = path.string() + suffix;
      if (const auto size = fs::file_size(beside, ec); !ec && size > 0)
        throw Error("cannot read the history " + path.string() + " read-only: " + beside.string() +
                    " holds changes not yet in the database, and SQLite cannot open it in a directory this user may "
                    "not write to; read it as a user who may, or copy the database with its -wal, -shm and -journal "
                    "files to a writable directory");
    }
    open(immutable_uri(path).c_str(), SQLITE_OPEN_READONLY | SQLITE_OPEN_URI);
    immutable_ = true;
  }
  try {
    // Before anything writes: a results file or a damaged database is refused untouched.
    const bool has_schema = check_sound();
    if (mode == Mode::read_only) {
      if (!has_schema) throw HistoryCorrupt(path.string() + " is not a shaderconf history (it has no table runs)");
      // An older history is read as it is (a reader never writes): its runs have no origin.
      has_origin_ = has_column("runs", "commit_link") && has_column("runs", "change_request");
      has_images_ = has_column("run_images", "bytes");
      return;
    }
    // WAL: readers never block the writer and a writer's commit is one append; the mode is
    // stored in the file, so every later connection gets it too.
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA foreign_keys=ON");
    exec("PRAGMA synchronous=NORMAL");  // in WAL mode still atomic and consistent after a crash
    exec("BEGIN IMMEDIATE");
    exec(kSchema);
    migrate();
    exec("PRAGMA user_version=" + std::to_string(kSchemaVersion));
    exec("COMMIT");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

void History::open(const char* name, int flags) {
  if (sqlite3_open_v2(name, &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error("cannot open the history database " + path_.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);  // before the first read, can_read's included
}

// The first read, where SQLite opens the -shm: false where it cannot (SQLITE_READONLY_CANTINIT
// and its kin, SQLITE_CANTOPEN), true for anything else, which check_sound reports.
bool History::can_read() {
  sqlite3_stmt* s = nullptr;
  int rc = sqlite3_prepare_v2(db_, "SELECT count(*) FROM sqlite_master", -1, &s, nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_step(s);
  sqlite3_finalize(s);
  const int primary = rc & 0xff;
  return primary != SQLITE_READONLY && primary != SQLITE_CANTOPEN;
}

bool History::check_sound() {
  const std::string what_to_do =
      ": nothing was read from or written to it. Move it aside (with its -wal and -shm files, if any) and the "
      "next `shaderconf run` starts a new history; `sqlite3 " +
      path_.string() + " .recover` may get back what it holds";
  // SQLite reads the file only now: "file is not a database" (a results file written over
  // the history) shows as an error of this first statement, damage as its result rows.
  std::string rows;
  char* err = nullptr;
  const int rc = sqlite3_exec(
      db_, "PRAGMA integrity_check(3)",
      [](void* out, int, char** values, char**) {
        auto& s = *static_cast<std::string*>(out);
        s += (s.empty() ? "" : "; ") + std::string(values[0] ? values[0] : "");
        return 0;
      },
      &rows, &err);
  if (rc != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    const int primary = rc & 0xff;
    if (primary == SQLITE_NOTADB)
      throw HistoryCorrupt("the history " + path_.string() + " is not an SQLite database (" + msg + ")" + what_to_do);
    if (primary == SQLITE_CORRUPT)
      throw HistoryCorrupt("the history " + path_.string() + " is corrupt (" + msg + ")" + what_to_do);
    throw Error("history " + path_.string() + ": " + msg);
  }
  if (rows != "ok")
    throw HistoryCorrupt("the history " + path_.string() + " is corrupt (integrity_check: " + rows + ")" + what_to_do);
  // A sound database of some other program (--history pointed at the wrong file) is not
  // written into either.
  Statement s(db_, "SELECT count(*), coalesce(sum(name = 'runs'), 0) FROM sqlite_master WHERE type = 'table'");
  s.step();
  if (s.integer(0) > 0 && s.integer(1) == 0)
    throw HistoryCorrupt(path_.string() +
                         " is an SQLite database but not a shaderconf history (it has no table runs): give --history "
                         "another path");
  return s.integer(1) > 0;
}

bool History::has_column(const char* table, const char* column) const {
  Statement s(db_, "SELECT count(*) FROM pragma_table_info(?) WHERE name = ?");
  s.bind(1, std::string(table)).bind(2, std::string(column));
  s.step();
  return s.integer(0) > 0;
}

// Inside the schema's transaction: a history of version 1 gains the columns of version 2,
// empty in its runs (recorded before there was an origin to record).
void History::migrate() {
  for (const char* column : {"commit_link", "change_request"})
    if (!has_column("runs", column))
      exec(std::string("ALTER TABLE runs ADD COLUMN ") + column + " TEXT NOT NULL DEFAULT ''");
  has_origin_ = true;
}

History::~History() {
  // Closing with a transaction open rolls it back.
  if (db_) sqlite3_close(db_);
}

void History::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw Error("history " + path_.string() + ": " + msg + " (in: " + sql.substr(0, 60) + ")");
  }
}

History::Recorded History::record(const json& document, const std::string& source_path,
                                  const std::function<void(size_t)>& after_function) {
  return record(document, source_path, RunOrigin{}, after_function);
}

History::Recorded History::record(const json& document, const std::string& source_path, const RunOrigin& origin,
                                  const std::function<void(size_t)>& after_function) {
  // Stored as valid UTF-8 (schema.h, utf8_text): a path in a fresh run's document (the library
  // root, a file) or the imported file's own name may be bytes that are not, which dump()
  // would throw on, losing the record; and the dashboard reads the text back as JSON.
  json results = document;
  make_utf8(results);
  // The history feeds the dashboard and is merged from other machines: a document is checked
  // as strictly as the gate checks it (harness/report/schema.h), never read as zeros; the
  // rows are the model's fields of the text stored.
  const ResultsDocument doc = parse_results(results, "history: " + source_path);
  const std::string source = utf8_text(source_path);
  const std::string digest = digest_of(results);
  exec("BEGIN IMMEDIATE");
  try {
    {
      Statement dup(db_, "SELECT id FROM runs WHERE digest = ?");
      dup.bind(1, digest);
      if (dup.step()) {
        const int64_t id = dup.integer(0);
        exec("COMMIT");
        return {id, true};
      }
    }
    const int64_t run_id = insert_run(db_, results, doc, source, digest, origin);
    insert_functions(db_, run_id, doc, after_function);
    exec("COMMIT");
    return {run_id, false};
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void History::record_images(int64_t run_id, const std::vector<HistoryImage>& images) {
  exec("BEGIN IMMEDIATE");
  try {
    {
      Statement run(db_, "SELECT count(*) FROM runs WHERE id = ?");
      run.bind(1, run_id).step();
      if (run.integer(0) == 0) throw Error("history " + path_.string() + ": no run " + std::to_string(run_id) + " to add images to");
    }
    for (const auto& im : images) {
      Statement row(db_,
                    "INSERT OR REPLACE INTO run_images (run_id, name, function, sidecar, file, bytes) VALUES (?,?,?,?,?,?)");
      row.bind(1, run_id)
          .bind(2, utf8_text(im.name))
          .bind(3, utf8_text(im.function))
          .bind(4, im.sidecar.dump(-1, ' ', false, json::error_handler_t::replace))
          .bind(5, utf8_text(im.file))
          .blob(6, im.bytes);
      row.step();
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<HistoryImage> History::images(int64_t run_id) const {
  std::vector<HistoryImage> out;
  if (!has_images_) return out;
  Statement s(db_, "SELECT name, function, sidecar, file, bytes FROM run_images WHERE run_id = ? ORDER BY name, file");
  s.bind(1, run_id);
  while (s.step()) {
    HistoryImage im;
    im.run_id = run_id;
    im.name = s.text(0);
    im.function = s.text(1);
    im.sidecar = json::parse(s.text(2), nullptr, false);
    im.file = s.text(3);
    im.bytes = s.blob(4);
    out.push_back(std::move(im));
  }
  return out;
}

std::vector<HistoryRun> History::runs() const {
  const std::string sql = std::string(
                              "SELECT id, digest, source, commit_id, branch, dirty, driver_key, driver_name, driver_info, "
                              "driver_version, device, created, recorded, ") +
                          (has_origin_ ? "commit_link, change_request" : "'', ''") + " FROM runs ORDER BY created, id";
  Statement s(db_, sql.c_str());
  std::vector<HistoryRun> out;
  while (s.step()) {
    HistoryRun r;
    r.id = s.integer(0);
    r.digest = s.text(1);
    r.source = s.text(2);
    r.commit = s.text(3);
    r.branch = branch_name(s.text(4));
    r.dirty = s.integer(5) != 0;
    r.driver_key = s.text(6);
    r.driver_name = s.text(7);
    r.driver_info = s.text(8);
    r.driver_version = s.text(9);
    r.device = s.text(10);
    r.created = s.text(11);
    r.recorded = s.text(12);
    r.commit_link = s.text(13);
    r.change_request = s.text(14);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<HistoryFunction> History::functions(int64_t run_id) const {
  const std::string sql = std::string("SELECT ") + kFunctionColumns + " FROM function_results WHERE run_id = ? ORDER BY rowid";
  Statement s(db_, sql.c_str());
  s.bind(1, run_id);
  std::vector<HistoryFunction> out;
  while (s.step()) out.push_back(function_row(s));
  return out;
}

std::vector<HistoryFunction> History::all_functions() const {
  const std::string sql = std::string("SELECT ") + kFunctionColumns + " FROM function_results ORDER BY run_id, rowid";
  Statement s(db_, sql.c_str());
  std::vector<HistoryFunction> out;
  while (s.step()) out.push_back(function_row(s));
  return out;
}

json History::document(int64_t run_id) const {
  Statement s(db_, "SELECT document FROM runs WHERE id = ?");
  s.bind(1, run_id);
  if (!s.step()) return nullptr;
  const json doc = json::parse(s.text(0), nullptr, false);
  return doc.is_object() ? doc : json();
}

std::string History::integrity_check() const {
  Statement s(db_, "PRAGMA integrity_check");
  std::string out;
  while (s.step()) out += (out.empty() ? "" : "; ") + s.text(0);
  return out;
}

}  // namespace sc
