// shaderconf ci: one command for a CI job (harness/report/ci_job.h): the functions the change
// affects gated against the committed baseline (tools/gate.cpp's gate_results), and every
// output in --output-dir whatever the verdict: the comment, JUnit, results, the history
// appended to and the dashboard. The exit status is the gate's, as the JUnit and comment say.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/report/affected.h"
#include "harness/report/ci_job.h"
#include "harness/report/dashboard.h"
#include "harness/report/history.h"
#include "harness/report/results.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CiOptions {
  GateOptions gate;
  std::string dir, step_summary, golden;
};

void write_text(const fs::path& p, const std::string& text, const char* what) {
  write_file_atomically(p, text);
  std::printf("%s: %s\n", what, p.c_str());
}

// GitHub's job summary: the comment, on the run's page, for a fork's pull request too.
void append_summary(const std::string& path, const std::string& markdown) {
  if (path.empty()) return;
  std::ofstream(path, std::ios::app) << markdown << "\n";
  std::printf("job summary: %s\n", path.c_str());
}

// The history appended to (created where there is none) and the dashboard written from it.
// The history is a record, not the verdict: a database that cannot be used is reported, and
// the gate's exit status stands.
bool history_and_dashboard(const CiOptions& o, const CiOutputs& out, const json& results, bool record) {
  try {
    History h(out.history, History::Mode::create);
    if (record) {
      // The branch and pull request from the CI (run_origin), over the detached checkout's.
      const auto rec = h.record(results, "ci", run_origin({}));
      std::printf("history: %s (run %lld%s)\n", out.history.c_str(), (long long)rec.run_id,
                  rec.duplicate ? ", already recorded" : "");
    } else {
      std::printf("history: %s (nothing run, nothing recorded)\n", out.history.c_str());
    }
    DashboardOptions d;
    d.golden_dir = o.golden.empty() ? checkout_dir() / "golden" : fs::path(o.golden);
    const fs::path b = o.gate.baseline;
    d.baseline_dir = b.extension() == ".json" ? b.parent_path() : b;
    const fs::path page = write_dashboard(h, out.dashboard, d);
    std::printf("dashboard: %s (%zu runs)\n", page.c_str(), h.runs().size());
    return true;
  } catch (const Error& e) {
    std::fprintf(stderr, "shaderconf ci: no history or dashboard: %s\n", e.what());
    return false;
  }
}

int ci_job(CiOptions& o, const CiEnvironment& env, const CiOutputs& out) {
  GateOptions& g = o.gate;
  const Compiler compiler(g.run.library_root, {}, as_paths(g.run.include_dirs));
  const fs::path root = compiler.library_root();
  g.since = ci_since(g.since, env, root);
  std::printf("ci: %s%s%s, branch %s, head %s; %s\n", env.provider.empty() ? "no CI" : env.provider.c_str(),
              env.event.empty() ? "" : (" " + env.event).c_str(),
              env.change_request.empty() ? "" : (" #" + env.change_request).c_str(),
              env.branch.empty() ? "(git's)" : env.branch.c_str(), env.head_sha.empty() ? "(git's)" : env.head_sha.c_str(),
              g.since.empty() ? "every function (no target branch)" : ("the changes since " + g.since).c_str());
  if (!g.since.empty()) {
    // A change of the committed baseline selects the functions whose records it changed.
    const RevisionTree old(g.since, root);
    const BaselineChange c = baseline_changes_since(g.baseline, root, old.library_root());
    g.also_ids = c.ids;
    g.also_reasons = c.reasons;
  }
  GateOutcome res;
  if (const int rc = gate_results(g, &res); rc != 0) throw Error("the run could not be judged (exit " + std::to_string(rc) + ")");
  const GateReport& rep = res.report;
  stamp_ci_origin(res.results, env);
  const std::string& commit = rep.commit;
  if (!env.head_sha.empty() && !commit.empty() && commit != env.head_sha)
    std::printf("ci: judged %s, the checkout; the change's head is %s\n", commit.c_str(), env.head_sha.c_str());
  std::printf("\n%s", rep.table(terminal_style()).c_str());
  const int rc = rep.failed() ? 1 : 0;
  write_text(out.results, res.results.dump(2) + "\n", "results");
  const std::string markdown = rep.markdown(g.dashboard_url, code_host_from_environment());
  write_text(out.comment, markdown, "comment");
  write_text(out.junit, rep.junit(rep.created), "junit");
  const bool dashboard = history_and_dashboard(o, out, res.results, !rep.nothing_affected());
  json job = ci_job_record(env, g.since, out, rc, rep.worse(), rep.nothing_affected(), res.selected, g.dashboard_url);
  if (!dashboard) job["outputs"]["dashboard"] = nullptr;
  write_text(out.job, job.dump(2) + "\n", "job");
  append_summary(o.step_summary, markdown);
  return rc;
}

