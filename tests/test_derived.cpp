// The derived reference in a run (harness/run/derived_judge.h, issue 27): every generated
// kernel's GPU values are judged by the port's sets and by the sets derived from the kernel's
// own SPIR-V, and the port's exact value is held against the code's sets. Each disagreement is
// named for what it is:
//   - the driver outside the rules for this code (a GPU value outside a derived set);
//   - the code and its port computing different maths (the port's value outside one).
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "harness/registry/derived_declarations.h"
#include "harness/run/derived_judge.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class DerivedRun : public GpuTest {};

FunctionResult quick_run(const FunctionUnderTest& f, Compiler& c, size_t derived = kDerivedSamples) {
  SuiteOptions o;
  o.max_samples = size_t(1) << 16;
  o.derived_samples = derived;
  SuiteRunner runner(gpu(), c, o);
  return runner.run(f);
}

TEST_F(DerivedRun, TheBrdfIsJudgedByItsPortAndByItsCode) {
  for (const char* id : {"D_GGX", "V_SmithGGX", "F_Schlick", "Fd_Lambert"}) {
    const FunctionResult r = quick_run(function(id), compiler());
    SCOPED_TRACE(r.report(function(id)));
    EXPECT_EQ(r.verdict, Verdict::pass);
    EXPECT_EQ(r.derived.verdict, Verdict::pass) << r.derived.note;
    EXPECT_EQ(r.derived.port, Verdict::pass);
    EXPECT_EQ(r.judged_by(), "port and code");
    EXPECT_EQ(r.derived.samples, kDerivedSamples);
    EXPECT_EQ(r.derived.underived, 0u);
    // Every value of every derived sample was judged, by both.
    const uint64_t values = kDerivedSamples * uint64_t(function(id).output_width());
    EXPECT_EQ(r.derived.gpu.values, values);
    EXPECT_EQ(r.derived.port_values.values, values);
  }
}

// D_GGX with PI scaled by 1.001 in the library: the driver computes that code within the
// rules, so the derived judge passes the GPU; the port's value falls outside the code's sets,
// which is reported as the code and its port disagreeing, not as the driver's failure.
TEST_F(DerivedRun, AWrongLibraryIsTheCodeAgainstItsPortNotTheDriver) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "return a2 / (PI * d * d);", "return a2 / (PI * 1.001 * d * d);");
  Compiler wrong(lib.root(), "off");
  const FunctionUnderTest& f = function("D_GGX");
  const FunctionResult r = quick_run(f, wrong);
  const std::string report = r.report(f);
  EXPECT_EQ(r.verdict, Verdict::fail);
  EXPECT_EQ(r.derived.verdict, Verdict::pass) << report;
  EXPECT_EQ(r.derived.port, Verdict::fail) << report;
  EXPECT_GT(r.derived.port_values.failed, r.derived.port_values.values / 2);
  EXPECT_NE(report.find("the code and its port compute different maths"), std::string::npos) << report;
  EXPECT_EQ(report.find("the driver is outside the rules"), std::string::npos) << report;
  // The one line a JUnit case and the comment carry says the same first (the port's judge
  // fails the GPU too, as a consequence), and does not blame the driver.
  EXPECT_EQ(r.summary().find("the code and its port compute different maths on "), 0u) << r.summary();
  EXPECT_EQ(r.summary().find("the driver is outside the rules"), std::string::npos) << r.summary();
  ASSERT_FALSE(r.derived.port_values.worst.empty());
  EXPECT_GT(r.derived.port_values.worst.front().ulps_outside, 0u);
}

// GPU values 64 ULP off the driver's own (as a wrong driver would return) are outside the
// code's sets; the port still agrees with the code: the driver's failure, named as such.
TEST_F(DerivedRun, ADriverOutsideTheCodesRulesIsTheDriversFailure) {
  const FunctionUnderTest& f = function("D_GGX");
  const Domain d = f.kernel().domain();
  const size_t n = 4096;
  std::vector<float> in(n * 2);
  for (size_t i = 0; i < n; ++i) d.fill((i * 1000003 + 12345) % d.size(), 1, std::span<float>(&in[2 * i], 2));
  std::vector<float> gpu_values = evaluate(f, in);
  for (float& g : gpu_values)
    if (std::isfinite(g) && g > 0) g = std::bit_cast<float>(std::bit_cast<uint32_t>(g) + 64);
  const HarnessBindings io = harness_bindings(placed(f), compiler());
  const derive::Program p(compiler().compile(kernel_shader(placed(f), false, io)), io, f.input_width(), f.output_width(),
                          &compiler().library_index());
  DerivedJudgement j;
  judge_derived(p, f, in.data(), gpu_values.data(), n, n, j);
  FunctionResult r;
  r.function = f.function;
  r.verdict = Verdict::fail;
  r.spec_verdict = Verdict::pass;
  r.derived = j;
  const std::string report = r.report(f);
  EXPECT_EQ(j.verdict, Verdict::fail) << report;
  EXPECT_EQ(j.port, Verdict::pass) << report;
  EXPECT_GT(j.gpu.failed, n / 2);
  EXPECT_NE(report.find("the driver is outside the rules for this code"), std::string::npos) << report;
  EXPECT_EQ(report.find("compute different maths"), std::string::npos) << report;
  EXPECT_NE(r.summary().find("outside the sets derived from the code (the driver is outside the rules"),
            std::string::npos) << r.summary();
}

