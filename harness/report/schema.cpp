#include "harness/report/schema.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "harness/core/error.h"
#include "harness/report/gate.h"

namespace sc {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A results file nests 5 deep (functions[i].worst[j].inputs.x). Copying and comparing a
// document recurses once per level, so an input nested a million deep (2 MB of "[") would
// overflow the stack of every reader; 64 levels is far beyond any document of ours.
constexpr int kMaxDepth = 64;

// The value a message quotes: scalars as JSON (strings quoted, 1e+30, -1, null, true).
std::string describe(const json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string key_path(const std::string& parent, const std::string& key) {
  const bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum((unsigned char)c) || c == '_' || c == '-';
  });
  if (plain) return parent.empty() ? key : parent + "." + key;
  return parent + "[" + json(key).dump(-1, ' ', false, json::error_handler_t::replace) + "]";
}
std::string index_path(const std::string& parent, size_t i) { return parent + "[" + std::to_string(i) + "]"; }

const std::set<std::string> kVerdicts = {"pass", "fail", "error", "missing", "skipped"};
int verdict_rank(const std::string& v) { return v == "pass" ? 0 : v == "fail" ? 1 : 2; }

class Checker {
 public:
  explicit Checker(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw Error(source_ + ": " + (path.empty() ? "top level" : path) + ": " + what);
  }
  [[noreturn]] void expected(const std::string& path, const std::string& what, const json& got) const {
    fail(path, "expected " + what + ", got " + describe(got));
  }

  void object(const json& v, const std::string& path) const {
    if (!v.is_object()) expected(path, "an object", v);
  }

  const json* member(const json& obj, const std::string& path, const char* key, bool required) const {
    const auto it = obj.find(key);
    if (it != obj.end()) return &*it;
    if (required) fail(key_path(path, key), "missing (a required field)");
    return nullptr;
  }
  const json* object_member(const json& obj, const std::string& path, const char* key, bool required) const {
    const json* v = member(obj, path, key, required);
    if (v) object(*v, key_path(path, key));
    return v;
  }
  const json* array_member(const json& obj, const std::string& path, const char* key, bool required) const {
    const json* v = member(obj, path, key, required);
    if (v && !v->is_array()) expected(key_path(path, key), "an array", *v);
    return v;
  }

  // A count or a ULP distance: a JSON integer >= 0. A float is refused even when integral
  // (1e30, 2.0): converting an out-of-range float to an integer is undefined behaviour, and
  // the harness never writes a count as a float.
  uint64_t count_value(const json& v, const std::string& path) const {
    if (v.is_number_unsigned()) return v.get<uint64_t>();
    if (v.is_number_integer() && v.get<int64_t>() >= 0) return uint64_t(v.get<int64_t>());
    expected(path, "a non-negative integer", v);
  }
  std::optional<uint64_t> count(const json& obj, const std::string& path, const char* key, bool required) const {
    const json* v = member(obj, path, key, required);
    if (!v) return std::nullopt;
    return count_value(*v, key_path(path, key));
  }
  // Seconds, a mean, a floor: a finite number >= 0 (JSON has no infinity; nlohmann writes
  // one as null, which is refused here).
  std::optional<double> non_negative(const json& obj, const std::string& path, const char* key, bool required) const {
    const json* v = member(obj, path, key, required);
    if (!v) return std::nullopt;
    const double d = v->is_number() ? v->get<double>() : -1;
    if (!v->is_number() || !std::isfinite(d) || d < 0) expected(key_path(path, key), "a non-negative number", *v);
    return d;
  }
  std::optional<std::string> string(const json& obj, const std::string& path, const char* key, bool required) const {
    const json* v = member(obj, path, key, required);
    if (!v) return std::nullopt;
    if (!v->is_string()) expected(key_path(path, key), "a string", *v);
    return v->get<std::string>();
  }
  std::optional<bool> boolean(const json& obj, const std::string& path, const char* key) const {
    const json* v = member(obj, path, key, false);
    if (!v) return std::nullopt;
    if (!v->is_boolean()) expected(key_path(path, key), "true or false", *v);
    return v->get<bool>();
  }
  std::optional<std::string> one_of(const json& obj, const std::string& path, const char* key, bool required,
                                    const std::set<std::string>& allowed) const {
    const json* v = member(obj, path, key, required);
    if (!v) return std::nullopt;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + json(a).dump();
    if (!v->is_string() || !allowed.count(v->get<std::string>())) expected(key_path(path, key), "one of " + list, *v);
    return v->get<std::string>();
  }
  void strings(const json& obj, const std::string& path, std::initializer_list<const char*> keys) const {
    for (const char* k : keys) string(obj, path, k, false);
  }
  void counts(const json& obj, const std::string& path, std::initializer_list<const char*> keys) const {
    for (const char* k : keys) count(obj, path, k, false);
  }

