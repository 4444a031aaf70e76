// The gate's computation: documents in, a GateReport out (its rendering: gate_render.cpp).
// Every document is read through the results model (harness/report/results_model.h), which
// validates it first.
#include "harness/report/gate.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "harness/compile/library_index.h"
#include "harness/core/error.h"
#include "harness/report/results_model.h"
#include "harness/report/schema.h"

namespace sc {

namespace {

using nlohmann::json;

std::string name_of(const std::string& path, const char* kind) { return path.empty() ? kind : path; }

std::string num(uint64_t x) { return std::to_string(x); }
std::string signed_diff(uint64_t before, uint64_t after) {
  return after >= before ? "+" + num(after - before) : "-" + num(before - after);
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, s < 10 ? "%.3g s" : "%.0f s", s);
  return buf;
}

// The statistics the gate and flakes hold to their earlier value, with their table labels.
struct StatRule {
  uint64_t RecordStats::*field;
  const char* label;
};
constexpr StatRule kUlpRules[] = {{&RecordStats::max_ulp, "max ULP"}, {&RecordStats::p999_ulp, "p99.9 ULP"}};
constexpr StatRule kFlakeRules[] = {
    {&RecordStats::max_ulp, "max ULP"}, {&RecordStats::p999_ulp, "p99.9 ULP"}, {&RecordStats::nonfinite, "non-finite"}};

// A library file as a reader of the repository names it (the JUnit's `file`).
std::string repository_path(const std::string& library_root, const std::string& file) {
  if (file.empty() || library_root.empty()) return file;
  return repository_relative(std::filesystem::path(library_root) / file, file);
}

// Every function a change names is one of the report's functions: a JUnit built from them
// alone had no testcase for an unknown name or an untested function, and showed a failing
// gate green. One that neither side records keeps the change's file, line and verdicts.
void name_every_changed_function(GateReport& rep) {
  for (const auto& c : rep.changes) {
    if (rep.functions.count(c.id)) continue;
    GateFunction& g = rep.functions[c.id];
    g.id = c.id;
    if (c.what == "untested") g.function = c.id;
    g.file = c.file;
    g.path = repository_path(rep.library_root, c.file);
    g.line = c.line;
    g.verdict_before = c.before;
    g.verdict_after = c.after;
  }
}

// Why a verdict is what it is: the spec judge's count, the strict judge's where it ran.
std::string verdict_note(const FunctionRecord& a) {
  if (a.verdict == Verdict::error) return "error: " + a.error;
  if (a.not_judged()) return std::string(to_string(a.verdict)) + ": " + a.error;
  // Which maths disagreed comes first: the code with its port (then the port's judge fails a
  // faithful driver too), the driver with the code's own rules, the driver with the port's.
  std::string s;
  const auto add = [&](const std::string& part) { s += (s.empty() ? "" : "; ") + part; };
  if (a.port && a.port->verdict == Verdict::fail)
    add("the code and its port compute different maths on " + num(a.port->failed) + " of " + num(a.port->values) +
        " values");
  if (a.derived && a.derived->verdict == Verdict::fail)
    add(num(a.derived->failed) + " of " + num(a.derived->values) +
        " values outside the sets derived from the code (the driver is outside the rules for this code)");
  if (a.spec_recorded || !a.derived || a.failed > 0)
    add(num(a.failed) + " of " + num(a.values) + " values outside the allowed set");
  if (a.strict && a.strict->verdict == Verdict::fail)
    add("strict judge: " + num(a.strict->failed) + " of " + num(a.strict->values) +
        " values differ from the formula evaluated as written");
  return s;
}

// One value of a record's worst list as the comment and the dashboard quote it: inputs and GPU
// value in hex as recorded, the reference in decimal, the allowed set where the list keeps one.
GateSample sample_from(const RecordedValue& w, const char* source) {
  GateSample g;
  g.source = source;
  g.inputs = w.inputs;
  g.gpu = w.gpu;
  if (w.reference) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", *w.reference);
    g.reference = buf;
  } else if (w.reference_recorded) {
    g.reference = "null";  // not finite: the writer has no JSON number for it
  }
  // largest_errors records no allowed set (Judgement::add_stat): its zeros would mislead.
  if (g.source != "largest_errors" && w.allowed.size() == 2) {
    g.allowed_lo = w.allowed[0];
    g.allowed_hi = w.allowed[1];
  }
  g.ulps_from_reference = w.ulps_from_reference;
  g.component = w.component;
  return g;
}

