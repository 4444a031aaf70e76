// What a run of the suite leaves for others to read: its results document (schema/results.schema.json),
// its JUnit and its coverage, built from what the run judged (harness/run/run_session.h hands
// these pieces over; the report does not link the run).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/compile/compiler.h"
#include "harness/compile/library_index.h"
#include "harness/core/device_info.h"
#include "harness/registry/derived_declarations.h"
#include "harness/registry/registry.h"
#include "harness/report/affected.h"
#include "harness/report/coverage.h"
#include "harness/report/results.h"

namespace sc {

// One run as the report reads it: per selected function its worst result and every repeat
// (beside it, in the same order), and the functions whose verdict differed between repeats.
struct RunRecord {
  RunInfo info;
  DeviceInfo device;
  std::vector<std::pair<const FunctionUnderTest*, FunctionResult>> results;
  std::vector<std::vector<FunctionResult>> repeats;
  std::vector<std::string> flaky;
  int repeat = 1;
};

// What the run was asked for: the gate tells a function that disappeared from one that was
// not asked for by it.
struct RunSelection {
  std::string filter;
  std::vector<const FunctionUnderTest*> functions;
  size_t max_samples = 0;
  std::string inputs;  // run --inputs: one given sample, not the domain
  bool only = false;   // the selection is not the user's filter alone (gate --since)
};

// The results document, with the keys added since its first version (the file's keys only
// grow): the selection, the commit, the repeats (each function's records merged,
// sc::merge_repeats) and the count of the flaky.
// With `coverage` (coverage_of_run's), its key too. Every text is made UTF-8 (the git branch
// and the paths are the user's bytes: harness/report/schema.h, make_utf8).
nlohmann::json results_of_run(const RunRecord& run, const RunSelection& selection, const GitInfo& git,
                              const Coverage* coverage = nullptr);

// One suite named after the driver (two drivers' reports in one CI view do not collide), file
// and line for annotations from `library` (the library the run placed the functions in),
// flaky as a failure of its own type, and every registered function this run did not select
// as skipped, under the file `library` places it in (harness/report/junit.h). `doc` is
// results_of_run's.
std::string junit_of_run(const RunRecord& run, const nlohmann::json& doc, const RunSelection& selection,
                         const Compiler& library, const GitInfo& git);

// The library's coverage after the run: judged by derivation counts as tested; what could not
// be declared from its code, or was not derivable, stays untested with the reason.
Coverage coverage_of_run(const LibraryIndex& index, const DerivedDeclarations& from_code,
                         const std::vector<std::pair<const FunctionUnderTest*, FunctionResult>>& results);

// Records the run's results document `doc` in the history database `history` (as a "run", on
// `branch` or the CI's or git's: harness/report/history.h, run_origin); its run id.
long long record_run(const nlohmann::json& doc, const std::filesystem::path& history, const std::string& branch);

// Why a run could not write its results file or JUnit at `path`, checked before any work (a
// run would otherwise do all of it and lose it at the end); "" where it can: not empty, not a
// directory nor another non-regular file, and its directory takes a new file (or, where it
// does not exist yet, the nearest directory above it takes new directories).
std::string why_not_writable(const std::string& path);

// The results file or the JUnit written over the history database (or its -wal, -shm or
// -journal) would replace every recorded run (and the next open refuse it): an sc::Error that
// names the option. `outputs`: (option, file) pairs, an empty file not given; `history` empty: none.
void check_apart_from_history(const std::vector<std::pair<std::string, std::string>>& outputs,
                              const std::filesystem::path& history);

}  // namespace sc
