#include "harness/derive/derive.h"

#include <glslang/SPIRV/GLSL.std.450.h>
#define SPV_ENABLE_UTILITY_CODE  // spv::HasResultAndType
#include <glslang/SPIRV/spirv.hpp>
#include <spirv-tools/optimizer.hpp>

#include <algorithm>
#include <atomic>
#include <array>
#include <bit>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include "harness/compile/library_index.h"
#include "reference/numerics/interval_lanes.h"
#include "harness/core/error.h"
#include "harness/core/warnings.h"

namespace sc::derive {

std::vector<uint32_t> inlined_ssa(const std::vector<uint32_t>& spirv) {
  // Only passes that move values and memory, never arithmetic: one return per function,
  // inlining, dead functions and
  // code, private variables made function-local, structs and vectors in variables split into
  // scalars, loads and stores to SSA values. No constant folding (a driver may fold
  // differently from the rules' "each operation rounded"), no value numbering (two copies of
  // an expression may be rounded differently on a driver, and one register for both would
  // let x * x of them be taken as a square).
  spvtools::Optimizer opt(SPV_ENV_VULKAN_1_2);
  // The passes report through the consumer, and call it unchecked: without one, the inliner's
  // note on a call it leaves alone (a function with an early return inside a loop, for one) is
  // a std::bad_function_call. A call left alone is refused by the Builder as not derivable.
  opt.SetMessageConsumer([](spv_message_level_t, const char*, const spv_position_t&, const char*) {});
  // A function with an early return is not inlined as it is: merge-return gives it one exit
  // (a flag and, where the returns are nested in constructs, a loop run once around its body).
  opt.RegisterPass(spvtools::CreateMergeReturnPass());
  opt.RegisterPass(spvtools::CreateInlineExhaustivePass());
  opt.RegisterPass(spvtools::CreateEliminateDeadFunctionsPass());
  opt.RegisterPass(spvtools::CreatePrivateToLocalPass());
  opt.RegisterPass(spvtools::CreateLocalSingleBlockLoadStoreElimPass());
  opt.RegisterPass(spvtools::CreateLocalSingleStoreElimPass());
  opt.RegisterPass(spvtools::CreateScalarReplacementPass());
  opt.RegisterPass(spvtools::CreateLocalAccessChainConvertPass());
  opt.RegisterPass(spvtools::CreateSSARewritePass());
  opt.RegisterPass(spvtools::CreateAggressiveDCEPass());
  spvtools::OptimizerOptions options;
  options.set_run_validator(false);
  std::vector<uint32_t> out;
  if (!opt.Run(spirv.data(), spirv.size(), &out, options))
    throw Error("derive: SPIRV-Tools' inlining and SSA passes failed on the kernel");
  return out;
}

namespace {

const char* glsl_std_450_name(uint32_t op) {
  static const char* names[] = {
      "Bad", "Round", "RoundEven", "Trunc", "FAbs", "SAbs", "FSign", "SSign", "Floor", "Ceil", "Fract",
      "Radians", "Degrees", "Sin", "Cos", "Tan", "Asin", "Acos", "Atan", "Sinh", "Cosh", "Tanh", "Asinh",
      "Acosh", "Atanh", "Atan2", "Pow", "Exp", "Log", "Exp2", "Log2", "Sqrt", "InverseSqrt",
      "Determinant", "MatrixInverse", "Modf", "ModfStruct", "FMin", "UMin", "SMin", "FMax", "UMax",
      "SMax", "FClamp", "UClamp", "SClamp", "FMix", "IMix", "Step", "SmoothStep", "Fma", "Frexp",
      "FrexpStruct", "Ldexp", "PackSnorm4x8", "PackUnorm4x8", "PackSnorm2x16", "PackUnorm2x16",
      "PackHalf2x16", "PackDouble2x32", "UnpackSnorm2x16", "UnpackUnorm2x16", "UnpackHalf2x16",
      "UnpackSnorm4x8", "UnpackUnorm4x8", "UnpackDouble2x32", "Length", "Distance", "Cross",
      "Normalize", "FaceForward", "Reflect", "Refract", "FindILsb", "FindSMsb", "FindUMsb",
      "InterpolateAtCentroid", "InterpolateAtSample", "InterpolateAtOffset", "NMin", "NMax", "NClamp"};
  return op < sizeof(names) / sizeof(names[0]) ? names[op] : "(unknown)";
}

std::string op_name(uint32_t op) {
  // The names a reader of a "not derivable" line looks for; others by number.
  static const std::map<uint32_t, const char*> names = {
      {spv::OpImageSampleImplicitLod, "OpImageSampleImplicitLod"},
      {spv::OpImageSampleExplicitLod, "OpImageSampleExplicitLod"},
      {spv::OpImageSampleDrefImplicitLod, "OpImageSampleDrefImplicitLod"},
      {spv::OpImageSampleDrefExplicitLod, "OpImageSampleDrefExplicitLod"},
      {spv::OpImageFetch, "OpImageFetch"}, {spv::OpImageGather, "OpImageGather"},
      {spv::OpImageRead, "OpImageRead"}, {spv::OpImageWrite, "OpImageWrite"},
      {spv::OpImageQuerySizeLod, "OpImageQuerySizeLod"}, {spv::OpImageQuerySize, "OpImageQuerySize"},
      {spv::OpSampledImage, "OpSampledImage"}, {spv::OpImage, "OpImage"},
      {spv::OpDPdx, "OpDPdx"}, {spv::OpDPdy, "OpDPdy"}, {spv::OpFwidth, "OpFwidth"},
      {spv::OpDPdxFine, "OpDPdxFine"}, {spv::OpDPdyFine, "OpDPdyFine"},
      {spv::OpDPdxCoarse, "OpDPdxCoarse"}, {spv::OpDPdyCoarse, "OpDPdyCoarse"},
      {spv::OpLoopMerge, "OpLoopMerge (a loop)"}, {spv::OpFunctionCall, "OpFunctionCall"},
      {spv::OpKill, "OpKill"}, {spv::OpUnreachable, "OpUnreachable"},
      {spv::OpMatrixTimesVector, "OpMatrixTimesVector"}, {spv::OpVectorTimesMatrix, "OpVectorTimesMatrix"},
      {spv::OpMatrixTimesMatrix, "OpMatrixTimesMatrix"}, {spv::OpMatrixTimesScalar, "OpMatrixTimesScalar"},
      {spv::OpTranspose, "OpTranspose"}, {spv::OpOuterProduct, "OpOuterProduct"},
      {spv::OpFRem, "OpFRem"}, {spv::OpPtrAccessChain, "OpPtrAccessChain"},
      {spv::OpAtomicIAdd, "OpAtomicIAdd"}, {spv::OpControlBarrier, "OpControlBarrier"},
      {spv::OpRayQueryInitializeKHR, "OpRayQueryInitializeKHR"},
      {spv::OpRayQueryProceedKHR, "OpRayQueryProceedKHR"},
      {spv::OpConvertUToPtr, "OpConvertUToPtr"}, {spv::OpSwitch, "OpSwitch"},
  };
  const auto it = names.find(op);
  return it != names.end() ? it->second : "SPIR-V opcode " + std::to_string(op);
}

std::string literal_string(const uint32_t* w, size_t n) {
  std::string s;
  for (size_t i = 0; i < n; ++i)
    for (int b = 0; b < 4; ++b) {
      const char c = char((w[i] >> (8 * b)) & 0xffu);
      if (c == '\0') return s;
      s += c;
    }
  return s;
}

struct RawInst {
  uint32_t op;
  const uint32_t* w;  // operands (after the opcode word)
  uint32_t n;         // operand count
};

std::vector<RawInst> instructions_of(const std::vector<uint32_t>& words) {
  if (words.size() < 5 || words[0] != 0x07230203u) throw Error("derive: not a SPIR-V module");
  std::vector<RawInst> out;
  for (size_t i = 5; i < words.size();) {
    const uint32_t count = words[i] >> 16, op = words[i] & 0xffffu;
    if (count == 0 || i + count > words.size()) throw Error("derive: malformed SPIR-V at word " + std::to_string(i));
    out.push_back({op, &words[i + 1], count - 1});
    i += count;
  }
  return out;
}

// The key of an unmodelled instruction: its opcode, or 0x10000 + the GLSL.std.450 number, or
// 0x100000 + the id of a variable read or written (the library's buffers keep their ids
// through inlining).
constexpr uint32_t kExtKey = 0x10000;
constexpr uint32_t kVarKey = 0x100000;

// Where each kind of instruction first appears in the module before inlining: the library
// function that holds it (its GLSL name, from glslang's mangled "name(f1;f1;").
SC_GCC12_FALSE_POSITIVES_BEGIN  // "%" + std::to_string (harness/core/warnings.h)
std::map<uint32_t, std::string> first_function_of(const std::vector<uint32_t>& words) {
  std::map<uint32_t, std::string> names, first;
  std::string current;
  for (const RawInst& in : instructions_of(words)) {
    if (in.op == spv::OpName && in.n >= 2) {
      std::string s = literal_string(in.w + 1, in.n - 1);
      names[in.w[0]] = s.substr(0, s.find('('));
    } else if (in.op == spv::OpFunction && in.n >= 2) {
      current = names.count(in.w[1]) ? names[in.w[1]] : "%" + std::to_string(in.w[1]);
    } else if (!current.empty()) {
      const uint32_t key = in.op == spv::OpExtInst && in.n >= 4 ? kExtKey + in.w[3] : in.op;
      first.emplace(key, current);
      if ((in.op == spv::OpAccessChain || in.op == spv::OpInBoundsAccessChain || in.op == spv::OpLoad) && in.n >= 3)
        first.emplace(kVarKey + in.w[2], current);
    }
  }
  return first;
}
SC_GCC12_FALSE_POSITIVES_END

enum class Kind : uint8_t { none, boolean, integer, floating, pointer, composite };
enum Tri : int8_t { kNo = 0, kYes = 1, kMaybe = 2 };

enum class Shape : uint8_t { scalar, vector, matrix, array, runtime_array, structure, other };

struct TypeInfo {
  Kind kind = Kind::none;   // of the components, for scalars and vectors
  uint8_t n = 1;            // vector components
  bool vector = false;
  bool signed_int = false;
  Shape shape = Shape::other;
  std::vector<uint32_t> members;  // composite: member type ids (an array repeats its element)
  uint32_t element = 0;           // array, runtime array, matrix (the column type)
  uint32_t storage = 0, pointee = 0;  // pointer
  // The explicit layout of a type in a buffer (SPIR-V's Offset, ArrayStride, MatrixStride,
  // RowMajor decorations; 0 / false where undecorated).
  uint32_t array_stride = 0;
  std::vector<uint32_t> offsets, matrix_stride;  // structure: per member
  std::vector<uint8_t> row_major;                // structure: per member
};

struct Value {
  Kind kind = Kind::none;
  uint8_t n = 0;
  std::array<Interval, 4> f{};  // zeroed: GCC 12 sees a copy of unset components as uninitialised
  std::array<uint32_t, 4> i{};
  std::array<Tri, 4> b{};
  // pointer: a variable and a chain of concrete indices
  uint32_t var = 0;
  uint8_t depth = 0;
  std::array<uint32_t, 6> chain{};
  std::vector<Value> members;  // composite
};

struct Inst {
  uint32_t op = 0, result = 0, type = 0;
  std::vector<uint32_t> a;  // the operands after result type and result id
  bool precise = false;
};

struct Block {
  uint32_t label = 0;
  std::vector<Inst> phis, body;
  Inst end;           // the terminator
  uint32_t merge = 0;  // OpSelectionMerge's merge block, 0 if none
  uint32_t loop_merge = 0, continue_target = 0;  // OpLoopMerge's, 0 if not a loop header
};

// Iterations of one loop that a sample may run before it is "not derivable". The judge has no
// loop cap of its own (no port loops over data); the library's longest loop is the PCSS PCF's
// 49 taps (shadow.glsl, kPCFSamples), lavapipe ends any loop after 65,535 iterations, and the
// walk costs about a microsecond per iteration, so 1024 keeps every loop of the library and a
// sample's evaluation under a millisecond.
constexpr uint32_t kLoopIterationCap = 1024;
// Blocks one sample may enter in all (nested loops multiply): a guard, not a rule.
constexpr size_t kBlockEntryCap = size_t(1) << 22;

enum class VarRole { function, input_builtin, push, harness_in, harness_out, uploaded, other };

struct Variable {
  VarRole role = VarRole::other;
  uint32_t type = 0;  // pointee
  std::string name;
  uint32_t builtin = UINT32_MAX;
  std::optional<uint32_t> set, binding;
  uint32_t storage = 0;
  size_t buffer = 0;  // uploaded: the index in ProgramData::uploaded
  bool declared = false;

  // "global (set 0, binding 0)" for a reader of a message.
  std::string what() const {
    std::string s = name.empty() ? std::string("a buffer") : name;
    if (set) s += " (set " + std::to_string(*set) + ", binding " + std::to_string(binding.value_or(0)) + ")";
    return s;
  }
};

// Raised inside evaluate: this sample cannot be derived.
struct NotDerivable {
  std::string why;
};

}  // namespace

// The program lowered once to straight-line register operations on floats (issue 27, 6: "not
// a walk of the instruction list for every sample"): where every branch, loop condition,
// index and integer of the kernel is the same for all samples (they depend only on constants,
// the invocation id and the uploaded data), the walk is done once, when the program is read,
// and what is left is the float work of the path it takes, on numbered registers. Each
// operation is the Interval operation Evaluator::exec applies to the same operands (the same
// registers, so that x * x of one register is still a square and a copy is still another
// operand), so a sample's sets are the walk's, bit for bit (tests/harness/test_derive.cpp holds
// them to it). A kernel with float-dependent control flow is not lowered and keeps the walk.
enum class TOp : uint8_t {
  leaf, constant, copy, add, sub, neg, mul, mul_distinct, div, closed,
  sqrt, inversesqrt, max, pow,  // the last operation IntervalLanes has (lanes_ok below)
  min, clamp, abs, floor, ceil, fract, sin, cos, exp2, log2, mix, smoothstep, fmod
};
inline constexpr TOp kLastLaneOp = TOp::pow;

struct TapeOp {
  TOp op;
  uint32_t d, a, b, c;  // registers (leaf: a is the input index; constant: a is the constant's)
};

struct Tape {
  bool valid = false;     // lowered: evaluate runs it instead of the walk
  bool lanes_ok = false;  // every operation has an IntervalLanes form
  uint32_t registers = 0;
  std::vector<TapeOp> ops;
  std::vector<Interval> constants;
  std::vector<uint32_t> out;  // the register of each output
  std::string why_not;        // why it was not lowered (for a reader of instructions())
};

struct ProgramData {
  Tape tape;
  // By id (the module's bound): no map lookups while a sample is walked.
  std::vector<TypeInfo> types;
  std::vector<Variable> vars;
  std::vector<Block> blocks;
  std::vector<uint32_t> block_of;  // label -> index
  std::vector<Value> initial;           // registers with the constants set
  uint32_t bound = 0, glsl_set = 0;
  int in_width = 0, out_width = 0;
  std::vector<UploadedBuffer> uploaded;
  // This program among all made in the process: a thread's kept walk state (Evaluator::
  // fresh_state) is its own program's, never one made later at the same address.
  uint64_t serial = next_serial();

