// The interval scalar, several samples side by side: `IntervalLanes` holds kLaneCount
// Intervals (interval.h), one per lane, as vectors of their fields, and runs the same ports.
//
// Why. The interval evaluation of one sample is bound by its instruction count: every
// operation keeps eight fields, rounds bounds on their bits and branches on signs and ranges
// (~15 ns of bookkeeping per built-in, bench_shaderconf). Lanes share that bookkeeping: the
// fields are GCC vectors, each branch of the scalar code a select, so one vector instruction
// does the work of kLaneCount scalar ones.
//
// What it must be: the scalar Interval, exactly. Every operation here mirrors the path that
// interval.h takes in the common case, field by field and rounding by rounding (the same
// double operations in the same order, so the same bits), and only that path. The rules
// themselves are not written here again: the segment bound's terms and counts
// (interval_rule::) and the built-ins' error bounds (builtin_rule::) are interval_rules.h's
// templates, which each level compiles for itself, the float line's rounding is
// float_format.h's (float_line::), and dot and normalize are interval_builtins.h's own.
// What stays here is the control flow: selects and `slow` where the scalar branches.
// Where a lane would leave that path (a bound that is zero, denormal or beyond the float
// range, an operand that is not a float, a divisor around zero, ...), the lane is marked
// `slow` and its sample is evaluated again on the scalar Interval (judge_lanes in
// harness/judge/judge_lanes.h does that). So the allowed set of every sample is the scalar
// one, bit for bit (and so is `v`, the value carried: max's goes through std::fmax lane by
// lane); tests/harness/test_interval_lanes.cpp checks every field over the BRDF domains and
// over inputs that take the slow paths.
//
// The operations are those of the BRDF, normal and path-tracing sampling ports (+, -, *, /,
// sqrt, inversesqrt, max, pow, sin, cos, dot, normalize, cross, constants and float inputs) and
// their guards (branch.h's less_than and greater_than, below). A port that uses another
// built-in does not compile on IntervalLanes; it stays on the scalar judge.
//
// Levels. The lanes are compiled once per x86-64 level (lanes_level.h, lanes_each_level.h):
// this file's body below, in sc::lanes_v2 (2 lanes, the baseline), sc::lanes_v3 (4, AVX2) and
// sc::lanes_v4 (8, AVX-512), each with the same operations in the same order, so the same
// bits at every level. lanes::run(fn) calls fn(level tag) with the level of the moment, in
// that level's code; the math built-ins are overloaded in sc::math for each level's type.
#if !defined(SC_LANES_LEVEL)
#ifndef SC_REFERENCE_NUMERICS_INTERVAL_LANES_H
#define SC_REFERENCE_NUMERICS_INTERVAL_LANES_H

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "reference/numerics/branch.h"
#include "reference/numerics/interval.h"
#include "reference/numerics/lanes_level.h"

#define SC_LANES_BODY "reference/numerics/interval_lanes.h"
#include "reference/numerics/lanes_each_level.h"

#if SC_LANES_DISPATCH
// The baseline's code sees the levels' types as their own code does (F64's alignment says why).
static_assert(alignof(sc::lanes_v4::IntervalLanes) == 64 && alignof(sc::lanes_v3::IntervalLanes) == 32);
static_assert(sizeof(sc::lanes_v4::IntervalLanes) % 64 == 0 && sizeof(sc::lanes_v3::IntervalLanes) % 32 == 0);
#endif

namespace sc::lanes {
// make(tag) with the tag of `level` (its IntervalLanes, its number as value), in the caller's
// code: to build what runs later at that level (judge_lanes' judges), not to run lanes.
template <class Make>
decltype(auto) with_level(int level, Make&& make) {
#if SC_LANES_DISPATCH
  if (level >= 4) return make(lanes_v4::Level{});
  if (level == 3) return make(lanes_v3::Level{});
#endif
  (void)level;
  return make(lanes_v2::Level{});
}
// fn(tag) at the level of the moment (level()), fn and everything it calls inlined into that
// level's code ([[gnu::flatten]]): where lanes run outside a judge (the derived reference, the
// bench). What fn calls that must stay out of line (the scalar fallback of slow lanes,
// another translation unit's functions) is best called after it returns.
template <class Fn>
void run(Fn&& fn) {
#if SC_LANES_DISPATCH
  switch (level()) {
    case 4: lanes_v4::run_flat(fn); return;
    case 3: lanes_v3::run_flat(fn); return;
    default: break;
  }
#endif
  lanes_v2::run_flat(fn);
}
}  // namespace sc::lanes

#endif  // SC_REFERENCE_NUMERICS_INTERVAL_LANES_H
#else   // a level's body, in sc::SC_LANES_NS (lanes_each_level.h)

