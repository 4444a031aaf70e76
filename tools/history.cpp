// shaderconf history import | list: the run history (harness/report/history.h).
#include <cstdio>

#include "harness/core/error.h"
#include "harness/report/dashboard.h"
#include "harness/report/history.h"
#include "harness/report/schema.h"
#include "tools/commands.h"

namespace sc::tool {

namespace {

// `import` creates the history; `list` reads an existing one only (a mistyped path is an
// error, not a new empty database).
History open_history(const std::string& option, History::Mode mode) {
  const auto path = history_path(option, default_history());
  if (path.empty()) no_history_named();
  return History(path, mode);
}

}  // namespace

std::vector<Command> add_history_commands(CLI::App& app) {
  struct Opts {
    std::string history, branch, renders;
    std::vector<std::string> files;
  };
  auto o = std::make_shared<Opts>();
  auto* hist = app.add_subcommand("history", "the run history (SQLite: --history or SHADERCONF_HISTORY)");
  hist->require_subcommand(1);
  hist->add_option("--history", o->history, "history database (default: SHADERCONF_HISTORY)")
      ->check(non_empty());
  auto* imp = hist->add_subcommand("import", "record results files from other machines");
  imp->add_option("files", o->files, "results files")->required();
  imp->add_option("--branch", o->branch,
                  "the branch to record them under (default: the CI's, GITHUB_HEAD_REF/GITHUB_REF_NAME or "
                  "CI_MERGE_REQUEST_SOURCE_BRANCH_NAME/CI_COMMIT_REF_NAME, else each file's git branch)")
      ->check(non_empty());
  imp->add_option("--renders", o->renders,
                  "the run's renders of the golden images (shaderconf-golden --output DIR), kept with it: the dashboard "
                  "shows a failing function's heatmap as this run drew it (one results file)")
      ->check(CLI::ExistingDirectory);
  auto* list = hist->add_subcommand("list", "the recorded runs");
  std::vector<Command> out;
  out.push_back({imp, [o]() -> int {
                   // Every file is read and checked before any is recorded: one bad file of
                   // several leaves the history as it was.
                   std::vector<nlohmann::json> docs;
                   for (const auto& f : o->files) docs.push_back(read_results_file(f));
                   if (!o->renders.empty() && o->files.size() != 1)
                     throw Error("history import --renders: name one results file, the run the renders are of");
                   const std::vector<HistoryImage> renders =
                       o->renders.empty() ? std::vector<HistoryImage>{} : golden_renders(o->renders);
                   History h = open_history(o->history, History::Mode::create);
                   const RunOrigin origin = run_origin(o->branch);
                   for (size_t i = 0; i < o->files.size(); ++i) {
                     const std::string& f = o->files[i];
                     const auto rec = h.record(docs[i], f, origin);
                     std::printf("%s: %s run %lld\n", f.c_str(), rec.duplicate ? "already recorded as" : "recorded as",
                                 (long long)rec.run_id);
                     if (!renders.empty()) {
                       h.record_images(rec.run_id, renders);
                       std::printf("%s: %zu rendered images\n", o->renders.c_str(), renders.size());
                     }
                   }
                   return 0;
                 }});
  out.push_back({list, [o]() -> int {
                   History h = open_history(o->history, History::Mode::read_only);
                   std::printf("%-5s %-21s %-12s %-16s %-16s %-36s %s\n", "run", "created", "commit", "branch", "driver",
                               "driver version", "source");
                   for (const auto& r : h.runs()) {
                     // A pull request's run: its branch with the request, "feature (!12)".
                     const std::string branch = r.branch + (r.change_request.empty() ? "" : " (!" + r.change_request + ")");
                     std::printf("%-5lld %-21s %-12s %-16s %-16s %-36s %s\n", (long long)r.id, r.created.c_str(),
                                 (r.commit.substr(0, 10) + (r.dirty ? "+" : "")).c_str(), branch.c_str(),
                                 r.driver_key.c_str(), r.driver_info.c_str(), r.source.c_str());
                   }
                   return 0;
                 }});
  return out;
}

}  // namespace sc::tool
