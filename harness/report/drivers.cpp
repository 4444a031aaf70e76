#include "harness/report/drivers.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/schema.h"

namespace sc {

namespace {

std::string compact(double v) {
  char buf[32];
  if (v < 1e5) std::snprintf(buf, sizeof buf, "%.0f", v);
  else std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The driver's short name: the results file's driver_id ("MESA_LLVMPIPE", "NVIDIA_PROPRIETARY";
// validated as [A-Z0-9_]+, which needs no escaping: GitHub's Markdown takes no underscore inside
// a word for emphasis) and its version, which is what distinguishes two runs of one device.
std::string driver_label(const nlohmann::json& doc) {
  const auto d = doc.value("driver", nlohmann::json::object());
  return d.value("driver_id", std::string("?")) + " " + md_escape(d.value("driver_info", std::string()));
}

// A function id as a table cell: an identifier as it is (the table `shaderconf drivers` prints), anything else
// escaped.
std::string id_cell(const std::string& id) {
  const bool identifier = std::all_of(id.begin(), id.end(), [](char c) { return std::isalnum((unsigned char)c) || c == '_'; });
  return identifier ? id : md_escape(id);
}

}  // namespace

std::string driver_table_markdown(const std::vector<nlohmann::json>& results) {
  if (results.empty()) throw Error("drivers: no results files");
  std::vector<std::string> ids;  // first-seen order
  std::set<std::string> seen;
  std::vector<std::map<std::string, const nlohmann::json*>> by_id(results.size());
  for (size_t k = 0; k < results.size(); ++k) {
    validate_results(results[k], "drivers: document " + std::to_string(k + 1));
    for (const auto& f : results[k].at("functions")) {
      const std::string id = f.at("id").get<std::string>();
      if (seen.insert(id).second) ids.push_back(id);
      by_id[k][id] = &f;
    }
  }
  std::ostringstream s;
  s << "| function |";
  for (const auto& doc : results) {
    const std::string l = driver_label(doc);
    s << " " << l << " max | " << l << " p99.9 | " << l << " used |";
  }
  s << "\n|---|";
  for (size_t k = 0; k < results.size(); ++k) s << "--:|--:|--:|";
  s << "\n";
  for (const auto& id : ids) {
    s << "| " << id_cell(id) << " |";
    for (size_t k = 0; k < results.size(); ++k) {
      const auto it = by_id[k].find(id);
      if (it == by_id[k].end()) {
        s << " - | - | - |";
        continue;
      }
      const auto& f = *it->second;
      const std::string verdict = f.value("verdict", std::string("?"));
      const std::string mark = verdict == "pass" ? "" : " (" + verdict + ")";
      if (!f.contains("stats")) {
        s << " -" << mark << " | - | - |";
        continue;
      }
      const auto& st = f.at("stats");
      s << " " << compact(st.value("max_ulp", 0.0)) << mark << " | " << compact(st.value("p999_ulp", 0.0)) << " | ";
      if (f.contains("used")) s << f.at("used").value("p99_pct", 0.0) << "%";
      else s << "-";
      s << " |";
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace sc