  Value undefined(uint32_t type) const;
  static uint64_t next_serial() {
    static std::atomic<uint64_t> n{0};
    return ++n;
  }
};

namespace {

Interval hull(const Interval& an, const Interval& bn) {
  const Interval a = an.closed(), b = bn.closed();
  Interval r = Interval::range(std::min(a.lo, b.lo), std::max(a.hi, b.hi), a.v);
  r.nan = a.nan || b.nan;
  return r;
}

bool same(const Interval& a, const Interval& b) {
  return std::memcmp(&a, &b, sizeof(Interval)) == 0 ||
         (a.v == b.v && a.lo == b.lo && a.hi == b.hi && a.mag == b.mag && a.gmag == b.gmag && a.pk == b.pk && a.ops == b.ops &&
          a.terms == b.terms && a.nan == b.nan && a.nonneg == b.nonneg);
}

// The join of two values of one register after the two arms of an undecided branch.
Value join(const Value& x, const Value& y) {
  if (x.kind == Kind::none) return y;
  if (y.kind == Kind::none) return x;
  Value r = x;
  switch (x.kind) {
    case Kind::floating:
      for (int c = 0; c < x.n; ++c)
        if (!same(x.f[c], y.f[c])) r.f[c] = hull(x.f[c], y.f[c]);
      break;
    case Kind::boolean:
      for (int c = 0; c < x.n; ++c)
        if (x.b[c] != y.b[c]) r.b[c] = kMaybe;
      break;
    case Kind::integer:
      for (int c = 0; c < x.n; ++c)
        if (x.i[c] != y.i[c])
          throw NotDerivable{"an integer that differs between the two ways of an undecided branch"};
      break;
    case Kind::pointer:
      if (x.var != y.var || x.depth != y.depth || x.chain != y.chain)
        throw NotDerivable{"a pointer that differs between the two ways of an undecided branch"};
      break;
    case Kind::composite:
      for (size_t m = 0; m < x.members.size(); ++m) r.members[m] = join(x.members[m], y.members[m]);
      break;
    case Kind::none: break;
  }
  return r;
}

// A loop the walk is inside: its header, merge and continue blocks and the iteration it is in.
struct ActiveLoop {
  uint32_t header = 0, merge = 0, cont = 0, iteration = 0;
  bool operator==(const ActiveLoop&) const = default;
};

struct State {
  std::vector<Value> reg;                    // SSA values, by id
  std::vector<uint32_t> touched;             // the ids of `reg` set since the sample began
  std::map<uint32_t, Value> mem;             // function variables, by id
  std::vector<Interval> out;                 // the output buffer
  std::vector<bool> written;
  std::vector<ActiveLoop> loops;             // innermost last
};

// What a way that returned leaves: the outputs (and its loops, which join_into checks).
struct Returned {
  std::vector<Interval> out;
  std::vector<bool> written;
  std::vector<ActiveLoop> loops;
};

// The outputs of two ways, and the loops they are in; State and Returned alike.
template <class S>
void join_outputs(S& s, const S& o) {
  for (size_t k = 0; k < s.out.size(); ++k) {
    if (s.written[k] && o.written[k]) s.out[k] = hull(s.out[k], o.out[k]);
    else if (s.written[k] != o.written[k])
      throw NotDerivable{"output " + std::to_string(k) + " is written on one way of an undecided branch only"};
  }
}

// Both ways of a selection stay inside the loops around it (Evaluator::enter refuses a way
// that leaves one), so they reach the merge block in the same iterations.
void same_loops(const std::vector<ActiveLoop>& a, const std::vector<ActiveLoop>& b) {
  if (a != b) throw NotDerivable{"the two ways of an undecided branch in different loop iterations"};
}

void join_into(State& s, const State& o) {
  same_loops(s.loops, o.loops);
  for (size_t k = 0; k < s.reg.size(); ++k) s.reg[k] = join(s.reg[k], o.reg[k]);
  s.touched.insert(s.touched.end(), o.touched.begin(), o.touched.end());
  for (auto& [id, v] : s.mem)
    if (const auto it = o.mem.find(id); it != o.mem.end()) v = join(v, it->second);
  join_outputs(s, o);
}

void join_into(Returned& s, const Returned& o) {
  same_loops(s.loops, o.loops);
  join_outputs(s, o);
}

template <int N>
glm::vec<N, Interval, glm::defaultp> as_glm(const Value& v) {
  glm::vec<N, Interval, glm::defaultp> r;
  for (int c = 0; c < N; ++c) r[c] = v.f[c];
  return r;
}

Interval dot_of(const Value& x, const Value& y) {
  switch (x.n) {
    case 2: return math::dot(as_glm<2>(x), as_glm<2>(y));
    case 3: return math::dot(as_glm<3>(x), as_glm<3>(y));
    case 4: return math::dot(as_glm<4>(x), as_glm<4>(y));
    default: return x.f[0] * y.f[0];
  }
}

// sum_k a(k) * b(k), as math::dot adds its products: one open segment (precise: each operand
// and the sum rounded on their own).
template <class A, class B>
Interval sum_of_products(size_t n, A a, B b, bool precise) {
  auto term = [&](size_t k) { return precise ? a(k).closed() * b(k).closed() : a(k) * b(k); };
  Interval s = term(0);
  for (size_t k = 1; k < n; ++k) s = s + term(k);
  return precise ? s.closed() : s;
}

Tri compare(uint32_t op, const Interval& an, const Interval& bn) {
  const Interval a = an.closed(), b = bn.closed();
  // A set that holds NaN holds anything: no comparison of it is decided.
  if (a.nan || b.nan) return kMaybe;
  const bool lt_all = a.hi < b.lo, ge_all = a.lo >= b.hi;   // a < b everywhere / nowhere
  const bool gt_all = a.lo > b.hi, le_all = a.hi <= b.lo;
  const bool eq_all = a.lo == a.hi && b.lo == b.hi && a.lo == b.lo, ne_all = lt_all || gt_all;
  auto tri = [](bool yes, bool no) { return yes ? kYes : no ? kNo : kMaybe; };
  switch (op) {
    case spv::OpFOrdLessThan: case spv::OpFUnordLessThan: return tri(lt_all, ge_all);
    case spv::OpFOrdGreaterThan: case spv::OpFUnordGreaterThan: return tri(gt_all, le_all);
    case spv::OpFOrdLessThanEqual: case spv::OpFUnordLessThanEqual: return tri(le_all, gt_all);
    case spv::OpFOrdGreaterThanEqual: case spv::OpFUnordGreaterThanEqual: return tri(ge_all, lt_all);
    case spv::OpFOrdEqual: case spv::OpFUnordEqual: return tri(eq_all, ne_all);
    case spv::OpFOrdNotEqual: case spv::OpFUnordNotEqual: return tri(ne_all, eq_all);
  }
  return kMaybe;
}

// An interval that is one float, exactly (no open rounding, no flush-to-zero choice).
std::optional<float> single_float(const Interval& xn) {
  const Interval x = xn.closed();
  if (x.nan || x.lo != x.hi) return std::nullopt;
  return float(x.lo);
}

Interval exact_float(float x) { return Interval(double(x)); }

// step(edge, x): 0 where x < edge, else 1.
Interval select_interval(Tri c, const Interval& yes, const Interval& no) {
  if (c == kYes) return yes;
  if (c == kNo) return no;
  return hull(yes, no);
}

class Evaluator {
 public:
  Evaluator(const ProgramData& p, const float* in) : p_(p), in_(in) {}

  void run_main(std::vector<Interval>& out) {
    State& s = fresh_state();
    std::vector<Returned> finished;
    uint32_t pred = 0;
    run(p_.blocks.front().label, 0, 0, s, pred, finished, false);
    if (finished.empty()) throw NotDerivable{"the kernel never returns"};
    Returned& r = finished.front();
    for (size_t k = 1; k < finished.size(); ++k) join_into(r, finished[k]);
    for (int k = 0; k < p_.out_width; ++k)
      if (!r.written[size_t(k)]) throw NotDerivable{"output " + std::to_string(k) + " is not written"};
    out = r.out;
  }

  // For the lowering (Lowerer): one instruction or a block's phis on a state whose values do
  // not depend on the sample.
  void exec_static(const Inst& in, State& s) { exec(in, s); }

 private:
  // The state a sample's walk starts from: the registers `initial`, no variables, no outputs.
  // A thread keeps the last one it walked of this program and resets only the registers that
  // sample set: copying all of `initial` (one Value of some 300 bytes per id of the module)
  // was most of a walked sample's time (shadow_project: 5.5 us a sample, 16,384 samples).
  State& fresh_state() {
    struct Kept {
      uint64_t program = 0;
      State s;
    };
    thread_local Kept kept;
    State& s = kept.s;
    if (kept.program != p_.serial) {
      s = State{};
      s.reg = p_.initial;
      kept.program = p_.serial;
    } else {
      for (const uint32_t id : s.touched) s.reg[id] = p_.initial[id];
    }
    s.touched.clear();
    s.mem.clear();
    s.loops.clear();
    s.out.assign(size_t(p_.out_width), Interval(0.0));
    s.written.assign(size_t(p_.out_width), false);
    return s;
  }

  const Value& get(const State& s, uint32_t id) const {
    const Value& v = s.reg[id];
    if (v.kind == Kind::none) throw NotDerivable{"%" + std::to_string(id) + " is read before it is set"};
    return v;
  }
  const TypeInfo& type(uint32_t id) const { return p_.types.at(id); }

  void enter_phis(const Block& b, uint32_t pred, State& s) {
    std::vector<std::pair<uint32_t, Value>> set;
    for (const Inst& in : b.phis) {
      bool found = false;
      for (size_t k = 0; k + 1 < in.a.size(); k += 2)
        if (in.a[k + 1] == pred) {
          set.emplace_back(in.result, get(s, in.a[k]));
          found = true;
          break;
        }
      if (!found) throw NotDerivable{"a phi without the edge taken"};
    }
    for (auto& [id, v] : set) {
      s.reg[id] = std::move(v);
      s.touched.push_back(id);
    }
  }

  // Runs from block `label` (entered from `pred`) until the next block would be `stop`
  // (then true, `arrived` the block that branches there) or every way has returned (false,
  // the returned states in `finished`). skip_phis: the phis of `label` are set already.
  // Loop bookkeeping as the walk enters block b: a loop's merge block ends it, its header
  // starts it or begins its next iteration. floor: the loops (outermost first) that enclose an
  // undecided selection whose one way this walk is; reaching one of their merge, continue or
  // header blocks means that way breaks out of the selection (a break or continue), where the
  // two ways cannot be joined at the selection's merge.
  void enter(const Block& b, State& s, size_t floor) {
    for (size_t k = s.loops.size(); k-- > 0;) {
      const ActiveLoop& l = s.loops[k];
      if (l.merge == b.label || l.cont == b.label || l.header == b.label) {
        if (k < floor) throw NotDerivable{"an undecided branch whose one way leaves its loop (a break or continue)"};
        if (l.merge == b.label) s.loops.resize(k);
        break;
      }
    }
    if (b.loop_merge == 0) return;
    if (!s.loops.empty() && s.loops.back().header == b.label) {
      // The back edge: "loops are bounded by the same caps as the judge" (issue 27); the
      // judge has none, kLoopIterationCap says why this one.
      if (++s.loops.back().iteration > kLoopIterationCap)
        throw NotDerivable{"a loop that runs more than " + std::to_string(kLoopIterationCap) + " iterations"};
      return;
    }
    s.loops.push_back({b.label, b.loop_merge, b.continue_target, 1});
  }

  bool run(uint32_t label, uint32_t pred, uint32_t stop, State& s, uint32_t& arrived,
           std::vector<Returned>& finished, bool skip_phis, size_t floor = 0) {
    for (;;) {
      if (++entries_ > kBlockEntryCap)
        throw NotDerivable{"more than " + std::to_string(kBlockEntryCap) + " blocks entered in one sample"};
      const Block& b = p_.blocks[p_.block_of.at(label)];
      if (!skip_phis) {
        enter(b, s, floor);
        enter_phis(b, pred, s);
      }
      skip_phis = false;
      for (const Inst& in : b.body) exec(in, s);
      const Inst& t = b.end;
      uint32_t next = 0;
      if (t.op == spv::OpBranch) {
        next = t.a[0];
      } else if (t.op == spv::OpBranchConditional) {
        const Tri c = get(s, t.a[0]).b[0];
        if (c != kMaybe) {
          next = c == kYes ? t.a[1] : t.a[2];
        } else {
          // A loop's condition (or a break without a selection of its own) that the intervals
          // do not decide: the iterations of the two ways cannot be joined.
          // (enter() has pushed a header's own loop already.)
          if (b.merge == 0 && !s.loops.empty())
            throw NotDerivable{"a loop whose condition is undecided (iteration " +
                               std::to_string(s.loops.back().iteration) + ")"};
          if (b.merge == 0) throw NotDerivable{"an undecided branch outside a selection construct"};
          // Both ways, each to the merge block (or to a return), then joined there.
          State other = s;
          uint32_t p1 = 0, p2 = 0;
          const size_t inside = s.loops.size();
          const bool r1 =
              t.a[1] == b.merge ? (p1 = b.label, true) : run(t.a[1], b.label, b.merge, s, p1, finished, false, inside);
          const bool r2 = t.a[2] == b.merge ? (p2 = b.label, true)
                                            : run(t.a[2], b.label, b.merge, other, p2, finished, false, inside);
          const Block& m = p_.blocks[p_.block_of.at(b.merge)];
          // The merge block is where this walk goes on: its own floor.
          if (r1) {
            enter(m, s, floor);
            enter_phis(m, p1, s);
          }
          if (r2) {
            enter(m, other, floor);
            enter_phis(m, p2, other);
          }
          if (r1 && r2) join_into(s, other);
          else if (r2) s = std::move(other);
          else if (!r1) return false;
          if (b.merge == stop) {
            // The merge block is also the caller's stop: its phis are set, and a later
            // enter_phis would read a predecessor that no longer names one way.
            throw NotDerivable{"nested selections that share a merge block"};
          }
          pred = 0;
          label = b.merge;
          skip_phis = true;
          continue;
        }
      } else if (t.op == spv::OpSwitch) {
        // The selector is an integer, and integers are concrete here: always decided.
        // (merge-return makes one of a single default around a body with early returns.)
        const uint32_t sel = get(s, t.a[0]).i[0];
        next = t.a[1];
        for (size_t k = 2; k + 1 < t.a.size(); k += 2)
          if (t.a[k] == sel) next = t.a[k + 1];
      } else if (t.op == spv::OpReturn) {
        finished.push_back({s.out, s.written, s.loops});
        return false;
      } else {
        throw NotDerivable{op_name(t.op) + " ends a block"};
      }
      if (next == stop && stop != 0) {
        arrived = b.label;
        return true;
      }
      pred = b.label;
      label = next;
    }
  }

