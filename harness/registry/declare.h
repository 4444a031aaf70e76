// A function under test declared once, in one form: its GLSL signature written as the GLM
// types of C++ (`float(float, glm::vec3)`), one name per parameter, what judges it, and the
// rest of the declaration:
//
//   SC_REGISTER_FUNCTION(declare<float(float, float), with_strict>(
//       {"NdotH", "roughness"}, d_ggx, {.function = "D_GGX", .domain = ...}));
//
// What judges it is one of
//   - a reference port (a generic lambda), read three ways: the value reader (the reference
//     of one sample), the spec judge (interval arithmetic, in lanes unless `by_intervals`) and,
//     with `with_strict`, the strict judge;
//   - judged_by(judge, port): a judge of its own (the noise's circular one), the values and
//     the strict judge from the port;
//   - exactly(expected): one right value per sample (integer maths), its values the same floats;
//   - scene_function(fn[, ahead]), contract_row(fn) and contract_check(fn): a scene function or
//     a contract row (SceneRun; SceneCheck for a row that needs no device), whose signature
//     names what each recorded value carries.
// The parameter list and result type follow from the signature, and so do the widths of the
// judges' template arguments (1 for float, 3 for vec3), so they cannot disagree with `params`;
// the number of names and the width of the port's result are checked against it at compile
// time. No library file is written: the file of a declaration is the one the library at hand
// defines it in (place(), harness/registry/placement.h), for a run, `list`, `--filter` by
// file, `affected` and the ctest cases of a library file alike.
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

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

// A GLSL struct result of a scene function, e.g. GlslStruct<"HitAttributes", 17>: its name and
// the number of floats each recorded value has.
template <size_t N>
struct GlslName {
  char text[N];
  constexpr GlslName(const char (&s)[N]) { std::copy_n(s, N, text); }  // NOLINT: a literal converts
};
template <GlslName name, int components>
struct GlslStruct {};
template <GlslName glsl_name, int components>
struct GlslType<GlslStruct<glsl_name, components>> {
  static constexpr int width = components;
  static constexpr const char* name = glsl_name.text;
};

template <class Sig>
struct Signature;