// The per-function record of the baseline: the results record without inputs, timings other
// than the dispatch and machine paths. The baseline's writer: it copies the record's keys.
json baseline_record(const json& f, const FunctionRecord& read) {
  json r = json::object();
  for (const char* k : {"function", "id", "file", "samples", "values", "stats", "histogram", "allowed",
                        "failed", "failed_nonfinite", "verdict", "spec_verdict"})
    if (f.contains(k)) r[k] = f[k];
  if (read.strict)
    for (const char* k : {"verdict", "failed", "values"})
      if (f["strict"].contains(k)) r["strict"][k] = f["strict"][k];
  if (read.derived) {
    const json& d = f["derived"];
    for (const char* k : {"verdict", "failed", "values"})
      if (d.contains(k)) r["derived"][k] = d[k];
    if (read.port)
      for (const char* k : {"verdict", "failed", "values"})
        if (d["port"].contains(k)) r["derived"]["port"][k] = d["port"][k];
  }
  if (f.contains("judged_by")) r["judged_by"] = f["judged_by"];
  if (read.flaky) r["flaky"] = true;
  if (read.dispatch_s) r["dispatch_s"] = *read.dispatch_s;
  return r;
}

// The baseline around its functions: the results' driver and origin, the previous baseline's
// stated slack where it has one.
json baseline_document(const json& results, const json& previous, json functions) {
  json slack = {{"relative", kDefaultRelativeSlack},
                {"why", "the grid is deterministic, so run-to-run noise is zero; the slack is the "
                        "resolution of p99.9 above 4096 ULP (1/64-octave buckets)"}};
  if (previous.is_object() && previous.contains("slack")) slack = previous["slack"];
  json driver = results.contains("driver") ? results["driver"] : json::object();
  json from = {{"created", results.value("created", "")}, {"glslang", results.value("glslang", "")}};
  if (results.contains("git")) from["git"] = results["git"];
  return {{"format", kBaselineFormat}, {"version", kBaselineVersion}, {"driver", driver},
          {"from_results", from},      {"slack", slack},                {"functions", std::move(functions)}};
}

// What changed in one function's baseline record, for its update line; timings apart.
std::vector<std::string> record_changes(const FunctionRecord& b, const FunctionRecord& a) {
  std::vector<std::string> parts;
  if (a.verdict != b.verdict) parts.push_back(std::string("verdict ") + to_string(b.verdict) + " -> " + to_string(a.verdict));
  auto field = [&](const char* label, uint64_t x, uint64_t y) {
    if (x != y) parts.push_back(std::string(label) + " " + num(x) + " -> " + num(y));
  };
  field("samples", b.samples, a.samples);
  field("max ULP", b.stats.max_ulp, a.stats.max_ulp);
  field("p99.9 ULP", b.stats.p999_ulp, a.stats.p999_ulp);
  field("non-finite", b.stats.nonfinite, a.stats.nonfinite);
  const auto tb = b.dispatch_s, ta = a.dispatch_s;
  if (ta && !tb) parts.push_back("dispatch time recorded (" + seconds(*ta) + ")");
  else if (tb && !ta) parts.push_back("dispatch time dropped (the results have none)");
  else if (ta && tb && *ta != *tb) parts.push_back("dispatch " + seconds(*tb) + " -> " + seconds(*ta));
  return parts;
}

// Two baseline records alike but for their dispatch time (compared above): what else moved is
// a statistic the update lines do not name one by one.
bool same_but_dispatch(json b, json a) {
  b.erase("dispatch_s");
  a.erase("dispatch_s");
  return a == b;
}

