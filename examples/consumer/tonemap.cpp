// shaders/common/tonemap.glsl under test: the renderer's own function, declared as this
// project's suite declares the library's (suite/brdf.cpp), beside its C++ port.
//
// The port is written once over the scalar type T and instantiated by the harness for long
// double (the reference value) and the Interval scalar (the set of results the Vulkan precision
// rules allow: dot as a sum of products in any order, fused or not, then the 2.5-ulp division).
// The judge evaluates those sets several samples at once (IntervalLanes: its built-ins are
// those of the BRDF, dot and division among them), with the scalar's results bit for bit, on
// the widest vectors the CPU running the tool has: this file compiled for x86-64-v2 still gets
// AVX2 and AVX-512 code for its port, chosen at run time.
// with_strict adds the strict judge (lavapipe, under SignedZeroInfNanPreserve, against the
// float port in the shader's written order). The built-ins are sc::math's, named with their
// namespace: glm's own dot, which argument-dependent lookup also finds, takes only
// floating-point types. The constants are the shader's float literals, as GLSL reads them.
#include <glm/glm.hpp>

#include "harness/registry/declare.h"
#include "reference/numerics/math.h"

namespace consumer {

template <class T> using vec3 = glm::vec<3, T, glm::defaultp>;

template <class T>
T luminance(vec3<T> rgb) {
  return sc::math::dot(rgb, vec3<T>(T(0.2126f), T(0.7152f), T(0.0722f)));
}

template <class T>
vec3<T> reinhard_luma(vec3<T> rgb) {
  return rgb / (T(1) + luminance(rgb));
}

}  // namespace consumer

namespace {

using namespace sc;

constexpr auto reinhard = [](auto rgb) { return consumer::reinhard_luma(rgb); };

// HDR colours: rows of unit_rows (every component meets 0, the denormals, 1 and the ramps
// towards them) at exposures 1, 4, 16 and 64 (powers of two: the scaled rows stay exact).
Domain hdr_colours() {
  const Factor unit = unit_rows(3, 4096, 17);
  Factor hdr{3, {}};
  for (const float exposure : {1.0f, 4.0f, 16.0f, 64.0f})
    for (const float v : unit.values) hdr.values.push_back(v * exposure);
  return Domain({hdr});
}


SC_REGISTER_FUNCTION(declare<glm::vec3(glm::vec3), with_strict>(
    {"rgb"}, reinhard, {
    .function = "reinhard_luma",
    .domain_note = "rgb: 4096 rows of [0, 1]^3 at exposures 1, 4, 16 and 64",
    .domain = hdr_colours,
}));

}  // namespace
