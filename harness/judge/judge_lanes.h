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

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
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

// allowed_floats(x.lane(l)), read from the lane's fields where that is all it does. A closed
// interval (ops == 0: every result of a non-polynomial operation, and the leaves) is its own
// closed(), so its set is the lane's bounds rounded outward to floats, or anything where the
// lane may be NaN. Through the Interval that lane() builds, the 64-byte copy closed() returns
// read fields just written with 8-byte stores, which the CPU cannot forward: a stall per value
// that was a tenth of D_GGX's judge (perf on BM_JudgeAlone).
inline AllowedFloats allowed_of_lane(const IntervalLanes& x, int l) {
  if (x.ops != 0) return allowed_floats(x.lane(l));
  if (x.nan[l] != 0) return {-std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(), true};
  return {float_down(x.lo[l]), float_up(x.hi[l]), false};
}

// Which of a sample's input components are zeros (+0 or -0), one bit each (component c at
// bit c mod 64): what most often sends a lane off the mirrored path. An exactly zero operand
// is no operation in Interval's sum and product, which the lanes, sharing one count of
// operations, can only follow where every lane has it (IntervalLanes::plus): a lane whose
// product of an axis' zero component meets lanes without one is evaluated again on the
// scalar Interval, several times a lane's cost. Only a grouping key: any sample may share
// lanes with any other, and its allowed set is the same (the lanes mirror the scalar
// Interval bit for bit, tests/harness/test_interval_lanes.cpp).
inline constexpr int kLaneBlock = 256;  // samples per block: LaneIntervals::kBlock
inline uint64_t zero_components(const float* x, int width) {
  uint64_t key = 0;
  for (int c = 0; c < width; ++c)
    if ((std::bit_cast<uint32_t>(x[c]) & 0x7fffffffu) == 0) key |= uint64_t(1) << (c & 63);
  return key;
}

// The positions offset..offset+count-1 of the samples `index` names, in `order`, those of one
// set of zero components together (a counting sort over the distinct sets, in order of first
// appearance, each in sample order; a comparison sort of every block cost D_GGX's judge a
// tenth). A block of more distinct sets than kGroups keeps the rest in sample order after them.
// Returns how many sets there were (kGroups + 1: more), and the first one in *first; where
// there was one, `order` is not written (the samples are in order already).
inline int group_by_zero_components(const float* in, int width, const size_t* index, int offset, int count, int* order,
                                    uint64_t* first) {
  if (count == 0) return 0;
  // Most blocks hold one set: told without a branch per sample, and `order` left alone.
  uint64_t key_of[kLaneBlock];
  const uint64_t k0 = zero_components(in + index[offset] * width, width);
  uint64_t differ = 0;
  key_of[0] = k0;
  for (int j = 1; j < count; ++j) {
    key_of[j] = zero_components(in + index[offset + j] * width, width);
    differ |= key_of[j] ^ k0;
  }
  *first = k0;
  if (differ == 0) return 1;
  constexpr int kGroups = 16;
  uint64_t keys[kGroups];
  int groups = 0, count_of[kGroups + 1] = {}, group[kLaneBlock];
  for (int j = 0; j < count; ++j) {
    const uint64_t key = key_of[j];
    int g = 0;
    while (g < groups && keys[g] != key) ++g;
    if (g == groups && groups < kGroups) keys[groups++] = key;
    group[j] = g;  // kGroups where there was no room
    ++count_of[g];
  }
  int start[kGroups + 1], at = offset;
  for (int g = 0; g <= kGroups; ++g) {
    start[g] = at;
    at += count_of[g];
  }
  for (int j = 0; j < count; ++j) order[start[group[j]]++] = offset + j;
  return count_of[kGroups] ? kGroups + 1 : groups;
}

// The samples that need an interval, IntervalLanes::kLanes at a time (reference/
// interval_lanes.h); a lane that left the mirrored path is evaluated again on the scalar
// Interval. Verdicts are recorded in sample order, as ScalarIntervals records them.
template <int... W>
struct LaneIntervals {
  // Samples are taken kBlock at a time: first the reference value of each (long double, on
  // the x87 unit: a chain of multiplications and a division), then whether each needs its
  // interval. Asked sample by sample, a mispredicted "needs it" (a third to two thirds of
  // the values are the reference rounded to nearest, in no pattern) threw away the
  // references of the samples after it already in flight: the loop was 70 % of D_GGX's judge
  // outside the lanes' own evaluation (perf on BM_JudgeAlone). The samples of a block that
  // need their intervals share lanes with those of the same zero components first
  // (zero_components): get_shading_normal's axes and zero tangents sent most of its lanes to
  // the scalar Interval in sample order. Their verdicts are then recorded in sample order.
  static constexpr size_t kBlock = kLaneBlock;

