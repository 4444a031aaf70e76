// Verdicts per value, independent of Vulkan.
//
// For every input the reference runs twice: in Real, long double (the value the ULP statistics
// are taken from; Real below says why not double) and on the Interval scalar (the set of results
// a conformant driver may return, see reference/numerics/interval.h). A GPU value passes when it
// lies in that set; NaN or infinity passes only where the set allows it. The statistics of the
// distance from the reference value are kept for every value whatever the verdict.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "harness/core/huge_pages.h"
#include "harness/judge/stats.h"
#include "reference/numerics/ulp.h"
#include "reference/numerics/interval.h"
#include "reference/numerics/strict.h"

namespace sc {

// The inputs of one sample, without an allocation (kept for the worst values, which change
// often while a run's errors grow).
struct InputValues {
  static constexpr int kMax = 16;
  std::array<float, kMax> v{};
  int n = 0;
  void assign(const float* first, const float* last) {
    n = int(std::min<std::ptrdiff_t>(last - first, kMax));
    std::copy(first, first + n, v.begin());
  }
  size_t size() const { return size_t(n); }
  float operator[](size_t i) const { return v[i]; }
};

struct SampleFailure {
  uint64_t sample = 0;   // index into the domain
  int component = 0;     // of a vector result
  InputValues inputs;
  float gpu = 0;
  double reference = 0;  // the reference value (Real) to the nearest double
  AllowedFloats allowed{};
  uint64_t ulps_from_reference = 0;  // UINT64_MAX when either side is not finite
  uint64_t ulps_outside = 0;         // from the nearest allowed float; UINT64_MAX: non-finite
  uint64_t used_pct = 0;             // of the allowed set on the value's side (Judgement::usage)
};

class Judgement {
 public:
  static constexpr size_t kKeepWorst = 8;
  // The allowed set's width is measured on every kWidthStride-th sample (all of its values),
  // a systematic subsample that is not biased towards the values that needed the interval.
  static constexpr uint64_t kWidthStride = 16;

  // A GPU value equal to the reference rounded to nearest: always inside the allowed set,
  // which contains the exact value and so both floats around it; needs no interval.
  void record_exact() { record_exact(1); }
  void record_exact(uint64_t k) {  // k such values
    values += k;
    stats.add_zeros(k);
    usage.add_zeros(k);
  }
  // A GPU value against the reference value and its allowed set: statistics and verdict.
  // Values whose allowed set is everything (the rules promise nothing there) are counted in
  // `unconstrained` and kept out of the ULP statistics, which would only measure noise.
  void record(uint64_t sample, int component, const float* inputs, int n_inputs, float gpu,
              double reference, const AllowedFloats& allowed);
  void add_width(const AllowedFloats& allowed);
  // record() with the width of every kWidthStride-th recorded value measured, for judges
  // that record values one by one rather than over a domain's samples.
  void record_sampling_width(uint64_t sample, int component, const float* inputs, int n_inputs, float gpu,
                             double reference, const AllowedFloats& allowed) {
    if (values % kWidthStride == 0) add_width(allowed);
    record(sample, component, inputs, n_inputs, gpu, reference, allowed);
  }
  // Statistics only, no verdict (for stats_only judges).
  void record_stat(uint64_t sample, int component, const float* inputs, int n_inputs, float gpu,
                   double reference) {
    ++values;
    add_stat(sample, component, inputs, n_inputs, gpu, reference, nearest_float(reference));
  }

  void merge(const Judgement& o);

  // Absolute-error mode: where |reference| < abs_floor the distance is counted in ulp(abs_floor)
  // instead of the reference's own ulp. For components of unit vectors and quantities in
  // [0, 1] the error that matters is absolute: a normal's x of 1e-30 against 0 is not
  // "1e9 ULP" off. 0: plain ULP everywhere.
  double abs_floor = 0;
  // Optional: every allowed set given to add_width, in order (one per component of a sample
  // when the judge measures its width). The golden images take per-component tolerances from
  // it, judging one sample at a time.
  std::vector<AllowedFloats>* allowed_log = nullptr;
  ErrorStats stats;        // distance from the reference, every constrained value
  ErrorStats width;        // ULP width of finite allowed sets, on the width subsample
  // How much of the allowed set the driver used, in percent: the GPU value's distance from
  // the reference over the distance from the reference to the set's edge on the same side
  // (above 100: outside).
  ErrorStats usage;
  uint64_t values = 0, failed = 0, failed_nonfinite = 0;
  uint64_t unconstrained = 0;        // values whose allowed set is everything
  uint64_t width_values = 0;         // values in the width subsample
  std::vector<SampleFailure> worst;    // failures, the farthest outside first
  std::vector<SampleFailure> largest;  // all values, the farthest from the reference first
  // The passing values that came closest to the edge of their allowed sets, most of the set
  // used first. A driver's results file keeps them, and ctest re-judges them after every change
  // to a judge (tests/test_edges.cpp): a set narrowed below what a conformant driver returned
  // fails there, on this machine, not later on that driver. 64 per function: the ones that
  // constrain a narrowing most, at ~20 KB per function of a committed results file.
  static constexpr size_t kKeepClosest = 64;
  std::vector<SampleFailure> closest;
  // Set by a judge that records a value derived from the GPU's (the circular judge's unwrapped
  // 1.5 + fract difference): such a value cannot be judged again as the GPU's, so none is kept.
  bool derived_values = false;
  // What a judge that checks named things (a contract row: a struct's fields) found wrong,
  // one line each, by name: the failure message a list of sample numbers cannot be.
  std::vector<std::string> findings;

