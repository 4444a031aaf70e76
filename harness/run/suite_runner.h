// Runs one function under test end to end: inputs into a mapped buffer, the generated kernel
// compiled (or taken from the SPIR-V cache), dispatched in chunks, each chunk judged on the CPU
// while the next one runs, statistics and verdict.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/core/huge_pages.h"
#include "harness/vulkan/context.h"
#include "harness/vulkan/compute.h"
#include "harness/judge/judge.h"
#include "harness/registry/placement.h"
#include "harness/registry/registry.h"
#include "harness/registry/result.h"
#include "harness/run/derived_judge.h"

namespace sc {


struct SuiteOptions {
  double timeout_s = 0;       // per function (TimeLimit); 0: time_limit_seconds()
  size_t chunk = size_t(1) << 18;  // samples per dispatch; judged while the next one runs
  size_t max_samples = 0;     // 0: the whole domain; else max_samples of it, spread evenly (quick runs)
  // false: each function is judged on its domain thinned by the sample rule
  // (Domain::thinned(kRuleSamples)); true: on every point it declares (`run --all-samples`,
  // for the histograms of a nightly run).
  bool all_samples = false;
  // One sample (input_width floats) judged alone in place of the domain: `run --inputs`, which
  // reproduces a value a report quotes (harness/report/gate.h, reproduce_command).
  std::vector<float> only_inputs;
  bool spec_only = false;     // skip the strict judge
  // Samples judged by the derived reference (harness/run/derived_judge.h), spread over the
  // run's; 0: none.
  size_t derived_samples = kDerivedSamples;
  // The differential judge: the library as it was at `against_rev` (harness/report/affected.h,
  // RevisionTree). Each function's GPU values are held against the sets derived from that
  // library's version of its code too (FunctionResult::against). Null: not judged so.
  Compiler* against = nullptr;
  std::string against_rev;
};


// What a function's run needs before there is a device: its placement, its inputs, its kernels
// and the judges' work that needs no GPU value (FunctionUnderTest::prepare). Made by
// SuiteRunner::prepare on any thread (`shaderconf run` prepares its first function while the
// Vulkan instance and device are made) and spent by SuiteRunner::run(prepared). The run's
// result is the one run(f) gives, but for its timings.
struct PreparedRun {
  Placement placed;
  // A contract row that needs no device (ContractRow::check): every value it judged, ahead.
  std::optional<Judgement> checked;
  uint64_t n = 0;
  HugePageVector<float> inputs;  // n * input_width floats: the domain's first n samples
  HarnessBindings io;
  std::vector<uint32_t> spirv, strict_spirv;  // strict_spirv: empty without a strict judge
  JudgeFn judge, strict;                      // prepared; empty: the declaration's own
  double compile_s = 0;
  double ahead_s = 0;  // all of it: placement, domain, compile, the judges' tables
};

// The work a run may do ahead for f (SceneKernels::ahead), or null.
const WorkAhead* work_ahead_of(const FunctionUnderTest& f);

class SuiteRunner {
 public:
  SuiteRunner(Context& ctx, Compiler& compiler, SuiteOptions options = {})
      : ctx_(ctx), compiler_(compiler), options_(options) {}
  FunctionResult run(const FunctionUnderTest& f);
  // The same on another domain or with another judge (benchmarks, quick probes).
  FunctionResult run(const FunctionUnderTest& f, const Domain& domain, const JudgeFn& judge);
  // f's kernel on the given inputs (f.input_width() floats per sample): the GPU outputs.
  std::vector<float> evaluate(const FunctionUnderTest& f, const std::vector<float>& inputs);
  // The work of run(f) that needs no device, done ahead; nothing where there is nothing to
  // gain or anything goes wrong (a missing or skipped function, a scene, a compile error): then
  // run(f) gives the verdict and the error exactly as without it. The judges' tables go on
  // while more() says so (PrepareFn): `shaderconf run` stops them when the device is ready.
  static std::optional<PreparedRun> prepare(const FunctionUnderTest& declared, Compiler& compiler,
                                            const SuiteOptions& options,
                                            const std::function<bool()>& more = [] { return true; });
  FunctionResult run(PreparedRun prepared);  // prepared.placed.f: the placed declaration
  // `declared` judged again on the inputs and judges' tables of `kept` (prepared from it with
  // the same options), on the library as this runner's compiler reads it now: placed and its
  // kernels compiled anew. The tables hold for any library: they come from the declaration's
  // port and the inputs, never from the library's code. `shaderconf watch` (harness/run/watch.h).
  FunctionResult rerun(const FunctionUnderTest& declared, const PreparedRun& kept);
  SuiteOptions& options() { return options_; }  // e.g. a time limit per function run

 private:
  FunctionResult result_of(const FunctionUnderTest& f) const;  // the identity fields filled
  Buffer& reusable(Buffer& b, size_t floats);  // b, grown to hold `floats` where smaller
  // A scene function or a contract row: `scene` records every value of f into the judgement.
  FunctionResult run_scene(const FunctionUnderTest& f, const std::function<void(Judgement&)>& scene);
  FunctionResult run_generated(const FunctionUnderTest& f, const GeneratedKernel& kernel,
                               std::chrono::steady_clock::time_point t0);
  // The device's part of a run, shared by run(f, domain, judge) and run(prepared): buffers,
  // inputs written by `fill` (samples [first, first + count) to `in`, called from several
  // threads on disjoint ranges), the dispatches and both judges. `strict_spirv`: compiled here
  // where empty.
  using InputFill = std::function<void(size_t first, size_t count, float* in)>;
  void execute(const FunctionUnderTest& f, uint64_t n, const InputFill& fill,
               const HarnessBindings& io, const std::vector<uint32_t>& spirv, const JudgeFn& judge,
               std::vector<uint32_t> strict_spirv, const JudgeFn& strict, FunctionResult& r);
  double limit_seconds() const;
  // The differential judge of a run's outputs (see SuiteOptions::against).
  void judge_against(const FunctionUnderTest& f, uint64_t n, size_t samples, const float* in, const float* gpu,
                     const derive::Program& current, const std::vector<derive::UploadedBuffer>& uploaded,
                     FunctionResult& r);
  void record_error(FunctionResult& r, const FunctionUnderTest& f, double limit) const;
  Context& ctx_;
  Compiler& compiler_;
  SuiteOptions options_;
  Buffer in_, out_;  // the generated kernels' inputs and outputs, reused across functions
};

}  // namespace sc
