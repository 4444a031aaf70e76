// Port of glsl/common/noise.glsl (Jimenez 2014 interleaved gradient noise), templated on the
// scalar. The constants are the floats nearest the GLSL literals, which is what the driver
// sees.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "reference/numerics/math.h"

namespace sc::ref {

inline constexpr float IGN_SCALE = 52.9829189f;
inline constexpr float IGN_DIR_X = 0.06711056f, IGN_DIR_Y = 0.00583715f;
inline constexpr float IGN_FRAME_STEP = 5.588238f;

template <class T>
T interleaved_gradient_noise(glm::vec<2, T, glm::defaultp> p) {
  const glm::vec<2, T, glm::defaultp> dir{T(IGN_DIR_X), T(IGN_DIR_Y)};
  return math::fract(T(IGN_SCALE) * math::fract(math::dot(p, dir)));
}

template <class T>
T interleaved_gradient_noise(glm::vec<2, T, glm::defaultp> p, uint32_t frame) {
  const T shift = T(float(frame)) * T(IGN_FRAME_STEP);
  p = glm::vec<2, T, glm::defaultp>(p.x + shift, p.y + shift);
  return interleaved_gradient_noise(p);
}

// The allowed set of the noise on the circle [0, 1) (the value wraps at 1): the outer fract's
// pieces for each piece of the inner fract (math::fract_pieces), kept apart rather than
// merged into a hull, so that an input whose inner fract may land either side of an integer
// keeps two narrow arcs instead of the whole circle.
// At most two inner pieces, each giving at most two outer ones: four arcs, kept in place (the
// judge asks for them for nearly every sample: a std::vector each was ~3 % of its time in malloc and free).
struct NoiseArcs {
  Interval arc[4];
  int count = 0;
  const Interval* begin() const { return arc; }
  const Interval* end() const { return arc + count; }
};
inline NoiseArcs interleaved_gradient_noise_arcs(const glm::vec<2, Interval, glm::defaultp>& p) {
  const glm::vec<2, Interval, glm::defaultp> dir{Interval(IGN_DIR_X), Interval(IGN_DIR_Y)};
  const math::FractPieces inner = math::fract_pieces(math::dot(p, dir));
  NoiseArcs arcs;
  for (int i = 0; i < inner.count; ++i) {
    const math::FractPieces outer = math::fract_pieces(Interval(IGN_SCALE) * inner.piece[i]);
    for (int k = 0; k < outer.count; ++k) arcs.arc[arcs.count++] = outer.piece[k];
  }
  return arcs;
}
inline NoiseArcs interleaved_gradient_noise_arcs(const glm::vec<2, Interval, glm::defaultp>& p, uint32_t frame) {
  const Interval shift = Interval(float(frame)) * Interval(IGN_FRAME_STEP);
  return interleaved_gradient_noise_arcs(glm::vec<2, Interval, glm::defaultp>(p.x + shift, p.y + shift));
}

}  // namespace sc::ref
