// How the worker process of a mutation campaign (campaign.h) judges one mutant: the observers
// that pass on the unmutated library run on the mutant, in order, until one fails.
//
// What a mutant does not change is done once per observer, not once per mutant: the inputs
// and the judges' tables (SuiteRunner::prepare; they come from the port and the inputs, never
// from the library's code), the unmutated kernel's optimised SPIR-V that equivalence is
// decided against, and the time limit. The kernel compiled to decide equivalence is the one
// that runs. A run stops at the first block of samples its port or strict judge fails: one
// value outside its set fails the function (Judgement::passed), so the values after it cannot
// change the outcome.
#pragma once

#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "harness/mutate/campaign.h"
#include "harness/run/suite_runner.h"

namespace sc {

class MutantJudge {
 public:
  // `compiler` reads the scratch copy; `unmutated` (derived_only) the original library.
  MutantJudge(Compiler& compiler, const CampaignOptions& options, Compiler* unmutated);
  const DeviceInfo& device() const { return ctx_->info(); }

  // f on the unmutated library: nullopt where it passes (it judges mutants from then on), else
  // its verdict and why it does not pass.
  std::optional<std::pair<std::string, std::string>> admit(const FunctionUnderTest* f);
  bool judges(const FunctionUnderTest* f) const { return admitted_.count(f) != 0; }

  // A mutant judged by `observers` (those of its observers that judge): `apply` writes it into
  // the scratch copy. Throws CompileError where a kernel does not compile (stillborn).
  Outcome judge(const std::vector<const FunctionUnderTest*>& observers, const std::function<void()>& apply);

 private:
  struct Admitted {
    double limit_s = 0;
    std::vector<uint32_t> optimized;  // the unmutated kernel, optimised; empty for a scene
    ShaderSource kernel;              // its kernel, compiled from each mutant
  };
  // The inputs and judges' tables of f, prepared on the unmutated library (kept for the last
  // observers run: mutants come grouped by function, and a table can be tens of MB). Null where
  // the function has none to prepare (SuiteRunner::prepare).
  const PreparedRun* prepared(const FunctionUnderTest* f);
  FunctionResult run(const FunctionUnderTest* f, const std::vector<uint32_t>* mutant_spirv);
  void renew_after_timeout();
  bool fails(const FunctionResult& r) const;

  Compiler& compiler_;
  bool derived_only_;
  SuiteOptions suite_;
  Context* ctx_;
  std::unique_ptr<SuiteRunner> runner_;
  std::map<const FunctionUnderTest*, Admitted> admitted_;
  std::list<std::pair<const FunctionUnderTest*, PreparedRun>> kept_;  // most recent first
};

// A judge that throws StoppedAtFailure once `inner` records a failure in a block.
struct StoppedAtFailure : std::exception {
  const char* what() const noexcept override;
};
JudgeFn stop_at_first_failure(JudgeFn inner);

}  // namespace sc
