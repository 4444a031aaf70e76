// The derived reference in a run (issue 27): the GPU's values of a dispatched kernel, and the
// port's exact values, held against the allowed sets derived from the kernel's own SPIR-V
// (harness/derive/derive.h). No Vulkan: the runner hands it the inputs and outputs it read back.
#pragma once

#include <cstdint>

#include "harness/derive/derive.h"
#include "harness/registry/registry.h"
#include "harness/registry/result.h"

namespace sc {

// Samples of a function a run derives by default: at the derivation's 3-13 us per sample on
// the BRDF functions, 4096 cost 6-27 ms on two cores, against a run of 2^20 values of
// 0.1-0.2 s (the derivation is not yet compiled over IntervalLanes: issue 27).
inline constexpr size_t kDerivedSamples = 4096;

// The samples derived of a run of n: all of them up to `most`, else one in each of `most` equal
// buckets of the run, at a golden-ratio phase within it (spread_index, harness/judge/domain.h). A subsample keeps the run's time, and the spread keeps every region of the
// domain in it. 0: none.
uint64_t derived_sample_count(uint64_t n, uint64_t most);
uint64_t derived_sample(uint64_t k, uint64_t n, uint64_t count);

// Judges samples of a run into `into`: in holds n * f.input_width() floats, gpu n *
// f.output_width(). With a port (f.values), its exact value rounded to float is held against
// each derived set too, and is the reference of the GPU value's statistics; without one the
// reference is the code itself evaluated in double (Interval::v). Sets verdict, port and note.
void judge_derived(const derive::Program& program, const FunctionUnderTest& f, const float* in, const float* gpu,
                   uint64_t n, uint64_t most, DerivedJudgement& into);

}  // namespace sc
