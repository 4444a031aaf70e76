// The results model (harness/report/results_model.h): the one reader of results files and
// baselines. Versions 1 and 2 read into the same fields, a forged or wrong-shaped document is
// refused with the file and the field, a verdict survives writing and reading, and the
// committed records of both drivers read back with what their text says.
#include <gtest/gtest.h>

#include <fstream>

#include "harness/core/error.h"
#include "harness/registry/verdict.h"
#include "harness/report/gate.h"
#include "harness/report/results_model.h"
#include "harness/report/schema.h"

namespace sc::testing {
namespace {

using nlohmann::json;

// One recorded value with its inputs in the form of `version`.
json value(int version) {
  json inputs = version == 1 ? json{{"roughness", "0x3e800000"}, {"NdotH", "0x3f000000"}}
                             : json::array({{{"name", "roughness"}, {"bits", "0x3e800000"}, {"value", 0.25}},
                                            {{"name", "NdotH"}, {"bits", "0x3f000000"}, {"value", 0.5}}});
  return {{"sample", 17},     {"component", 2},           {"inputs", inputs},
          {"gpu", "0x40490fdb"}, {"reference", 3.14159274},  {"allowed", {"0x40490fd0", "0x40490fe0"}},
          {"ulps_from_reference", 9}, {"ulps_outside", 4}};
}

json record(int version) {
  return {{"id", "D_GGX"},
          {"function", "D_GGX"},
          {"file", "common/brdf.glsl"},
          {"samples", 4096},
          {"values", 4096},
          {"failed", 3},
          {"failed_nonfinite", 1},
          {"verdict", "fail"},
          {"spec_verdict", "fail"},
          {"stats", {{"max_ulp", 2807}, {"mean_ulp", 1.5}, {"p50_ulp", 1}, {"p99_ulp", 90}, {"p999_ulp", 1734}, {"nonfinite", 2}}},
          {"histogram", {{"bins", {"0", "1"}}, {"counts", {4000, 96}}, {"nonfinite", 2}}},
          {"used", {{"p50_pct", 10}, {"p99_pct", 93}, {"max_pct", 100}}},
          {"strict", {{"verdict", "skipped"}, {"values", 0}, {"failed", 0}, {"worst", json::array()}}},
          {"derived",
           {{"verdict", "pass"},
            {"values", 4096},
            {"failed", 0},
            {"note", ""},
            {"worst", json::array()},
            {"port", {{"verdict", "fail"}, {"values", 4096}, {"failed", 5}, {"worst", {value(version)}}}}}},
          {"against", nullptr},
          {"worst", {value(version)}},
          {"largest_errors", json::array()},
          {"findings", {"a finding"}},
          {"wall_s", 0.25},
          {"dispatch_s", 0.011}};
}

json document(int version) {
  return {{"format", "shaderconf-results"},
          {"version", version},
          {"created", "2026-12-24T00:00:00Z"},
          {"library_root", "/src/lib"},
          {"driver",
           {{"driver_id", "MESA_LLVMPIPE"}, {"driver_name", "llvmpipe"}, {"driver_info", "Mesa 22.3.6"}, {"device", "llvmpipe (LLVM 15)"}}},
          {"git", {{"commit", "abc123"}, {"branch", "main"}, {"dirty", true}}},
          {"selection", {{"functions", {"D_GGX"}}}},
          {"coverage",
           {{"defined", 3},
            {"tested", 1},
            {"untested", {{{"function", "helper"}, {"file", "common/brdf.glsl"}, {"line", 40}, {"why", "an out parameter"}}}}}},
          {"functions", {record(version)}}};
}

// The message of the refusal, or "" where the document was read.
std::string refusal(const json& doc) {
  try {
    parse_results(doc, "forged.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ResultsModel, ReadsVersion2) {
  const ResultsDocument d = parse_results(document(2), "v2.json");
  EXPECT_EQ(d.version, 2);
  EXPECT_EQ(d.created, "2026-12-24T00:00:00Z");
  EXPECT_EQ(d.library_root, "/src/lib");
  EXPECT_EQ(d.driver.driver_id, std::optional<std::string>("MESA_LLVMPIPE"));
  EXPECT_EQ(d.driver.device, "llvmpipe (LLVM 15)");
  EXPECT_EQ(driver_key(d.driver), "MESA_LLVMPIPE");
  ASSERT_TRUE(d.git);
  EXPECT_EQ(d.git->commit, "abc123");
  EXPECT_TRUE(d.git->dirty);
  ASSERT_TRUE(d.selection);
  EXPECT_EQ(*d.selection, std::vector<std::string>{"D_GGX"});
  ASSERT_TRUE(d.coverage);
  ASSERT_EQ(d.coverage->untested.size(), 1u);
  EXPECT_EQ(d.coverage->untested[0].line, 40);
  EXPECT_EQ(d.coverage->untested[0].why, "an out parameter");

  ASSERT_EQ(d.functions.size(), 1u);
  const FunctionRecord& f = d.functions[0];
  EXPECT_EQ(f.verdict, Verdict::fail);
  EXPECT_TRUE(f.spec_recorded);
  EXPECT_EQ(f.spec_verdict, Verdict::fail);
  EXPECT_EQ(f.samples, 4096u);
  EXPECT_EQ(f.failed, 3u);
  EXPECT_EQ(f.failed_nonfinite, 1u);
  EXPECT_EQ(f.stats.max_ulp, 2807u);
  EXPECT_EQ(f.stats.p999_ulp, 1734u);
  EXPECT_EQ(f.stats.p99_ulp, 90u);
  EXPECT_EQ(f.stats.nonfinite, 2u);
  EXPECT_DOUBLE_EQ(f.stats.mean_ulp, 1.5);
  ASSERT_TRUE(f.histogram);
  EXPECT_EQ(f.histogram->counts, (std::vector<uint64_t>{4000, 96}));
  EXPECT_EQ(f.used_p99_pct, std::optional<double>(93));
  ASSERT_TRUE(f.strict);
  EXPECT_EQ(f.strict->verdict, Verdict::skipped);
  ASSERT_TRUE(f.derived && f.port);
  EXPECT_EQ(f.derived->verdict, Verdict::pass);
  EXPECT_EQ(f.port->verdict, Verdict::fail);
  EXPECT_EQ(f.port->failed, 5u);
  EXPECT_FALSE(f.against) << "null: the differential judge did not run";
  EXPECT_EQ(f.findings, std::vector<json>{"a finding"});
  EXPECT_EQ(f.dispatch_s, std::optional<double>(0.011));
  EXPECT_FALSE(f.passes());
  EXPECT_TRUE(f.judged());

  ASSERT_EQ(f.worst.size(), 1u);
  const RecordedValue& w = f.worst[0];
  // Version 2 keeps the signature's order (here a signature of (roughness, NdotH)), not the
  // alphabetical one of version 1's object.
  EXPECT_EQ(w.inputs, (std::vector<std::pair<std::string, std::string>>{{"roughness", "0x3e800000"}, {"NdotH", "0x3f000000"}}));
  EXPECT_EQ(w.gpu, "0x40490fdb");
  EXPECT_EQ(w.reference, std::optional<double>(3.14159274));
  EXPECT_EQ(w.allowed, (std::vector<std::string>{"0x40490fd0", "0x40490fe0"}));
  EXPECT_EQ(w.ulps_from_reference, 9u);
  EXPECT_EQ(w.ulps_outside, 4u);
  EXPECT_EQ(w.sample, 17u);
  EXPECT_EQ(w.component, 2u);
}

TEST(ResultsModel, ReadsVersion1IntoTheSameFields) {
  const ResultsDocument one = parse_results(document(1), "v1.json");
  const ResultsDocument two = parse_results(document(2), "v2.json");
  EXPECT_EQ(one.version, 1);
  ASSERT_EQ(one.functions.size(), 1u);
  const FunctionRecord &a = one.functions[0], &b = two.functions[0];
  EXPECT_EQ(a.verdict, b.verdict);
  EXPECT_EQ(a.stats.max_ulp, b.stats.max_ulp);
  EXPECT_EQ(a.port->worst.size(), b.port->worst.size());
  // Version 1 kept an object by name: the (sorted) key order is the only order it has.
  ASSERT_EQ(a.worst.size(), 1u);
  EXPECT_EQ(a.worst[0].inputs,
            (std::vector<std::pair<std::string, std::string>>{{"NdotH", "0x3f000000"}, {"roughness", "0x3e800000"}}));
  EXPECT_EQ(a.worst[0].gpu, b.worst[0].gpu);
}

TEST(ResultsModel, EachVersionKeepsItsOwnInputForm) {
  // The validator reads the version: a version 2 file with version 1's object of inputs (the
  // alphabetical order again) is refused, and so is the list under version 1.
  json two = document(2);
  two["functions"][0]["worst"][0] = value(1);
  EXPECT_NE(refusal(two).find("functions[0].worst[0].inputs"), std::string::npos) << refusal(two);
  json one = document(1);
  one["functions"][0]["worst"][0] = value(2);
  EXPECT_NE(refusal(one).find("functions[0].worst[0].inputs"), std::string::npos) << refusal(one);
  json three = document(2);
  three["version"] = 3;
  EXPECT_NE(refusal(three).find("version"), std::string::npos) << refusal(three);
}

TEST(ResultsModel, RefusesAForgedFileNamingTheField) {
  // A pass with failed values: the gate reads the verdict, so the model never holds one.
  json pass_with_failures = document(2);
  pass_with_failures["functions"][0]["verdict"] = "pass";
  pass_with_failures["functions"][0]["spec_verdict"] = "pass";
  pass_with_failures["functions"][0]["derived"]["port"]["verdict"] = "pass";
  pass_with_failures["functions"][0]["derived"]["port"]["failed"] = 0;
  EXPECT_NE(refusal(pass_with_failures).find("forged.json: functions[0].verdict"), std::string::npos)
      << refusal(pass_with_failures);

  // Counts that are not counts, an unknown verdict, a missing statistic, a duplicate id.
  json text_count = document(2);
  text_count["functions"][0]["stats"]["max_ulp"] = "0";
  EXPECT_NE(refusal(text_count).find("functions[0].stats.max_ulp"), std::string::npos) << refusal(text_count);
  json negative = document(2);
  negative["functions"][0]["samples"] = -1;
  EXPECT_NE(refusal(negative).find("functions[0].samples"), std::string::npos) << refusal(negative);
  json unknown = document(2);
  unknown["functions"][0]["verdict"] = "passed";
  EXPECT_NE(refusal(unknown).find("functions[0].verdict"), std::string::npos) << refusal(unknown);
  json no_max = document(2);
  no_max["functions"][0]["stats"].erase("max_ulp");
  EXPECT_NE(refusal(no_max).find("functions[0].stats.max_ulp"), std::string::npos) << refusal(no_max);
  json twice = document(2);
  twice["functions"].push_back(twice["functions"][0]);
  twice["selection"]["functions"] = {"D_GGX"};
  EXPECT_NE(refusal(twice).find("listed twice"), std::string::npos) << refusal(twice);
  json escaping = document(2);
  escaping["driver"]["driver_id"] = "../../x";
  EXPECT_NE(refusal(escaping).find("driver.driver_id"), std::string::npos) << refusal(escaping);
  EXPECT_NE(refusal(json::array()).find("forged.json"), std::string::npos);
  EXPECT_EQ(refusal(document(2)), "") << "the honest document reads";
}

TEST(ResultsModel, AForgedFileNeverEndsInAPassingGate) {
  // The same forgery the model refuses, through the gate: an error (exit 2), never a report.
  const json honest = document(2);
  json base_doc = honest;
  base_doc["functions"][0]["verdict"] = "pass";
  base_doc["functions"][0]["failed"] = 0;
  base_doc["functions"][0]["failed_nonfinite"] = 0;
  base_doc["functions"][0]["spec_verdict"] = "pass";
  base_doc["functions"][0]["derived"]["port"] = {{"verdict", "pass"}, {"values", 4096}, {"failed", 0}};
  const json baseline = make_baseline(base_doc, json());
  EXPECT_FALSE(gate(baseline, base_doc).failed());
  EXPECT_TRUE(gate(baseline, honest).failed());
  json forged = honest;
  forged["functions"][0]["verdict"] = "pass";  // 3 failed values, "pass"
  EXPECT_THROW(gate(baseline, forged), Error);
  json forged_baseline = baseline;
  forged_baseline["functions"]["D_GGX"]["stats"]["max_ulp"] = 1.5;
  EXPECT_THROW(gate(forged_baseline, base_doc), Error);
}

TEST(ResultsModel, VerdictRoundTrip) {
  for (const Verdict v : {Verdict::pass, Verdict::fail, Verdict::error, Verdict::skipped, Verdict::missing}) {
    EXPECT_EQ(verdict_named(to_string(v)), v) << to_string(v);
    json doc = document(2);
    json& f = doc["functions"][0];
    f["verdict"] = to_string(v);
    if (v != Verdict::fail) {
      // What the validator requires of a verdict other than fail: no failed values.
      f["failed"] = 0;
      f["failed_nonfinite"] = 0;
      f["spec_verdict"] = "pass";
      f["derived"]["port"] = {{"verdict", "pass"}, {"values", 4096}, {"failed", 0}};
    }
    EXPECT_EQ(parse_results(doc, "v.json").functions[0].verdict, v) << to_string(v);
  }
  EXPECT_EQ(verdict_named("passed"), std::nullopt);
  EXPECT_EQ(verdict_named(""), std::nullopt);
}

TEST(ResultsModel, ReadsABaseline) {
  const json b = make_baseline(document(2), json());
  const BaselineDocument base = parse_baseline(b, "b.json");
  EXPECT_EQ(driver_key(base.driver), "MESA_LLVMPIPE");
  EXPECT_EQ(base.relative_slack, std::optional<double>(kDefaultRelativeSlack));
  ASSERT_TRUE(base.from_git);
  EXPECT_EQ(base.from_git->commit, "abc123");
  ASSERT_EQ(base.functions.count("D_GGX"), 1u);
  EXPECT_EQ(base.functions.at("D_GGX").verdict, Verdict::fail);
  EXPECT_EQ(base.functions.at("D_GGX").stats.max_ulp, 2807u);
  EXPECT_EQ(base.untested, std::vector<std::string>{"helper"});
  json forged = b;
  forged["slack"]["relative"] = 2;  // would let a function triple its error
  EXPECT_THROW(parse_baseline(forged, "b.json"), Error);
  EXPECT_THROW(parse_baseline(document(2), "b.json"), Error) << "a results file is not a baseline";
}

TEST(ResultsModel, AbsentIsNotZero) {
  json doc = document(2);
  json& f = doc["functions"][0];
  for (const char* k : {"strict", "derived", "histogram", "used", "dispatch_s", "wall_s", "spec_verdict"}) f.erase(k);
  doc.erase("git");
  doc.erase("selection");
  doc.erase("coverage");
  const ResultsDocument d = parse_results(doc, "sparse.json");
  const FunctionRecord& r = d.functions[0];
  EXPECT_FALSE(r.strict || r.derived || r.port || r.histogram || r.used_p99_pct || r.dispatch_s || r.wall_s);
  EXPECT_FALSE(r.spec_recorded);
  EXPECT_FALSE(d.git || d.selection || d.coverage);
  EXPECT_EQ(d.selected_ids(), std::vector<std::string>{"D_GGX"}) << "no selection: every function ran";
}

TEST(ResultsModel, ReadsTheCommittedResultsOfBothDrivers) {
  for (const char* name : {"MESA_LLVMPIPE", "NVIDIA_PROPRIETARY"}) {
    const auto path = std::filesystem::path(SHADERCONF_SOURCE_DIR) / "golden/results" / (std::string(name) + ".json");
    const json raw = read_json_strictly(path);
    const ResultsDocument d = parse_results(raw, path.string());
    EXPECT_EQ(driver_key(d.driver), name);
    ASSERT_EQ(d.functions.size(), raw["functions"].size());
    for (size_t i = 0; i < d.functions.size(); ++i) {
      const json& j = raw["functions"][i];
      const FunctionRecord& f = d.functions[i];
      EXPECT_EQ(f.id, j["id"].get<std::string>());
      EXPECT_EQ(to_string(f.verdict), j["verdict"].get<std::string>()) << f.id;
      EXPECT_EQ(f.stats.max_ulp, j["stats"]["max_ulp"].get<uint64_t>()) << f.id;
      EXPECT_EQ(f.stats.p999_ulp, j["stats"]["p999_ulp"].get<uint64_t>()) << f.id;
      EXPECT_EQ(f.worst.size(), j.value("worst", json::array()).size()) << f.id;
    }
  }
}

}  // namespace
}  // namespace sc::testing