  // The value a pointer's chain reaches inside a composite.
  static Value* reach(Value* v, const Value& ptr, int from) {
    for (int d = from; d < ptr.depth; ++d) {
      const uint32_t k = ptr.chain[size_t(d)];
      if (v->kind == Kind::composite) {
        if (k >= v->members.size()) throw NotDerivable{"an index out of range"};
        v = &v->members[k];
      } else {
        return nullptr;  // a vector component: the caller handles the last index
      }
    }
    return v;
  }

  Value load(const Value& ptr, uint32_t result_type) {
    const Variable& var = p_.vars.at(ptr.var);
    switch (var.role) {
      case VarRole::harness_in: {
        // sc_in[k]: the chain is (member 0, element k).
        if (ptr.depth != 2 || ptr.chain[1] >= uint32_t(p_.in_width))
          throw NotDerivable{"a read of the input buffer outside the sample's floats"};
        Value r;
        r.kind = Kind::floating;
        r.n = 1;
        r.f[0] = Interval(double(in_[ptr.chain[1]]));
        return r;
      }
      case VarRole::input_builtin: case VarRole::push: case VarRole::function: {
        const Value* base = var.role == VarRole::function ? nullptr : &builtin_value(ptr.var);
        Value* v;
        Value tmp;
        if (var.role == VarRole::function) {
          auto it = mem_->find(ptr.var);
          if (it == mem_->end()) throw NotDerivable{"a variable read before it is declared"};
          v = &it->second;
        } else {
          tmp = *base;
          v = &tmp;
        }
        Value* at = reach(v, ptr, 0);
        if (at) return *at;
        // A component of a vector: the last index.
        Value* vec = reach(v, [&] { Value q = ptr; q.depth = uint8_t(ptr.depth - 1); return q; }(), 0);
        Value r;
        r.kind = vec->kind;
        r.n = 1;
        const uint32_t k = ptr.chain[size_t(ptr.depth - 1)];
        if (!vec || k >= 4) throw NotDerivable{"a vector component out of range"};
        r.f[0] = vec->f[k];
        r.i[0] = vec->i[k];
        r.b[0] = vec->b[k];
        (void)result_type;
        return r;
      }
      case VarRole::uploaded: return read_uploaded(var, ptr);
      default:
        throw NotDerivable{"a read of " + var.what() + ", which the evaluator does not model yet"};
    }
  }

  // Where a chain of indices lands in a buffer with an explicit layout: a byte offset, the
  // type there, and the strides its components take.
  struct Place {
    size_t offset = 0;
    uint32_t type = 0;
    uint32_t matrix_stride = 0;  // of the struct member that holds the matrix (or arrays of it)
    bool row_major = false;
    uint32_t component_stride = 4;  // a column of a row-major matrix has its rows MatrixStride apart
  };

  // The place of ptr's chain in an uploaded buffer (Vulkan's "Offset and Stride Assignment":
  // Offset of each member, ArrayStride of each array, MatrixStride and RowMajor / ColMajor of
  // each matrix member; the decorations glslang writes from std140 / std430).
  Place place_of(const Variable& var, const Value& ptr, size_t size) const {
    Place pl{.type = var.type};
    for (int d = 0; d < ptr.depth; ++d) {
      const uint32_t k = ptr.chain[size_t(d)];
      const TypeInfo& t = type(pl.type);
      auto out_of_range = [&](size_t count) {
        return NotDerivable{"an index " + std::to_string(int32_t(k)) + " out of range (" + std::to_string(count) +
                            " elements) in a read of " + var.what()};
      };
      switch (t.shape) {
        case Shape::structure:
          if (k >= t.members.size()) throw out_of_range(t.members.size());
          pl.offset += t.offsets[k];
          pl.matrix_stride = t.matrix_stride[k];
          pl.row_major = t.row_major[k] != 0;
          pl.component_stride = 4;
          pl.type = t.members[k];
          break;
        case Shape::array: case Shape::runtime_array: {
          if (t.array_stride == 0) throw NotDerivable{"an array without ArrayStride in " + var.what()};
          // A runtime array holds as many elements as the uploaded bytes do.
          const size_t count =
              t.shape == Shape::array ? t.members.size() : (size > pl.offset ? (size - pl.offset) / t.array_stride : 0);
          if (k >= count) throw out_of_range(count);
          pl.offset += size_t(k) * t.array_stride;
          pl.type = t.element;
          break;
        }
        case Shape::matrix:
          if (k >= t.members.size()) throw out_of_range(t.members.size());
          if (pl.matrix_stride == 0) throw NotDerivable{"a matrix without MatrixStride in " + var.what()};
          pl.offset += pl.row_major ? size_t(k) * 4 : size_t(k) * pl.matrix_stride;
          pl.component_stride = pl.row_major ? pl.matrix_stride : 4;
          pl.type = t.element;
          break;
        case Shape::vector:
          if (k >= t.n) throw out_of_range(t.n);
          pl.offset += size_t(k) * pl.component_stride;
          pl.type = t.element;
          break;
        default:
          throw NotDerivable{"an index into a scalar in a read of " + var.what()};
      }
    }
    return pl;
  }

  uint32_t word_at(const Variable& var, const std::vector<std::byte>& bytes, size_t offset) const {
    if (offset + 4 > bytes.size())
      throw NotDerivable{"a read of " + var.what() + " at byte " + std::to_string(offset) + ", beyond its " +
                         std::to_string(bytes.size()) + " uploaded bytes"};
    uint32_t w;
    std::memcpy(&w, bytes.data() + offset, 4);
    return w;
  }

  // The value of type pl.type at pl, from the uploaded bytes. A float read is the float the
  // buffer holds: exact, except that a denormal one may be read as 0 ("Denormals may be
  // flushed to zero on input", precision.md), which Interval(double) allows.
  Value read_at(const Variable& var, const std::vector<std::byte>& bytes, const Place& pl) const {
    const TypeInfo& t = type(pl.type);
    Value r;
    auto scalar = [&](size_t c, size_t offset) {
      const uint32_t w = word_at(var, bytes, offset);
      if (t.kind == Kind::floating) r.f[c] = Interval(double(std::bit_cast<float>(w)));
      else if (t.kind == Kind::integer) r.i[c] = w;
      else throw NotDerivable{"a read of a non-numeric value from " + var.what()};
    };
    switch (t.shape) {
      case Shape::scalar: case Shape::vector:
        r.kind = t.kind;
        r.n = t.n;
        for (size_t c = 0; c < t.n; ++c) scalar(c, pl.offset + c * pl.component_stride);
        return r;
      case Shape::matrix: {
        r.kind = Kind::composite;
        for (size_t c = 0; c < t.members.size(); ++c) {
          Place col = pl;
          if (pl.matrix_stride == 0) throw NotDerivable{"a matrix without MatrixStride in " + var.what()};
          col.offset += pl.row_major ? c * 4 : c * pl.matrix_stride;
          col.component_stride = pl.row_major ? pl.matrix_stride : 4;
          col.type = t.element;
          r.members.push_back(read_at(var, bytes, col));
        }
        return r;
      }
      case Shape::array: {
        if (t.array_stride == 0) throw NotDerivable{"an array without ArrayStride in " + var.what()};
        r.kind = Kind::composite;
        for (size_t k = 0; k < t.members.size(); ++k) {
          Place e = pl;
          e.offset += k * t.array_stride;
          e.type = t.element;
          r.members.push_back(read_at(var, bytes, e));
        }
        return r;
      }
      case Shape::structure: {
        r.kind = Kind::composite;
        for (size_t k = 0; k < t.members.size(); ++k) {
          Place m{.offset = pl.offset + t.offsets[k], .type = t.members[k], .matrix_stride = t.matrix_stride[k],
                  .row_major = t.row_major[k] != 0};
          r.members.push_back(read_at(var, bytes, m));
        }
        return r;
      }
      default:
        throw NotDerivable{"a read of a whole runtime array or of an opaque value from " + var.what()};
    }
  }

  Value read_uploaded(const Variable& var, const Value& ptr) const {
    const std::vector<std::byte>& bytes = p_.uploaded[var.buffer].bytes;
    return read_at(var, bytes, place_of(var, ptr, bytes.size()));
  }

  void store(const Value& ptr, const Value& val) {
    const Variable& var = p_.vars.at(ptr.var);
    if (var.role == VarRole::harness_out) {
      if (ptr.depth != 2 || ptr.chain[1] >= uint32_t(p_.out_width))
        throw NotDerivable{"a write to the output buffer outside the sample's floats"};
      if (val.kind != Kind::floating) throw NotDerivable{"a non-float written to the output buffer"};
      cur_->out[ptr.chain[1]] = val.f[0];
      cur_->written[ptr.chain[1]] = true;
      return;
    }
    if (var.role != VarRole::function) throw NotDerivable{"a write to " + var.name + ", which is not modelled"};
    auto it = mem_->find(ptr.var);
    if (it == mem_->end()) throw NotDerivable{"a variable written before it is declared"};
    Value* at = reach(&it->second, ptr, 0);
    if (at) {
      *at = val;
      return;
    }
    Value q = ptr;
    q.depth = uint8_t(ptr.depth - 1);
    Value* vec = reach(&it->second, q, 0);
    const uint32_t k = ptr.chain[size_t(ptr.depth - 1)];
    if (!vec || k >= 4) throw NotDerivable{"a vector component out of range"};
    vec->f[k] = val.f[0];
    vec->i[k] = val.i[0];
    vec->b[k] = val.b[0];
  }

  const Value& builtin_value(uint32_t var) {
    auto it = builtins_.find(var);
    if (it != builtins_.end()) return it->second;
    const Variable& v = p_.vars.at(var);
    Value r;
    if (v.role == VarRole::push) {
      // The harness's ScPush { uint base; uint count; }: one sample, at index 0.
      r.kind = Kind::composite;
      for (uint32_t k = 0; k < 2; ++k) {
        Value m;
        m.kind = Kind::integer;
        m.n = 1;
        m.i[0] = k == 0 ? 0 : 1;
        r.members.push_back(m);
      }
    } else {
      r.kind = Kind::integer;
      r.n = 3;
      // Invocation 0 of one workgroup.
      const bool ones = v.builtin == spv::BuiltInNumWorkgroups || v.builtin == spv::BuiltInWorkgroupSize;
      for (int c = 0; c < 3; ++c) r.i[size_t(c)] = ones ? 1 : 0;
      if (v.builtin == spv::BuiltInLocalInvocationIndex) r.n = 1;
    }
    return builtins_[var] = r;
  }

  Value float_result(uint32_t type_id) const {
    Value r;
    r.kind = Kind::floating;
    r.n = type(type_id).n;
    return r;
  }

