// The judge of interpolate_hit's 17 HitAttributes scalars, shared by the lavapipe compute
// kernel (suite/pt_common.cpp) and the closest-hit shader of tests/test_raytracing.cpp.
#pragma once

#include <cstdint>
#include <span>

#include "harness/judge/judge.h"
#include "reference/rt/pt_common.h"

namespace sc {

// interpolate_hit(triangle `primitive` of (vertices, indices), bary) on the GPU, `gpu` its
// HitAttributes scalars in ref::HitAttributes' order, into `into`: the long-double port for
// the reference value, the interval port for the allowed set (precision.md's + - *,
// inversesqrt in normalize, cross as differences of products, in every evaluation order).
// Each value carries the inputs (geometry, primitive, bary.x, bary.y).
void judge_interpolate_hit(Judgement& into, uint64_t sample, std::span<const ref::PtVertex> vertices,
                           std::span<const uint32_t> indices, uint32_t geometry, int primitive, glm::vec2 bary,
                           const float* gpu);

}  // namespace sc
