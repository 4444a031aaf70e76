// Mutation testing (harness/mutate/mutate.h, tools/mutate.cpp): the mutants each operator makes of a
// known body, function bodies and calls found in real library text, and end to end through the
// tool: a seeded sample of the library's mutants scores at least its committed floor, a
// deliberately weakened judge lowers the score, and equivalence is recognised.
#include <gtest/gtest.h>

#include <algorithm>

#include "harness/mutate/mutate.h"
#include "harness/registry/registry.h"
#include "tests/tool_run.h"

#include <nlohmann/json.hpp>

namespace sc::testing {
namespace {

std::vector<std::string> changes(const std::vector<Mutant>& ms, const std::string& op) {
  std::vector<std::string> out;
  for (const auto& m : ms)
    if (m.op == op) out.push_back(m.before + " -> " + m.after);
  return out;
}

TEST(GlslTokens, SkipCommentsAndPreprocessorLinesAndKeepNumbersWhole) {
  const auto t = glsl_tokens("#define X 1.0 \\\n  + 2.0\n// c\nfloat a = 1.5e-3f /* x */ + .5 + 0x1Fu; a <= b;\n");
  std::vector<std::string> texts;
  for (const auto& k : t) texts.push_back(k.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"float", "a", "=", "1.5e-3f", "+", ".5", "+", "0x1Fu", ";", "a", "<=", "b", ";"}));
  EXPECT_EQ(t[0].line, 4);
}

TEST(GlslFunctions, FindsDefinitionsNotBlocksOrStructs) {
  const std::string text =
      "struct S { float x; };\nlayout(set = 0, binding = 0) uniform U { float y; } u;\n"
      "float f(float a) { if (a > 0.0) { return a; } return g(a); }\nvoid main() { f(1.0); }\n";
  const auto fns = glsl_functions(glsl_tokens(text), "x.glsl");
  ASSERT_EQ(fns.size(), 2u);
  EXPECT_EQ(fns[0].name, "f");
  EXPECT_EQ(fns[0].line, 3);
  EXPECT_EQ(fns[0].calls, (std::set<std::string>{"g"}));
  EXPECT_EQ(fns[1].name, "main");
  const CallGraph g = call_graph(fns);
  EXPECT_EQ(g.reachable({"main"}), (std::set<std::string>{"main", "f"}));  // g is not defined here
}

TEST(Mutants, EachOperatorOnAKnownBody) {
  const std::string text =
      "float f(float a, vec3 v, int n) {\n"
      "    if (a < 0.0) return 0.0;\n"
      "    for (int i = 0; i < n; ++i) a = a * 2.0 - v.x;\n"
      "    return clamp(max(a, 0.5), 0.0, 1.0) + floor(pow(a, 2.0)) + normalize(v).y && b || c;\n"
      "}\n";
  const auto ms = mutants_of(text, "x.glsl");
  EXPECT_EQ(changes(ms, "arith"), (std::vector<std::string>{"* -> /", "- -> +", "+ -> -", "+ -> -"}));
  EXPECT_EQ(changes(ms, "relational"), (std::vector<std::string>{"< -> <=", "< -> >", "< -> <=", "< -> >"}));
  EXPECT_EQ(changes(ms, "logical"), (std::vector<std::string>{"&& -> ||", "|| -> &&"}));
  EXPECT_EQ(changes(ms, "swizzle"), (std::vector<std::string>{"x -> y", "y -> x"}));
  EXPECT_EQ(changes(ms, "call"), (std::vector<std::string>{"max -> min", "floor -> ceil"}));
  EXPECT_EQ(changes(ms, "guard"), (std::vector<std::string>{"clamp(max(a, 0.5), 0.0, 1.0) -> (max(a, 0.5))",
                                                            "max(a, 0.5) -> (a)", "normalize(v) -> (v)"}));
  EXPECT_EQ(changes(ms, "swap"), (std::vector<std::string>{"a, 2.0 -> 2.0, a"}));  // not max's
  EXPECT_EQ(changes(ms, "return"), (std::vector<std::string>{"if (a < 0.0) return 0.0; -> "}));
  const auto constants = changes(ms, "constant");
  for (const char* c : {"0.0 -> 1.0", "0 -> 1", "2.0 -> 2.03125", "2.0 -> 3.0", "0.5 -> 0.5078125", "1.0 -> 1.015625"})
    EXPECT_NE(std::find(constants.begin(), constants.end(), c), constants.end()) << c;
  // Keys tell identical changes of one function apart by their ordinal.
  std::set<std::string> keys;
  for (const auto& m : ms) EXPECT_TRUE(keys.insert(m.key).second) << m.key;
  for (const auto& m : ms) EXPECT_EQ(apply_mutant(text, m).substr(m.offset, m.after.size()), m.after);
}