  bool passed() const { return failed == 0; }
  // The usage of a value d ULP from the reference where the set's edge on its side is `edge`
  // ULP away: ceil(100 d / edge), at most 1000 (0 at the reference, 1000 past an edge of 0).
  static uint64_t used_percent(uint64_t d, uint64_t edge);

 private:
  static void keep(std::vector<SampleFailure>& list, SampleFailure f, bool by_outside);
  static void keep_closest(std::vector<SampleFailure>& list, SampleFailure f);
  // A value's record with what every list keeps (sample, inputs, GPU value, reference).
  static SampleFailure sample_of(uint64_t sample, int component, const float* inputs, int n_inputs, float gpu,
                                 double reference);
  uint64_t add_stat(uint64_t sample, int component, const float* inputs, int n_inputs, float gpu,
                    double reference, float ref);
  double inverse_ulp_of_ = 0, inverse_ulp_ = 0;  // 1 / ulp_of(abs_floor), for that abs_floor
};

// "D_GGX(NdotH=0x3f7ff000 (0.999756), roughness=...)" and the rest of a failure, as lines.
std::string describe_failure(const std::string& function, const std::vector<std::string>& params,
                             const SampleFailure& f);
std::string hex(float x);  // "0x3f800000"

// Type-erased judge of a chunk: inputs (n * width floats), GPU outputs (n * components).
using JudgeFn = std::function<void(const float* in, const float* gpu, uint64_t first, size_t n,
                                   Judgement& out)>;
// A judge's work that needs no GPU value, done ahead (issue 17: while the Vulkan instance and
// device are made, a wait of ~0.1 s on one core): given the inputs of samples [0, n), as the
// kernel will read them, the reference values and allowed sets of the first samples, and a
// judge of chunks (called as a JudgeFn, with `first` the chunk's first sample) that records
// the same verdicts and statistics, bit for bit, as the judge it was made from: from the
// tables where they reach, as that judge past them. `more()` is asked before each block of
// kPrepareBlock samples, and the tables end where it says no: work ahead that outlasts the
// device would delay the run it was meant to speed up. They end at kMaxPreparedValues values
// too. Empty where nothing was prepared.
using PrepareFn = std::function<JudgeFn(const float* in, size_t n, const std::function<bool()>& more)>;
inline constexpr size_t kMaxPreparedValues = size_t(1) << 22;  // ~80 MB of tables
inline constexpr size_t kPrepareBlock = 4096;                  // 0.2-0.5 ms of work on one core
// The scalar the reference value is computed in. The formulas cancel: D_GGX's
// NdotH^2 (a2 - 1) + 1 at NdotH = 1 loses all of a2 < 2^-53 in double, and the "reference"
// would then be off by a factor of 3 at roughness 1e-4. x87 extended precision (64-bit
// significand) pushes that limit to a2 < 2^-64, below which the rules leave the result
// unconstrained anyway (d may round to 0 in float).
using Real = long double;

// The port's value of one sample, in Real: the derived reference (harness/derive) holds it
// against the sets derived from the code (issue 27), where a double would cancel as above.
using ValueFn = std::function<void(const float* in, Real* out)>;


namespace detail {

template <class T, int W>
auto make_arg(const float* x) {
  if constexpr (W == 1) return T(double(x[0]));
  else {
    glm::vec<W, T, glm::defaultp> v;
    for (int i = 0; i < W; ++i) v[i] = T(double(x[i]));
    return v;
  }
}

template <class T, class R>
constexpr int result_width_of() {
  if constexpr (std::is_same_v<std::remove_cvref_t<R>, T>) return 1;
  else return std::remove_cvref_t<R>::length();
}

template <class R, class T>
void store(const R& r, T* out) {
  if constexpr (std::is_same_v<R, T>) out[0] = r;
  else
    for (int i = 0; i < R::length(); ++i) out[i] = r[i];
}

template <int... W>
constexpr std::array<int, sizeof...(W)> offsets_of() {
  std::array<int, sizeof...(W)> w{W...}, o{};
  int acc = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    o[k] = acc;
    acc += w[k];
  }
  return o;
}

template <class T, int... W, class F, size_t... I>
auto call(const F& f, const float* x, std::index_sequence<I...>) {
  constexpr auto offsets = offsets_of<W...>();
  return f(make_arg<T, W>(x + offsets[I])...);
}

// The same, with the whole port inlined into this call (its interval operations are inlined
// into the port already). An Interval that crosses a call boundary by value is copied with
// 16-byte loads of fields just written with narrower stores, which the CPU cannot forward:
// D_GGX on Interval cost 86 ns per sample called, 43 ns inlined (bench_shaderconf).
template <class T, int... W, class F, size_t... I>
[[gnu::flatten]] auto call_inlined(const F& f, const float* x, std::index_sequence<I...> s) {
  return call<T, W...>(f, x, s);
}

}  // namespace detail