  void exec(const Inst& in, State& s) {
    cur_ = &s;
    mem_ = &s.mem;
    Value r;
    const TypeInfo* rt = in.type ? &type(in.type) : nullptr;
    auto arg = [&](size_t k) -> const Value& { return get(s, in.a[k]); };
    auto per_float = [&](auto f) {
      r = float_result(in.type);
      for (int c = 0; c < r.n; ++c) r.f[size_t(c)] = f(size_t(c));
    };
    // NoContraction: the operands are closed before and the result after, so that the
    // instruction is one rounding of its own (tighter than the segment bound, and sound).
    auto precise = [&](const Interval& x) { return in.precise ? x.closed() : x; };
    switch (in.op) {
      case spv::OpVariable: {
        Value v = in.a.size() >= 2 ? get(s, in.a[1]) : p_.undefined(p_.vars.at(in.result).type);
        s.mem[in.result] = v;
        r.kind = Kind::pointer;
        r.var = in.result;
        break;
      }
      case spv::OpAccessChain: case spv::OpInBoundsAccessChain: {
        r = arg(0);
        for (size_t k = 1; k < in.a.size(); ++k) {
          const Value& ix = arg(k);
          if (ix.kind != Kind::integer) throw NotDerivable{"an access chain index that is not an integer"};
          if (r.depth >= r.chain.size()) throw NotDerivable{"an access chain deeper than 6"};
          r.chain[r.depth++] = ix.i[0];
        }
        break;
      }
      case spv::OpLoad: r = load(arg(0), in.type); break;
      case spv::OpStore: store(arg(0), get(s, in.a[1])); return;
      case spv::OpCopyObject: r = arg(0); break;
      case spv::OpUndef: r = p_.undefined(in.type); break;
      case spv::OpFAdd: {
        const Value &x = arg(0), &y = arg(1);
        per_float([&](size_t c) { return precise(precise(x.f[c]) + precise(y.f[c])); });
        break;
      }
      case spv::OpFSub: {
        const Value &x = arg(0), &y = arg(1);
        per_float([&](size_t c) { return precise(precise(x.f[c]) - precise(y.f[c])); });
        break;
      }
      case spv::OpFMul: {
        const Value &x = arg(0), &y = arg(1);
        // The same register on both sides is a square (Interval's operator* tells by address).
        per_float([&](size_t c) {
          if (in.precise) {
            const Interval a = x.f[c].closed();
            return (in.a[0] == in.a[1] ? a * a : a * y.f[c].closed()).closed();
          }
          return x.f[c] * y.f[c];
        });
        break;
      }
      case spv::OpFDiv: {
        const Value &x = arg(0), &y = arg(1);
        per_float([&](size_t c) { return x.f[c] / y.f[c]; });
        break;
      }
      case spv::OpFNegate: {
        const Value& x = arg(0);
        per_float([&](size_t c) { return -x.f[c]; });
        break;
      }
      case spv::OpFMod: {
        // mod(x, y) as x - y * floor(x / y).
        const Value &x = arg(0), &y = arg(1);
        per_float([&](size_t c) { return x.f[c] - y.f[c] * math::floor(x.f[c] / y.f[c]); });
        break;
      }
      case spv::OpVectorTimesScalar: {
        const Value &x = arg(0), &k = arg(1);
        per_float([&](size_t c) {
          if (in.precise) return (x.f[c].closed() * k.f[0].closed()).closed();
          return x.f[c] * k.f[0];
        });
        break;
      }
      case spv::OpDot: {
        r = float_result(in.type);
        r.f[0] = dot_of(arg(0), arg(1));
        if (in.precise) r.f[0] = r.f[0].closed();
        break;
      }
      // Matrices are composites of their column vectors. Each component of a product is
      // "matrix x vector | as sum_j M_ij v_j" (precision.md), with "dot(x, y) | as sum x_i y_i,
      // in any order": one polynomial segment of products per component, whose any-order bound
      // covers every summation order and every fusion. NoContraction (precise) rounds each
      // operand and each component on its own.
      case spv::OpMatrixTimesVector: {
        const Value &m = arg(0), &v = arg(1);
        r = float_result(in.type);
        for (int i = 0; i < r.n; ++i)
          r.f[size_t(i)] = sum_of_products(m.members.size(), [&](size_t j) -> const Interval& { return m.members[j].f[size_t(i)]; },
                                           [&](size_t j) -> const Interval& { return v.f[j]; }, in.precise);
        break;
      }
      case spv::OpVectorTimesMatrix: {
        const Value &v = arg(0), &m = arg(1);
        r = float_result(in.type);
        for (int j = 0; j < r.n; ++j)
          r.f[size_t(j)] = sum_of_products(v.n, [&](size_t i) -> const Interval& { return v.f[i]; },
                                           [&](size_t i) -> const Interval& { return m.members[size_t(j)].f[i]; }, in.precise);
        break;
      }
      case spv::OpMatrixTimesMatrix: {
        const Value &a = arg(0), &b = arg(1);
        r.kind = Kind::composite;
        for (const Value& col : b.members) {
          Value c;
          c.kind = Kind::floating;
          c.n = a.members.at(0).n;
          for (int i = 0; i < c.n; ++i)
            c.f[size_t(i)] = sum_of_products(a.members.size(), [&](size_t k) -> const Interval& { return a.members[k].f[size_t(i)]; },
                                             [&](size_t k) -> const Interval& { return col.f[k]; }, in.precise);
          r.members.push_back(c);
        }
        break;
      }
      case spv::OpMatrixTimesScalar: {
        // Each component a product: "correctly rounded" (precision.md's `*`).
        const Value &m = arg(0), &k = arg(1);
        r = m;
        for (Value& col : r.members)
          for (int i = 0; i < col.n; ++i)
            col.f[size_t(i)] = in.precise ? (col.f[size_t(i)].closed() * k.f[0].closed()).closed() : col.f[size_t(i)] * k.f[0];
        break;
      }
      case spv::OpOuterProduct: {
        // Column j is c1 * c2[j]: products, each correctly rounded.
        const Value &c1 = arg(0), &c2 = arg(1);
        r.kind = Kind::composite;
        for (int j = 0; j < c2.n; ++j) {
          Value c = c1;
          for (int i = 0; i < c.n; ++i)
            c.f[size_t(i)] = in.precise ? (c1.f[size_t(i)].closed() * c2.f[size_t(j)].closed()).closed()
                                        : c1.f[size_t(i)] * c2.f[size_t(j)];
          r.members.push_back(c);
        }
        break;
      }
      case spv::OpTranspose: {
        // A rearrangement: exact.
        const Value& m = arg(0);
        r.kind = Kind::composite;
        const int rows = m.members.at(0).n;
        for (int i = 0; i < rows; ++i) {
          Value c;
          c.kind = Kind::floating;
          c.n = uint8_t(m.members.size());
          for (size_t j = 0; j < m.members.size(); ++j) c.f[j] = m.members[j].f[size_t(i)];
          r.members.push_back(c);
        }
        break;
      }
      case spv::OpFOrdEqual: case spv::OpFOrdNotEqual: case spv::OpFOrdLessThan: case spv::OpFOrdGreaterThan:
      case spv::OpFOrdLessThanEqual: case spv::OpFOrdGreaterThanEqual: case spv::OpFUnordEqual:
      case spv::OpFUnordNotEqual: case spv::OpFUnordLessThan: case spv::OpFUnordGreaterThan:
      case spv::OpFUnordLessThanEqual: case spv::OpFUnordGreaterThanEqual: {
        const Value &x = arg(0), &y = arg(1);
        r.kind = Kind::boolean;
        r.n = x.n;
        for (int c = 0; c < x.n; ++c) r.b[size_t(c)] = compare(in.op, x.f[size_t(c)], y.f[size_t(c)]);
        break;
      }
      case spv::OpIsNan: case spv::OpIsInf: {
        const Value& x = arg(0);
        r.kind = Kind::boolean;
        r.n = x.n;
        for (int c = 0; c < x.n; ++c) {
          const Interval v = x.f[size_t(c)].closed();
          const bool maybe = v.nan || (in.op == spv::OpIsInf && isinf(v));
          r.b[size_t(c)] = maybe ? kMaybe : kNo;
        }
        break;
      }
      case spv::OpSelect: {
        const Value &c = arg(0), &x = arg(1), &y = arg(2);
        r = x;
        for (int k = 0; k < std::max<int>(x.n, 1); ++k) {
          const Tri t = c.b[size_t(c.n > 1 ? k : 0)];
          if (t == kNo) {
            r.f[size_t(k)] = y.f[size_t(k)];
            r.i[size_t(k)] = y.i[size_t(k)];
            r.b[size_t(k)] = y.b[size_t(k)];
          } else if (t == kMaybe) {
            if (x.kind == Kind::floating) r.f[size_t(k)] = hull(x.f[size_t(k)], y.f[size_t(k)]);
            else if (x.kind == Kind::boolean) r.b[size_t(k)] = x.b[size_t(k)] == y.b[size_t(k)] ? x.b[size_t(k)] : kMaybe;
            else if (x.kind == Kind::integer && x.i[size_t(k)] != y.i[size_t(k)])
              throw NotDerivable{"an OpSelect of two integers on an undecided condition"};
            else if (x.kind == Kind::composite || x.kind == Kind::pointer)
              throw NotDerivable{"an OpSelect of composites on an undecided condition"};
          }
        }
        break;
      }
      case spv::OpLogicalAnd: case spv::OpLogicalOr: case spv::OpLogicalEqual: case spv::OpLogicalNotEqual: {
        const Value &x = arg(0), &y = arg(1);
        r.kind = Kind::boolean;
        r.n = x.n;
        for (int c = 0; c < x.n; ++c) {
          const Tri p = x.b[size_t(c)], q = y.b[size_t(c)];
          Tri t;
          if (in.op == spv::OpLogicalAnd) t = (p == kNo || q == kNo) ? kNo : (p == kYes && q == kYes) ? kYes : kMaybe;
          else if (in.op == spv::OpLogicalOr) t = (p == kYes || q == kYes) ? kYes : (p == kNo && q == kNo) ? kNo : kMaybe;
          else if (p == kMaybe || q == kMaybe) t = kMaybe;
          else t = ((p == q) == (in.op == spv::OpLogicalEqual)) ? kYes : kNo;
          r.b[size_t(c)] = t;
        }
        break;
      }
      case spv::OpLogicalNot: {
        r = arg(0);
        for (int c = 0; c < r.n; ++c) r.b[size_t(c)] = r.b[size_t(c)] == kMaybe ? kMaybe : Tri(1 - r.b[size_t(c)]);
        break;
      }
      case spv::OpAny: case spv::OpAll: {
        const Value& x = arg(0);
        const bool any = in.op == spv::OpAny;
        Tri t = any ? kNo : kYes;
        for (int c = 0; c < x.n; ++c) {
          const Tri p = x.b[size_t(c)];
          if (p == (any ? kYes : kNo)) { t = p; break; }
          if (p == kMaybe) t = kMaybe;
        }
        r.kind = Kind::boolean;
        r.n = 1;
        r.b[0] = t;
        break;
      }
      case spv::OpCompositeConstruct: {
        if (rt->vector) {
          r.kind = rt->kind;
          r.n = 0;
          for (size_t k = 0; k < in.a.size(); ++k) {
            const Value& x = arg(k);
            for (int c = 0; c < std::max<int>(x.n, 1); ++c) {
              r.f[r.n] = x.f[size_t(c)];
              r.i[r.n] = x.i[size_t(c)];
              r.b[r.n] = x.b[size_t(c)];
              ++r.n;
            }
          }
        } else {
          r.kind = Kind::composite;
          for (size_t k = 0; k < in.a.size(); ++k) r.members.push_back(arg(k));
        }
        break;
      }
      case spv::OpCompositeExtract: {
        Value v = arg(0);
        for (size_t k = 1; k < in.a.size(); ++k) {
          const uint32_t ix = in.a[k];
          if (v.kind == Kind::composite) {
            Value m = v.members.at(ix);
            v = std::move(m);
          } else {
            Value c;
            c.kind = v.kind;
            c.n = 1;
            c.f[0] = v.f[ix];
            c.i[0] = v.i[ix];
            c.b[0] = v.b[ix];
            v = c;
          }
        }
        r = std::move(v);
        break;
      }
      case spv::OpCompositeInsert: {
        r = arg(1);
        Value* at = &r;
        for (size_t k = 2; k + 1 < in.a.size(); ++k) at = &at->members.at(in.a[k]);
        const uint32_t last = in.a.back();
        const Value& obj = arg(0);
        if (at->kind == Kind::composite) at->members.at(last) = obj;
        else {
          at->f[last] = obj.f[0];
          at->i[last] = obj.i[0];
          at->b[last] = obj.b[0];
        }
        break;
      }
      case spv::OpVectorShuffle: {
        const Value &x = arg(0), &y = arg(1);
        r.kind = x.kind;
        r.n = 0;
        for (size_t k = 2; k < in.a.size(); ++k) {
          const uint32_t c = in.a[k];
          if (c == 0xffffffffu) {
            r.f[r.n] = Interval::anything(0);
          } else {
            const Value& src = c < x.n ? x : y;
            const uint32_t j = c < x.n ? c : c - x.n;
            r.f[r.n] = src.f[j];
            r.i[r.n] = src.i[j];
            r.b[r.n] = src.b[j];
          }
          ++r.n;
        }
        break;
      }
      case spv::OpVectorExtractDynamic: {
        const Value &x = arg(0), &ix = arg(1);
        if (ix.i[0] >= x.n) throw NotDerivable{"a vector index out of range"};
        r.kind = x.kind;
        r.n = 1;
        r.f[0] = x.f[ix.i[0]];
        r.i[0] = x.i[ix.i[0]];
        r.b[0] = x.b[ix.i[0]];
        break;
      }
      case spv::OpConvertSToF: case spv::OpConvertUToF: {
        const Value& x = arg(0);
        per_float([&](size_t c) {
          const double d = in.op == spv::OpConvertSToF ? double(int32_t(x.i[c])) : double(x.i[c]);
          // Either float neighbour of the integer (exact where it is a float).
          return Interval::range(double(float_down(d)), double(float_up(d)), d);
        });
        break;
      }
      case spv::OpConvertFToS: case spv::OpConvertFToU: {
        const Value& x = arg(0);
        r.kind = Kind::integer;
        r.n = x.n;
        for (int c = 0; c < x.n; ++c) {
          const Interval v = x.f[size_t(c)].closed();
          const double lo = std::trunc(v.lo), hi = std::trunc(v.hi);
          if (v.nan || lo != hi || !std::isfinite(lo))
            throw NotDerivable{"a float converted to an integer where the float is a range"};
          r.i[size_t(c)] = in.op == spv::OpConvertFToS ? uint32_t(int32_t(lo)) : uint32_t(lo);
        }
        break;
      }
      case spv::OpBitcast: {
        const Value& x = arg(0);
        r.n = x.n;
        if (x.kind == Kind::floating && rt->kind == Kind::integer) {
          r.kind = Kind::integer;
          for (int c = 0; c < x.n; ++c) {
            const auto v = single_float(x.f[size_t(c)]);
            if (!v) throw NotDerivable{"the bits of a float that is a range (OpBitcast)"};
            r.i[size_t(c)] = std::bit_cast<uint32_t>(*v);
          }
        } else if (x.kind == Kind::integer && rt->kind == Kind::floating) {
          r.kind = Kind::floating;
          for (int c = 0; c < x.n; ++c) r.f[size_t(c)] = exact_float(std::bit_cast<float>(x.i[size_t(c)]));
        } else {
          r = x;
        }
        break;
      }
      case spv::OpIAdd: case spv::OpISub: case spv::OpIMul: case spv::OpUDiv: case spv::OpSDiv: case spv::OpUMod:
      case spv::OpSMod: case spv::OpSRem: case spv::OpShiftLeftLogical: case spv::OpShiftRightLogical:
      case spv::OpShiftRightArithmetic: case spv::OpBitwiseAnd: case spv::OpBitwiseOr: case spv::OpBitwiseXor: {
        const Value &x = arg(0), &y = arg(1);
        r.kind = Kind::integer;
        r.n = x.n;
        for (int c = 0; c < x.n; ++c) {
          const uint32_t p = x.i[size_t(c)], q = y.i[size_t(c)];
          const int32_t sp = int32_t(p), sq = int32_t(q);
          uint32_t v = 0;
          switch (in.op) {
            case spv::OpIAdd: v = p + q; break;
            case spv::OpISub: v = p - q; break;
            case spv::OpIMul: v = p * q; break;
            case spv::OpUDiv: if (q == 0) throw NotDerivable{"an integer division by 0"}; v = p / q; break;
            case spv::OpUMod: if (q == 0) throw NotDerivable{"an integer division by 0"}; v = p % q; break;
            case spv::OpSDiv: case spv::OpSRem: case spv::OpSMod: {
              if (q == 0 || (sp == INT32_MIN && sq == -1)) throw NotDerivable{"an undefined integer division"};
              if (in.op == spv::OpSDiv) v = uint32_t(sp / sq);
              else if (in.op == spv::OpSRem) v = uint32_t(sp % sq);
              else { int32_t m = sp % sq; if (m != 0 && ((m < 0) != (sq < 0))) m += sq; v = uint32_t(m); }
              break;
            }
            case spv::OpShiftLeftLogical: v = q < 32 ? p << q : 0; break;
            case spv::OpShiftRightLogical: v = q < 32 ? p >> q : 0; break;
            case spv::OpShiftRightArithmetic: v = uint32_t(q < 32 ? sp >> q : (sp < 0 ? -1 : 0)); break;
            case spv::OpBitwiseAnd: v = p & q; break;
            case spv::OpBitwiseOr: v = p | q; break;
            case spv::OpBitwiseXor: v = p ^ q; break;
          }
          r.i[size_t(c)] = v;
        }
        break;
      }
      case spv::OpSNegate: case spv::OpNot: {
        r = arg(0);
        for (int c = 0; c < r.n; ++c) r.i[size_t(c)] = in.op == spv::OpNot ? ~r.i[size_t(c)] : 0u - r.i[size_t(c)];
        break;
      }
      case spv::OpIEqual: case spv::OpINotEqual: case spv::OpULessThan: case spv::OpULessThanEqual:
      case spv::OpUGreaterThan: case spv::OpUGreaterThanEqual: case spv::OpSLessThan: case spv::OpSLessThanEqual:
      case spv::OpSGreaterThan: case spv::OpSGreaterThanEqual: {
        const Value &x = arg(0), &y = arg(1);
        r.kind = Kind::boolean;
        r.n = x.n;
        for (int c = 0; c < x.n; ++c) {
          const uint32_t p = x.i[size_t(c)], q = y.i[size_t(c)];
          const int32_t sp = int32_t(p), sq = int32_t(q);
          bool v = false;
          switch (in.op) {
            case spv::OpIEqual: v = p == q; break;
            case spv::OpINotEqual: v = p != q; break;
            case spv::OpULessThan: v = p < q; break;
            case spv::OpULessThanEqual: v = p <= q; break;
            case spv::OpUGreaterThan: v = p > q; break;
            case spv::OpUGreaterThanEqual: v = p >= q; break;
            case spv::OpSLessThan: v = sp < sq; break;
            case spv::OpSLessThanEqual: v = sp <= sq; break;
            case spv::OpSGreaterThan: v = sp > sq; break;
            case spv::OpSGreaterThanEqual: v = sp >= sq; break;
          }
          r.b[size_t(c)] = v ? kYes : kNo;
        }
        break;
      }
      case spv::OpExtInst: ext(in, s, r); break;
      default: throw NotDerivable{op_name(in.op)};  // the build rejects these; kept as a guard
    }
    if (in.result) {
      s.reg[in.result] = std::move(r);
      s.touched.push_back(in.result);
    }
  }