namespace sc {
namespace SC_LANES_NS {

// The rules shared with the scalar, compiled for this level (interval_rules.h says why).
#include "reference/numerics/interval_rules.h"

namespace lanes {
// As many lanes as the level's widest vector registers hold: 8 with AVX-512 (v4), 4 with
// AVX2 (v3), 2 on the baseline (v2, SSE).
// Measured (bench_shaderconf, BM_IntervalEvalLanes against BM_IntervalEval): V_SmithGGX
// 89 -> 30 ns per sample with 8 lanes, 43 with 4; on SSE2, 2 lanes gain ~10% (no blend
// instruction, two-operand forms: the selects cost what the branches did).
inline constexpr int kLaneCount = sc::lanes::lane_count(SC_LANES_LEVEL);
// Aligned to their size explicitly: GCC otherwise aligns a vector type as the ISA of the code
// that uses it allows, and the same IntervalLanes would have another alignment and size in
// the baseline's code (a std::vector of them) than in its level's (aligned loads).
using F64 = double __attribute__((vector_size(8 * kLaneCount), aligned(8 * kLaneCount)));
using I64 = int64_t __attribute__((vector_size(8 * kLaneCount), aligned(8 * kLaneCount)));  // masks: -1 true, 0 false
using U64 = uint64_t __attribute__((vector_size(8 * kLaneCount), aligned(8 * kLaneCount)));

inline constexpr double kInf = std::numeric_limits<double>::infinity();

SC_HOT U64 bits(F64 x) { return (U64)x; }  // a cast between vectors of one size keeps the bits
SC_HOT F64 from_bits(U64 u) { return (F64)u; }
SC_HOT F64 splat(double x) { return F64{} + x; }
SC_HOT F64 fabs(F64 x) { return from_bits(bits(x) & ~(uint64_t(1) << 63)); }
SC_HOT I64 isnan(F64 x) { return x != x; }
SC_HOT I64 isinf(F64 x) { return fabs(x) == kInf; }
// std::max and std::min as <algorithm> defines them ((a < b) ? b : a), NaNs and zeros alike.
SC_HOT F64 max(F64 a, F64 b) { return a < b ? b : a; }
SC_HOT F64 min(F64 a, F64 b) { return b < a ? b : a; }
// std::sqrt is correctly rounded, and so are the vector square roots: the same bits.
SC_HOT F64 sqrt(F64 x) {
#if SC_LANES_LEVEL == 4
  return (F64)_mm512_maskz_sqrt_pd(0xff, (__m512d)x);  // _mm512_sqrt_pd trips GCC 12 -Wuninitialized
#elif SC_LANES_LEVEL == 3
  return (F64)_mm256_sqrt_pd((__m256d)x);
#elif defined(__SSE2__)
  return (F64)_mm_sqrt_pd((__m128d)x);
#else
  F64 r;
  for (int i = 0; i < kLaneCount; ++i) r[i] = std::sqrt(x[i]);
  return r;
#endif
}

// float_line's rounding to the float line on the bits, for the normal float range.
inline constexpr uint64_t kLow29 = float_line::kLow29;
SC_HOT I64 in_float_normal_range(F64 x) {
  // The scalar test on the bits, (|u| - min) <= (max - min) unsigned, is this one: NaN and
  // infinity have larger bits and compare false here.
  const F64 m = fabs(x);
  return (m >= 0x1p-126) & (m <= 0x1.fffffep127);
}
SC_HOT F64 float_down_bits(F64 x) { return from_bits(float_line::float_down_u(bits(x))); }
SC_HOT F64 float_up_bits(F64 x) { return from_bits(float_line::float_up_u(bits(x))); }
// Interval::floats_only's test of bounds: their low 29 bits clear.
SC_HOT I64 low29_clear(U64 u) { return (u & kLow29) == 0; }
// Whether m holds in every lane: where it does, the lanes may take a branch of the scalar code
// that changes `ops` or `terms`, which they share.
SC_HOT bool all(I64 m) {
  int64_t a = -1;
  for (int i = 0; i < kLaneCount; ++i) a &= m[i];
  return a != 0;
}
}  // namespace lanes

class IntervalLanes {
 public:
  using F64 = lanes::F64;
  using I64 = lanes::I64;
  static constexpr int kLanes = lanes::kLaneCount;

  // The fields of Interval, one vector lane per sample; ops and terms depend only on the
  // formula, so they are shared. No default member initialisers (glm keeps components in
  // unions).
  F64 v, lo, hi, mag, gmag, pk;
  I64 nan, nonneg;
  I64 slow;  // the lane left the mirrored path: its sample takes the scalar Interval
  int ops, terms;

