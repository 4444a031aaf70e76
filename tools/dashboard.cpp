// shaderconf dashboard: the static HTML page of the run history (harness/report/dashboard.h).
#include <cstdio>

#include "harness/report/dashboard.h"
#include "harness/core/error.h"
#include "harness/report/history.h"
#include "tools/commands.h"

namespace sc::tool {

Command add_dashboard_command(CLI::App& app) {
  struct Opts {
    std::string history, output, golden, baseline, golden_output;
    bool committed_only = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("dashboard", "write the error-histogram dashboard (static HTML, opens offline)");
  cmd->add_option("--output,-o", o->output, "directory of the page (index.html)")->required()->check(non_empty());
  cmd->add_option("--history", o->history, "history database (default: SHADERCONF_HISTORY)")
      ->check(non_empty());
  cmd->add_option("--golden", o->golden, "golden images and heatmaps (default: this checkout's golden/)");
  cmd->add_option("--baseline", o->baseline,
                  "directory of the baselines the latest results are compared with (default: this checkout's "
                  "golden/baseline)");
  cmd->add_option("--golden-output", o->golden_output,
                  "where the golden-image tests wrote failed comparisons (build/test-output/golden): shown beside "
                  "the committed images");
  cmd->add_flag("--committed-only", o->committed_only,
                "leave out the runs of a tree with uncommitted changes or outside a repository");
  return {cmd, [o]() -> int {
             const auto path = history_path(o->history, default_history());
             if (path.empty()) no_history_named();
             History h(path, History::Mode::read_only);  // never creates one
             DashboardOptions opts;
             opts.golden_dir = o->golden.empty() ? checkout_dir() / "golden" : std::filesystem::path(o->golden);
             opts.baseline_dir = o->baseline.empty() ? checkout_dir() / "golden" / "baseline" : std::filesystem::path(o->baseline);
             opts.golden_output_dir = o->golden_output;
             opts.committed_only = o->committed_only;
             const auto page = write_dashboard(h, o->output, opts);
             std::printf("dashboard: %s (%zu runs)\n", page.c_str(), h.runs().size());
             return 0;
           }};
}

}  // namespace sc::tool
