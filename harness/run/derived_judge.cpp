#include "harness/run/derived_judge.h"

#include <algorithm>
#include <vector>

#include "harness/core/parallel.h"

namespace sc {

uint64_t derived_sample_count(uint64_t n, uint64_t most) { return std::min(n, most); }

uint64_t derived_sample(uint64_t k, uint64_t n, uint64_t count) {
  return count >= n ? k : uint64_t((unsigned __int128)k * n / count);
}

void judge_derived(const derive::Program& program, const FunctionUnderTest& f, const float* in, const float* gpu,
                   uint64_t n, uint64_t most, DerivedJudgement& into) {
  const int win = f.input_width(), wout = f.output_width();
  into.gpu.abs_floor = f.abs_floor;
  into.port_values.abs_floor = f.abs_floor;
  if (!program.derivable()) {
    into.verdict = into.port = Verdict::skipped;
    into.note = program.not_derivable();
    return;
  }
  const uint64_t count = derived_sample_count(n, most);
  into.samples = count;
  struct Part {
    Judgement gpu, port;
    uint64_t underived = 0;
    std::string first_why;
  };
  std::vector<Part> parts(judge_threads());
  for (auto& p : parts) p.gpu.abs_floor = p.port.abs_floor = f.abs_floor;
  // 64 samples a part at least: a few hundred microseconds of derivation, worth a thread.
  parallel_parts(size_t(count), 64, [&](unsigned t, size_t a, size_t b) {
    Part& part = parts[t];
    std::vector<Interval> sets(static_cast<size_t>(wout));
    std::vector<Real> port(static_cast<size_t>(wout));
    for (size_t k = a; k < b; ++k) {
      const uint64_t s = derived_sample(k, n, count);
      const float* x = in + s * uint64_t(win);
      const float* g = gpu + s * uint64_t(wout);
      if (const auto why = program.evaluate(x, sets.data())) {
        if (part.underived++ == 0) part.first_why = *why;
        continue;
      }
      if (f.values) f.values(x, port.data());
      for (int c = 0; c < wout; ++c) {
        const AllowedFloats allowed = allowed_floats(sets[size_t(c)]);
        // The port's exact value stands for what was meant: its nearest float lies in the
        // allowed floats [float_down(lo), float_up(hi)] of every set that holds the exact
        // value, since rounding to nearest is monotone; outside, the code computes other maths.
        const double reference = f.values ? double(port[size_t(c)]) : sets[size_t(c)].closed().v;
        part.gpu.add_width(allowed);
        part.gpu.record(s, c, x, win, g[c], reference, allowed);
        if (f.values) part.port.record(s, c, x, win, float(port[size_t(c)]), reference, allowed);
      }
    }
  });
  for (const Part& p : parts) {
    into.gpu.merge(p.gpu);
    into.port_values.merge(p.port);
    if (p.underived && into.underived == 0) into.note = p.first_why;
    into.underived += p.underived;
  }
  if (into.underived == count) {
    into.verdict = into.port = Verdict::skipped;
    if (into.note.empty()) into.note = "nothing derived";
    return;
  }
  into.verdict = into.gpu.passed() ? Verdict::pass : Verdict::fail;
  into.port = !f.values ? Verdict::skipped : into.port_values.passed() ? Verdict::pass : Verdict::fail;
}

}  // namespace sc
