// The rules of ../shared/docs/precision.md as the interval types apply them, once for the
// scalar Interval (interval.h) and the lanes (interval_lanes.h): the segment bound's terms and
// counts (interval_rule::, the derivation at the top of interval.h) and the error bounds of the
// built-ins (builtin_rule::, applied in interval_builtins.h). F is double or a vector of
// doubles (GCC's vector extension, where comparisons give masks and `c ? a : b` selects lane by
// lane); I is Interval or IntervalLanes, which name their fields alike. Each is written with
// the operations, in the order, the scalar code used before they were shared, so both types
// keep the same bits (the lanes' slow lanes fall back to the scalar, and
// tests/harness/test_interval_lanes.cpp holds every field of the two equal at every level).
//
// No include guard, and no includes: interval.h includes this file in namespace sc, for the
// scalar, and interval_lanes.h in each level's namespace (sc::lanes_v2, _v3, _v4:
// lanes_each_level.h), so every level compiles these definitions under its own target pragma.
// Defined once at the baseline, a template's vector comparisons and selects are lowered for
// the baseline's registers and inlined so into a level's code: the flush of a float input took
// 278 instructions on AVX-512 instead of 35, and the lanes' D_GGX 1.45x the time
// (bench_shaderconf, BM_IntervalEvalLanes_*). Inlined into the operations (SC_HOT): a level's
// code passes its own vectors by value, which only inlining keeps inside that level.

namespace interval_rule {
// A float input or constant of the library: "Denormals may be flushed to zero on input"
// (precision.md; NVIDIA does, and returns sample_cosine_hemisphere(2^-149, y) = 0 where the
// unflushed value is -3.7e-23), so a denormal x stands for [min(x, 0), max(x, 0)]. Zero
// included (min(0, 0) = 0), without a branch; the selects are std::min's and std::max's.
template <class F>
SC_HOT F input_lo(F x, F mag) {
  return mag < 0x1p-126 ? (0.0 < x ? F{} : x) : x;
}
template <class F>
SC_HOT F input_hi(F x, F mag) {
  return mag < 0x1p-126 ? (x < 0.0 ? F{} : x) : x;
}
// pk of a closed operand of magnitude mag: max(1, |x|), std::max(1.0, mag) as a select.
template <class F>
SC_HOT F closed_pk(F mag) {
  return 1.0 < mag ? mag : F{} + 1.0;
}

// The any-order rounding term a segment's closing adds to both bounds (closed() says why each
// term is there): sum (k_i - 1) |m_i| = gmag + (T - 3) mag times gamma's unit, the
// double-rounding slack ops * 2^-50 mag, and (ops - 1) * 2^-126 * pk for flushed denormals.
// The max with 0 (std::max(0.0, g), a NaN g included) gives 0 for inf - inf.
template <class F>
SC_HOT F segment_rounding(F gmag, F mag, F pk, int ops, int terms, const FloatFormat& f) {
  const F g = gmag + double(terms - 3) * mag;
  const F w = 0.0 < g ? g : F{};
  return w * float_line::rounding_factor(ops - 1, f) +
         (double(ops) * 0x1p-50 * mag + double(ops - 1) * f.underflow * pk * (1 + 0x1p-14));
}
// Some partial result of a segment of two or more operations may overflow in some evaluation
// order: T * pk (top of interval.h), grown by the roundings on its way ((1 + 2^-23)^128 < 1 +
// 2^-15), may pass the largest float.
template <class F>
SC_HOT auto partial_may_overflow(F pk, int terms, const FloatFormat& f) {
  return double(terms) * pk > f.max_finite * (1 - 0x1p-14);
}

// The monomials of a + b are those of both, as they were (magnitudes to nearest: closed()).
template <class I>
SC_HOT void sum_counts(const I& a, const I& b, I& r) {
  r.mag = a.mag + b.mag;
  r.gmag = a.gmag + b.gmag;
  r.pk = a.pk < b.pk ? b.pk : a.pk;  // std::max(a.pk, b.pk)
  r.ops = a.ops + b.ops + 1;
  r.terms = a.terms + b.terms;
}
// The monomials of a * b are the products m_i n_j, of f_i + f_j leaves:
// sum (f_i + f_j) |m_i n_j| = gmag_a mag_b + mag_a gmag_b (to nearest: see closed()); for two
// closed operands, one monomial of two leaves. 0 * inf gives a NaN magnitude, and closed() a
// NaN bound and `nan` (anything): it needs an infinite magnitude, where `nan` is set already
// or the set is beyond double anyway.
template <class I>
SC_HOT void product_counts(const I& a, const I& b, I& r) {
  r.mag = a.mag * b.mag;
  r.pk = a.pk * b.pk;
  if (a.ops + b.ops == 0) {
    r.gmag = 2 * r.mag;
    r.terms = 1;
  } else {
    r.gmag = a.gmag * b.mag + a.mag * b.gmag;
    r.terms = a.terms * b.terms;
  }
  r.ops = a.ops + b.ops + 1;
}

// x / y: 2.5 ulp for |y| in [2^-126, 2^126] (precision.md); outside that, nothing is promised,
// so the divisor's whole interval must be inside.
inline constexpr double kDivisionUlp = 2.5;
template <class F>
SC_HOT auto divisor_in_range(F lo, F hi) {
  return ((lo >= 0x1p-126) & (hi <= 0x1p126)) | ((hi <= -0x1p-126) & (lo >= -0x1p126));
}

// 1 / sqrt(x) bounded on one side (Interval::rsqrt_bound says why), from y = 1 / sqrt(x) in
// double and x's bits: y where the exact value is a double (x an even power of two), else y
// moved by `side` relative.
template <class F, class U>
SC_HOT F rsqrt_side(F y, U xbits, double side) {
  const auto power_of_4 = ((xbits & ((uint64_t(1) << 52) - 1)) == 0) & (((xbits >> 52) & 1) == 1);
  return power_of_4 ? y : y + y * side;
}

// The float ulp, ulp_of(m) (ulp.h: precision.md's ulp), for m in (2^-126, 2^128), from m's bits
// (uint64_t, or the lanes' vector of them with F their vector of doubles): 2^(e - 23) for m in
// [2^e, 2^(e+1)), the gap below, 2^(e - 24), at a power of two. 2^e is m with its significand
// cleared; the products of powers of two are exact.
template <class F, class U>
SC_HOT F float_ulp(F m, U bits) {
  const F e = std::bit_cast<F>(U(bits & 0x7ff0000000000000));
  return e * (m == e ? F{} + 0x1p-24 : F{} + 0x1p-23);
}
}  // namespace interval_rule

