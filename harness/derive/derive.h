// The derived reference (issue 27, first slice): the allowed set of each output value computed
// from the SPIR-V of a function's generated compute kernel, with no hand-written port.
//
// The module the kernel dispatches is inlined into its entry point and put in SSA form by
// SPIRV-Tools passes that keep float semantics (no folding, no value numbering that could
// merge two evaluations a driver may round differently). What is left is read ONCE into a
// Program: blocks of decoded instructions over numbered registers. Program::evaluate then runs
// it per sample on the Interval scalar (reference/numerics/interval.h) under
// ../shared/docs/precision.md (and, where the control flow is the same for every sample, a
// lowering of that walk to register operations runs instead, also on IntervalLanes):
//   - +, -, * extend the open polynomial segment of the Interval type, which covers every
//     re-association, commutation, distribution and fusion (a*b + c) of the segment; an
//     instruction decorated NoContraction (GLSL `precise`) closes its operands before and its
//     result after, so it is rounded on its own;
//   - division, the GLSL.std.450 built-ins and dot take the Interval built-ins' rules;
//   - integer, bit and boolean operations are exact (on concrete values: an integer is never
//     a set here);
//   - a comparison of intervals is true, false or undecided; a conditional branch or OpSelect
//     that the intervals decide is taken, an undecided one is evaluated both ways and the two
//     states are joined (the hull of every value) at the selection's merge block.
// The invocation is sample 0 of a dispatch of one sample: gl_GlobalInvocationID = 0, the
// push constants' base 0 and count 1, the input buffer holds the sample's floats, and the
// stores into the output buffer are the result.
//
// Matrices are composites of their columns; their products take the dot rule per component.
// Reads of the library's own uniform and storage buffers (GlobalUBO, the light and material
// arrays) come from the bytes the harness uploads there (UploadedBuffer), laid out by the
// module's Offset, ArrayStride, MatrixStride and RowMajor/ColMajor decorations: each float
// read is the one float the buffer holds, each integer its bits.
//
// A loop runs iteration by iteration while its condition is decided, up to a cap
// (kLoopIterationCap in derive.cpp); an undecided loop condition or break, or more iterations,
// make that sample not derivable. Early returns are merged into one exit (SPIRV-Tools'
// merge-return) so that every function inlines.
//
// Anything not modelled (texture and image operations, derivatives, ray queries, a buffer
// with no uploaded data, a built-in without an interval rule)
// makes the program "not derivable: <what> in <function> (<file>:<line>)". The compile keeps
// no OpLine debug information, so the place is the library function the instruction was in
// before inlining, and where the library defines it. Never a silent wrong set.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "harness/compile/kernel_source.h"
#include "reference/numerics/interval.h"

namespace sc {

class LibraryIndex;

namespace derive {

struct ProgramData;  // the decoded instructions (derive.cpp)

// The contents of one buffer that the library declares and the harness fills before the
// dispatch (FunctionUnderTest::bound: GlobalUBO at set 0, binding 0, ...). `uniform`: a
// uniform buffer (Uniform storage class), else a storage buffer.
struct UploadedBuffer {
  uint32_t set = 0, binding = 0;
  bool uniform = true;
  std::vector<std::byte> bytes;
};

class Program {
 public:
  // spirv: the kernel as Compiler::compile returns it. io: where the kernel binds its inputs
  // and outputs. in_width / out_width: floats per sample read and written. where: the
  // library's index, to place a function in its file (may be null). uploaded: the buffers the
  // harness fills for the function (a read of any other buffer is not derivable).
  Program(const std::vector<uint32_t>& spirv, HarnessBindings io, int in_width, int out_width,
          const LibraryIndex* where = nullptr, std::vector<UploadedBuffer> uploaded = {});
  ~Program();
  Program(Program&&) noexcept;
  Program& operator=(Program&&) noexcept;

  // Empty when the program is derivable, else "not derivable: <what> in <function> (...)".
  const std::string& not_derivable() const { return why_; }
  bool derivable() const { return why_.empty(); }
  int in_width() const { return in_width_; }
  int out_width() const { return out_width_; }
  // The number of instructions the program evaluates per sample (without branches taken).
  size_t instructions() const;

  // The allowed sets of one sample's outputs (out_width of them) from its inputs (in_width
  // floats). nullopt when they were derived, else why this sample is not derivable (a value
  // the rules make a set where the evaluator needs a concrete one, e.g. an integer converted
  // from an interval, or branches that leave by different exits).
  std::optional<std::string> evaluate(const float* in, Interval* out) const;
  // n samples at once (in: n * in_width floats, out: n * out_width sets). why, if not null,
  // gets n strings: empty where the sample was derived, else why not. Returns the number of
  // samples not derivable. A lowered program runs kLanes samples at a time on IntervalLanes.
  size_t evaluate(const float* in, size_t n, Interval* out, std::string* why = nullptr) const;
  // The walk of the decoded instructions, which a lowered program replaces with its register
  // operations (the same sets, bit for bit; kept for the tests that hold them to it).
  std::optional<std::string> evaluate_walked(const float* in, Interval* out) const;
  // Whether the program was lowered once to straight-line register operations (its control
  // flow, indices and integers the same for every sample), and whether those run on
  // IntervalLanes; else why not.
  bool lowered() const;
  bool on_lanes() const;
  const std::string& not_lowered() const;

 private:
  std::unique_ptr<ProgramData> data_;
  std::string why_;
  int in_width_ = 0, out_width_ = 0;
};

// The passes that turn the kernel into what Program reads (exposed for tests and for a reader
// who wants to look at it with spirv-dis).
std::vector<uint32_t> inlined_ssa(const std::vector<uint32_t>& spirv);

}  // namespace derive
}  // namespace sc
