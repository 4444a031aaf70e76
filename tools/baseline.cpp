// shaderconf baseline update: replaces the committed baseline of a driver (golden/baseline/)
// with a results file or a fresh run, printing what changes; refuses failing functions unless
// told they are known (--accept-failures).
#include <algorithm>
#include <cstdio>
#include <memory>

#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BaselineOptions {
  RunOptions run;
  std::vector<std::string> files;
  std::string baseline;
  bool accept_failures = false;
};

int baseline_update_command(BaselineOptions& o) {
  json results;
  if (const int rc = results_of(o.files, o.run, &results); rc != 0) return rc;
  std::vector<std::string> bad;
  // A function the library does not define is recorded as missing: not a failure of it.
  for (const FunctionRecord& f : parse_results(results, "results").functions)
    if ((f.verdict != Verdict::pass && !f.not_judged()) || f.flaky) bad.push_back(f.id);
  if (!bad.empty() && !o.accept_failures) {
    std::string list;
    for (const auto& id : bad) list += " " + id;
    throw Error("not updating the baseline: these functions do not pass:" + list +
                " (--accept-failures records them as they are)");
  }
  const fs::path bpath = baseline_file(o.baseline, results);
  const json previous = fs::exists(bpath) ? read_baseline_file(bpath) : json();
  const json next = make_baseline(results, previous);
  const auto lines = describe_baseline_update(previous, next);
  std::printf("baseline %s%s:\n", bpath.c_str(), previous.is_null() ? " (new)" : "");
  for (const auto& l : lines) std::printf("  %s\n", l.c_str());
  if (lines.empty() && previous == next) {
    std::printf("  unchanged\n");
    return 0;
  }
  if (lines.empty()) std::printf("  (only its provenance: the results it comes from)\n");
  write_file_atomically(bpath, next.dump(2) + "\n");
  std::printf("written; commit it with the change that explains it\n");
  return 0;
}

}  // namespace

Command add_baseline_command(CLI::App& app) {
  auto o = std::make_shared<BaselineOptions>();
  auto* base = app.add_subcommand("baseline", "the committed per-driver baselines (golden/baseline/)");
  base->require_subcommand(1);
  auto* cmd = base->add_subcommand("update", "replace the baseline of a driver with a results file (or a fresh run); prints what changes");
  cmd->add_option("results", o->files, "results file; none: run the suite now")->expected(0, 1);
  cmd->add_option("--baseline", o->baseline, "baseline file, or the directory of them (default: golden/baseline/)");
  cmd->add_flag("--accept-failures", o->accept_failures,
                "write the baseline even though functions fail or are flaky (a driver with known bugs; the gate "
                "still fails while they do)");
  add_run_options(cmd, o->run);
  return {cmd, [o] { return baseline_update_command(*o); }};
}

}  // namespace sc::tool
