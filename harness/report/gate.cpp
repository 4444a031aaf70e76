#include "harness/report/gate.h"
#include "harness/report/junit.h"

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
#include "harness/report/anchor.h"
#include "harness/core/error.h"
#include "harness/report/schema.h"

namespace sc {

namespace {

using nlohmann::json;

std::string name_of(const std::string& path, const char* kind) { return path.empty() ? kind : path; }

// A value quoted in a message (dump() would throw on a string that is not UTF-8).
std::string quoted(const json& v) { return v.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 60); }

// The readers below run on validated documents (harness/report/schema.h): a field they read is
// present where required and a non-negative JSON integer where it is a count.
uint64_t u64(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) return 0;
  if (it->is_number_unsigned()) return it->get<uint64_t>();
  // Never a float: converting one out of range to an integer is undefined behaviour.
  return it->is_number_integer() && it->get<int64_t>() >= 0 ? uint64_t(it->get<int64_t>()) : 0;
}
uint64_t stat(const json& f, const char* key) {
  const auto it = f.find("stats");
  return it != f.end() ? u64(*it, key) : 0;
}
std::string verdict_of(const json& f) { return f.value("verdict", "missing"); }

// A record's verdict, with a flaky repeat counted as not passing.
bool passes(const json& f) { return verdict_of(f) == "pass" && !f.value("flaky", false); }
// A function the judged library does not define (`missing`, harness/compile/library_index.h)
// is not a wrong library: a baseline may record it, and the gate holds it there. Becoming
// missing (a function the baseline judged) is worse; staying missing is not.
// `skipped` (a function needing a stage the run's kernels lack) is held the same way.
bool is_missing(const json& f) {
  return (verdict_of(f) == "missing" || verdict_of(f) == "skipped") && f.contains("verdict");
}

// A record whose statistics measure something: the judge ran over its values.
bool judged(const json& f) { return verdict_of(f) == "pass" || verdict_of(f) == "fail"; }

std::string num(uint64_t x) { return std::to_string(x); }
std::string signed_diff(uint64_t before, uint64_t after) {
  return after >= before ? "+" + num(after - before) : "-" + num(before - after);
}

std::string pad(const std::string& s, size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }

// A path or file name as Markdown code when it is made of ordinary path characters; anything
// else (a backtick would end the code span, and backslash escapes do not work inside one) as
// escaped text.
std::string md_code(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum((unsigned char)c) || c == '_' || c == '.' || c == '/' || c == '-' || c == '+';
  });
  return plain ? "`" + s + "`" : md_escape(s);
}

std::optional<double> dispatch_of(const json& f) {
  const auto it = f.find("dispatch_s");
  if (it == f.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, s < 10 ? "%.3g s" : "%.0f s", s);
  return buf;
}

// The per-function record of the baseline: the results record without inputs, timings other
// than the dispatch and machine paths.
json baseline_record(const json& f) {
  json r = json::object();
  for (const char* k : {"function", "id", "file", "samples", "values", "stats", "histogram", "allowed",
                        "failed", "failed_nonfinite", "verdict", "spec_verdict"})
    if (f.contains(k)) r[k] = f[k];
  if (f.contains("strict") && f["strict"].is_object())
    for (const char* k : {"verdict", "failed", "values"})
      if (f["strict"].contains(k)) r["strict"][k] = f["strict"][k];
  if (f.contains("derived") && f["derived"].is_object()) {
    const json& d = f["derived"];
    for (const char* k : {"verdict", "failed", "values"})
      if (d.contains(k)) r["derived"][k] = d[k];
    if (d.contains("port") && d["port"].is_object())
      for (const char* k : {"verdict", "failed", "values"})
        if (d["port"].contains(k)) r["derived"]["port"][k] = d["port"][k];
  }
  if (f.contains("judged_by")) r["judged_by"] = f["judged_by"];
  if (f.value("flaky", false)) r["flaky"] = true;
  if (const auto t = dispatch_of(f)) r["dispatch_s"] = *t;
  return r;
}

// The derived reference's part of a record (issue 27): "derived" and "derived.port", or null.
const json* derived_part(const json& a, bool port) {
  const auto d = a.find("derived");
  if (d == a.end() || !d->is_object()) return nullptr;
  if (!port) return &*d;
  const auto q = d->find("port");
  return q != d->end() && q->is_object() ? &*q : nullptr;
}

// Why a verdict is what it is: the spec judge's count, the strict judge's where it ran.
std::string verdict_note(const json& a) {
  if (verdict_of(a) == "error") return "error: " + a.value("error", std::string());
  if (is_missing(a)) return verdict_of(a) + ": " + a.value("error", std::string());
  // Which maths disagreed comes first: the code with its port (then the port's judge fails a
  // faithful driver too), the driver with the code's own rules, the driver with the port's.
  std::string s;
  const auto add = [&](const std::string& part) { s += (s.empty() ? "" : "; ") + part; };
  if (const json* q = derived_part(a, true); q && q->value("verdict", "") == "fail")
    add("the code and its port compute different maths on " + num(u64(*q, "failed")) + " of " +
        num(u64(*q, "values")) + " values");
  if (const json* d = derived_part(a, false); d && d->value("verdict", "") == "fail")
    add(num(u64(*d, "failed")) + " of " + num(u64(*d, "values")) +
        " values outside the sets derived from the code (the driver is outside the rules for this code)");
  if (a.contains("spec_verdict") || !a.contains("derived") || u64(a, "failed") > 0)
    add(num(u64(a, "failed")) + " of " + num(u64(a, "values")) + " values outside the allowed set");
  if (a.contains("strict") && a["strict"].is_object() && a["strict"].value("verdict", "") == "fail")
    add("strict judge: " + num(u64(a["strict"], "failed")) + " of " + num(u64(a["strict"], "values")) +
        " values differ from the formula evaluated as written");
  return s;
}

