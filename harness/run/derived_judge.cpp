#include "harness/run/derived_judge.h"

#include <algorithm>
#include <vector>

#include "harness/core/parallel.h"

namespace sc {


void judge_derived(const derive::Program& program, const FunctionUnderTest& f, const float* in, const float* gpu,
                   uint64_t n, uint64_t most, DerivedJudgement& into, bool with_port) {
  const int win = f.input_width(), wout = f.output_width();
  // A circular function's port is not held against the code: its exact value takes fract of
  // an exact phase, the code fract of a float one, and next to a whole turn the two lie one
  // float of the phase apart on either side of the wrap (interleaved_gradient_noise: the port's
  // 0.9999993 where the code's floats stop at 0.9999962). The circular judge holds them on the
  // circle already.
  const ValueFn& values = f.kernel().values;
  const bool port_value = values && with_port;  // the reference of the statistics
  const bool holds_port = port_value && !f.circular;
  into.gpu.abs_floor = f.abs_floor;
  into.port_values.abs_floor = f.abs_floor;
  if (!program.derivable()) {
    into.verdict = into.port = Verdict::skipped;
    into.note = program.not_derivable();
    return;
  }
  const uint64_t count = std::min(n, most);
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
    // Blocks of samples gathered into one array: the program's batch evaluation runs a
    // lowered program kLanes samples at a time.
    constexpr size_t kBlock = 64;
    std::vector<float> xs(kBlock * size_t(win));
    std::vector<Interval> sets(kBlock * size_t(wout));
    std::vector<std::string> why(kBlock);
    std::vector<Real> port(static_cast<size_t>(wout));
    uint64_t at[kBlock];
    for (size_t k0 = a; k0 < b; k0 += kBlock) {
      const size_t m = std::min(kBlock, b - k0);
      for (size_t i = 0; i < m; ++i) {
        const uint64_t s = at[i] = spread_index(k0 + i, count, n);
        std::copy(in + s * uint64_t(win), in + (s + 1) * uint64_t(win), xs.begin() + long(i * size_t(win)));
      }
      program.evaluate(xs.data(), m, sets.data(), why.data());
      for (size_t i = 0; i < m; ++i) {
        const uint64_t s = at[i];
        const float* x = in + s * uint64_t(win);
        const float* g = gpu + s * uint64_t(wout);
        if (!why[i].empty()) {
          if (part.underived++ == 0) part.first_why = why[i];
          continue;
        }
        if (port_value) values(x, port.data());
        for (int c = 0; c < wout; ++c) {
          const Interval& set = sets[i * size_t(wout) + size_t(c)];
          const AllowedFloats allowed = allowed_floats(set);
          // The port's exact value stands for what was meant: its nearest float lies in the
          // allowed floats [float_down(lo), float_up(hi)] of every set that holds the exact
          // value, since rounding to nearest is monotone; outside, the code computes other maths.
          const double reference = port_value ? double(port[size_t(c)]) : set.closed().v;
          part.gpu.add_width(allowed);
          part.gpu.record(s, c, x, win, g[c], reference, allowed);
          if (holds_port) part.port.record(s, c, x, win, float(port[size_t(c)]), reference, allowed);
        }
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
  into.port = !holds_port ? Verdict::skipped : into.port_values.passed() ? Verdict::pass : Verdict::fail;
}

}  // namespace sc
