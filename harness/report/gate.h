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
//   - takes far longer to dispatch than its baseline recorded (the time rule below), or
//   - is selected but in neither the results nor the baseline (an unknown name).
// A flaky function (verdicts differ between identical runs) fails the gate too, and so does
// every function that does not pass, in the baseline or not: a function the baseline lacks
// ("new") is judged by its own verdict, one the baseline records failing (--accept-failures)
// still fails, so an empty or partial baseline cannot pass a failure. A gate that compares no
// function fails, unless `gate --since` found no function affected (and so selected none). Both documents are validated first (harness/report/schema.h), and a baseline of
// another driver than the results' is an error, not a comparison. The numbers (samples,
// non-finite, max, p99.9, time) are compared only where both records judged values (pass or
// fail): a missing, skipped or error record has its verdict compared and nothing else, so it is
// never "better" for the zeros it carries.
//
// The slack. The grid is deterministic and lavapipe computes each invocation on its own, so
// run-to-run noise is zero (two runs give identical statistics; `run --repeat 2` checks it).
// The slack is therefore not for noise but for the resolution of the statistics: above 4096
// ULP a percentile is the upper edge of a 1/64-octave bucket (stats.h), so a distribution
// that barely moves can move p99.9 by one bucket, 1/64 of its value. Max and p99.9 get the
// same rule, ceil(baseline / 64) ULP: 0 above an exact function (0 ULP stays 0 ULP), 1 ULP
// for errors up to 64 ULP, 44 ULP above D_GGX's 2807. A baseline file may state another
// relative slack for its driver ("slack": {"relative": ...}, a fraction in [0, 1]).
//
// The time rule. The baseline records each function's dispatch_s (GPU work, without compile
// and setup), and the gate flags a function as worse when
//     now > 8 x baseline x max(1, samples now / samples in the baseline) + 0.5 s.
// The noise it must absorb: on this project's loaded 2-core machines the same dispatch varies
// by up to 2-3x, and a
// baseline recorded on a quiet machine may be gated on a loaded one; 8x leaves a margin of
// more than 2.5 over the worst of that. Most dispatches take 3-50 ms, where one scheduler
// slice or the first touch of a fresh buffer is a multiple of the time, hence the absolute
// 0.5 s. What it must catch: lavapipe ends every loop after 65,535 iterations, so an endless
// loop does not hang but multiplies the time; one in D_GGX took it from 0.49 s to 20.3 s (41x),
// far above 8 x 0.49 + 0.5 = 4.4 s. More samples than the baseline's cost proportionally more
// time, hence the ratio. A baseline without times (written before they were recorded) skips
// the check for that function. `baseline update` keeps a recorded time that moved within a
// factor of 2 (kBaselineTimeKeep), so that a baseline diff does not show machine noise.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/report/code_host.h"
#include "harness/report/results_model.h"
#include "harness/report/terminal.h"

