// The error-histogram dashboard: one static HTML page from the run history, computed first
// (dashboard_model: what the page shows, from the history and the baselines) and rendered
// after (render_dashboard), so that each is tested alone. Every list of functions is worst
// first (DashboardFunction: what fails, then what got worse than its baseline, the most worse
// first, then what is missing, new, passing), so a regression is never below the fold. The
// runs shown are those of one branch (DashboardOptions::branch) or all. From the top:
//   - beside "Changed since the baseline" (below), on a wide window: per driver, the latest
//     run against the previous one of its branch and against the baseline, as LNT's and
//     piglit's run-versus-run tables (function, before, now, change: the rows that changed,
//     worst first), then the run list, newest first, with each run's pass and fail counts, its
//     branch (and pull request) and its commit, linked where the run recorded how
//     (RunOrigin::commit_link), plain text where not;
//   - "Changed since the baseline": per driver, its latest result of every function (whichever
//     runs were filtered) gated against golden/baseline/<DRIVER>.json by the gate's own
//     comparison (harness/report/gate.h), so the page and the pull-request comment never
//     disagree: the functions that got worse, then better, then new ones, then those of the
//     baseline with no recorded result; each with baseline -> now of its verdict, max ULP, p99.9
//     and failed values, the rules it broke, its worst input of the latest run (inputs in hex,
//     GPU value, allowed set) and a link to its panel. A driver with no baseline says so.
//   - the summary: per function and driver the change against the baseline, the verdict, max
//     and p99.9, every column sortable by a click on its header (an inline script);
//     each driver's entry in "Changed since the baseline" starts with its latest run's commit;
//   - for every function a panel with, per driver, side by side: the ULP histogram of that
//     driver's latest result, on the same bins and count scale as the other drivers' (so two
//     drivers compare by eye); the worst inputs of that result, from the results document the
//     history keeps; and the trend of max and p99.9 over that driver's recorded runs, against
//     commits (short ids on the x axis, the run's date where it has none), with at least four
//     y ticks and the baseline's max as a horizontal line (SVG drawn here, log scale);
//   - the golden images and heatmaps of the function under golden/, once they exist. First
//     those a JSON sidecar ("format": "shaderconf-golden-image", written by
//     `shaderconf-golden --update`) attributes to the function id, with its caption and the
//     legend of each view (the colour ramp from lo to hi and the mapping); then any other
//     .png/.jpg/.jpeg/.svg/.webp/.gif under golden/ (baseline/ aside) whose name starts with
//     the function id followed by '.', '_' or '-', or that lies in a directory named after it
//     (golden/D_GGX/heatmap.png, golden/MESA_LLVMPIPE/D_GGX_heatmap.png). An image a sidecar
//     claims is shown only in its function's panel (interleaved_gradient_noise_temporal_*.png
//     would otherwise match interleaved_gradient_noise too). Beside a committed image, where a
//     golden-image test of this build failed its comparison, that test's expected, actual and
//     difference images (sidecar "format": "shaderconf-golden-comparison", imaging/golden.h),
//     the difference with its scale; and in the panel of a function that fails or got worse,
//     this run's render of each (DashboardOptions::current_golden_dir), each image labelled
//     "committed" or "this run". Every image is copied beside the page, so it opens from
//     a file, offline, with nothing fetched. The page names no absolute path.
//   - an anchor, dashboard_anchor(id), that the gate's table links to.
// An inline script at the top records window errors, failed loads and console.error in the
// <html> element's data-console-errors attribute (a JSON array), so a headless browser's
// dumped DOM tells a test whether the page ran cleanly.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/report/anchor.h"
#include "harness/report/gate.h"
#include "harness/report/history.h"

