// How a scene's check records what it finds: into a Judgement of its own, merged into the
// run's (SceneRun::into) when it ends, each value with its allowed set, and what is no single
// value outside a set (a property of several values, or of the reference itself) as a failed
// value named in the findings. The statistics, the verdict of the table and what a test counts
// are that Judgement's; a check keeps no messages of its own.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "harness/judge/judge.h"
#include "harness/registry/registry.h"

namespace sc::scene {

// A check's own Judgement (the abs_floor of the function it checks), merged into the run's
// when the check ends: every check measures the width of its own every kWidthStride-th value.
Judgement check_judgement(const SceneRun& run);
// One value against its allowed set [lo, hi] (rounded outwards to floats) and its reference
// value; returns how far outside the set it lies (infinity for NaN).
double judge_value(Judgement& J, uint64_t sample, int component, const std::vector<float>& inputs, float gpu,
                   double reference, double lo, double hi);
// A failure that is no single value outside its allowed set (a property of several values,
// such as a step between draws, or of the reference itself): counted as a failed value and
// named in the findings (the first Judgement::kKeepWorst of a check).
void fail_property(Judgement& J, const std::string& message);

}  // namespace sc::scene