namespace sc {

class LibraryIndex;  // harness/compile/library_index.h

inline constexpr int kBaselineVersion = 1;
inline constexpr double kDefaultRelativeSlack = 1.0 / 64;
inline constexpr double kTimeFactor = 8, kTimeAllowanceS = 0.5, kBaselineTimeKeep = 2;

// The dispatch time above which a function is worse than its baseline's `baseline_s`.
double time_limit(double baseline_s, uint64_t baseline_samples, uint64_t samples);

struct GateSlack {
  double relative = kDefaultRelativeSlack;
  // The largest growth over `baseline` ULP that is not a regression (saturating at 2^64 - 1).
  uint64_t allowed_growth(uint64_t baseline) const;
  std::string describe() const;  // "ceil(baseline x 0.015625) ULP (1/64)"
};

// One line of the gate's table.
struct GateChange {
  std::string id, file;
  std::string what;    // "verdict", "max ULP", "p99.9 ULP", "non-finite", "samples", "time", "function", "flaky"
  std::string before;  // baseline (or first run) value
  std::string after;   // this run's value
  std::string note;    // "+2193 ULP, slack 44", "missing from the results", ...
  bool worse = false;
  int line = 0;  // of the function's definition, where known (an untested one's, from the coverage)
  // An untested function: why nothing judges it, as the run's coverage says ("an out
  // parameter (a declaration with a wrapper can judge it)"); "" where it does not say.
  std::string why;
};

// One value of a function's worst input, for the pull-request comment, the first that the
// results record has of: worst[0] (the value farthest outside the allowed set), strict.worst[0]
// (a function that fails only the strict judge: farthest from the formula as written), and
// largest_errors[0] (nothing failed, e.g. a max error that grew inside the allowed set; the
// record keeps no allowed set for it).
struct GateSample {
  std::string source;  // "port" (derived.port.worst), "derived" (derived.worst), "worst", "strict", "largest_errors"
  std::vector<std::pair<std::string, std::string>> inputs;  // name, hex ("0x3f800000"), in the signature's order
  std::string gpu;                     // hex
  std::string reference;               // the reference (the port in long double) in decimal
  std::string allowed_lo, allowed_hi;  // hex; empty for largest_errors
  uint64_t ulps_from_reference = 0;
  uint64_t component = 0;
};

// The inputs of one recorded value (an entry of worst, largest_errors, closest_to_edge,
// strict.worst, derived.worst, ...) as (name, hex bits), in the signature's order: the
// model's RecordedValue::inputs (results_model.h), for the tests. A version 1 document's
// object form comes back in its (sorted) key order, the only order it kept.
std::vector<std::pair<std::string, std::string>> recorded_inputs(const nlohmann::json& value);

// Up to `most` values of a results record's worst inputs, all from the first of the lists
// GateSample names that has one (the comment quotes the first, the dashboard a few).
std::vector<GateSample> worst_samples(const FunctionRecord& record, size_t most);
std::vector<GateSample> worst_samples(const nlohmann::json& record, size_t most);  // parse_record first

// Both sides of one function, for the pull-request comment's per-function change and its JUnit
// testcase. A side the function is absent from has verdict "missing" (results) or "new"
// (baseline) and no numbers; so has a side that judged nothing (missing, skipped, error),
// whose zeros measure nothing.
struct GateFunction {
  std::string id;
  std::string function;  // its name in the library, where a record gives it
  // Where it is defined now: `file` relative to the library (the results' file over the
  // baseline's: a renamed file is reported where it is), `path` the same file relative to its
  // repository (repository_relative; the library-relative file where the library is not on
  // this machine), `line` 0 for unknown. GateReport::place sets them from the library itself.
  std::string file, path;
  int line = 0;
  double wall_s = 0;  // its wall time in this run (0: not run)
  std::string verdict_before = "new", verdict_after = "missing";
  std::optional<uint64_t> max_before, max_after, p999_before, p999_after, failed_before, failed_after;
  std::optional<GateSample> worst;  // this run's
};

struct GateReport {
  std::string driver;        // "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)"
  std::string driver_key;    // "MESA_LLVMPIPE"
  std::string device;        // the results' driver.device ("llvmpipe (LLVM 15.0.6, 256 bits)"), for --device
  std::string baseline_path; // for the reader (the terminal prints it as given)
  // The baseline's path as the pull-request comment prints it: relative to the repository top
  // (repository_relative); set by gate() from baseline_path.
  std::string baseline_display;
  std::string commit;        // the results' git.commit ("" when not recorded)
  std::string created;       // the results' `created` (the JUnit's timestamp)
  bool dirty = false;        // the results' git.dirty
  std::string library_root;  // the results' library_root ("" when not recorded)
  // gate --since REV: the results selected the functions affected by the changes since REV.
  std::string since;
  bool selected_nothing = false;  // the results' selection is recorded, and empty
  // Every function of either side, and every one a change names (an untested function, an
  // unknown name), by id.
  std::map<std::string, GateFunction> functions;
  GateSlack slack;
  std::vector<GateChange> changes;   // worse ones first, then better, each in function order
  std::vector<std::string> compared;  // ids compared against the baseline
  std::vector<std::string> not_run;   // in the baseline, outside this run's selection
  std::vector<std::string> added;     // in the results, not yet in the baseline
  std::vector<std::string> notes;     // e.g. the driver version differs from the baseline's
  std::vector<std::string> failures;  // why the gate fails beyond one function: "no function compared"
  // The differential judge (gate --since REV, run --against REV), per function that has one:
  // its GPU values against the sets derived from REV's version of its code. Information, not a
  // verdict: a change of maths may be what the pull request means.
  struct Against {
    std::string id, note;
    std::optional<Verdict> verdict;  // pass (within the old code's rules), fail (changes the maths), skipped
    uint64_t failed = 0, values = 0;
    std::optional<GateSample> worst;   // allowed_lo/hi: the old code's set
    std::string current_lo, current_hi;  // the current code's set at that input ("any": anything)
  };
  std::vector<Against> against;