namespace detail {
// One sample's verdicts, shared by the judges and the judges made ahead of them (PrepareFn), so
// that both record the same values the same way. settled_exactly: every component is the
// reference rounded to nearest (always inside its set, which holds the exact value and so
// both floats around it) and the sample is not in the width subsample: recorded with no
// interval, and true.
// Without a branch on the values (record_exact(k) counts k values at once): whether a value is
// exact follows no pattern, and a mispredicted branch here costs more than the counting.
template <int nout, class R>
bool settled_exactly(Judgement& J, uint64_t s, const float* g, const R* ref) {
  bool exact = s % Judgement::kWidthStride != 0;
  for (int c = 0; c < nout; ++c) exact &= std::isfinite(g[c]) & (g[c] == nearest_float(double(ref[c])));
  J.record_exact(exact ? uint64_t(nout) : 0);
  return exact;
}
// Each component against its allowed set, allowed(c); the sets' widths on the subsample.
template <int nout, class R, class Allowed>
void record_sample(Judgement& J, uint64_t s, const float* x, int width, const float* g, const R* ref,
                   Allowed allowed) {
  const bool measure_width = s % Judgement::kWidthStride == 0;
  for (int c = 0; c < nout; ++c) {
    const AllowedFloats a = allowed(c);
    if (measure_width) J.add_width(a);
    J.record(s, c, x, width, g[c], double(ref[c]), a);
  }
}
// The strict judge's verdicts of one sample against its float-port mirror.
template <int nout>
void strict_sample(Judgement& J, uint64_t s, const float* x, int width, const float* g, const StrictFloat* mirror) {
  for (int c = 0; c < nout; ++c) {
    if (strict_allows(mirror[c], g[c])) J.record_exact();
    else J.record(s, c, x, width, g[c], double(mirror[c].lo), AllowedFloats{mirror[c].lo, mirror[c].hi, false});
  }
}

// A judge made ahead: samples [0, k) from its tables (`from_tables(in, gpu, i, s, J)` records
// the chunk's sample i, which is the domain's sample s), the rest by the judge it was made from.
template <class FromTables>
JudgeFn tables_then(size_t k, int width, int nout, FromTables from_tables, JudgeFn rest) {
  return [k, width, nout, from_tables, rest](const float* in, const float* gpu, uint64_t first, size_t n,
                                             Judgement& J) {
    const size_t m = first < k ? std::min<size_t>(n, k - first) : 0;
    for (size_t i = 0; i < m; ++i) from_tables(in, gpu, i, first + i, J);
    if (m < n) rest(in + m * size_t(width), gpu + m * size_t(nout), first + m, n - m, J);
  };
}

// The judge of judge_with and judge_lanes (harness/judge/judge_lanes.h): per sample the reference
// value; a GPU value equal to it rounded to nearest needs no interval (unless the sample is
// in the width subsample); the others are handed to `intervals`, which evaluates their
// intervals and passes their allowed sets (allowed_floats of each component's interval) to
// `verdict(sample index, reference values, allowed sets)` in sample order.
template <int... W, class F, class Intervals>
JudgeFn judge_by(F f, Intervals intervals) {
  return [f, intervals](const float* in, const float* gpu, uint64_t first, size_t n, Judgement& J) {
    constexpr int width = (W + ...);
    using Seq = std::make_index_sequence<sizeof...(W)>;
    using RD = decltype(detail::call<Real, W...>(f, in, Seq{}));
    constexpr int nout = detail::result_width_of<Real, RD>();
    auto reference = [&](size_t i, Real* ref) { detail::store(detail::call<Real, W...>(f, in + i * width, Seq{}), ref); };
    auto verdict = [&](size_t i, const Real* ref, const AllowedFloats* allowed) {
      record_sample<nout>(J, first + i, in + i * width, width, gpu + i * nout, ref,
                          [&](int c) { return allowed[c]; });
    };
    auto needs_interval = [&](size_t i, const Real* ref) {
      return !settled_exactly<nout>(J, first + i, gpu + i * nout, ref);
    };
    intervals.template run<nout>(f, in, width, n, reference, needs_interval, verdict);
  };
}

// judge_by's work ahead (PrepareFn): the reference values (as the doubles that judge_by
// records) and allowed sets of the first samples, block by block while more() says so,
// through the same `intervals` (so lanes and scalar give the same sets, as
// test_interval_lanes checks); then judge_by's verdicts on the tables. It computes the sets of
// every sample it reaches, where judge_by computes only those whose GPU value is not the
// reference rounded to nearest: more work, on a core that would otherwise wait.
template <int... W, class F, class Intervals>
PrepareFn prepare_by(F f, Intervals intervals) {
  return [f, intervals](const float* in, size_t n, const std::function<bool()>& more) -> JudgeFn {
    constexpr int width = (W + ...);
    using Seq = std::make_index_sequence<sizeof...(W)>;
    using RD = decltype(detail::call<Real, W...>(f, in, Seq{}));
    constexpr int nout = detail::result_width_of<Real, RD>();
    const size_t cap = std::min(n, kMaxPreparedValues / size_t(nout));
    struct Tables {
      HugePageArray<double> ref;
      HugePageArray<AllowedFloats> allowed;
    };
    auto t = std::shared_ptr<Tables>(new Tables{HugePageArray<double>(cap * nout), HugePageArray<AllowedFloats>(cap * nout)});
    size_t base = 0;  // the block's first sample: `intervals` numbers the samples of a block from 0
    auto reference = [&](size_t i, Real* ref) {
      detail::store(detail::call<Real, W...>(f, in + (base + i) * width, Seq{}), ref);
      for (int c = 0; c < nout; ++c) t->ref[(base + i) * nout + c] = double(ref[c]);
    };
    auto every = [](size_t, const Real*) { return true; };
    auto keep = [&](size_t i, const Real*, const AllowedFloats* allowed) {
      for (int c = 0; c < nout; ++c) t->allowed[(base + i) * nout + c] = allowed[c];
    };
    while (base < cap && more()) {
      const size_t m = std::min(kPrepareBlock, cap - base);
      intervals.template run<nout>(f, in + base * width, width, m, reference, every, keep);
      base += m;
    }
    if (base == 0) return {};
    auto from_tables = [t](const float* in, const float* gpu, size_t i, uint64_t s, Judgement& J) {
      const double* ref = &t->ref[s * nout];
      if (!settled_exactly<nout>(J, s, gpu + i * nout, ref))
        record_sample<nout>(J, s, in + i * width, width, gpu + i * nout, ref,
                            [&](int c) { return t->allowed[s * nout + c]; });
    };
    return tables_then(base, width, nout, from_tables, judge_by<W...>(f, intervals));
  };
}

// One sample at a time on the scalar Interval.
template <int... W>
struct ScalarIntervals {
  template <int nout, class F, class Ref, class Needs, class Verdict>
  void run(const F& f, const float* in, int width, size_t n, Ref reference, Needs needs, Verdict verdict) const {
    for (size_t i = 0; i < n; ++i) {
      Real ref[nout];
      reference(i, ref);
      if (!needs(i, ref)) continue;
      Interval ivs[nout];
      store(call_inlined<Interval, W...>(f, in + i * width, std::make_index_sequence<sizeof...(W)>{}), ivs);
      AllowedFloats allowed[nout];
      for (int c = 0; c < nout; ++c) allowed[c] = allowed_floats(ivs[c]);
      verdict(i, ref, allowed);
    }
  }
};

}  // namespace detail

