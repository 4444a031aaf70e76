// "Function under test" declarations, read by ctest and by `shaderconf run` alike.
//
// A function of the library is declared once: its GLSL signature, its input domain and its
// reference (a generic lambda over the reference port, run in double and on the Interval
// scalar); the library file is the one the judged library defines it in (place(),
// harness/registry/placement.h). The kernel is generated from the signature, so a new
// function costs a few lines in suite/<file>.cpp and appears in both places.
#pragma once

#include <functional>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/compile/kernel_source.h"
#include "harness/judge/domain.h"
#include "harness/judge/judge.h"

namespace sc {

class Context;
class Compiler;

// Data a kernel reads through the library's own declarations, e.g. GlobalUBO at set 0,
// binding 0 filled from the C++ struct of scene_data.h.
struct BoundData {
  uint32_t set = 0, binding = 0;
  bool uniform = true;            // uniform buffer; false: storage buffer
  std::vector<std::byte> bytes;
};

struct FunctionUnderTest;

// What a check that needs no device (ContractRow::check) runs with: the compiler (the library
// root of the run), the Judgement it records every value into, and the function as the judged
// library places it (its file, prerequisite includes and defines there).
struct SceneCheck {
  Compiler& compiler;
  Judgement& into;
  const FunctionUnderTest& f;
  // A compute kernel of `body` (its declarations and main()) after the function's library
  // file and prerequisites, as placed in the judged library, with the function's defines:
  // the renderer's rand_pt lives in rt/pt_common.glsl, this repository's in
  // rt/pt_sampling.glsl, and the scene's kernel includes whichever the library has. Its roots
  // are the body's names, so the included files keep only what it uses (ShaderSource::roots).
  ShaderSource kernel(const std::string& name, const std::string& body) const;
};

// What a scene function (SceneKernels::run, ContractRow::run) runs with: the same, and the
// device. Made as SceneRun{{compiler, into, f}, ctx}.
struct SceneRun : SceneCheck {
  Context& ctx;
};

using SceneFn = std::function<void(const SceneRun&)>;
using CheckFn = std::function<void(const SceneCheck&)>;

// Work a run does ahead for a scene function, on a low-priority thread from the moment the
// device is made (harness/run/run_session.cpp), in the time the functions before it leave a
// core idle (issue 30): the scenes' allowed sets, which need no GPU value, only the device's
// limits, and which the scene then finds kept (suite/scenes/set_memo.h). It changes no result:
// whatever it leaves undone, or fails at, the function computes itself as before.
using WorkAhead = std::function<void(const Context& ctx)>;

// What only a generated kernel has: a grid of floats through a compute kernel generated from
// the signature, read back and judged on the CPU.
struct GeneratedKernel {
  std::string call;                     // GLSL expression; default function(params...)
  // GLSL placed after the includes, before main(): wrappers for functions with out
  // parameters or integer arguments, e.g.
  //   vec2 sc_select_cascade(float d) { float b; int c = select_cascade(d, b); return vec2(c, b); }
  // used through `call`. The kernel's inputs and outputs are floats.
  std::string preamble;
  std::function<Domain()> domain;
  std::function<std::vector<BoundData>()> bound;  // optional: buffers the library declares
  JudgeFn judge;                        // empty: judged by the derived reference alone
  // Optional, lavapipe only: the float port in the written order against a kernel built with
  // SignedZeroInfNanPreserve (strict_with in harness/judge/judge.h).
  JudgeFn strict;
  ValueFn values;                       // the port's value of one sample, in Real
  // Optional: the work of `judge` and `strict` that needs no GPU value, done ahead (PrepareFn
  // in harness/judge/judge.h; a port's declaration sets both). The run's first function is
  // prepared while the Vulkan instance and device are made.
  PrepareFn prepare, prepare_strict;
};

// A function that a grid of floats through a generated compute kernel cannot exercise: one
// that samples shadow maps or textures, runs in the fragment stage (derivatives,
// gl_FragCoord) or reads through device addresses. `run` makes its own kernels over its own
// scenes and judges every value into SceneRun::into, as a generated kernel's judge does; the
// declaration's `params` then name the inputs each recorded value carries (for the failure
// message) and `result` its components. The kernel_source of the declaration still stands for
// the function's includes (affected tests). No domain, no strict judge, nothing derived.
struct SceneKernels {
  SceneFn run;
  WorkAhead ahead;  // optional
};

// A contract row (suite/bindings.cpp): the declaration's `function` names the block or struct
// `run` checks against the C++ side, and it is placed in the file that declares that name
// rather than one that defines a function of it. Run as a scene is; or, where it needs no
// device (reflection of the SPIR-V alone), as `check`: a run's first function of that kind is
// then judged while the Vulkan device is made (SuiteRunner::prepare). One of the two is set.
struct ContractRow {
  SceneFn run;
  CheckFn check;
};

struct FunctionUnderTest {
  std::string function;                 // the GLSL name, e.g. "D_GGX"
  // Statistics in absolute error below this magnitude (Judgement::abs_floor); verdicts are
  // unaffected. 1 for unit-vector components and [0, 1] quantities.
  double abs_floor = 0;
  // The library file, relative to the root ("common/brdf.glsl"): never declared, filled by
  // place() (harness/registry/placement.h) where the judged library defines the function.
  std::string file;
  std::vector<Param> params;
  std::string result;                   // GLSL result type
  std::vector<std::string> includes;    // prerequisites included before `file`
  std::string domain_note;              // what the inputs cover, for the reader of a failure
  // A stable identifier for test names: "D_GGX"; overloads get a suffix in `id`.
  std::string id;
  // Macros defined at the top of the kernel, before the includes, e.g. HIMALAYA_STAGE_FREE
  // (shadow.glsl without its fragment-only functions) or HIMALAYA_BINDLESS_CAPACITY
  // (bindings.glsl's bindless arrays sized for a device without descriptor indexing).
  std::vector<std::pair<std::string, std::string>> defines;
  // Results that are fractions of a turn (fract of a phase, noise.glsl): x and x + 1 are the
  // same value. The derived reference does not hold such a port against the code's sets
  // (harness/run/derived_judge.cpp says why); its judge compares on the circle.
  bool circular = false;
  // What it is, and what only that kind has.
  std::variant<GeneratedKernel, SceneKernels, ContractRow> kind;

