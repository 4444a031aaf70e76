// shaderconf gate | baseline update | affected | drivers: the pull-request gate
// (harness/gate.h), its baselines under golden/baseline/, the selection of the functions a
// change affects (harness/affected.h), and results of several drivers side by side
// (harness/drivers.h).
#include <algorithm>
#include <cstdio>
#include <fstream>

#include "harness/affected.h"
#include "harness/compiler.h"
#include "harness/drivers.h"
#include "harness/error.h"
#include "harness/gate.h"
#include "harness/registry.h"
#include "harness/results.h"
#include "harness/schema.h"
#include "tools/commands.h"

namespace sc::tool {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The baseline of the results' driver. Its name comes from the results file, so it is
// checked to be a plain file name in the baseline directory: driver_key() gives only
// [A-Za-z0-9_]+, and this refuses anything else (a "../../escaped" driver_id would otherwise
// have written outside it). A --baseline FILE.json is the user's choice and used as given.
fs::path baseline_file(const std::string& option, const json& results) {
  fs::path p = option.empty() ? source_dir() / "golden" / "baseline" : fs::path(option);
  if (p.extension() == ".json") return p;
  const std::string key = driver_key(results);
  const fs::path name = key + ".json";
  if (key.empty() || key.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") !=
                         std::string::npos || name.has_parent_path() || name != name.filename())
    throw Error("driver key " + json(key).dump(-1, ' ', false, json::error_handler_t::replace) + " cannot name a file in the baseline directory " + p.string());
  return p / name;
}

// The functions affected by `paths` or by the changes since `since`, printed with the reasons.
Affected affected_of(const std::string& since, const std::vector<std::string>& paths, const std::string& library_root,
                     const std::vector<std::string>& include_dirs, bool print_reasons) {
  const Compiler compiler(library_root, {}, as_paths(include_dirs));
  std::vector<ChangedPath> changed =
      since.empty() ? classify_paths(paths, compiler.library_root()) : changed_since(since, compiler.library_root());
  std::vector<const FunctionUnderTest*> all;
  for (const auto& f : Registry::global().functions()) all.push_back(&f);
  Affected a = affected_by(include_graph(compiler, all), changed);
  if (print_reasons) {
    std::printf("changed%s (%zu paths, library %s):\n", since.empty() ? "" : (" since " + since).c_str(), changed.size(),
                compiler.library_root().c_str());
    for (const auto& r : a.reasons) std::printf("  %s\n", r.c_str());
  }
  return a;
}

// Results: the given file, or a fresh run (which prints its table and records its history).
int results_of(const std::vector<std::string>& files, RunOptions& run, json* doc) {
  if (!files.empty()) {
    *doc = read_results_file(files.front());
    return 0;
  }
  const int rc = run_suite(run, doc);
  return rc == 2 ? 2 : 0;  // a failing function is the gate's to judge; a usage error is not
}

}  // namespace