// Builds the judge of a function from one generic reference lambda; W... are the widths of
// its parameters (1 for float, 3 for vec3). The lambda is instantiated for Real (the
// reference value) and for Interval (the allowed set), so the port is written once.
template <int... W, class F>
JudgeFn judge_with(F f) {
  return detail::judge_by<W...>(f, detail::ScalarIntervals<W...>{});
}
template <int... W, class F>
PrepareFn prepare_with(F f) {
  return detail::prepare_by<W...>(f, detail::ScalarIntervals<W...>{});
}

// The statistics alone, without verdicts: the reference value and the ULP distance of every
// value. The pipeline of the foundation issue (upload, dispatch, readback, reference,
// compare), kept for the benchmark that compares it with the dispatch alone.
template <int... W, class F>
JudgeFn stats_only(F f) {
  return [f](const float* in, const float* gpu, uint64_t first, size_t n, Judgement& J) {
    constexpr int width = (W + ...);
    using Seq = std::make_index_sequence<sizeof...(W)>;
    using RD = decltype(detail::call<Real, W...>(f, in, Seq{}));
    constexpr int nout = detail::result_width_of<Real, RD>();
    for (size_t i = 0; i < n; ++i) {
      const float* x = in + i * width;
      Real ref[nout];
      detail::store(detail::call<Real, W...>(f, x, Seq{}), ref);
      for (int c = 0; c < nout; ++c) {
        const float g = gpu[i * nout + c];
        if (g == nearest_float(double(ref[c])) && std::isfinite(g)) J.record_exact();
        else J.record_stat(first + i, c, x, width, g, double(ref[c]));
      }
    }
  };
}