  IntervalLanes() = default;
  // A constant of the library, in every lane: as Interval(x).
  IntervalLanes(double x) : IntervalLanes(broadcast(Interval(x))) {}  // NOLINT: as Interval
  // One float input per lane: Interval(x) of each, on vectors.
  static IntervalLanes leaves(F64 x) {
    IntervalLanes r;
    r.v = x;
    r.mag = r.gmag = lanes::fabs(x);
    r.pk = interval_rule::closed_pk(r.mag);
    r.nan = lanes::isnan(x);
    r.nonneg = x >= 0;
    r.lo = interval_rule::input_lo(x, r.mag);
    r.hi = interval_rule::input_hi(x, r.mag);
    r.slow = I64{};
    r.ops = 0;
    r.terms = 1;
    return r;
  }
  static IntervalLanes broadcast(const Interval& s) {
    IntervalLanes r;
    r.v = lanes::splat(s.v);
    r.lo = lanes::splat(s.lo);
    r.hi = lanes::splat(s.hi);
    r.mag = lanes::splat(s.mag);
    r.gmag = lanes::splat(s.gmag);
    r.pk = lanes::splat(s.pk);
    r.nan = I64{} - int64_t(s.nan);
    r.nonneg = I64{} - int64_t(s.nonneg);
    r.slow = I64{};
    r.ops = s.ops;
    r.terms = s.terms;
    return r;
  }
  // Lane i as the scalar Interval (meaningful where slow[i] is 0).
  Interval lane(int i) const {
    Interval s;
    s.v = v[i];
    s.lo = lo[i];
    s.hi = hi[i];
    s.mag = mag[i];
    s.gmag = gmag[i];
    s.pk = pk[i];
    s.ops = ops;
    s.terms = terms;
    s.nan = nan[i] != 0;
    s.nonneg = nonneg[i] != 0;
    return s;
  }
  bool is_slow(int i) const { return slow[i] != 0; }

  // Interval::range and Interval::anything.
  SC_HOT static IntervalLanes range(F64 lo, F64 hi, F64 v, I64 slow) {
    IntervalLanes r;
    r.v = v;
    r.nan = lanes::isnan(v);
    r.lo = lo;
    r.hi = hi;
    r.mag = r.gmag = lanes::max(lanes::fabs(lo), lanes::fabs(hi));
    r.pk = interval_rule::closed_pk(r.mag);
    r.nonneg = lo >= 0;
    r.slow = slow;
    r.ops = 0;
    r.terms = 1;
    return r;
  }
  // Where `m`, the lane becomes Interval::anything(v).
  SC_HOT void make_anything(I64 m) {
    lo = m ? lanes::splat(-lanes::kInf) : lo;
    hi = m ? lanes::splat(lanes::kInf) : hi;
    mag = m ? lanes::fabs(v) : mag;
    gmag = m ? lanes::fabs(v) : gmag;
    pk = m ? interval_rule::closed_pk(lanes::fabs(v)) : pk;
    nan = nan | m;
    nonneg = m ? I64{} : nonneg;
  }

  // Interval::closed() with the default float format, on its fast path: the lanes where
  // outward_fast fails are slow, and so are those where a partial result may overflow
  // (Interval::may_overflow: the scalar closing makes them anything).
  SC_HOT IntervalLanes closed() const {
    if (ops == 0) return *this;
    F64 rlo = lo, rhi = hi;
    I64 overflow = I64{};
    if (ops > 1) {
      const F64 rnd = interval_rule::segment_rounding(gmag, mag, pk, ops, terms, kVulkanFloat32);
      rlo = lo - rnd;
      rhi = hi + rnd;
      overflow = interval_rule::partial_may_overflow(pk, terms, kVulkanFloat32);
    }
    IntervalLanes r;
    r.v = v;
    r.nan = nan | lanes::isnan(rlo) | lanes::isnan(rhi);
    r.lo = lanes::float_down_bits(rlo);
    r.hi = lanes::float_up_bits(rhi);
    r.slow = slow | overflow | ~(lanes::in_float_normal_range(rlo) & lanes::in_float_normal_range(rhi));
    r.lo = nonneg ? (r.lo < 0.0 ? lanes::splat(0) : r.lo) : r.lo;  // std::max(r.lo, 0.0)
    r.mag = r.gmag = lanes::max(lanes::fabs(r.lo), lanes::fabs(r.hi));
    r.pk = interval_rule::closed_pk(r.mag);
    r.ops = 0;
    r.terms = 1;
    r.nonneg = r.lo >= 0;
    return r;
  }

  // Interval::add_down: TwoSum, one double step down where the exact sum is below. A
  // rounded sum of zero is exact (gradual underflow), so the step never starts from zero.
  SC_HOT static F64 add_down(F64 a, F64 b) {
    const F64 s = a + b;
    const F64 bb = s - a, err = (a - (s - bb)) + (b - bb);
    const I64 below = (err < 0) & (lanes::fabs(s) <= 0x1.fffffffffffffp1023);
    // next_down of a nonzero finite s: its bits one down for s > 0, one up for s < 0.
    const I64 step = s > 0 ? I64{} - 1 : I64{} + 1;
    return lanes::from_bits(lanes::bits(s) + (lanes::U64)(below & step));
  }
  SC_HOT static F64 add_up(F64 a, F64 b) { return -add_down(-a, -b); }