std::vector<Command> add_gate_commands(CLI::App& app) {
  std::vector<Command> out;

  // gate
  {
    struct Opts {
      RunOptions run;
      std::vector<std::string> files;
      // No default URL: a relative one breaks in a comment on a code host (GateReport::markdown).
      std::string baseline, markdown, dashboard_url, since;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand(
        "gate", "compare a results file (or a fresh run) against the baseline of its driver; non-zero when worse");
    cmd->add_option("results", o->files,
                    "results file; a second one of the same commit is checked for flakes; none: run the suite now")
        ->expected(0, 2);
    cmd->add_option("--baseline", o->baseline, "baseline file, or the directory of them (default: golden/baseline/)");
    cmd->add_option("--markdown", o->markdown,
                    "also write a pull-request comment (Markdown): what got worse first, with worst inputs")
        ->check(non_empty());
    cmd->add_option("--dashboard-url", o->dashboard_url,
                    "where CI publishes the dashboard (index.html), for the Markdown's links to its panels (default: "
                    "none, and the comment says so)")
        ->check(non_empty());
    cmd->add_option("--since", o->since, "only the functions whose kernels include a file changed since this git revision");
    cmd->add_option("--output,-o", o->run.output, "results file of the fresh run (JSON)")->check(non_empty());
    add_run_options(cmd, o->run);
    out.push_back({cmd, [o]() -> int {
                     if (!o->since.empty()) {
                       const Affected a = affected_of(o->since, {}, o->run.library_root, o->run.include_dirs, true);
                       std::printf("affected: %s\n\n", a.ids.empty() ? "(none)" : a.filter().c_str());
                       if (a.ids.empty()) {
                         std::printf("gate: no function under test is affected since %s: nothing to gate\n", o->since.c_str());
                         return 0;
                       }
                       o->run.only = true;
                       o->run.only_ids = a.ids;
                     }
                     json results;
                     if (const int rc = results_of(o->files, o->run, &results); rc != 0) return rc;
                     if (!o->files.empty() && o->run.only) {
                       // A given file, restricted to the affected functions.
                       json kept = json::array(), ids = json::array();
                       for (const auto& f : results["functions"])
                         if (std::find(o->run.only_ids.begin(), o->run.only_ids.end(), f.value("id", "")) !=
                             o->run.only_ids.end())
                           kept.push_back(f);
                       for (const auto& id : o->run.only_ids) ids.push_back(id);
                       results["functions"] = kept;
                       results["selection"] = {{"functions", ids}};
                     }
                     const fs::path bpath = baseline_file(o->baseline, results);
                     if (!fs::exists(bpath))
                       throw Error("no baseline for driver " + driver_key(results) + " at " + bpath.string() +
                                   "; create it with `shaderconf baseline update` (and commit it)");
                     const std::string rpath = o->files.empty() ? "the fresh run" : o->files.front();
                     GateReport rep = gate(read_baseline_file(bpath), results, bpath.string(), rpath);
                     if (o->files.size() == 2) {
                       const auto fl = flakes(results, read_results_file(o->files[1]), rpath, o->files[1]);
                       rep.changes.insert(rep.changes.begin(), fl.begin(), fl.end());
                     }
                     std::printf("\n%s", rep.table().c_str());
                     if (!o->markdown.empty()) {
                       write_file_atomically(o->markdown, rep.markdown(o->dashboard_url));
                       std::printf("markdown: %s\n", o->markdown.c_str());
                     }
                     return rep.failed() ? 1 : 0;
                   }});
  }

  // baseline update
  {
    struct Opts {
      RunOptions run;
      std::vector<std::string> files;
      std::string baseline;
      bool accept_failures = false;
    };
    auto o = std::make_shared<Opts>();
    auto* base = app.add_subcommand("baseline", "the committed per-driver baselines (golden/baseline/)");
    base->require_subcommand(1);
    auto* cmd = base->add_subcommand("update", "replace the baseline of a driver with a results file (or a fresh run); prints what changes");
    cmd->add_option("results", o->files, "results file; none: run the suite now")->expected(0, 1);
    cmd->add_option("--baseline", o->baseline, "baseline file, or the directory of them (default: golden/baseline/)");
    cmd->add_flag("--accept-failures", o->accept_failures,
                  "write the baseline even though functions fail or are flaky (a driver with known bugs; the gate "
                  "still fails while they do)");
    add_run_options(cmd, o->run);
    out.push_back({cmd, [o]() -> int {
                     json results;
                     if (const int rc = results_of(o->files, o->run, &results); rc != 0) return rc;
                     std::vector<std::string> bad;
                     for (const auto& f : results.value("functions", json::array()))
                       if (f.value("verdict", "") != "pass" || f.value("flaky", false)) bad.push_back(f.value("id", ""));
                     if (!bad.empty() && !o->accept_failures) {
                       std::string list;
                       for (const auto& id : bad) list += " " + id;
                       throw Error("not updating the baseline: these functions do not pass:" + list +
                                   " (--accept-failures records them as they are)");
                     }
                     const fs::path bpath = baseline_file(o->baseline, results);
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
                   }});
  }

  // affected
  {
    struct Opts {
      std::vector<std::string> paths, include_dirs;
      std::string since, library_root, print = "all";
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand("affected", "the functions and tests whose kernels include changed files");
    cmd->add_option("paths", o->paths, "changed files (library-relative, or paths in the checkout)");
    cmd->add_option("--since", o->since, "the files changed since this git revision (and in the working tree)");
    cmd->add_option("--library-root", o->library_root, "library checkout (default: this checkout's glsl/)")
        ->check(non_empty());
    add_include_dir_option(cmd, o->include_dirs);
    cmd->add_option("--print", o->print, "all, or only one of: functions, filter, regex, labels (for scripts)")
        ->check(CLI::IsMember({"all", "functions", "filter", "regex", "labels"}));
    out.push_back({cmd, [o]() -> int {
                     if (o->paths.empty() == o->since.empty())
                       throw Error("affected: give either changed paths or --since REV");
                     const Affected a = affected_of(o->since, o->paths, o->library_root, o->include_dirs, o->print == "all");
                     if (o->print == "functions") {
                       for (const auto& id : a.ids) std::printf("%s\n", id.c_str());
                     } else if (o->print == "filter") {
                       std::printf("%s\n", a.filter().c_str());
                     } else if (o->print == "regex") {
                       std::printf("%s\n", a.ctest_regex().c_str());
                     } else if (o->print == "labels") {
                       std::printf("%s\n", a.label_regex().c_str());
                     } else {
                       std::string fns;
                       for (const auto& id : a.ids) fns += " " + id;
                       std::printf("functions:%s\n", a.ids.empty() ? " (none)" : fns.c_str());
                       if (a.all) std::printf("  (all: the harness changed)\n");
                       if (!a.ids.empty()) {
                         std::printf("shaderconf run --filter '%s'\n", a.filter().c_str());
                         std::printf("ctest -R '%s'\n", a.ctest_regex().c_str());
                         std::printf("ctest -L '%s'\n", a.label_regex().c_str());
                       }
                     }
                     return 0;
                   }});
  }
  {
    auto files = std::make_shared<std::vector<std::string>>();
    auto* cmd = app.add_subcommand("drivers", "results files of several drivers side by side (Markdown): max, p99.9, allowed set used");
    cmd->add_option("files", *files, "results files (default: the committed golden/results/*.json, one per driver)");
    out.push_back({cmd, [files]() -> int {
                     std::vector<std::string> paths = *files;
                     if (paths.empty())
                       for (const auto& e : fs::directory_iterator(source_dir() / "golden" / "results"))
                         if (e.path().extension() == ".json") paths.push_back(e.path().string());
                     std::sort(paths.begin(), paths.end());
                     std::vector<json> docs;
                     for (const auto& p : paths) docs.push_back(read_results_file(p));
                     std::printf("%s", driver_table_markdown(docs).c_str());
                     return 0;
                   }});
  }
  return out;
}

}  // namespace sc::tool
