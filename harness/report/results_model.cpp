#include "harness/report/results_model.h"

#include <algorithm>
#include <cctype>

#include "harness/core/error.h"
#include "harness/report/schema.h"

namespace sc {

namespace {

using nlohmann::json;

// The readers run after validate_results / validate_baseline, which hold each field read here
// to its documented type; parse_record's records are the run's own. Each reader still checks
// the type it reads, so that a field of another type reads as absent, never as undefined
// behaviour (a float converted to an integer out of range) or an exception.
const json* member(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}
const json* object_at(const json& j, const char* key) {
  const json* m = member(j, key);
  return m && m->is_object() ? m : nullptr;
}
const json* array_at(const json& j, const char* key) {
  const json* m = member(j, key);
  return m && m->is_array() ? m : nullptr;
}

std::optional<uint64_t> count_value(const json& v) {
  if (v.is_number_unsigned()) return v.get<uint64_t>();
  if (v.is_number_integer() && v.get<int64_t>() >= 0) return uint64_t(v.get<int64_t>());
  return std::nullopt;
}
uint64_t count(const json& j, const char* key) {
  const json* m = member(j, key);
  return m ? count_value(*m).value_or(0) : 0;
}
std::optional<double> number(const json& j, const char* key) {
  const json* m = member(j, key);
  return m && m->is_number() ? std::optional<double>(m->get<double>()) : std::nullopt;
}
std::string text(const json& j, const char* key) {
  const json* m = member(j, key);
  return m && m->is_string() ? m->get<std::string>() : std::string();
}
bool flag(const json& j, const char* key) {
  const json* m = member(j, key);
  return m && m->is_boolean() && m->get<bool>();
}
std::optional<Verdict> verdict_at(const json& j, const char* key) {
  const json* m = member(j, key);
  return m && m->is_string() ? verdict_named(m->get<std::string>()) : std::nullopt;
}
std::vector<std::string> strings(const json* list) {
  std::vector<std::string> out;
  if (list)
    for (const auto& v : *list)
      if (v.is_string()) out.push_back(v.get<std::string>());
  return out;
}

// A value quoted where a string was wanted (dump() would throw on a string that is not UTF-8).
std::string quoted(const json& v) { return v.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 60); }
std::string text_or_quoted(const json& v) { return v.is_string() ? v.get<std::string>() : quoted(v); }

// Version 2: a list of {name, bits, value}; version 1: an object of bits by name, in the
// (sorted) key order, the only order it kept.
std::vector<std::pair<std::string, std::string>> inputs_of(const json& w) {
  std::vector<std::pair<std::string, std::string>> out;
  const json* in = member(w, "inputs");
  if (!in) return out;
  if (in->is_array()) {
    for (const auto& i : *in)
      if (i.is_object())
        out.emplace_back(i.contains("name") ? text_or_quoted(i["name"]) : "?", i.contains("bits") ? text_or_quoted(i["bits"]) : "?");
  } else if (in->is_object()) {
    for (const auto& [name, v] : in->items()) out.emplace_back(name, text_or_quoted(v));
  }
  return out;
}

RecordedValue recorded_value(const json& w) {
  RecordedValue v;
  v.sample = count(w, "sample");
  v.component = count(w, "component");
  v.inputs = inputs_of(w);
  if (const json* g = member(w, "gpu")) v.gpu = text_or_quoted(*g);
  if (const json* r = member(w, "reference")) {
    v.reference_recorded = true;
    if (r->is_number()) v.reference = r->get<double>();
  }
  if (const json* a = array_at(w, "allowed"))
    for (const auto& end : *a) v.allowed.push_back(text_or_quoted(end));
  v.ulps_from_reference = count(w, "ulps_from_reference");
  v.ulps_outside = count(w, "ulps_outside");
  v.used_pct = number(w, "used_pct");
  if (const json* c = member(w, "current_allowed")) {
    if (c->is_array() && c->size() == 2 && (*c)[0].is_string() && (*c)[1].is_string())
      v.current_allowed.emplace((*c)[0].get<std::string>(), (*c)[1].get<std::string>());
    else
      v.current_any = true;
  }
  return v;
}

std::vector<RecordedValue> recorded_values(const json& j, const char* key) {
  std::vector<RecordedValue> out;
  if (const json* list = array_at(j, key))
    for (const auto& w : *list)
      if (w.is_object()) out.push_back(recorded_value(w));
  return out;
}

std::optional<JudgeRecord> judge_at(const json& j, const char* key) {
  const json* p = object_at(j, key);
  if (!p) return std::nullopt;
  JudgeRecord r;
  r.verdict = verdict_at(*p, "verdict");
  r.values = count(*p, "values");
  r.failed = count(*p, "failed");
  r.note = text(*p, "note");
  r.worst = recorded_values(*p, "worst");
  return r;
}

RecordStats stats_of(const json& f) {
  RecordStats s;
  if (const json* st = object_at(f, "stats")) {
    s.max_ulp = count(*st, "max_ulp");
    s.p999_ulp = count(*st, "p999_ulp");
    s.nonfinite = count(*st, "nonfinite");
    s.p50_ulp = count(*st, "p50_ulp");
    s.p99_ulp = count(*st, "p99_ulp");
    s.mean_ulp = number(*st, "mean_ulp").value_or(0);
  }
  return s;
}

std::optional<RecordHistogram> histogram_of(const json& f) {
  const json* h = object_at(f, "histogram");
  if (!h) return std::nullopt;
  RecordHistogram out;
  out.bins = strings(array_at(*h, "bins"));
  if (const json* cs = array_at(*h, "counts"))
    for (const auto& c : *cs) out.counts.push_back(count_value(c).value_or(0));
  out.nonfinite = count(*h, "nonfinite");
  return out;
}

DocumentDriver driver_of(const json& doc) {
  DocumentDriver d;
  const json* dj = member(doc, "driver");
  if (!dj) return d;
  if (!dj->is_object()) throw Error("driver: expected an object, got " + quoted(*dj));
  d.device = text(*dj, "device");
  d.driver_name = text(*dj, "driver_name");
  d.driver_info = text(*dj, "driver_info");
  d.driver_version = text(*dj, "driver_version");
  d.api_version = text(*dj, "api_version");
  if (const json* id = member(*dj, "driver_id")) {
    if (!id->is_string() || !valid_driver_id(id->get<std::string>()))
      throw Error("driver.driver_id: expected a Vulkan driver ID matching ^[A-Z0-9_]+$ (it names the baseline file), got " +
                  quoted(*id));
    d.driver_id = id->get<std::string>();
  }
  return d;
}

std::optional<DocumentGit> git_of(const json& j) {
  const json* g = object_at(j, "git");
  if (!g) return std::nullopt;
  return DocumentGit{text(*g, "commit"), text(*g, "branch"), flag(*g, "dirty")};
}

std::optional<DocumentCoverage> coverage_of(const json& doc) {
  const json* c = object_at(doc, "coverage");
  if (!c) return std::nullopt;
  DocumentCoverage out;
  out.defined = count(*c, "defined");
  out.tested = count(*c, "tested");
  if (const json* list = array_at(*c, "untested"))
    for (const auto& u : *list) {
      if (!u.is_object() || text(u, "function").empty()) continue;
      out.untested.push_back({text(u, "function"), text(u, "file"), text(u, "why"), int(std::min<uint64_t>(count(u, "line"), INT32_MAX))});
    }
  return out;
}

}  // namespace