namespace sc {


struct DashboardOptions {
  std::filesystem::path golden_dir;  // may not exist
  // The library's own name (shaderconf.json's "name", else its root's place in its
  // repository): the title is "shaderconf: error histograms of <library_name>". Empty: the
  // latest run's library root's directory name.
  std::string library_name;
  // Leave out the runs that belong to no commit: a tree with uncommitted changes, or no
  // repository at all (the history marks both; issue 16). The page says how many it left out.
  bool committed_only = false;
  // The baselines each driver's latest results are compared with (<dir>/<DRIVER_ID>.json, the
  // checkout's golden/baseline as the gate reads them). Empty, or no file for a driver: the
  // section says that nothing was compared.
  std::filesystem::path baseline_dir;
  // Where this build's golden-image tests wrote the comparisons that failed
  // (build/test-output/golden/<function>/...; may not exist: nothing failed, or none ran).
  std::filesystem::path golden_output_dir;
  // This run's renders of the golden images (`shaderconf-golden --output DIR`: the same
  // sidecars and views as golden/images): a function that fails or got worse shows them beside
  // the committed ones, each labelled. Empty or missing: the committed ones alone.
  std::filesystem::path current_golden_dir;
  // Only the runs of this branch (--branch), pull requests' runs left out unless `branch` is
  // the pull request's own: a pull request whose head branch is also called main never becomes
  // main's latest. Empty: every branch (the page says so).
  std::string branch;
  // The history as the page names it: relative to its repository, or its file name; never an
  // absolute path. Empty: the history's file name.
  std::string history_name;
  size_t run_list_most = 50;  // the run list's newest runs; the page says how many it leaves out
};

// --- the page's data, computed from the history (dashboard_model) -----------------------

// One driver's latest results against its baseline, by the gate's comparison.
struct BaselineComparison {
  std::string problem;  // why nothing was compared; empty when it was
  std::optional<GateReport> report;
  std::optional<BaselineDocument> baseline;
  std::vector<std::string> worse, better, added, missing;  // ids, worst first
  std::map<std::string, std::string> change;              // id -> "worse", "better", "new"
  std::optional<uint64_t> baseline_max(const std::string& id) const;
};

// A line of the run list (LNT's and piglit's run lists): newest first.
struct DashboardRun {
  HistoryRun run;
  size_t functions = 0, passed = 0;
  size_t failed = 0;  // fail, error or flaky
  size_t other = 0;   // missing, skipped
  std::string commit_url;  // "" where the run recorded no link: its commit is plain text
};

// One function of a run-versus-run table: before and now, and what changed.
struct RunDelta {
  std::string id;
  std::string verdict_before, verdict_after;  // "" where that side has no result
  std::optional<uint64_t> max_before, max_after, p999_before, p999_after;
  std::string change;  // "worse", "better", "new", "gone", "same"
};

struct RunComparison {
  std::string before;   // what the latest run is compared with, for the heading
  std::string problem;  // why nothing was compared; empty when it was
  std::optional<DashboardRun> before_run;  // the earlier run (none for the baseline)
  std::vector<RunDelta> changed;  // worst first: worse, new, gone, better
  size_t same = 0;                // compared and unchanged
  size_t not_run = 0;             // in the earlier run only (a filtered latest run selected fewer)
};

struct DashboardDriver {
  std::string key, title;
  std::vector<size_t> runs;  // indices into DashboardModel::history_runs, oldest first
  BaselineComparison against;
  RunComparison previous;  // the latest run against the previous one on its branch
  RunComparison baseline;  // the latest results against the baseline, as a table
};

// One function on one driver.
struct DashboardCell {
  std::optional<HistoryFunction> latest;  // none: never run on this driver
  std::optional<FunctionRecord> record;   // its record in the results document (none: none)
  std::string change;                     // against the baseline: "worse", "better", "new", ""
  std::vector<std::pair<size_t, HistoryFunction>> trend;  // (history_runs index, result), oldest first
  // The latest result's run's renders of the function's golden images (History::images), for
  // a function that fails or got worse; none otherwise.
  std::vector<HistoryImage> renders;
};

struct DashboardFunction {
  std::string id, file;
  // The ordering: severity (0 fails, errs or is flaky; 1 worse than its baseline; 2 missing or
  // skipped; 3 new; 4 passes; 5 never run), then how much worse (log2 of (max + 1) over the
  // baseline's (max + 1)), then the largest max ULP, then the name; each over the drivers, the
  // worst of them.
  int severity = 5;
  double worse_by = 0;
  uint64_t max_ulp = 0;
  std::vector<DashboardCell> cells;  // per driver, in DashboardModel::drivers' order
};

struct DashboardModel {
  std::string title, library_name, history_name, generated, branch;
  std::vector<std::string> branches;  // every branch of the runs shown ("" for none), sorted
  std::vector<HistoryRun> history_runs;  // the runs shown (filtered), oldest first
  size_t recorded = 0, uncommitted_left_out = 0, other_branches_left_out = 0;
  std::vector<DashboardRun> run_list;  // newest first, at most run_list_most
  std::vector<DashboardDriver> drivers;
  std::vector<DashboardFunction> functions;  // worst first
};

// The renders `shaderconf-golden --output DIR` wrote into `dir` (every sidecar of format
// "shaderconf-golden-image" and its views), for History::record_images. None is an error.
std::vector<HistoryImage> golden_renders(const std::filesystem::path& dir);

// Worst first: the ordering of DashboardFunction (and of the run-versus-run rows).
bool worse_first(const DashboardFunction& a, const DashboardFunction& b);

// The page's data. Reads the history, the baselines and nothing else.
DashboardModel dashboard_model(const History& history, const DashboardOptions& options);

// Writes out_dir/index.html from the model, and the images it shows beside it (out_dir/golden/,
// this-run/, current/). Returns the page path.
std::filesystem::path render_dashboard(const DashboardModel& model, const std::filesystem::path& out_dir,
                                       const DashboardOptions& options);

// Both: what `shaderconf dashboard` and `shaderconf ci` call.
std::filesystem::path write_dashboard(const History& history, const std::filesystem::path& out_dir,
                                      const DashboardOptions& options);

}  // namespace sc