  void ext(const Inst& in, State& s, Value& r) {
    auto arg = [&](size_t k) -> const Value& { return get(s, in.a[k + 2]); };
    auto per_float = [&](auto f) {
      r = float_result(in.type);
      for (int c = 0; c < r.n; ++c) r.f[size_t(c)] = f(size_t(c));
    };
    // A scalar argument of a vector built-in (clamp(v, 0.0, 1.0) is written with splats by
    // glslang, but mix(v, w, a) may take a scalar a).
    auto at = [](const Value& v, size_t c) -> const Interval& { return v.f[v.n > 1 ? c : 0]; };
    switch (in.a[1]) {
      case GLSLstd450FAbs: per_float([&](size_t c) { return math::abs(arg(0).f[c]); }); break;
      case GLSLstd450Floor: per_float([&](size_t c) { return math::floor(arg(0).f[c]); }); break;
      case GLSLstd450Ceil: per_float([&](size_t c) { return -math::floor(-arg(0).f[c]); }); break;
      case GLSLstd450Fract: per_float([&](size_t c) { return math::fract(arg(0).f[c]); }); break;
      case GLSLstd450Sin: per_float([&](size_t c) { return math::sin(arg(0).f[c]); }); break;
      case GLSLstd450Cos: per_float([&](size_t c) { return math::cos(arg(0).f[c]); }); break;
      case GLSLstd450Pow: per_float([&](size_t c) { return math::pow(arg(0).f[c], arg(1).f[c]); }); break;
      case GLSLstd450Exp2: per_float([&](size_t c) { return math::exp2(arg(0).f[c]); }); break;
      case GLSLstd450Log2: per_float([&](size_t c) { return math::log2(arg(0).f[c]); }); break;
      case GLSLstd450Sqrt: per_float([&](size_t c) { return math::sqrt(arg(0).f[c]); }); break;
      case GLSLstd450InverseSqrt: per_float([&](size_t c) { return math::inversesqrt(arg(0).f[c]); }); break;
      case GLSLstd450FMin: case GLSLstd450NMin:
        per_float([&](size_t c) { return math::min(arg(0).f[c], at(arg(1), c)); });
        break;
      case GLSLstd450FMax: case GLSLstd450NMax:
        per_float([&](size_t c) { return math::max(arg(0).f[c], at(arg(1), c)); });
        break;
      case GLSLstd450FClamp: case GLSLstd450NClamp:
        per_float([&](size_t c) { return math::clamp(arg(0).f[c], at(arg(1), c), at(arg(2), c)); });
        break;
      case GLSLstd450FMix:
        per_float([&](size_t c) { return math::mix(arg(0).f[c], arg(1).f[c], at(arg(2), c)); });
        break;
      case GLSLstd450SmoothStep:
        per_float([&](size_t c) { return math::smoothstep(at(arg(0), c), at(arg(1), c), arg(2).f[c]); });
        break;
      case GLSLstd450Step:
        per_float([&](size_t c) {
          return select_interval(compare(spv::OpFOrdLessThan, arg(1).f[c], at(arg(0), c)), Interval(0.0), Interval(1.0));
        });
        break;
      case GLSLstd450Fma:  // as a * b + c, fused or not
        per_float([&](size_t c) { return arg(0).f[c] * arg(1).f[c] + arg(2).f[c]; });
        break;
      case GLSLstd450Length:
        r = float_result(in.type);
        r.f[0] = math::sqrt(dot_of(arg(0), arg(0)));
        break;
      case GLSLstd450Distance: {
        Value d = arg(0);
        for (int c = 0; c < d.n; ++c) d.f[size_t(c)] = arg(0).f[size_t(c)] - arg(1).f[size_t(c)];
        r = float_result(in.type);
        r.f[0] = math::sqrt(dot_of(d, d));
        break;
      }
      case GLSLstd450Normalize: {
        const Value& x = arg(0);
        const Interval k = math::inversesqrt(dot_of(x, x));
        per_float([&](size_t c) { return x.f[c] * k; });
        break;
      }
      case GLSLstd450Cross: {
        const Value &x = arg(0), &y = arg(1);
        const auto v = math::cross(as_glm<3>(x), as_glm<3>(y));
        per_float([&](size_t c) { return v[int(c)]; });
        break;
      }
      case GLSLstd450Reflect: {  // I - 2 dot(N, I) N
        const Value &i = arg(0), &n = arg(1);
        const Interval d = dot_of(n, i);
        per_float([&](size_t c) { return i.f[c] - Interval(2.0) * d * n.f[c]; });
        break;
      }
      case GLSLstd450FSign:
        per_float([&](size_t c) {
          const Interval x = arg(0).f[c].closed();
          if (x.nan) return Interval::anything(0);
          return Interval::range(x.lo > 0 ? 1.0 : x.lo < 0 ? -1.0 : 0.0, x.hi > 0 ? 1.0 : x.hi < 0 ? -1.0 : 0.0, 0);
        });
        break;
      // Integer built-ins: "integer and bit operations are exact" (issue 27, on concrete values).
      case GLSLstd450SAbs: case GLSLstd450SSign: case GLSLstd450SMin: case GLSLstd450SMax: case GLSLstd450SClamp:
      case GLSLstd450UMin: case GLSLstd450UMax: case GLSLstd450UClamp: {
        const Value& x = arg(0);
        r.kind = Kind::integer;
        r.n = x.n;
        auto at_i = [](const Value& v, size_t c) { return v.i[v.n > 1 ? c : 0]; };
        for (size_t c = 0; c < x.n; ++c) {
          const uint32_t u = x.i[c];
          const int32_t v = int32_t(u);
          uint32_t o = 0;
          switch (in.a[1]) {
            case GLSLstd450SAbs: o = v < 0 ? 0u - u : u; break;
            case GLSLstd450SSign: o = uint32_t(v > 0 ? 1 : v < 0 ? -1 : 0); break;
            case GLSLstd450SMin: o = uint32_t(std::min(v, int32_t(at_i(arg(1), c)))); break;
            case GLSLstd450SMax: o = uint32_t(std::max(v, int32_t(at_i(arg(1), c)))); break;
            case GLSLstd450SClamp: {
              // GLSL: min(max(x, lo), hi); undefined for lo > hi.
              const int32_t lo = int32_t(at_i(arg(1), c)), hi = int32_t(at_i(arg(2), c));
              if (lo > hi) throw NotDerivable{"clamp of an integer with min > max (undefined)"};
              o = uint32_t(std::min(std::max(v, lo), hi));
              break;
            }
            case GLSLstd450UMin: o = std::min(u, at_i(arg(1), c)); break;
            case GLSLstd450UMax: o = std::max(u, at_i(arg(1), c)); break;
            case GLSLstd450UClamp: {
              const uint32_t lo = at_i(arg(1), c), hi = at_i(arg(2), c);
              if (lo > hi) throw NotDerivable{"clamp of an integer with min > max (undefined)"};
              o = std::min(std::max(u, lo), hi);
              break;
            }
          }
          r.i[c] = o;
        }
        break;
      }
      default:
        throw NotDerivable{std::string("GLSL.std.450 ") + glsl_std_450_name(in.a[1])};
    }
  }

  const ProgramData& p_;
  const float* in_;
  State* cur_ = nullptr;
  std::map<uint32_t, Value>* mem_ = nullptr;
  size_t entries_ = 0;
  std::map<uint32_t, Value> builtins_;
};


// Lowers ProgramData's blocks to its Tape (see Tape). A value is either "static" (the same for
// every sample: constants, the invocation's builtins and push constants, uploaded data, and
// everything computed only from those, evaluated once here by Evaluator::exec) or held in
// registers of the tape (the inputs and what is computed from them). Anything that would let a
// register decide control flow, an index or an integer stops the lowering.
class Lowerer {
 public:
  explicit Lowerer(const ProgramData& p) : p_(p), e_(p, nullptr) {}

  Tape lower() {
    Tape t;
    try {
      run();
      t.valid = true;
      t.registers = next_;
      t.ops = std::move(ops_);
      t.constants = std::move(constants_);
      t.out = std::move(out_);
      t.lanes_ok = std::all_of(t.ops.begin(), t.ops.end(), [](const TapeOp& o) { return o.op <= kLastLaneOp; });
    } catch (const NotDerivable& n) {
      t.why_not = n.why;
    }
    return t;
  }

 private:
  struct Regs {
    std::array<uint32_t, 4> r{};
    uint8_t n = 0;
  };

  static NotDerivable stop(const std::string& why) { return NotDerivable{why}; }

  bool in_tape(uint32_t id) const { return tape_of_.count(id) != 0; }
  void forget(uint32_t id) {
    tape_of_.erase(id);
    const_of_.erase(id);
  }
  uint32_t fresh() { return next_++; }
  uint32_t emit(TOp op, uint32_t a, uint32_t b = 0, uint32_t c = 0) {
    const uint32_t d = fresh();
    ops_.push_back({op, d, a, b, c});
    return d;
  }

  // The registers of a float scalar or vector operand: its own, or a static value's components
  // as constants (one register per component and id, so that the same operand is the same
  // register, as it is the same Value in the walk).
  const Regs& regs(uint32_t id) {
    if (const auto it = tape_of_.find(id); it != tape_of_.end()) return it->second;
    if (const auto it = const_of_.find(id); it != const_of_.end()) return it->second;
    const Value& v = st_.reg[id];
    if (v.kind != Kind::floating) throw stop("a non-float operand of a float instruction");
    Regs r;
    r.n = v.n;
    for (int c = 0; c < v.n; ++c) {
      constants_.push_back(v.f[size_t(c)]);
      r.r[size_t(c)] = emit(TOp::constant, uint32_t(constants_.size() - 1));
    }
    return const_of_[id] = r;
  }

  void define(uint32_t id, const Regs& r) {
    const_of_.erase(id);
    tape_of_[id] = r;
    st_.reg[id] = Value{};  // no static value any more (a loop's next iteration redefines it)
  }