// The report's facts about the two documents, and the refusal of another driver's baseline.
GateReport report_head(const BaselineDocument& base, const ResultsDocument& res, const std::string& baseline_path,
                       const std::string& results_path, const std::string& since) {
  GateReport rep;
  rep.driver = res.driver.driver_name + " " + res.driver.driver_info;
  rep.driver_key = driver_key(res.driver);
  rep.device = res.driver.device;
  rep.baseline_path = baseline_path;
  if (!baseline_path.empty()) rep.baseline_display = repository_relative(baseline_path);
  rep.library_root = res.library_root;
  rep.created = res.created;
  rep.since = since;
  rep.selected_nothing = res.selection && res.selection->empty();
  if (res.git) {
    rep.commit = res.git->commit;
    rep.dirty = res.git->dirty;
  }
  if (base.relative_slack) rep.slack.relative = *base.relative_slack;
  // Another driver's statistics say nothing about this one's: comparing them would pass or
  // fail by accident.
  if (driver_key(base.driver) != rep.driver_key)
    throw Error(name_of(baseline_path, "the baseline") + " is the baseline of driver " + driver_key(base.driver) + ", " +
                name_of(results_path, "the results") + " are of driver " + rep.driver_key +
                ": gate against that driver's baseline (golden/baseline/" + rep.driver_key + ".json)");
  const auto info = [](const DocumentDriver& d) { return d.driver_info.empty() ? std::string("?") : d.driver_info; };
  if (base.driver.driver_info != res.driver.driver_info)
    rep.notes.push_back("driver version differs: baseline " + info(base.driver) + ", results " + info(res.driver) +
                        " (update the baseline if the change is the driver's)");
  return rep;
}

// The differential judge's findings, per function that has one.
std::vector<GateReport::Against> against_of(const ResultsDocument& res) {
  std::vector<GateReport::Against> out;
  for (const auto& f : res.functions) {
    if (!f.against) continue;
    GateReport::Against d;
    d.id = f.id;
    d.verdict = f.against->verdict;
    d.note = f.against->note;
    d.failed = f.against->failed;
    d.values = f.against->values;
    if (!f.against->worst.empty()) {
      const RecordedValue& w = f.against->worst.front();
      d.worst = sample_from(w, "against");
      if (w.current_allowed) {
        d.current_lo = w.current_allowed->first;
        d.current_hi = w.current_allowed->second;
      } else if (w.current_any) {
        d.current_lo = d.current_hi = "any";
      }
    }
    out.push_back(std::move(d));
  }
  return out;
}

// Both sides of every function, for the comment's per-function change.
void both_sides(GateReport& rep, const BaselineDocument& base, const ResultsDocument& res) {
  for (const auto& [id, b] : base.functions) {
    GateFunction& g = rep.functions[id];
    g.id = id;
    g.function = b.function;
    g.file = b.file;
    g.verdict_before = to_string(b.verdict);
    if (!b.judged()) continue;  // no numbers ("-"): a missing function's zeros are not its error
    g.max_before = b.stats.max_ulp;
    g.p999_before = b.stats.p999_ulp;
    g.failed_before = b.failed;
  }
  for (const auto& a : res.functions) {
    GateFunction& g = rep.functions[a.id];
    g.id = a.id;
    if (!a.function.empty()) g.function = a.function;
    // Where the function is now: a file renamed since the baseline is reported at its new path.
    if (!a.file.empty()) g.file = a.file;
    if (a.wall_s) g.wall_s = *a.wall_s;
    g.verdict_after = a.flaky ? "flaky" : to_string(a.verdict);
    if (a.judged()) {
      g.max_after = a.stats.max_ulp;
      g.p999_after = a.stats.p999_ulp;
      g.failed_after = a.failed;
    }
    if (auto w = worst_samples(a, 1); !w.empty()) g.worst = std::move(w.front());
  }
  for (auto& [id, g] : rep.functions) g.path = repository_path(rep.library_root, g.file);
}

// The verdict of one function against its baseline record.
void compare_verdicts(const std::string& id, const std::string& file, const FunctionRecord& b, const FunctionRecord& a,
                      std::vector<GateChange>& worse, std::vector<GateChange>& better) {
  const bool was_pass = b.passes(), is_pass = a.passes();
  if (a.flaky) {
    std::string vs;
    for (const Verdict v : a.repeat_verdicts) vs += (vs.empty() ? "" : ", ") + std::string(to_string(v));
    worse.push_back({id, file, "flaky", to_string(b.verdict), to_string(a.verdict), "verdicts of identical runs differ: " + vs, true});
  } else if (was_pass && !is_pass) {
    worse.push_back({id, file, "verdict", to_string(b.verdict), to_string(a.verdict), verdict_note(a), true});
  } else if (!is_pass) {
    // A failure the baseline recorded (baseline update --accept-failures) is still one: a
    // green gate means every selected function passes.
    worse.push_back({id, file, "verdict", to_string(b.verdict), to_string(a.verdict),
                     verdict_note(a) + "; failing in the baseline too, which does not make it pass", true});
  } else if (!was_pass) {
    better.push_back({id, file, "verdict", to_string(b.verdict), to_string(a.verdict), "", false});
  }
}

