// Runs one function under test end to end: inputs into a mapped buffer, the generated kernel
// compiled (or taken from the SPIR-V cache), dispatched in chunks, each chunk judged on the CPU
// while the next one runs, statistics and verdict.
#pragma once

#include <string>

#include "harness/compiler.h"
#include "harness/context.h"
#include "harness/kernel.h"
#include "harness/judge.h"
#include "harness/registry.h"

namespace sc {

struct FunctionResult {
  std::string id, function, file;
  DeviceInfo device;
  uint64_t samples = 0;       // input points
  Judgement judgement;        // per value (components of vector results count separately)
  Judgement strict;           // the strict judge, where it ran
  // "pass", "fail", or "error" (did not compile, timed out, ...): fail when the spec judge or
  // (on lavapipe) the strict judge rejects a value. The spec judge alone says "conformant".
  std::string verdict;
  std::string spec_verdict;   // "pass" / "fail"
  std::string strict_verdict; // "pass" / "fail" / "skipped"
  std::string strict_note;    // why skipped
  std::string error;          // for "error"
  double wall_s = 0, compile_s = 0, setup_s = 0, dispatch_s = 0, judge_s = 0;

  bool passed() const { return verdict == "pass"; }
  // The failure message: function, worst inputs in hex, GPU value, reference, allowed set,
  // ULP distances, and how many other values failed.
  std::string report(const FunctionUnderTest& f) const;
};

struct SuiteOptions {
  double timeout_s = 0;       // per function (TimeLimit); 0: time_limit_seconds()
  size_t chunk = size_t(1) << 18;  // samples per dispatch; judged while the next one runs
  size_t max_samples = 0;     // 0: the whole domain; else the first max_samples (for quick runs)
  bool spec_only = false;     // skip the strict judge
};

// Judges samples [first, first + count) of a chunk on up to 8 cores (in: `win` floats per
// sample, out: `wout`), merged in sample order into `into`: the result does not depend on the
// thread count. The ray-tracing tests judge their readback with it too.
void judge_parallel(const JudgeFn& judge, const float* in, const float* out, int win, int wout,
                    uint64_t first, uint64_t count, Judgement& into);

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
