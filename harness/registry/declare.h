// A function under test declared once, with its GLSL signature written as the GLM types of
// C++ (`float(float, glm::vec3)`), from which follow its parameter list, its result type, and
// the three ways its reference port is read: the value reader (the double reference of one
// sample), the spec judge (interval arithmetic, scalar or in lanes) and the strict judge.
// The widths of the judges' template arguments (1 for float, 3 for vec3) come from the same
// signature, so they cannot disagree with `params`; the number of parameter names and the
// width of the port's result are checked against it at compile time.
//
//   SC_REGISTER_FUNCTION(reference_function<float(float, float), by_lanes | with_strict>(
//       {"NdotH", "roughness"}, d_ggx,
//       {.function = "D_GGX", .file = "common/brdf.glsl", .domain = ...}));
#pragma once

#include <glm/glm.hpp>

#include <array>
#include <cstddef>
#include <utility>

#include "harness/judge/exact.h"
#include "harness/judge/judge.h"
#include "harness/judge/judge_lanes.h"
#include "harness/registry/registry.h"

namespace sc {

// The GLSL type of a signature's C++ type.
template <class T>
struct GlslType;
template <>
struct GlslType<float> {
  static constexpr int width = 1;
  static constexpr const char* name = "float";
};
template <>
struct GlslType<glm::vec2> {
  static constexpr int width = 2;
  static constexpr const char* name = "vec2";
};
template <>
struct GlslType<glm::vec3> {
  static constexpr int width = 3;
  static constexpr const char* name = "vec3";
};
template <>
struct GlslType<glm::vec4> {
  static constexpr int width = 4;
  static constexpr const char* name = "vec4";
};

template <class Sig>
struct Signature;

template <class R, class... P>
struct Signature<R(P...)> {
  static constexpr size_t arity = sizeof...(P);
  static constexpr int input_width = (0 + ... + GlslType<P>::width);

  // The port's result on the reference scalar has the signature's width.
  template <class F>
  static constexpr void check_result() {
    using Seq = std::make_index_sequence<arity>;
    using RD = decltype(detail::call<Real, GlslType<P>::width...>(std::declval<const F&>(), nullptr, Seq{}));
    static_assert(detail::result_width_of<Real, RD>() == GlslType<R>::width,
                  "the reference port's result does not have the width of the declared GLSL result");
  }

  // The parameter list and result type, one name per parameter.
  template <size_t N>
  static FunctionUnderTest declare(FunctionUnderTest f, const char* const (&names)[N]) {
    static_assert(N == arity, "give one name per parameter of the signature");
    const std::array<const char*, arity> types = {GlslType<P>::name...};
    f.params.clear();
    for (size_t i = 0; i < arity; ++i) f.params.push_back({types[i], names[i]});
    f.result = GlslType<R>::name;
    return f;
  }

  template <class F>
  static JudgeFn intervals(F f) {
    check_result<F>();
    return judge_with<GlslType<P>::width...>(f);
  }
  template <class F>
  static JudgeFn interval_lanes(F f) {
    check_result<F>();
    return judge_lanes<GlslType<P>::width...>(f);
  }
  template <class F>
  static JudgeFn strict(F f) {
    check_result<F>();
    return strict_with<GlslType<P>::width...>(f);
  }
  template <class F>
  static PrepareFn prepare_intervals(F f) {
    return prepare_with<GlslType<P>::width...>(f);
  }
  template <class F>
  static PrepareFn prepare_interval_lanes(F f) {
    return prepare_lanes<GlslType<P>::width...>(f);
  }
  template <class F>
  static PrepareFn prepare_strict(F f) {
    return prepare_strict_with<GlslType<P>::width...>(f);
  }
  // A result with one right value: `expected(inputs, out)` writes its floats (harness/judge/exact.h).
  template <class F>
  static JudgeFn exact(F expected) {
    return exact_judge(input_width, GlslType<R>::width, expected);
  }
  template <class F>
  static ValueFn values(F f) {
    check_result<F>();
    return values_of<GlslType<P>::width...>(f);
  }
};

// How reference_function judges: the spec judge on the scalar Interval (by_intervals) or in
// lanes (by_lanes: the same verdicts, several samples at once), and whether the strict judge
// runs (with_strict: lavapipe as written against the float port; left out where the port is
// not the library's written order).
enum JudgeHow : unsigned { by_intervals = 0, by_lanes = 1, with_strict = 2 };

// The common case: a generic reference port `ref` (instantiated for Real, Interval and
// StrictFloat) gives the function its values, spec judge and, with `strict`, strict judge.
template <class Sig, unsigned how = by_intervals, size_t N, class F>
FunctionUnderTest reference_function(const char* const (&names)[N], F ref, FunctionUnderTest f) {
  using S = Signature<Sig>;
  f = S::declare(std::move(f), names);
  if constexpr ((how & by_lanes) != 0) {
    f.judge = S::interval_lanes(ref);
    f.prepare = S::prepare_interval_lanes(ref);
  } else {
    f.judge = S::intervals(ref);
    f.prepare = S::prepare_intervals(ref);
  }
  if constexpr ((how & with_strict) != 0) {
    f.strict = S::strict(ref);
    f.prepare_strict = S::prepare_strict(ref);
  }
  f.values = S::values(ref);
  return f;
}

}  // namespace sc