// The numbers of two records that both judged values: samples, non-finite, max and p99.9
// against the slack, and the time rule (gate.h).
void compare_numbers(const std::string& id, const std::string& file, const FunctionRecord& b, const FunctionRecord& a,
                     const GateSlack& slack, std::vector<GateChange>& worse, std::vector<GateChange>& better) {
  const uint64_t bs = b.samples, as = a.samples;
  if (as < bs) worse.push_back({id, file, "samples", num(bs), num(as), signed_diff(bs, as) + " input points", true});
  else if (as > bs) better.push_back({id, file, "samples", num(bs), num(as), signed_diff(bs, as) + " input points", false});
  const uint64_t bn = b.stats.nonfinite, an = a.stats.nonfinite;
  if (an > bn) worse.push_back({id, file, "non-finite", num(bn), num(an), signed_diff(bn, an) + " values", true});
  else if (an < bn) better.push_back({id, file, "non-finite", num(bn), num(an), signed_diff(bn, an) + " values", false});
  for (const auto& rule : kUlpRules) {
    const uint64_t x = b.stats.*rule.field, y = a.stats.*rule.field, allowed = slack.allowed_growth(x);
    if (y > x && y - x > allowed)
      worse.push_back({id, file, rule.label, num(x), num(y), signed_diff(x, y) + " ULP, slack " + num(allowed), true});
    else if (y < x)
      better.push_back({id, file, rule.label, num(x), num(y), signed_diff(x, y) + " ULP", false});
  }
  // The time rule: only where the baseline recorded a time.
  if (b.dispatch_s && a.dispatch_s) {
    const double tb = *b.dispatch_s, ta = *a.dispatch_s, limit = time_limit(tb, bs, as);
    if (ta > limit) {
      char note[160];
      std::snprintf(note, sizeof note, "%.1fx the baseline's dispatch time, limit %s (8x + 0.5 s): an endless loop?",
                    tb > 0 ? ta / tb : INFINITY, seconds(limit).c_str());
      worse.push_back({id, file, "time", seconds(tb), seconds(ta), note, true});
    }
  }
}

void compare(const std::string& id, const std::string& file, const FunctionRecord& b, const FunctionRecord& a,
             const GateSlack& slack, std::vector<GateChange>& worse, std::vector<GateChange>& better) {
  if (a.not_judged() && b.not_judged()) return;  // absent from the library then and now
  compare_verdicts(id, file, b, a, worse, better);
  // The numbers of a record that judged nothing (missing, skipped, error: zeros, or what an
  // error left) are no measurement: a function that went missing would list its max and
  // p99.9 "dropping" to 0 as better, and one that came back would list its real error as
  // worse than the 0 before. Its verdict, compared above, says what changed.
  if (a.judged() && b.judged()) compare_numbers(id, file, b, a, slack, worse, better);
}

}  // namespace

// Why an untested function has no test and what would give it one, for the comment, the
// table and the JUnit.
std::string untested_advice(const std::string& why) {
  std::string s;
  if (why.empty())
    s = "no declaration of the suite covers it and it was not judged from its code";
  else if (why.rfind("not derivable", 0) == 0)
    s = "declared from its signature, but its code is " + why;
  else
    s = "it cannot be declared from its signature: " + why;
  return s + ". To judge it: add a declaration (a port) to the suite, or where only the ranges of its inputs are "
             "wanting, a \"domains\" entry in the library's shaderconf.json; to accept it untested for now, "
             "shaderconf baseline update lists it in the baseline";
}

std::vector<std::pair<std::string, std::string>> recorded_inputs(const json& value) {
  return parse_recorded_value(value).inputs;
}