  template <int nout, class F, class Ref, class Needs, class Verdict>
  void run(const F& f, const float* in, int width, size_t n, Ref reference, Needs needs, Verdict verdict) const {
    using Seq = std::make_index_sequence<sizeof...(W)>;
    constexpr int L = IntervalLanes::kLanes;
    // The samples waiting for their lanes, in sample order: those left over from the blocks
    // before (fewer than L, all of one set of zero components), then this block's.
    size_t index[kBlock + L];
    Real ref[kBlock + L][nout];
    Real block[kBlock][nout];
    AllowedFloats allowed[kBlock + L][nout];
    int order[kBlock + L];  // the positions of the lanes, in the order they are taken
    // Lanes for the samples at positions order[from, from + lanes), their sets into `allowed`.
    auto flush = [&](int from, int lanes) {
      const float* x[L];
      for (int l = 0; l < L; ++l) x[l] = in + index[order[from + (l < lanes ? l : 0)]] * width;  // idle lanes repeat the first
      IntervalLanes out[nout];
      sc::detail::store(call_lanes<W...>(f, x, Seq{}), out);
      for (int l = 0; l < lanes; ++l) {
        AllowedFloats* a = allowed[order[from + l]];
        bool slow = false;
        for (int c = 0; c < nout; ++c) slow |= out[c].is_slow(l);
        if (slow) {
          Interval ivs[nout];
          sc::detail::store(sc::detail::call_inlined<Interval, W...>(f, x[l], Seq{}), ivs);
          for (int c = 0; c < nout; ++c) a[c] = allowed_floats(ivs[c]);
        } else
          for (int c = 0; c < nout; ++c) a[c] = allowed_of_lane(out[c], l);
      }
    };
    auto in_order = [&](int from, int to) {
      for (int j = from; j < to; ++j) order[j] = j;
    };
    auto record = [&](int from, int to) {
      for (int j = from; j < to; ++j) verdict(index[j], ref[j], allowed[j]);
    };
    int pending = 0;
    uint64_t pending_key = 0;
    for (size_t b = 0; b < n; b += kBlock) {
      const size_t m = std::min(kBlock, n - b);
      for (size_t k = 0; k < m; ++k) reference(b + k, block[k]);
      int count = pending;
      for (size_t k = 0; k < m; ++k) {
        // Appended whether needed or not, and kept by the count: no branch on the value.
        index[count] = b + k;
        for (int c = 0; c < nout; ++c) ref[count][c] = block[k][c];
        count += needs(b + k, block[k]) ? 1 : 0;
      }
      uint64_t key = 0;
      const int groups = group_by_zero_components(in, width, index, pending, count - pending, order, &key);
      if (groups == 0 || (groups == 1 && (pending == 0 || key == pending_key))) {
        // One set of zero components (most blocks of most functions): in sample order, L at a
        // time, the rest left for the next block, as when nothing was grouped.
        in_order(0, count);
        int done = 0;
        for (; count - done >= L; done += L) {
          flush(done, L);
          record(done, done + L);
        }
        for (int j = done; j < count; ++j) {
          index[j - done] = index[j];
          for (int c = 0; c < nout; ++c) ref[j - done][c] = ref[j][c];
        }
        if (groups == 1) pending_key = key;
        pending = count - done;
        continue;
      }
      // Several: the leftovers first (they come first in sample order), then the block by its
      // sets, every sample of it judged before its verdicts are recorded in sample order.
      in_order(0, pending);
      if (pending > 0) flush(0, pending);
      for (int from = pending; from < count; from += L) flush(from, std::min(L, count - from));
      record(0, count);
      pending = 0;
    }
    if (pending > 0) {
      in_order(0, pending);
      flush(0, pending);
      record(0, pending);
    }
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
