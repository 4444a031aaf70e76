// Runs one function under test end to end: inputs into a mapped buffer, the generated kernel
// compiled (or taken from the SPIR-V cache), dispatched in chunks, each chunk judged on the CPU
// while the next one runs, statistics and verdict.
#pragma once

#include <string>

#include "harness/compile/compiler.h"
#include "harness/vulkan/context.h"
#include "harness/vulkan/compute.h"
#include "harness/judge/judge.h"
#include "harness/registry/registry.h"
#include "harness/registry/result.h"

namespace sc {


struct SuiteOptions {
  double timeout_s = 0;       // per function (TimeLimit); 0: time_limit_seconds()
  size_t chunk = size_t(1) << 18;  // samples per dispatch; judged while the next one runs
  size_t max_samples = 0;     // 0: the whole domain; else the first max_samples (for quick runs)
  bool spec_only = false;     // skip the strict judge
};


class SuiteRunner {
 public:
  SuiteRunner(Context& ctx, Compiler& compiler, SuiteOptions options = {})
      : ctx_(ctx), compiler_(compiler), options_(options) {}
  FunctionResult run(const FunctionUnderTest& f);
  // The same on another domain or with another judge (benchmarks, quick probes).
  FunctionResult run(const FunctionUnderTest& f, const Domain& domain, const JudgeFn& judge);
  // f's kernel on the given inputs (f.input_width() floats per sample): the GPU outputs.
  std::vector<float> evaluate(const FunctionUnderTest& f, const std::vector<float>& inputs);
  SuiteOptions& options() { return options_; }  // e.g. a time limit per function run

 private:
  FunctionResult result_of(const FunctionUnderTest& f) const;  // the identity fields filled
  Buffer& reusable(Buffer& b, size_t floats);  // b, grown to hold `floats` where smaller
  FunctionResult run_scene(const FunctionUnderTest& f);
  double limit_seconds() const;
  void record_error(FunctionResult& r, const FunctionUnderTest& f, double limit) const;
  Context& ctx_;
  Compiler& compiler_;
  SuiteOptions options_;
  Buffer in_, out_;  // the generated kernels' inputs and outputs, reused across functions
};

}  // namespace sc