std::vector<GateSample> worst_samples(const FunctionRecord& record, size_t most) {
  static const std::vector<RecordedValue> none;
  const auto worst_of = [](const std::optional<JudgeRecord>& j) -> const std::vector<RecordedValue>& {
    return j ? j->worst : none;
  };
  std::vector<GateSample> out;
  // The port-against-code list first: where the code's maths differ from the port's, that is
  // the input to look at, and the others follow from it.
  for (const auto& [source, list] : {std::pair<const char*, const std::vector<RecordedValue>*>{"port", &worst_of(record.port)},
                                     std::pair<const char*, const std::vector<RecordedValue>*>{"derived", &worst_of(record.derived)},
                                     std::pair<const char*, const std::vector<RecordedValue>*>{"worst", &record.worst},
                                     std::pair<const char*, const std::vector<RecordedValue>*>{"strict", &worst_of(record.strict)},
                                     std::pair<const char*, const std::vector<RecordedValue>*>{"largest_errors", &record.largest_errors}}) {
    // One list, the first that has a value: mixing a failed value with a passing one's
    // largest error would misstate what the worst input is.
    for (const auto& w : *list)
      if (out.size() < most) out.push_back(sample_from(w, source));
    if (!out.empty()) break;
  }
  return out;
}

std::vector<GateSample> worst_samples(const json& record, size_t most) { return worst_samples(parse_record(record), most); }

std::string driver_key(const json& results) { return driver_key(parse_driver(results)); }

json make_baseline(const json& results, const json& previous) {
  const ResultsDocument res = parse_results(results, "results");
  std::optional<BaselineDocument> prev;
  if (!previous.is_null()) {
    prev = parse_baseline(previous, "previous baseline");
    if (driver_key(prev->driver) != driver_key(res.driver))
      throw Error("the previous baseline is of driver " + driver_key(prev->driver) + ", the results of " +
                  driver_key(res.driver) + ": a baseline holds one driver");
  }
  json fns = json::object();
  std::set<std::string> selected;
  for (const auto& id : res.selected_ids()) selected.insert(id);
  if (prev && res.selection) {
    // Keep what this run did not select; a selected function that is missing from the run
    // is dropped (it disappeared, and the update says so). A run that records no selection
    // ran everything.
    for (const auto& [id, rec] : previous["functions"].items())
      if (!selected.count(id)) fns[id] = rec;
  }
  for (size_t i = 0; i < res.functions.size(); ++i) {
    const FunctionRecord& f = res.functions[i];
    json r = baseline_record(results["functions"][i], f);
    // A recorded time that moved within a factor of kBaselineTimeKeep stays as it was: the
    // gate allows 8x, so noise of 2x is no news, and a baseline diff of 37 changed times in
    // every update would hide the change that matters.
    if (const auto it = prev ? prev->functions.find(f.id) : std::map<std::string, FunctionRecord>::const_iterator();
        prev && it != prev->functions.end() && f.dispatch_s && it->second.dispatch_s) {
      const double now = *f.dispatch_s, before = *it->second.dispatch_s;
      if (now <= before * kBaselineTimeKeep && now * kBaselineTimeKeep >= before) r["dispatch_s"] = before;
    }
    fns[f.id] = std::move(r);
  }
  json out = baseline_document(results, previous, std::move(fns));
  // The library functions no declaration covered (results "coverage"), for `gate --untested`.
  if (res.coverage) {
    std::set<std::string> names;
    for (const auto& u : res.coverage->untested) names.insert(u.function);
    out["untested"] = names;
  } else if (prev && previous.contains("untested")) {
    out["untested"] = previous["untested"];
  }
  make_utf8(out);  // the results of a fresh run may carry a git branch that is not UTF-8
  return out;
}