// A string field of an unvalidated part of a record (worst[] is not checked field by field).
std::string str_of(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) return {};
  return it->is_string() ? it->get<std::string>() : quoted(*it);
}

// One value of a record's worst list as the comment and the dashboard quote it: inputs and GPU
// value in hex as recorded, the reference in decimal, the allowed set where the list keeps one.
GateSample sample_from(const json& w, const char* source) {
  GateSample g;
  g.source = source;
  g.inputs = recorded_inputs(w);
  g.gpu = str_of(w, "gpu");
  if (const auto r = w.find("reference"); r != w.end() && r->is_number()) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", r->get<double>());
    g.reference = buf;
  } else {
    g.reference = str_of(w, "reference");
  }
  // largest_errors records no allowed set (Judgement::add_stat): its zeros would mislead.
  if (const auto al = w.find("allowed"); g.source != "largest_errors" && al != w.end() && al->is_array() && al->size() == 2) {
    g.allowed_lo = (*al)[0].is_string() ? (*al)[0].get<std::string>() : quoted((*al)[0]);
    g.allowed_hi = (*al)[1].is_string() ? (*al)[1].get<std::string>() : quoted((*al)[1]);
  }
  g.ulps_from_reference = u64(w, "ulps_from_reference");
  g.component = u64(w, "component");
  return g;
}

// A link target in Markdown: characters that would end it or break it percent-encoded.
std::string md_url(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c <= 0x20 || c == '(' || c == ')' || c == '<' || c == '>' || c == '"' || c == '`' || c == '\\' || c >= 0x7f) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out;
}

std::string opt_num(const std::optional<uint64_t>& x) { return x ? num(*x) : "-"; }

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

// Where a function is defined, for a message: "glsl/common/brdf.glsl:40".
std::string where(const GateFunction& g) {
  const std::string& file = g.path.empty() ? g.file : g.path;
  return file.empty() ? std::string("an unknown place") : file + (g.line > 0 ? ":" + std::to_string(g.line) : "");
}

// Text as one Markdown code span where it can be one (no backtick, no line break: nothing in
// it is then read as Markdown), else escaped text.
std::string md_span(const std::string& s) {
  const std::string t = utf8_text(s);
  if (t.empty() || t.find_first_of("`\n\r") != std::string::npos) return md_escape(t);
  return "`" + t + "`";
}

// The call of one recorded value, every input in hex and decimal, in the signature's order:
// "D_GGX(NdotH=0x39a3ebf2 (0.000312655757), roughness=0x33800000 (5.96046448e-08))".
std::string call_of(const std::string& id, const GateSample& w) {
  std::string in;
  for (size_t i = 0; i < w.inputs.size(); ++i)
    in += (i ? ", " : "") + w.inputs[i].first + "=" + hex_and_decimal(w.inputs[i].second);
  return id + "(" + in + ")" + (w.component ? "[" + num(w.component) + "]" : "");
}

// What the value broke, by the list it comes from (worst_samples): which rule and whose set.
std::string rule_of(const GateSample& w) {
  if (w.source == "port")
    return "the port's exact value (\"GPU\" here) lies outside the set derived from the code's SPIR-V: the code and "
           "its port compute different maths";
  if (w.source == "derived")
    return "the GPU value lies outside the set derived from the code's own SPIR-V under precision.md: the driver is "
           "outside the rules for this code";
  if (w.source == "worst") return "the GPU value lies outside the allowed set of the port's reference under precision.md";
  if (w.source == "strict")
    return "strict judge: the value of the formula as written (lavapipe, SignedZeroInfNanPreserve) differs from the "
           "float port's";
  if (w.source == "against") return "the GPU value lies outside the set derived from the old code";
  return "no value left its allowed set; this is the value farthest from the reference, what the max and p99.9 ULP "
         "rules measure";
}

// A word for a POSIX shell: as it is where it holds only characters no shell treats
// specially, else in single quotes (a quote inside as '\'').
std::string shell_word(const std::string& w) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return std::isalnum((unsigned char)c) || std::string_view("_./=,:+-@%").find(c) != std::string_view::npos;
  });
  if (plain) return w;
  std::string out = "'";
  for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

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

}  // namespace

std::vector<std::pair<std::string, std::string>> recorded_inputs(const json& value) {
  std::vector<std::pair<std::string, std::string>> out;
  const auto in = value.find("inputs");
  if (in == value.end()) return out;
  const auto text = [](const json& v) { return v.is_string() ? v.get<std::string>() : quoted(v); };
  if (in->is_array()) {
    for (const auto& i : *in)
      if (i.is_object()) out.emplace_back(i.contains("name") ? text(i["name"]) : "?", i.contains("bits") ? text(i["bits"]) : "?");
  } else if (in->is_object()) {
    // Version 1: by name, sorted; the signature's order is not in the document.
    for (const auto& [name, v] : in->items()) out.emplace_back(name, text(v));
  }
  return out;
}

std::vector<GateSample> worst_samples(const json& record, size_t most) {
  const json none;
  const auto strict = record.find("strict");
  const json& strict_worst =
      strict != record.end() && strict->is_object() && strict->contains("worst") ? (*strict)["worst"] : none;
  const auto list = [&](const char* key) -> const json& {
    const auto it = record.find(key);
    return it != record.end() ? *it : none;
  };
  const auto worst_of = [&](const json* part) -> const json& {
    return part && part->contains("worst") ? (*part)["worst"] : none;
  };
  std::vector<GateSample> out;
  // The port-against-code list first: where the code's maths differ from the port's, that is
  // the input to look at, and the others follow from it.
  for (const auto& [source, l] : {std::pair<const char*, const json*>{"port", &worst_of(derived_part(record, true))},
                                  std::pair<const char*, const json*>{"derived", &worst_of(derived_part(record, false))},
                                  std::pair<const char*, const json*>{"worst", &list("worst")},
                                  std::pair<const char*, const json*>{"strict", &strict_worst},
                                  std::pair<const char*, const json*>{"largest_errors", &list("largest_errors")}}) {
    if (!l->is_array() || l->empty()) continue;
    // One list, the first that has a value: mixing a failed value with a passing one's
    // largest error would misstate what the worst input is.
    for (const auto& w : *l)
      if (w.is_object() && out.size() < most) out.push_back(sample_from(w, source));
    if (!out.empty()) break;
  }
  return out;
}