  // The walk, once: the branches and loop conditions must be static.
  void run() {
    st_.reg = p_.initial;
    st_.out.assign(size_t(p_.out_width), Interval(0.0));
    st_.written.assign(size_t(p_.out_width), false);
    out_.assign(size_t(p_.out_width), 0);
    std::vector<bool> written(size_t(p_.out_width), false);
    uint32_t label = p_.blocks.front().label, pred = 0;
    for (size_t entries = 0;; ++entries) {
      if (entries > 65536) throw stop("more than 65536 blocks on the lowered path");
      const Block& b = p_.blocks[p_.block_of.at(label)];
      // The walk refuses a loop past kLoopIterationCap iterations; entries of its header
      // counted over the whole path are at least that, so the lowering never runs a sample
      // the walk would refuse (it leaves such a kernel to the walk and its message).
      if (b.loop_merge && ++header_entries_[b.label] > kLoopIterationCap) throw stop("a long loop");
      phis(b, pred);
      for (const Inst& in : b.body) inst(in, written);
      const Inst& t = b.end;
      if (t.op == spv::OpReturn) break;
      uint32_t next = 0;
      if (t.op == spv::OpBranch) {
        next = t.a[0];
      } else if (t.op == spv::OpBranchConditional) {
        if (in_tape(t.a[0])) throw stop("a branch on a sample's value");
        const Tri c = st_.reg[t.a[0]].b[0];
        if (c == kMaybe) throw stop("an undecided branch");
        next = c == kYes ? t.a[1] : t.a[2];
      } else if (t.op == spv::OpSwitch) {
        if (in_tape(t.a[0])) throw stop("a switch on a sample's value");
        const uint32_t sel = st_.reg[t.a[0]].i[0];
        next = t.a[1];
        for (size_t k = 2; k + 1 < t.a.size(); ++k, ++k)
          if (t.a[k] == sel) next = t.a[k + 1];
      } else {
        throw stop("a terminator the lowering does not take");
      }
      pred = b.label;
      label = next;
    }
    for (size_t k = 0; k < written.size(); ++k)
      if (!written[k]) throw stop("an output not written");
  }

  void phis(const Block& b, uint32_t pred) {
    // All phis read the values before any is set (they are parallel).
    std::vector<std::pair<uint32_t, Regs>> tape;
    std::vector<std::pair<uint32_t, Value>> fixed;
    for (const Inst& in : b.phis) {
      uint32_t from = 0;
      for (size_t k = 0; k + 1 < in.a.size(); k += 2)
        if (in.a[k + 1] == pred) from = in.a[k];
      if (from == 0) throw stop("a phi without the edge taken");
      if (in_tape(from)) {
        // A copy, not the same registers: the walk copies the Value into the phi's own.
        const Regs& src = regs(from);
        Regs r;
        r.n = src.n;
        for (int c = 0; c < src.n; ++c) r.r[size_t(c)] = emit(TOp::copy, src.r[size_t(c)]);
        tape.emplace_back(in.result, r);
      } else {
        fixed.emplace_back(in.result, st_.reg[from]);
      }
    }
    for (auto& [id, r] : tape) define(id, r);
    for (auto& [id, v] : fixed) {
      forget(id);
      st_.reg[id] = std::move(v);
    }
  }

  bool any_tape_operand(const Inst& in) const {
    const size_t from = in.op == spv::OpExtInst ? 2 : 0;
    for (size_t k = from; k < in.a.size(); ++k)
      if (in_tape(in.a[k])) return true;
    return false;
  }

  const TypeInfo& type(uint32_t id) const { return p_.types.at(id); }

  void inst(const Inst& in, std::vector<bool>& written) {
    // A read of the sample's input: sc_in[k] at a static index.
    if (in.op == spv::OpLoad && !in_tape(in.a[0])) {
      const Value& ptr = st_.reg[in.a[0]];
      if (ptr.kind == Kind::pointer && p_.vars.at(ptr.var).role == VarRole::harness_in) {
        if (ptr.depth != 2 || ptr.chain[1] >= uint32_t(p_.in_width))
          throw stop("a read of the input buffer outside the sample's floats");
        Regs r;
        r.n = 1;
        r.r[0] = emit(TOp::leaf, ptr.chain[1]);
        define(in.result, r);
        return;
      }
    }
    if (in.op == spv::OpStore && !in_tape(in.a[0])) {
      const Value& ptr = st_.reg[in.a[0]];
      if (ptr.kind == Kind::pointer && p_.vars.at(ptr.var).role == VarRole::harness_out) {
        if (ptr.depth != 2 || ptr.chain[1] >= uint32_t(p_.out_width))
          throw stop("a write to the output buffer outside the sample's floats");
        const Regs& v = regs(in.a[1]);
        if (v.n != 1) throw stop("a vector written to one output");
        out_[ptr.chain[1]] = v.r[0];
        written[ptr.chain[1]] = true;
        return;
      }
    }
    if (function_memory(in)) return;
    // A variable declared again (in a loop's next iteration) starts from its initializer, as
    // exec sets it: the registers it held are not its contents any more.
    if (in.op == spv::OpVariable) mem_.erase(in.result);
    if (!any_tape_operand(in)) {
      // Static: the walk's own exec, once.
      e_.exec_static(in, st_);
      if (in.result) forget(in.result);
      return;
    }
    if (!in.type || type(in.type).kind != Kind::floating)
      throw stop(op_name(in.op) + ", whose result is not a float (a comparison, a conversion, a pointer, a "
                 "composite), on a sample's value");
    const uint8_t n = type(in.type).n;
    Regs r;
    r.n = n;
    auto each = [&](auto f) {
      for (int c = 0; c < n; ++c) r.r[size_t(c)] = f(size_t(c));
    };
    const bool precise = in.precise;
    // exec's precise(): operands closed before, the result after.
    auto cl = [&](uint32_t reg) { return precise ? emit(TOp::closed, reg) : reg; };
    auto at = [&](const Regs& v, size_t c) { return v.r[v.n > 1 ? c : 0]; };
    switch (in.op) {
      case spv::OpFAdd: case spv::OpFSub: {
        const Regs &x = regs(in.a[0]), &y = regs(in.a[1]);
        const TOp op = in.op == spv::OpFAdd ? TOp::add : TOp::sub;
        each([&](size_t c) { return cl(emit(op, cl(x.r[c]), cl(y.r[c]))); });
        break;
      }
      case spv::OpFMul: {
        const Regs &x = regs(in.a[0]), &y = regs(in.a[1]);
        each([&](size_t c) {
          if (!precise) return emit(TOp::mul, x.r[c], y.r[c]);
          const uint32_t a = emit(TOp::closed, x.r[c]);
          return emit(TOp::closed, in.a[0] == in.a[1] ? emit(TOp::mul, a, a) : emit(TOp::mul, a, emit(TOp::closed, y.r[c])));
        });
        break;
      }
      case spv::OpFDiv: {
        const Regs &x = regs(in.a[0]), &y = regs(in.a[1]);
        each([&](size_t c) { return emit(TOp::div, x.r[c], y.r[c]); });
        break;
      }
      case spv::OpFNegate: {
        const Regs& x = regs(in.a[0]);
        each([&](size_t c) { return emit(TOp::neg, x.r[c]); });
        break;
      }
      case spv::OpFMod: {
        const Regs &x = regs(in.a[0]), &y = regs(in.a[1]);
        each([&](size_t c) { return emit(TOp::fmod, x.r[c], y.r[c]); });
        break;
      }
      case spv::OpVectorTimesScalar: {
        const Regs &x = regs(in.a[0]), &k = regs(in.a[1]);
        each([&](size_t c) {
          if (!precise) return emit(TOp::mul, x.r[c], k.r[0]);
          return emit(TOp::closed, emit(TOp::mul, emit(TOp::closed, x.r[c]), emit(TOp::closed, k.r[0])));
        });
        break;
      }
      case spv::OpDot: {
        uint32_t d = dot(regs(in.a[0]), regs(in.a[1]));
        if (precise) d = emit(TOp::closed, d);
        r.r[0] = d;
        break;
      }
      case spv::OpCopyObject: {
        const Regs& x = regs(in.a[0]);
        each([&](size_t c) { return emit(TOp::copy, x.r[c]); });
        break;
      }
      case spv::OpCompositeConstruct: {
        if (!type(in.type).vector) throw stop("a composite of a sample's values");
        uint8_t k = 0;
        for (size_t j = 0; j < in.a.size(); ++j) {
          const Regs& x = regs(in.a[j]);
          for (int c = 0; c < x.n; ++c) r.r[k++] = emit(TOp::copy, x.r[size_t(c)]);
        }
        break;
      }
      case spv::OpCompositeExtract: {
        if (in.a.size() != 2) throw stop("an extract from a composite of a sample's values");
        const Regs& x = regs(in.a[0]);
        r.r[0] = emit(TOp::copy, x.r[in.a[1]]);
        break;
      }
      case spv::OpCompositeInsert: {
        if (in.a.size() != 3) throw stop("an insert into a composite of a sample's values");
        const Regs &obj = regs(in.a[0]), &x = regs(in.a[1]);
        each([&](size_t c) { return emit(TOp::copy, c == in.a[2] ? obj.r[0] : x.r[c]); });
        break;
      }
      case spv::OpVectorShuffle: {
        const Regs &x = regs(in.a[0]), &y = regs(in.a[1]);
        uint8_t k = 0;
        for (size_t j = 2; j < in.a.size(); ++j) {
          const uint32_t c = in.a[j];
          if (c == 0xffffffffu) throw stop("an undefined component of a shuffle");
          r.r[k++] = emit(TOp::copy, c < x.n ? x.r[c] : y.r[c - x.n]);
        }
        break;
      }
      case spv::OpExtInst: ext(in, r, at); break;
      default:
        throw stop(op_name(in.op) + " on a sample's value");
    }
    define(in.result, r);
  }

  // A function variable of a float scalar or vector that holds a sample's values: its
  // components' registers. A store writes them, a load copies them (the walk's load copies
  // the Value: other registers). True when the instruction was taken here.
  bool function_memory(const Inst& in) {
    if ((in.op != spv::OpLoad && in.op != spv::OpStore) || in_tape(in.a[0])) return false;
    const Value& ptr = st_.reg[in.a[0]];
    if (ptr.kind != Kind::pointer || p_.vars.at(ptr.var).role != VarRole::function || ptr.depth > 1) return false;
    const TypeInfo& vt = type(p_.vars.at(ptr.var).type);
    if (vt.kind != Kind::floating || vt.shape == Shape::other) return false;
    auto it = mem_.find(ptr.var);
    if (in.op == spv::OpLoad) {
      if (it == mem_.end()) return false;  // static contents: exec reads them
      Regs r;
      if (ptr.depth == 0) {
        r.n = it->second.n;
        for (int c = 0; c < r.n; ++c) r.r[size_t(c)] = emit(TOp::copy, it->second.r[size_t(c)]);
      } else {
        if (ptr.chain[0] >= it->second.n) throw stop("a vector component out of range");
        r.n = 1;
        r.r[0] = emit(TOp::copy, it->second.r[ptr.chain[0]]);
      }
      define(in.result, r);
      return true;
    }
    if (!in_tape(in.a[1]) && it == mem_.end()) return false;  // static into static: exec
    if (it == mem_.end()) {
      // The variable's static contents so far, as constants, then the store.
      const auto m = st_.mem.find(ptr.var);
      if (m == st_.mem.end()) throw stop("a variable written before it is declared");
      Regs cur;
      cur.n = m->second.n;
      for (int c = 0; c < cur.n; ++c) {
        constants_.push_back(m->second.f[size_t(c)]);
        cur.r[size_t(c)] = emit(TOp::constant, uint32_t(constants_.size() - 1));
      }
      it = mem_.emplace(ptr.var, cur).first;
    }
    // The walk stores the Value itself; the registers are the stored value's, read by copies.
    const Regs& v = regs(in.a[1]);
    if (ptr.depth == 0) {
      it->second = v;
    } else {
      if (ptr.chain[0] >= it->second.n || v.n != 1) throw stop("a vector component out of range");
      it->second.r[ptr.chain[0]] = v.r[0];
    }
    return true;
  }

  // dot_of: as_glm copies both operands, so no product is a square of one register.
  uint32_t dot(const Regs& x, const Regs& y) {
    if (x.n == 1) return emit(TOp::mul, x.r[0], y.r[0]);  // dot_of of scalars: x.f[0] * y.f[0]
    uint32_t s = emit(TOp::mul_distinct, x.r[0], y.r[0]);
    for (int c = 1; c < x.n; ++c) s = emit(TOp::add, s, emit(TOp::mul_distinct, x.r[size_t(c)], y.r[size_t(c)]));
    return s;
  }

  template <class At>
  void ext(const Inst& in, Regs& r, At at) {
    auto arg = [&](size_t k) -> const Regs& { return regs(in.a[k + 2]); };
    auto each = [&](auto f) {
      for (int c = 0; c < r.n; ++c) r.r[size_t(c)] = f(size_t(c));
    };
    auto unary = [&](TOp op) {
      const Regs& x = arg(0);
      each([&](size_t c) { return emit(op, x.r[c]); });
    };
    switch (in.a[1]) {
      case GLSLstd450FAbs: unary(TOp::abs); break;
      case GLSLstd450Floor: unary(TOp::floor); break;
      case GLSLstd450Ceil: unary(TOp::ceil); break;
      case GLSLstd450Fract: unary(TOp::fract); break;
      case GLSLstd450Sin: unary(TOp::sin); break;
      case GLSLstd450Cos: unary(TOp::cos); break;
      case GLSLstd450Exp2: unary(TOp::exp2); break;
      case GLSLstd450Log2: unary(TOp::log2); break;
      case GLSLstd450Sqrt: unary(TOp::sqrt); break;
      case GLSLstd450InverseSqrt: unary(TOp::inversesqrt); break;
      case GLSLstd450Pow: {
        const Regs &x = arg(0), &y = arg(1);
        each([&](size_t c) { return emit(TOp::pow, x.r[c], y.r[c]); });
        break;
      }
      case GLSLstd450FMin: case GLSLstd450NMin: case GLSLstd450FMax: case GLSLstd450NMax: {
        const bool mx = in.a[1] == GLSLstd450FMax || in.a[1] == GLSLstd450NMax;
        const Regs &x = arg(0), &y = arg(1);
        each([&](size_t c) { return emit(mx ? TOp::max : TOp::min, x.r[c], at(y, c)); });
        break;
      }
      case GLSLstd450FClamp: case GLSLstd450NClamp: {
        const Regs &x = arg(0), &lo = arg(1), &hi = arg(2);
        each([&](size_t c) { return emit(TOp::clamp, x.r[c], at(lo, c), at(hi, c)); });
        break;
      }
      case GLSLstd450FMix: {
        const Regs &x = arg(0), &y = arg(1), &a = arg(2);
        each([&](size_t c) { return emit(TOp::mix, x.r[c], y.r[c], at(a, c)); });
        break;
      }
      case GLSLstd450SmoothStep: {
        const Regs &e0 = arg(0), &e1 = arg(1), &x = arg(2);
        each([&](size_t c) { return emit(TOp::smoothstep, at(e0, c), at(e1, c), x.r[c]); });
        break;
      }
      case GLSLstd450Fma: {  // exec: a * b + c, the product of the two registers as they are
        const Regs &a = arg(0), &b = arg(1), &c3 = arg(2);
        each([&](size_t c) { return emit(TOp::add, emit(TOp::mul, a.r[c], b.r[c]), c3.r[c]); });
        break;
      }
      case GLSLstd450Length: r.r[0] = emit(TOp::sqrt, dot(arg(0), arg(0))); break;
      case GLSLstd450Normalize: {
        const Regs& x = arg(0);
        const uint32_t k = emit(TOp::inversesqrt, dot(x, x));
        each([&](size_t c) { return emit(TOp::mul, x.r[c], k); });
        break;
      }
      default:
        throw stop(std::string("GLSL.std.450 ") + glsl_std_450_name(in.a[1]) + " in the lowering");
    }
  }