template <class R, class... P>
struct Signature<R(P...)> {
  using Result = R;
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

// How a reference port judges: the spec judge in lanes (the default: the verdicts of the scalar
// Interval, several samples at once) or on the scalar Interval (by_intervals: a port that does
// not compile for IntervalLanes), and whether the strict judge runs (with_strict: lavapipe as
// written against the float port; left out where the port is not the library's written order).
enum JudgeHow : unsigned { by_lanes = 0, by_intervals = 1, with_strict = 2 };

// The kinds of judge besides a reference port (see the top of this file).
template <class F>
struct JudgedBy {
  JudgeFn judge;
  F port;
};
template <class F>
JudgedBy<F> judged_by(JudgeFn judge, F port) {
  return {std::move(judge), std::move(port)};
}
template <class F>
struct Exactly {
  F expected;  // expected(inputs, out) writes the result's floats
};
template <class F>
Exactly<F> exactly(F expected) {
  return {std::move(expected)};
}
// `ahead`: the scene's work that a run may do ahead of it (WorkAhead), or none.
inline SceneKernels scene_function(SceneFn run, WorkAhead ahead = {}) { return {std::move(run), std::move(ahead)}; }
inline ContractRow contract_row(SceneFn run) { return {std::move(run), {}}; }
// A contract row that needs no device.
inline ContractRow contract_check(CheckFn check) { return {{}, std::move(check)}; }

// The rest of a declaration, as a suite file writes it (designated: `{.function = "D_GGX",
// .domain = ...}`): the fields of FunctionUnderTest and, for a generated kernel, those of
// GeneratedKernel that are written rather than made from the port. A scene function or a
// contract row leaves call, preamble, domain and bound empty.
struct Declaration {
  std::string function;
  double abs_floor = 0;
  std::vector<std::string> includes;
  std::string call;
  std::string preamble;
  std::string domain_note;
  std::function<Domain()> domain;
  std::function<std::vector<BoundData>()> bound;
  std::string id;
  std::vector<std::pair<std::string, std::string>> defines;
  bool circular = false;
};

namespace detail {
template <class T>
struct IsJudgedBy : std::false_type {};
template <class F>
struct IsJudgedBy<JudgedBy<F>> : std::true_type {};
template <class T>
struct IsExactly : std::false_type {};
template <class F>
struct IsExactly<Exactly<F>> : std::true_type {};
}  // namespace detail

// The one form. `file` stays empty: placement fills it.
template <class Sig, unsigned how = by_lanes, size_t N, class Judged>
FunctionUnderTest declare(const char* const (&names)[N], Judged judged, Declaration d) {
  using S = Signature<Sig>;
  FunctionUnderTest f{.function = std::move(d.function),
                      .abs_floor = d.abs_floor,
                      .includes = std::move(d.includes),
                      .domain_note = std::move(d.domain_note),
                      .id = std::move(d.id),
                      .defines = std::move(d.defines),
                      .circular = d.circular};
  f = S::declare(std::move(f), names);
  constexpr bool scene = std::is_same_v<Judged, SceneKernels> || std::is_same_v<Judged, ContractRow>;
  constexpr bool port = !detail::IsJudgedBy<Judged>::value && !detail::IsExactly<Judged>::value && !scene;
  static_assert(port || detail::IsJudgedBy<Judged>::value || how == by_lanes,
                "by_intervals and with_strict choose how a reference port judges");
  if constexpr (scene) {
    if (!d.call.empty() || !d.preamble.empty() || d.domain || d.bound)
      throw std::logic_error(f.name() + ": a scene function or contract row makes its own kernels: no call, "
                             "preamble, domain or bound data");
    f.kind = std::move(judged);
    return f;
  } else {
    GeneratedKernel k{.call = std::move(d.call),
                      .preamble = std::move(d.preamble),
                      .domain = std::move(d.domain),
                      .bound = std::move(d.bound)};
    if constexpr (detail::IsExactly<Judged>::value) {
      k.judge = S::exact(judged.expected);
      k.values = [expected = judged.expected](const float* in, Real* out) {
        float e[GlslType<typename S::Result>::width];
        expected(in, e);
        for (int c = 0; c < GlslType<typename S::Result>::width; ++c) out[c] = Real(e[c]);
      };
    } else if constexpr (detail::IsJudgedBy<Judged>::value) {
      static_assert((how & by_intervals) == 0, "a judge of its own is neither in lanes nor on intervals");
      k.judge = std::move(judged.judge);
      if constexpr ((how & with_strict) != 0) k.strict = S::strict(judged.port);
      k.values = S::values(judged.port);
    } else {
      if constexpr ((how & by_intervals) != 0) {
        k.judge = S::intervals(judged);
        k.prepare = S::prepare_intervals(judged);
      } else {
        k.judge = S::interval_lanes(judged);
        k.prepare = S::prepare_interval_lanes(judged);
      }
      if constexpr ((how & with_strict) != 0) {
        k.strict = S::strict(judged);
        k.prepare_strict = S::prepare_strict(judged);
      }
      k.values = S::values(judged);
    }
    f.kind = std::move(k);
    return f;
  }
}

// Registers every declaration of a table (cameras, cascade counts) at static initialisation.
inline bool register_all(std::vector<FunctionUnderTest> fs) {
  for (auto& f : fs) Registry::global().add(std::move(f));
  return true;
}

}  // namespace sc

#define SC_REGISTER_FUNCTIONS(...) \
  static const bool SC_CONCAT(sc_registered_all_, __LINE__) [[maybe_unused]] = ::sc::register_all(__VA_ARGS__)