std::string hex_and_decimal(const std::string& bits) {
  const bool hex = bits.size() > 2 && bits.size() <= 10 && bits[0] == '0' && bits[1] == 'x' &&
                   std::all_of(bits.begin() + 2, bits.end(), [](char c) { return std::isxdigit((unsigned char)c); });
  if (!hex) return bits;
  const float f = std::bit_cast<float>(uint32_t(std::stoul(bits.substr(2), nullptr, 16)));
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g", double(f));
  return bits + " (" + buf + ")";
}

std::string reproduce_command(const std::string& library_root, const std::string& driver_key, const std::string& device,
                              const std::string& id, const std::vector<std::pair<std::string, std::string>>& inputs) {
  std::string cmd = "shaderconf run";
  if (!library_root.empty()) {
    // The library at the top of its repository is "." (repository_relative looks for the
    // repository above the path, and would name the directory itself).
    std::error_code ec;
    const std::string root = std::filesystem::exists(std::filesystem::path(library_root) / ".git", ec)
                                 ? "."
                                 : repository_relative(library_root, std::filesystem::path(library_root).filename().string());
    cmd += " --library-root " + shell_word(root.empty() ? "." : root);
  }
  // lavapipe is the default device; another driver's value is reproduced on that driver.
  if (driver_key != "MESA_LLVMPIPE" && !device.empty()) cmd += " --device " + shell_word(device);
  cmd += " --filter " + shell_word(id);
  if (!inputs.empty()) {
    std::string in;
    for (size_t i = 0; i < inputs.size(); ++i) in += (i ? "," : "") + inputs[i].first + "=" + inputs[i].second;
    cmd += " --inputs " + shell_word(in);
  }
  return cmd;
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

std::string md_escape(const std::string& s) {
  std::string out;
  // Bytes that are not UTF-8 (a path's) as text (schema.h, utf8_text): a comment is UTF-8.
  for (char c : utf8_text(s)) {
    if (c == '\n' || c == '\r') {
      out += ' ';
      continue;
    }
    if (c == '|' || c == '*' || c == '_' || c == '`' || c == '[' || c == ']' || c == '<' || c == '>' || c == '\\')
      out += '\\';
    out += c;
  }
  return out;
}

std::string GateSlack::describe() const {
  std::ostringstream s;
  s << "ceil(baseline x " << relative << ") ULP";
  if (relative > 0 && std::fabs(1 / relative - std::round(1 / relative)) < 1e-9)
    s << " (1/" << std::llround(1 / relative) << " of the baseline)";
  return s.str();
}

std::string driver_key(const json& results) {
  // Also called on documents nobody validated (the history's): every field is checked here.
  const json d = results.is_object() && results.contains("driver") ? results["driver"] : json::object();
  if (!d.is_object()) throw Error("driver: expected an object, got " + quoted(d));
  std::string id;
  if (const auto it = d.find("driver_id"); it != d.end()) {
    if (!it->is_string() || !valid_driver_id(it->get<std::string>()))
      throw Error("driver.driver_id: expected a Vulkan driver ID matching ^[A-Z0-9_]+$ (it names the baseline file), got " +
                  quoted(*it));
    id = it->get<std::string>();
  }
  if (!id.empty() && id != "OTHER") return id;
  const auto nit = d.find("driver_name");
  std::string name = nit != d.end() && nit->is_string() && !nit->get<std::string>().empty() ? nit->get<std::string>() : "unknown";
  name = "OTHER_" + name.substr(0, 64);
  for (char& c : name)
    if (!std::isalnum((unsigned char)c) && c != '_') c = '_';
  return name;
}

bool has_selection(const json& results) {
  return results.contains("selection") && results["selection"].is_object() && results["selection"].contains("functions");
}

std::vector<std::string> selected_ids(const json& results) {
  std::vector<std::string> ids;
  if (has_selection(results)) {
    for (const auto& id : results["selection"]["functions"]) ids.push_back(id.get<std::string>());
    return ids;
  }
  for (const auto& f : results.value("functions", json::array())) ids.push_back(f.value("id", ""));
  return ids;
}

json make_baseline(const json& results, const json& previous) {
  validate_results(results, "results");
  if (!previous.is_null()) {
    validate_baseline(previous, "previous baseline");
    if (driver_key(previous) != driver_key(results))
      throw Error("the previous baseline is of driver " + driver_key(previous) + ", the results of " + driver_key(results) +
                  ": a baseline holds one driver");
  }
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
  for (const auto& f : results["functions"]) {
    json r = baseline_record(f);
    // A recorded time that moved within a factor of kBaselineTimeKeep stays as it was: the
    // gate allows 8x, so noise of 2x is no news, and a baseline diff of 37 changed times in
    // every update would hide the change that matters.
    const std::string id = f["id"];
    if (previous.is_object() && previous["functions"].contains(id) && r.contains("dispatch_s")) {
      if (const auto before = dispatch_of(previous["functions"][id])) {
        const double now = r["dispatch_s"].get<double>();
        if (now <= *before * kBaselineTimeKeep && now * kBaselineTimeKeep >= *before) r["dispatch_s"] = *before;
      }
    }
    fns[id] = std::move(r);
  }
  json slack = {{"relative", kDefaultRelativeSlack},
                {"why", "the grid is deterministic, so run-to-run noise is zero; the slack is the "
                        "resolution of p99.9 above 4096 ULP (1/64-octave buckets)"}};
  if (previous.is_object() && previous.contains("slack")) slack = previous["slack"];
  json driver = results.contains("driver") ? results["driver"] : json::object();
  json from = {{"created", results.value("created", "")}, {"glslang", results.value("glslang", "")}};
  if (results.contains("git")) from["git"] = results["git"];
  json out = {{"format", "shaderconf-baseline"},
              {"version", kBaselineVersion},
              {"driver", driver},
              {"from_results", from},
              {"slack", slack},
              {"functions", fns}};
  // The library functions no declaration covered (results "coverage"), for `gate --untested`.
  if (results.contains("coverage") && results["coverage"].is_object()) {
    std::set<std::string> names;
    for (const auto& u : results["coverage"].value("untested", json::array()))
      if (u.is_object() && u.contains("function") && u["function"].is_string()) names.insert(u["function"].get<std::string>());
    out["untested"] = names;
  } else if (previous.is_object() && previous.contains("untested")) {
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
    const auto tb = dispatch_of(b), ta = dispatch_of(a);
    if (ta && !tb) parts.push_back("dispatch time recorded (" + seconds(*ta) + ")");
    else if (tb && !ta) parts.push_back("dispatch time dropped (the results have none)");
    else if (ta && tb && *ta != *tb) parts.push_back("dispatch " + seconds(*tb) + " -> " + seconds(*ta));
    json b_rest = b, a_rest = a;
    b_rest.erase("dispatch_s");
    a_rest.erase("dispatch_s");
    if (parts.empty() && a_rest != b_rest) parts.push_back("histogram or allowed-set statistics");
    if (parts.empty()) continue;
    std::string line = id + ": ";
    for (size_t i = 0; i < parts.size(); ++i) line += (i ? ", " : "") + parts[i];
    lines.push_back(line);
  }
  return lines;
}

GateReport gate(const json& baseline, const json& results, const std::string& baseline_path,
                const std::string& results_path, const std::string& since) {
  validate_baseline(baseline, name_of(baseline_path, "baseline"));
  validate_results(results, name_of(results_path, "results"));
  GateReport rep;
  const json drv = results.value("driver", json::object());
  rep.driver = drv.value("driver_name", "") + " " + drv.value("driver_info", "");
  rep.driver_key = driver_key(results);
  rep.device = drv.value("device", "");
  rep.baseline_path = baseline_path;
  if (!baseline_path.empty()) rep.baseline_display = repository_relative(baseline_path);
  rep.library_root = results.value("library_root", "");
  rep.since = since;
  rep.selected_nothing = has_selection(results) && selected_ids(results).empty();
  if (const auto g = results.find("git"); g != results.end() && g->is_object()) {
    if (const auto c = g->find("commit"); c != g->end() && c->is_string()) rep.commit = c->get<std::string>();
    if (const auto d = g->find("dirty"); d != g->end() && d->is_boolean()) rep.dirty = d->get<bool>();
  }
  if (baseline.contains("slack")) rep.slack.relative = baseline["slack"]["relative"].get<double>();
  const json bdrv = baseline.value("driver", json::object());
  // Another driver's statistics say nothing about this one's: comparing them would pass or
  // fail by accident.
  if (driver_key(baseline) != rep.driver_key)
    throw Error(name_of(baseline_path, "the baseline") + " is the baseline of driver " + driver_key(baseline) + ", " +
                name_of(results_path, "the results") + " are of driver " + rep.driver_key +
                ": gate against that driver's baseline (golden/baseline/" + rep.driver_key + ".json)");
  if (bdrv.value("driver_info", "") != drv.value("driver_info", ""))
    rep.notes.push_back("driver version differs: baseline " + bdrv.value("driver_info", "?") + ", results " +
                        drv.value("driver_info", "?") + " (update the baseline if the change is the driver's)");

  std::map<std::string, const json*> now;
  for (const auto& f : results["functions"]) now[f["id"].get<std::string>()] = &f;
  for (const auto& f : results["functions"]) {
    const auto a = f.find("against");
    if (a == f.end() || !a->is_object()) continue;
    GateReport::Against d;
    d.id = f["id"].get<std::string>();
    d.verdict = a->value("verdict", "");
    d.note = a->value("note", "");
    d.failed = u64(*a, "failed");
    d.values = u64(*a, "values");
    if (const auto w = a->find("worst"); w != a->end() && w->is_array() && !w->empty() && (*w)[0].is_object()) {
      d.worst = sample_from((*w)[0], "against");
      if (const auto c = (*w)[0].find("current_allowed"); c != (*w)[0].end()) {
        if (c->is_array() && c->size() == 2 && (*c)[0].is_string() && (*c)[1].is_string()) {
          d.current_lo = (*c)[0].get<std::string>();
          d.current_hi = (*c)[1].get<std::string>();
        } else {
          d.current_lo = d.current_hi = "any";
        }
      }
    }
    rep.against.push_back(std::move(d));
  }
  std::set<std::string> selected;
  for (const auto& id : selected_ids(results)) selected.insert(id);
  const json& base_fns = baseline["functions"];
  // Both sides of every function, for the comment's per-function change.
  for (const auto& [id, b] : base_fns.items()) {
    GateFunction& g = rep.functions[id];
    g.id = id;
    g.function = b.value("function", "");
    g.file = b.value("file", "");
    g.verdict_before = verdict_of(b);
    if (!judged(b)) continue;  // no numbers ("-"): a missing function's zeros are not its error
    g.max_before = stat(b, "max_ulp");
    g.p999_before = stat(b, "p999_ulp");
    g.failed_before = u64(b, "failed");
  }
  for (const auto& a : results["functions"]) {
    GateFunction& g = rep.functions[a["id"].get<std::string>()];
    g.id = a["id"].get<std::string>();
    if (a.contains("function")) g.function = a.value("function", "");
    // Where the function is now: a file renamed since the baseline is reported at its new path.
    if (!a.value("file", "").empty()) g.file = a.value("file", "");
    if (const auto t = a.find("wall_s"); t != a.end() && t->is_number()) g.wall_s = t->get<double>();
    g.verdict_after = a.value("flaky", false) ? "flaky" : verdict_of(a);
    if (judged(a)) {
      g.max_after = stat(a, "max_ulp");
      g.p999_after = stat(a, "p999_ulp");
      g.failed_after = u64(a, "failed");
    }
    if (auto w = worst_samples(a, 1); !w.empty()) g.worst = std::move(w.front());
  }

  for (auto& [id, g] : rep.functions) g.path = repository_path(rep.library_root, g.file);

  std::vector<GateChange> worse, better;
  for (const auto& [id, b] : base_fns.items()) {
    const std::string file = rep.functions[id].file;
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
    if (is_missing(a) && is_missing(b)) continue;  // absent from the library then and now
    const bool was_pass = passes(b), is_pass = passes(a);
    if (a.value("flaky", false)) {
      std::string vs;
      for (const auto& v : a.value("repeat_verdicts", json::array())) vs += (vs.empty() ? "" : ", ") + v.get<std::string>();
      worse.push_back({id, file, "flaky", verdict_of(b), verdict_of(a), "verdicts of identical runs differ: " + vs, true});
    } else if (was_pass && !is_pass) {
      worse.push_back({id, file, "verdict", verdict_of(b), verdict_of(a), verdict_note(a), true});
    } else if (!is_pass) {
      // A failure the baseline recorded (baseline update --accept-failures) is still one: a
      // green gate means every selected function passes.
      worse.push_back({id, file, "verdict", verdict_of(b), verdict_of(a),
                       verdict_note(a) + "; failing in the baseline too, which does not make it pass", true});
    } else if (!was_pass) {
      better.push_back({id, file, "verdict", verdict_of(b), verdict_of(a), "", false});
    }
    // The numbers of a record that judged nothing (missing, skipped, error: zeros, or what an
    // error left) are no measurement: a function that went missing would list its max and
    // p99.9 "dropping" to 0 as better, and one that came back would list its real error as
    // worse than the 0 before. Its verdict, compared above, says what changed.
    if (!judged(a) || !judged(b)) continue;
    const uint64_t bs = u64(b, "samples"), as = u64(a, "samples");
    if (as < bs) worse.push_back({id, file, "samples", num(bs), num(as), signed_diff(bs, as) + " input points", true});
    else if (as > bs) better.push_back({id, file, "samples", num(bs), num(as), signed_diff(bs, as) + " input points", false});
    const uint64_t bn = stat(b, "nonfinite"), an = stat(a, "nonfinite");
    if (an > bn) worse.push_back({id, file, "non-finite", num(bn), num(an), signed_diff(bn, an) + " values", true});
    else if (an < bn) better.push_back({id, file, "non-finite", num(bn), num(an), signed_diff(bn, an) + " values", false});
    for (const auto& [key, label] : {std::pair{"max_ulp", "max ULP"}, std::pair{"p999_ulp", "p99.9 ULP"}}) {
      const uint64_t x = stat(b, key), y = stat(a, key), slack = rep.slack.allowed_growth(x);
      if (y > x && y - x > slack)
        worse.push_back({id, file, label, num(x), num(y), signed_diff(x, y) + " ULP, slack " + num(slack), true});
      else if (y < x)
        better.push_back({id, file, label, num(x), num(y), signed_diff(x, y) + " ULP", false});
    }
    // The time rule (gate.h): only where the baseline recorded a time.
    const auto tb = dispatch_of(b), ta = dispatch_of(a);
    if (tb && ta) {
      const double limit = time_limit(*tb, bs, as);
      if (*ta > limit) {
        char note[160];
        std::snprintf(note, sizeof note, "%.1fx the baseline's dispatch time, limit %s (8x + 0.5 s): an endless loop?",
                      *tb > 0 ? *ta / *tb : INFINITY, seconds(limit).c_str());
        worse.push_back({id, file, "time", seconds(*tb), seconds(*ta), note, true});
      }
    }
  }
  // In the results but not in the baseline: reported, and judged by their own verdict.
  for (const auto& a : results["functions"]) {
    const std::string id = a["id"];
    if (base_fns.contains(id)) continue;
    rep.added.push_back(id);
    if (!passes(a) && !is_missing(a))
      worse.push_back({id, a.value("file", ""), a.value("flaky", false) ? "flaky" : "verdict", "new", verdict_of(a),
                       verdict_note(a) + " (not in the baseline, judged by its own verdict)", true});
  }
  // Selected, but neither run nor known: a mistyped name must not pass as "nothing to compare".
  for (const auto& id : selected_ids(results))
    if (!now.count(id) && !base_fns.contains(id))
      worse.push_back({id, "", "function", "-", "missing",
                       "selected, but in neither the results nor the baseline (an unknown function?)", true});
  // An empty selection of gate --since is the changes' verdict, not a gate that lost its
  // functions: nothing they touch is judged, so nothing can be worse.
  if (rep.compared.empty() && !rep.nothing_affected())
    rep.failures.push_back("no function of the results was compared against the baseline (" +
                           std::to_string(base_fns.size()) + " functions in it, " +
                           std::to_string(results["functions"].size()) + " in the results): a gate that compares nothing passes nothing");
  rep.changes = std::move(worse);
  rep.changes.insert(rep.changes.end(), better.begin(), better.end());
  name_every_changed_function(rep);
  return rep;
}

std::vector<GateChange> new_untested(const json& baseline, const json& results) {
  // Checked here too, not only by gate(): the loops below trust coverage.untested to be an
  // array of named records (an object's members would be skipped, and the gate would pass).
  validate_baseline(baseline, "baseline");
  validate_results(results, "results");
  std::set<std::string> before;
  for (const auto& n : baseline.value("untested", json::array()))
    if (n.is_string()) before.insert(n.get<std::string>());
  std::vector<GateChange> out;
  if (!results.contains("coverage") || !results["coverage"].is_object()) {
    out.push_back({"(coverage)", "", "untested", "-", "-", "the results record no coverage (a run of an older shaderconf?)", true});
    return out;
  }
  for (const auto& u : results["coverage"].value("untested", json::array())) {
    if (!u.is_object() || !u.contains("function") || !u["function"].is_string()) continue;
    const std::string name = u["function"], file = u.value("file", "");
    if (before.count(name)) continue;
    const int line = u.value("line", 0);
    const std::string why = u.contains("why") && u["why"].is_string() ? u["why"].get<std::string>() : "";
    out.push_back({name, file, "untested", "-", "untested",
                   "defined at " + file + ":" + std::to_string(line) + ", new since the baseline; " + untested_advice(why),
                   true, line, why});
  }
  return out;
}

std::vector<GateChange> flakes(const json& first, const json& second, const std::string& first_path,
                               const std::string& second_path) {
  validate_results(first, name_of(first_path, "first results"));
  validate_results(second, name_of(second_path, "second results"));
  if (driver_key(first) != driver_key(second))
    throw Error(name_of(second_path, "the second results") + " are of driver " + driver_key(second) + ", not " +
                driver_key(first) + ": flakes compares two runs of one commit on one driver");
  std::map<std::string, const json*> other;
  for (const auto& f : second["functions"]) other[f["id"].get<std::string>()] = &f;
  std::vector<GateChange> out;
  for (const auto& a : first["functions"]) {
    const std::string id = a["id"], file = a.value("file", "");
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

std::string GateReport::table(const TerminalStyle& style) const {
  std::ostringstream s;
  s << "gate: " << driver << " (" << driver_key << ") against " << (baseline_path.empty() ? "the baseline" : baseline_path)
    << "\n      slack on max and p99.9: " << slack.describe() << "\n";
  for (const auto& n : notes) s << "note: " << n << "\n";
  for (const auto& f : failures) s << style.verdict("FAILED") << ": " << f << "\n";
  if (nothing_affected()) s << "nothing affected since " << since << ": no function under test to judge\n";
  // An untested function has no baseline and no value now: its row says "no test".
  const auto before_of = [](const GateChange& c) { return c.what == "untested" ? std::string() : c.before; };
  const auto after_of = [](const GateChange& c) { return c.what == "untested" ? std::string("no test") : c.after; };
  // Every column as wide as its longest cell, the header's included: a long function name
  // (get_shading_normal_bc5_texture, a renderer's longer ones) would push the rest out of line.
  size_t wid = 8, wfile = 4, wwhat = 4, wb = 8, wa = 3;
  for (const auto& c : changes) {
    wid = std::max(wid, c.id.size());
    wfile = std::max(wfile, c.file.size());
    wwhat = std::max(wwhat, c.what.size());
    wb = std::max(wb, before_of(c).size());
    wa = std::max(wa, after_of(c).size());
  }
  // A verdict cell in its colour (the word alone; the padding outside the colour).
  const auto cell = [&](const GateChange& c, const std::string& text, size_t w) {
    return c.what == "verdict" || c.what == "flaky" || c.what == "untested" || c.what == "function" ? style.verdict(text, w)
                                                                                                    : pad(text, w);
  };
  const std::vector<std::string> better_ids = better_functions();
  const size_t worse_count = worse_functions().size();
  for (const bool want_worse : {true, false}) {
    const size_t rules = want_worse ? worse() : better();
    if (rules == 0) continue;
    // Counted in functions, the rules they broke beside: "WORSE (3)" for one function that
    // broke three read as three functions.
    s << "\n"
      << (want_worse ? style.verdict("WORSE") + ": " + count_of(worse_count, "function") + ", " +
                           count_of(rules, "rule broken", "rules broken")
                     : style.verdict("better") + ": " + count_of(better_ids.size(), "function") + ", " +
                           count_of(rules, "change"))
      << "\n  " << pad("function", wid) << "  " << pad("file", wfile) << "  " << pad("what", wwhat) << "  "
      << pad("baseline", wb) << "  " << pad("now", wa) << "  change\n";
    for (const auto& c : changes)
      if (c.worse == want_worse)
        s << "  " << pad(c.id, wid) << "  " << pad(c.file, wfile) << "  " << pad(c.what, wwhat) << "  "
          << cell(c, before_of(c), wb) << "  " << cell(c, after_of(c), wa) << "  " << c.note << "\n";
  }
  if (!added.empty()) {
    s << "\nnew, not in the baseline (`shaderconf baseline update` adds them):";
    for (const auto& id : added) s << " " << id;
    s << "\n";
  }
  if (!not_run.empty()) {
    s << "\nnot run (" << (since.empty() ? "outside this run's selection" : "not affected by the changes since " + since) << "):";
    for (const auto& id : not_run) s << " " << id;
    s << "\n";
  }
  s << "\n" << count_of(compared.size(), "function") << " compared: " << worse_count << " worse, " << better_ids.size()
    << " better: " << style.verdict(failed() ? "GATE FAILED" : "gate passed") << "\n";
  return s.str();
}

std::string GateReport::junit(const std::string& timestamp) const {
  JUnitSuite suite{"shaderconf gate " + driver_key, timestamp,
                   {{"driver", driver_key}, {"driver_name", driver}, {"commit", commit}, {"dirty", dirty ? "true" : "false"},
                    {"baseline", baseline_display.empty() ? baseline_path : baseline_display}}};
  std::vector<JUnitCase> cases;
  for (const auto& [id, g] : functions) {
    JUnitCase c{junit_classname(g.file), id, g.wall_s, "pass", "", "", g.path.empty() ? g.file : g.path, g.line};
    std::string what;
    bool against_baseline = false;
    for (const auto& ch : changes)
      if (ch.worse && ch.id == id) {
        const bool untested = ch.what == "untested";
        against_baseline = against_baseline || !untested;
        what += what.empty() ? "" : "; ";
        // A function without a test has no "before" and "after", only where it is and why
        // nothing judges it.
        if (untested && !g.function.empty())
          what += "no test: " + id + " is defined at " + where(g) + "; " + untested_advice(ch.why);
        else if (untested)
          what += ch.note;
        else
          what += ch.what + " " + ch.before + " -> " + ch.after;
        c.details += untested ? "no test: " + (g.function.empty() ? ch.note : id + " is defined at " + where(g) + "; " +
                                                                            untested_advice(ch.why)) + "\n"
                              : ch.what + ": " + ch.before + " -> " + ch.after + (ch.note.empty() ? "" : " (" + ch.note + ")") + "\n";
      }
    if (!what.empty()) {
      c.outcome = "fail";
      c.message = (against_baseline ? "worse than the baseline: " : "") + what;
      if (g.worst) {
        // As the comment gives it: inputs in the signature's order, hex and decimal.
        const GateSample& w = *g.worst;
        c.details += "worst input: " + call_of(id, w) + ": GPU " + hex_and_decimal(w.gpu) +
                     (w.allowed_lo.empty() && w.allowed_hi.empty()
                          ? ""
                          : ", allowed [" + hex_and_decimal(w.allowed_lo) + ", " + hex_and_decimal(w.allowed_hi) + "]") +
                     ", reference " + w.reference + ", " + num(w.ulps_from_reference) + " ULP from the reference\n" +
                     "rule broken there: " + rule_of(w) + "\n" +
                     "reproduce: " + reproduce_command(library_root, driver_key, device, id, w.inputs) + "\n";
      }
    } else if (std::find(not_run.begin(), not_run.end(), id) != not_run.end()) {
      c.outcome = "skipped";
      c.message = since.empty() ? "not run: outside this run's selection (in the baseline)"
                                : "not run: not affected by the changes since " + since + " (in the baseline)";
    }
    cases.push_back(std::move(c));
  }
  for (const auto& f : failures) cases.push_back({"gate", "gate", 0, "error", f, f, "", 0});
  return junit_xml(suite, cases);
}

std::string GateReport::markdown(const std::string& dashboard_url, const CodeHost& host) const {
  std::ostringstream s;
  const auto link = [&](const std::string& id, const std::string& text) {
    return dashboard_url.empty() ? text : "[" + text + "](" + md_url(dashboard_url) + "#" + dashboard_anchor(id) + ")";
  };
  const auto count = [](size_t n, const char* what) { return count_of(n, what); };
  // A file and line as a reader of the repository names it, linked at the change's head
  // commit where the CI's environment says where that is.
  const auto file_link = [&](const GateFunction& g) {
    const std::string& file = g.path.empty() ? g.file : g.path;
    const std::string text = file + (g.line > 0 ? ":" + std::to_string(g.line) : "");
    const std::string url = host.file_url(file, g.line);
    return url.empty() ? md_span(text) : "[" + md_span(text) + "](" + md_url(url) + ")";
  };
  const std::vector<std::string> worse_ids = worse_functions();

  // The first line: what a reviewer needs from the notification alone.
  s << "### shaderconf gate ";
  if (!failed() && nothing_affected()) {
    // The same comment replaces a failing one of an earlier push: it must say why it passes.
    s << "passed: nothing affected since " << md_escape(since) << "\n\n"
      << "No function under test is affected by the changes since " << md_escape(since)
      << ": none was run, and the baseline's are unchanged.\n\n";
  } else if (!failed()) {
    s << "passed: " << count(compared.size(), "function") << " compared, none worse\n\n";
  } else if (!worse_ids.empty()) {
    s << "failed: " << count(worse_ids.size(), "function") << " got worse (";
    for (size_t i = 0; i < worse_ids.size() && i < 5; ++i) s << (i ? ", " : "") << md_escape(worse_ids[i]);
    s << (worse_ids.size() > 5 ? ", ...)" : ")") << "\n\n";
  } else {
    s << "failed: " << md_escape(failures.front()) << "\n\n";
  }

  s << "- driver: " << md_escape(driver) << " (" << md_code(driver_key) << ")\n";
  // A short commit, as code hosts abbreviate it; linked where the CI says where. Under a pull
  // request the job checks out the merge of the branch into its base, whose lines need not be
  // the branch's: the links go to the head the reviewer reads, and the line says both.
  s << "- commit: ";
  if (host.linked()) {
    s << "[" << md_code(host.head_sha.substr(0, 12)) << "](" << md_url(host.commit_url()) << ")";
    if (!commit.empty() && commit != host.head_sha)
      s << " (the change's head; the job judged its checkout " << md_code(commit.substr(0, 12))
        << ", the merge of the change into its target)";
  } else {
    s << (commit.empty() ? std::string("not recorded") : md_code(commit.substr(0, 12)));
  }
  s << (dirty ? " with uncommitted changes (a dirty tree)" : "") << "\n";
  if (!host.linked() && !host.note.empty()) s << "- links: none (" << md_escape(host.note) << ")\n";
  s << "- baseline: " << (baseline_display.empty() ? std::string("given in memory") : md_code(baseline_display))
    << "; slack on max and p99.9: " << md_escape(slack.describe()) << "\n";
  // In functions, as the heading counts them.
  s << "- " << count(compared.size(), "function") << " compared: " << worse_ids.size() << " worse, "
    << better_functions().size() << " better\n";
  // The default is no URL: a relative link in a pull-request comment resolves against the code
  // host's page, never the CI artifact, so it would be broken.
  if (dashboard_url.empty())
    s << "- dashboard: not linked; give `shaderconf gate --dashboard-url URL` where CI publishes it\n";
  s << "\n";
  for (const auto& n : notes) s << "> " << md_escape(n) << "\n\n";
  for (const auto& f : failures) s << "> **failed:** " << md_escape(f) << "\n\n";

  for (const auto& id : worse_ids) {
    const auto it = functions.find(id);
    const GateFunction* g = it == functions.end() ? nullptr : &it->second;
    s << "#### " << md_escape(id);
    if (g && !(g->path.empty() && g->file.empty())) s << " in " << file_link(*g);
    if (!dashboard_url.empty()) s << ": " << link(id, "dashboard panel");
    s << "\n\n";
    // A function without a test has no records to compare, only where it is defined.
    const bool under_test = std::any_of(changes.begin(), changes.end(), [&](const GateChange& c) {
      return c.worse && c.id == id && c.what != "untested";
    });
    if (g && under_test) {
      // Changed cells in bold.
      const auto row = [&](const char* label, const std::string& before, const std::string& after) {
        s << "| " << label << " | " << md_escape(before) << " | "
          << (before != after ? "**" + md_escape(after) + "**" : md_escape(after)) << " |\n";
      };
      s << "| | baseline | now |\n|---|---|---|\n";
      row("verdict", g->verdict_before, g->verdict_after);
      row("max ULP", opt_num(g->max_before), opt_num(g->max_after));
      row("p99.9 ULP", opt_num(g->p999_before), opt_num(g->p999_after));
      row("failed values", opt_num(g->failed_before), opt_num(g->failed_after));
      s << "\n";
    }
    for (const auto& c : changes)
      if (c.worse && c.id == id && c.what == "untested")
        // Where it is, why nothing judges it and what would, never "- -> untested".
        s << "- **no test**: " << (g && !g->function.empty() ? md_escape(id) + " is defined at " +
                                                                 (g->path.empty() && g->file.empty() ? "an unknown place" : file_link(*g)) +
                                                                 ", new since the baseline; " + md_escape(untested_advice(c.why))
                                                           : md_escape(c.note))
          << "\n";
      else if (c.worse && c.id == id)
        s << "- **" << md_escape(c.what) << "** " << md_escape(c.before) << " -> " << md_escape(c.after)
          << (c.note.empty() ? "" : ": " + md_escape(c.note)) << "\n";
    if (g && g->worst) {
      const GateSample& w = *g->worst;
      s << "\n"
        << (w.source == "port"      ? "Worst input where the code and its port differ (\"GPU\" is the port's value):"
            : w.source == "derived" ? "Worst input outside the sets derived from the code:"
            : w.source == "worst"   ? "Worst input (outside the allowed set):"
            : w.source == "strict"  ? "Worst input of the strict judge (differs from the formula as written):"
                                    : "Largest error (no value failed):")
        << "\n\n"
        << "- input: " << md_span(call_of(id, w)) << "\n"
        << "- GPU: " << md_span(hex_and_decimal(w.gpu));
      if (!w.allowed_lo.empty() || !w.allowed_hi.empty())
        s << ", allowed set [" << md_span(hex_and_decimal(w.allowed_lo)) << ", " << md_span(hex_and_decimal(w.allowed_hi))
          << "]";
      s << "; reference " << md_escape(w.reference) << ", " << w.ulps_from_reference << " ULP from the reference\n"
        << "- rule broken: " << md_escape(rule_of(w)) << "\n"
        << "- reproduce this input: " << md_span(reproduce_command(library_root, driver_key, device, id, w.inputs)) << "\n"
        << "- the whole function: " << md_span(reproduce_command(library_root, driver_key, device, id, {})) << "\n";
    }
    s << "\n";
  }

  // The differential judge, function by function: a refactor or a change of the maths.
  if (!against.empty()) {
    s << "#### Against the code at " << md_escape(since.empty() ? std::string("the old revision") : since) << "\n\n";
    for (const auto& a : against) {
      s << "- " << md_code(a.id) << ": ";
      if (a.verdict == "pass") {
        s << "within the rules of the old code (a refactor some conformant driver could have produced from it)\n";
      } else if (a.verdict == "fail") {
        s << "**changes the maths**: " << a.failed << " of " << a.values << " values outside the old code's sets";
        if (a.worst) {
          const GateSample& w = *a.worst;
          s << "; worst input " << md_span(call_of(a.id, w)) << ": GPU " << md_span(hex_and_decimal(w.gpu))
            << ", old code's set [" << md_span(hex_and_decimal(w.allowed_lo)) << ", " << md_span(hex_and_decimal(w.allowed_hi))
            << "]";
          if (!a.current_lo.empty())
            s << ", current code's " << (a.current_lo == "any" ? std::string("anything")
                                                             : "[" + md_code(a.current_lo) + ", " + md_code(a.current_hi) + "]");
        }
        s << "\n";
      } else {
        s << "not compared: " << md_escape(a.note) << "\n";
      }
    }
    s << "\n";
  }

  // The rest is folded: a reviewer opens it when needed. <summary> is HTML, where Markdown
  // escapes do not apply, so it carries only counts and fixed words.
  if (better() > 0) {
    s << "<details><summary>" << count(better(), "change") << " better (update the baseline to keep them)</summary>\n\n"
      << "| function | file | what | baseline | now | change |\n|---|---|---|---|---|---|\n";
    for (const auto& c : changes)
      if (!c.worse)
        s << "| " << link(c.id, md_escape(c.id)) << " | " << (c.file.empty() ? "" : md_code(c.file)) << " | "
          << md_escape(c.what) << " | " << md_escape(c.before) << " | " << md_escape(c.after) << " | " << md_escape(c.note)
          << " |\n";
    s << "\n</details>\n\n";
  }
  if (!added.empty()) {
    s << "<details><summary>" << count(added.size(), "new function") << ", not in the baseline "
      << "(<code>shaderconf baseline update</code> adds them)</summary>\n\n";
    for (const auto& id : added) s << "- " << link(id, md_escape(id)) << "\n";
    s << "\n</details>\n\n";
  }
  if (!not_run.empty()) {
    s << "<details><summary>" << count(not_run.size(), "function") << " not run ("
      << (since.empty() ? "outside this run's selection" : "not affected by the changes since the revision gated") << ")</summary>\n\n";
    for (const auto& id : not_run) s << "- " << md_escape(id) << "\n";
    s << "\n</details>\n";
  }
  return s.str();
}

}  // namespace sc