  const ProgramData& p_;
  Evaluator e_;
  State st_;
  std::map<uint32_t, Regs> tape_of_, const_of_;  // a sample's registers; a static float's constants
  std::map<uint32_t, uint32_t> header_entries_;
  std::map<uint32_t, Regs> mem_;  // function variables that hold a sample's values
  std::vector<TapeOp> ops_;
  std::vector<Interval> constants_;
  std::vector<uint32_t> out_;
  uint32_t next_ = 0;
};

// One run of the tape on T (Interval, or IntervalLanes for kLanes samples). leaf(k) gives
// input k as a T. The operations are those of Evaluator::exec on the same registers.
template <class T, class Leaf>
void run_tape(const Tape& t, T* r, Leaf leaf) {
  for (const TapeOp& o : t.ops) {
    switch (o.op) {
      case TOp::leaf: r[o.d] = leaf(o.a); break;
      case TOp::constant:
        if constexpr (std::is_same_v<T, Interval>) r[o.d] = t.constants[o.a];
        else r[o.d] = T::broadcast(t.constants[o.a]);
        break;
      case TOp::copy: r[o.d] = r[o.a]; break;
      case TOp::add: r[o.d] = r[o.a] + r[o.b]; break;
      case TOp::sub: r[o.d] = r[o.a] - r[o.b]; break;
      case TOp::neg: r[o.d] = -r[o.a]; break;
      case TOp::mul: r[o.d] = r[o.a] * r[o.b]; break;
      case TOp::mul_distinct: {
        const T y = r[o.b];
        r[o.d] = r[o.a] * y;
        break;
      }
      case TOp::div: r[o.d] = r[o.a] / r[o.b]; break;
      case TOp::closed: r[o.d] = r[o.a].closed(); break;
      case TOp::sqrt: r[o.d] = math::sqrt(r[o.a]); break;
      case TOp::inversesqrt: r[o.d] = math::inversesqrt(r[o.a]); break;
      case TOp::max: r[o.d] = math::max(r[o.a], r[o.b]); break;
      case TOp::pow: r[o.d] = math::pow(r[o.a], r[o.b]); break;
      default:
        if constexpr (std::is_same_v<T, Interval>) {
          switch (o.op) {
            case TOp::min: r[o.d] = math::min(r[o.a], r[o.b]); break;
            case TOp::clamp: r[o.d] = math::clamp(r[o.a], r[o.b], r[o.c]); break;
            case TOp::abs: r[o.d] = math::abs(r[o.a]); break;
            case TOp::floor: r[o.d] = math::floor(r[o.a]); break;
            case TOp::ceil: r[o.d] = -math::floor(-r[o.a]); break;
            case TOp::fract: r[o.d] = math::fract(r[o.a]); break;
            case TOp::sin: r[o.d] = math::sin(r[o.a]); break;
            case TOp::cos: r[o.d] = math::cos(r[o.a]); break;
            case TOp::exp2: r[o.d] = math::exp2(r[o.a]); break;
            case TOp::log2: r[o.d] = math::log2(r[o.a]); break;
            case TOp::mix: r[o.d] = math::mix(r[o.a], r[o.b], r[o.c]); break;
            case TOp::smoothstep: r[o.d] = math::smoothstep(r[o.a], r[o.b], r[o.c]); break;
            case TOp::fmod: r[o.d] = r[o.a] - r[o.b] * math::floor(r[o.a] / r[o.b]); break;
            default: break;
          }
        }
        break;
    }
  }
}

// The opcodes Evaluator::exec models (the build refuses the others, with their place).
bool modelled(uint32_t op) {
  switch (op) {
    case spv::OpVariable: case spv::OpAccessChain: case spv::OpInBoundsAccessChain: case spv::OpLoad:
    case spv::OpStore: case spv::OpCopyObject: case spv::OpUndef: case spv::OpFAdd: case spv::OpFSub:
    case spv::OpFMul: case spv::OpFDiv: case spv::OpFNegate: case spv::OpFMod: case spv::OpVectorTimesScalar:
    case spv::OpDot: case spv::OpFOrdEqual: case spv::OpFOrdNotEqual: case spv::OpFOrdLessThan:
    case spv::OpFOrdGreaterThan: case spv::OpFOrdLessThanEqual: case spv::OpFOrdGreaterThanEqual:
    case spv::OpFUnordEqual: case spv::OpFUnordNotEqual: case spv::OpFUnordLessThan:
    case spv::OpFUnordGreaterThan: case spv::OpFUnordLessThanEqual: case spv::OpFUnordGreaterThanEqual:
    case spv::OpIsNan: case spv::OpIsInf: case spv::OpSelect: case spv::OpLogicalAnd: case spv::OpLogicalOr:
    case spv::OpLogicalEqual: case spv::OpLogicalNotEqual: case spv::OpLogicalNot: case spv::OpAny:
    case spv::OpAll: case spv::OpCompositeConstruct: case spv::OpCompositeExtract: case spv::OpCompositeInsert:
    case spv::OpVectorShuffle: case spv::OpVectorExtractDynamic: case spv::OpConvertSToF:
    case spv::OpConvertUToF: case spv::OpConvertFToS: case spv::OpConvertFToU: case spv::OpBitcast:
    case spv::OpIAdd: case spv::OpISub: case spv::OpIMul: case spv::OpUDiv: case spv::OpSDiv: case spv::OpUMod:
    case spv::OpSMod: case spv::OpSRem: case spv::OpShiftLeftLogical: case spv::OpShiftRightLogical:
    case spv::OpShiftRightArithmetic: case spv::OpBitwiseAnd: case spv::OpBitwiseOr: case spv::OpBitwiseXor:
    case spv::OpSNegate: case spv::OpNot: case spv::OpIEqual: case spv::OpINotEqual: case spv::OpULessThan:
    case spv::OpULessThanEqual: case spv::OpUGreaterThan: case spv::OpUGreaterThanEqual:
    case spv::OpSLessThan: case spv::OpSLessThanEqual: case spv::OpSGreaterThan:
    case spv::OpSGreaterThanEqual: case spv::OpExtInst: case spv::OpMatrixTimesVector:
    case spv::OpVectorTimesMatrix: case spv::OpMatrixTimesMatrix: case spv::OpMatrixTimesScalar:
    case spv::OpOuterProduct: case spv::OpTranspose:
      return true;
  }
  return false;
}

bool modelled_ext(uint32_t e) {
  switch (e) {
    case GLSLstd450FAbs: case GLSLstd450Floor: case GLSLstd450Ceil: case GLSLstd450Fract: case GLSLstd450Sin:
    case GLSLstd450Cos: case GLSLstd450Pow: case GLSLstd450Exp2: case GLSLstd450Log2: case GLSLstd450Sqrt:
    case GLSLstd450InverseSqrt: case GLSLstd450FMin: case GLSLstd450NMin: case GLSLstd450FMax:
    case GLSLstd450NMax: case GLSLstd450FClamp: case GLSLstd450NClamp: case GLSLstd450FMix:
    case GLSLstd450SmoothStep: case GLSLstd450Step: case GLSLstd450Fma: case GLSLstd450Length:
    case GLSLstd450Distance: case GLSLstd450Normalize: case GLSLstd450Cross: case GLSLstd450Reflect:
    case GLSLstd450FSign: case GLSLstd450SAbs: case GLSLstd450SSign: case GLSLstd450SMin: case GLSLstd450SMax:
    case GLSLstd450SClamp: case GLSLstd450UMin: case GLSLstd450UMax: case GLSLstd450UClamp:
      return true;
  }
  return false;
}

}  // namespace

Value ProgramData::undefined(uint32_t type_id) const {
  const TypeInfo& t = types.at(type_id);
  Value v;
  if (t.kind == Kind::composite) {
    v.kind = Kind::composite;
    for (uint32_t m : t.members) v.members.push_back(undefined(m));
    return v;
  }
  v.kind = t.kind;
  v.n = t.n;
  // An undefined float may be anything; an undefined boolean either.
  for (auto& f : v.f) f = Interval::anything(0);
  for (auto& b : v.b) b = kMaybe;
  return v;
}

namespace {

// Decodes the inlined module into ProgramData. Returns "" or the reason it is not derivable
// (without its place, which the caller adds).
struct Builder {
  ProgramData& p;
  HarnessBindings io;
  std::map<uint32_t, std::string> names;
  std::map<uint32_t, uint32_t> builtin_of;
  std::map<uint32_t, uint32_t> set_of, binding_of, array_stride_of;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> member_offset, member_matrix_stride;
  std::set<std::pair<uint32_t, uint32_t>> member_row_major;
  std::map<uint32_t, uint32_t> base_of;  // a pointer -> the variable its access chain starts from
  std::set<uint32_t> precise;
  uint32_t unmodelled_key = 0;  // the first instruction refused (opcode or kExtKey + GLSL number)
  std::string why;

  bool refuse(uint32_t key, std::string text) {
    if (why.empty()) {
      unmodelled_key = key;
      why = std::move(text);
    }
    return false;
  }

  Value constant_scalar(const TypeInfo& t, uint32_t bits) {
    Value v;
    v.kind = t.kind;
    v.n = 1;
    if (t.kind == Kind::floating) v.f[0] = Interval(double(std::bit_cast<float>(bits)));
    else v.i[0] = bits;
    return v;
  }

  // A load or store of a variable the evaluator has no contents for is refused when the
  // program is read, not per sample: a buffer with no uploaded data, a write to one.
  bool check_memory_access(const Inst& i) {
    auto base = [&](uint32_t id) {
      const auto it = base_of.find(id);
      return it != base_of.end() ? it->second : id;
    };
    if (i.op == spv::OpAccessChain || i.op == spv::OpInBoundsAccessChain) base_of[i.result] = base(i.a[0]);
    if (i.op != spv::OpLoad && i.op != spv::OpStore) return true;
    const uint32_t b = base(i.a[0]);
    if (b >= p.vars.size() || !p.vars[b].declared) return true;  // not a variable: the evaluator says so
    const Variable& v = p.vars[b];
    if (i.op == spv::OpStore && (v.role == VarRole::uploaded || v.role == VarRole::harness_in))
      return refuse(kVarKey + b, "a write to " + v.what());
    if (v.role != VarRole::other) return true;
    // A texture or sampler: the image instruction that takes it is what is refused.
    if (v.storage == spv::StorageClassUniformConstant) return true;
    const bool buffer = v.storage == spv::StorageClassUniform || v.storage == spv::StorageClassStorageBuffer;
    return refuse(kVarKey + b, (i.op == spv::OpLoad ? "a read of " : "a write to ") + v.what() +
                                   (buffer ? ", for which no uploaded data was given" : ", which the evaluator does not model"));
  }