  // Returns the version, one of [oldest, version].
  int format_and_version(const json& doc, const char* format, int version, int oldest) {
    if (!doc.is_object())
      expected("", std::string("an object (a ") + (format == std::string(kResultsFormat) ? "results file" : "baseline") +
                       ", \"format\": \"" + format + "\")",
               doc);
    const json* f = member(doc, "", "format", true);
    if (!f->is_string() || f->get<std::string>() != format)
      expected("format", json(format).dump() + " (this is not a " + format + " document)", *f);
    const uint64_t v = *count(doc, "", "version", true);
    if (v < uint64_t(oldest) || v > uint64_t(version))
      fail("version", "unknown version " + std::to_string(v) + " (this shaderconf reads version " +
                          (oldest == version ? "" : std::to_string(oldest) + " to ") + std::to_string(version) + ")");
    version_ = int(v);
    return version_;
  }

  void driver(const json& doc) const {
    const json* d = object_member(doc, "", "driver", false);
    if (!d) return;
    strings(*d, "driver", {"device", "driver_name", "driver_info", "driver_version", "api_version"});
    if (const auto id = string(*d, "driver", "driver_id", false); id && !valid_driver_id(*id))
      expected("driver.driver_id", "a Vulkan driver ID matching ^[A-Z0-9_]+$ (it names the baseline file)", json(*id));
  }

  void git(const json& obj, const std::string& path) const {
    const json* g = object_member(obj, path, "git", false);
    if (!g) return;
    const std::string p = key_path(path, "git");
    strings(*g, p, {"commit", "branch"});
    boolean(*g, p, "dirty");
  }

