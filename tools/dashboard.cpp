// shaderconf dashboard: the static HTML page of the run history (harness/report/dashboard.h).
#include <cstdio>

#include "harness/report/dashboard.h"
#include "harness/compile/library_config.h"
#include "harness/core/checkout.h"
#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/history.h"
#include "tools/commands.h"

namespace sc::tool {

namespace {

// The library's own name: shaderconf.json's "name", else its root's place in its repository
// ("renderer/shaders"), else its root's directory name; "" where there is no library here (the
// page then names the latest run's).
std::string library_name(const std::string& option_root) {
  std::error_code ec;
  std::filesystem::path root;
  try {
    root = option_root.empty() ? default_library_root() : std::filesystem::path(option_root);
  } catch (const Error&) {
    return {};
  }
  if (!std::filesystem::is_directory(root, ec)) return {};
  if (const LibraryConfig c = LibraryConfig::read(root); !c.name.empty()) return c.name;
  const std::filesystem::path top = checkout_of(root);
  const std::filesystem::path rel = std::filesystem::weakly_canonical(root, ec).lexically_relative(top);
  if (top != std::filesystem::weakly_canonical(root, ec) && !rel.empty() && *rel.begin() != "..")
    return (top.filename() / rel).generic_string();
  return std::filesystem::weakly_canonical(root, ec).filename().string();
}

}  // namespace

Command add_dashboard_command(CLI::App& app) {
  struct Opts {
    std::string history, output, golden, baseline, golden_output, current_golden, branch, library_root;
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
  cmd->add_option("--current-golden", o->current_golden,
                  "this run's renders of the golden images (shaderconf-golden --output DIR): shown beside the committed "
                  "ones in the panels of functions that fail or got worse");
  cmd->add_option("--branch", o->branch,
                  "only the runs of this branch (a pull request's runs are not its branch's where the branch has runs "
                  "of its own); default: every branch")
      ->check(non_empty());
  cmd->add_option("--library-root", o->library_root,
                  "the library, for its name (shaderconf.json \"name\"; default: SHADERCONF_LIBRARY_ROOT, then this "
                  "checkout's glsl/)")
      ->check(non_empty());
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
             opts.current_golden_dir = o->current_golden;
             opts.branch = o->branch;
             opts.library_name = library_name(o->library_root);
             // Never an absolute path in the page: relative to its repository, else its name.
             opts.history_name = repository_relative(path, path.filename().string());
             const auto page = write_dashboard(h, o->output, opts);
             std::printf("dashboard: %s (%zu runs)\n", page.c_str(), h.runs().size());
             return 0;
           }};
}

}  // namespace sc::tool
