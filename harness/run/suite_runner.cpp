#include "harness/run/suite_runner.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <span>
#include <sstream>
#include <thread>
#include <type_traits>
#include <variant>

#include "harness/core/error.h"
#include "harness/core/parallel.h"
#include "harness/registry/placement.h"
#include "harness/run/derived_judge.h"
#include "harness/vulkan/compute.h"

namespace sc {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Push {
  uint32_t base, count;
};

// The buffers of a function's kernel: the library-declared data it reads (BoundData) and the
// harness's inputs and outputs in kHarnessSet.
struct BoundBuffers {
  std::vector<Buffer> owned;
  std::vector<BufferBinding> bindings;
  std::vector<BoundData> data;  // what they hold (the derived reference reads it too)
  BoundBuffers(Context& ctx, const FunctionUnderTest& f, const Buffer* in, const Buffer* out, HarnessBindings io) {
    if (const auto& bound = f.kernel().bound) data = bound();
    owned.reserve(data.size());
    for (const auto& d : data) {
      owned.push_back(d.uniform ? uniform_buffer(ctx, d.bytes.size())
                                : Buffer(ctx, d.bytes.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
      std::memcpy(owned.back().data(), d.bytes.data(), d.bytes.size());
      bindings.push_back({d.binding, &owned.back(), d.uniform, d.set});
    }
    bindings.push_back({io.in, in, false, io.set});
    bindings.push_back({io.out, out, false, io.set});
  }
};

// Dispatches the whole domain in chunks; chunk k+1 runs on the device while chunk k is judged.
// Each wait gets what is left of the function's TimeLimit (default_timeout_seconds()).
void dispatch_and_judge(ComputeKernel& kernel, const Buffer& in, const Buffer& out, int win, int wout,
                        uint64_t n, const JudgeFn& judge, Judgement& into, FunctionResult& r, uint64_t chunk) {
  chunk = std::max<uint64_t>(chunk, 1);
  const float* inp = in.as<float>().data();
  const float* outp = out.as<float>().data();
  struct Pending { int ticket; uint64_t first, count; };
  std::vector<Pending> queue;
  auto launch = [&](uint64_t first) {
    const Push push{uint32_t(first), uint32_t(std::min(chunk, n - first))};
    queue.push_back({kernel.submit(push.count, push_bytes(push)), first, push.count});
  };
  uint64_t next = 0;
  if (n) { launch(0); next = std::min(chunk, n); }
  while (!queue.empty()) {
    const Pending p = queue.front();
    queue.erase(queue.begin());
    const auto td = Clock::now();
    kernel.wait(p.ticket, default_timeout_seconds());
    r.dispatch_s += seconds_since(td);
    if (next < n) { launch(next); next = std::min(next + chunk, n); }
    if (!judge) continue;  // a function with no port: the derived reference judges it after the dispatches
    const auto tj = Clock::now();
    judge_parallel(judge, inp, outp, win, wout, p.first, p.count, into);
    r.judge_s += seconds_since(tj);
  }
}

// The function's domain, or the one sample `run --inputs` gives (one factor of one row).
Domain domain_of(const FunctionUnderTest& f, const SuiteOptions& options) {
  if (options.only_inputs.empty()) {
    Domain declared = f.kernel().domain();
    return options.all_samples ? declared : declared.thinned(kRuleSamples);
  }
  return Domain({Factor{int(options.only_inputs.size()), options.only_inputs}});
}

// Samples [first, first + count) of a run of n samples of `d`. A run shorter than the domain
// (--max-samples) takes n of the domain's samples spread over it (spread_index), not its first
// n: a product domain varies its last factor fastest, so its first n samples hold the first
// factor at its first few values, a corner. D_GGX's first 65,536 are NdotH near 0, where a
// D_GGX with `a2 + 1.0` for `a2 - 1.0` passed (issue 28); and not at a fixed stride either,
// which holds a factor whose radix divides it still.
void fill_run(const Domain& d, uint64_t n, size_t first, size_t count, std::span<float> out) {
  if (n >= d.size()) {
    d.fill(first, count, out);
    return;
  }
  const size_t w = size_t(d.width());
  for (size_t k = 0; k < count; ++k) {
    const auto at = size_t(spread_index(first + k, n, d.size()));
    d.fill(at, 1, out.subspan(k * w, w));
  }
}

}  // namespace


const WorkAhead* work_ahead_of(const FunctionUnderTest& f) {
  const auto* scene = std::get_if<SceneKernels>(&f.kind);
  return scene && scene->ahead ? &scene->ahead : nullptr;
}

Buffer& SuiteRunner::reusable(Buffer& b, size_t floats) {
  if (b.size() < floats * sizeof(float)) {
    b = Buffer();  // free the old one before the larger one is allocated
    b = storage_buffer<float>(ctx_, std::max<size_t>(floats, 1));
  }
  return b;
}

FunctionResult SuiteRunner::result_of(const FunctionUnderTest& f) const {
  FunctionResult r;
  r.id = f.name();
  r.function = f.function;
  r.file = f.file;
  r.device = ctx_.info();
  return r;
}

double SuiteRunner::limit_seconds() const {
  return options_.timeout_s > 0 ? options_.timeout_s : time_limit_seconds();
}

// The verdict of a function whose run threw (called in a catch block): "error", with what
// happened. Any exception, not only the harness's own: a std::out_of_range in a judge is one
// function's error, and the suite goes on with the next function.
void SuiteRunner::record_error(FunctionResult& r, const FunctionUnderTest& f, double limit) const {
  r.verdict = Verdict::error;
  try {
    throw;
  } catch (const TimeoutError& e) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", limit);
    r.error = "time limit: " + f.name() + " did not finish within its time limit of " + buf +
              " s (SHADERCONF_TIMEOUT_S; one limit for the whole function, every dispatch of it): " + e.what();
  } catch (const CompileError& e) {
    // A kernel that calls a function its library file no longer declares fails in the
    // generated kernel's text; say which library file was expected to have it.
    const std::string msg = e.what(), first = msg.substr(0, msg.find('\n'));
    const bool in_kernel = first.rfind("kernel ", 0) == 0 || first.rfind("strict kernel ", 0) == 0;
    if (in_kernel && first.find("'" + f.function + "'") != std::string::npos)
      r.error = f.function + " is not defined by " + f.file + " in the library root " +
                compiler_.library_root().string() + " (removed, renamed or its signature changed?):\n" + msg;
    else
      r.error = msg;
  } catch (const Error& e) {
    r.error = e.what();
  } catch (const std::exception& e) {
    r.error = std::string("harness error (a bug of shaderconf, not of the library): ") + e.what();
  } catch (...) {
    r.error = "harness error: an unknown exception";
  }
}

FunctionResult SuiteRunner::run_scene(const FunctionUnderTest& f, const std::function<void(Judgement&)>& scene) {
  const auto t0 = Clock::now();
  FunctionResult r = result_of(f);
  double limit = 0;
  try {
    limit = limit_seconds();
    const TimeLimit scope(limit);
    r.judgement.abs_floor = f.abs_floor;
    scene(r.judgement);
    r.dispatch_s = seconds_since(t0);
    r.samples = r.judgement.values;
    r.spec_verdict = r.judgement.passed() ? Verdict::pass : Verdict::fail;
    r.strict_verdict = Verdict::skipped;
    r.strict_note = "a scene function: judged by its reference's allowed sets alone";
    r.derived.verdict = r.derived.port = Verdict::skipped;
    r.derived.note = "a scene function: its own kernels are not derived";
    r.verdict = *r.spec_verdict;
  } catch (...) {
    record_error(r, f, limit);
  }
  r.wall_s = seconds_since(t0);
  return r;
}

// How a scene function or contract row records its values: its scenes on the device, or a
// row's check without one (ctx null: only a check can be run).
template <class Kind>
std::function<void(Judgement&)> check_of(const FunctionUnderTest& f, const Kind& kind, Context* ctx, Compiler& compiler) {
  if constexpr (std::is_same_v<Kind, ContractRow>)
    if (kind.check) return [&](Judgement& into) { kind.check(SceneCheck{compiler, into, f}); };
  if (!ctx) return {};
  return [&, ctx](Judgement& into) { kind.run(SceneRun{{compiler, into, f}, *ctx}); };
}

FunctionResult SuiteRunner::run(const FunctionUnderTest& declared) {
  const auto t0 = Clock::now();
  // Judged where the library defines it (harness/registry/placement.h), not where this
  // repository's glsl/ keeps it; absent or excluded: `missing`, its own verdict, not an error.
  const Placement placed = place(declared, compiler_);
  if (placed.kind != Placement::judged) {
    FunctionResult r = result_of(declared);
    r.verdict = placed.kind == Placement::missing ? Verdict::missing : Verdict::error;
    r.error = placed.why;
    r.wall_s = seconds_since(t0);
    return r;
  }
  const FunctionUnderTest& f = placed.f;
  return std::visit([&](const auto& kind) {
    if constexpr (std::is_same_v<std::decay_t<decltype(kind)>, GeneratedKernel>) return run_generated(f, kind, t0);
    else return run_scene(f, check_of(f, kind, &ctx_, compiler_));  // a scene function or a contract row: kernels of its own
  }, f.kind);
}

FunctionResult SuiteRunner::run_generated(const FunctionUnderTest& f, const GeneratedKernel& kernel,
                                          std::chrono::steady_clock::time_point t0) {
  // A function that uses a built-in only some stages have cannot run in a compute kernel:
  // skipped here, with what it uses; the tests of that stage judge it where the device has it.
  if (const auto uses = compiler_.library_index().calls().stage_only_uses(f.kernel_roots()); !uses.empty()) {
    FunctionResult r = result_of(f);
    r.verdict = Verdict::skipped;
    std::string what;
    for (const auto& [name, stage] : uses) what += (what.empty() ? "" : ", ") + name + " (" + stage + ")";
    r.error = f.function + " uses " + what + ", which a compute kernel does not have: judged only where that stage runs";
    r.wall_s = seconds_since(t0);
    return r;
  }
  double limit = 0;
  try {
    limit = limit_seconds();
    const TimeLimit scope(limit);  // the domain's generation counts too
    const Domain domain = domain_of(f, options_);
    FunctionResult r = run(f, domain, kernel.judge);
    r.wall_s = seconds_since(t0);
    return r;
  } catch (...) {
    FunctionResult r = result_of(f);
    record_error(r, f, limit);
    r.wall_s = seconds_since(t0);
    return r;
  }
}

FunctionResult SuiteRunner::run(const FunctionUnderTest& declared, const Domain& domain, const JudgeFn& judge) {
  const Placement placed = place(declared, compiler_);
  if (placed.kind != Placement::judged) return run(declared);  // missing or in error, as run(f) says
  const FunctionUnderTest& f = placed.f;
  const auto t0 = Clock::now();
  FunctionResult r = result_of(f);
  double limit = 0;
  try {
    limit = limit_seconds();
    const TimeLimit scope(limit);  // nested in run(f)'s: it never extends it
    const GeneratedKernel& kernel = f.kernel();  // a scene function has none to run on a domain
    if (domain.width() != f.input_width())
      throw Error(f.name() + ": domain has " + std::to_string(domain.width()) +
                  " floats per sample, the signature " + std::to_string(f.input_width()));
    uint64_t n = domain.size();
    if (options_.max_samples && n > options_.max_samples) n = options_.max_samples;

    const auto tc = Clock::now();
    const HarnessBindings io = harness_bindings(f, compiler_);
    const auto spirv = compiler_.compile(kernel_shader(f, false, io));
    r.compile_s = seconds_since(tc);
    execute(f, n, [&](size_t first, size_t count, float* in) {
      fill_run(domain, n, first, count, std::span<float>(in, count * size_t(f.input_width())));
    }, io, spirv, judge, {}, kernel.strict, r);
  } catch (...) {
    record_error(r, f, limit);
  }
  r.wall_s = seconds_since(t0);
  return r;
}

std::optional<PreparedRun> SuiteRunner::prepare(const FunctionUnderTest& declared, Compiler& compiler,
                                                const SuiteOptions& options, const std::function<bool()>& more) {
  const auto t0 = Clock::now();
  try {
    PreparedRun p{place(declared, compiler)};
    const FunctionUnderTest& f = p.placed.f;
    // A contract row that needs no device is judged here, whole (contract_layout, the whole
    // suite's first function: its result no longer waits for the device's making).
    if (const auto* row = std::get_if<ContractRow>(&f.kind); row && row->check && p.placed.kind == Placement::judged) {
      const TimeLimit scope(options.timeout_s > 0 ? options.timeout_s : time_limit_seconds());
      Judgement j;
      j.abs_floor = f.abs_floor;
      check_of(f, *row, nullptr, compiler)(j);
      p.checked = std::move(j);
      p.ahead_s = seconds_since(t0);
      return p;
    }
    const GeneratedKernel* kernel = f.generated();
    if (p.placed.kind != Placement::judged || !kernel || !kernel->prepare) return std::nullopt;
    if (!compiler.library_index().calls().stage_only_uses(f.kernel_roots()).empty()) return std::nullopt;
    const TimeLimit scope(options.timeout_s > 0 ? options.timeout_s : time_limit_seconds());
    const Domain domain = domain_of(f, options);
    if (domain.width() != f.input_width()) return std::nullopt;
    p.n = domain.size();
    if (options.max_samples && p.n > options.max_samples) p.n = options.max_samples;
    p.inputs.resize(size_t(p.n) * size_t(f.input_width()));
    fill_run(domain, p.n, 0, size_t(p.n), p.inputs);
    const auto tc = Clock::now();
    p.io = harness_bindings(f, compiler);
    p.spirv = compiler.compile(kernel_shader(f, false, p.io));
    if (kernel->strict && !options.spec_only) p.strict_spirv = compiler.compile(kernel_shader(f, true, p.io));
    p.compile_s = seconds_since(tc);
    p.judge = kernel->prepare(p.inputs.data(), size_t(p.n), more);
    if (kernel->strict && kernel->prepare_strict && !options.spec_only)
      p.strict = kernel->prepare_strict(p.inputs.data(), size_t(p.n), more);
    p.ahead_s = seconds_since(t0);
    return p;
  } catch (...) {
    return std::nullopt;  // run(f) meets the same error, and reports it as it always does
  }
}

FunctionResult SuiteRunner::run(PreparedRun p) {
  if (p.checked) {
    FunctionResult r = run_scene(p.placed.f, [&](Judgement& into) { into = *std::move(p.checked); });
    r.wall_s += p.ahead_s;
    return r;
  }
  const auto t0 = Clock::now();
  const FunctionUnderTest& f = p.placed.f;
  FunctionResult r = result_of(f);
  double limit = 0;
  try {
    limit = limit_seconds();
    const TimeLimit scope(limit);
    r.compile_s = p.compile_s;
    const GeneratedKernel& kernel = f.kernel();
    const HugePageVector<float>& inputs = p.inputs;
    const size_t width = size_t(f.input_width());
    execute(f, p.n, [&](size_t first, size_t count, float* in) {
      std::copy(inputs.begin() + long(first * width), inputs.begin() + long((first + count) * width), in);
    }, p.io, p.spirv,
            p.judge ? p.judge : kernel.judge, std::move(p.strict_spirv), p.strict ? p.strict : kernel.strict, r);
  } catch (...) {
    record_error(r, f, limit);
  }
  // The function's own time includes what was done ahead (on another core, while the device
  // was made): wall_s says what it cost, the run's start-up line when it was paid.
  r.wall_s = seconds_since(t0) + p.ahead_s;
  return r;
}

FunctionResult SuiteRunner::rerun(const FunctionUnderTest& declared, const PreparedRun& kept) {
  const auto t0 = Clock::now();
  const Placement placed = place(declared, compiler_);
  const FunctionUnderTest& f = placed.f;
  // Whatever the prepared run cannot stand for (the function moved out of reach of a kernel,
  // a built-in of another stage now used) is judged, or refused, as run(f) does.
  const GeneratedKernel* kernel = f.generated();
  if (placed.kind != Placement::judged || !kernel ||
      !compiler_.library_index().calls().stage_only_uses(f.kernel_roots()).empty())
    return run(declared);
  FunctionResult r = result_of(f);
  double limit = 0;
  try {
    limit = limit_seconds();
    const TimeLimit scope(limit);
    const auto tc = Clock::now();
    const HarnessBindings io = harness_bindings(f, compiler_);
    const auto spirv = compiler_.compile(kernel_shader(f, false, io));
    std::vector<uint32_t> strict_spirv;
    if (kernel->strict && !options_.spec_only) strict_spirv = compiler_.compile(kernel_shader(f, true, io));
    r.compile_s = seconds_since(tc);
    const size_t width = size_t(f.input_width());
    execute(f, kept.n, [&](size_t first, size_t count, float* in) {
      std::copy(kept.inputs.begin() + long(first * width), kept.inputs.begin() + long((first + count) * width), in);
    }, io, spirv, kept.judge ? kept.judge : kernel->judge, std::move(strict_spirv), kept.strict ? kept.strict : kernel->strict, r);
  } catch (...) {
    record_error(r, f, limit);
  }
  r.wall_s = seconds_since(t0);
  return r;
}

void SuiteRunner::execute(const FunctionUnderTest& f, uint64_t n, const InputFill& fill,
                          const HarnessBindings& io, const std::vector<uint32_t>& spirv, const JudgeFn& judge,
                          std::vector<uint32_t> strict_spirv, const JudgeFn& strict, FunctionResult& r) {
  r.samples = n;
  const int win = f.input_width(), wout = f.output_width();
  const auto ts = Clock::now();
  // The input and output buffers are kept from one function to the next and grown when a
  // domain needs more: allocating (and first touching) hundreds of MB per function would
  // cost more than filling them.
  Buffer& in = reusable(in_, size_t(n) * size_t(win));
  Buffer& out = reusable(out_, size_t(n) * size_t(wout));
  // The inputs written and the outputs set on every core: the device is idle meanwhile, and at
  // 2^24 samples these 192 MB were more of a run than its judge (issue 17). An output the
  // kernel does not write reads as NaN (a failure), never as a value left over from the
  // previous function.
  float* inp = in.as<float>().data();
  float* outp = out.as<float>().data();
  parallel_parts(size_t(n), size_t(1) << 16, [&](unsigned, size_t a, size_t b) {
    fill(a, b - a, inp + a * size_t(win));
    std::fill(outp + a * size_t(wout), outp + b * size_t(wout), std::numeric_limits<float>::quiet_NaN());
  });
  BoundBuffers bound(ctx_, f, &in, &out, io);
  ComputeKernel kernel(ctx_, f.name(), spirv, bound.bindings, sizeof(Push));
  r.setup_s = seconds_since(ts);

  r.judgement.abs_floor = f.abs_floor;
  dispatch_and_judge(kernel, in, out, win, wout, n, judge, r.judgement, r, options_.chunk);
  if (judge) r.spec_verdict = r.judgement.passed() ? Verdict::pass : Verdict::fail;

  // The derived reference, on the outputs just read back (the strict kernel below writes over
  // them): the sets derived from this very module's SPIR-V. A function with no port is judged
  // by it alone, on every sample of its (smaller) domain.
  const size_t derived_samples = judge ? options_.derived_samples : (options_.derived_samples ? size_t(n) : 0);
  if (derived_samples == 0) {
    r.derived.verdict = r.derived.port = Verdict::skipped;
    r.derived.note = "not asked for (--derived-samples 0)";
  } else {
    const auto tj = Clock::now();
    std::vector<derive::UploadedBuffer> uploaded;
    for (const BoundData& d : bound.data) uploaded.push_back({d.set, d.binding, d.uniform, d.bytes});
    const derive::Program program(spirv, io, win, wout, &compiler_.library_index(), uploaded);
    judge_derived(program, f, inp, outp, n, derived_samples, r.derived);
    if (options_.against) judge_against(f, n, derived_samples, inp, outp, program, uploaded, r);
    r.judge_s += seconds_since(tj);
  }

  // The strict judge: lavapipe's evaluation as written, against the float port.
  r.strict_verdict = Verdict::skipped;
  if (!f.kernel().strict) r.strict_note = "no strict model declared";
  else if (!ctx_.info().is_lavapipe()) r.strict_note = "the strict judge is lavapipe's alone (spec judge only on " + ctx_.info().driver_name + ")";
  else if (!ctx_.info().signed_zero_inf_nan_preserve_float32) r.strict_note = "device lacks SignedZeroInfNanPreserve for 32-bit floats";
  else if (options_.spec_only) r.strict_note = "disabled";
  else {
    if (strict_spirv.empty()) {
      const auto tc2 = Clock::now();
      strict_spirv = compiler_.compile(kernel_shader(f, true, io));
      r.compile_s += seconds_since(tc2);
    }
    ComputeKernel strict_kernel(ctx_, f.name() + " (strict)", strict_spirv, bound.bindings, sizeof(Push));
    dispatch_and_judge(strict_kernel, in, out, win, wout, n, strict, r.strict, r, options_.chunk);
    r.strict_verdict = r.strict.passed() ? Verdict::pass : Verdict::fail;
  }
  const bool derived_ok = r.derived.verdict != Verdict::fail && r.derived.port != Verdict::fail;
  if (!judge && r.derived.verdict != Verdict::pass && r.derived.verdict != Verdict::fail) {
    // Nothing judged it: not a pass, and not a failure of the library either.
    r.verdict = Verdict::skipped;
    r.error = "no port, and the derived reference did not judge it: " + r.derived.note;
    return;
  }
  const bool port_ok = !judge || r.spec_verdict == Verdict::pass;
  r.verdict = port_ok && r.strict_verdict != Verdict::fail && derived_ok ? Verdict::pass : Verdict::fail;
}

void SuiteRunner::judge_against(const FunctionUnderTest& f, uint64_t n, size_t samples, const float* in,
                                const float* gpu, const derive::Program& current,
                                const std::vector<derive::UploadedBuffer>& uploaded, FunctionResult& r) {
  DerivedJudgement& a = r.against;
  const std::string rev = options_.against_rev.empty() ? std::string("the old revision") : options_.against_rev;
  // Where the old library defines it, as it placed it then: a function moved to another
  // file is the same function.
  const Placement old = place(f, *options_.against);
  if (old.kind != Placement::judged) {
    a.verdict = a.port = Verdict::skipped;
    a.note = old.kind == Placement::missing ? "new since " + rev + ": the old library does not define it"
                                           : rev + ": " + old.why;
    return;
  }
  try {
    const HarnessBindings io = harness_bindings(old.f, *options_.against);
    const auto spirv = options_.against->compile(kernel_shader(old.f, false, io));
    const derive::Program program(spirv, io, f.input_width(), f.output_width(), &options_.against->library_index(),
                                  uploaded);
    // The old code's sets judge the GPU's values; its own value in double is the reference
    // (the port says what was meant, and is held against the current code already).
    judge_derived(program, f, in, gpu, n, samples, a, /*with_port=*/false);
  } catch (const Error& e) {
    a = DerivedJudgement{};
    a.verdict = a.port = Verdict::skipped;
    a.note = rev + "'s kernel of " + f.name() + " did not compile: " + std::string(e.what()).substr(0, 400);
    return;
  }
  a.port = Verdict::skipped;
  a.note = (a.verdict == Verdict::pass   ? "within the rules of " + rev + "'s code"
            : a.verdict == Verdict::fail ? "changes the maths of " + rev + "'s code"
                                         : rev + ": " + a.note);
  // Both sets at each worst value: the current code's beside the old one's that it left.
  std::vector<Interval> sets(static_cast<size_t>(f.output_width()));
  for (const SampleFailure& w : a.gpu.worst) {
    AllowedFloats now{0, 0, true};
    if (!current.evaluate(w.inputs.v.data(), sets.data())) now = allowed_floats(sets[size_t(w.component)]);
    a.current_sets.push_back(now);
  }
}

std::vector<float> SuiteRunner::evaluate(const FunctionUnderTest& declared, const std::vector<float>& inputs) {
  const Placement placed = place(declared, compiler_);  // where the library defines it, as run(f) judges it
  if (placed.kind != Placement::judged) throw Error(declared.name() + ": " + placed.why);
  const FunctionUnderTest& f = placed.f;
  (void)f.kernel();  // throws for a scene function: it has no kernel to evaluate
  const size_t n = inputs.size() / size_t(f.input_width());
  const HarnessBindings io = harness_bindings(f, compiler_);
  const auto spirv = compiler_.compile(kernel_shader(f, false, io));
  Buffer in = storage_buffer<float>(ctx_, inputs.size());
  Buffer out = storage_buffer<float>(ctx_, n * size_t(f.output_width()));
  std::copy(inputs.begin(), inputs.end(), in.as<float>().begin());
  BoundBuffers bound(ctx_, f, &in, &out, io);
  ComputeKernel k(ctx_, f.name(), spirv, bound.bindings, sizeof(Push));
  const Push push{0, uint32_t(n)};
  const TimeLimit scope(limit_seconds());
  k.run(n, push_bytes(push), default_timeout_seconds());
  const auto o = out.as<float>();
  return {o.begin(), o.begin() + long(n * size_t(f.output_width()))};
}


}  // namespace sc
