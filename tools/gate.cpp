// shaderconf gate: a results file (or a fresh run) against the committed baseline of its
// driver (harness/report/gate.h), optionally only the functions a change affects (--since), a
// second results file of the same commit checked for flakes, and the pull-request comment.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "harness/core/error.h"
#include "harness/report/affected.h"
#include "harness/report/gate.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct GateOptions {
  RunOptions run;
  std::vector<std::string> files;
  // No default URL: a relative one breaks in a comment on a code host (GateReport::markdown).
  std::string baseline, markdown, dashboard_url, since;
  bool untested = false;  // --untested: fail on a library function added without a test
};

int gate_command(GateOptions& o) {
  if (!o.since.empty()) {
    const Affected a = affected_of(o.since, {}, o.run.library_root, o.run.include_dirs, true);
    std::printf("affected: %s\n\n", a.ids.empty() ? "(none)" : a.filter().c_str());
    if (a.ids.empty()) {
      std::printf("gate: no function under test is affected since %s: nothing to gate\n", o.since.c_str());
      return 0;
    }
    o.run.only = true;
    o.run.only_ids = a.ids;
  }
  json results;
  if (const int rc = results_of(o.files, o.run, &results); rc != 0) return rc;
  if (!o.files.empty() && o.run.only) {
    // A given file, restricted to the affected functions.
    json kept = json::array(), ids = json::array();
    for (const auto& f : results["functions"])
      if (std::find(o.run.only_ids.begin(), o.run.only_ids.end(), f.value("id", "")) !=
          o.run.only_ids.end())
        kept.push_back(f);
    for (const auto& id : o.run.only_ids) ids.push_back(id);
    results["functions"] = kept;
    results["selection"] = {{"functions", ids}};
  }
  const fs::path bpath = baseline_file(o.baseline, results);
  if (!fs::exists(bpath))
    throw Error("no baseline for driver " + driver_key(results) + " at " + bpath.string() +
                "; create it with `shaderconf baseline update` (and commit it)");
  const std::string rpath = o.files.empty() ? "the fresh run" : o.files.front();
  GateReport rep = gate(read_baseline_file(bpath), results, bpath.string(), rpath);
  if (o.files.size() == 2) {
    const auto fl = flakes(results, read_results_file(o.files[1]), rpath, o.files[1]);
    rep.changes.insert(rep.changes.begin(), fl.begin(), fl.end());
  }
  if (o.untested) {
    const auto u = new_untested(read_baseline_file(bpath), results);
    rep.changes.insert(rep.changes.end(), u.begin(), u.end());
  }
  std::printf("\n%s", rep.table().c_str());
  if (!o.markdown.empty()) {
    write_file_atomically(o.markdown, rep.markdown(o.dashboard_url));
    std::printf("markdown: %s\n", o.markdown.c_str());
  }
  // --junit: the gate's verdict per function replaces the run's (a function can pass the run
  // and still be worse than its baseline), with what changed and the worst input.
  if (!o.run.junit.empty()) {
    write_file_atomically(o.run.junit, rep.junit(results.value("created", std::string())));
    std::printf("junit: %s (the gate's verdicts)\n", o.run.junit.c_str());
  }
  return rep.failed() ? 1 : 0;
}

}  // namespace

Command add_gate_command(CLI::App& app) {
  auto o = std::make_shared<GateOptions>();
  auto* cmd = app.add_subcommand(
      "gate", "compare a results file (or a fresh run) against the baseline of its driver; non-zero when worse");
  cmd->add_option("results", o->files,
                  "results file; a second one of the same commit is checked for flakes; none: run the suite now")
      ->expected(0, 2);
  // An empty value (an unset shell variable) is refused: `--baseline ''` gated against the
  // default baseline, and `--since ''` gated every function, as if neither had been given.
  cmd->add_option("--baseline", o->baseline, "baseline file, or the directory of them (default: golden/baseline/)")
      ->check(non_empty());
  cmd->add_option("--markdown", o->markdown,
                  "also write a pull-request comment (Markdown): what got worse first, with worst inputs")
      ->check(writable_output());
  cmd->add_option("--dashboard-url", o->dashboard_url,
                  "where CI publishes the dashboard (index.html), for the Markdown's links to its panels (default: "
                  "none, and the comment says so)")
      ->check(non_empty());
  cmd->add_option("--since", o->since, "only the functions whose kernels include a file changed since this git revision")
      ->check(non_empty());
  cmd->add_option("--output,-o", o->run.output, "results file of the fresh run (JSON)")->check(writable_output());
  cmd->add_flag("--untested", o->untested,
                "also fail when the library defines a function that no function under test covers and the baseline "
                "did not list as untested (a function added without a test)");
  add_run_options(cmd, o->run);
  return {cmd, [o] { return gate_command(*o); }};
}

}  // namespace sc::tool
