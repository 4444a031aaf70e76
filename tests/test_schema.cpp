// harness/report/schema.h: strict validation of results files and baselines. Each wrong document of
// issue 12 (items 3 and 5) is a mutation of a real results file, golden/results/, and must be
// an sc::Error naming the file and the JSON path of the field, never a silent 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>

#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kSource = SHADERCONF_SOURCE_DIR;

json golden(const std::string& name) { return json::parse(read_text(kSource / "golden" / name)); }
// The committed lavapipe results with D_GGX's record first: the cases below edit
// functions[0] and expect D_GGX's fields (its inputs are NdotH and roughness).
json lavapipe() {
  json doc = golden("results/MESA_LLVMPIPE.json");
  auto& fns = doc["functions"];
  const auto it = std::find_if(fns.begin(), fns.end(), [](const json& f) { return f.value("id", "") == "D_GGX"; });
  if (it != fns.end() && it != fns.begin()) std::iter_swap(fns.begin(), it);
  return doc;
}

// The message of the sc::Error that validating `doc` throws ("" when it passes).
std::string error_of(void (*validate)(const json&, const std::string&), const json& doc, const std::string& source) {
  try {
    validate(doc, source);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
std::string results_error(const json& doc) { return error_of(validate_results, doc, "results.json"); }
std::string baseline_error(const json& doc) { return error_of(validate_baseline, doc, "baseline.json"); }
// The message of the sc::Error that parsing `text` strictly throws ("" when it parses).
std::string parse_error(const std::string& text) {
  try {
    parse_json_strictly(text, "x.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Schema, RealResultsFilesAndBaselinesAreValid) {
  for (const char* f : {"results/MESA_LLVMPIPE.json", "results/NVIDIA_PROPRIETARY.json"})
    EXPECT_EQ(results_error(golden(f)), "") << f;
  for (const char* f : {"baseline/MESA_LLVMPIPE.json", "baseline/NVIDIA_PROPRIETARY.json"})
    EXPECT_EQ(baseline_error(golden(f)), "") << f;
  // The baseline made from a real results file is valid too.
  EXPECT_EQ(baseline_error(make_baseline(lavapipe(), json())), "");
}

TEST(Schema, TheVersionIsTheOneTheResultsFileIsWrittenWith) { EXPECT_EQ(kResultsFormatVersion, kResultsVersion); }

// Issue 12, item 3: stats that are strings, null, booleans or missing were read as 0.
TEST(Schema, StatisticsThatAreNotNonNegativeIntegersAreErrors) {
  const std::vector<std::pair<json, std::string>> cases = {
      {"abc", "got \"abc\""}, {nullptr, "got null"}, {true, "got true"}, {-1, "got -1"}, {1e30, "got 1e+30"},
      {2.5, "got 2.5"},       {json::object(), "got an object"}};
  for (const char* key : {"max_ulp", "p999_ulp", "nonfinite", "p99_ulp"})
    for (const auto& [value, got] : cases) {
      json doc = lavapipe();
      doc["functions"][3]["stats"][key] = value;
      EXPECT_EQ(results_error(doc), std::string("results.json: functions[3].stats.") + key +
                                        ": expected a non-negative integer, " + got);
    }
  for (const char* key : {"max_ulp", "p999_ulp", "nonfinite"}) {
    json doc = lavapipe();
    doc["functions"][0]["stats"].erase(key);
    EXPECT_EQ(results_error(doc), std::string("results.json: functions[0].stats.") + key + ": missing (a required field)");
  }
}

// samples of -1 or 1e30 became 2^64 - 1 (and converting 1e30 to an integer is undefined).
TEST(Schema, CountsOfMinusOneOr1e30AreErrors) {
  for (const char* key : {"samples", "values", "failed"})
    for (const json& v : {json(-1), json(1e30), json("7")}) {
      json doc = lavapipe();
      doc["functions"][1][key] = v;
      const std::string e = results_error(doc);
      EXPECT_NE(e.find(std::string("functions[1].") + key + ": expected a non-negative integer"), std::string::npos) << e;
    }
}

TEST(Schema, EveryFieldTheGateReadsIsRequired) {
  for (const char* key : {"id", "file", "verdict", "samples", "values", "failed", "stats"}) {
    json doc = lavapipe();
    doc["functions"][2].erase(key);
    EXPECT_EQ(results_error(doc), std::string("results.json: functions[2].") + key + ": missing (a required field)");
  }
  json doc = lavapipe();
  doc.erase("functions");
  EXPECT_EQ(results_error(doc), "results.json: functions: missing (a required field)");
}

TEST(Schema, OptionalFieldsHaveTheirTypesWhenPresent) {
  auto error_with = [](const char* key, json v) {
    json doc = lavapipe();
    doc["functions"][0][key] = std::move(v);
    return results_error(doc);
  };
  EXPECT_NE(error_with("dispatch_s", "fast").find("functions[0].dispatch_s: expected a non-negative number"), std::string::npos);
  EXPECT_NE(error_with("dispatch_s", -0.5).find("dispatch_s"), std::string::npos);
  EXPECT_NE(error_with("wall_s", nullptr).find("functions[0].wall_s"), std::string::npos);
  EXPECT_NE(error_with("flaky", "yes").find("functions[0].flaky: expected true or false"), std::string::npos);
  EXPECT_NE(error_with("histogram", json::array()).find("functions[0].histogram: expected an object"), std::string::npos);
  EXPECT_NE(error_with("error", 3).find("functions[0].error: expected a string"), std::string::npos);
  json doc = lavapipe();
  doc["functions"][0]["histogram"]["counts"][5] = -3;
  EXPECT_EQ(results_error(doc), "results.json: functions[0].histogram.counts[5]: expected a non-negative integer, got -3");
  doc = lavapipe();
  doc["functions"][0]["largest_errors"][0]["inputs"][0]["bits"] = 0.5;
  EXPECT_EQ(results_error(doc), "results.json: functions[0].largest_errors[0].inputs[0].bits: expected a string, got 0.5");
  doc = lavapipe();
  doc["summary"]["passed"] = "all";
  EXPECT_EQ(results_error(doc), "results.json: summary.passed: expected a non-negative integer, got \"all\"");
}

// A function listed twice (fail, then pass) took the last record.
TEST(Schema, AFunctionListedTwiceIsAnError) {
  json doc = lavapipe();
  json failing = doc["functions"][0];
  failing["verdict"] = "fail";
  failing["failed"] = 12;
  doc["functions"].insert(doc["functions"].begin(), failing);
  EXPECT_EQ(results_error(doc),
            "results.json: functions[1].id: \"D_GGX\" is listed twice (also functions[0]): which record would count?");
}

// "verdict": "pass" with 1,047,066 failed values passed the gate.
TEST(Schema, AVerdictThatContradictsTheCountsIsAnError) {
  json doc = lavapipe();
  doc["functions"][0]["failed"] = 1047066;
  EXPECT_EQ(results_error(doc), "results.json: functions[0].verdict: \"pass\" with 1047066 failed values (failed must be 0)");
  doc = lavapipe();
  doc["functions"][0]["strict"]["verdict"] = "fail";
  doc["functions"][0]["strict"]["failed"] = 5;
  EXPECT_NE(results_error(doc).find("functions[0].verdict: \"pass\" while the strict judge failed"), std::string::npos);
  // The derived reference's two verdicts: the driver against the code, the port against it.
  doc = lavapipe();
  doc["functions"][0]["derived"] = {{"verdict", "fail"}, {"values", 4096}, {"failed", 3}};
  EXPECT_NE(results_error(doc).find("functions[0].verdict: \"pass\" while the derived reference failed"),
            std::string::npos);
  doc = lavapipe();
  doc["functions"][0]["derived"] = {{"verdict", "pass"}, {"port", {{"verdict", "fail"}, {"values", 9}, {"failed", 9}}}};
  EXPECT_NE(results_error(doc).find("functions[0].verdict: \"pass\" while the port disagrees with the code"),
            std::string::npos);
  doc = lavapipe();
  doc["functions"][0]["derived"] = {{"verdict", "fail"}, {"values", 4}, {"failed", 5}};
  doc["functions"][0]["verdict"] = "fail";
  EXPECT_NE(results_error(doc).find("functions[0].derived.failed: 5 failed values of 4 judged"), std::string::npos);
  doc = lavapipe();
  doc["functions"][0]["spec_verdict"] = "fail";
  EXPECT_NE(results_error(doc).find("\"pass\" while spec_verdict is \"fail\""), std::string::npos);
  doc = lavapipe();
  doc["functions"][0]["verdict"] = "fail";
  doc["functions"][0]["failed"] = doc["functions"][0]["values"].get<uint64_t>() + 1;
  EXPECT_NE(results_error(doc).find("functions[0].failed: 1048577 failed values of 1048576 judged"), std::string::npos);
  doc = lavapipe();
  doc["functions"][0]["verdict"] = "passed";
  EXPECT_EQ(results_error(doc),
            "results.json: functions[0].verdict: expected one of \"error\", \"fail\", \"missing\", \"pass\", \"skipped\", got \"passed\"");
  // run --repeat: a record that says it is not flaky while its runs disagree, or whose
  // verdict is not the worst of them.
  doc = lavapipe();
  doc["functions"][0]["repeat_verdicts"] = {"pass", "fail"};
  doc["functions"][0]["flaky"] = false;
  EXPECT_NE(results_error(doc).find("functions[0].flaky: false while the repeated runs' verdicts differ"), std::string::npos);
  doc["functions"][0]["flaky"] = true;
  EXPECT_NE(results_error(doc).find("functions[0].verdict: \"pass\" is not the worst"), std::string::npos);
}

TEST(Schema, SelectionIsAnArrayOfUniqueFunctionIds) {
  json doc = lavapipe();
  const size_t n = doc["selection"]["functions"].size();
  doc["selection"]["functions"].push_back("D_GGX");
  EXPECT_EQ(results_error(doc), "results.json: selection.functions[" + std::to_string(n) + "]: \"D_GGX\" is selected twice");
  doc = lavapipe();
  doc["selection"]["functions"][2] = 7;
  EXPECT_EQ(results_error(doc), "results.json: selection.functions[2]: expected a function id, got 7");
  doc = lavapipe();
  doc["selection"]["functions"] = "D_GGX";
  EXPECT_EQ(results_error(doc), "results.json: selection.functions: expected an array, got \"D_GGX\"");
  doc = lavapipe();
  auto& sel = doc["selection"]["functions"];
  sel.erase(std::find(sel.begin(), sel.end(), json("D_GGX")));
  EXPECT_EQ(results_error(doc), "results.json: functions[0].id: \"D_GGX\" is not in selection.functions");
}

// Issue 12, item 4: the driver_id names the baseline file.
TEST(Schema, DriverIdsThatCouldNameAPathAreErrors) {
  for (const char* id : {"../../escaped", "MESA/LLVMPIPE", "mesa_llvmpipe", "", "A B"}) {
    json doc = lavapipe();
    doc["driver"]["driver_id"] = id;
    EXPECT_EQ(results_error(doc), "results.json: driver.driver_id: expected a Vulkan driver ID matching ^[A-Z0-9_]+$ "
                                  "(it names the baseline file), got " +
                                      json(id).dump());
  }
  EXPECT_TRUE(valid_driver_id("NVIDIA_PROPRIETARY"));
  EXPECT_FALSE(valid_driver_id(".."));
}

// Issue 12, item 5: valid JSON of the wrong shape aborted (exit 134).
TEST(Schema, DocumentsOfTheWrongShapeAreErrors) {
  EXPECT_EQ(results_error(json::array()),
            "results.json: top level: expected an object (a results file, \"format\": \"shaderconf-results\"), got an array");
  EXPECT_NE(results_error("shaderconf-results").find("top level: expected an object"), std::string::npos);
  EXPECT_NE(results_error(nullptr).find("got null"), std::string::npos);
  json doc = lavapipe();
  doc["driver"] = "x";
  EXPECT_EQ(results_error(doc), "results.json: driver: expected an object, got \"x\"");
  doc = lavapipe();
  doc["functions"] = json::object();
  EXPECT_EQ(results_error(doc), "results.json: functions: expected an array, got an object");
  doc = lavapipe();
  doc["functions"][4] = "D_GGX";
  EXPECT_EQ(results_error(doc), "results.json: functions[4]: expected an object, got \"D_GGX\"");
  doc = lavapipe();
  doc["format"] = "shaderconf-baseline";
  EXPECT_NE(results_error(doc).find("format: expected \"shaderconf-results\""), std::string::npos);
  doc = lavapipe();
  doc["version"] = 3;
  EXPECT_EQ(results_error(doc), "results.json: version: unknown version 3 (this shaderconf reads version 1 to 2)");
  doc["version"] = 0;
  EXPECT_EQ(results_error(doc), "results.json: version: unknown version 0 (this shaderconf reads version 1 to 2)");
  doc["version"] = "1";
  EXPECT_EQ(results_error(doc), "results.json: version: expected a non-negative integer, got \"1\"");
}

// Issue 28: the inputs of a value are a list in the signature's order (version 2); version 1's
// object by name, whose keys the JSON library sorted, is read from version 1 documents only.
TEST(Schema, InputsAreAnOrderedListAndVersionOnesObjectIsReadFromVersionOne) {
  json doc = lavapipe();
  json& in = doc["functions"][0]["largest_errors"][0]["inputs"];
  ASSERT_TRUE(in.is_array());
  ASSERT_EQ(in.size(), 2u);
  EXPECT_EQ(in[0]["name"], "NdotH");  // D_GGX(NdotH, roughness)
  EXPECT_EQ(in[1]["name"], "roughness");
  EXPECT_EQ(results_error(doc), "");
  const json list = in;
  // Version 1's form in a version 2 document: a reader would get the sorted order back.
  in = {{"roughness", list[1]["bits"]}, {"NdotH", list[0]["bits"]}};
  EXPECT_EQ(results_error(doc),
            "results.json: functions[0].largest_errors[0].inputs: expected a list of {\"name\", \"bits\", \"value\"} in the "
            "signature's order (results version 2; an object of inputs by name is version 1's), got an object");
  // ... which a version 1 document may have, and nothing else.
  doc["version"] = 1;
  for (auto& f : doc["functions"])
    for (const char* k : {"worst", "largest_errors", "closest_to_edge"})
      if (f.contains(k))
        for (auto& v : f[k])
          if (v["inputs"].is_array()) {
            json by_name = json::object();
            for (const auto& i : v["inputs"]) by_name[i["name"].get<std::string>()] = i["bits"];
            v["inputs"] = by_name;
          }
  for (auto& f : doc["functions"])
    for (const char* part : {"strict", "derived", "against"})
      if (f.contains(part) && f[part].is_object()) f[part].erase("worst");
  for (auto& f : doc["functions"])
    if (f.contains("derived") && f["derived"].contains("port")) f["derived"]["port"].erase("worst");
  EXPECT_EQ(results_error(doc), "");
  doc["functions"][0]["largest_errors"][0]["inputs"] = list;
  EXPECT_EQ(results_error(doc),
            "results.json: functions[0].largest_errors[0].inputs: expected an object of hex strings by name (results "
            "version 1), got an array");
  // Each entry of the list: a name, the bits in hex, the value a number (or null: not finite).
  doc = lavapipe();
  json& first = doc["functions"][0]["largest_errors"][0]["inputs"][0];
  first.erase("name");
  EXPECT_EQ(results_error(doc), "results.json: functions[0].largest_errors[0].inputs[0].name: missing (a required field)");
  first["name"] = "NdotH";
  first["bits"] = "0.5";
  EXPECT_EQ(results_error(doc),
            "results.json: functions[0].largest_errors[0].inputs[0].bits: expected the float's bits in hex (\"0x3f800000\"), "
            "got \"0.5\"");
  first["bits"] = "0x3f000000";
  first["value"] = "0.5";
  EXPECT_EQ(results_error(doc), "results.json: functions[0].largest_errors[0].inputs[0].value: expected a number or null, got \"0.5\"");
  first["value"] = nullptr;
  EXPECT_EQ(results_error(doc), "");
}

TEST(Schema, BaselinesAreValidatedToo) {
  const json good = golden("baseline/MESA_LLVMPIPE.json");
  json b = good;
  b["slack"] = "0.5";
  EXPECT_EQ(baseline_error(b), "baseline.json: slack: expected an object, got \"0.5\"");
  for (const json& r : {json("0.5"), json(2), json(-0.1), json(nullptr)}) {
    b = good;
    b["slack"]["relative"] = r;
    EXPECT_EQ(baseline_error(b), "baseline.json: slack.relative: expected a number in [0, 1], got " + r.dump());
  }
  b = good;
  b["functions"]["D_GGX"]["stats"]["max_ulp"] = "abc";
  EXPECT_EQ(baseline_error(b), "baseline.json: functions.D_GGX.stats.max_ulp: expected a non-negative integer, got \"abc\"");
  b = good;
  b["functions"]["D_GGX"]["id"] = "Fd_Lambert";
  EXPECT_EQ(baseline_error(b), "baseline.json: functions.D_GGX.id: \"Fd_Lambert\" under the key \"D_GGX\"");
  b = good;
  b["functions"] = json::array();
  EXPECT_EQ(baseline_error(b), "baseline.json: functions: expected an object, got an array");
  b = good;
  b["driver"]["driver_id"] = "../../escaped";
  EXPECT_NE(baseline_error(b).find("driver.driver_id"), std::string::npos);
  b = good;
  b["functions"]["D_GGX"]["dispatch_s"] = "slow";
  EXPECT_NE(baseline_error(b).find("functions.D_GGX.dispatch_s: expected a non-negative number"), std::string::npos);
  EXPECT_NE(baseline_error(lavapipe()).find("format: expected \"shaderconf-baseline\""), std::string::npos);
}

TEST(Schema, DuplicateKeysAndDeepNestingAreRefusedWhenParsing) {
  // nlohmann keeps the last of two equal keys: a baseline's second D_GGX would count.
  EXPECT_EQ(parse_error(R"({"functions": {"D_GGX": {"verdict": "fail"}, "D_GGX": {"verdict": "pass"}}})"),
            "x.json: functions: duplicate key \"D_GGX\"");
  EXPECT_EQ(parse_error(R"({"functions": [{"id": "a"}, {"id": "b", "stats": {"max_ulp": 1, "max_ulp": 0}}]})"),
            "x.json: functions[1].stats: duplicate key \"max_ulp\"");
  EXPECT_EQ(parse_error(R"({"a": [1, {"b": 1}], "c": {"b": 2}})"), "");  // equal keys in different objects
  EXPECT_NE(parse_error(std::string(100, '[') + std::string(100, ']')).find("nested more than 64 deep"), std::string::npos);
  EXPECT_NE(parse_error("{\"a\": ").find("x.json: not JSON"), std::string::npos);
}

// Issue 26, item 6: the strict parser is no longer nlohmann's callback parser (quadratic in
// arrays of objects; bench/ BM_ReadResultsFile and BM_ParseEmptyObjectsUnderAnIgnoredKey give
// its rate, which a unit test may not time). What it builds must be what json::parse builds,
// for every shape of value and nesting.
TEST(Schema, TheStrictParserBuildsWhatJsonParseBuilds) {
  for (const std::string& text :
       {std::string(R"({"a": [1, -2, 3.5, 1e300, 18446744073709551615, -9223372036854775808, true, false, null]})"),
        std::string(R"([[], {}, [[{}]], {"a": {"b": [{"c": []}, {"d": {}}]}}, "x\u00e9\ud834\udd1e"])"),
        std::string(R"("top")"), std::string("7"), std::string("null"), std::string(R"({"": {"": []}})"),
        std::string(R"({"k": [{"k": 1}, {"k": 2}], "l": {"k": {"k": 3}}})"), read_text(kSource / "golden/results/MESA_LLVMPIPE.json"),
        read_text(kSource / "golden/baseline/MESA_LLVMPIPE.json")})
    EXPECT_EQ(parse_json_strictly(text, "x.json"), json::parse(text)) << text.substr(0, 200);
}

// Every check of the strict parser holds deep inside a long array of objects, the shape that
// was quadratic, and names the element (a structural check; no time is measured).
TEST(Schema, ALongArrayOfObjectsKeepsEveryStrictCheck) {
  std::string many = "{\"ignored\": [";
  for (int i = 0; i < 50000; ++i) many += i ? ",{\"a\": 1}" : "{\"a\": 1}";
  EXPECT_EQ(parse_error(many + "]}"), "");
  EXPECT_EQ(parse_json_strictly(many + "]}", "x.json")["ignored"].size(), 50000u);
  EXPECT_EQ(parse_error(many + ", {\"a\": 1, \"b\": [{\"c\": 1, \"c\": 2}]}]}"),
            "x.json: ignored[50000].b[0]: duplicate key \"c\"");
  EXPECT_EQ(parse_error(many + ", {\"a\": 1, \"a\": 2}]}"), "x.json: ignored[50000]: duplicate key \"a\"");
  EXPECT_EQ(parse_error(R"({"a": 1, "a": 2})"), "x.json: top level: duplicate key \"a\"");
  EXPECT_NE(parse_error(many + "]").find("x.json: not JSON: "), std::string::npos);
}

// The path of a value nested too deep is that value's: it named an index of 2^64 - 1 (the
// position before an array's first element) where the too-deep array was the first element.
TEST(Schema, NestingTooDeepNamesThePathOfTheValue) {
  std::string path;
  for (int i = 0; i < 64; ++i) path += "[0]";
  EXPECT_EQ(parse_error(std::string(65, '[') + std::string(65, ']')), "x.json: " + path + ": nested more than 64 deep");
  std::string in_a = "a[2]";
  for (int i = 0; i < 62; ++i) in_a += "[0]";
  EXPECT_EQ(parse_error(R"({"a": [1, 2, )" + std::string(63, '[') + std::string(63, ']') + "]}"),
            "x.json: " + in_a + ": nested more than 64 deep");
  EXPECT_EQ(parse_error(std::string(64, '[') + std::string(64, ']')), "");
}

// Issue 26, item 7: coverage was not validated. `untested` as an object passed `gate
// --untested` with a new untested function (the gate's loop skipped its members), and a line
// that is a string gave nlohmann's type_error naming no file.
TEST(Schema, CoverageIsValidated) {
  json good = lavapipe();
  ASSERT_TRUE(good.contains("coverage")) << "the committed results record coverage";
  // Every function of this library is judged now (by its port or its code): two valid
  // untested entries, with the reason a run gives, are planted to be broken below.
  if (good["coverage"]["untested"].empty()) {
    good["coverage"]["untested"] = json::array({{{"function", "split"}, {"file", "x.glsl"}, {"line", 3}, {"why", "an out parameter"}},
                                                {{"function", "sum4"}, {"file", "x.glsl"}, {"line", 9}, {"why", "an array parameter"}}});
    good["coverage"]["defined"] = good["coverage"]["defined"].get<uint64_t>() + 2;
    ASSERT_EQ(results_error(good), "");
  }
  auto error_with = [&](const std::function<void(json&)>& change) {
    json doc = good;
    change(doc["coverage"]);
    return results_error(doc);
  };
  EXPECT_EQ(error_with([](json& c) { c["untested"] = {{"function", "new_fn"}, {"file", "x.glsl"}, {"line", 3}}; }),
            "results.json: coverage.untested: expected an array, got an object");
  EXPECT_EQ(error_with([](json& c) { c["untested"][0]["line"] = "x"; }),
            "results.json: coverage.untested[0].line: expected a non-negative integer, got \"x\"");
  EXPECT_EQ(error_with([](json& c) { c["untested"][1].erase("function"); }),
            "results.json: coverage.untested[1].function: missing (a required field)");
  EXPECT_EQ(error_with([](json& c) { c["untested"][1]["function"] = ""; }),
            "results.json: coverage.untested[1].function: expected a function name, got \"\"");
  EXPECT_EQ(error_with([](json& c) { c["untested"][0]["file"] = 3; }),
            "results.json: coverage.untested[0].file: expected a string, got 3");
  EXPECT_EQ(error_with([](json& c) { c["untested"][0] = "luminance"; }),
            "results.json: coverage.untested[0]: expected an object, got \"luminance\"");
  EXPECT_EQ(error_with([](json& c) { c.erase("untested"); }), "results.json: coverage.untested: missing (a required field)");
  EXPECT_EQ(error_with([](json& c) { c["tested"] = -1; }), "results.json: coverage.tested: expected a non-negative integer, got -1");
  EXPECT_EQ(error_with([](json& c) { c["tested"] = 99; }),
            "results.json: coverage.tested: 99 tested of " + std::to_string(good["coverage"]["defined"].get<uint64_t>()) +
                " defined functions: more than the library defines");
  json doc = good;
  doc["coverage"] = json::array();
  EXPECT_EQ(results_error(doc), "results.json: coverage: expected an object, got an array");
  // The baseline's list of untested names, which the gate compares with.
  json b = golden("baseline/MESA_LLVMPIPE.json");
  ASSERT_TRUE(b.contains("untested"));
  b["untested"] = {{"luminance", true}};
  EXPECT_EQ(baseline_error(b), "baseline.json: untested: expected an array, got an object");
  b["untested"] = {"luminance", 7};
  EXPECT_EQ(baseline_error(b), "baseline.json: untested[1]: expected a function name, got 7");
  // And the gate, which reads both, refuses them rather than pass.
  json bad = good;
  bad["coverage"]["untested"] = {{"function", "new_fn"}, {"file", "x.glsl"}, {"line", 3}};
  EXPECT_THROW(new_untested(golden("baseline/MESA_LLVMPIPE.json"), bad), Error);
}

// Issue 26, item 8: paths are bytes. Valid UTF-8 is unchanged; each other byte is the text \xHH.
TEST(Utf8Text, ValidTextIsUnchangedAndEveryOtherByteIsWrittenAsText) {
  for (const char* ok : {"", "common/brdf.glsl", "caf\xc3\xa9", "\xe2\x82\xac", "\xf0\x9d\x84\x9e", "\xef\xbf\xbf",
                               "\xf4\x8f\xbf\xbf", "back\\slash \\xFF"})
    EXPECT_EQ(utf8_text(ok), ok);
  EXPECT_EQ(utf8_text("lib\xff/a.glsl"), "lib\\xFF/a.glsl");
  EXPECT_EQ(utf8_text("caf\xe9"), "caf\\xE9");                        // Latin-1
  EXPECT_EQ(utf8_text("a\xc3"), "a\\xC3");                            // cut short
  EXPECT_EQ(utf8_text("\xc0\xaf"), "\\xC0\\xAF");                     // overlong '/'
  EXPECT_EQ(utf8_text("\xed\xa0\x80"), "\\xED\\xA0\\x80");             // a surrogate
  EXPECT_EQ(utf8_text("\xf4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");   // above U+10FFFF
  EXPECT_EQ(utf8_text("\xe2\x82x"), "\\xE2\\x82x");

  // The same judgement as nlohmann's dump(), which is what threw: every string of one or two
  // bytes, and three and four bytes around every boundary of the table, is unchanged exactly
  // where dump() accepts it, and dumps once escaped.
  std::vector<std::string> cases;
  for (int a = 0; a < 256; ++a) {
    cases.push_back(std::string(1, char(a)));
    for (int b = 0; b < 256; ++b) cases.push_back({char(a), char(b)});
  }
  const std::vector<int> edges = {0x00, 0x7f, 0x80, 0x8f, 0x90, 0x9f, 0xa0, 0xbf, 0xc0};
  for (int lead = 0xe0; lead <= 0xff; ++lead)
    for (int b : edges)
      for (int c : edges) {
        cases.push_back({char(lead), char(b), char(c)});
        for (int d : edges) cases.push_back({char(lead), char(b), char(c), char(d)});
      }
  size_t valid = 0;
  for (const auto& s : cases) {
    bool dumps = true;
    try {
      (void)json(s).dump();
    } catch (const json::exception&) {
      dumps = false;
    }
    valid += dumps;
    ASSERT_EQ(utf8_text(s) == s, dumps) << json(utf8_text(s)).dump();
    ASSERT_NO_THROW((void)json(utf8_text(s)).dump()) << json(utf8_text(s)).dump();
  }
  EXPECT_GT(valid, 2000u);

  // A document: strings and keys, in place, the rest as it was.
  json doc = {{"library_root", "/tmp/lib\xff"}, {"n", 3}, {"list", {"ok", "a\xfe"}}, {"in\xffputs", {{"x", "0x1"}}}};
  make_utf8(doc);
  EXPECT_EQ(doc.dump(), R"({"in\\xFFputs":{"x":"0x1"},"library_root":"/tmp/lib\\xFF","list":["ok","a\\xFE"],"n":3})");
}

TEST(Schema, ADirectoryOrAMissingFileIsAnError) {
  TempDir tmp;
  try {
    read_results_file(tmp.path());
    FAIL() << "a directory was read";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), tmp.path().string() + ": is a directory, not a JSON file");
  }
  EXPECT_THROW(read_results_file(tmp.path() / "none.json"), Error);
  std::ofstream(tmp.path() / "a.json") << "[]";
  EXPECT_THROW(read_results_file(tmp.path() / "a.json"), Error);
  EXPECT_THROW(read_baseline_file(kSource / "golden" / "results" / "MESA_LLVMPIPE.json"), Error);
  EXPECT_NO_THROW(read_baseline_file(kSource / "golden" / "baseline" / "MESA_LLVMPIPE.json"));
}

}  // namespace
}  // namespace sc::testing