DocumentDriver parse_driver(const json& doc) { return driver_of(doc); }

RecordedValue parse_recorded_value(const json& value) { return recorded_value(value); }

FunctionRecord parse_record(const json& f) {
  FunctionRecord r;
  r.id = text(f, "id");
  r.function = text(f, "function");
  r.file = text(f, "file");
  r.driver = text(f, "driver");
  r.device = text(f, "device");
  r.error = text(f, "error");
  r.samples = count(f, "samples");
  r.values = count(f, "values");
  r.failed = count(f, "failed");
  r.failed_nonfinite = count(f, "failed_nonfinite");
  // A record without a verdict is no result: it reads as missing, what the gate held it as.
  r.verdict = member(f, "verdict") ? verdict_at(f, "verdict").value_or(Verdict::error) : Verdict::missing;
  r.spec_recorded = member(f, "spec_verdict") != nullptr;
  r.spec_verdict = verdict_at(f, "spec_verdict");
  r.flaky = flag(f, "flaky");
  if (const json* rv = array_at(f, "repeat_verdicts"))
    for (const auto& v : *rv)
      if (const auto named = v.is_string() ? verdict_named(v.get<std::string>()) : std::nullopt) r.repeat_verdicts.push_back(*named);
  r.stats = stats_of(f);
  r.histogram = histogram_of(f);
  if (const json* u = object_at(f, "used")) r.used_p99_pct = number(*u, "p99_pct").value_or(0);
  r.strict = judge_at(f, "strict");
  r.derived = judge_at(f, "derived");
  if (const json* d = object_at(f, "derived")) r.port = judge_at(*d, "port");
  r.against = judge_at(f, "against");
  r.worst = recorded_values(f, "worst");
  r.largest_errors = recorded_values(f, "largest_errors");
  r.closest_to_edge = recorded_values(f, "closest_to_edge");
  if (const json* fs = array_at(f, "findings")) r.findings.assign(fs->begin(), fs->end());
  r.wall_s = number(f, "wall_s");
  r.dispatch_s = number(f, "dispatch_s");
  return r;
}

