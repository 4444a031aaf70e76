// Port of glsl/common/normal.glsl, operation for operation, templated on the scalar (long
// double: the reference value; Interval: what a conformant driver may return). See the GLSL
// file for the conventions (MikkTSpace handedness, glTF normal scale, BC5 z).
#pragma once

#include <glm/glm.hpp>

#include "reference/numerics/branch.h"
#include "reference/numerics/math.h"

namespace sc::ref {

template <int N, class T> using vecn = glm::vec<N, T, glm::defaultp>;

inline constexpr float NORMAL_TANGENT_EPSILON2 = 1e-8f;

template <class T>
vecn<3, T> get_shading_normal(vecn<3, T> N, vecn<4, T> tangent, vecn<2, T> normal_rg, T normal_scale) {
  const vecn<3, T> tx(tangent.x, tangent.y, tangent.z);
  const vecn<3, T> t = tx - N * math::dot(N, tx);
  const T t2 = math::dot(t, t);
  switch (less_than(t2, NORMAL_TANGENT_EPSILON2)) {
    case Branch::yes: return decided(N, t2);
    case Branch::either: return undecided_vec<3, T>();
    case Branch::no: break;
  }
  const vecn<3, T> T_ = t * math::inversesqrt(t2);
  const vecn<3, T> B = math::cross(N, T_) * tangent.w;

  vecn<2, T> xy = normal_rg * T(2) - vecn<2, T>(T(1));
  const T z = math::sqrt(math::max(T(1) - math::dot(xy, xy), T(0)));
  xy = xy * normal_scale;

  const vecn<3, T> n = T_ * xy.x + B * xy.y + N * z;
  const T n2 = math::dot(n, n);
  switch (less_than(n2, NORMAL_TANGENT_EPSILON2)) {
    case Branch::yes: return decided(N, n2);
    case Branch::either: return undecided_vec<3, T>();
    case Branch::no: break;
  }
  return n * math::inversesqrt(n2);
}

template <class T>
vecn<4, T> encode_normal_r10g10b10a2(vecn<3, T> n) {
  const vecn<3, T> e = n * T(0.5) + vecn<3, T>(T(0.5));
  return vecn<4, T>(e.x, e.y, e.z, T(1));
}

template <class T>
vecn<3, T> decode_normal_r10g10b10a2(vecn<4, T> encoded) {
  const vecn<3, T> e(encoded.x, encoded.y, encoded.z);
  return math::normalize(e * T(2) - vecn<3, T>(T(1)));
}

}  // namespace sc::ref
