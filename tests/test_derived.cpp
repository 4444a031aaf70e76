// The derived reference in a run (harness/run/derived_judge.h, issue 27): every generated
// kernel's GPU values are judged by the port's sets and by the sets derived from the kernel's
// own SPIR-V, and the port's exact value is held against the code's sets. Each disagreement is
// named for what it is:
//   - the driver outside the rules for this code (a GPU value outside a derived set);
//   - the code and its port computing different maths (the port's value outside one).
#include <gtest/gtest.h>

#include <cstring>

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
  const Domain d = f.domain();
  const size_t n = 4096;
  std::vector<float> in(n * 2);
  for (size_t i = 0; i < n; ++i) d.fill((i * 1000003 + 12345) % d.size(), 1, std::span<float>(&in[2 * i], 2));
  std::vector<float> gpu_values = evaluate(f, in);
  for (float& g : gpu_values)
    if (std::isfinite(g) && g > 0) g = std::bit_cast<float>(std::bit_cast<uint32_t>(g) + 64);
  const HarnessBindings io = harness_bindings(f, compiler());
  const derive::Program p(compiler().compile(kernel_shader(f, false, io)), io, f.input_width(), f.output_width(),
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

// The subsample spreads over the run: its first and last samples are the run's, its steps even.
TEST(DerivedSamples, SpreadEvenlyOverTheRun) {
  EXPECT_EQ(derived_sample_count(100, 4096), 100u);
  EXPECT_EQ(derived_sample_count(1 << 20, 4096), 4096u);
  for (uint64_t k = 0; k < 100; ++k) EXPECT_EQ(derived_sample(k, 100, 100), k);
  EXPECT_EQ(derived_sample(0, 1 << 20, 4096), 0u);
  EXPECT_EQ(derived_sample(1, 1 << 20, 4096), 256u);
  EXPECT_EQ(derived_sample(4095, 1 << 20, 4096), (1u << 20) - 256);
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
