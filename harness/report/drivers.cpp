#include "harness/report/drivers.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/results_model.h"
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
std::string driver_label(const ResultsDocument& doc) {
  return doc.driver.driver_id.value_or("?") + " " + md_escape(doc.driver.driver_info);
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
  std::vector<ResultsDocument> docs;
  for (size_t k = 0; k < results.size(); ++k) docs.push_back(parse_results(results[k], "drivers: document " + std::to_string(k + 1)));
  std::vector<std::map<std::string, const FunctionRecord*>> by_id(docs.size());
  for (size_t k = 0; k < docs.size(); ++k)
    for (const auto& f : docs[k].functions) {
      if (seen.insert(f.id).second) ids.push_back(f.id);
      by_id[k][f.id] = &f;
    }
  std::ostringstream s;
  s << "| function |";
  for (const auto& doc : docs) {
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
      const FunctionRecord& f = *it->second;
      const std::string mark = f.verdict == Verdict::pass ? "" : std::string(" (") + to_string(f.verdict) + ")";
      // stats is required of every record (schema.h): a table cell without one is no longer
      // possible.
      s << " " << compact(double(f.stats.max_ulp)) << mark << " | " << compact(double(f.stats.p999_ulp)) << " | ";
      if (f.used_p99_pct) s << *f.used_p99_pct << "%";
      else s << "-";
      s << " |";
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace sc
