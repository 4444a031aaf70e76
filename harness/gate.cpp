#include "harness/gate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "harness/dashboard.h"
#include "harness/error.h"

namespace sc {

namespace {

using nlohmann::json;

void require_results(const json& doc) {
  if (!doc.is_object() || doc.value("format", "") != "shaderconf-results")
    throw Error("not a shaderconf results file (\"format\" is not \"shaderconf-results\")");
  if (!doc.contains("functions") || !doc["functions"].is_array())
    throw Error("results file without a \"functions\" array");
}

void require_baseline(const json& doc) {
  if (!doc.is_object() || doc.value("format", "") != "shaderconf-baseline")
    throw Error("not a shaderconf baseline (\"format\" is not \"shaderconf-baseline\")");
  if (!doc.contains("functions") || !doc["functions"].is_object())
    throw Error("baseline without a \"functions\" object");
}

uint64_t u64(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<uint64_t>() : 0;
}
uint64_t stat(const json& f, const char* key) {
  const auto it = f.find("stats");
  return it != f.end() ? u64(*it, key) : 0;
}
std::string verdict_of(const json& f) { return f.value("verdict", "missing"); }

// A record's verdict, with a flaky repeat counted as not passing.
bool passes(const json& f) { return verdict_of(f) == "pass" && !f.value("flaky", false); }

std::string num(uint64_t x) { return std::to_string(x); }
std::string signed_diff(uint64_t before, uint64_t after) {
  return after >= before ? "+" + num(after - before) : "-" + num(before - after);
}

std::string pad(const std::string& s, size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }

std::string md_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|' || c == '*' || c == '_' || c == '`' || c == '[' || c == ']' || c == '<' || c == '>')
      out += '\\';
    out += c;
  }
  return out;
}

// The per-function record of the baseline: the results record without inputs, timings and
// machine paths.
json baseline_record(const json& f) {
  json r = json::object();
  for (const char* k : {"function", "id", "file", "samples", "values", "stats", "histogram", "allowed",
                        "failed", "failed_nonfinite", "verdict", "spec_verdict"})
    if (f.contains(k)) r[k] = f[k];
  if (f.contains("strict") && f["strict"].is_object())
    for (const char* k : {"verdict", "failed", "values"})
      if (f["strict"].contains(k)) r["strict"][k] = f["strict"][k];
  if (f.value("flaky", false)) r["flaky"] = true;
  return r;
}

// Why a verdict is what it is: the spec judge's count, the strict judge's where it ran.
std::string verdict_note(const json& a) {
  if (verdict_of(a) == "error") return "error: " + a.value("error", std::string());
  std::string s = num(u64(a, "failed")) + " of " + num(u64(a, "values")) + " values outside the allowed set";
  if (a.contains("strict") && a["strict"].is_object() && a["strict"].value("verdict", "") == "fail")
    s += "; strict judge: " + num(u64(a["strict"], "failed")) + " of " + num(u64(a["strict"], "values")) +
         " values differ from the formula evaluated as written";
  return s;
}

}  // namespace

uint64_t GateSlack::allowed_growth(uint64_t baseline) const {
  return uint64_t(std::ceil(double(baseline) * relative));
}

std::string GateSlack::describe() const {
  std::ostringstream s;
  s << "ceil(baseline x " << relative << ") ULP";
  if (relative > 0 && std::fabs(1 / relative - std::round(1 / relative)) < 1e-9)
    s << " (1/" << std::llround(1 / relative) << " of the baseline)";
  return s.str();
}

std::string driver_key(const json& results) {
  const json d = results.value("driver", json::object());
  const std::string id = d.value("driver_id", "");
  if (!id.empty() && id != "OTHER") return id;
  std::string name = "OTHER_" + d.value("driver_name", "unknown");
  for (char& c : name)
    if (!std::isalnum((unsigned char)c) && c != '_') c = '_';
  return name;
}

bool has_selection(const json& results) {
  return results.contains("selection") && results["selection"].contains("functions");
}

std::vector<std::string> selected_ids(const json& results) {
  std::vector<std::string> ids;
  if (results.contains("selection") && results["selection"].contains("functions")) {
    for (const auto& id : results["selection"]["functions"]) ids.push_back(id.get<std::string>());
    return ids;
  }
  for (const auto& f : results.value("functions", json::array())) ids.push_back(f.value("id", ""));
  return ids;
}

json make_baseline(const json& results, const json& previous) {
  require_results(results);
  json fns = json::object();
  std::set<std::string> selected;
  for (const auto& id : selected_ids(results)) selected.insert(id);
  if (previous.is_object() && previous.contains("functions") && has_selection(results)) {
    // Keep what this run did not select; a selected function that is missing from the run
    // is dropped (it disappeared, and the update says so). A run that records no selection
    // ran everything.
    for (const auto& [id, rec] : previous["functions"].items())
      if (!selected.count(id)) fns[id] = rec;
  }
  for (const auto& f : results["functions"]) fns[f.value("id", "")] = baseline_record(f);
  json slack = {{"relative", kDefaultRelativeSlack},
                {"why", "the grid is deterministic, so run-to-run noise is zero; the slack is the "
                        "resolution of p99.9 above 4096 ULP (1/64-octave buckets)"}};
  if (previous.is_object() && previous.contains("slack")) slack = previous["slack"];
  json from = {{"created", results.value("created", "")}, {"glslang", results.value("glslang", "")}};
  if (results.contains("git")) from["git"] = results["git"];
  return {{"format", "shaderconf-baseline"},
          {"version", kBaselineVersion},
          {"driver", results.value("driver", json::object())},
          {"from_results", from},
          {"slack", slack},
          {"functions", fns}};
}

std::vector<std::string> describe_baseline_update(const json& previous, const json& next) {
  std::vector<std::string> lines;
  const json none = json::object();
  const json& before = previous.is_object() && previous.contains("functions") ? previous["functions"] : none;
  const json& after = next["functions"];
  for (const auto& [id, b] : before.items())
    if (!after.contains(id)) lines.push_back(id + ": removed from the baseline");
  for (const auto& [id, a] : after.items()) {
    if (!before.contains(id)) {
      lines.push_back(id + ": added (" + verdict_of(a) + ", " + num(u64(a, "samples")) + " samples, max " +
                      num(stat(a, "max_ulp")) + " ULP, p99.9 " + num(stat(a, "p999_ulp")) + " ULP)");
      continue;
    }
    const json& b = before[id];
    std::vector<std::string> parts;
    if (verdict_of(a) != verdict_of(b)) parts.push_back("verdict " + verdict_of(b) + " -> " + verdict_of(a));
    auto field = [&](const char* label, uint64_t x, uint64_t y) {
      if (x != y) parts.push_back(std::string(label) + " " + num(x) + " -> " + num(y));
    };
    field("samples", u64(b, "samples"), u64(a, "samples"));
    field("max ULP", stat(b, "max_ulp"), stat(a, "max_ulp"));
    field("p99.9 ULP", stat(b, "p999_ulp"), stat(a, "p999_ulp"));
    field("non-finite", stat(b, "nonfinite"), stat(a, "nonfinite"));
    if (parts.empty() && a != b) parts.push_back("histogram or allowed-set statistics");
    if (parts.empty()) continue;
    std::string line = id + ": ";
    for (size_t i = 0; i < parts.size(); ++i) line += (i ? ", " : "") + parts[i];
    lines.push_back(line);
  }
  return lines;
}

GateReport gate(const json& baseline, const json& results, const std::string& baseline_path) {
  require_baseline(baseline);
  require_results(results);
  GateReport rep;
  const json drv = results.value("driver", json::object());
  rep.driver = drv.value("driver_name", "") + " " + drv.value("driver_info", "");
  rep.driver_key = driver_key(results);
  rep.baseline_path = baseline_path;
  if (baseline.contains("slack")) rep.slack.relative = baseline["slack"].value("relative", kDefaultRelativeSlack);
  const json bdrv = baseline.value("driver", json::object());
  if (driver_key(json{{"driver", bdrv}}) != rep.driver_key)
    rep.notes.push_back("the baseline is of driver " + driver_key(json{{"driver", bdrv}}) + ", the results of " +
                        rep.driver_key);
  else if (bdrv.value("driver_info", "") != drv.value("driver_info", ""))
    rep.notes.push_back("driver version differs: baseline " + bdrv.value("driver_info", "?") + ", results " +
                        drv.value("driver_info", "?") + " (update the baseline if the change is the driver's)");

  std::map<std::string, const json*> now;
  for (const auto& f : results["functions"]) now[f.value("id", "")] = &f;
  std::set<std::string> selected;
  for (const auto& id : selected_ids(results)) selected.insert(id);

  std::vector<GateChange> worse, better;
  for (const auto& [id, b] : baseline["functions"].items()) {
    const std::string file = b.value("file", "");
    if (has_selection(results) && !selected.count(id)) {
      rep.not_run.push_back(id);
      continue;
    }
    const auto it = now.find(id);
    if (it == now.end()) {
      worse.push_back({id, file, "function", verdict_of(b), "missing", "in the baseline and selected, but not in the results", true});
      continue;
    }
    const json& a = *it->second;
    rep.compared.push_back(id);
    const bool was_pass = passes(b), is_pass = passes(a);
    if (a.value("flaky", false)) {
      std::string vs;
      for (const auto& v : a.value("repeat_verdicts", json::array())) vs += (vs.empty() ? "" : ", ") + v.get<std::string>();
      worse.push_back({id, file, "flaky", verdict_of(b), verdict_of(a), "verdicts of identical runs differ: " + vs, true});
    } else if (was_pass && !is_pass) {
      worse.push_back({id, file, "verdict", verdict_of(b), verdict_of(a), verdict_note(a), true});
    } else if (!was_pass && is_pass) {
      better.push_back({id, file, "verdict", verdict_of(b), verdict_of(a), "", false});
    }
    const uint64_t bs = u64(b, "samples"), as = u64(a, "samples");
    if (as < bs) worse.push_back({id, file, "samples", num(bs), num(as), signed_diff(bs, as) + " input points", true});
    else if (as > bs) better.push_back({id, file, "samples", num(bs), num(as), signed_diff(bs, as) + " input points", false});
    const uint64_t bn = stat(b, "nonfinite"), an = stat(a, "nonfinite");
    if (an > bn) worse.push_back({id, file, "non-finite", num(bn), num(an), signed_diff(bn, an) + " values", true});
    else if (an < bn) better.push_back({id, file, "non-finite", num(bn), num(an), signed_diff(bn, an) + " values", false});
    for (const auto& [key, label] : {std::pair{"max_ulp", "max ULP"}, std::pair{"p999_ulp", "p99.9 ULP"}}) {
      const uint64_t x = stat(b, key), y = stat(a, key), slack = rep.slack.allowed_growth(x);
      if (y > x + slack)
        worse.push_back({id, file, label, num(x), num(y), signed_diff(x, y) + " ULP, slack " + num(slack), true});
      else if (y < x)
        better.push_back({id, file, label, num(x), num(y), signed_diff(x, y) + " ULP", false});
    }
  }
  for (const auto& [id, a] : now)
    if (!baseline["functions"].contains(id)) rep.added.push_back(id);
  rep.changes = std::move(worse);
  rep.changes.insert(rep.changes.end(), better.begin(), better.end());
  return rep;
}

std::vector<GateChange> flakes(const json& first, const json& second) {
  require_results(first);
  require_results(second);
  std::map<std::string, const json*> other;
  for (const auto& f : second["functions"]) other[f.value("id", "")] = &f;
  std::vector<GateChange> out;
  for (const auto& a : first["functions"]) {
    const std::string id = a.value("id", ""), file = a.value("file", "");
    const auto it = other.find(id);
    if (it == other.end()) continue;  // not run twice: nothing to say about its stability
    const json& b = *it->second;
    if (verdict_of(a) != verdict_of(b)) {
      out.push_back({id, file, "flaky", verdict_of(a), verdict_of(b), "the verdict differs between two runs of one commit", true});
      continue;
    }
    for (const auto& [key, label] : {std::pair{"max_ulp", "max ULP"}, std::pair{"p999_ulp", "p99.9 ULP"},
                                     std::pair{"nonfinite", "non-finite"}})
      if (stat(a, key) != stat(b, key))
        out.push_back({id, file, "flaky", std::string(label) + " " + num(stat(a, key)),
                       std::string(label) + " " + num(stat(b, key)),
                       "statistics of a deterministic grid differ between two runs of one commit", true});
  }
  return out;
}

json merge_repeats(const std::vector<json>& records) {
  if (records.empty()) throw Error("merge_repeats: no records");
  // Worst first: error, then fail, then pass; among equals the larger max error.
  auto rank = [](const json& r) {
    const std::string v = verdict_of(r);
    return v == "pass" ? 0 : v == "fail" ? 1 : 2;
  };
  const json* worst = &records[0];
  json verdicts = json::array();
  std::set<std::string> distinct;
  for (const auto& r : records) {
    verdicts.push_back(verdict_of(r));
    distinct.insert(verdict_of(r));
    if (rank(r) > rank(*worst) || (rank(r) == rank(*worst) && stat(r, "max_ulp") > stat(*worst, "max_ulp")))
      worst = &r;
  }
  json out = *worst;
  out["repeat_verdicts"] = verdicts;
  out["flaky"] = distinct.size() > 1;
  return out;
}

size_t GateReport::worse() const {
  return size_t(std::count_if(changes.begin(), changes.end(), [](const GateChange& c) { return c.worse; }));
}
size_t GateReport::better() const { return changes.size() - worse(); }

std::string GateReport::table() const {
  std::ostringstream s;
  s << "gate: " << driver << " (" << driver_key << ") against " << (baseline_path.empty() ? "the baseline" : baseline_path)
    << "\n      slack on max and p99.9: " << slack.describe() << "\n";
  for (const auto& n : notes) s << "note: " << n << "\n";
  size_t wid = 8, wfile = 4, wwhat = 4, wb = 8, wa = 3;
  for (const auto& c : changes) {
    wid = std::max(wid, c.id.size());
    wfile = std::max(wfile, c.file.size());
    wwhat = std::max(wwhat, c.what.size());
    wb = std::max(wb, c.before.size());
    wa = std::max(wa, c.after.size());
  }
  for (const bool want_worse : {true, false}) {
    const size_t n = want_worse ? worse() : better();
    if (n == 0) continue;
    s << "\n" << (want_worse ? "WORSE" : "better") << " (" << n << "):\n  " << pad("function", wid) << "  "
      << pad("file", wfile) << "  " << pad("what", wwhat) << "  " << pad("baseline", wb) << "  " << pad("now", wa)
      << "  change\n";
    for (const auto& c : changes)
      if (c.worse == want_worse)
        s << "  " << pad(c.id, wid) << "  " << pad(c.file, wfile) << "  " << pad(c.what, wwhat) << "  "
          << pad(c.before, wb) << "  " << pad(c.after, wa) << "  " << c.note << "\n";
  }
  if (!added.empty()) {
    s << "\nnew, not in the baseline (`shaderconf baseline update` adds them):";
    for (const auto& id : added) s << " " << id;
    s << "\n";
  }
  if (!not_run.empty()) {
    s << "\nnot run (outside this run's selection):";
    for (const auto& id : not_run) s << " " << id;
    s << "\n";
  }
  s << "\n" << compared.size() << " functions compared, " << worse() << " worse, " << better() << " better: "
    << (failed() ? "GATE FAILED" : "gate passed") << "\n";
  return s.str();
}

std::string GateReport::markdown(const std::string& dashboard_url) const {
  std::ostringstream s;
  s << "### shaderconf gate " << (failed() ? "failed" : "passed") << " on " << md_escape(driver) << " (`" << driver_key
    << "`)\n\n"
    << compared.size() << " functions compared against `" << (baseline_path.empty() ? "baseline" : baseline_path)
    << "`: **" << worse() << " worse**, " << better() << " better. Slack on max and p99.9: " << md_escape(slack.describe())
    << ".\n\n";
  for (const auto& n : notes) s << "> " << md_escape(n) << "\n\n";
  if (!changes.empty()) {
    s << "| | function | file | what | baseline | now | change |\n|---|---|---|---|---|---|---|\n";
    for (const auto& c : changes)
      s << "| " << (c.worse ? "**worse**" : "better") << " | [" << md_escape(c.id) << "](" << dashboard_url << "#"
        << dashboard_anchor(c.id) << ") | `" << c.file << "` | " << md_escape(c.what) << " | " << md_escape(c.before)
        << " | " << md_escape(c.after) << " | " << md_escape(c.note) << " |\n";
    s << "\n";
  }
  if (!added.empty()) {
    s << "New, not in the baseline:";
    for (const auto& id : added) s << " [" << md_escape(id) << "](" << dashboard_url << "#" << dashboard_anchor(id) << ")";
    s << "\n\n";
  }
  if (!not_run.empty()) {
    s << "Not run (outside this run's selection):";
    for (const auto& id : not_run) s << " " << md_escape(id);
    s << "\n";
  }
  return s.str();
}

}  // namespace sc
