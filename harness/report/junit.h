// JUnit XML for CI systems that read it (one <testcase> per function under test). The format
// is the one Jenkins, GitLab and GitHub annotators (action-junit-report, mikepenz) agree on:
// <testsuites><testsuite> with tests/failures/errors/skipped counts and <properties>,
// <failure> or <error> carrying the failure report as text, <skipped> for what did not run.
//
// One file holds one <testsuite> named after its driver ("shaderconf MESA_LLVMPIPE"), so that
// the reports of two drivers imported into one CI view do not collide. Test cases:
//   classname  the library file without its extension, directories as dots
//              (junit_classname: "common/brdf.glsl" -> "common.brdf"): readers split the
//              classname at its last dot into package and class, and "common/brdf.glsl" became
//              package "common/brdf", class "glsl"; now the package is the directory.
//   name       the function id.
//   file/line  the library file's path relative to its repository (what annotators resolve)
//              and the line of the function's definition, where known.
//   flaky      a <failure type="flaky"> whose message starts with "flaky": a failure (never
//              a pass) that a reader can tell from a plain one.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sc {

struct JUnitCase {
  std::string classname;  // junit_classname(file): "common.brdf"
  std::string name;       // the function id
  double time_s = 0;
  // "pass", "fail" (a <failure>), "flaky" (a <failure type="flaky">), "skipped" (a <skipped>),
  // anything else an <error>
  std::string outcome;
  std::string message;    // one line
  std::string details;    // the whole report
  std::string file;       // "" for none
  int line = 0;           // 0 for unknown
};

struct JUnitSuite {
  std::string name;       // "shaderconf MESA_LLVMPIPE"
  std::string timestamp;  // ISO 8601
  std::vector<std::pair<std::string, std::string>> properties;  // in this order
};

std::string junit_xml(const JUnitSuite& suite, const std::vector<JUnitCase>& cases);
// A suite without properties.
std::string junit_xml(const std::string& suite, const std::vector<JUnitCase>& cases, const std::string& timestamp);
// Text for XML and HTML alike: the five markup characters as references, invalid UTF-8 as
// text, XML 1.0's forbidden control characters dropped (JUnit and the dashboard).
std::string xml_escape(const std::string& s);
// "common/brdf.glsl" -> "common.brdf"; other dots become '_' so that only directories split.
std::string junit_classname(const std::string& library_file);

}  // namespace sc
