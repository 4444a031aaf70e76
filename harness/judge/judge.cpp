#include "harness/judge/judge.h"

#include "harness/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <utility>
#include <vector>
#include <cinttypes>
#include <cstdio>
#include <sstream>

namespace sc {

namespace {

bool finite(float x) { return std::isfinite(x); }

// ULP steps from x to the nearest float of [first, last]; 0 when inside.
uint64_t outside(float x, const AllowedFloats& a) {
  if (x < a.first) return ulp_distance(x, a.first);
  if (x > a.last) return ulp_distance(x, a.last);
  return 0;
}

std::string num(double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

}  // namespace

std::string hex(float x) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08" PRIx32, std::bit_cast<uint32_t>(x));
  return buf;
}

// ceil(100 d / edge), at most 1000, in double: the 64-bit integer division it was took ~40 %
// of record()'s time (perf, 12-20). d and edge are ULP distances between floats, at most
// 2^32, so 100 d and edge are exact doubles; a quotient that is not an integer lies at least
// 1 / edge >= 2^-32 above the integer below it, far more than its rounding error (under 2^-43
// below 1024), so the ceiling of the rounded quotient is the exact one wherever the cap does
// not apply.
uint64_t Judgement::used_percent(uint64_t d, uint64_t edge) {
  if (d == 0) return 0;
  if (edge == 0) return 1000;
  return uint64_t(std::min(1000.0, std::ceil(100.0 * double(d) / double(edge))));
}

// The statistics of one value against `ref`, the reference rounded to nearest (which
// record() needs as well: worked out once). Returns the plain ULP distance of the GPU value
// from ref where both are finite (record's usage and lists take it), else UINT64_MAX.
uint64_t Judgement::add_stat(uint64_t sample, int component, const float* inputs, int n_inputs,
                             float gpu, double reference, float ref) {
  if (std::isnan(gpu) || std::isnan(ref)) {
    if (std::isnan(gpu) && std::isnan(ref)) stats.add_finite(0);
    else stats.add_nonfinite_mismatch();
    return UINT64_MAX;
  }
  if (std::isinf(gpu) || std::isinf(ref)) {
    if (gpu == ref) stats.add_finite(0);
    else stats.add_nonfinite_mismatch();
    return UINT64_MAX;
  }
  const uint64_t plain = ulp_distance(gpu, ref);
  uint64_t d;
  if (abs_floor > 0 && std::fabs(reference) < abs_floor) {
    // ulp_of gives a power of two, so multiplying by its reciprocal is the division exactly,
    // and the reciprocal is worked out once per abs_floor rather than divided by per value.
    if (abs_floor != inverse_ulp_of_) {
      inverse_ulp_of_ = abs_floor;
      inverse_ulp_ = 1 / ulp_of(abs_floor);
    }
    d = uint64_t(std::ceil(std::fabs(double(gpu) - reference) * inverse_ulp_));
  }
  else
    d = plain;
  stats.add_finite(d);
  if (d == 0 || (largest.size() == kKeepWorst && d <= largest.back().ulps_from_reference)) return plain;
  SampleFailure f = sample_of(sample, component, inputs, n_inputs, gpu, reference);
  f.ulps_from_reference = d;
  keep(largest, std::move(f), false);
  return plain;
}

SampleFailure Judgement::sample_of(uint64_t sample, int component, const float* inputs, int n_inputs, float gpu,
                                   double reference) {
  SampleFailure f;
  f.sample = sample;
  f.component = component;
  f.inputs.assign(inputs, inputs + n_inputs);
  f.gpu = gpu;
  f.reference = reference;
  return f;
}

void Judgement::add_width(const AllowedFloats& allowed) {
  ++width_values;
  if (allowed_log) allowed_log->push_back(allowed);
  if (!allowed.any && finite(allowed.first) && finite(allowed.last))
    width.add_finite(ulp_distance(allowed.first, allowed.last));
}

void Judgement::record(uint64_t sample, int component, const float* inputs, int n_inputs,
                       float gpu, double reference, const AllowedFloats& allowed) {
  ++values;
  if (allowed.any) {
    ++unconstrained;
    return;
  }
  const float ref = nearest_float(reference);
  const uint64_t d_ref = add_stat(sample, component, inputs, n_inputs, gpu, reference, ref);
  uint64_t used = 0;
  if (d_ref != UINT64_MAX && finite(allowed.first) && finite(allowed.last)) {
    // Both edges, then the one on the value's side: which side a GPU value lies on follows
    // no pattern, and a branch on it was mispredicted about every other value.
    const uint64_t above = uint64_t(allowed.last > ref) * ulp_distance(ref, allowed.last);
    const uint64_t below = uint64_t(allowed.first < ref) * ulp_distance(ref, allowed.first);
    const uint64_t edge = gpu >= ref ? above : below;
    used = used_percent(d_ref, edge);
    usage.add_finite(used);
  }
  bool ok;
  uint64_t out_by;
  if (std::isnan(gpu)) {
    ok = false;  // NaN is allowed only where the set says so (allowed.any)
    out_by = UINT64_MAX;
  } else {
    ok = gpu >= allowed.first && gpu <= allowed.last;
    out_by = ok ? 0 : (std::isinf(gpu) ? UINT64_MAX : outside(gpu, allowed));
  }
  // One value as a record, built only for one that enters its list.
  auto sample_record = [&] {
    SampleFailure f = sample_of(sample, component, inputs, n_inputs, gpu, reference);
    f.allowed = allowed;
    f.ulps_from_reference = d_ref;
    f.ulps_outside = out_by;
    f.used_pct = used;
    return f;
  };
  const auto after = [&](const SampleFailure& last) {
    return !(sample < last.sample || (sample == last.sample && component < last.component));
  };
  if (ok) {
    // keep_closest's order: more of the set used first, then earlier.
    if (used == 0 || derived_values) return;
    if (closest.size() == kKeepClosest &&
        (used < closest.back().used_pct || (used == closest.back().used_pct && after(closest.back()))))
      return;
    keep_closest(closest, sample_record());
    return;
  }
  ++failed;
  if (out_by == UINT64_MAX) ++failed_nonfinite;
  // A failing function fails on most of its samples: build the record only for one that
  // enters the list (the same order as keep()'s: farther outside first, then earlier).
  if (worst.size() == kKeepWorst &&
      (out_by < worst.back().ulps_outside || (out_by == worst.back().ulps_outside && after(worst.back()))))
    return;
  keep(worst, sample_record(), true);
}

void Judgement::keep(std::vector<SampleFailure>& list, SampleFailure f, bool by_outside) {
  // Keep the farthest; ties keep the earliest sample, so output is deterministic.
  auto worse = [by_outside](const SampleFailure& a, const SampleFailure& b) {
    const uint64_t ka = by_outside ? a.ulps_outside : a.ulps_from_reference;
    const uint64_t kb = by_outside ? b.ulps_outside : b.ulps_from_reference;
    if (ka != kb) return ka > kb;
    return a.sample < b.sample || (a.sample == b.sample && a.component < b.component);
  };
  if (list.size() == kKeepWorst && !worse(f, list.back())) return;
  list.insert(std::upper_bound(list.begin(), list.end(), f, worse), std::move(f));
  if (list.size() > kKeepWorst) list.pop_back();
}

void Judgement::keep_closest(std::vector<SampleFailure>& list, SampleFailure f) {
  auto before = [](const SampleFailure& a, const SampleFailure& b) {
    if (a.used_pct != b.used_pct) return a.used_pct > b.used_pct;
    return a.sample < b.sample || (a.sample == b.sample && a.component < b.component);
  };
  if (list.size() == kKeepClosest && !before(f, list.back())) return;
  list.insert(std::upper_bound(list.begin(), list.end(), f, before), std::move(f));
  if (list.size() > kKeepClosest) list.pop_back();
}

void Judgement::merge(const Judgement& o) {
  stats.merge(o.stats);
  width.merge(o.width);
  usage.merge(o.usage);
  values += o.values;
  failed += o.failed;
  failed_nonfinite += o.failed_nonfinite;
  unconstrained += o.unconstrained;
  width_values += o.width_values;
  for (const auto& f : o.worst) keep(worst, f, true);
  for (const auto& f : o.largest) keep(largest, f, false);
  for (const auto& f : o.closest) keep_closest(closest, f);
  findings.insert(findings.end(), o.findings.begin(), o.findings.end());
}

std::string describe_failure(const std::string& function, const std::vector<std::string>& params,
                             const SampleFailure& f) {
  std::ostringstream s;
  s << function << "(";
  for (size_t i = 0; i < f.inputs.size(); ++i) {
    if (i) s << ", ";
    if (i < params.size()) s << params[i] << "=";
    s << hex(f.inputs[i]) << " (" << num(f.inputs[i]) << ")";
  }
  s << ")";
  if (f.component || params.size() < f.inputs.size()) s << "[" << f.component << "]";
  s << "\n      GPU " << hex(f.gpu) << " (" << num(f.gpu) << "), reference " << num(f.reference)
    << " (" << hex(nearest_float(f.reference)) << "), allowed [" << num(f.allowed.first) << ", "
    << num(f.allowed.last) << "] ([" << hex(f.allowed.first) << ", " << hex(f.allowed.last)
    << "])\n      ";
  if (f.ulps_from_reference == UINT64_MAX) s << "non-finite result";
  else s << f.ulps_from_reference << " ULP from the reference, " << f.ulps_outside
         << " ULP outside the allowed set";
  return s.str();
}

// Judges samples [first, first + count) on every core: the device is idle while the CPU
// judges (the next chunk's dispatch takes a few ms, the judge of this one far longer), so
// the judge would otherwise leave a core unused. The samples are handed out in blocks, each
// to whichever thread is free. With halves fixed in advance, the thread that finished first
// waited on the other, whose half held more of the values the intervals judge, or shared its
// core with the device's next dispatch: 0.24 s of thread time in the ten-function run (issue
// 17), which went from 0.83 to 0.80 s (medians of 15 interleaved rounds) with blocks. Each
// thread fills its own Judgement (no more threads than blocks). What a Judgement keeps does
// not depend on the order its values came in (sums, counts, maxima, and lists ordered by a
// key that ends in the sample number) except the findings, which are put back in block
// order, so the result does not depend on the thread count or on which thread took which block.
void judge_parallel(const JudgeFn& judge, const float* in, const float* out, int win, int wout,
                    uint64_t first, uint64_t count, Judgement& into) {
  if (judge_threads() == 1 || count < 4096) {
    judge(in + first * uint64_t(win), out + first * uint64_t(wout), first, size_t(count), into);
    return;
  }
  constexpr uint64_t kBlock = 8192;  // 0.1-0.5 ms of judging: 32 blocks in a chunk of 2^18
  const uint64_t blocks = (count + kBlock - 1) / kBlock;
  std::vector<Judgement> parts(size_t(std::min<uint64_t>(judge_threads(), blocks)));
  for (auto& part : parts) part.abs_floor = into.abs_floor;
  std::vector<std::vector<std::string>> findings(blocks);
  std::atomic<uint64_t> next{0};
  parallel_parts(parts.size(), 1, [&](unsigned t, size_t, size_t) {
    for (uint64_t b = next.fetch_add(1, std::memory_order_relaxed); b < blocks;
         b = next.fetch_add(1, std::memory_order_relaxed)) {
      const uint64_t a = first + b * kBlock;
      judge(in + a * uint64_t(win), out + a * uint64_t(wout), a, size_t(std::min(kBlock, count - b * kBlock)),
            parts[t]);
      if (!parts[t].findings.empty()) findings[b] = std::exchange(parts[t].findings, {});
    }
  });
  for (const auto& part : parts) into.merge(part);
  for (auto& f : findings) into.findings.insert(into.findings.end(), f.begin(), f.end());
}

}  // namespace sc
