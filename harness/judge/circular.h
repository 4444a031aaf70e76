// The judge of a value on a circle: a fraction whose wrap-around is the same value
// (interleaved_gradient_noise's fract(...), where 0.9999 and 0.0001 are neighbours). A value
// is judged by its distance along the circle from the allowed arcs, not on the real line.
#pragma once

#include <cstdint>
#include <span>

#include "harness/judge/judge.h"
#include "reference/numerics/interval.h"

namespace sc {

// One value: the GPU value g of sample `sample` (inputs x, `width` floats), the reference r,
// the arcs the rules allow (each an Interval of the unwrapped value; one of width >= 0.5 or
// NaN allows anything). Recorded in `J` relative to r, moved to 1.5 so that the distance in
// ULP is measured where floats are evenly spaced.
void judge_circular(uint64_t sample, const float* x, int width, float g, double r,
                    std::span<const Interval> arcs, bool measure_width, Judgement& J);

}  // namespace sc