  SC_HOT static IntervalLanes negate(const IntervalLanes& a) {
    IntervalLanes r = a;
    r.v = -a.v;
    r.lo = -a.hi;
    r.hi = -a.lo;
    r.nonneg = (a.lo == 0) & (a.hi == 0);
    return r;
  }
  SC_HOT static IntervalLanes plus(const IntervalLanes& a, const IntervalLanes& b) {
    // A closed zero added is no operation in Interval::operator+ (the other operand comes back
    // as it was, with the sum as its value): where that holds in every lane, here too. b is
    // asked first, as there; a alone where b is nowhere a closed zero (a zero's bounds may be
    // -0 or +0, so which one comes back shows in the bits).
    const I64 zero_a = exact_zero(a), zero_b = exact_zero(b);
    if (lanes::all(zero_b)) [[unlikely]]
      return with_sum(a, a.v + b.v, a.slow | b.slow);
    if (lanes::all(zero_a & ~zero_b)) [[unlikely]]
      return with_sum(b, a.v + b.v, a.slow | b.slow);
    IntervalLanes r;
    r.v = a.v + b.v;
    if (a.ops + b.ops == 0) {
      r.lo = add_down(a.lo, b.lo);
      r.hi = add_up(a.hi, b.hi);
    } else {
      r.lo = a.lo + b.lo;
      r.hi = a.hi + b.hi;
    }
    interval_rule::sum_counts(a, b, r);
    r.nan = a.nan | b.nan | lanes::isnan(r.lo) | lanes::isnan(r.hi);
    r.nonneg = a.nonneg & b.nonneg;
    // Where only some lanes add a closed zero, `ops`, shared by the lanes, cannot say so per
    // lane: those lanes take the scalar path.
    r.slow = a.slow | b.slow | zero_a | zero_b;
    return r;
  }
  SC_HOT static IntervalLanes with_sum(const IntervalLanes& x, F64 v, I64 slow) {
    IntervalLanes r = x;
    r.v = v;
    r.slow = slow;
    return r;
  }
  SC_HOT static IntervalLanes minus(const IntervalLanes& a, const IntervalLanes& b) { return plus(a, negate(b)); }
  SC_HOT static IntervalLanes times(const IntervalLanes& an, const IntervalLanes& bn) {
    const bool same = &an == &bn;
    if ((an.terms > 1) & (bn.terms > 1)) {
      const IntervalLanes a = an.closed();
      return same ? multiply(a, a, true) : multiply(a, bn.closed(), false);
    }
    return multiply(an, bn, same);
  }
  SC_HOT static IntervalLanes divide(const IntervalLanes& an, const IntervalLanes& bn) {
    const IntervalLanes a = an.closed(), b = bn.closed();
    const F64 v = a.v / b.v;
    // interval_rule::divisor_in_range and isinf(a): elsewhere the set is anything.
    const I64 bad = a.nan | b.nan | ~interval_rule::divisor_in_range(b.lo, b.hi) | lanes::isinf(a.lo) | lanes::isinf(a.hi);
    // Both positive and floats: quotients to nearest (Interval::quotient_hull says why).
    const I64 fast = (a.lo >= 0) & (b.lo > 0) & floats_only(a, b);
    IntervalLanes r = finish(v, widen(a.lo / b.hi, a.hi / b.lo, lanes::splat(interval_rule::kDivisionUlp), ~fast));
    r.slow = (r.slow & ~bad) | a.slow | b.slow;
    r.make_anything(bad);
    return r;
  }

  // Interval::widen on its fast path (the larger magnitude in (2^-126, 2^128)); elsewhere slow.
  struct Pair {
    F64 lo, hi;
    I64 slow;
  };
  SC_HOT static Pair widen(F64 lo, F64 hi, F64 n, I64 slow) {
    const F64 m = lanes::max(lanes::fabs(lo), lanes::fabs(hi));
    const I64 fast = (m > 0x1p-126) & (m < 0x1p128);
    const F64 u = n * interval_rule::float_ulp(m, lanes::bits(m));
    return {lo - u, hi + u, slow | ~fast};
  }
  // Interval::finish on its fast path (inward to the float line, both bounds normal floats).
  SC_HOT static IntervalLanes finish(F64 v, const Pair& p) {
    const F64 flo = lanes::float_up_bits(p.lo), fhi = lanes::float_down_bits(p.hi);
    const I64 fast = lanes::in_float_normal_range(p.lo) & lanes::in_float_normal_range(p.hi) & (flo <= fhi);
    return range(flo, fhi, v, p.slow | ~fast);
  }
  // Interval::rsqrt_bound on its fast path.
  SC_HOT static F64 rsqrt_bound(F64 x, double side, I64& slow) {
    slow |= ~((x >= 0x1p-1000) & (x <= 0x1p1000));
    return interval_rule::rsqrt_side(1.0 / lanes::sqrt(x), lanes::bits(x), side);
  }

