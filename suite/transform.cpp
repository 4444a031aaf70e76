// glsl/common/transform.glsl under test.
//
// rotate_y: d over [-1, 1]^3 (1024 rows, each component a shuffle of the signed unit axis) x
// 1024 yaws (the sine and cosine of 1020 angles over [-pi, pi], rounded to float as the CPU
// hands them over, plus the four exact quarter turns). Each output is a sum of two products:
// three correctly rounded operations in any order (gamma_2 over |c d.x| + |s d.z|, then the
// last rounding); d.y passes through exactly.
#include <cmath>

#include "harness/registry/declare.h"
#include "reference/common/transform.h"
#include "suite/domains.h"

namespace sc {
namespace {

Factor yaws() {
  Factor f{2, {}};
  f.values = {0, 1, 1, 0, 0, -1, -1, 0};  // yaw 0, pi/2, pi, -pi/2: (s, c) exact
  for (int i = 0; f.rows() < 1024; ++i) {
    const double a = -M_PI + 2 * M_PI * (i + 0.5) / 1020;
    f.values.insert(f.values.end(), {float(std::sin(a)), float(std::cos(a))});
  }
  return f;
}


auto rotate = [](auto d, auto s, auto c) { return ref::rotate_y(d, s, c); };

SC_REGISTER_FUNCTION(declare<glm::vec3(glm::vec3, float, float), by_intervals | with_strict>(
    {"d", "s", "c"}, rotate, {
    .function = "rotate_y",
    .abs_floor = 1.0,  // unit-vector components / [0, 1] values: absolute error near 0
    .domain_note = "d: 1024 rows of [-1, 1]^3 x (s, c): sine and cosine of 1020 angles over [-pi, pi] "
                   "and the four exact quarter turns",
    .domain = [] { return Domain({domains::rows_of(domains::signed_axis(1024), 3, 17), yaws()}); },
}));

}  // namespace
}  // namespace sc