  // What `run` found of the library's functions (harness/report/coverage.h). `gate --untested`
  // reads coverage.untested[].function: an `untested` of another shape (an object, whose
  // members the gate's loop would skip) or an entry without a name would let a function
  // added without a test pass, so both are required once coverage is there.
  void coverage(const json& doc) const {
    const json* cov = object_member(doc, "", "coverage", false);
    if (!cov) return;
    const auto defined = count(*cov, "coverage", "defined", false);
    const auto tested = count(*cov, "coverage", "tested", false);
    if (defined && tested && *tested > *defined)
      fail("coverage.tested", std::to_string(*tested) + " tested of " + std::to_string(*defined) +
                                  " defined functions: more than the library defines");
    const json& list = *array_member(*cov, "coverage", "untested", true);
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string p = index_path("coverage.untested", i);
      object(list[i], p);
      if (string(list[i], p, "function", true)->empty()) fail(key_path(p, "function"), "expected a function name, got \"\"");
      string(list[i], p, "file", false);
      count(list[i], p, "line", false);
    }
  }

  // A judge's verdict and counts (strict, derived, derived.port), its worst values checked.
  struct Judge {
    std::optional<std::string> verdict;
    std::optional<uint64_t> failed;
  };
  Judge judge(const json& j, const std::string& path) const {
    Judge r;
    r.verdict = one_of(j, path, "verdict", false, {"", "pass", "fail", "skipped"});
    const auto values = count(j, path, "values", false);
    r.failed = count(j, path, "failed", false);
    if (values && r.failed && *r.failed > *values)
      fail(key_path(path, "failed"), std::to_string(*r.failed) + " failed values of " + std::to_string(*values) +
                                         " judged: more than were judged");
    sample_list(j, path, "worst");
    return r;
  }

  // worst, largest_errors, strict.worst: the inputs of single values, in hex.
  void sample_list(const json& f, const std::string& path, const char* key) const {
    const json* list = array_member(f, path, key, false);
    if (!list) return;
    const std::string lp = key_path(path, key);
    for (size_t i = 0; i < list->size(); ++i) {
      const json& w = (*list)[i];
      const std::string p = index_path(lp, i);
      object(w, p);
      counts(w, p, {"sample", "component", "ulps_from_reference", "ulps_outside"});
      string(w, p, "gpu", false);
      if (const json* in = member(w, p, "inputs", false)) inputs(*in, key_path(p, "inputs"));
      // The reference is a long double written as a number; one that is not finite (an
      // overflowing reference) is written as null.
      if (const json* r = member(w, p, "reference", false); r && !r->is_number() && !r->is_null())
        expected(key_path(p, "reference"), "a number or null", *r);
      if (const json* a = array_member(w, p, "allowed", false))
        for (size_t k = 0; k < a->size(); ++k)
          if (!(*a)[k].is_string()) expected(index_path(key_path(p, "allowed"), k), "a string (hex)", (*a)[k]);
    }
  }

  // The inputs of one value. Version 2: a list of {name, bits, value} in the signature's
  // order (harness/report/results.h). Version 1: an object of hex strings by name, whose order
  // was lost (the JSON library sorts keys); taken from documents of that version only, so that
  // a version 2 document cannot hand a reader the alphabetical order again.
  void inputs(const json& in, const std::string& p) const {
    if (version_ == 1) {
      if (!in.is_object()) expected(p, "an object of hex strings by name (results version 1)", in);
      for (const auto& [name, v] : in.items())
        if (!v.is_string()) expected(key_path(p, name), "a string (hex)", v);
      return;
    }
    if (!in.is_array())
      expected(p, std::string("a list of {\"name\", \"bits\", \"value\"} in the signature's order (results version ") +
                      std::to_string(version_) + "; an object of inputs by name is version 1's)",
               in);
    for (size_t i = 0; i < in.size(); ++i) {
      const std::string ip = index_path(p, i);
      object(in[i], ip);
      string(in[i], ip, "name", true);
      if (const auto bits = string(in[i], ip, "bits", true); !hex_bits(*bits))
        expected(key_path(ip, "bits"), "the float's bits in hex (\"0x3f800000\")", json(*bits));
      // Where the value is not finite JSON has no number for it: null.
      if (const json* v = member(in[i], ip, "value", false); v && !v->is_number() && !v->is_null())
        expected(key_path(ip, "value"), "a number or null", *v);
    }
  }

  // One function's record, in a results file (functions[i]) or a baseline (functions.<id>).
  // Returns its id.
  std::string function_record(const json& f, const std::string& p) const {
    object(f, p);
    const std::string id = *string(f, p, "id", true);
    if (id.empty()) fail(key_path(p, "id"), "expected a function id, got \"\"");
    string(f, p, "file", true);
    strings(f, p, {"function", "driver", "device", "error"});
    const uint64_t samples = *count(f, p, "samples", true);
    (void)samples;
    const uint64_t values = *count(f, p, "values", true);
    const uint64_t failed = *count(f, p, "failed", true);
    const auto failed_nonfinite = count(f, p, "failed_nonfinite", false);
    const std::string verdict = *one_of(f, p, "verdict", true, kVerdicts);

    const json& st = *object_member(f, p, "stats", true);
    const std::string sp = key_path(p, "stats");
    count(st, sp, "max_ulp", true);
    count(st, sp, "p999_ulp", true);
    const uint64_t nonfinite = *count(st, sp, "nonfinite", true);
    counts(st, sp, {"p50_ulp", "p99_ulp"});
    non_negative(st, sp, "mean_ulp", false);
    non_negative(f, p, "abs_floor", false);

    if (const json* h = object_member(f, p, "histogram", false)) {
      const std::string hp = key_path(p, "histogram");
      const json* bins = array_member(*h, hp, "bins", false);
      const json* cs = array_member(*h, hp, "counts", false);
      if (bins)
        for (size_t i = 0; i < bins->size(); ++i)
          if (!(*bins)[i].is_string()) expected(index_path(key_path(hp, "bins"), i), "a string", (*bins)[i]);
      if (cs)
        for (size_t i = 0; i < cs->size(); ++i) count_value((*cs)[i], index_path(key_path(hp, "counts"), i));
      if (bins && cs && bins->size() != cs->size())
        fail(key_path(hp, "counts"), std::to_string(cs->size()) + " counts for " + std::to_string(bins->size()) + " bins");
      count(*h, hp, "nonfinite", false);
    }
    if (const json* a = object_member(f, p, "allowed", false)) {
      const std::string ap = key_path(p, "allowed");
      string(*a, ap, "judge", false);
      counts(*a, ap, {"width_p50_ulp", "width_p99_ulp", "width_max_ulp", "width_sample_stride", "width_values",
                      "unconstrained"});
    }
    if (const json* u = object_member(f, p, "used", false)) counts(*u, key_path(p, "used"), {"p50_pct", "p99_pct", "max_pct"});
    // "" where the function did not get as far as the judge (an error record).
    const auto spec = one_of(f, p, "spec_verdict", false, {"", "pass", "fail"});
    // The judges besides the spec judge: the strict judge, the derived reference (issue 27:
    // the GPU against the code's sets) and the port against the code's sets.
    Judge strict, derived, port;
    if (const json* s = object_member(f, p, "strict", false)) {
      strict = judge(*s, key_path(p, "strict"));
      string(*s, key_path(p, "strict"), "note", false);
    }
    if (const json* d = object_member(f, p, "derived", false)) {
      const std::string dp = key_path(p, "derived");
      derived = judge(*d, dp);
      string(*d, dp, "note", false);
      counts(*d, dp, {"samples", "underived", "unconstrained", "width_p50_ulp", "width_p99_ulp"});
      if (const json* q = object_member(*d, dp, "port", false)) port = judge(*q, key_path(dp, "port"));
    }
    one_of(f, p, "judged_by", false, {"", "port", "code", "port and code"});
    if (const json* a = member(f, p, "against", false); a && !a->is_null()) {
      object(*a, key_path(p, "against"));
      judge(*a, key_path(p, "against"));
      string(*a, key_path(p, "against"), "note", false);
    }
    sample_list(f, p, "worst");
    sample_list(f, p, "largest_errors");
    sample_list(f, p, "closest_to_edge");
    for (const char* k : {"wall_s", "compile_s", "setup_s", "dispatch_s", "judge_s"}) non_negative(f, p, k, false);

    // Counts that contradict each other or the verdict: the gate reads the verdict, so a
    // "pass" must be one.
    if (failed > values)
      fail(key_path(p, "failed"), std::to_string(failed) + " failed values of " + std::to_string(values) +
                                      " judged: more than were judged");
    if (failed_nonfinite && *failed_nonfinite > failed)
      fail(key_path(p, "failed_nonfinite"), std::to_string(*failed_nonfinite) + " non-finite failures of " +
                                                std::to_string(failed) + " failed values");
    if (nonfinite > values)
      fail(key_path(sp, "nonfinite"), std::to_string(nonfinite) + " non-finite values of " + std::to_string(values) +
                                          " judged: more than were judged");
    if (verdict == "pass") {
      if (failed > 0)
        fail(key_path(p, "verdict"), "\"pass\" with " + std::to_string(failed) + " failed values (failed must be 0)");
      if (spec == "fail") fail(key_path(p, "verdict"), "\"pass\" while spec_verdict is \"fail\"");
      for (const auto& [j, what, key] : {std::tuple{&strict, "the strict judge failed", "strict.verdict"},
                                         std::tuple{&derived, "the derived reference failed", "derived.verdict"},
                                         std::tuple{&port, "the port disagrees with the code", "derived.port.verdict"}})
        if (j->verdict == "fail" || (j->failed && *j->failed > 0))
          fail(key_path(p, "verdict"), std::string("\"pass\" while ") + what + " (" + key + " \"" +
                                           j->verdict.value_or("") + "\", " + std::to_string(j->failed.value_or(0)) +
                                           " values)");
    }

    // run --repeat: the record is the worst of the repeats, flaky when their verdicts differ.
    const bool flaky = boolean(f, p, "flaky").value_or(false);
    if (const json* rv = array_member(f, p, "repeat_verdicts", false)) {
      const std::string rp = key_path(p, "repeat_verdicts");
      if (rv->empty()) fail(rp, "expected the verdicts of the repeated runs, got an empty array");
      std::set<std::string> distinct;
      int worst = 0;
      for (size_t i = 0; i < rv->size(); ++i) {
        const json& v = (*rv)[i];
        if (!v.is_string() || !kVerdicts.count(v.get<std::string>()))
          expected(index_path(rp, i), "one of \"error\", \"fail\", \"missing\", \"pass\", \"skipped\"", v);
        distinct.insert(v.get<std::string>());
        worst = std::max(worst, verdict_rank(v.get<std::string>()));
      }
      if (flaky != (distinct.size() > 1))
        fail(key_path(p, "flaky"), std::string(flaky ? "true" : "false") + " while the repeated runs' verdicts " +
                                       (distinct.size() > 1 ? "differ" : "agree"));
      if (verdict_rank(verdict) != worst)
        fail(key_path(p, "verdict"), describe(json(verdict)) + " is not the worst of the repeated runs' verdicts");
    }
    return id;
  }

 private:
  // "0x" and 1 to 8 hex digits: the bits of a float, as the writer prints them.
  static bool hex_bits(const std::string& s) {
    return s.size() > 2 && s.size() <= 10 && s[0] == '0' && s[1] == 'x' &&
           std::all_of(s.begin() + 2, s.end(), [](char c) { return std::isxdigit((unsigned char)c); });
  }
  std::string source_;
  int version_ = 0;  // of the document being checked (format_and_version)
};

}  // namespace