// The strict judge (lavapipe only): the float port in the written order against a kernel
// built with SignedZeroInfNanPreserve; see reference/numerics/strict.h.
template <int... W, class F>
JudgeFn strict_with(F f) {
  return [f](const float* in, const float* gpu, uint64_t first, size_t n, Judgement& J) {
    constexpr int width = (W + ...);
    using Seq = std::make_index_sequence<sizeof...(W)>;
    using RS = decltype(detail::call<StrictFloat, W...>(f, in, Seq{}));
    constexpr int nout = detail::result_width_of<StrictFloat, RS>();
    for (size_t i = 0; i < n; ++i) {
      const float* x = in + i * width;
      StrictFloat mirror[nout];
      detail::store(detail::call<StrictFloat, W...>(f, x, Seq{}), mirror);
      detail::strict_sample<nout>(J, first + i, x, width, gpu + i * nout, mirror);
    }
  };
}

// strict_with's work ahead (PrepareFn): the float-port mirrors of the first samples, block by
// block while more() says so, then strict_with's verdicts on them.
template <int... W, class F>
PrepareFn prepare_strict_with(F f) {
  return [f](const float* in, size_t n, const std::function<bool()>& more) -> JudgeFn {
    constexpr int width = (W + ...);
    using Seq = std::make_index_sequence<sizeof...(W)>;
    using RS = decltype(detail::call<StrictFloat, W...>(f, in, Seq{}));
    constexpr int nout = detail::result_width_of<StrictFloat, RS>();
    const size_t cap = std::min(n, kMaxPreparedValues / size_t(nout));
    auto mirrors = std::make_shared<HugePageArray<StrictFloat>>(cap * nout);
    size_t k = 0;
    while (k < cap && more()) {
      const size_t end = std::min(k + kPrepareBlock, cap);
      for (; k < end; ++k) detail::store(detail::call<StrictFloat, W...>(f, in + k * width, Seq{}), &(*mirrors)[k * nout]);
    }
    if (k == 0) return {};
    auto from_tables = [mirrors](const float* in, const float* gpu, size_t i, uint64_t s, Judgement& J) {
      detail::strict_sample<nout>(J, s, in + i * width, width, gpu + i * nout, &(*mirrors)[s * nout]);
    };
    return detail::tables_then(k, width, nout, from_tables, strict_with<W...>(f));
  };
}

template <int... W, class F>
ValueFn values_of(F f) {
  return [f](const float* in, Real* out) {
    using Seq = std::make_index_sequence<sizeof...(W)>;
    detail::store(detail::call<Real, W...>(f, in, Seq{}), out);
  };
}

// Judges samples [first, first + count) of a chunk on up to 8 cores (in: `win` floats per
// sample, out: `wout`), merged in sample order into `into`: the result does not depend on the
// thread count. The ray-tracing tests judge their readback with it too.
void judge_parallel(const JudgeFn& judge, const float* in, const float* out, int win, int wout,
                    uint64_t first, uint64_t count, Judgement& into);

}  // namespace sc