// The subsample spreads over the run (spread_index): all of a short run, in order.
TEST(DerivedSamples, SpreadEvenlyOverTheRun) {
  for (uint64_t k = 0; k < 100; ++k) EXPECT_EQ(spread_index(k, 100, 100), k);
  // One in each bucket of 256, in order, and not at a fixed offset of it: a fixed stride would
  // hold a domain factor whose radix divides it at one value.
  std::set<uint64_t> offsets;
  for (uint64_t k = 0; k < 4096; ++k) {
    const uint64_t s = spread_index(k, 4096, 1 << 20);
    EXPECT_GE(s, k * 256);
    EXPECT_LT(s, (k + 1) * 256);
    offsets.insert(s % 32);
  }
  EXPECT_EQ(offsets.size(), 32u);
}

TEST_F(DerivedRun, NoSamplesAskedForIsSkippedAndSaysSo) {
  const FunctionResult r = quick_run(function("F_Schlick"), compiler(), 0);
  EXPECT_EQ(r.verdict, Verdict::pass);
  EXPECT_EQ(r.derived.verdict, Verdict::skipped);
  EXPECT_NE(r.derived.note.find("--derived-samples 0"), std::string::npos);
  EXPECT_EQ(r.judged_by(), "port");
}

}  // namespace
}  // namespace sc::testing

