// The error-histogram dashboard: one static HTML page from the run history, for every
// function of the latest runs a panel with
//   - per driver, side by side: the ULP histogram of that driver's latest run and the trend
//     of max and p99.9 over every recorded run of that driver (SVG drawn here, log scale);
//   - the golden images and heatmaps of the function under golden/, once they exist. First
//     those a JSON sidecar ("format": "shaderconf-golden-image", written by
//     `shaderconf-golden --update`) attributes to the function id, with its caption and the
//     legend of each view (the colour ramp from lo to hi and the mapping); then any other
//     .png/.jpg/.jpeg/.svg/.webp/.gif under golden/ (baseline/ aside) whose name starts with
//     the function id followed by '.', '_' or '-', or that lies in a directory named after it
//     (golden/D_GGX/heatmap.png, golden/MESA_LLVMPIPE/D_GGX_heatmap.png). An image a sidecar
//     claims is shown only in its function's panel (interleaved_gradient_noise_temporal_*.png
//     would otherwise match interleaved_gradient_noise too). They are copied beside the page,
//     so it opens from a file, offline, with nothing fetched.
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
};

// Writes out_dir/index.html (and out_dir/golden/... for the images). Returns the page path.
std::filesystem::path write_dashboard(const History& history, const std::filesystem::path& out_dir,
                                      const DashboardOptions& options);

}  // namespace sc