  // The generated kernel's part; null for a scene function or a contract row.
  const GeneratedKernel* generated() const { return std::get_if<GeneratedKernel>(&kind); }
  GeneratedKernel* generated() { return std::get_if<GeneratedKernel>(&kind); }
  // The same where only a generated kernel can go on: throws for the other kinds.
  const GeneratedKernel& kernel() const;

  int input_width() const;
  int output_width() const;
  std::vector<std::string> input_names() const;  // one per float: "NdotH", "F0.x", ...
  const std::string& name() const { return id.empty() ? function : id; }
  KernelInterface kernel_interface() const;  // what its generated kernel is made of
  // The library functions its generated kernel calls: its own, and what `call` and
  // `preamble` name (ShaderSource::roots; mutate's observers).
  std::set<std::string> kernel_roots() const;
};

class Registry {
 public:
  static Registry& global();
  void add(FunctionUnderTest f);
  const std::vector<FunctionUnderTest>& functions() const { return functions_; }
  // Comma-separated glob patterns, matched against the id, the GLSL name and the file the
  // library `library` judges places it in (placed_file, harness/registry/placement.h).
  std::vector<const FunctionUnderTest*> match(const std::string& filter, const Compiler& library) const;
  // The patterns of `filter` that select no function (a typo beside good patterns).
  std::vector<std::string> unmatched(const std::string& filter, const Compiler& library) const;
  const FunctionUnderTest* find(const std::string& id) const;

 private:
  std::vector<FunctionUnderTest> functions_;
};

// The compute kernel of a function under test: reads its arguments from binding 0, writes
// its result to binding 1, one invocation per sample.
// strict: with the SignedZeroInfNanPreserve execution mode, under which lavapipe evaluates as
// written (../shared/docs/lavapipe.md).
// io: where its inputs and outputs are bound (free_harness_bindings).
std::string kernel_source(const FunctionUnderTest& f, bool strict = false, HarnessBindings io = {});
// The same kernel as a ray-generation shader (devices with ray-tracing pipelines,
// harness/vulkan/raytracing.h): sample gl_LaunchIDEXT.x + gl_LaunchIDEXT.y * gl_LaunchSizeEXT.x, the
// same bindings and push constants.
std::string raygen_kernel_source(const FunctionUnderTest& f);
// The compute kernel of a function as the runner compiles it: kernel_source with its roots, so
// that a file written for ray-tracing stages keeps only what the function uses.
ShaderSource kernel_shader(const FunctionUnderTest& f, bool strict = false, HarnessBindings io = {});
// Where the kernel of `f` binds its inputs and outputs in the library `compiler` judges.
HarnessBindings harness_bindings(const FunctionUnderTest& f, const Compiler& compiler);

}  // namespace sc

#define SC_CONCAT_(a, b) a##b
#define SC_CONCAT(a, b) SC_CONCAT_(a, b)
// Registers a FunctionUnderTest at static initialisation (suite/ is an object library, so
// nothing here is dropped by the linker).
#define SC_REGISTER_FUNCTION(...)                                        \
  static const bool SC_CONCAT(sc_registered_, __LINE__) [[maybe_unused]] = \
      (::sc::Registry::global().add(__VA_ARGS__), true)
