#include "harness/report/coverage.h"

#include "harness/report/schema.h"

#include <algorithm>
#include <set>

namespace sc {

Coverage coverage_of(const LibraryIndex& index, const std::vector<FunctionUnderTest>& declared) {
  std::set<std::string> covered;
  for (const auto& f : declared) covered.insert(f.function);
  Coverage c;
  for (const auto& [name, defs] : index.all()) {
    ++c.defined;
    if (covered.count(name)) {
      ++c.tested;
      continue;
    }
    for (const auto& d : defs) c.untested.push_back({name, d.file, d.line});
  }
  std::sort(c.untested.begin(), c.untested.end(), [](const Coverage::Untested& a, const Coverage::Untested& b) {
    return a.file != b.file ? a.file < b.file : a.line < b.line;
  });
  return c;
}

nlohmann::json Coverage::to_json() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& u : untested) {
    list.push_back({{"function", u.function}, {"file", u.file}, {"line", u.line}});
    if (!u.why.empty()) list.back()["why"] = u.why;
  }
  nlohmann::json out = {{"defined", defined}, {"tested", tested}, {"untested", list}};
  make_utf8(out);  // the files are paths: bytes, written as valid UTF-8 (schema.h, utf8_text)
  return out;
}

std::string Coverage::summary() const {
  std::string s = "coverage: " + std::to_string(tested) + " of " + std::to_string(defined) +
                  " functions the library defines are under test";
  if (untested.empty()) return s;
  s += "; untested:";
  size_t shown = 0;
  for (const auto& u : untested) {
    if (++shown > 12) {
      s += " and " + std::to_string(untested.size() - 12) + " more (shaderconf coverage)";
      break;
    }
    s += " " + u.function;
  }
  return s;
}

}  // namespace sc