 private:
  // Interval::exact_zero, per lane: a closed operand whose set is exactly {0}.
  SC_HOT static I64 exact_zero(const IntervalLanes& x) {
    return x.ops == 0 ? (x.lo == 0) & (x.hi == 0) & ~x.nan : I64{};
  }
  // Interval::finite_operand, per lane.
  SC_HOT static I64 finite_operand(const IntervalLanes& x) {
    const I64 overflow = x.ops > 1 ? interval_rule::partial_may_overflow(x.pk, x.terms, kVulkanFloat32) : I64{};
    return ~x.nan & (x.mag <= 0x1p127) & ~overflow;
  }
  SC_HOT static I64 floats_only(const IntervalLanes& a, const IntervalLanes& b) {
    const lanes::U64 low = lanes::bits(a.lo) | lanes::bits(a.hi) | lanes::bits(b.lo) | lanes::bits(b.hi);
    return lanes::low29_clear(low) & (a.mag <= 0x1.fffffep127) & (b.mag <= 0x1.fffffep127);
  }
  SC_HOT static IntervalLanes multiply(const IntervalLanes& a, const IntervalLanes& b, bool same) {
    IntervalLanes r;
    r.v = a.v * b.v;
    const bool closed_operands = (a.ops + b.ops) == 0;
    r.slow = a.slow | b.slow;
    // Closed operands that are not all floats take directed rounding there: slow here.
    if (closed_operands) r.slow |= ~floats_only(a, b);
    // A closed zero times a finite operand is a closed zero in Interval::multiply, a result
    // with no operation to round: so here where it holds in every lane (a constant 0, the
    // third component of a tangent); where only in some, `ops`, shared by the lanes, cannot
    // say so per lane, and those lanes take the scalar path.
    const I64 zero = (exact_zero(a) & finite_operand(b)) | (exact_zero(b) & finite_operand(a));
    if (lanes::all(zero)) [[unlikely]] {
      IntervalLanes z = broadcast(Interval(0.0));
      z.v = r.v;
      z.slow = a.slow | b.slow;
      return z;
    }
    r.slow |= zero;
    if (same) {
      const F64 al = lanes::fabs(a.lo), ah = lanes::fabs(a.hi);
      const F64 small = lanes::min(al, ah), large = lanes::max(al, ah);
      r.lo = (a.lo <= 0) & (a.hi >= 0) ? lanes::splat(0) : small * small;
      r.hi = large * large;
      r.nonneg = I64{} - 1;
    } else {
      // The sign cases of Interval::multiply in its order, as selects; the hull where an
      // operand straddles 0 (products with NaN taken as 0, mul0n).
      const F64 p00 = a.lo * b.lo, p01 = a.lo * b.hi, p10 = a.hi * b.lo, p11 = a.hi * b.hi;
      auto n0 = [](F64 p) { return p == p ? p : lanes::splat(0); };
      const F64 q00 = n0(p00), q01 = n0(p01), q10 = n0(p10), q11 = n0(p11);
      const F64 hlo = lanes::min(lanes::min(q00, q01), lanes::min(q10, q11));
      const F64 hhi = lanes::max(lanes::max(q00, q01), lanes::max(q10, q11));
      const I64 c1 = (a.lo >= 0) & (b.lo >= 0), c2 = (a.lo >= 0) & (b.hi <= 0), c3 = (a.hi <= 0) & (b.lo >= 0);
      r.lo = c1 ? p00 : c2 ? p10 : c3 ? p01 : hlo;
      r.hi = c1 ? p11 : c2 ? p01 : c3 ? p10 : hhi;
      r.nonneg = a.nonneg & b.nonneg;
    }
    interval_rule::product_counts(a, b, r);
    const F64 m = lanes::max(a.mag, b.mag);
    const I64 contains0_a = (a.lo <= 0) & (a.hi >= 0), contains0_b = (b.lo <= 0) & (b.hi >= 0);
    r.nan = a.nan | b.nan |
            ((m == lanes::kInf) & (((a.mag == lanes::kInf) & contains0_b) | ((b.mag == lanes::kInf) & contains0_a)));
    return r;
  }
};

// Not friends defined in the class: GCC compiles those with the baseline's vector masks under
// a level's target pragma (every comparison scalarised, lane by lane); static members it
// compiles for the level.
SC_HOT IntervalLanes operator-(const IntervalLanes& a) { return IntervalLanes::negate(a); }
SC_HOT IntervalLanes operator+(const IntervalLanes& a, const IntervalLanes& b) { return IntervalLanes::plus(a, b); }
SC_HOT IntervalLanes operator-(const IntervalLanes& a, const IntervalLanes& b) { return IntervalLanes::minus(a, b); }
SC_HOT IntervalLanes operator*(const IntervalLanes& a, const IntervalLanes& b) { return IntervalLanes::times(a, b); }
SC_HOT IntervalLanes operator/(const IntervalLanes& a, const IntervalLanes& b) { return IntervalLanes::divide(a, b); }

namespace math {

// max: Interval's, with the value through std::fmax lane by lane (its treatment of NaN and
// of signed zeros, whatever the libm).
SC_HOT IntervalLanes max(const IntervalLanes& an, const IntervalLanes& bn) {
  const IntervalLanes a = an.closed(), b = bn.closed();
  lanes::F64 v;
  for (int i = 0; i < lanes::kLaneCount; ++i) v[i] = std::fmax(a.v[i], b.v[i]);
  IntervalLanes r = IntervalLanes::range(lanes::max(a.lo, b.lo), lanes::max(a.hi, b.hi), v, a.slow | b.slow);
  r.nan = a.nan | b.nan;
  return r;
}

namespace detail {
// detail::inversesqrt_of: 2 ulp around the directed 1/sqrt of the bounds.
SC_HOT IntervalLanes inversesqrt_of(const IntervalLanes& x, lanes::F64 v) {
  lanes::I64 slow = x.slow;
  const lanes::F64 lo = IntervalLanes::rsqrt_bound(x.hi, -Interval::kRsqrtSide, slow);
  const lanes::F64 hi = IntervalLanes::rsqrt_bound(x.lo, Interval::kRsqrtSide, slow);
  IntervalLanes r =
      IntervalLanes::finish(v, IntervalLanes::widen(lo, hi, lanes::splat(builtin_rule::kInversesqrtUlp), slow));
  const lanes::I64 bad = x.nan | (x.lo < 0);
  r.slow = (r.slow & ~bad) | x.slow;
  r.make_anything(bad);
  return r;
}
}  // namespace detail

// sqrt as 1 / inversesqrt(x), as math::sqrt. A bound of inversesqrt at infinity (x = 0) gives
// a zero bound there, which the fast path of finish does not take: slow.
SC_HOT IntervalLanes sqrt(const IntervalLanes& xn) {
  const lanes::F64 v = lanes::sqrt(xn.v);
  const IntervalLanes y = detail::inversesqrt_of(xn.closed(), v);
  IntervalLanes r = IntervalLanes::finish(v, IntervalLanes::widen(1.0 / y.hi, 1.0 / y.lo, lanes::splat(interval_rule::kDivisionUlp), y.slow));
  r.slow = (r.slow & ~y.nan) | y.slow | (~y.nan & (lanes::isinf(y.lo) | lanes::isinf(y.hi)));
  r.make_anything(y.nan);
  return r;
}

// inversesqrt as math::inversesqrt (the normal's decode judges on lanes, dot and normalize
// through interval_builtins.h's templates). The value is 1 / sqrt, both correctly rounded on
// vectors as in scalar code: the same bits.
SC_HOT IntervalLanes inversesqrt(const IntervalLanes& xn) {
  const IntervalLanes x = xn.closed();
  return detail::inversesqrt_of(x, 1.0 / lanes::sqrt(x.v));
}

namespace detail {
// Interval::down and Interval::up.
SC_HOT lanes::F64 down(lanes::F64 x) {
  return lanes::isinf(x) ? x : x - (lanes::fabs(x) * 0x1p-52 + 0x1p-1074);
}
SC_HOT lanes::F64 up(lanes::F64 x) {
  return lanes::isinf(x) ? x : x + (lanes::fabs(x) * 0x1p-52 + 0x1p-1074);
}
// Whether lane i's bounds equal lane i - 1's: then libm's values of them are the previous
// lane's, and are copied rather than computed again. F_Schlick's lanes hold eight samples of
// one VdotH (its domain's F0 varies fastest), so pow's log2 and exp2 run once, not eight times.
// == takes -0 for +0, which is right here: log2 and exp2 give the same value for both.
SC_HOT bool same_bounds_as_previous(const IntervalLanes& x, int i) {
  return i > 0 && x.lo[i] == x.lo[i - 1] && x.hi[i] == x.hi[i - 1];
}
// detail::log2_of, libm's log2 lane by lane.
SC_HOT IntervalLanes log2_of(const IntervalLanes& x, lanes::F64 v) {
  using lanes::F64, lanes::I64;
  F64 lo0, hi0;
  for (int i = 0; i < lanes::kLaneCount; ++i) {
    if (same_bounds_as_previous(x, i)) {
      lo0[i] = lo0[i - 1];
      hi0[i] = hi0[i - 1];
      continue;
    }
    lo0[i] = std::log2(x.lo[i]);
    hi0[i] = x.hi[i] == x.lo[i] ? lo0[i] : std::log2(x.hi[i]);
  }
  F64 err =
      builtin_rule::log2_abs_applies(x.lo, x.hi) ? lanes::splat(builtin_rule::kLog2AbsError) : lanes::splat(0);
  const F64 far = lanes::max(lanes::isinf(lo0) ? lanes::splat(0) : lanes::fabs(lo0), lanes::fabs(hi0));
  const I64 outside = builtin_rule::log2_ulp_applies(x.lo, x.hi);
  for (int i = 0; i < lanes::kLaneCount; ++i)
    if (outside[i]) err[i] = std::max(err[i], builtin_rule::kLog2Ulp * ulp_of(far[i]));
  const double slack = builtin_rule::kLibmLog2Slack;
  const F64 lo = lanes::isinf(lo0) ? lo0 : down(lo0 - err - lanes::fabs(lo0) * slack);
  const F64 hi = lanes::isinf(hi0) ? hi0 : up(hi0 + err + lanes::fabs(hi0) * slack);
  IntervalLanes r = IntervalLanes::finish(v, {lo, hi, x.slow});
  const I64 bad = x.nan | (x.lo < 0);
  r.slow = (r.slow & ~bad) | x.slow;
  r.make_anything(bad);
  return r;
}
// detail::exp2_of, libm's exp2 lane by lane (exact at integers).
SC_HOT IntervalLanes exp2_of(const IntervalLanes& x, lanes::F64 v) {
  using lanes::F64, lanes::I64;
  F64 lo0, hi0;
  for (int i = 0; i < lanes::kLaneCount; ++i) {
    if (same_bounds_as_previous(x, i)) {
      lo0[i] = lo0[i - 1];
      hi0[i] = hi0[i - 1];
      continue;
    }
    lo0[i] = sc::math::detail::exp2_down(x.lo[i]);
    hi0[i] = sc::math::detail::exp2_up(x.hi[i]);
  }
  const F64 far = builtin_rule::exp2_far(lanes::fabs(x.lo), lanes::fabs(x.hi));
  IntervalLanes::Pair p = IntervalLanes::widen(lo0, hi0, builtin_rule::exp2_ulp(far), x.slow);
  builtin_rule::exp2_clamp(x.lo, x.hi, p.lo, p.hi);
  IntervalLanes r = IntervalLanes::finish(v, p);
  r.slow = (r.slow & ~x.nan) | x.slow;
  r.make_anything(x.nan);
  return r;
}
}  // namespace detail

// pow as exp2(y * log2(x)), as math::pow; the value by detail::pow_value lane by lane.
SC_HOT IntervalLanes pow(const IntervalLanes& x, const IntervalLanes& y) {
  const IntervalLanes yc = y.closed();
  lanes::F64 v;
  for (int i = 0; i < lanes::kLaneCount; ++i) v[i] = sc::math::detail::pow_value(x.v[i], y.v[i]);
  const IntervalLanes xc = x.closed();
  IntervalLanes r = detail::exp2_of((yc * detail::log2_of(xc, lanes::F64{})).closed(), v);
  const lanes::I64 bad = builtin_rule::pow_undefined(xc.lo, yc.lo);
  r.slow = (r.slow & ~bad) | xc.slow | yc.slow;
  r.make_anything(bad);
  return r;
}

namespace detail {
// detail::trig_finish and the domain of sin and cos (builtin_rule::sin_cos_domain): the
// endpoints' range lo <= hi widened by a double ulp and the rule's 2^-11, rounded inward.
SC_HOT IntervalLanes trig_finish(const IntervalLanes& x, lanes::F64 v, lanes::F64 lo, lanes::F64 hi) {
  const lanes::F64 e = lanes::splat(builtin_rule::kSinCosAbsError);
  IntervalLanes r = IntervalLanes::finish(v, {down(lo) - e, up(hi) + e, x.slow});
  const lanes::I64 bad = x.nan | ~builtin_rule::sin_cos_domain(x.lo, x.hi);
  r.slow = (r.slow & ~bad) | x.slow;
  r.make_anything(bad);
  return r;
}
}  // namespace detail

namespace detail {
// sin or cos: libm's `fn` of the value and the bounds lane by lane, the bounds' range and its
// extrema inside (`extrema`: builtin_rule::sin_extrema or cos_extrema), then trig_finish.
template <class Fn, class Extrema>
SC_HOT IntervalLanes trig(const IntervalLanes& xn, Fn fn, Extrema extrema) {
  const IntervalLanes x = xn.closed();
  lanes::F64 v, at_lo, at_hi;
  for (int i = 0; i < lanes::kLaneCount; ++i) {
    v[i] = fn(x.v[i]);
    at_lo[i] = fn(x.lo[i]);
    at_hi[i] = fn(x.hi[i]);
  }
  lanes::F64 lo = lanes::min(at_lo, at_hi), hi = lanes::max(at_lo, at_hi);
  extrema(x.lo, x.hi, lo, hi);
  return trig_finish(x, v, lo, hi);
}
}  // namespace detail

// sin and cos as math::sin and math::cos, libm's double sin and cos lane by lane (the same
// calls on the same doubles: the same bits). A lane outside [-pi, pi] computes them too, on
// arguments whose result it then throws away for anything.
SC_HOT IntervalLanes sin(const IntervalLanes& x) {
  return detail::trig(
      x, [](double a) { return std::sin(a); },
      [](lanes::F64 xlo, lanes::F64 xhi, lanes::F64& lo, lanes::F64& hi) { builtin_rule::sin_extrema(xlo, xhi, lo, hi); });
}
SC_HOT IntervalLanes cos(const IntervalLanes& x) {
  return detail::trig(
      x, [](double a) { return std::cos(a); },
      [](lanes::F64 xlo, lanes::F64 xhi, lanes::F64&, lanes::F64& hi) { builtin_rule::cos_extrema(xlo, xhi, hi); });
}

}  // namespace math

// Found by argument-dependent lookup from interval_builtins.h's normalize, which is defined
// before the lanes.
using math::inversesqrt;

// The guards of the ports (branch.h's less_than and greater_than) on lanes. Every lane still
// on the mirrored path (not slow once the guard value is closed) decides as the scalar would;
// where they all take one branch, the lanes take it. Where they differ, or one of them may go
// either way, the answer is `either`: the port returns undecided(), all lanes slow, and every
// sample is judged on the scalar Interval. A slow lane does not vote: the port carries the
// guard into what the branch takes from elsewhere (ref::decided), so that lane stays slow.
namespace detail {
SC_HOT ref::Branch agreed(lanes::I64 yes, lanes::I64 no, lanes::I64 slow) {
  const lanes::I64 fast = ~slow;
  int64_t any = 0, every_yes = -1, every_no = -1;
  for (int i = 0; i < lanes::kLaneCount; ++i) {
    any |= fast[i];
    every_yes &= yes[i] | slow[i];
    every_no &= no[i] | slow[i];
  }
  if (any == 0) return ref::Branch::either;
  if (every_yes != 0) return ref::Branch::yes;
  if (every_no != 0) return ref::Branch::no;
  return ref::Branch::either;
}
}  // namespace detail
// ref::less_than: yes below c, no at or above, either for NaN or a set across c.
SC_HOT ref::Branch less_than(const IntervalLanes& xn, double c) {
  const IntervalLanes x = xn.closed();
  const lanes::I64 yes = ~x.nan & (x.hi < c);
  return detail::agreed(yes, ~x.nan & ~yes & (x.lo >= c), x.slow);
}
// ref::greater_than: yes above c, no at or below.
SC_HOT ref::Branch greater_than(const IntervalLanes& xn, double c) {
  const IntervalLanes x = xn.closed();
  const lanes::I64 yes = ~x.nan & (x.lo > c);
  return detail::agreed(yes, ~x.nan & ~yes & (x.hi <= c), x.slow);
}
// ref::decided: the value, slow where a guard is (closed, as the guard asked it).
template <class... G>
SC_HOT IntervalLanes decided(const IntervalLanes& value, const G&... guards) {
  IntervalLanes r = value;
  r.slow = (value.slow | ... | guards.closed().slow);
  return r;
}
template <int N, class... G>
SC_HOT glm::vec<N, IntervalLanes, glm::defaultp> decided(const glm::vec<N, IntervalLanes, glm::defaultp>& value,
                                                         const G&... guards) {
  glm::vec<N, IntervalLanes, glm::defaultp> r = value;
  for (int i = 0; i < N; ++i) r[i] = decided(value[i], guards...);
  return r;
}

// This level, for lanes::with_level and lanes::run.
struct Level {
  static constexpr int value = SC_LANES_LEVEL;
  using IntervalLanes = SC_LANES_NS::IntervalLanes;
  using F64 = lanes::F64;
};
template <class Fn>
[[gnu::flatten]] void run_flat(Fn& fn) {
  fn(Level{});
}
}  // namespace SC_LANES_NS

template <>
struct lanes::At<SC_LANES_LEVEL> {
  using type = SC_LANES_NS::Level;
};
// dot and normalize of interval_builtins.h take this level's lanes.
template <>
inline constexpr bool kIntervalType<SC_LANES_NS::IntervalLanes> = true;

// The built-ins on this level's lanes beside those on the scalar, for the ports' math:: calls.
namespace math {
using SC_LANES_NS::math::cos;
using SC_LANES_NS::math::inversesqrt;
using SC_LANES_NS::math::max;
using SC_LANES_NS::math::pow;
using SC_LANES_NS::math::sin;
using SC_LANES_NS::math::sqrt;
}  // namespace math

// A guard that may go either way on lanes (or that the lanes do not agree on, less_than
// above): every lane slow, so that the scalar Interval judges each sample, as undecided() of
// Interval is anything there.
namespace ref {
template <>
inline SC_LANES_NS::IntervalLanes undecided<SC_LANES_NS::IntervalLanes>() {
  SC_LANES_NS::IntervalLanes r = SC_LANES_NS::IntervalLanes::broadcast(Interval::anything(0));
  r.slow = SC_LANES_NS::lanes::I64{} - 1;
  return r;
}
}  // namespace ref
}  // namespace sc

#endif