  bool build(const std::vector<uint32_t>& words) {
    const auto insts = instructions_of(words);
    p.bound = words[3];
    p.initial.assign(p.bound, Value{});
    p.types.assign(p.bound, TypeInfo{});
    p.vars.assign(p.bound, Variable{});
    p.block_of.assign(p.bound, UINT32_MAX);
    Block* cur = nullptr;
    bool in_function = false;
    int functions = 0;
    for (const RawInst& in : insts) {
      const uint32_t* w = in.w;
      switch (in.op) {
        case spv::OpName:
          names[w[0]] = literal_string(w + 1, in.n - 1);
          continue;
        case spv::OpExtInstImport:
          if (literal_string(w + 1, in.n - 1) == "GLSL.std.450") p.glsl_set = w[0];
          continue;
        case spv::OpDecorate:
          if (w[1] == spv::DecorationBuiltIn) builtin_of[w[0]] = w[2];
          else if (w[1] == spv::DecorationDescriptorSet) set_of[w[0]] = w[2];
          else if (w[1] == spv::DecorationBinding) binding_of[w[0]] = w[2];
          else if (w[1] == spv::DecorationNoContraction) precise.insert(w[0]);
          else if (w[1] == spv::DecorationArrayStride) array_stride_of[w[0]] = w[2];
          continue;
        case spv::OpMemberDecorate:
          if (w[2] == spv::DecorationOffset) member_offset[{w[0], w[1]}] = w[3];
          else if (w[2] == spv::DecorationMatrixStride) member_matrix_stride[{w[0], w[1]}] = w[3];
          else if (w[2] == spv::DecorationRowMajor) member_row_major.insert({w[0], w[1]});
          continue;
        case spv::OpTypeVoid: case spv::OpTypeFunction:
          p.types[w[0]] = TypeInfo{};
          continue;
        case spv::OpTypeBool: p.types[w[0]] = TypeInfo{.kind = Kind::boolean, .shape = Shape::scalar}; continue;
        case spv::OpTypeInt:
          if (w[1] != 32) return refuse(in.op, "a " + std::to_string(w[1]) + "-bit integer type");
          p.types[w[0]] = TypeInfo{.kind = Kind::integer, .signed_int = w[2] != 0, .shape = Shape::scalar};
          continue;
        case spv::OpTypeFloat:
          if (w[1] != 32) return refuse(in.op, "a " + std::to_string(w[1]) + "-bit float type");
          p.types[w[0]] = TypeInfo{.kind = Kind::floating, .shape = Shape::scalar};
          continue;
        case spv::OpTypeVector: {
          TypeInfo t = p.types.at(w[1]);
          t.n = uint8_t(w[2]);
          t.vector = true;
          t.shape = Shape::vector;
          t.element = w[1];
          p.types[w[0]] = t;
          continue;
        }
        case spv::OpTypeMatrix: case spv::OpTypeArray: {
          TypeInfo t{.kind = Kind::composite, .shape = in.op == spv::OpTypeMatrix ? Shape::matrix : Shape::array};
          uint32_t count = w[2];
          if (in.op == spv::OpTypeArray) {
            const Value& len = p.initial.at(w[2]);
            if (len.kind != Kind::integer) return refuse(in.op, "an array whose length is not a constant");
            count = len.i[0];
            if (const auto it = array_stride_of.find(w[0]); it != array_stride_of.end()) t.array_stride = it->second;
          }
          if (count > 4096) return refuse(in.op, "an array of " + std::to_string(count) + " elements");
          t.members.assign(count, w[1]);
          t.element = w[1];
          p.types[w[0]] = t;
          continue;
        }
        case spv::OpTypeStruct: {
          TypeInfo t{.kind = Kind::composite, .shape = Shape::structure};
          t.members.assign(w + 1, w + in.n);
          for (uint32_t m = 0; m < t.members.size(); ++m) {
            const auto o = member_offset.find({w[0], m});
            const auto ms = member_matrix_stride.find({w[0], m});
            t.offsets.push_back(o != member_offset.end() ? o->second : 0);
            t.matrix_stride.push_back(ms != member_matrix_stride.end() ? ms->second : 0);
            t.row_major.push_back(member_row_major.count({w[0], m}) ? 1 : 0);
          }
          p.types[w[0]] = t;
          continue;
        }
        case spv::OpTypeRuntimeArray: {
          TypeInfo t{.shape = Shape::runtime_array, .element = w[1]};
          if (const auto it = array_stride_of.find(w[0]); it != array_stride_of.end()) t.array_stride = it->second;
          p.types[w[0]] = t;
          continue;
        }
        case spv::OpTypeImage: case spv::OpTypeSampler:
        case spv::OpTypeSampledImage: case spv::OpTypeAccelerationStructureKHR: case spv::OpTypeRayQueryKHR:
          p.types[w[0]] = TypeInfo{};
          continue;
        case spv::OpTypePointer:
          p.types[w[0]] = TypeInfo{.kind = Kind::pointer, .storage = w[1], .pointee = w[2]};
          continue;
        case spv::OpConstant: case spv::OpSpecConstant: {
          // A specialisation constant takes its default: the harness sets none.
          const TypeInfo& t = p.types.at(w[0]);
          if (t.kind != Kind::floating && t.kind != Kind::integer) return refuse(in.op, "a constant of an odd type");
          p.initial[w[1]] = constant_scalar(t, w[2]);
          continue;
        }
        case spv::OpConstantTrue: case spv::OpConstantFalse: case spv::OpSpecConstantTrue:
        case spv::OpSpecConstantFalse: {
          Value v;
          v.kind = Kind::boolean;
          v.n = 1;
          v.b[0] = (in.op == spv::OpConstantTrue || in.op == spv::OpSpecConstantTrue) ? kYes : kNo;
          p.initial[w[1]] = v;
          continue;
        }
        case spv::OpConstantComposite: case spv::OpSpecConstantComposite: {
          const TypeInfo& t = p.types.at(w[0]);
          Value v;
          if (t.vector) {
            v.kind = t.kind;
            v.n = t.n;
            for (uint32_t c = 0; c < t.n; ++c) {
              const Value& e = p.initial.at(w[2 + c]);
              v.f[c] = e.f[0];
              v.i[c] = e.i[0];
              v.b[c] = e.b[0];
            }
          } else {
            v.kind = Kind::composite;
            for (uint32_t k = 2; k < in.n; ++k) v.members.push_back(p.initial.at(w[k]));
          }
          p.initial[w[1]] = v;
          continue;
        }
        case spv::OpConstantNull: {
          Value v = p.undefined(w[0]);
          std::function<void(Value&)> zero = [&](Value& x) {
            for (auto& f : x.f) f = Interval(0.0);
            x.i.fill(0);
            x.b.fill(kNo);
            for (auto& m : x.members) zero(m);
          };
          zero(v);
          p.initial[w[1]] = v;
          continue;
        }
        case spv::OpVariable: {
          const TypeInfo& pt = p.types.at(w[0]);
          Variable v;
          v.type = pt.pointee;
          v.name = names.count(w[1]) ? names[w[1]] : std::string();
          if (set_of.count(w[1])) v.set = set_of[w[1]];
          if (binding_of.count(w[1])) v.binding = binding_of[w[1]];
          const uint32_t sc = w[2];
          if (sc == spv::StorageClassFunction) {
            v.role = VarRole::function;
          } else if (sc == spv::StorageClassInput) {
            const uint32_t b = builtin_of.count(w[1]) ? builtin_of[w[1]] : UINT32_MAX;
            v.builtin = b;
            if (b == spv::BuiltInGlobalInvocationId || b == spv::BuiltInNumWorkgroups ||
                b == spv::BuiltInLocalInvocationId || b == spv::BuiltInWorkgroupId ||
                b == spv::BuiltInLocalInvocationIndex)
              v.role = VarRole::input_builtin;
          } else if (sc == spv::StorageClassPushConstant) {
            v.role = VarRole::push;
          } else if (sc == spv::StorageClassStorageBuffer && v.set == io.set && v.binding == io.in) {
            v.role = VarRole::harness_in;
          } else if (sc == spv::StorageClassStorageBuffer && v.set == io.set && v.binding == io.out) {
            v.role = VarRole::harness_out;
          } else if ((sc == spv::StorageClassUniform || sc == spv::StorageClassStorageBuffer) && v.set && v.binding) {
            for (size_t k = 0; k < p.uploaded.size(); ++k)
              if (p.uploaded[k].set == *v.set && p.uploaded[k].binding == *v.binding &&
                  p.uploaded[k].uniform == (sc == spv::StorageClassUniform)) {
                v.role = VarRole::uploaded;
                v.buffer = k;
              }
          }
          v.storage = sc;
          v.declared = true;
          p.vars[w[1]] = v;
          if (!in_function) {
            Value ptr;
            ptr.kind = Kind::pointer;
            ptr.var = w[1];
            p.initial[w[1]] = ptr;
            if (sc == spv::StorageClassPrivate) return refuse(in.op, "a private variable " + v.name);
            continue;
          }
          break;  // a function variable: an instruction of its block
        }
        case spv::OpFunction:
          if (++functions > 1) return refuse(spv::OpFunctionCall, "a function that was not inlined");
          in_function = true;
          continue;
        case spv::OpFunctionParameter:
          return refuse(spv::OpFunctionCall, "a function that was not inlined");
        case spv::OpFunctionEnd:
          in_function = false;
          continue;
        case spv::OpLabel:
          p.block_of[w[0]] = p.blocks.size();
          p.blocks.push_back(Block{.label = w[0]});
          cur = &p.blocks.back();
          continue;
        case spv::OpSelectionMerge:
          cur->merge = w[0];
          continue;
        case spv::OpLoopMerge:
          cur->loop_merge = w[0];
          cur->continue_target = w[1];
          continue;
        case spv::OpBranch: case spv::OpBranchConditional: case spv::OpReturn: case spv::OpSwitch:
          cur->end = Inst{.op = in.op, .a = std::vector<uint32_t>(w, w + in.n)};
          continue;
        case spv::OpKill: case spv::OpUnreachable: case spv::OpReturnValue:
        case spv::OpTerminateInvocation:
          return refuse(in.op, op_name(in.op));
        case spv::OpSource: case spv::OpSourceExtension: case spv::OpSourceContinued: case spv::OpMemberName:
        case spv::OpString: case spv::OpLine: case spv::OpNoLine: case spv::OpCapability: case spv::OpExtension:
        case spv::OpMemoryModel: case spv::OpEntryPoint: case spv::OpExecutionMode: case spv::OpExecutionModeId:
        case spv::OpDecorationGroup: case spv::OpGroupDecorate: case spv::OpModuleProcessed:
          continue;
        default: break;
      }
      if (!in_function || !cur) {
        if (in.op == spv::OpExtInst) continue;  // a non-semantic debug instruction at module level
        return refuse(in.op, op_name(in.op) + " at module level");
      }
      // An instruction with a result type and a result, or OpStore.
      bool has_result = false, has_type = false;
      spv::HasResultAndType(spv::Op(in.op), &has_result, &has_type);
      Inst i;
      i.op = in.op;
      size_t k = 0;
      if (has_type) i.type = w[k++];
      if (has_result) i.result = w[k++];
      i.a.assign(w + k, w + in.n);
      i.precise = i.result && precise.count(i.result);
      if (in.op == spv::OpExtInst) {
        if (i.a[0] != p.glsl_set) return refuse(in.op, "an instruction of an extended set other than GLSL.std.450");
        if (!modelled_ext(i.a[1]))
          return refuse(kExtKey + i.a[1], std::string("GLSL.std.450 ") + glsl_std_450_name(i.a[1]) +
                                              " (no interval rule in the evaluator yet)");
      } else if (in.op == spv::OpPhi) {
        cur->phis.push_back(std::move(i));
        continue;
      } else if (!modelled(in.op)) {
        return refuse(in.op, op_name(in.op));
      }
      if (!check_memory_access(i)) return false;
      cur->body.push_back(std::move(i));
    }
    if (p.blocks.empty()) return refuse(spv::OpFunction, "a module without a function body");
    for (const Block& b : p.blocks)
      if (b.end.op == 0) return refuse(spv::OpLabel, "a block without a terminator");
    return true;
  }
};

}  // namespace

// GCC 12's -Wrestrict on "%" + std::to_string(...) of first_function_of, inlined here.
SC_GCC12_FALSE_POSITIVES_BEGIN
Program::Program(const std::vector<uint32_t>& spirv, HarnessBindings io, int in_width, int out_width,
                 const LibraryIndex* where, std::vector<UploadedBuffer> uploaded)
    : data_(std::make_unique<ProgramData>()), in_width_(in_width), out_width_(out_width) {
  data_->in_width = in_width;
  data_->out_width = out_width;
  data_->uploaded = std::move(uploaded);
  const std::vector<uint32_t> ssa = inlined_ssa(spirv);
  Builder b{*data_, io};
  if (b.build(ssa)) {
    data_->tape = Lowerer(*data_).lower();
    return;
  }
  // The place: the library function that held the first refused instruction before
  // inlining, and where the library defines it.
  std::string place;
  const auto first = first_function_of(spirv);
  if (const auto it = first.find(b.unmodelled_key); it != first.end()) {
    place = " in " + it->second;
    if (where)
      if (const auto defs = where->definitions(it->second); !defs.empty())
        place += " (" + defs.front().file + ":" + std::to_string(defs.front().line) + ")";
  }
  why_ = "not derivable: " + b.why + place;
}
SC_GCC12_FALSE_POSITIVES_END

Program::~Program() = default;
Program::Program(Program&&) noexcept = default;
Program& Program::operator=(Program&&) noexcept = default;

size_t Program::instructions() const {
  size_t n = 0;
  for (const Block& b : data_->blocks) n += b.phis.size() + b.body.size() + 1;
  return n;
}

bool Program::lowered() const { return data_->tape.valid; }
bool Program::on_lanes() const { return data_->tape.valid && data_->tape.lanes_ok; }
const std::string& Program::not_lowered() const { return data_->tape.why_not; }

namespace {
// The tape on the scalar for one sample, its registers on the stack where they fit.
void run_scalar(const Tape& t, const float* in, Interval* out) {
  constexpr size_t kStack = 512;
  Interval stack[kStack];
  std::vector<Interval> heap;
  Interval* r = stack;
  if (t.registers > kStack) {
    heap.resize(t.registers);
    r = heap.data();
  }
  run_tape(t, r, [in](uint32_t k) { return Interval(double(in[k])); });
  for (size_t k = 0; k < t.out.size(); ++k) out[k] = r[t.out[k]];
}
}  // namespace

size_t Program::evaluate(const float* in, size_t n, Interval* out, std::string* why) const {
  const size_t win = size_t(in_width_), wout = size_t(out_width_);
  size_t failed = 0;
  auto one = [&](size_t i) {
    const auto w = evaluate(in + i * win, out + i * wout);
    if (why) why[i] = w.value_or(std::string());
    failed += w.has_value();
  };
  size_t i = 0;
  if (derivable() && on_lanes()) {
    // kLanes samples at a time on IntervalLanes, at the CPU's lanes level (lanes::run); a
    // lane that leaves the lanes' mirrored path (IntervalLanes::slow) takes the scalar tape,
    // which it then equals, once the lanes are done: out of the level's inlined code.
    const Tape& t = data_->tape;
    std::vector<size_t> slow_samples;
    lanes::run([&](auto level) {
      using IntervalLanes = typename decltype(level)::IntervalLanes;
      constexpr int L = IntervalLanes::kLanes;
      std::vector<IntervalLanes> r(t.registers);
      for (; i + L <= n; i += L) {
        const float* x = in + i * win;
        run_tape(t, r.data(), [x, win](uint32_t k) {
          typename decltype(level)::F64 v;
          for (int l = 0; l < L; ++l) v[l] = double(x[size_t(l) * win + k]);
          return IntervalLanes::leaves(v);
        });
        for (int l = 0; l < L; ++l) {
          bool slow = false;
          for (size_t k = 0; k < wout; ++k) slow |= r[t.out[k]].is_slow(l);
          if (slow) {
            slow_samples.push_back(i + size_t(l));
            continue;
          }
          for (size_t k = 0; k < wout; ++k) out[(i + size_t(l)) * wout + k] = r[t.out[k]].lane(l);
          if (why) why[i + size_t(l)].clear();
        }
      }
    });
    for (const size_t s : slow_samples) one(s);
  }
  for (; i < n; ++i) one(i);
  return failed;
}

std::optional<std::string> Program::evaluate(const float* in, Interval* out) const {
  if (!derivable()) return why_;
  if (data_->tape.valid) {
    run_scalar(data_->tape, in, out);
    return std::nullopt;
  }
  return evaluate_walked(in, out);
}

std::optional<std::string> Program::evaluate_walked(const float* in, Interval* out) const {
  if (!derivable()) return why_;
  try {
    Evaluator e(*data_, in);
    std::vector<Interval> r;
    e.run_main(r);
    std::copy(r.begin(), r.end(), out);
    return std::nullopt;
  } catch (const NotDerivable& n) {
    return "not derivable: " + n.why;
  }
}

}  // namespace sc::derive