namespace sc::testing {
namespace {

std::vector<std::string> names_of(const std::vector<FunctionUnderTest>& fs) {
  std::vector<std::string> n;
  for (const auto& f : fs) n.push_back(f.function);
  std::sort(n.begin(), n.end());
  return n;
}

// The eight functions of glsl/ that no port covers are declared from their signatures, and
// each is judged by the sets derived from its code alone.
TEST_F(DerivedRun, EveryUntestedFunctionOfThisLibraryIsJudgedFromItsCode) {
  const DerivedDeclarations d = declarations_from_code(compiler(), Registry::global().functions());
  EXPECT_EQ(names_of(d.functions),
            (std::vector<std::string>{"G1_over_NdotV_SmithGGX", "blue_noise_texel", "cranley_patterson", "luminance",
                                      "shadow_disk_tap", "shadow_offset_position", "shadow_project",
                                      "shadow_project_direction"}));
  for (const auto& r : d.refused) ADD_FAILURE() << r.function << ": " << r.why;
  for (const auto& f : d.functions) {
    const FunctionResult r = quick_run(f, compiler());
    SCOPED_TRACE(r.report(f));
    EXPECT_EQ(r.verdict, Verdict::pass);
    EXPECT_EQ(r.judged_by(), "code");
    EXPECT_FALSE(r.spec_verdict.has_value());
    // Every sample of its domain derived, none refused.
    EXPECT_EQ(r.derived.samples, r.samples);
    EXPECT_EQ(r.derived.underived, 0u) << r.derived.note;
    EXPECT_GT(r.samples, kDerivedOnlySamples / 2);
    EXPECT_LE(r.samples, kDerivedOnlySamples);
  }
  // The names give the domains: NdotV and a2 are cosines and roughness, in [0, 1].
  const auto g1 = std::find_if(d.functions.begin(), d.functions.end(), [](const auto& f) { return f.function == "G1_over_NdotV_SmithGGX"; });
  ASSERT_NE(g1, d.functions.end());
  EXPECT_NE(g1->domain_note.find("NdotV [0, 1] (a cosine, roughness or random number"), std::string::npos) << g1->domain_note;
  const Domain dom = g1->kernel().domain();
  std::vector<float> x(size_t(dom.width()));
  for (size_t s = 0; s < dom.size(); s += 97) {
    dom.fill(s, 1, x);
    for (float v : x) EXPECT_TRUE(v >= 0 && v <= 1) << v;
  }
}

// A driver whose values lie outside the code's sets fails a function that has no port.
TEST_F(DerivedRun, AFunctionWithNoPortFailsADriverOutsideItsCodesSets) {
  const DerivedDeclarations d = declarations_from_code(compiler(), Registry::global().functions());
  const auto lum = std::find_if(d.functions.begin(), d.functions.end(), [](const auto& f) { return f.function == "luminance"; });
  ASSERT_NE(lum, d.functions.end());
  const Domain dom = lum->kernel().domain();
  std::vector<float> in(dom.size() * size_t(dom.width()));
  dom.fill(0, dom.size(), in);
  std::vector<float> out = evaluate(*lum, in);
  for (float& g : out)
    if (std::isfinite(g) && g != 0) g *= 1.001f;
  const HarnessBindings io = harness_bindings(*lum, compiler());
  const derive::Program p(compiler().compile(kernel_shader(*lum, false, io)), io, 3, 1, &compiler().library_index());
  DerivedJudgement j;
  judge_derived(p, *lum, in.data(), out.data(), dom.size(), dom.size(), j);
  EXPECT_EQ(j.verdict, Verdict::fail);
  EXPECT_EQ(j.port, Verdict::skipped);  // no port to hold against the code
  EXPECT_GT(j.gpu.failed, dom.size() / 2);
}

// What a generated kernel cannot call is listed with the reason; shaderconf.json's domains set
// a parameter's inputs, and one that names no parameter is refused, not ignored.
TEST_F(DerivedRun, SignaturesAKernelCannotCallAreListedAndTheConfigSetsDomains) {
  ScratchLibrary lib;
  lib.write("extra/more.glsl",
            "void split(float x, out float hi, out float lo) { hi = x; lo = 0.0; }\n"
            "float sum4(float v[4]) { return v[0] + v[1]; }\n"
            "float tone(vec3 c, float exposure) { return dot(c, vec3(0.3)) * exposure; }\n"
            "float gain(float x) { return x * 2.0; }\n"
            "float unity() { return 1.0; }\n");
  lib.write("shaderconf.json",
            "{\"format\": \"shaderconf-library\", \"version\": 1,\n"
            " \"domains\": {\"tone\": {\"c\": \"unit\", \"exposure\": [1, 4]}, \"gain\": {\"y\": [0, 1]}}}\n");
  Compiler c(lib.root(), "off");
  const DerivedDeclarations d = declarations_from_code(c, Registry::global().functions());
  std::map<std::string, std::string> refused;
  for (const auto& r : d.refused) refused[r.function] = r.why;
  EXPECT_NE(refused["split"].find("an out parameter"), std::string::npos) << refused["split"];
  EXPECT_NE(refused["sum4"].find("an array parameter"), std::string::npos) << refused["sum4"];
  EXPECT_NE(refused["gain"].find("names y, which is not a parameter"), std::string::npos) << refused["gain"];
  // A kernel of no inputs has no input buffer to bind (the validation layer refused its null
  // descriptor when it was declared).
  EXPECT_NE(refused["unity"].find("no parameters"), std::string::npos) << refused["unity"];
  const auto tone = std::find_if(d.functions.begin(), d.functions.end(), [](const auto& f) { return f.function == "tone"; });
  ASSERT_NE(tone, d.functions.end());
  EXPECT_NE(tone->domain_note.find("exposure [1, 4] (shaderconf.json"), std::string::npos) << tone->domain_note;
  const Domain dom = tone->kernel().domain();
  std::vector<float> x(4);
  for (size_t s = 0; s < dom.size(); s += 7) {
    dom.fill(s, 1, x);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(x[size_t(k)] >= 0 && x[size_t(k)] <= 1) << x[size_t(k)];
    EXPECT_TRUE(x[3] >= 1 && x[3] <= 4) << x[3];
  }
  const FunctionResult r = quick_run(*tone, c);
  EXPECT_EQ(r.verdict, Verdict::pass) << r.report(*tone);
  EXPECT_EQ(r.judged_by(), "code");
}

}  // namespace
}  // namespace sc::testing

