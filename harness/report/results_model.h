// The results file and the baseline as types: parsed once, after the strict validation of
// harness/report/schema.h, so that the gate, the dashboard, the history, `drivers` and the
// coverage read fields and Verdicts, never keys. The keys themselves are named only here (the
// parse, results_model.cpp) and where the documents are written (results.cpp, make_baseline).
//
// Both versions of the results file read (docs/results-format.md): version 1 differs only in a
// recorded value's inputs, an object by name (which the JSON library sorted) where version 2
// has a list in the signature's order; RecordedValue::inputs holds either in the order the
// document kept.
//
// What the validator leaves open is kept open here: a field the document may omit is a
// std::optional (or a flag saying it was there) where a reader distinguishes "absent" from a
// zero, so that no reader is handed a 0 it did not measure.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/registry/verdict.h"

namespace sc {

// One recorded value: an entry of worst, largest_errors, closest_to_edge, strict.worst,
// derived.worst, derived.port.worst or against.worst.
struct RecordedValue {
  uint64_t sample = 0, component = 0;
  std::vector<std::pair<std::string, std::string>> inputs;  // (name, hex bits), in the document's order
  std::string gpu;                                          // hex, as recorded ("" where absent)
  // The reference as written: a number, or null where it was not finite (then none).
  std::optional<double> reference;
  bool reference_recorded = false;
  std::vector<std::string> allowed;  // the allowed set's two ends in hex, as recorded (none: no set)
  uint64_t ulps_from_reference = 0, ulps_outside = 0;
  std::optional<double> used_pct;  // closest_to_edge only
  // against.worst only: the current code's set at that input; `current_any`, anything.
  std::optional<std::pair<std::string, std::string>> current_allowed;
  bool current_any = false;
};

// A judge beside the spec judge: strict, derived, derived.port, against.
struct JudgeRecord {
  std::optional<Verdict> verdict;  // none: "" or absent (it did not run)
  uint64_t values = 0, failed = 0;
  std::string note;
  std::vector<RecordedValue> worst;
};

struct RecordStats {
  uint64_t max_ulp = 0, p999_ulp = 0, nonfinite = 0;  // required by the validator
  uint64_t p50_ulp = 0, p99_ulp = 0;
  double mean_ulp = 0;
};

struct RecordHistogram {
  std::vector<std::string> bins;
  std::vector<uint64_t> counts;
  uint64_t nonfinite = 0;
};

// One function's record, of a results file (functions[i]) or a baseline (functions.<id>).
struct FunctionRecord {
  std::string id, function, file, driver, device, error;
  uint64_t samples = 0, values = 0, failed = 0, failed_nonfinite = 0;
  Verdict verdict = Verdict::error;
  // spec_verdict: `spec_recorded` where the key is there at all ("" included: an error
  // record), `spec_verdict` where it names a verdict.
  bool spec_recorded = false;
  std::optional<Verdict> spec_verdict;
  bool flaky = false;                   // run --repeat: the repeats' verdicts differ
  std::vector<Verdict> repeat_verdicts;  // run --repeat: each repeat's, in order
  RecordStats stats;
  std::optional<RecordHistogram> histogram;
  std::optional<double> used_p99_pct;
  std::optional<JudgeRecord> strict, derived, port, against;  // port: derived.port
  std::vector<RecordedValue> worst, largest_errors, closest_to_edge;
  std::vector<nlohmann::json> findings;  // a contract row's or scene's, each of its own shape
  std::optional<double> wall_s, dispatch_s;

  // The record judged values (pass or fail): its statistics measure something.
  bool judged() const { return verdict == Verdict::pass || verdict == Verdict::fail; }
  // Passes, a flaky repeat counted as not passing.
  bool passes() const { return verdict == Verdict::pass && !flaky; }
  // Absent from the judged library (missing), or needing a stage the run lacked (skipped).
  bool not_judged() const { return verdict == Verdict::missing || verdict == Verdict::skipped; }
};

struct DocumentDriver {
  std::string device, driver_name, driver_info, driver_version, api_version;
  std::optional<std::string> driver_id;  // validated ^[A-Z0-9_]+$ where present
};

struct DocumentGit {
  std::string commit, branch;
  bool dirty = false;
};

struct UntestedFunction {
  std::string function, file, why;
  int line = 0;
};

struct DocumentCoverage {
  uint64_t defined = 0, tested = 0;
  std::vector<UntestedFunction> untested;
};

struct ResultsDocument {
  int version = 0;
  std::string created, library_root, glslang;
  DocumentDriver driver;
  std::optional<DocumentGit> git;
  // selection.functions, where recorded: the ids the run selected (a document without one ran
  // every function).
  std::optional<std::vector<std::string>> selection;
  std::optional<DocumentCoverage> coverage;
  std::vector<FunctionRecord> functions;  // in the document's order

  // The ids selected: the selection where recorded, else every function's.
  std::vector<std::string> selected_ids() const;
  const FunctionRecord* find(const std::string& id) const;
};

struct BaselineDocument {
  DocumentDriver driver;
  std::optional<double> relative_slack;  // slack.relative, where stated
  std::optional<DocumentGit> from_git;   // from_results.git
  std::map<std::string, FunctionRecord> functions;  // by id
  std::vector<std::string> untested;  // the names `gate --untested` accepts
};

// Validate (schema.h: an sc::Error naming `source` and the field for a forged or wrong-shaped
// document), then read. Nothing reads a results file or a baseline otherwise.
ResultsDocument parse_results(const nlohmann::json& doc, const std::string& source);
BaselineDocument parse_baseline(const nlohmann::json& doc, const std::string& source);
// One record as the run builds it (run --repeat merges them), not validated on its own: a
// field of the wrong type reads as absent.
FunctionRecord parse_record(const nlohmann::json& record);

// The driver of a document nobody validated (the history's, `shaderconf run`'s own): a driver
// that is not an object, or a driver_id of another form than ^[A-Z0-9_]+$, is an sc::Error.
DocumentDriver parse_driver(const nlohmann::json& doc);
// One recorded value, of the run's own record or a test's.
RecordedValue parse_recorded_value(const nlohmann::json& value);

// The same results document with only the functions of `ids` (their records, in the
// document's order) and a selection of exactly `ids`: `gate --since` on a given file.
void restrict_results(nlohmann::json& results, const std::vector<std::string>& ids);

// The baseline file name of a driver: its Vulkan driver ID ("MESA_LLVMPIPE"), or for a driver
// the harness has no name for, "OTHER_" and its driver name reduced to [A-Za-z0-9_] (at most 64
// characters of it).
std::string driver_key(const DocumentDriver& driver);

}  // namespace sc
