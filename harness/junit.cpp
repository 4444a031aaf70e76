#include "harness/junit.h"

#include <sstream>

namespace sc {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      case '\n': case '\t': out += char(c); break;
      case '\r': out += "&#13;"; break;
      default:
        // XML 1.0 has no other control characters, escaped or not.
        if (c >= 0x20) out += char(c);
    }
  }
  return out;
}

std::string junit_xml(const std::string& suite, const std::vector<JUnitCase>& cases, const std::string& timestamp) {
  size_t failures = 0, errors = 0, skipped = 0;
  double total = 0;
  for (const auto& c : cases) {
    failures += c.outcome == "fail";
    skipped += c.outcome == "skipped";
    errors += c.outcome != "pass" && c.outcome != "fail" && c.outcome != "skipped";
    total += c.time_s;
  }
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites tests=\"" << cases.size() << "\" failures=\"" << failures
    << "\" errors=\"" << errors << "\" skipped=\"" << skipped << "\" time=\"" << total << "\">\n  <testsuite name=\""
    << xml_escape(suite) << "\" tests=\"" << cases.size() << "\" failures=\"" << failures << "\" errors=\"" << errors
    << "\" skipped=\"" << skipped << "\" time=\"" << total
    << "\" timestamp=\"" << xml_escape(timestamp) << "\">\n";
  for (const auto& c : cases) {
    s << "    <testcase classname=\"" << xml_escape(c.classname) << "\" name=\"" << xml_escape(c.name) << "\" time=\""
      << c.time_s << "\"";
    if (c.outcome == "pass") {
      s << "/>\n";
      continue;
    }
    if (c.outcome == "skipped") {
      s << ">\n      <skipped message=\"" << xml_escape(c.message) << "\"/>\n    </testcase>\n";
      continue;
    }
    const char* tag = c.outcome == "fail" ? "failure" : "error";
    s << ">\n      <" << tag << " message=\"" << xml_escape(c.message) << "\" type=\"" << xml_escape(c.outcome) << "\">"
      << xml_escape(c.details) << "</" << tag << ">\n    </testcase>\n";
  }
  s << "  </testsuite>\n</testsuites>\n";
  return s.str();
}

}  // namespace sc
