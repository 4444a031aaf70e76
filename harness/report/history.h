// The run history: the results documents of the runs asked to be recorded (--history or
// SHADERCONF_HISTORY, as CI sets it; none named, or "off": nothing), in an SQLite database.
//
// One transaction per run (BEGIN IMMEDIATE ... COMMIT): a run interrupted half-way, by an
// exception or by the process dying, leaves no partial record, because SQLite rolls back an
// uncommitted transaction when the connection closes or, after a crash, when the database is
// next opened. Several writers at once: the database is in WAL mode and waits up to
// kBusyTimeoutMs for a lock instead of failing; BEGIN IMMEDIATE takes the write lock before
// the first read, so two writers never deadlock upgrading a read lock.
//
// A document is recorded once: its digest (of the whole JSON) is unique, so importing the
// same results file twice, or a file a run already recorded, adds nothing.
//
// Opening checks the database with PRAGMA integrity_check: every page read, the b-trees and
// rows sound, and each index entry matched to its row (quick_check skips that last part, which
// is where a damaged digest index would record a run twice or never). Both read the whole
// file: on a history of 5000 runs of all 37 functions (170 KB documents, 618 MB)
// integrity_check took 0.56-0.58 s, quick_check 0.41 s and listing the runs 0.035 s (warm
// page cache, 2 cores, 2026-12-18), ~0.1 s per 100 MB: nothing beside a run, most of `history
// list` on a large history, and the price of never reading or appending to a damaged one.
// A file that is not an SQLite database (a results file written over it), a corrupt one, or
// an SQLite database of some other program is refused with HistoryCorrupt, which names the
// path and what to do: it is never repaired, moved or written to, because it may be the only
// copy of the runs and a person should decide what to keep. `run` still writes its results
// and its exit status stands (the history is a record, not the result); `history` and
// `dashboard` exit 2.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/core/error.h"

struct sqlite3;

namespace sc {

inline constexpr int kBusyTimeoutMs = 10000;

struct HistoryRun {
  int64_t id = 0;
  std::string digest, source;  // source: "run", or the imported file's path
  // branch: what RunOrigin said, else the document's git branch ("" for a detached HEAD).
  std::string commit, branch;
  bool dirty = false;
  // Schema 2 (empty in runs recorded before): the URL of a commit of the repository with
  // "{commit}" for its id, and the pull or merge request the run judged ("" for a push).
  std::string commit_link, change_request;
  std::string driver_key, driver_name, driver_info, driver_version, device;
  std::string created, recorded;  // ISO 8601 UTC: when the run started, when it was recorded
};

struct HistoryFunction {
  int64_t run_id = 0;
  std::string id, function, file, verdict;
  bool flaky = false;
  uint64_t samples = 0, values = 0, failed = 0, nonfinite = 0;
  uint64_t max_ulp = 0, p50_ulp = 0, p99_ulp = 0, p999_ulp = 0;
  double mean_ulp = 0;
  std::vector<std::string> bins;  // histogram bin labels
  std::vector<uint64_t> counts;   // and counts
  uint64_t hist_nonfinite = 0;
};

// The link to a run's commit: its commit_link with the commit in it; "" where either is missing.
std::string commit_url(const HistoryRun& run);

// Where a run comes from, beyond what its results document says: the branch the CI judged
// (a pull request's checkout is a detached merge commit, whose git branch is "HEAD"), the
// pull or merge request, and how its commits are linked.
struct RunOrigin {
  std::string branch;          // empty: the document's git.branch
  std::string change_request;  // "123": a pull request's run; empty: a push (or no CI)
  std::string commit_link;     // "https://github.com/o/r/commit/{commit}"; empty: plain text
};

// The origin from `branch_option` (--branch) and the CI's environment as ci_environment reads
// it (harness/report/ci_env.h): GitHub Actions (GITHUB_HEAD_REF on a pull request, else
// GITHUB_REF_NAME; the pull request's number from the event payload; links from
// GITHUB_SERVER_URL and GITHUB_REPOSITORY) or GitLab CI (CI_MERGE_REQUEST_SOURCE_BRANCH_NAME,
// else CI_COMMIT_REF_NAME; CI_MERGE_REQUEST_IID; links from CI_PROJECT_URL). Nothing set:
// an empty origin, and the document's own branch stands.
// `env` as ci_environment takes it: getenv unless given (tests hand in a map).
RunOrigin run_origin(const std::string& branch_option, const std::function<const char*(const char*)>& env = {});

// A rendered golden image of a run (`shaderconf-golden --output DIR` beside it): its sidecar
// (the function it shows, the caption, each view's kind and scale) and one view's bytes. The
// committed golden images are of the commit that last updated them; these are of the run, so
// the dashboard shows a failing function's heatmap as the run drew it beside the committed one.
struct HistoryImage {
  int64_t run_id = 0;
  std::string name, function;  // the sidecar's "name" (the image's stem) and "function"
  nlohmann::json sidecar;      // the whole sidecar document
  std::string file;            // the view's file name as the sidecar names it ("D_GGX_heatmap_ulp.png")
  std::string bytes;           // the file's contents
};

// A history that cannot be used as it is: not SQLite, corrupt, or not a shaderconf history.
struct HistoryCorrupt : Error {
  using Error::Error;
};

class History {
 public:
  enum class Mode {
    create,     // open for writing, creating the database and its directory (run, history import)
    // An existing database only; never creates a database (history list, dashboard). Reads
    // a history whose directory this user may not write to (as an immutable file, when the
    // database holds every committed run: see immutable()).
    read_only,
  };
  // Throws sc::Error naming the path ("no history at PATH" for a missing one in read_only
  // mode), HistoryCorrupt for a database that fails the check above.
  explicit History(const std::filesystem::path& path, Mode mode = Mode::create);
  ~History();
  History(const History&) = delete;
  History& operator=(const History&) = delete;