// The tool: a seeded sample of the BRDF file's mutants, each judged and written with its
// outcome; the score is at least the floor (95 %: the judges of these four functions kill every
// mutant of theirs that is not equivalent, the one survivor of the whole file being a reviewed
// case, so a sample at 95 % or below means a judge got weaker).
TEST(MutateTool, ASeededSampleScoresItsFloorAndWritesEveryMutant) {
  TempDir dir;
  const auto out = dir.path() / "mutation.json", junit = dir.path() / "mutation.xml";
  const ToolRun r = run_tool("mutate --filter 'D_GGX,F_Schlick,V_SmithGGX,Fd_Lambert' --seed 7 --max 24 --min-score 95 "
                             "--output " + out.string() + " --junit " + junit.string());
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("mutation score:"), std::string::npos) << r.output;
  const auto doc = nlohmann::json::parse(read_text(out));
  EXPECT_EQ(doc["format"], "shaderconf-mutation");
  EXPECT_EQ(doc["mutants"].size(), 24u);
  EXPECT_EQ(doc["summary"]["mutants"], 24u);
  for (const auto& m : doc["mutants"]) {
    EXPECT_EQ(m["file"], "common/brdf.glsl");
    EXPECT_TRUE(m["outcome"] == "killed" || m["outcome"] == "survived" || m["outcome"] == "equivalent" ||
                m["outcome"] == "stillborn")
        << m.dump();
  }
  EXPECT_NE(read_text(junit).find("<testsuite name=\"shaderconf mutate\" tests=\"24\""), std::string::npos);
}

// The CI guard of the suite's power: the seeded sample of the whole library that
// golden/mutants/floor.json names scores at least its committed floor.
TEST(MutateTool, TheSeededSampleOfTheLibraryKeepsItsCommittedFloor) {
  const auto floor = nlohmann::json::parse(read_text(SHADERCONF_SOURCE_DIR "/golden/mutants/floor.json"));
  ASSERT_EQ(floor["format"], "shaderconf-mutation-floor");
  const std::string args = "mutate --seed " + std::to_string(floor["seed"].get<int>()) + " --max " +
                           std::to_string(floor["max"].get<int>()) + " --min-score " +
                           std::to_string(floor["min_score"].get<double>());
  const ToolRun r = run_tool(args);
  EXPECT_EQ(r.rc, 0) << "the suite lets more wrong changes through than golden/mutants/floor.json allows:\n" << r.output;
}

// A judge that cannot see the change: judged only on the first 256 samples (the smallest NdotH
// of D_GGX's grid, where every mutant of the roughness terms is within the set), D_GGX's
// mutants survive and the floor fails the run. This is what the score is for.
TEST(MutateTool, AWeakerJudgeFailsTheFloor) {
  const ToolRun r = run_tool("mutate --filter D_GGX --max-samples 256 --min-score 95");
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_NE(r.output.find("SURVIVED common/brdf.glsl:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is below the floor of 95.0%"), std::string::npos) << r.output;
}

// A mutant that changes nothing the kernel computes is equivalent, proved by its optimised
// SPIR-V: in a scratch library, an unused local whose constant the mutant changes.
TEST(MutateTool, AMutantOfDeadCodeIsEquivalent) {
  TempDir dir;
  std::filesystem::copy(SHADERCONF_SOURCE_DIR "/glsl", dir.path() / "glsl", std::filesystem::copy_options::recursive);
  const auto brdf = dir.path() / "glsl/common/brdf.glsl";
  std::string text = read_text(brdf);
  const std::string at = "vec3 Fd_Lambert(vec3 diffuse_color) {";
  ASSERT_NE(text.find(at), std::string::npos) << text;
  text.replace(text.find(at), at.size(), at + "\n    float sc_unused = 7.0;");
  std::ofstream(brdf) << text;
  const auto out = dir.path() / "m.json";
  const ToolRun r = run_tool("mutate --library-root " + (dir.path() / "glsl").string() + " --filter Fd_Lambert --output " +
                             out.string());
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto doc = nlohmann::json::parse(read_text(out));
  size_t equivalent = 0;
  for (const auto& m : doc["mutants"])
    if (m["before"] == "7.0") {
      EXPECT_EQ(m["outcome"], "equivalent") << m.dump();
      ++equivalent;
    }
  EXPECT_EQ(equivalent, 2u);  // scaled and plus one
}

}  // namespace
}  // namespace sc::testing
