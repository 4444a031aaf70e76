// shaderconf gate: a results file (or a fresh run) against the committed baseline of its
// driver (harness/report/gate.h), optionally only the functions a change affects (--since), a
// second results file of the same commit checked for flakes, and the pull-request comment.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/registry/registry.h"
#include "harness/report/affected.h"
#include "harness/report/coverage.h"
#include "harness/report/gate.h"
#include "harness/report/results.h"
#include "harness/report/run_results.h"
#include "harness/report/schema.h"
#include "harness/vulkan/context.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Whether the run would select no function: --since found none affected, or none of its
// --filter. The functions declared from their code count as the run selects them.
bool selects_nothing(const RunOptions& o) {
  if (!o.only) return false;
  const Compiler compiler(o.library_root, {}, as_paths(o.include_dirs));
  for (const Registry* r : {static_cast<const Registry*>(&Registry::global()), &code_declared_functions(compiler, o)})
    for (const auto* f : r->match(o.filter, compiler))
      if (std::find(o.only_ids.begin(), o.only_ids.end(), f->name()) != o.only_ids.end()) return false;
  return true;
}

// gate --since with nothing affected: the results of a run that judged nothing, with what a
// run records beside its functions (driver, commit, coverage), written to --output like any
// run's. A CI job reads the same files on every push, and --untested still sees the library
// (a function added without a test in a file no kernel includes affects nothing). The device
// is made only for its driver, whose baseline the gate reads; nothing is dispatched, and the
// history records no run (its dashboard would show one that judged nothing as the latest).
json results_of_nothing(const RunOptions& o) {
  Compiler compiler(o.library_root, {}, as_paths(o.include_dirs));
  check_filter(o.filter, compiler);
  RunRecord nothing;
  nothing.info.library_root = compiler.library_root().string();
  nothing.info.started = iso_time_now();
  nothing.device = Context::shared(ContextOptions{o.device, o.validation}).info();
  const Coverage coverage = coverage_of(compiler.library_index(), Registry::global().functions());
  const json doc = results_of_run(nothing, {.filter = o.filter, .max_samples = o.max_samples},
                                  git_info(compiler.library_root()), &coverage);
  if (!o.output.empty()) {
    write_file_atomically(o.output, doc.dump(2) + "\n");
    std::printf("results: %s (nothing run)\n", o.output.c_str());
  }
  return doc;
}

// The library the functions are placed in for their file and line: --library-root, else the
// results' own library where it is on this machine; none (the records' files, no lines) when
// it cannot be read, which changes no verdict.
void place_functions(GateReport& rep, const RunOptions& o) {
  std::error_code ec;
  const std::string root = !o.library_root.empty()                              ? o.library_root
                           : fs::is_directory(rep.library_root, ec) && !ec ? rep.library_root
                                                                            : std::string();
  if (root.empty()) return;
  try {
    const Compiler compiler(root, {}, as_paths(o.include_dirs));
    rep.place(compiler.library_index(), compiler.library_root());
  } catch (const Error& e) {
    std::fprintf(stderr, "shaderconf: the functions' lines are not known: %s\n", e.what());
  }
}

}  // namespace

int gate_results(GateOptions& o, GateOutcome* out) {
  if (!o.since.empty()) {
    Affected a = affected_of(o.since, {}, o.run.library_root, o.run.include_dirs, true, o.committed_only);
    for (const auto& r : o.also_reasons) std::printf("  %s\n", r.c_str());
    for (const auto& id : o.also_ids)
      if (std::find(a.ids.begin(), a.ids.end(), id) == a.ids.end()) a.ids.push_back(id);
    std::printf("affected: %s\n\n", a.ids.empty() ? "(none)" : a.filter().c_str());
    o.run.only = true;
    o.run.only_ids = a.ids;
    // The differential gate: each affected function against its code at REV as well.
    if (o.run.against.empty()) o.run.against = o.since;
  }
  json& results = out->results;
  if (o.files.empty() && selects_nothing(o.run)) {
    std::printf("gate: no function under test is affected since %s: nothing affected, nothing run\n", o.since.c_str());
    results = results_of_nothing(o.run);
  } else if (const int rc = results_of(o.files, o.run, &results); rc != 0) {
    return rc;
  }
  // A given file, restricted to the affected functions.
  if (!o.files.empty() && o.run.only) restrict_results(results, o.run.only_ids);
  out->selected = o.run.only_ids;
  const fs::path bpath = baseline_file(o.baseline, results);
  if (!fs::exists(bpath))
    throw Error("no baseline for driver " + driver_key(results) + " at " + bpath.string() +
                "; create it with `shaderconf baseline update` (and commit it)");
  const std::string rpath = o.files.empty() ? "the fresh run" : o.files.front();
  GateReport& rep = out->report;
  rep = gate(read_baseline_file(bpath), results, bpath.string(), rpath, o.since);
  if (o.files.size() == 2) rep.add(flakes(results, read_results_file(o.files[1]), rpath, o.files[1]));
  if (o.untested) rep.add(new_untested(read_baseline_file(bpath), results));
  place_functions(rep, o.run);
  return 0;
}

namespace {

int gate_command(GateOptions& o) {
  GateOutcome out;
  if (const int rc = gate_results(o, &out); rc != 0) return rc;
  const GateReport& rep = out.report;
  // Every output is written whatever the verdict, "nothing affected" included: a CI job's
  // sticky comment and test report of an earlier push are replaced, never left standing.
  std::printf("\n%s", rep.table(terminal_style()).c_str());
  if (!o.markdown.empty()) {
    write_file_atomically(o.markdown, rep.markdown(o.dashboard_url, code_host_from_environment()));
    std::printf("markdown: %s\n", o.markdown.c_str());
  }
  // --junit: the gate's verdict per function replaces the run's (a function can pass the run
  // and still be worse than its baseline), with what changed and the worst input.
  if (!o.run.junit.empty()) {
    write_file_atomically(o.run.junit, rep.junit(rep.created));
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
