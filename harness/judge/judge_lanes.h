// The judge on IntervalLanes (reference/numerics/interval_lanes.h): judge_with's verdicts, the
// intervals evaluated several samples at once. Apart from judge.h so that only the
// translation units that judge on lanes compile the vector code (suite/brdf.cpp,
// suite/normal.cpp, the bench and its test).
//
// The lanes' part of the judge is compiled once per lanes level (lanes_each_level.h: this
// header's body below, in sc::lanes_v2, _v3 and _v4), and judge_lanes' judge runs the level
// of the moment (lanes::level(): the CPU's, or SHADERCONF_LANES) at each call.
#if !defined(SC_LANES_LEVEL)
#ifndef SC_HARNESS_JUDGE_JUDGE_LANES_H
#define SC_HARNESS_JUDGE_JUDGE_LANES_H

#include <array>
#include <cstddef>
#include <utility>

#include <glm/glm.hpp>

#include "harness/judge/judge.h"
#include "reference/numerics/interval_lanes.h"

namespace sc {
namespace detail {
// A level's LaneIntervals and call_lanes, by the level's number (specialised in each body).
template <int Level>
struct LanesJudge;
}  // namespace detail
}  // namespace sc

#define SC_LANES_BODY "harness/judge/judge_lanes.h"
#include "reference/numerics/lanes_each_level.h"

namespace sc {

namespace detail {
// One JudgeFn or PrepareFn per level, made by make(level tag); the one of lanes::level() runs.
template <class Fn, class Make>
Fn by_level(Make make) {
  std::array<Fn, 3> by;
  for (int l = lanes::kBaseLevel; l <= 4; ++l) by[size_t(l - lanes::kBaseLevel)] = lanes::with_level(l, make);
  return [by](auto&&... a) { return by[size_t(lanes::level() - lanes::kBaseLevel)](std::forward<decltype(a)>(a)...); };
}
}  // namespace detail

// judge_with's verdicts, the intervals evaluated several samples at once (IntervalLanes):
// for ports whose built-ins interval_lanes.h has (the BRDF functions, decode_normal).
template <int... W, class F>
JudgeFn judge_lanes(F f) {
  return detail::by_level<JudgeFn>([f](auto level) -> JudgeFn {
    return detail::judge_by<W...>(f, typename detail::LanesJudge<decltype(level)::value>::template Intervals<W...>{});
  });
}
template <int... W, class F>
PrepareFn prepare_lanes(F f) {
  return detail::by_level<PrepareFn>([f](auto level) -> PrepareFn {
    return detail::prepare_by<W...>(f, typename detail::LanesJudge<decltype(level)::value>::template Intervals<W...>{});
  });
}

}  // namespace sc

#endif  // SC_HARNESS_JUDGE_JUDGE_LANES_H
#else   // a level's body, in sc::SC_LANES_NS (lanes_each_level.h)

namespace sc {
namespace SC_LANES_NS {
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
// The port on lanes, everything it calls inlined into this level's code.
template <int... W, class F, size_t... I>
[[gnu::flatten]] auto call_lanes(const F& f, const float* const* x, std::index_sequence<I...>) {
  constexpr auto offsets = sc::detail::offsets_of<W...>();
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
      sc::detail::store(call_lanes<W...>(f, x, Seq{}), out);
      for (int l = 0; l < count; ++l) {
        bool slow = false;
        for (int c = 0; c < nout; ++c) slow |= out[c].is_slow(l);
        Interval ivs[nout];
        if (slow) sc::detail::store(sc::detail::call_inlined<Interval, W...>(f, x[l], Seq{}), ivs);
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
// call_lanes for code outside the level (the bench, the tests), through LanesJudge.
struct Calls {
  template <int... W, class F, class Seq>
  static auto call_lanes(const F& f, const float* const* x, Seq s) {
    return detail::call_lanes<W...>(f, x, s);
  }
};
}  // namespace detail
}  // namespace SC_LANES_NS

namespace detail {
template <>
struct LanesJudge<SC_LANES_LEVEL> {
  template <int... W>
  using Intervals = SC_LANES_NS::detail::LaneIntervals<W...>;
  using Calls = SC_LANES_NS::detail::Calls;
};
}  // namespace detail
}  // namespace sc

#endif
