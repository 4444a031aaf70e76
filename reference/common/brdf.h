// Port of glsl/common/brdf.glsl, operation for operation, templated on the scalar:
// double (the value a GPU is measured against), float (the GPU as written), Interval (what a
// conformant driver may return). See the GLSL file for the papers behind each formula.
#pragma once

#include <glm/glm.hpp>

#include "reference/common/constants.h"
#include "reference/numerics/math.h"

namespace sc::ref {

template <class T> using vec3 = glm::vec<3, T, glm::defaultp>;

template <class T>
T D_GGX(T NdotH, T roughness) {
  const T a = roughness * roughness;
  const T a2 = a * a;
  const T d = NdotH * NdotH * (a2 - T(1)) + T(1);
  return a2 / (T(PI) * d * d);
}

template <class T>
T V_SmithGGX(T NdotV, T NdotL, T roughness) {
  using namespace sc::math;
  const T a = roughness * roughness;
  const T a2 = a * a;
  const T ggxV = NdotL * sqrt(NdotV * NdotV * (T(1) - a2) + a2);
  const T ggxL = NdotV * sqrt(NdotL * NdotL * (T(1) - a2) + a2);
  return T(0.5) / max(ggxV + ggxL, T(EPSILON));
}

template <class T>
vec3<T> F_Schlick(T VdotH, vec3<T> F0) {
  using namespace sc::math;
  const T p = pow(T(1) - VdotH, T(5));
  return F0 + (vec3<T>(T(1)) - F0) * p;
}

template <class T>
vec3<T> Fd_Lambert(vec3<T> diffuse_color) {
  return diffuse_color * T(INV_PI);
}

}  // namespace sc::ref
