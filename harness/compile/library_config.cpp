#include "harness/compile/library_config.h"

#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "harness/core/error.h"

namespace sc {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw Error(source_ + ": " + (where.empty() ? "" : where + ": ") + what);
  }
  void only(const json& o, const std::string& where, const std::set<std::string>& keys) const {
    if (!o.is_object()) fail(where, "expected an object, got " + o.dump());
    for (const auto& [k, v] : o.items())
      if (!keys.count(k)) fail(where.empty() ? k : where + "." + k, "unknown key (a typo would be a setting not applied)");
  }
  std::string text(const json& v, const std::string& where) const {
    if (!v.is_string() || v.get<std::string>().empty()) fail(where, "expected a non-empty string, got " + v.dump());
    return v.get<std::string>();
  }
  const json& member(const json& o, const std::string& key, const std::string& where, json::value_t type) const {
    static const json none;
    if (!o.contains(key)) return none;
    const json& v = o[key];
    if (v.type() != type) fail(where.empty() ? key : where + "." + key, "expected " + std::string(type == json::value_t::object ? "an object" : "an array") + ", got " + v.dump());
    return v;
  }

 private:
  std::string source_;
};

}  // namespace

LibraryConfig LibraryConfig::read(const fs::path& root) {
  LibraryConfig c;
  const fs::path p = root / kFileName;
  std::error_code ec;
  if (!fs::exists(p, ec)) return c;
  c.path = p;
  std::ifstream in(p, std::ios::binary);
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(p.string() + " is not JSON: " + e.what());
  }
  const Reader r(p.string());
  r.only(doc, "", {"format", "version", "name", "include_dirs", "files", "functions", "exclude", "domains"});
  if (doc.value("format", "") != "shaderconf-library") r.fail("format", "expected \"shaderconf-library\"");
  if (!doc.contains("version") || !doc["version"].is_number_integer() || doc["version"].get<int>() != kVersion)
    r.fail("version", "expected " + std::to_string(kVersion) + " (the version this shaderconf reads)");
  if (doc.contains("name")) c.name = r.text(doc["name"], "name");
  const json& dirs = r.member(doc, "include_dirs", "", json::value_t::array);
  for (size_t i = 0; i < dirs.size(); ++i) {
    const std::string where = "include_dirs[" + std::to_string(i) + "]";
    fs::path d = r.text(dirs[i], where);
    if (d.is_relative()) d = root / d;
    if (!fs::is_directory(d, ec)) r.fail(where, d.string() + " is not a directory");
    c.include_dirs.push_back(fs::weakly_canonical(d, ec));
  }
  for (const auto& [file, spec] : r.member(doc, "files", "", json::value_t::object).items()) {
    const std::string where = "files." + file;
    r.only(spec, where, {"defines", "includes"});
    File f;
    for (const auto& [name, value] : r.member(spec, "defines", where, json::value_t::object).items())
      f.defines.emplace_back(name, value.is_string() ? value.get<std::string>() : r.text(value, where + ".defines." + name));
    const json& incs = r.member(spec, "includes", where, json::value_t::array);
    for (size_t i = 0; i < incs.size(); ++i) f.includes.push_back(r.text(incs[i], where + ".includes[" + std::to_string(i) + "]"));
    c.files[file] = std::move(f);
  }
  for (const auto& [fn, spec] : r.member(doc, "functions", "", json::value_t::object).items()) {
    r.only(spec, "functions." + fn, {"file"});
    if (!spec.contains("file")) r.fail("functions." + fn, "expected {\"file\": \"...\"}");
    c.function_files[fn] = r.text(spec["file"], "functions." + fn + ".file");
  }
  for (const auto& [fn, why] : r.member(doc, "exclude", "", json::value_t::object).items())
    c.excluded[fn] = r.text(why, "exclude." + fn + " (the reason)");
  for (const auto& [fn, params] : r.member(doc, "domains", "", json::value_t::object).items()) {
    if (!params.is_object()) r.fail("domains." + fn, "expected an object of parameters, got " + params.dump());
    for (const auto& [param, spec] : params.items()) {
      const std::string where = "domains." + fn + "." + param;
      ParamDomain d;
      if (spec.is_array()) {
        if (spec.size() != 2 || !spec[0].is_number() || !spec[1].is_number() || !(spec[0].get<double>() <= spec[1].get<double>()))
          r.fail(where, "expected [lo, hi] with lo <= hi, got " + spec.dump());
        d = {ParamDomain::range, spec[0].get<double>(), spec[1].get<double>()};
      } else if (spec == "unit") {
        d = {ParamDomain::range, 0, 1};
      } else if (spec == "unit-vector") {
        d.kind = ParamDomain::unit_vector;
      } else if (spec == "full") {
        d.kind = ParamDomain::full;
      } else {
        r.fail(where, "expected [lo, hi], \"unit\", \"unit-vector\" or \"full\", got " + spec.dump());
      }
      c.domains[fn][param] = d;
    }
  }
  return c;
}

}  // namespace sc
