// Port of glsl/common/transform.glsl, templated on the scalar.
#pragma once

#include <glm/glm.hpp>

#include "reference/numerics/math.h"

namespace sc::ref {

template <class T>
glm::vec<3, T, glm::defaultp> rotate_y(glm::vec<3, T, glm::defaultp> d, T s, T c) {
  return {c * d.x + s * d.z, d.y, c * d.z - s * d.x};
}

}  // namespace sc::ref