ResultsDocument parse_results(const json& doc, const std::string& source) {
  validate_results(doc, source);
  ResultsDocument r;
  r.version = int(count(doc, "version"));
  r.created = text(doc, "created");
  r.library_root = text(doc, "library_root");
  r.glslang = text(doc, "glslang");
  r.driver = driver_of(doc);
  r.git = git_of(doc);
  if (const json* sel = object_at(doc, "selection"))
    if (const json* ids = array_at(*sel, "functions")) r.selection = strings(ids);
  r.coverage = coverage_of(doc);
  for (const auto& f : doc["functions"]) r.functions.push_back(parse_record(f));
  return r;
}

BaselineDocument parse_baseline(const json& doc, const std::string& source) {
  validate_baseline(doc, source);
  BaselineDocument b;
  b.driver = driver_of(doc);
  if (const json* s = object_at(doc, "slack")) b.relative_slack = number(*s, "relative");
  if (const json* from = object_at(doc, "from_results")) b.from_git = git_of(*from);
  for (const auto& [id, rec] : doc["functions"].items()) b.functions.emplace(id, parse_record(rec));
  b.untested = strings(array_at(doc, "untested"));
  return b;
}

std::vector<std::string> ResultsDocument::selected_ids() const {
  if (selection) return *selection;
  std::vector<std::string> ids;
  for (const auto& f : functions) ids.push_back(f.id);
  return ids;
}

const FunctionRecord* ResultsDocument::find(const std::string& id) const {
  const auto it = std::find_if(functions.begin(), functions.end(), [&](const FunctionRecord& f) { return f.id == id; });
  return it == functions.end() ? nullptr : &*it;
}

void restrict_results(json& results, const std::vector<std::string>& ids) {
  json kept = json::array();
  for (const auto& f : results["functions"])
    if (std::find(ids.begin(), ids.end(), text(f, "id")) != ids.end()) kept.push_back(f);
  results["functions"] = std::move(kept);
  results["selection"] = {{"functions", ids}};
}

std::string driver_key(const DocumentDriver& d) {
  if (d.driver_id && !d.driver_id->empty() && *d.driver_id != "OTHER") return *d.driver_id;
  std::string name = "OTHER_" + (d.driver_name.empty() ? std::string("unknown") : d.driver_name.substr(0, 64));
  for (char& c : name)
    if (!std::isalnum((unsigned char)c) && c != '_') c = '_';
  return name;
}

}  // namespace sc
