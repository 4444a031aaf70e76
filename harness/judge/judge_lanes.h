// The judge on IntervalLanes (reference/numerics/interval_lanes.h): judge_with's verdicts, the
// intervals evaluated several samples at once. Apart from judge.h so that only the
// translation units that judge on lanes compile the vector code (suite/brdf.cpp,
// suite/normal.cpp, the bench and its test).
#pragma once

#include <cstddef>
#include <utility>

#include <glm/glm.hpp>

#include "harness/judge/judge.h"
#include "reference/numerics/interval_lanes.h"

namespace sc {

namespace detail {
// The lanes' form of make_arg: component c of parameter p of sample l is x[l][offset + c].
template <int W>
auto make_lanes_arg(const float* const* x, int offset) {
  auto leaves = [&](int c) {
    lanes::F64 f;
    for (int l = 0; l < IntervalLanes::kLanes; ++l) f[l] = double(x[l][offset + c]);
    return IntervalLanes::leaves(f);
  };
  if constexpr (W == 1) return leaves(0);
  else {
    glm::vec<W, IntervalLanes, glm::defaultp> v;
    for (int c = 0; c < W; ++c) v[c] = leaves(c);
    return v;
  }
}
template <int... W, class F, size_t... I>
[[gnu::flatten]] auto call_lanes(const F& f, const float* const* x, std::index_sequence<I...>) {
  constexpr auto offsets = offsets_of<W...>();
  return f(make_lanes_arg<W>(x, offsets[I])...);
}

// The samples that need an interval, IntervalLanes::kLanes at a time (reference/
// interval_lanes.h); a lane that left the mirrored path is evaluated again on the scalar
// Interval. Verdicts are recorded in sample order, as ScalarIntervals records them.
template <int... W>
struct LaneIntervals {
  template <int nout, class F, class Ref, class Needs, class Verdict>
  void run(const F& f, const float* in, int width, size_t n, Ref reference, Needs needs, Verdict verdict) const {
    using Seq = std::make_index_sequence<sizeof...(W)>;
    constexpr int L = IntervalLanes::kLanes;
    size_t index[L];
    Real ref[L][nout];
    int count = 0;
    auto flush = [&] {
      const float* x[L];
      for (int l = 0; l < L; ++l) x[l] = in + index[l < count ? l : 0] * width;  // idle lanes repeat the first
      IntervalLanes out[nout];
      store(call_lanes<W...>(f, x, Seq{}), out);
      for (int l = 0; l < count; ++l) {
        bool slow = false;
        for (int c = 0; c < nout; ++c) slow |= out[c].is_slow(l);
        Interval ivs[nout];
        if (slow) store(call_inlined<Interval, W...>(f, x[l], Seq{}), ivs);
        else
          for (int c = 0; c < nout; ++c) ivs[c] = out[c].lane(l);
        verdict(index[l], ref[l], ivs);
      }
      count = 0;
    };
    for (size_t i = 0; i < n; ++i) {
      reference(i, ref[count]);
      if (!needs(i, ref[count])) continue;
      index[count++] = i;
      if (count == L) flush();
    }
    if (count > 0) flush();
  }
};

}  // namespace detail

// judge_with's verdicts, the intervals evaluated several samples at once (IntervalLanes):
// for ports whose built-ins interval_lanes.h has (the BRDF functions, decode_normal).
template <int... W, class F>
JudgeFn judge_lanes(F f) {
  return detail::judge_by<W...>(f, detail::LaneIntervals<W...>{});
}
template <int... W, class F>
PrepareFn prepare_lanes(F f) {
  return detail::prepare_by<W...>(f, detail::LaneIntervals<W...>{});
}

}  // namespace sc