namespace sc::testing {
namespace {

// The differential judge (run --against, gate --since): a changed library's GPU values against
// the sets derived from the unchanged library's code.
FunctionResult against_original(const std::string& id, const std::string& file, const std::string& from,
                                const std::string& to) {
  ScratchLibrary lib;
  lib.replace(file, from, to);
  Compiler now(lib.root(), "off");
  SuiteOptions o;
  o.max_samples = size_t(1) << 16;
  o.against = &compiler();
  o.against_rev = "main";
  SuiteRunner runner(gpu(), now, o);
  return runner.run(function(id));
}

struct Edit {
  const char *id, *file, *from, *to, *what;
};

// Three refactors a conformant driver could have produced from the old code: each is within
// its rules, on every derived value.
TEST_F(DerivedRun, ARefactorIsWithinTheRulesOfTheOldCode) {
  for (const Edit& e : {
           Edit{"D_GGX", "common/brdf.glsl", "float d  = NdotH * NdotH * (a2 - 1.0) + 1.0;",
                "float d  = (a2 - 1.0) * (NdotH * NdotH) + 1.0;", "re-associated"},
           Edit{"F_Schlick", "common/brdf.glsl", "pow(1.0 - VdotH, 5.0)",
                "((1.0 - VdotH) * (1.0 - VdotH) * (1.0 - VdotH) * (1.0 - VdotH) * (1.0 - VdotH))",
                "pow(x, 5.0) as products"},
           Edit{"V_SmithGGX", "common/brdf.glsl",
                "float ggxV = NdotL * sqrt(NdotV * NdotV * (1.0 - a2) + a2);\n"
                "    float ggxL = NdotV * sqrt(NdotL * NdotL * (1.0 - a2) + a2);",
                "float k = 1.0 - a2;\n    float ggxV = NdotL * sqrt(NdotV * NdotV * k + a2);\n"
                "    float ggxL = NdotV * sqrt(NdotL * NdotL * k + a2);",
                "a constant hoisted"},
       }) {
    const FunctionResult r = against_original(e.id, e.file, e.from, e.to);
    SCOPED_TRACE(std::string(e.what) + "\n" + r.report(function(e.id)));
    EXPECT_EQ(r.verdict, Verdict::pass);
    EXPECT_EQ(r.against.verdict, Verdict::pass) << r.against.note;
    EXPECT_EQ(r.against.note, "within the rules of main's code");
    EXPECT_EQ(r.against.gpu.values, kDerivedSamples * uint64_t(function(e.id).output_width()));
  }
}

// A scaled constant, a flipped comparison and a dropped clamp each change the maths: values
// outside the old code's sets, with the worst input and both sets.
TEST_F(DerivedRun, AChangeOfMathsIsNamedWithItsWorstInputAndBothSets) {
  for (const Edit& e : {
           Edit{"D_GGX", "common/brdf.glsl", "return a2 / (PI * d * d);", "return a2 / (PI * 1.001 * d * d);",
                "a constant scaled by 1.001"},
           Edit{"pdf_ggx_vndf", "rt/pt_sampling.glsl", "if (VdotH <= 0.0 ||", "if (VdotH >= 0.0 ||",
                "a flipped comparison"},
           Edit{"russian_roulette", "rt/pt_sampling.glsl", "float p = clamp(luminance(throughput), 0.05, 0.95);",
                "float p = luminance(throughput);", "a dropped clamp"},
       }) {
    const FunctionResult r = against_original(e.id, e.file, e.from, e.to);
    const std::string report = r.report(function(e.id));
    SCOPED_TRACE(std::string(e.what) + "\n" + report);
    EXPECT_EQ(r.against.verdict, Verdict::fail) << r.against.note;
    EXPECT_EQ(r.against.note, "changes the maths of main's code");
    EXPECT_GT(r.against.gpu.failed, 0u);
    ASSERT_FALSE(r.against.gpu.worst.empty());
    ASSERT_EQ(r.against.current_sets.size(), r.against.gpu.worst.size());
    // The GPU value lies in the current code's set, outside the old code's.
    const SampleFailure& w = r.against.gpu.worst.front();
    const AllowedFloats& now = r.against.current_sets.front();
    EXPECT_TRUE(now.any || (now.first <= w.gpu && w.gpu <= now.last)) << hex(w.gpu);
    EXPECT_GT(w.ulps_outside, 0u);
    EXPECT_NE(report.find("changes the maths of main's code: "), std::string::npos);
    EXPECT_NE(report.find("the current code allows "), std::string::npos);
  }
}

// A function the old library did not define is new, not a change.
TEST_F(DerivedRun, AFunctionTheOldLibraryLacksIsNew) {
  ScratchLibrary before;
  before.replace("common/brdf.glsl", "float D_GGX(", "float D_GGX_old(");
  Compiler old(before.root(), "off");
  SuiteOptions o;
  o.max_samples = size_t(1) << 12;
  o.against = &old;
  o.against_rev = "main";
  SuiteRunner runner(gpu(), compiler(), o);
  const FunctionResult r = runner.run(function("D_GGX"));
  EXPECT_EQ(r.verdict, Verdict::pass);
  EXPECT_EQ(r.against.verdict, Verdict::skipped);
  EXPECT_EQ(r.against.note, "new since main: the old library does not define it");
}

}  // namespace
}  // namespace sc::testing
