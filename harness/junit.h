// JUnit XML for CI systems that read it (one <testcase> per function under test). The format
// is the one Jenkins, GitLab and GitHub annotators agree on: <testsuites><testsuite> with
// tests/failures/errors counts, <failure> or <error> carrying the failure report as text.
#pragma once

#include <string>
#include <vector>

namespace sc {

struct JUnitCase {
  std::string classname;  // the library file: "common/brdf.glsl"
  std::string name;       // the function id
  double time_s = 0;
  std::string outcome;    // "pass", "fail" (a <failure>), "skipped" (a <skipped>), anything else an <error>
  std::string message;    // one line
  std::string details;    // the whole report
};

std::string junit_xml(const std::string& suite, const std::vector<JUnitCase>& cases, const std::string& timestamp);
std::string xml_escape(const std::string& s);

}  // namespace sc
