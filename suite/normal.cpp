// glsl/common/normal.glsl under test.
//
// get_shading_normal: N (64 directions: the six axes, Fibonacci-sphere points) x tangent (64:
// zero, 1e-6 long, parallel to N's axes, unit and non-unit directions, w = +1 and -1) x BC5 RG
// texel (64: the corners, the centre, the rim of the disk, a grid) x normal_scale {0, 0.5, 1,
// 2}: 2^20 points. The allowed set follows every operation (Gram-Schmidt dot and subtraction,
// inversesqrt, cross, the BC5 sqrt, the final inversesqrt), losing only the correlation of
// repeated operands, so it is a superset. Where a degenerate-tangent guard may go either way
// (the squared length straddles 1e-8) the value is unconstrained.
// encode: n over [-1, 1]^3 (1024 (x, y) rows x 1024 z values): three correctly rounded
// operations per component (n * 0.5 + 0.5, two roundings, any order), alpha exactly 1.
// decode: [0, 1]^4 including every 10-bit code's value c / 1023 on a grid: 2 operations, then
// normalize as x * inversesqrt(dot(x, x)).
#include <cmath>

#include "harness/registry/declare.h"
#include "reference/common/normal.h"
#include "suite/domains.h"
#include "suite/scenes/bc5_scene.h"
#include "harness/core/warnings.h"

namespace sc {
namespace {

using namespace domains;

Factor normals() {
  Factor f{3, {}};
  for (glm::dvec3 a : {glm::dvec3(1, 0, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0),
                       glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1)})
    f.values.insert(f.values.end(), {float(a.x), float(a.y), float(a.z)});
  for (const auto& p : fibonacci_sphere(58)) f.values.insert(f.values.end(), {float(p.x), float(p.y), float(p.z)});
  return f;
}

SC_GCC12_FALSE_POSITIVES_BEGIN
Factor tangents() {
  Factor f{4, {}};
  f.values.insert(f.values.end(), {0, 0, 0, 1});
  f.values.insert(f.values.end(), {1e-6f, 0, 0, 1});
  f.values.insert(f.values.end(), {0, 0, 0, -1});
  for (glm::dvec3 a : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)})
    for (float w : {1.0f, -1.0f}) f.values.insert(f.values.end(), {float(a.x), float(a.y), float(a.z), w});
  const auto dirs = fibonacci_sphere(55);
  for (size_t i = 0; i < dirs.size(); ++i) {
    const double len = (i % 5 == 0) ? 0.5 : (i % 7 == 0 ? 3.0 : 1.0);  // interpolated tangents are not unit
    f.values.insert(f.values.end(), {float(dirs[i].x * len), float(dirs[i].y * len), float(dirs[i].z * len),
                                     (i % 2) ? -1.0f : 1.0f});
  }
  return f;
}
SC_GCC12_FALSE_POSITIVES_END

Factor bc5_texels() {
  Factor f{2, {}};
  for (float r : {0.0f, 0.5f, 1.0f})
    for (float g : {0.0f, 0.5f, 1.0f}) f.values.insert(f.values.end(), {r, g});
  // The rim of the unit disk (z = 0) and just inside it.
  f.values.insert(f.values.end(), {1.0f, 0.5f, 0.5f, 0.0f, 0.853553f, 0.853553f, 0.99f, 0.5f});
  for (int i = 0; f.rows() < 64; ++i)  // a 7 x 7 grid of 8-bit BC5 endpoint values
    f.values.insert(f.values.end(), {float((i % 7) * 40 + 8) / 255.0f, float((i / 7) * 40 + 8) / 255.0f});
  return f;
}

Factor unorm_values(size_t n) {  // every 10-bit code value c / 1023, then the unit axis
  Factor f{1, {}};
  for (int c = 0; c < 1024 && f.values.size() < n; c += 2) f.values.push_back(float(c) / 1023.0f);
  for (float x : unit_axis(n - f.values.size())) f.values.push_back(x);
  return f;
}


auto shading = [](auto N, auto t, auto rg, auto s) { return ref::get_shading_normal(N, t, rg, s); };
auto encode = [](auto n) { return ref::encode_normal_r10g10b10a2(n); };
auto decode = [](auto e) { return ref::decode_normal_r10g10b10a2(e); };

SC_REGISTER_FUNCTION(declare<glm::vec3(glm::vec3, glm::vec4, glm::vec2, float)>(
    {"N", "tangent", "normal_rg", "normal_scale"}, shading, {
    .function = "get_shading_normal",
    .abs_floor = 1.0,  // unit-vector components / [0, 1] values: absolute error near 0
    .domain_note = "N (64 directions) x tangent (64: zero, tiny, axes, unit and non-unit, w = +-1) x "
                   "normal_rg (64 BC5 texels incl. corners and the disk's rim) x normal_scale {0, 0.5, 1, 2}",
    .domain = [] { return Domain({normals(), tangents(), bc5_texels(), scalar_factor({0.0f, 0.5f, 1.0f, 2.0f})}); },
}));

// get_shading_normal as the forward pass uses it: its RG from a real BC5_UNORM normal map the
// driver decodes (suite/scenes/bc5_scene.h), each decoded texel judged as a conformant decoder
// may return it and the normal against the set over that decode range; the driver's measured
// BC4 palette goes into the row's findings.
// Components [0-2] the normal, [3-4] the decoded RG.
SC_REGISTER_FUNCTION(declare<glm::vec3(float, float)>(
    {"texel_x", "texel_y"}, scene_function(scene::check_bc5_normals), {
    .function = "get_shading_normal",
    .abs_floor = 1.0,
    .includes = {"common/bindings.glsl"},
    .domain_note = "a 32 x 32 BC5_UNORM normal map decoded by the driver (both BC4 modes, a smooth field, extremes, "
                   "random blocks), one frame per texel (N on a spiral, non-unit tangents, w = +-1, scale 0.5 / 1 / 2); "
                   "components [0-2] the normal, [3-4] the decoded RG, judged as a conformant decoder may return it",
    .id = "get_shading_normal_bc5_texture",
    .defines = {{"HIMALAYA_BINDLESS_CAPACITY", "1"}},
}));

SC_REGISTER_FUNCTION(declare<glm::vec4(glm::vec3), by_intervals>(
    {"n"}, encode, {
    .function = "encode_normal_r10g10b10a2",
    .domain_note = "n: 1024 (x, y) rows of [-1, 1] x 1024 z values of [-1, 1]",
    .domain = [] { return Domain({rows_of(signed_axis(1024), 2, 5), signed_axis(1024)}); },
}));

SC_REGISTER_FUNCTION(declare<glm::vec3(glm::vec4)>(
    {"encoded"}, decode, {
    .function = "decode_normal_r10g10b10a2",
    .abs_floor = 1.0,  // unit-vector components / [0, 1] values: absolute error near 0
    .domain_note = "encoded: 1024 (x, y) rows x 1024 (z, w) rows; 10-bit code values c / 1023 and [0, 1]",
    .domain = [] { return Domain({rows_of(unorm_values(1024), 2, 9), rows_of(unorm_values(1024), 2, 13)}); },
}));

}  // namespace
}  // namespace sc
