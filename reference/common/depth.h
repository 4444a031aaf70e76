// Port of glsl/common/depth.glsl, and the Reverse-Z projections it is tested with.
#pragma once

#include <glm/glm.hpp>

#include <cmath>
#include <cstring>

#include "reference/numerics/math.h"
#include "reference/common/bindings.h"

namespace sc::ref {

// linearize_depth with the two projection elements it reads from GlobalUBO (float values of
// the uploaded matrix, exact inputs of the formula).
template <class T>
T linearize_depth(T d, T P32, T P22) {
  return P32 / (d + P22);
}

// Reverse-Z perspective projections as a Vulkan renderer builds them on the CPU, in float
// (the values the GPU then reads): right-handed view space looking down -z, clip depth in
// [0, 1] with the near plane at 1. Column-major, P[col][row] as in GLSL and GLM.
inline glm::mat4 reverse_z_perspective(float fovy, float aspect, float n, float f) {
  const float t = std::tan(fovy / 2.0f);
  glm::mat4 P(0.0f);
  P[0][0] = 1.0f / (aspect * t);
  P[1][1] = 1.0f / t;
  P[2][2] = n / (f - n);
  P[2][3] = -1.0f;
  P[3][2] = n * f / (f - n);
  return P;
}
// The limit f -> infinity: P[2][2] = 0, P[3][2] = n.
inline glm::mat4 reverse_z_infinite_perspective(float fovy, float aspect, float n) {
  const float t = std::tan(fovy / 2.0f);
  glm::mat4 P(0.0f);
  P[0][0] = 1.0f / (aspect * t);
  P[1][1] = 1.0f / t;
  P[2][3] = -1.0f;
  P[3][2] = n;
  return P;
}

// A GlobalUBO for a camera with projection P: the matrices that depend on it consistently
// (inv_projection), the rest zero.
inline GlobalUniformData global_with_projection(const glm::mat4& P) {
  GlobalUniformData g;
  std::memset(static_cast<void*>(&g), 0, sizeof g);
  g.view = glm::mat4(1.0f);
  g.inv_view = glm::mat4(1.0f);
  g.projection = P;
  g.view_projection = P;
  g.inv_projection = glm::inverse(P);
  g.inv_view_projection = g.inv_projection;
  g.prev_view_projection = P;
  return g;
}

}  // namespace sc::ref