int ci_command(CiOptions& o) {
  const CiEnvironment env = ci_environment();
  // --history, else SHADERCONF_HISTORY, else one in the output folder ("off" too: the job
  // always has one, or its dashboard would have nothing to show).
  const CiOutputs out = ci_outputs(o.dir, history_path(o.gate.run.history, {}));
  fs::create_directories(out.dir);
  if (o.gate.baseline.empty()) o.gate.baseline = (checkout_dir() / "golden" / "baseline").string();
  // The job writes the results, JUnit and history itself, after the gate: the run is told to
  // write none of them (and not to read SHADERCONF_HISTORY).
  o.gate.run.history = "off";
  o.gate.committed_only = true;
  try {
    return ci_job(o, env, out);
  } catch (const Error& e) {
    // No verdict: the comment and the JUnit say that, so that an earlier push's stay not up.
    std::fprintf(stderr, "shaderconf ci: %s\n", e.what());
    write_text(out.comment, ci_error_markdown(e.what()), "comment");
    write_text(out.junit, ci_error_junit(e.what(), iso_time_now()), "junit");
    // The dashboard of the runs so far still goes where earlier comments link.
    const bool dashboard = history_and_dashboard(o, out, nullptr, false);
    json job = ci_job_record(env, o.gate.since, out, 2, 0, false, {}, o.gate.dashboard_url);
    if (!dashboard) job["outputs"]["dashboard"] = nullptr;
    job["error"] = e.what();
    write_text(out.job, job.dump(2) + "\n", "job");
    append_summary(o.step_summary, ci_error_markdown(e.what()));
    return 2;
  }
}

}  // namespace

Command add_ci_command(CLI::App& app) {
  auto o = std::make_shared<CiOptions>();
  auto* cmd = app.add_subcommand(
      "ci", "a CI job in one command: gate what the change affects, write comment, JUnit, results, history, dashboard");
  cmd->add_option("--output-dir", o->dir, "folder of every output (comment.md, junit.xml, results.json, dashboard/, ci.json)")
      ->required()
      ->check(non_empty());
  cmd->add_option("--baseline", o->gate.baseline, "baseline directory, or one file (default: golden/baseline/)")
      ->check(non_empty());
  cmd->add_option("--since", o->gate.since,
                  "judge the changes since this revision (default: the pull/merge request's target branch from the CI's "
                  "environment; none for a push: every function)")
      ->check(non_empty());
  cmd->add_option("--dashboard-url", o->gate.dashboard_url,
                  "where the job's dashboard is published (its index.html), for the comment's links")
      ->check(non_empty());
  cmd->add_flag("--untested", o->gate.untested, "also fail on a library function added without a test");
  cmd->add_option("--step-summary", o->step_summary, "append the comment to this file (default: GITHUB_STEP_SUMMARY)")
      ->check(non_empty());
  cmd->add_option("--golden", o->golden, "golden images for the dashboard (default: this checkout's golden/)")
      ->check(non_empty());
  add_run_options(cmd, o->gate.run);
  // The job writes its JUnit into --output-dir; --history is where the history is kept between
  // jobs (default: SHADERCONF_HISTORY, else --output-dir/history.sqlite).
  cmd->remove_option(cmd->get_option("--junit"));
  return {cmd, [o] {
            if (o->step_summary.empty())
              if (const char* s = std::getenv("GITHUB_STEP_SUMMARY"); s && *s) o->step_summary = s;
            return ci_command(*o);
          }};
}

}  // namespace sc::tool
