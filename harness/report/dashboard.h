// The error-histogram dashboard: one static HTML page from the run history. From the top:
//   - "Changed since the baseline": per driver, its latest result of every function (whichever
//     runs were filtered) gated against golden/baseline/<DRIVER>.json by the gate's own
//     comparison (harness/report/gate.h), so the page and the pull-request comment never
//     disagree: the functions that got worse, then better, then new ones, then those of the
//     baseline with no recorded result; each with baseline -> now of its verdict, max ULP, p99.9
//     and failed values, the rules it broke, its worst input of the latest run (inputs in hex,
//     GPU value, allowed set) and a link to its panel. A driver with no baseline says so.
//   - the summary: per function and driver the change against the baseline, the verdict, max
//     and p99.9, every column sortable by a click on its header (an inline script);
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
//     the difference with its scale. Every image is copied beside the page, so it opens from
//     a file, offline, with nothing fetched.
//   - an anchor, dashboard_anchor(id), that the gate's table links to.
// An inline script at the top records window errors, failed loads and console.error in the
// <html> element's data-console-errors attribute (a JSON array), so a headless browser's
// dumped DOM tells a test whether the page ran cleanly.
#pragma once

#include <filesystem>
#include <string>

#include "harness/report/anchor.h"
#include "harness/report/history.h"

namespace sc {


struct DashboardOptions {
  std::filesystem::path golden_dir;  // may not exist
  std::string title = "shaderconf: error histograms of the common shader library";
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
};

// Writes out_dir/index.html (and out_dir/golden/... for the images). Returns the page path.
std::filesystem::path write_dashboard(const History& history, const std::filesystem::path& out_dir,
                                      const DashboardOptions& options);

}  // namespace sc