std::vector<std::string> describe_baseline_update(const json& previous, const json& next) {
  std::vector<std::string> lines;
  const json none = json::object();
  const json& before = previous.is_object() && previous.contains("functions") ? previous["functions"] : none;
  const json& after = next["functions"];
  for (const auto& [id, b] : before.items())
    if (!after.contains(id)) lines.push_back(id + ": removed from the baseline");
  for (const auto& [id, a_json] : after.items()) {
    const FunctionRecord a = parse_record(a_json);
    if (!before.contains(id)) {
      lines.push_back(id + ": added (" + to_string(a.verdict) + ", " + num(a.samples) + " samples, max " +
                      num(a.stats.max_ulp) + " ULP, p99.9 " + num(a.stats.p999_ulp) + " ULP)");
      continue;
    }
    const FunctionRecord b = parse_record(before[id]);
    std::vector<std::string> parts = record_changes(b, a);
    if (parts.empty() && !same_but_dispatch(before[id], a_json)) parts.push_back("histogram or allowed-set statistics");
    if (parts.empty()) continue;
    std::string line = id + ": ";
    for (size_t i = 0; i < parts.size(); ++i) line += (i ? ", " : "") + parts[i];
    lines.push_back(line);
  }
  return lines;
}

GateReport gate(const json& baseline, const json& results, const std::string& baseline_path,
                const std::string& results_path, const std::string& since) {
  // Validated and read once, the baseline first: each is refused here with the field that is
  // wrong, before any comparison.
  const BaselineDocument base = parse_baseline(baseline, name_of(baseline_path, "baseline"));
  const ResultsDocument res = parse_results(results, name_of(results_path, "results"));
  return gate(base, res, baseline_path, results_path, since);
}

GateReport gate(const BaselineDocument& base, const ResultsDocument& res, const std::string& baseline_path,
                const std::string& results_path, const std::string& since) {
  GateReport rep = report_head(base, res, baseline_path, results_path, since);
  rep.against = against_of(res);
  both_sides(rep, base, res);
  std::set<std::string> selected;
  for (const auto& id : res.selected_ids()) selected.insert(id);
  std::map<std::string, const FunctionRecord*> now;
  for (const auto& f : res.functions) now[f.id] = &f;

  std::vector<GateChange> worse, better;
  for (const auto& [id, b] : base.functions) {
    const std::string file = rep.functions[id].file;
    if (res.selection && !selected.count(id)) {
      rep.not_run.push_back(id);
      continue;
    }
    const auto it = now.find(id);
    if (it == now.end()) {
      worse.push_back({id, file, "function", to_string(b.verdict), "missing", "in the baseline and selected, but not in the results", true});
      continue;
    }
    rep.compared.push_back(id);
    compare(id, file, b, *it->second, rep.slack, worse, better);
  }
  // In the results but not in the baseline: reported, and judged by their own verdict.
  for (const auto& a : res.functions) {
    if (base.functions.count(a.id)) continue;
    rep.added.push_back(a.id);
    if (!a.passes() && !a.not_judged())
      worse.push_back({a.id, a.file, a.flaky ? "flaky" : "verdict", "new", to_string(a.verdict),
                       verdict_note(a) + " (not in the baseline, judged by its own verdict)", true});
  }
  // Selected, but neither run nor known: a mistyped name must not pass as "nothing to compare".
  for (const auto& id : res.selected_ids())
    if (!now.count(id) && !base.functions.count(id))
      worse.push_back({id, "", "function", "-", "missing",
                       "selected, but in neither the results nor the baseline (an unknown function?)", true});
  // An empty selection of gate --since is the changes' verdict, not a gate that lost its
  // functions: nothing they touch is judged, so nothing can be worse.
  if (rep.compared.empty() && !rep.nothing_affected())
    rep.failures.push_back("no function of the results was compared against the baseline (" +
                           std::to_string(base.functions.size()) + " functions in it, " +
                           std::to_string(res.functions.size()) + " in the results): a gate that compares nothing passes nothing");
  rep.changes = std::move(worse);
  rep.changes.insert(rep.changes.end(), better.begin(), better.end());
  name_every_changed_function(rep);
  return rep;
}

std::vector<GateChange> new_untested(const json& baseline, const json& results) {
  // Read here too, not only by gate(): a coverage.untested of another shape must be refused,
  // never skipped (the gate would pass a function added without a test).
  const BaselineDocument base = parse_baseline(baseline, "baseline");
  const ResultsDocument res = parse_results(results, "results");
  const std::set<std::string> before(base.untested.begin(), base.untested.end());
  std::vector<GateChange> out;
  if (!res.coverage) {
    out.push_back({"(coverage)", "", "untested", "-", "-", "the results record no coverage (a run of an older shaderconf?)", true});
    return out;
  }
  for (const auto& u : res.coverage->untested) {
    if (before.count(u.function)) continue;
    out.push_back({u.function, u.file, "untested", "-", "untested",
                   "defined at " + u.file + ":" + std::to_string(u.line) + ", new since the baseline; " + untested_advice(u.why),
                   true, u.line, u.why});
  }
  return out;
}

