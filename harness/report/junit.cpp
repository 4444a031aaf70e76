#include "harness/report/junit.h"

#include <sstream>

#include "harness/report/schema.h"

namespace sc {

std::string xml_escape(const std::string& s) {
  std::string out;
  // The file is declared UTF-8, and a parser refuses the whole report at one invalid byte (a
  // path's, a message quoting one): those are written as text (schema.h, utf8_text).
  for (unsigned char c : utf8_text(s)) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;  // HTML 4 has no &apos;: the dashboard escapes with this too
      case '\n': case '\t': out += char(c); break;
      case '\r': out += "&#13;"; break;
      default:
        // XML 1.0 has no other control characters, escaped or not.
        if (c >= 0x20) out += char(c);
    }
  }
  return out;
}

std::string junit_classname(const std::string& library_file) {
  std::string stem = library_file;
  const size_t slash = stem.rfind('/'), dot = stem.rfind('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash + 1)) stem.erase(dot);
  for (char& c : stem) c = c == '/' ? '.' : c == '.' ? '_' : c;
  return stem;
}

std::string junit_xml(const std::string& suite, const std::vector<JUnitCase>& cases, const std::string& timestamp) {
  return junit_xml(JUnitSuite{suite, timestamp, {}}, cases);
}

std::string junit_xml(const JUnitSuite& suite, const std::vector<JUnitCase>& cases) {
  size_t failures = 0, errors = 0, skipped = 0;
  double total = 0;
  for (const auto& c : cases) {
    failures += c.outcome == "fail" || c.outcome == "flaky";
    skipped += c.outcome == "skipped";
    errors += c.outcome != "pass" && c.outcome != "fail" && c.outcome != "flaky" && c.outcome != "skipped";
    total += c.time_s;
  }
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites tests=\"" << cases.size() << "\" failures=\"" << failures
    << "\" errors=\"" << errors << "\" skipped=\"" << skipped << "\" time=\"" << total << "\">\n  <testsuite name=\""
    << xml_escape(suite.name) << "\" tests=\"" << cases.size() << "\" failures=\"" << failures << "\" errors=\"" << errors
    << "\" skipped=\"" << skipped << "\" time=\"" << total
    << "\" timestamp=\"" << xml_escape(suite.timestamp) << "\">\n";
  if (!suite.properties.empty()) {
    s << "    <properties>\n";
    for (const auto& [k, v] : suite.properties)
      s << "      <property name=\"" << xml_escape(k) << "\" value=\"" << xml_escape(v) << "\"/>\n";
    s << "    </properties>\n";
  }
  for (const auto& c : cases) {
    s << "    <testcase classname=\"" << xml_escape(c.classname) << "\" name=\"" << xml_escape(c.name) << "\" time=\""
      << c.time_s << "\"";
    if (!c.file.empty()) s << " file=\"" << xml_escape(c.file) << "\"";
    if (c.line > 0) s << " line=\"" << c.line << "\"";
    if (c.outcome == "pass") {
      s << "/>\n";
      continue;
    }
    if (c.outcome == "skipped") {
      s << ">\n      <skipped message=\"" << xml_escape(c.message) << "\"/>\n    </testcase>\n";
      continue;
    }
    const bool failure = c.outcome == "fail" || c.outcome == "flaky";
    const char* tag = failure ? "failure" : "error";
    // A flaky case's message says so first, whatever its caller wrote.
    const std::string message =
        c.outcome == "flaky" && c.message.rfind("flaky", 0) != 0 ? "flaky: " + c.message : c.message;
    s << ">\n      <" << tag << " message=\"" << xml_escape(message) << "\" type=\"" << xml_escape(c.outcome) << "\">"
      << xml_escape(c.details) << "</" << tag << ">\n    </testcase>\n";
  }
  s << "  </testsuite>\n</testsuites>\n";
  return s.str();
}

}  // namespace sc
