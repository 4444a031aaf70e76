// A small reader of the layout decorations of a SPIR-V module, independent of Vulkan.
//
// It reads what the CPU-GPU contract depends on: the structs (with their OpName /
// OpMemberName names, every member's Offset, MatrixStride, RowMajor and the ArrayStride of
// its array types), the types spelled as GLSL would spell them ("mat4[4]", "uint64_t", ...),
// and the descriptor variables with their set and binding. glslang writes every layout it
// computed as these decorations, so comparing them with offsetof on the C++ side checks
// bindings.glsl against scene_data.h without a device (tests/test_bindings.cpp).
//
// Only the instructions named above are interpreted; everything else is skipped by its word
// count. A module that is not SPIR-V, or whose instructions run past its end, throws
// sc::Error naming the word where reading stopped.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace sc::spirv {

struct Member {
  std::string name;                   // OpMemberName; empty when the module has none
  std::string type;                   // GLSL spelling: "float", "vec4", "mat3", "mat4[4]"
  std::optional<uint32_t> offset;     // Offset decoration
  uint32_t matrix_stride = 0;         // MatrixStride (matrices and arrays of them), else 0
  bool row_major = false;
  uint32_t array_stride = 0;          // ArrayStride of the member's outermost array type
  // Bytes the member occupies under its decorations: scalars and vectors their components,
  // a matrix its columns (rows if row-major) times MatrixStride, an array its length times
  // ArrayStride, a struct its last member's end. 0 for runtime arrays and opaque types.
  uint32_t size = 0;
};

struct Struct {
  uint32_t id = 0;
  std::string name;                   // OpName: the GLSL struct or block name
  std::vector<Member> members;
  bool block = false;                 // Block (uniform / storage buffer block)
  // True when every member has an Offset: the struct is used in a buffer with an explicit
  // layout. glslang emits a second, undecorated copy of a struct that is also used as a
  // local variable; that one has no layout.
  bool has_layout() const;
};

struct Variable {
  uint32_t id = 0;
  std::string name;                   // OpName (empty for anonymous blocks)
  std::string type;                   // the pointee type, GLSL spelling (a block's name)
  uint32_t storage_class = 0;         // SPIR-V StorageClass: 2 Uniform, 12 StorageBuffer, ...
  std::optional<uint32_t> set, binding;
};

class Module {
 public:
  explicit Module(std::span<const uint32_t> words);

  const std::vector<Struct>& structs() const { return structs_; }
  const std::vector<Variable>& variables() const { return variables_; }
  // The struct named `name` that has a layout (see Struct::has_layout), else nullptr.
  const Struct* find_struct(const std::string& name) const;
  // The variable at (set, binding), else nullptr.
  const Variable* find_binding(uint32_t set, uint32_t binding) const;

 private:
  std::vector<Struct> structs_;
  std::vector<Variable> variables_;
};

// One field of the C++ side of the contract: its name, its type spelled as the GLSL
// declaration must spell it, offsetof and sizeof.
struct FieldLayout {
  std::string name;
  std::string type;
  uint32_t offset = 0;
  uint32_t size = 0;
};

// Compares a struct of the module with the C++ table, field by field in table order: each
// field must exist in the GLSL struct under its name, with the same type, offset and size,
// and the GLSL struct must have no member the table lacks. Returns "" when all match, else
// one line naming the first wrong field with both values, e.g.
//   "GlobalUBO.cascade_texel_world_size: GLSL offset 640, C++ offsetof 628"
std::string compare_layout(const Struct& glsl, const std::vector<FieldLayout>& cpp);

// The SPIR-V validator (SPIRV-Tools, spvtools::SpirvTools) for the Vulkan 1.2 environment,
// the harness compiler's target (SPIR-V 1.5; ray-tracing stages need 1.4). "" when the module
// is valid, else the validator's messages, one per line. For stages no local driver can run
// (ray tracing on lavapipe) this is the strongest check available without a device.
std::string validate_vulkan_1_2(std::span<const uint32_t> words);

}  // namespace sc::spirv