std::vector<GateChange> flakes(const json& first, const json& second, const std::string& first_path,
                               const std::string& second_path) {
  const ResultsDocument one = parse_results(first, name_of(first_path, "first results"));
  const ResultsDocument two = parse_results(second, name_of(second_path, "second results"));
  if (driver_key(one.driver) != driver_key(two.driver))
    throw Error(name_of(second_path, "the second results") + " are of driver " + driver_key(two.driver) + ", not " +
                driver_key(one.driver) + ": flakes compares two runs of one commit on one driver");
  std::vector<GateChange> out;
  for (const auto& a : one.functions) {
    const FunctionRecord* b = two.find(a.id);
    if (!b) continue;  // not run twice: nothing to say about its stability
    if (a.verdict != b->verdict) {
      out.push_back({a.id, a.file, "flaky", to_string(a.verdict), to_string(b->verdict),
                     "the verdict differs between two runs of one commit", true});
      continue;
    }
    for (const auto& rule : kFlakeRules)
      if (a.stats.*rule.field != b->stats.*rule.field)
        out.push_back({a.id, a.file, "flaky", std::string(rule.label) + " " + num(a.stats.*rule.field),
                       std::string(rule.label) + " " + num(b->stats.*rule.field),
                       "statistics of a deterministic grid differ between two runs of one commit", true});
  }
  return out;
}

json merge_repeats(const std::vector<json>& records) {
  if (records.empty()) throw Error("merge_repeats: no records");
  // Worst first: error, then fail, then pass; among equals the larger max error.
  const auto rank = [](const FunctionRecord& r) { return r.verdict == Verdict::pass ? 0 : r.verdict == Verdict::fail ? 1 : 2; };
  std::vector<FunctionRecord> read;
  for (const auto& r : records) read.push_back(parse_record(r));
  size_t worst = 0;
  json verdicts = json::array();
  std::set<Verdict> distinct;
  for (size_t i = 0; i < read.size(); ++i) {
    verdicts.push_back(to_string(read[i].verdict));
    distinct.insert(read[i].verdict);
    if (rank(read[i]) > rank(read[worst]) ||
        (rank(read[i]) == rank(read[worst]) && read[i].stats.max_ulp > read[worst].stats.max_ulp))
      worst = i;
  }
  json out = records[worst];
  out["repeat_verdicts"] = verdicts;
  out["flaky"] = distinct.size() > 1;
  return out;
}

std::vector<float> inputs_from_text(const std::string& text, const std::vector<std::string>& names) {
  std::string takes;
  for (const auto& n : names) takes += (takes.empty() ? "" : ", ") + n;
  takes = "(" + takes + ")";
  std::vector<std::string> items;
  for (size_t at = 0;;) {
    const size_t comma = text.find(',', at);
    items.push_back(text.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  if (items.size() != names.size())
    throw Error("--inputs gives " + count_of(items.size(), "value") + ", the function takes " +
                count_of(names.size(), "input") + " " + takes);
  const auto value = [&](const std::string& v, const std::string& name) {
    const std::string why = "--inputs: " + name + "='" + v + "' is not a float: give its bits in hex (0x3f000000) or a number (0.5)";
    if (v.size() > 2 && v[0] == '0' && (v[1] == 'x' || v[1] == 'X')) {
      if (v.size() > 10 || !std::all_of(v.begin() + 2, v.end(), [](char c) { return std::isxdigit((unsigned char)c); }))
        throw Error(why);
      return std::bit_cast<float>(uint32_t(std::stoul(v.substr(2), nullptr, 16)));
    }
    char* end = nullptr;
    errno = 0;
    const float f = std::strtof(v.c_str(), &end);
    if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE) throw Error(why);
    return f;
  };
  const size_t named = size_t(std::count_if(items.begin(), items.end(), [](const std::string& i) { return i.find('=') != std::string::npos; }));
  if (named != 0 && named != items.size())
    throw Error("--inputs '" + text + "' names some values and not others: give all as NAME=VALUE " + takes + ", or none");
  std::vector<float> out(names.size());
  std::vector<bool> given(names.size(), false);
  for (size_t i = 0; i < items.size(); ++i) {
    if (!named) {
      out[i] = value(items[i], names[i]);
      continue;
    }
    const std::string name = items[i].substr(0, items[i].find('='));
    const auto at = std::find(names.begin(), names.end(), name);
    if (at == names.end()) throw Error("--inputs: the function has no input '" + name + "'; it takes " + takes);
    const size_t k = size_t(at - names.begin());
    if (given[k]) throw Error("--inputs: " + name + " is given twice");
    given[k] = true;
    out[k] = value(items[i].substr(items[i].find('=') + 1), name);
  }
  return out;
}

std::string repository_relative(const std::filesystem::path& path, const std::string& fallback) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) abs = fs::absolute(path).lexically_normal();
  for (fs::path dir = abs.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / ".git", ec)) return abs.lexically_relative(dir).generic_string();
    if (dir == dir.parent_path()) break;
  }
  return fallback.empty() ? abs.filename().string() : fallback;
}

