// The pull-request gate: a results file against the committed baseline of its driver
// (golden/baseline/<driver>.json), and two results files of one commit against each other
// (flakes). Plain JSON in, plain text and Markdown out; nothing here touches Vulkan, so the
// tests feed it documents written by hand.
//
// A function is worse than its baseline, and the gate fails, when it
//   - changes verdict from pass to fail or error,
//   - gains non-finite mismatches (stats.nonfinite grows),
//   - grows its max or p99.9 ULP distance by more than the slack,
//   - loses samples (fewer input points: a shrunk domain hides errors), or
//   - disappears (in the baseline and selected, but not in the results).
// A flaky function (verdicts differ between identical runs) fails the gate too.
//
// The slack. The grid is deterministic and lavapipe computes each invocation on its own, so
// run-to-run noise is zero (two runs give identical statistics; `run --repeat 2` checks it).
// The slack is therefore not for noise but for the resolution of the statistics: above 4096
// ULP a percentile is the upper edge of a 1/64-octave bucket (stats.h), so a distribution
// that barely moves can move p99.9 by one bucket, 1/64 of its value. Max and p99.9 get the
// same rule, ceil(baseline / 64) ULP: 0 above an exact function (0 ULP stays 0 ULP), 1 ULP
// for errors up to 64 ULP, 44 ULP above D_GGX's 2807. A baseline file may state another
// relative slack for its driver ("slack": {"relative": ...}).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sc {

inline constexpr int kBaselineVersion = 1;
inline constexpr double kDefaultRelativeSlack = 1.0 / 64;

struct GateSlack {
  double relative = kDefaultRelativeSlack;
  // The largest growth over `baseline` ULP that is not a regression.
  uint64_t allowed_growth(uint64_t baseline) const;
  std::string describe() const;  // "ceil(baseline x 0.015625) ULP (1/64)"
};

// One line of the gate's table.
struct GateChange {
  std::string id, file;
  std::string what;    // "verdict", "max ULP", "p99.9 ULP", "non-finite", "samples", "function", "flaky"
  std::string before;  // baseline (or first run) value
  std::string after;   // this run's value
  std::string note;    // "+2193 ULP, slack 44", "missing from the results", ...
  bool worse = false;
};

struct GateReport {
  std::string driver;        // "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)"
  std::string driver_key;    // "MESA_LLVMPIPE"
  std::string baseline_path; // for the reader
  GateSlack slack;
  std::vector<GateChange> changes;   // worse ones first, then better, each in function order
  std::vector<std::string> compared;  // ids compared against the baseline
  std::vector<std::string> not_run;   // in the baseline, outside this run's selection
  std::vector<std::string> added;     // in the results, not yet in the baseline
  std::vector<std::string> notes;     // e.g. the driver version differs from the baseline's

  size_t worse() const;
  size_t better() const;
  bool failed() const { return worse() > 0; }
  // The table on the terminal: what got worse, what got better, a one-line verdict.
  std::string table() const;
  // The same as Markdown for a pull-request comment. Each function links to its panel in the
  // dashboard: dashboard_url + "#" + dashboard_anchor(id).
  std::string markdown(const std::string& dashboard_url) const;
};

// The baseline file name of a results document's driver: the Vulkan driver ID
// ("MESA_LLVMPIPE"), or for a driver the harness has no name for, "OTHER_" and its driver name,
// reduced to [A-Za-z0-9_].
std::string driver_key(const nlohmann::json& results);

// A baseline from a results document: per function its verdict, samples, statistics and
// histogram; no timings, inputs or machine paths, so that a baseline diff shows only what
// matters. `previous` (null for none) keeps functions the results did not select (a run with
// --filter updates only what it ran) and its stated slack.
nlohmann::json make_baseline(const nlohmann::json& results, const nlohmann::json& previous);
// What an update from `previous` to `next` changes, one line each ("D_GGX: max ULP 2807 -> 2900").
std::vector<std::string> describe_baseline_update(const nlohmann::json& previous, const nlohmann::json& next);

// Results against a baseline. Throws sc::Error for a document that is not a results file or
// not a baseline.
GateReport gate(const nlohmann::json& baseline, const nlohmann::json& results,
                const std::string& baseline_path = {});
// Two results files of one commit, device and library: each function whose verdict differs is
// flaky (worse), and so is one whose statistics differ, since the grid is deterministic.
std::vector<GateChange> flakes(const nlohmann::json& first, const nlohmann::json& second);

// `run --repeat N`: N records of one function from identical runs merged into one. The
// verdict is the worst of them; "flaky" is true when the verdicts differ, and
// "repeat_verdicts" lists them. Statistics are those of the worst run.
nlohmann::json merge_repeats(const std::vector<nlohmann::json>& records);

// The ids a results document selected: its "selection" when recorded, else every function in
// it. A document without a selection (written before it was recorded) ran every function.
bool has_selection(const nlohmann::json& results);
std::vector<std::string> selected_ids(const nlohmann::json& results);

}  // namespace sc