bool valid_driver_id(const std::string& id) {
  return !id.empty() && std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

void validate_results(const json& doc, const std::string& source) {
  Checker c(source);
  c.format_and_version(doc, kResultsFormat, kResultsFormatVersion, kOldestResultsVersion);
  c.strings(doc, "", {"created", "library_root", "glslang"});
  if (const auto r = c.count(doc, "", "repeat", false); r && *r == 0) c.fail("repeat", "expected a count >= 1, got 0");
  c.driver(doc);
  c.git(doc, "");
  if (const json* s = c.object_member(doc, "", "summary", false)) {
    c.counts(*s, "summary", {"functions", "passed", "failed", "errors", "flaky", "missing", "skipped"});
    c.non_negative(*s, "summary", "wall_s", false);
    c.non_negative(*s, "summary", "startup_s", false);
  }
  std::optional<std::set<std::string>> selected;
  if (const json* sel = c.object_member(doc, "", "selection", false)) {
    c.string(*sel, "selection", "filter", false);
    c.count(*sel, "selection", "max_samples", false);
    if (const json* ids = c.array_member(*sel, "selection", "functions", false)) {
      selected.emplace();
      for (size_t i = 0; i < ids->size(); ++i) {
        const json& id = (*ids)[i];
        const std::string p = index_path("selection.functions", i);
        if (!id.is_string() || id.get<std::string>().empty()) c.expected(p, "a function id", id);
        if (!selected->insert(id.get<std::string>()).second) c.fail(p, describe(id) + " is selected twice");
      }
    }
  }
  c.coverage(doc);
  const json& fns = *c.array_member(doc, "", "functions", true);
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < fns.size(); ++i) {
    const std::string p = index_path("functions", i);
    const std::string id = c.function_record(fns[i], p);
    if (const auto [it, fresh] = seen.emplace(id, i); !fresh)
      c.fail(key_path(p, "id"), describe(json(id)) + " is listed twice (also functions[" + std::to_string(it->second) +
                                    "]): which record would count?");
    if (selected && !selected->count(id))
      c.fail(key_path(p, "id"), describe(json(id)) + " is not in selection.functions");
  }
}

