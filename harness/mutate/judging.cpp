#include "harness/mutate/judging.h"

#include <algorithm>
#include <atomic>
#include <sstream>

#include "harness/core/error.h"

namespace sc {

namespace {

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// Why a function under test did not pass: the first line of its error, or its numbers.
std::string failure_detail(const FunctionResult& r) {
  return r.verdict == Verdict::error ? first_line(r.error)
                                     : std::to_string(r.judgement.failed) + " of " + std::to_string(r.judgement.values) +
                                           " values outside the allowed set (strict judge: " +
                                           std::string(to_string(r.strict_verdict)) + ")";
}

constexpr size_t kKeptPrepared = 12;

// Where a stopped run stopped: the judge that failed and the first sample of its block. The
// judges of one run share it; blocks are judged on several threads.
struct StopPoint {
  std::atomic<uint64_t> first{UINT64_MAX};
  std::atomic<int> judge{0};  // 1 port, 2 strict
};

JudgeFn stopping(JudgeFn inner, std::shared_ptr<StopPoint> at, int which) {
  return [inner = std::move(inner), at = std::move(at), which](const float* in, const float* gpu, uint64_t first,
                                                               size_t n, Judgement& into) {
    const uint64_t before = into.failed;
    inner(in, gpu, first, n, into);
    if (into.failed == before) return;
    uint64_t seen = at->first.load();
    while (first < seen && !at->first.compare_exchange_weak(seen, first)) {
    }
    at->judge.store(which);
    throw StoppedAtFailure();
  };
}

// A run that a stopping judge ended: an error by its verdict (failure_detail quotes it), since
// its counts stopped with it.
FunctionResult stopped(FunctionResult r, const StopPoint& at) {
  if (r.verdict == Verdict::error && r.error.find(StoppedAtFailure().what()) != std::string::npos)
    r.error = "values outside the allowed set of the " + std::string(at.judge == 2 ? "strict" : "port") +
              " judge in the block from sample " + std::to_string(at.first.load()) +
              " (the run stopped there: one such value fails the function)";
  return r;
}

}  // namespace

const char* StoppedAtFailure::what() const noexcept {
  return "mutate: a value outside its allowed set; the run stops at its block";
}

JudgeFn stop_at_first_failure(JudgeFn inner) {
  return stopping(std::move(inner), std::make_shared<StopPoint>(), 1);
}

MutantJudge::MutantJudge(Compiler& compiler, const CampaignOptions& o, Compiler* unmutated)
    : compiler_(compiler), derived_only_(o.derived_only) {
  suite_.max_samples = o.max_samples;
  suite_.all_samples = o.all_samples;
  if (unmutated) {
    suite_.against = unmutated;
    suite_.against_rev = "the unmutated library";
    if (!suite_.max_samples) suite_.max_samples = kDerivedSamples;
  }
  ctx_ = &Context::shared({.device = o.device, .validation = o.validation, .robust_buffer_access = true});
  runner_ = std::make_unique<SuiteRunner>(*ctx_, compiler_, suite_);
}

// What kills: a failure, or (derived) values outside the unmutated code's sets.
bool MutantJudge::fails(const FunctionResult& r) const {
  return !r.passed() || (derived_only_ && r.against.verdict == Verdict::fail);
}

void MutantJudge::renew_after_timeout() {
  if (!ctx_->poisoned()) return;
  runner_.reset();
  ctx_ = &Context::renew_shared();
  runner_ = std::make_unique<SuiteRunner>(*ctx_, compiler_, suite_);
}

const PreparedRun* MutantJudge::prepared(const FunctionUnderTest* f) {
  auto it = std::find_if(kept_.begin(), kept_.end(), [&](const auto& k) { return k.first == f; });
  if (it != kept_.end()) {
    kept_.splice(kept_.begin(), kept_, it);
    return &kept_.front().second;
  }
  // Prepared on whatever the scratch copy holds, a mutant too: the tables come from the port
  // and the inputs alone, and a mutant's kernels are compiled (judge()) before any runs.
  auto p = SuiteRunner::prepare(*f, compiler_, suite_);
  if (!p) return nullptr;  // run(f) judges it, or says why it cannot
  kept_.emplace_front(f, std::move(*p));
  if (kept_.size() > kKeptPrepared) kept_.pop_back();
  return &kept_.front().second;
}

FunctionResult MutantJudge::run(const FunctionUnderTest* f, const std::vector<uint32_t>* mutant_spirv) {
  const GeneratedKernel* declared = f->generated();
  const PreparedRun* kept = !declared || derived_only_ ? nullptr : prepared(f);
  if (!kept) {
    if (!mutant_spirv || !declared || !declared->judge) return runner_->run(*f);
    FunctionUnderTest g = *f;  // judged as declared, stopping at its first failing block
    GeneratedKernel& k = *g.generated();
    auto at = std::make_shared<StopPoint>();
    k.judge = stopping(k.judge, at, 1);
    if (k.strict) k.strict = stopping(k.strict, at, 2);
    return stopped(runner_->run(g), *at);
  }
  PreparedRun p = *kept;
  if (mutant_spirv) {
    p.spirv = *mutant_spirv;
    p.strict_spirv.clear();  // compiled from the mutant by the run, where it gets that far
    auto at = std::make_shared<StopPoint>();
    const GeneratedKernel& placed = p.placed.f.kernel();
    p.judge = stopping(p.judge ? p.judge : placed.judge, at, 1);
    if (placed.strict) p.strict = stopping(p.strict ? p.strict : placed.strict, at, 2);
    return stopped(runner_->run(std::move(p)), *at);
  }
  return runner_->run(std::move(p));
}

std::optional<std::pair<std::string, std::string>> MutantJudge::admit(const FunctionUnderTest* f) {
  runner_->options().timeout_s = 0;
  FunctionResult r = run(f, nullptr);
  ctx_->take_validation_messages();
  if (derived_only_ && r.passed() && r.against.verdict != Verdict::pass) {
    r.verdict = Verdict::skipped;  // not judged by the unmutated code's sets: it cannot kill
    r.error = "the derived reference does not judge it: " + r.against.note;
  }
  if (fails(r)) {
    renew_after_timeout();
    return std::pair{std::string(to_string(r.verdict)), failure_detail(r)};
  }
  // Its time sets its limit on the mutants: 10 times its own time, at least 2 s (a mutant that
  // loops until lavapipe's 65,535-iteration cut takes hundreds of times longer, while
  // run-to-run noise on a loaded machine stays within a factor of 3).
  Admitted a{std::max(2.0, 10 * r.wall_s), {}, {}};
  // The kernel that decides a mutant's fate is the one that runs: placed, with the harness's
  // bindings, where the function was prepared. A scene function's kernel_source stands for
  // its includes; its code runs in its own kernels, fragment ones among them, so the stand-in
  // compiles in the fragment stage, where derivatives exist. Only generated kernels can prove
  // equivalence.
  const bool scene = !f->generated();
  const PreparedRun* p = scene || derived_only_ ? nullptr : prepared(f);
  a.kernel = p ? kernel_shader(p->placed.f, false, p->io) : kernel_shader(place(*f, compiler_).f);
  if (scene) a.kernel.stage = Stage::fragment;
  else a.optimized = optimized_for_comparison(p ? p->spirv : compiler_.compile(a.kernel));
  admitted_[f] = std::move(a);
  return std::nullopt;
}

Outcome MutantJudge::judge(const std::vector<const FunctionUnderTest*>& obs, const std::function<void()>& apply) {
  apply();
  if (obs.empty()) return {"unjudged", "", "no function under test that reaches it passes on the unmutated library", 0};
  // Compile every observer's kernel first: a mutant that does not compile is stillborn, and
  // one whose every kernel optimises to the original's is equivalent.
  std::vector<std::vector<uint32_t>> words(obs.size());
  bool same = true;
  for (size_t k = 0; k < obs.size(); ++k) {
    const FunctionUnderTest* f = obs[k];
    const Admitted& a = admitted_.at(f);
    words[k] = compiler_.compile(a.kernel);
    same = same && f->generated() && optimized_for_comparison(words[k]) == a.optimized;
  }
  if (same) return {"equivalent", "", "every observer's optimised SPIR-V equals the original's", 0};
  for (size_t k = 0; k < obs.size(); ++k) {
    const FunctionUnderTest* f = obs[k];
    runner_->options().timeout_s = admitted_.at(f).limit_s;
    FunctionResult r = run(f, &words[k]);
    for (const auto& msg : ctx_->take_validation_messages()) {
      r.verdict = Verdict::error;
      r.error += "validation layer: " + msg + "\n";
    }
    renew_after_timeout();
    if (!fails(r)) continue;
    return {"killed", f->name(),
            r.passed() ? r.against.note + ": " + std::to_string(r.against.gpu.failed) + " of " +
                             std::to_string(r.against.gpu.values) + " values outside its sets"
                       : failure_detail(r),
            0};
  }
  std::ostringstream dd;
  for (const auto* f : obs) dd << (dd.tellp() ? "; " : "") << f->name();
  return {"survived", "", "observed by " + dd.str(), 0};
}

}  // namespace sc
