// The text of a generated kernel: the library file of a function under test included, its
// arguments read from the harness's input buffer, the call, the result written out. In the
// compilation layer: it is GLSL made from a declaration, and needs neither the judge nor
// Vulkan.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace sc {

struct Param {
  std::string type;  // "float", "vec2", "vec3", "vec4"
  std::string name;
};
int components_of(const std::string& glsl_type);  // float 1, vec3 3, ...

// The descriptor set of a generated kernel's own inputs (binding 0) and outputs (binding 1):
// set 0 belongs to bindings.glsl, sets 1 and 2 to its textures, and Vulkan guarantees only
// four sets (maxBoundDescriptorSets >= 4). pt_common.glsl's Sobol table shares set 3 at
// binding 3.
inline constexpr uint32_t kHarnessSet = 3;

// Where a generated kernel's inputs and outputs are bound: set 3, bindings 0 and 1 unless the
// library itself declares one of those (a renderer's pass data in set 3), then the two lowest
// bindings of set 3 that the library's files leave free.
struct HarnessBindings {
  uint32_t set = kHarnessSet, in = 0, out = 1;
};
HarnessBindings free_harness_bindings(const std::set<std::pair<uint32_t, uint32_t>>& declared);

// What a generated kernel is made of (FunctionUnderTest::kernel_interface()).
struct KernelInterface {
  const std::string& function;
  const std::string& file;                // library file, relative to the root
  const std::vector<Param>& params;
  const std::string& result;
  const std::vector<std::string>& includes;  // prerequisites included before `file`
  const std::string& call;                // the GLSL expression; empty: function(params...)
  const std::string& preamble;
  const std::vector<std::pair<std::string, std::string>>& defines;
  // A scene function: its kernels are its own, and this text only stands for what they
  // include (the SPIR-V cache key and `affected` read its includes).
  bool stands_for_includes = false;
  HarnessBindings io;
};

enum class KernelStage {
  compute,         // a compute shader of 256-wide workgroups
  strict_compute,  // the same with SignedZeroInfNanPreserve (the strict judge, lavapipe.md)
  raygen,          // a ray-generation shader, one launch index per sample
};
std::string generated_kernel(const KernelInterface& f, KernelStage stage);

}  // namespace sc