void validate_baseline(const json& doc, const std::string& source) {
  Checker c(source);
  c.format_and_version(doc, kBaselineFormat, kBaselineVersion, kBaselineVersion);
  c.driver(doc);
  if (const json* from = c.object_member(doc, "", "from_results", false)) {
    c.strings(*from, "from_results", {"created", "glslang"});
    c.git(*from, "from_results");
  }
  if (const json* s = c.object_member(doc, "", "slack", false)) {
    const json& r = *c.member(*s, "slack", "relative", true);
    // A fraction of the baseline: above 1 the gate would let a function double its error.
    if (!r.is_number() || !std::isfinite(r.get<double>()) || r.get<double>() < 0 || r.get<double>() > 1)
      c.expected("slack.relative", "a number in [0, 1]", r);
    c.string(*s, "slack", "why", false);
  }
  const json& fns = *c.object_member(doc, "", "functions", true);
  for (const auto& [key, rec] : fns.items()) {
    const std::string p = key_path("functions", key);
    const std::string id = c.function_record(rec, p);
    if (id != key) c.fail(key_path(p, "id"), describe(json(id)) + " under the key " + describe(json(key)));
  }
  // The library functions untested when the baseline was made, for `gate --untested`.
  if (const json* u = c.array_member(doc, "", "untested", false))
    for (size_t i = 0; i < u->size(); ++i)
      if (!(*u)[i].is_string() || (*u)[i].get<std::string>().empty())
        c.expected(index_path("untested", i), "a function name", (*u)[i]);
}