  size_t worse() const;
  size_t better() const;
  bool failed() const { return worse() > 0 || !failures.empty(); }
  // gate --since found no function under test affected: the results selected none, and the
  // gate passes on that alone (a failure of its own, --untested's, still fails it).
  bool nothing_affected() const { return !since.empty() && selected_nothing; }

  // More changes of other checks (flakes, --untested): worse ones after the worse ones so far,
  // better ones last; a function they name that neither side has becomes one of `functions`,
  // so that every artefact (table, comment, JUnit) lists it.
  void add(const std::vector<GateChange>& more);
  // Each function where the library now defines it (file and line of its definition, its file
  // relative to the repository): the results' file where the index finds it there, else the
  // index's one definition (a function moved to another file since the record), else the
  // record's file without a line (gone from the library, or defined twice).
  void place(const LibraryIndex& index, const std::filesystem::path& library_root);
  // The ids of the functions that got worse, in the order of the changes (worse ones come
  // first): what "N functions worse" counts, a function that broke three rules once.
  std::vector<std::string> worse_functions() const;
  std::vector<std::string> better_functions() const;  // the same of the better changes
  // The table on the terminal: what got worse, what got better, a one-line verdict; counts
  // in functions ("WORSE: 1 function, 3 rules broken"), columns as wide as their longest
  // cell, verdict words coloured where `style` says so (harness/report/terminal.h).
  std::string table(const TerminalStyle& style = {}) const;
  // JUnit XML of the gate (harness/report/junit.h), one suite "shaderconf gate <driver>" with
  // the driver, commit and baseline as properties: each function of the report a testcase
  // (either side's, and those other checks added: an untested one, an unknown name) with its
  // wall time in this run, its file relative to the repository and its line; a failure where
  // it got worse (the message says what changed, baseline -> now, or that it has no test and
  // where it is defined; the text adds every rule broken and this run's worst input in hex),
  // skipped where this run did not select it, a pass otherwise; a gate that fails beyond one
  // function (no function compared) an error case of its own. Its failures and errors are
  // none exactly when failed() is false.
  std::string junit(const std::string& timestamp) const;
  // The same as Markdown for a pull-request comment, what got worse first: a heading that says
  // pass or how many functions got worse; the driver, the commit and the baseline; per worse
  // function its change (verdict, max, p99.9, failed values: baseline -> now), every rule it
  // broke, its worst input in hex with the GPU value and the allowed set, and a link to its
  // dashboard panel (dashboard_url + "#" + dashboard_anchor(id)); what got better, what is new
  // and what did not run folded in <details> blocks. An empty dashboard_url writes no links
  // but a line saying that they need `--dashboard-url`: a relative link resolves against the
  // code host's page, not the CI artifact, and would be broken. A function without a test is
  // listed with where it is defined, and "nothing affected" (gate --since) heads a comment that
  // passes, so that it can replace the failing one of an earlier push. Everything from the
  // documents is escaped (md_escape).
  //
  // Per worse function also: its file and line linked at the change's head commit, and the
  // commit linked, where `host` knows the code host (harness/report/code_host.h: the CI's
  // environment; plain text without); its worst input with each value in hex and decimal
  // (`0x3f000000 (0.5)`), in the signature's order, the rule that value broke and the set it
  // left (the allowed range, the reference); and the commands that reproduce it locally, the
  // one input alone (`shaderconf run --filter ID --inputs NAME=BITS,...`) and the whole
  // function. An untested function says why nothing judges it and what would.
  std::string markdown(const std::string& dashboard_url, const CodeHost& host = {}) const;
};

// A path for a reader on another machine: relative to the top of the git checkout that holds
// it (the nearest directory above it with a .git), else `fallback`, else its file name alone;
// never absolute.
std::string repository_relative(const std::filesystem::path& path, const std::string& fallback = {});

// The baseline file name of a results document's driver: the Vulkan driver ID
// ("MESA_LLVMPIPE"), or for a driver the harness has no name for, "OTHER_" and its driver name,
// reduced to [A-Za-z0-9_] (at most 64 characters of it). Only ever [A-Za-z0-9_]+, so that it can
// name a file in the baseline directory: a driver_id of another form is an sc::Error.
std::string driver_key(const nlohmann::json& results);

// A float's hex bits as the documents record them ("0x3f000000") with the value in decimal:
// "0x3f000000 (0.5)"; a string that is not such bits comes back as it is.
std::string hex_and_decimal(const std::string& bits);

// The command that judges one recorded input again, locally: `shaderconf run` with the
// library root (relative to the repository, where it is in one), the device where it is not
// the default (lavapipe), the function and its inputs by name. Words are quoted for a POSIX
// shell where they need it.
std::string reproduce_command(const std::string& library_root, const std::string& driver_key, const std::string& device,
                              const std::string& id, const std::vector<std::pair<std::string, std::string>>& inputs);

// `run --inputs TEXT`: one sample of a function whose inputs are `names` (in the signature's
// order, FunctionUnderTest::input_names), from comma-separated values, either all by name
// (NAME=VALUE, in any order, each once) or all by position; each VALUE a float's bits in hex
// ("0x3f000000": exact, as the reports quote them) or a decimal number ("0.5"). Throws
// sc::Error naming what is wrong and the inputs the function takes.
std::vector<float> inputs_from_text(const std::string& text, const std::vector<std::string>& names);

// Markdown text: the characters that would open a link, emphasis, code, an HTML tag or a table
// cell are escaped, line breaks become spaces.
std::string md_escape(const std::string& s);

// A baseline from a results document: per function its verdict, samples, statistics and
// histogram, and its dispatch time (dispatch_s, kept from `previous` while within a factor of
// kBaselineTimeKeep); no other timings, no inputs or machine paths, so that a baseline diff
// shows only what matters. `previous` (null for none) keeps functions the results did not select (a run with
// --filter updates only what it ran) and its stated slack.
nlohmann::json make_baseline(const nlohmann::json& results, const nlohmann::json& previous);
// What an update from `previous` to `next` changes, one line each ("D_GGX: max ULP 2807 -> 2900").
std::vector<std::string> describe_baseline_update(const nlohmann::json& previous, const nlohmann::json& next);

// Why an untested function has no test and what would give it one, for the comment, the
// table and the JUnit.
std::string untested_advice(const std::string& why);

// Results against a baseline. Throws sc::Error for a document that is not a valid results
// file or baseline (harness/report/schema.h), or when they are of different drivers. The paths name
// the documents in messages.
// `since` (gate --since REV): the results' selection is what the changes since REV affect; an
// empty one is "nothing affected", which passes where a gate comparing nothing would not.
GateReport gate(const nlohmann::json& baseline, const nlohmann::json& results,
                const std::string& baseline_path = {}, const std::string& results_path = {},
                const std::string& since = {});
// The same on documents already read (and so validated): the computation itself.
GateReport gate(const BaselineDocument& baseline, const ResultsDocument& results, const std::string& baseline_path = {},
                const std::string& results_path = {}, const std::string& since = {});
// Two results files of one commit, device and library: each function whose verdict differs is
// flaky (worse), and so is one whose statistics differ, since the grid is deterministic.
// gate --untested: each library function that no declaration covers (the results'
// "coverage") and that the baseline's "untested" list does not hold: a change that added a
// function without a test. Results without coverage are one such change (nothing to compare).
// Both documents are validated first (an `untested` of the wrong shape is an sc::Error).
std::vector<GateChange> new_untested(const nlohmann::json& baseline, const nlohmann::json& results);

std::vector<GateChange> flakes(const nlohmann::json& first, const nlohmann::json& second,
                               const std::string& first_path = {}, const std::string& second_path = {});

// `run --repeat N`: N records of one function from identical runs merged into one. The
// verdict is the worst of them; "flaky" is true when the verdicts differ, and
// "repeat_verdicts" lists them. Statistics are those of the worst run.
nlohmann::json merge_repeats(const std::vector<nlohmann::json>& records);


}  // namespace sc
