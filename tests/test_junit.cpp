// JUnit XML (harness/report/junit.h) as CI systems import it (issue 16): one suite named after the
// driver, <properties>, skipped cases, file and line for annotations, a classname that readers
// do not split at the file's extension, flaky as a failure of its own type. String checks of
// the XML, and end to end through `shaderconf run --junit`.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "harness/report/junit.h"
#include "tests/gpu_test.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

TEST(JUnit, ClassnameIsTheFileWithoutItsExtensionAndDirectoriesAsDots) {
  EXPECT_EQ(junit_classname("common/brdf.glsl"), "common.brdf");
  EXPECT_EQ(junit_classname("brdf.glsl"), "brdf");
  EXPECT_EQ(junit_classname("a/b.c/d.e.glsl"), "a.b_c.d_e");
  EXPECT_EQ(junit_classname("noext"), "noext");
  EXPECT_EQ(junit_classname("dir/.hidden"), "dir._hidden");
}

TEST(JUnit, SuitePropertiesFileLineFlakyAndSkipped) {
  JUnitSuite suite{"shaderconf MESA_LLVMPIPE", "2026-12-18T00:00:00Z",
                   {{"driver", "MESA_LLVMPIPE"}, {"commit", "abc<def"}, {"library_root", "/x/glsl"}}};
  std::vector<JUnitCase> cases = {
      {"common.brdf", "D_GGX", 0.5, "pass", "", "", "glsl/common/brdf.glsl", 21},
      {"common.brdf", "F_Schlick", 0.1, "flaky", "the verdict differs", "pass\nfail\n", "glsl/common/brdf.glsl", 30},
      {"common.brdf", "V_SmithGGX", 0.1, "fail", "7 values outside", "report", "glsl/common/brdf.glsl", 0},
      {"common.brdf", "Fd_Lambert", 0, "skipped", "not run: not selected", "", "", 0},
      {"common.brdf", "E", 0, "error", "boom", "", "", 0},
  };
  const std::string xml = junit_xml(suite, cases);
  EXPECT_NE(xml.find("<testsuites tests=\"5\" failures=\"2\" errors=\"1\" skipped=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<testsuite name=\"shaderconf MESA_LLVMPIPE\" tests=\"5\" failures=\"2\" errors=\"1\" skipped=\"1\""),
            std::string::npos)
      << xml;
  const auto props = xml.find("<properties>"), first_case = xml.find("<testcase ");
  ASSERT_NE(props, std::string::npos) << xml;
  EXPECT_LT(props, first_case) << "properties come before the test cases:\n" << xml;
  EXPECT_NE(xml.find("<property name=\"driver\" value=\"MESA_LLVMPIPE\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<property name=\"commit\" value=\"abc&lt;def\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<property name=\"library_root\" value=\"/x/glsl\"/>"), std::string::npos) << xml;

  const std::string ggx = testcase_of(xml, "D_GGX");
  EXPECT_EQ(attribute(ggx, "classname"), "common.brdf") << ggx;
  EXPECT_EQ(attribute(ggx, "file"), "glsl/common/brdf.glsl") << ggx;
  EXPECT_EQ(attribute(ggx, "line"), "21") << ggx;
  const std::string flaky = testcase_of(xml, "F_Schlick");
  EXPECT_NE(flaky.find("<failure message=\"flaky: the verdict differs\" type=\"flaky\">pass\nfail\n</failure>"),
            std::string::npos)
      << flaky;
  const std::string fail = testcase_of(xml, "V_SmithGGX");
  EXPECT_NE(fail.find("<failure message=\"7 values outside\" type=\"fail\">report</failure>"), std::string::npos) << fail;
  EXPECT_EQ(attribute(fail, "line"), "") << "an unknown line is left out:\n" << fail;
  const std::string skipped = testcase_of(xml, "Fd_Lambert");
  EXPECT_NE(skipped.find("<skipped message=\"not run: not selected\"/>"), std::string::npos) << skipped;
  EXPECT_EQ(attribute(skipped, "file"), "") << skipped;
  EXPECT_NE(testcase_of(xml, "E").find("<error message=\"boom\" type=\"error\">"), std::string::npos) << xml;

  // The old form (mutate's): no properties element.
  EXPECT_EQ(junit_xml("shaderconf mutate", cases, "t").find("<properties>"), std::string::npos);
}

// The line of `function`'s definition in the checkout's library file, found independently of
// the harness's tokenizer: the first line starting with a type and `function(`.
int definition_line(const std::string& file, const std::string& function) {
  std::ifstream in(std::string(SHADERCONF_SOURCE_DIR) + "/glsl/" + file);
  std::string line;
  const std::regex def("^[A-Za-z_][A-Za-z0-9_]*\\s+" + function + "\\(");
  for (int n = 1; std::getline(in, line); ++n)
    if (std::regex_search(line, def)) return n;
  return 0;
}

// `run --junit` of one function: the suite carries the driver, the properties its run, the
// function its file in the repository and its line, the rest of the library is skipped.
TEST(JUnitTool, RunWritesOneSuitePerDriverWithPropertiesFileLineAndSkipped) {
  TempDir tmp;
  const auto junit = tmp.path() / "junit.xml", results = tmp.path() / "results.json";
  const ToolRun r = run_tool("run --filter D_GGX --history off --junit " + junit.string() + " --output " + results.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string xml = read_text(junit);
  // The suite is named after the driver the run used: lavapipe's MESA_LLVMPIPE here, another's
  // where SHADERCONF_DEVICE picks it (the results file says which).
  const std::string key = nlohmann::json::parse(read_text(results)).at("driver").at("driver_id").get<std::string>();
  if (!std::getenv("SHADERCONF_DEVICE")) {
    EXPECT_EQ(key, "MESA_LLVMPIPE");
  }
  EXPECT_NE(xml.find("<testsuite name=\"shaderconf " + key + "\""), std::string::npos) << xml;
  for (const std::string& p : {"driver\" value=\"" + key + "\"", std::string("driver_info\" value=\""),
                              std::string("commit\" value=\""), std::string("library_root\" value=\"" SHADERCONF_SOURCE_DIR "/glsl\"")})
    EXPECT_NE(xml.find("<property name=\"" + p), std::string::npos) << p << "\n" << xml.substr(0, 1500);
  const std::string ggx = testcase_of(xml, "D_GGX");
  ASSERT_FALSE(ggx.empty()) << xml.substr(0, 3000);
  EXPECT_EQ(attribute(ggx, "classname"), "common.brdf") << ggx;
  EXPECT_EQ(attribute(ggx, "file"), "glsl/common/brdf.glsl") << ggx;
  const int line = definition_line("common/brdf.glsl", "D_GGX");
  ASSERT_GT(line, 0);
  EXPECT_EQ(attribute(ggx, "line"), std::to_string(line)) << ggx;
  EXPECT_EQ(ggx.find("<failure"), std::string::npos) << ggx;
  const std::string other = testcase_of(xml, "F_Schlick");
  EXPECT_NE(other.find("<skipped message=\"not run: not selected by --filter &#39;D_GGX&#39;\"/>"), std::string::npos)
      << other;
  EXPECT_NE(xml.find("failures=\"0\" errors=\"0\" skipped=\""), std::string::npos) << xml.substr(0, 400);
  EXPECT_EQ(xml.find("classname=\"common/brdf.glsl\""), std::string::npos) << xml.substr(0, 2000);
}

}  // namespace
}  // namespace sc::testing