  struct Recorded {
    int64_t run_id = 0;
    bool duplicate = false;  // this document was already recorded; nothing added
  };
  // Records one results document in one transaction; its strings and `source` as valid UTF-8
  // (schema.h, utf8_text: a path that is not UTF-8 is stored with its bytes as \xFF text).
  // `after_function` (tests only) is called after each function's row is written, inside the
  // transaction: a test makes it throw, or kill the process, to interrupt the recording
  // half-way.
  Recorded record(const nlohmann::json& results, const std::string& source,
                  const std::function<void(size_t)>& after_function = {});
  // The same, with where the run comes from (`origin`'s branch over the document's). The
  // digest is of the document alone: the same results imported again under another branch
  // are still one run.
  Recorded record(const nlohmann::json& results, const std::string& source, const RunOrigin& origin,
                  const std::function<void(size_t)>& after_function = {});

  // Records a run's rendered images (replacing any it had under the same name and file), in
  // one transaction; `run_id` must be recorded. A 256 x 256 heatmap's PNG is ~50-150 KB: a
  // history that keeps the renders of every run grows by megabytes a run, so a CI job records
  // them where it wants the panel to show them (issue 28).
  void record_images(int64_t run_id, const std::vector<HistoryImage>& images);
  // A run's images, by name then file; none for a history written before there were any.
  std::vector<HistoryImage> images(int64_t run_id) const;

  std::vector<HistoryRun> runs() const;  // oldest first
  std::vector<HistoryFunction> functions(int64_t run_id) const;
  std::vector<HistoryFunction> all_functions() const;  // every run's, by run then function
  // The whole results document a run recorded (null for an unknown run): what the rows above
  // leave out is read from it, such as the worst inputs and the findings (what a contract row
  // found to differ, a driver's measured BC4 palette).
  nlohmann::json document(int64_t run_id) const;
  std::string integrity_check() const;                 // "ok" when sound (the full check)
  const std::filesystem::path& path() const { return path_; }
  // read_only only: the database is read as an immutable file (no -shm, no lock), because
  // SQLite could not make the -shm it reads a WAL database through (the directory is not
  // writable to this user; see the constructor). Tests check which way a history was read.
  bool immutable() const { return immutable_; }

 private:
  void open(const char* name, int flags);
  bool can_read();
  void exec(const std::string& sql);
  bool check_sound();  // throws HistoryCorrupt; true when the schema is there
  void migrate();      // create mode: a history of an older schema gains the newer columns
  bool has_column(const char* table, const char* column) const;
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
  bool immutable_ = false;
  bool has_origin_ = true;  // schema 2's columns are there (a read-only open of an older file: not)
  bool has_images_ = true;  // and its table run_images
};

// The history path: `option`, else SHADERCONF_HISTORY, else `default_path`; empty for "off".
// An empty SHADERCONF_HISTORY is as if unset (as for every SHADERCONF_ variable).
std::filesystem::path history_path(const std::string& option, const std::filesystem::path& default_path);

}  // namespace sc