namespace {

// The document built from nlohmann's SAX events, with the checks a strict reader adds: no
// duplicate key, no nesting deeper than kMaxDepth. Not json::parse(text, callback), which
// these checks used before: nlohmann's callback parser (json_sax_dom_callback_parser in
// 3.11) scans the whole parent container for a discarded value after every object that ends,
// whether or not a callback discarded anything, so an array of n objects cost n^2 / 2 element
// visits (one million {} under an ignored key took 153 s, a results file of 940k functions
// 132 s). Here each event does constant work, and a key one lookup in its own object
// (std::map, log of its size): the parse is linear in the text.
class StrictBuilder {
 public:
  explicit StrictBuilder(const std::string& source) : source_(source) {}

  bool null() { return add(nullptr); }
  bool boolean(bool b) { return add(b); }
  bool number_integer(json::number_integer_t v) { return add(v); }
  bool number_unsigned(json::number_unsigned_t v) { return add(v); }
  bool number_float(json::number_float_t v, const json::string_t&) { return add(v); }
  bool string(json::string_t& s) { return add(std::move(s)); }
  bool binary(json::binary_t& b) { return add(json::binary(std::move(b))); }
  bool start_object(std::size_t) { return open(json::value_t::object); }
  bool start_array(std::size_t) { return open(json::value_t::array); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  // The value of the key is parsed into the slot made here: a key already in the object is the
  // duplicate (the map holds every key of this object so far, with its finished value).
  bool key(json::string_t& k) {
    Frame& f = stack_.back();
    auto [it, fresh] = f.container->get_ref<json::object_t&>().emplace(std::move(k), nullptr);
    if (!fresh) throw Error(source_ + ": " + path(stack_.size() - 1) + ": duplicate key " + describe(json(it->first)));
    f.slot = &it->second;
    f.key = &it->first;
    return true;
  }

  [[noreturn]] bool parse_error(std::size_t, const std::string&, const json::exception& e) {
    throw Error(source_ + ": not JSON: " + e.what());
  }

  json take() { return std::move(root_); }

 private:
  struct Frame {
    json* container;
    json* slot = nullptr;              // objects: the value of the current key
    const std::string* key = nullptr;  // objects: the current key (the map's own, stable)
  };

  // Where the next value goes: the top level, the end of an array, or the current key's slot.
  // Pointers into the parent stay valid while a child is parsed: only the innermost
  // container grows (as in nlohmann's own DOM parser).
  json* place(json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& f = stack_.back();
    if (f.container->is_array()) {
      auto& a = f.container->get_ref<json::array_t&>();
      a.push_back(std::move(v));
      return &a.back();
    }
    *f.slot = std::move(v);
    return f.slot;
  }
  bool add(json v) {
    place(std::move(v));
    return true;
  }
  bool open(json::value_t type) {
    if (stack_.size() >= size_t(kMaxDepth))
      throw Error(source_ + ": " + path(stack_.size()) + ": nested more than " + std::to_string(kMaxDepth) + " deep");
    json* c = place(json(type));
    stack_.push_back({c});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  // The path of the value being parsed inside the first `levels` containers (for messages
  // only: built on an error, never per event).
  std::string path(size_t levels) const {
    std::string p;
    for (size_t i = 0; i < levels && i < stack_.size(); ++i) {
      const Frame& f = stack_[i];
      if (f.container->is_array()) {
        // The element being parsed: the last one where a child container is open, else the next.
        const size_t n = f.container->size();
        p = index_path(p, i + 1 < stack_.size() && n > 0 ? n - 1 : n);
      } else {
        p = key_path(p, f.key ? *f.key : std::string());
      }
    }
    return p.empty() ? std::string("top level") : p;
  }

  const std::string& source_;
  std::vector<Frame> stack_;
  json root_;
};

}  // namespace

json parse_json_strictly(const std::string& text, const std::string& source) {
  StrictBuilder b(source);
  try {
    json::sax_parse(text, &b);
  } catch (const json::exception& e) {
    // From the lexer's input adapter or the conversion of a number; parse errors come through
    // StrictBuilder::parse_error.
    throw Error(source + ": not JSON: " + e.what());
  }
  return b.take();
}

namespace {

// The length of the well-formed UTF-8 sequence at s[i] (Unicode, table 3-7), 0 for none.
size_t utf8_sequence(std::string_view s, size_t i) {
  const auto at = [&](size_t k) { return i + k < s.size() ? (unsigned char)s[i + k] : 0u; };
  const auto in = [](unsigned c, unsigned lo, unsigned hi) { return c >= lo && c <= hi; };
  const unsigned c = at(0);
  if (c < 0x80) return 1;
  if (in(c, 0xC2, 0xDF)) return in(at(1), 0x80, 0xBF) ? 2 : 0;
  // The second byte's range excludes the overlong forms (E0, F0), the surrogates (ED) and
  // what lies above U+10FFFF (F4).
  const unsigned lo = c == 0xE0 ? 0xA0 : c == 0xF0 ? 0x90 : 0x80;
  const unsigned hi = c == 0xED ? 0x9F : c == 0xF4 ? 0x8F : 0xBF;
  if (in(c, 0xE0, 0xEF)) return in(at(1), lo, hi) && in(at(2), 0x80, 0xBF) ? 3 : 0;
  if (in(c, 0xF0, 0xF4)) return in(at(1), lo, hi) && in(at(2), 0x80, 0xBF) && in(at(3), 0x80, 0xBF) ? 4 : 0;
  return 0;  // 80-C1 (a continuation byte alone, an overlong lead), F5-FF
}

bool is_utf8(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    const size_t n = utf8_sequence(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

}  // namespace

std::string utf8_text(std::string_view bytes) {
  std::string out;
  out.reserve(bytes.size());
  for (size_t i = 0; i < bytes.size();) {
    if (const size_t n = utf8_sequence(bytes, i)) {
      out.append(bytes.substr(i, n));
      i += n;
      continue;
    }
    static const char* hex = "0123456789ABCDEF";
    const unsigned char c = (unsigned char)bytes[i++];
    out += "\\x";
    out += hex[c >> 4];
    out += hex[c & 15];
  }
  return out;
}

void make_utf8(json& doc) {
  if (doc.is_string()) {
    // Rewritten only where needed: most documents have nothing to change.
    if (std::string& s = doc.get_ref<std::string&>(); !is_utf8(s)) s = utf8_text(s);
    return;
  }
  if (doc.is_array()) {
    for (auto& v : doc) make_utf8(v);
    return;
  }
  if (!doc.is_object()) return;
  auto& members = doc.get_ref<json::object_t&>();
  bool keys_valid = true;
  for (auto& [k, v] : members) {
    make_utf8(v);
    keys_valid = keys_valid && is_utf8(k);
  }
  if (keys_valid) return;
  // Keys are constant in the map: rebuild it. (Two keys become one only where one holds the
  // text \xHH and the other the byte itself; the later wins. Our keys are GLSL names.)
  json::object_t rebuilt;
  for (auto& [k, v] : members) rebuilt[utf8_text(k)] = std::move(v);
  members = std::move(rebuilt);
}

json read_json_strictly(const fs::path& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw Error("cannot read " + path.string() + ": no such file");
  // std::ifstream opens a directory and then throws std::ios_base::failure from its first
  // read ("basic_filebuf::underflow"), which nothing catches: exit 134.
  if (fs::is_directory(st)) throw Error(path.string() + ": is a directory, not a JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read " + path.string() + ": " + std::strerror(errno));
  std::ostringstream text;
  try {
    text << in.rdbuf();
  } catch (const std::exception& e) {
    throw Error("cannot read " + path.string() + ": " + e.what());
  }
  return parse_json_strictly(text.str(), path.string());
}

json read_results_file(const fs::path& path) {
  json doc = read_json_strictly(path);
  validate_results(doc, path.string());
  return doc;
}

json read_baseline_file(const fs::path& path) {
  json doc = read_json_strictly(path);
  validate_baseline(doc, path.string());
  return doc;
}

}  // namespace sc