uint64_t GateSlack::allowed_growth(uint64_t baseline) const {
  // Converting a double of 2^64 or more to uint64_t is undefined behaviour: saturate.
  const double g = std::ceil(double(baseline) * relative);
  return g >= 18446744073709551616.0 ? UINT64_MAX : g > 0 ? uint64_t(g) : 0;
}

double time_limit(double baseline_s, uint64_t baseline_samples, uint64_t samples) {
  const double scale = baseline_samples > 0 && samples > baseline_samples ? double(samples) / double(baseline_samples) : 1;
  return kTimeFactor * baseline_s * scale + kTimeAllowanceS;
}

std::string GateSlack::describe() const {
  std::ostringstream s;
  s << "ceil(baseline x " << relative << ") ULP";
  if (relative > 0 && std::fabs(1 / relative - std::round(1 / relative)) < 1e-9)
    s << " (1/" << std::llround(1 / relative) << " of the baseline)";
  return s.str();
}

size_t GateReport::worse() const {
  return size_t(std::count_if(changes.begin(), changes.end(), [](const GateChange& c) { return c.worse; }));
}
size_t GateReport::better() const { return changes.size() - worse(); }

void GateReport::add(const std::vector<GateChange>& more) {
  auto at = std::find_if(changes.begin(), changes.end(), [](const GateChange& c) { return !c.worse; });
  for (const auto& c : more)
    if (c.worse) at = std::next(changes.insert(at, c));
  for (const auto& c : more)
    if (!c.worse) changes.push_back(c);
  name_every_changed_function(*this);
}

void GateReport::place(const LibraryIndex& index, const std::filesystem::path& root) {
  for (auto& entry : functions) {
    // Not a structured binding: a lambda may not capture one before C++20 (clang, the fuzz
    // build, refuses it).
    const std::string& id = entry.first;
    GateFunction& g = entry.second;
    if (g.function.empty()) continue;
    const auto defs = index.definitions(g.function);
    const auto here = std::find_if(defs.begin(), defs.end(), [&](const LibraryIndex::Definition& d) { return d.file == g.file; });
    if (here != defs.end()) {
      g.line = here->line;
    } else if (defs.size() == 1) {
      g.file = defs.front().file;
      g.line = defs.front().line;
    } else {
      continue;
    }
    g.path = repository_relative(root / g.file, g.file);
    for (auto& c : changes)
      if (c.id == id) {
        c.file = g.file;
        c.line = g.line;
      }
  }
}

std::vector<std::string> GateReport::worse_functions() const {
  std::vector<std::string> ids;
  for (const auto& c : changes)
    if (c.worse && std::find(ids.begin(), ids.end(), c.id) == ids.end()) ids.push_back(c.id);
  return ids;
}

std::vector<std::string> GateReport::better_functions() const {
  std::vector<std::string> ids;
  for (const auto& c : changes)
    if (!c.worse && std::find(ids.begin(), ids.end(), c.id) == ids.end()) ids.push_back(c.id);
  return ids;
}

}  // namespace sc
