#include "harness/suite.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "harness/error.h"
#include "harness/kernel.h"

namespace sc {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Push {
  uint32_t base, count;
};

}  // namespace

FunctionResult SuiteRunner::run(const FunctionUnderTest& f) {
  const auto t0 = Clock::now();
  FunctionResult r;
  r.id = f.name();
  r.function = f.function;
  r.file = f.file;
  r.device = ctx_.info();
  try {
    const Domain domain = f.domain();
    if (domain.width() != f.input_width())
      throw Error(f.name() + ": domain has " + std::to_string(domain.width()) +
                  " floats per sample, the signature " + std::to_string(f.input_width()));
    uint64_t n = domain.size();
    if (options_.max_samples && n > options_.max_samples) n = options_.max_samples;
    r.samples = n;
    const int win = f.input_width(), wout = f.output_width();

    const auto tc = Clock::now();
    const auto spirv = compiler_.compile({"kernel " + f.name(), kernel_source(f), Stage::compute, {}});
    r.compile_s = seconds_since(tc);

    Buffer in = storage_buffer<float>(ctx_, size_t(n) * size_t(win));
    Buffer out = storage_buffer<float>(ctx_, size_t(n) * size_t(wout));
    domain.fill(0, size_t(n), in.as<float>());
    ComputeKernel kernel(ctx_, f.name(), spirv, {{0, &in}, {1, &out}}, sizeof(Push));

    const double timeout = options_.timeout_s > 0 ? options_.timeout_s : default_timeout_seconds();
    const uint64_t chunk = std::max<uint64_t>(options_.chunk, 1);
    const float* inp = in.as<float>().data();
    const float* outp = out.as<float>().data();
    // Chunk k+1 runs on the device while chunk k is judged here.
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
      kernel.wait(p.ticket, timeout);
      r.dispatch_s += seconds_since(td);
      if (next < n) { launch(next); next = std::min(next + chunk, n); }
      const auto tj = Clock::now();
      f.judge(inp + p.first * uint64_t(win), outp + p.first * uint64_t(wout), p.first,
              size_t(p.count), r.judgement);
      r.judge_s += seconds_since(tj);
    }
    r.verdict = r.judgement.passed() ? "pass" : "fail";
  } catch (const Error& e) {
    r.verdict = "error";
    r.error = e.what();
  }
  r.wall_s = seconds_since(t0);
  return r;
}

std::string FunctionResult::report(const FunctionUnderTest& f) const {
  std::ostringstream s;
  s << function << " (" << file << ") on " << device.name << ": ";
  if (verdict == "error") {
    s << "did not run:\n" << error;
    return s.str();
  }
  const Judgement& j = judgement;
  const auto pct = [&](uint64_t k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g%%", j.values ? 100.0 * double(k) / double(j.values) : 0.0);
    return std::string(buf);
  };
  s << j.failed << " of " << j.values << " values outside the allowed set (" << pct(j.failed)
    << ")";
  if (j.failed_nonfinite) s << ", " << j.failed_nonfinite << " of them NaN or infinite";
  s << "; " << j.unconstrained << " values unconstrained (the rules allow anything there)\n"
    << "distance from the double reference: max " << j.stats.max_ulp() << " ULP, p99.9 "
    << j.stats.percentile(0.999) << ", p99 " << j.stats.percentile(0.99) << "; "
    << j.stats.nonfinite() << " non-finite mismatches\n";
  if (!f.domain_note.empty()) s << "inputs: " << f.domain_note << "\n";
  if (!j.worst.empty()) {
    s << "worst values:\n";
    const auto names = f.input_names();
    for (size_t i = 0; i < j.worst.size(); ++i)
      s << "  " << i + 1 << ". " << describe_failure(function, names, j.worst[i]) << "\n";
    if (j.failed > j.worst.size())
      s << "and " << j.failed - j.worst.size() << " other values failed\n";
  }
  return s.str();
}

}  // namespace sc
