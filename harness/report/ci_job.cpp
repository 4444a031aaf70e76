#include "harness/report/ci_job.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>

#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/junit.h"

namespace sc {

namespace fs = std::filesystem;
using nlohmann::json;

CiOutputs ci_outputs(const fs::path& dir, const fs::path& history) {
  CiOutputs o;
  o.dir = dir;
  o.comment = dir / "comment.md";
  o.junit = dir / "junit.xml";
  o.results = dir / "results.json";
  o.dashboard = dir / "dashboard";
  o.job = dir / "ci.json";
  o.history = history.empty() ? dir / "history.sqlite" : history;
  return o;
}

namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool git_knows_commit(const fs::path& dir, const std::string& rev) {
  const std::string cmd = "git -C " + quoted(dir.string()) + " rev-parse --verify --quiet " + quoted(rev + "^{commit}") +
                          " >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace

std::string ci_since(const std::string& option, const CiEnvironment& ci, const fs::path& library_root) {
  if (!option.empty()) return option;
  if (!ci.in_change_request()) return {};
  // actions/checkout and GitLab's clone leave the target as a remote-tracking branch only.
  for (const auto& rev : {"origin/" + ci.base_branch, ci.base_branch})
    if (git_knows_commit(library_root, rev)) return rev;
  throw Error("the " + std::string(ci.provider == "gitlab" ? "merge" : "pull") + " request targets " + ci.base_branch +
              ", which git does not know in " + library_root.string() + ": fetch it (actions/checkout with fetch-depth: 0; " +
              "GitLab: GIT_DEPTH: 0 and `git fetch origin " + ci.base_branch + "`), or give --since REV");
}

BaselineChange baseline_changes(const json& before, const json& after, const std::string& file) {
  BaselineChange c;
  const json none = json::object();
  const json& was = before.is_object() && before.contains("functions") ? before["functions"] : none;
  const json& now = after.is_object() && after.contains("functions") ? after["functions"] : none;
  std::set<std::string> ids;
  for (const auto& [id, _] : was.items()) ids.insert(id);
  for (const auto& [id, _] : now.items()) ids.insert(id);
  auto field = [](const json& doc, const char* key) { return doc.is_object() && doc.contains(key) ? doc[key] : json(); };
  std::string every;
  if (before.is_null())
    every = file + ": a new baseline: all of its functions";
  else if (field(before, "slack") != field(after, "slack"))
    every = file + ": its slack changed: all of its functions";
  else if (field(before, "driver") != field(after, "driver"))
    every = file + ": its driver changed: all of its functions";
  if (!every.empty()) {
    c.ids.assign(ids.begin(), ids.end());
    c.reasons.push_back(every);
    return c;
  }
  for (const auto& id : ids) {
    const bool in_was = was.contains(id), in_now = now.contains(id);
    if (in_was && in_now && was[id] == now[id]) continue;
    c.ids.push_back(id);
    c.reasons.push_back(file + ": " + id + (!in_was ? " added" : !in_now ? " removed" : " changed"));
  }
  return c;
}

namespace {

// A baseline document, null where the file is not there; one that is not JSON is left for the
// gate to refuse (it reads the baseline strictly), and counts as changed here.
json read_or_null(const fs::path& p, bool* unreadable) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return nullptr;
  std::ifstream in(p);
  json doc = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) {
    *unreadable = true;
    return nullptr;
  }
  return doc;
}

std::vector<fs::path> baseline_files(const fs::path& at) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (at.extension() == ".json") {
    if (fs::is_regular_file(at, ec)) out.push_back(at);
    return out;
  }
  if (!fs::is_directory(at, ec)) return out;
  for (const auto& e : fs::directory_iterator(at, ec))
    if (e.path().extension() == ".json" && e.is_regular_file(ec)) out.push_back(e.path());
  return out;
}

}  // namespace

BaselineChange baseline_changes_since(const fs::path& baseline, const fs::path& library_root, const fs::path& old_library_root) {
  BaselineChange all;
  const fs::path rel = fs::weakly_canonical(baseline).lexically_relative(fs::weakly_canonical(library_root));
  const fs::path old = (old_library_root / rel).lexically_normal();
  std::set<std::string> names;
  const bool one_file = baseline.extension() == ".json";
  for (const auto& p : baseline_files(baseline)) names.insert(p.filename().string());
  for (const auto& p : baseline_files(old)) names.insert(p.filename().string());
  std::set<std::string> seen;
  for (const auto& name : names) {
    bool unreadable = false;
    const fs::path now_path = one_file ? baseline : baseline / name, old_path = one_file ? old : old / name;
    const json now = read_or_null(now_path, &unreadable), was = read_or_null(old_path, &unreadable);
    if (unreadable) {
      all.reasons.push_back(now_path.filename().string() + ": not JSON on one side (the gate reads it)");
      continue;
    }
    if (now.is_null() && was.is_null()) continue;
    const BaselineChange c = baseline_changes(was, now, (one_file ? baseline : baseline / name).generic_string());
    for (const auto& id : c.ids)
      if (seen.insert(id).second) all.ids.push_back(id);
    all.reasons.insert(all.reasons.end(), c.reasons.begin(), c.reasons.end());
  }
  return all;
}

void stamp_ci_origin(json& results, const CiEnvironment& ci) {
  if (ci.branch.empty() || !results.is_object()) return;
  json& git = results["git"];
  if (!git.is_object()) git = json::object();
  const std::string branch = git.value("branch", std::string());
  if (branch.empty() || branch == "HEAD") git["branch"] = ci.branch;
}

json ci_job_record(const CiEnvironment& ci, const std::string& since, const CiOutputs& out, int exit_code, size_t worse,
                   bool nothing_affected, const std::vector<std::string>& affected, const std::string& dashboard_url) {
  auto name = [&](const fs::path& p) { return p.lexically_relative(out.dir).generic_string(); };
  return {
      {"format", "shaderconf-ci-job"},
      {"version", 1},
      {"verdict", exit_code == 0 ? "pass" : exit_code == 1 ? "fail" : "error"},
      {"exit_code", exit_code},
      {"worse", worse},
      {"nothing_affected", nothing_affected},
      {"since", since},
      {"affected", affected},
      {"ci",
       {{"provider", ci.provider},
        {"event", ci.event},
        {"base_branch", ci.base_branch},
        {"head_sha", ci.head_sha},
        {"branch", ci.branch},
        {"change_request", ci.change_request},
        {"fork", ci.fork},
        {"run_url", ci.run_url}}},
      {"dashboard_url", dashboard_url},
      {"outputs",
       {{"comment", name(out.comment)},
        {"junit", name(out.junit)},
        {"results", name(out.results)},
        {"dashboard", name(out.dashboard / "index.html")}}},
  };
}

std::string ci_error_markdown(const std::string& message) {
  return "### shaderconf ci could not judge this change\n\n" + md_escape(message) +
         "\n\nNo function was gated: the job's log has the details.\n";
}

std::string ci_error_junit(const std::string& message, const std::string& timestamp) {
  JUnitCase c;
  c.classname = "shaderconf";
  c.name = "ci";
  c.outcome = "error";
  c.message = message;
  c.details = message;
  return junit_xml("shaderconf ci", {c}, timestamp);
}

}  // namespace sc