// The error bounds of the built-ins, as precision.md's table gives them, once for the scalar
// (interval_builtins.h) and the lanes (interval_lanes.h).
namespace builtin_rule {
// inversesqrt: 2 ulp. sqrt: as 1.0 / inversesqrt(x), inversesqrt's 2 ulp then a division's
// (interval_rule::kDivisionUlp).
inline constexpr double kInversesqrtUlp = 2;
// exp2: 3 + 2|x| ulp, at the larger finite |x| of the operand's interval (exp2_far, from the
// bounds' magnitudes: an infinite bound counts 0, exp2_clamp gives its result).
template <class F>
SC_HOT F exp2_ulp(F far) {
  return 3 + 2 * far;
}
template <class F>
SC_HOT F exp2_far(F abs_lo, F abs_hi) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const F a = abs_lo == inf ? F{} : abs_lo, b = abs_hi == inf ? F{} : abs_hi;
  return a < b ? b : a;  // std::max(a, b)
}
// At x = -inf the rule's bound is infinite, and the IEEE and GLSL value 0 is taken instead; exp2
// is never negative, while a bound widened by the ulp can be.
template <class F>
SC_HOT void exp2_clamp(F xlo, F xhi, F& lo, F& hi) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  lo = xlo == -inf ? F{} : lo;
  hi = xhi == -inf ? F{} : hi;
  lo = lo < 0 ? F{} : lo;
}
// log2: absolute error < 2^-21 for x in [0.5, 2], 3 ulp outside; an interval that reaches both
// takes the larger. libm's log2 is within a double ulp: 2^-50 relative covers it.
inline constexpr double kLog2AbsError = 0x1p-21;
inline constexpr double kLog2Ulp = 3;
inline constexpr double kLibmLog2Slack = 0x1p-50;
template <class F>
SC_HOT auto log2_abs_applies(F lo, F hi) {
  return (lo <= 2) & (hi >= 0.5);
}
template <class F>
SC_HOT auto log2_ulp_applies(F lo, F hi) {
  return (lo < 0.5) | (hi > 2);
}
// pow: undefined for x < 0, and for x = 0 with y <= 0 (anything), asked of the closed operands'
// sets: x may be 0 or below while y may be 0 or below. (x < 0 with y > 0 gets anything from
// log2's own rule.)
template <class F>
SC_HOT auto pow_undefined(F xlo, F ylo) {
  return (xlo <= 0) & (ylo <= 0);
}
// sin, cos: absolute error <= 2^-11, for arguments in [-pi, pi] only; outside, no bound at all
// (precision.md's undefined inputs). Floats are never within 1e-7 of pi, so double pi (below
// the real pi by 1.2e-16) decides membership of every float exactly. A NaN bound is outside.
inline constexpr double kSinCosAbsError = 0x1p-11;
template <class F>
SC_HOT auto sin_cos_domain(F lo, F hi) {
  return (lo >= -3.141592653589793) & (hi <= 3.141592653589793);
}
// The exact range over [xlo, xhi] inside [-pi, pi] from the endpoints' values lo <= hi (libm's
// and widened afterwards) and the extrema inside: sin is monotone between -pi/2 and pi/2 and
// beyond them, cos between -pi and 0 and between 0 and pi. No float is within 1e-8 of pi/2, so
// double pi/2 (below the real one by 6e-17) tells the floats on either side apart.
template <class F>
SC_HOT void sin_extrema(F xlo, F xhi, F& lo, F& hi) {
  constexpr double half_pi = 1.5707963267948966;
  hi = (xlo <= half_pi) & (xhi >= half_pi) ? F{} + 1 : hi;
  lo = (xlo <= -half_pi) & (xhi >= -half_pi) ? F{} - 1 : lo;
}
template <class F>
SC_HOT void cos_extrema(F xlo, F xhi, F& hi) {
  hi = (xlo <= 0) & (xhi >= 0) ? F{} + 1 : hi;
}
}  // namespace builtin_rule
