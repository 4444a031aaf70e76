// The derived reference in a run (issue 27): the GPU's values of a dispatched kernel, and the
// port's exact values, held against the allowed sets derived from the kernel's own SPIR-V
// (harness/derive/derive.h). No Vulkan: the runner hands it the inputs and outputs it read back.
#pragma once

#include <cstdint>

#include "harness/derive/derive.h"
#include "harness/registry/registry.h"
#include "harness/registry/result.h"

namespace sc {

// Samples of a function a run derives by default. A kernel whose control flow differs per
// sample is still walked at 3-4 us a sample (a lowered one costs tens of ns): 4096 keep the
// whole suite's derivation under a second on two cores, against a run of 2^20 values.
inline constexpr size_t kDerivedSamples = 4096;

// Judges samples of a run into `into`: in holds n * f.input_width() floats, gpu n *
// f.output_width(). The samples derived are all n up to `most`, else `most` of them spread
// over the run (spread_index, harness/judge/domain.h): a subsample keeps the run's time, the
// spread every region of the domain. With a port (f.values, and with_port), its exact value
// rounded to float is held against each derived set too, and is the reference of the GPU
// value's statistics; without one the reference is the code itself evaluated in double
// (Interval::v). Sets verdict, port and note.
void judge_derived(const derive::Program& program, const FunctionUnderTest& f, const float* in, const float* gpu,
                   uint64_t n, uint64_t most, DerivedJudgement& into, bool with_port = true);

}  // namespace sc
