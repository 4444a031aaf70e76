// glsl/common/brdf.glsl under test.
//
// Every function runs over a dense grid of at least 2^20 points of its whole domain: the
// unit_axis of each argument puts a quarter of its points on a geometric ramp towards 0
// (roughness -> 0), a quarter towards 1 (NdotH -> 1, the ill-conditioned corner of D_GGX),
// and the special values 0, 2^-149, 2^-126, 2^-24, 0.5, 1 - 2^-24 and 1 at both edges.
//
// The allowed error of each value is not one number per function: it is the set the Vulkan
// precision rules allow for this input and this formula (reference/numerics/interval.h), evaluated
// per sample. For the BRDF that is:
//   D_GGX:      d = NdotH^2 (a2 - 1) + 1 is one polynomial of three monomials,
//               NdotH^2 r^4 (6 leaves), -NdotH^2 (3, with the constant) and 1: in any order,
//               fused or distributed (lavapipe's lerp), each passes through at most
//               (leaves - 1) + 2 roundings, so d is within (7 NdotH^2 r^4 + 4 NdotH^2 + 2) u of
//               exact (the last rounding to the float line included); PI * d continues the
//               segment (PI may be distributed over d), times d (a second, independent
//               evaluation), and the 2.5-ulp division.
//               Near NdotH = 1 with small roughness d ~ a2 is a difference of terms near 1,
//               so the allowed set is wide there by nature (hundreds of ULP at roughness 0.5,
//               unconstrained below roughness ~0.03 where d may round to 0).
//   V_SmithGGX: per sqrt argument NdotV^2 (1 - a2) + a2, monomials through at most 7, 4 and
//               5 roundings (NdotV^2 r^4 of 6 leaves, NdotV^2 of 3, r^4 of 4, T = 3), the
//               sqrt as 1/inversesqrt (2 + 2.5 ulp), a product, the sum, the exact max with
//               EPSILON, the 2.5-ulp division. Well conditioned: all terms are >= 0.
//   F_Schlick:  pow(1 - VdotH, 5) as exp2(5 * log2(x)): log2's 2^-21 absolute error inside
//               [0.5, 2] (3 ulp outside), times 5, exp2's 3 + 2|5 log2 x| ulp; then
//               F0 + (1 - F0) p, 3 operations over non-negative terms.
//   Fd_Lambert: one correctly rounded product: the nearest float either side.
// The intervals are evaluated several samples at once (judge_lanes, reference/
// interval_lanes.h), with the scalar Interval's results bit for bit.
#include "harness/registry/declare.h"
#include "reference/common/brdf.h"

namespace sc {
namespace {

// The reference of each function, once: instantiated for long double (the value), Interval
// and IntervalLanes (the spec judge) and StrictFloat (the strict judge).

constexpr auto d_ggx = [](auto NdotH, auto r) { return ref::D_GGX(NdotH, r); };
constexpr auto v_smith = [](auto v, auto l, auto r) { return ref::V_SmithGGX(v, l, r); };
constexpr auto f_schlick = [](auto v, auto F0) { return ref::F_Schlick(v, F0); };
constexpr auto fd_lambert = [](auto c) { return ref::Fd_Lambert(c); };

SC_REGISTER_FUNCTION(declare<float(float, float), with_strict>(
    {"NdotH", "roughness"}, d_ggx, {
    .function = "D_GGX",
    .domain_note = "NdotH x roughness, 1024 x 1024 points of [0, 1] each",
    .domain = [] { return Domain({scalar_factor(unit_axis(1024)), scalar_factor(unit_axis(1024))}); },
}));

SC_REGISTER_FUNCTION(declare<float(float, float, float), with_strict>(
    {"NdotV", "NdotL", "roughness"}, v_smith, {
    .function = "V_SmithGGX",
    .domain_note = "NdotV x NdotL x roughness, 128 x 128 x 64 points of [0, 1]",
    .domain = [] {
      return Domain({scalar_factor(unit_axis(128)), scalar_factor(unit_axis(128)),
                     scalar_factor(unit_axis(64))});
    },
}));

SC_REGISTER_FUNCTION(declare<glm::vec3(float, glm::vec3), with_strict>(
    {"VdotH", "F0"}, f_schlick, {
    .function = "F_Schlick",
    .domain_note = "VdotH (1024 points of [0, 1]) x F0 (1024 rows, each channel a shuffle of [0, 1])",
    .domain = [] { return Domain({scalar_factor(unit_axis(1024)), unit_rows(3, 1024, 7)}); },
}));

SC_REGISTER_FUNCTION(declare<glm::vec3(glm::vec3), with_strict>(
    {"diffuse_color"}, fd_lambert, {
    .function = "Fd_Lambert",
    .domain_note = "diffuse_color: 1024 (x, y) rows x 1024 z values of [0, 1]",
    .domain = [] { return Domain({unit_rows(2, 1024, 11), scalar_factor(unit_axis(1024))}); },
}));

}  // namespace
}  // namespace sc
