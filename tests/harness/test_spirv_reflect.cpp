// The SPIR-V decoration reader (harness/compile/spirv_reflect.h), without a device: on a module
// assembled word by word here (so the test does not depend on what glslang emits), on
// modules glslang compiled from known std140 / std430 layouts, on malformed input, and the
// contract comparison's messages.
#include <gtest/gtest.h>

#include <cstring>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/compile/spirv_reflect.h"
#include "harness/core/warnings.h"

namespace sc::testing {
namespace {

using spirv::FieldLayout;
using spirv::Module;

// A minimal SPIR-V assembler: enough instructions for a struct in a uniform block.
struct Assembler {
  std::vector<uint32_t> words{0x07230203u, 0x00010500u, 0, 100, 0};
  void op(uint32_t opcode, std::vector<uint32_t> operands) {
    words.push_back(uint32_t(operands.size() + 1) << 16 | opcode);
    words.insert(words.end(), operands.begin(), operands.end());
  }
  SC_GCC12_FALSE_POSITIVES_BEGIN
  static std::vector<uint32_t> str(const std::string& s) {
    std::vector<uint32_t> w((s.size() + 4) / 4, 0);  // always room for the NUL
    std::memcpy(w.data(), s.data(), s.size());
    return w;
  }
  SC_GCC12_FALSE_POSITIVES_END
  void op_str(uint32_t opcode, std::vector<uint32_t> operands, const std::string& s) {
    const auto w = str(s);
    operands.insert(operands.end(), w.begin(), w.end());
    op(opcode, operands);
  }
};

// struct S { float a; vec4 b; mat3 c (row-major, stride 16); float d[4] (stride 16); uint64_t e; }
// in a Block `Blk { S s; }` variable `blk` at set 1, binding 7, Uniform.
std::vector<uint32_t> handmade_module() {
  Assembler a;
  enum : uint32_t { tFloat = 1, tVec4, tVec3, tMat3, tUint, c4, tArr, tU64, tS, tBlk, tPtr, vBlk };
  a.op_str(5, {tS}, "S");
  a.op_str(6, {tS, 0}, "a");
  a.op_str(6, {tS, 1}, "b");
  a.op_str(6, {tS, 2}, "c");
  a.op_str(6, {tS, 3}, "d");
  a.op_str(6, {tS, 4}, "e");
  a.op_str(5, {tBlk}, "Blk");
  a.op_str(5, {vBlk}, "blk");
  a.op(72, {tS, 0, 35, 0});
  a.op(72, {tS, 1, 35, 16});
  a.op(72, {tS, 2, 35, 32});
  a.op(72, {tS, 2, 4});        // RowMajor
  a.op(72, {tS, 2, 7, 16});    // MatrixStride 16
  a.op(72, {tS, 3, 35, 80});
  a.op(72, {tS, 4, 35, 144});
  a.op(71, {tArr, 6, 16});     // ArrayStride 16
  a.op(72, {tBlk, 0, 35, 0});
  a.op(71, {tBlk, 2});         // Block
  a.op(71, {vBlk, 34, 1});     // DescriptorSet 1
  a.op(71, {vBlk, 33, 7});     // Binding 7
  a.op(22, {tFloat, 32});
  a.op(23, {tVec4, tFloat, 4});
  a.op(23, {tVec3, tFloat, 3});
  a.op(24, {tMat3, tVec3, 3});
  a.op(21, {tUint, 32, 0});
  a.op(43, {tUint, c4, 4});
  a.op(28, {tArr, tFloat, c4});
  a.op(21, {tU64, 64, 0});
  a.op(30, {tS, tFloat, tVec4, tMat3, tArr, tU64});
  a.op(30, {tBlk, tS});
  a.op(32, {tPtr, 2, tBlk});
  a.op(59, {tPtr, vBlk, 2});
  return a.words;
}

TEST(SpirvReflect, reads_names_offsets_strides_and_types_of_a_handmade_module) {
  const Module m(handmade_module());
  const spirv::Struct* s = m.find_struct("S");
  ASSERT_NE(s, nullptr);
  EXPECT_FALSE(s->block);
  ASSERT_EQ(s->members.size(), 5u);
  const char* names[] = {"a", "b", "c", "d", "e"};
  const char* types[] = {"float", "vec4", "mat3", "float[4]", "uint64_t"};
  const uint32_t offsets[] = {0, 16, 32, 80, 144};
  const uint32_t sizes[] = {4, 16, 48, 64, 8};  // row-major mat3: 3 rows of stride 16
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(s->members[i].name, names[i]);
    EXPECT_EQ(s->members[i].type, types[i]);
    EXPECT_EQ(s->members[i].offset, offsets[i]);
    EXPECT_EQ(s->members[i].size, sizes[i]) << names[i];
  }
  EXPECT_TRUE(s->members[2].row_major);
  EXPECT_EQ(s->members[2].matrix_stride, 16u);
  EXPECT_EQ(s->members[3].array_stride, 16u);
  EXPECT_EQ(s->members[0].array_stride, 0u);
  const spirv::Struct* b = m.find_struct("Blk");
  ASSERT_NE(b, nullptr);
  EXPECT_TRUE(b->block);
  EXPECT_EQ(b->members[0].type, "S");
  EXPECT_EQ(b->members[0].size, 152u);  // the last member's end
  const spirv::Variable* v = m.find_binding(1, 7);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->name, "blk");
  EXPECT_EQ(v->type, "Blk");
  EXPECT_EQ(v->storage_class, 2u);
  EXPECT_EQ(m.find_binding(1, 6), nullptr);
}

// Layouts fixed by the GLSL rules (GLSL 4.60, sec. 7.6.2.2): in std140 an array of floats
// strides 16 and a struct rounds up to 16; in std430 the array strides 4; a vec3 is followed
// directly by a float in both.
TEST(SpirvReflect, reads_the_layouts_glslang_computes_for_std140_and_std430) {
  Compiler c({}, "off");
  const auto words = c.compile({"reflect layouts", R"(#version 460
layout(local_size_x = 1) in;
struct Inner { vec3 v; float f; };
layout(std140, set = 0, binding = 0) uniform U { vec3 a; float b; float arr[3]; Inner inner; mat2x3 m; double d; } u;
layout(std430, set = 0, binding = 1) buffer B { vec3 a; float b; float arr[3]; Inner inner[]; } sb;
layout(set = 2, binding = 3) uniform sampler2DArrayShadow shadow_tex;
layout(set = 2, binding = 4) uniform usamplerCube cube_tex;
void main() { sb.b = u.b + u.arr[1] + u.inner.f + u.m[0][0] + float(u.d) + sb.inner[0].f; })",
                                Stage::compute, {}});
  const Module m(words);
  const spirv::Struct* u = m.find_struct("U");
  ASSERT_NE(u, nullptr);
  EXPECT_TRUE(u->block);
  std::vector<std::pair<std::string, uint32_t>> got;
  for (const auto& x : u->members) got.emplace_back(x.name, *x.offset);
  EXPECT_EQ(got, (std::vector<std::pair<std::string, uint32_t>>{
                     {"a", 0}, {"b", 12}, {"arr", 16}, {"inner", 64}, {"m", 80}, {"d", 112}}));
  EXPECT_EQ(u->members[2].array_stride, 16u);
  EXPECT_EQ(u->members[2].size, 48u);
  EXPECT_EQ(u->members[3].type, "Inner");
  EXPECT_EQ(u->members[4].type, "mat2x3");
  EXPECT_EQ(u->members[4].matrix_stride, 16u);
  EXPECT_EQ(u->members[4].size, 32u);
  EXPECT_EQ(u->members[5].type, "double");
  const spirv::Struct* b = m.find_struct("B");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->members[2].offset, 16u);
  EXPECT_EQ(b->members[2].array_stride, 4u);
  EXPECT_EQ(b->members[3].offset, 32u);
  EXPECT_EQ(b->members[3].type, "Inner[]");
  EXPECT_EQ(b->members[3].array_stride, 16u);
  EXPECT_EQ(b->members[3].size, 0u);  // runtime array
  EXPECT_EQ(m.find_binding(2, 3)->type, "sampler2DArrayShadow");
  EXPECT_EQ(m.find_binding(2, 4)->type, "usamplerCube");
  EXPECT_EQ(m.find_binding(0, 1)->storage_class, 12u);  // StorageBuffer
}

TEST(SpirvReflect, malformed_modules_throw_with_the_word_where_reading_stopped) {
  auto message = [](std::vector<uint32_t> w) -> std::string {
    try {
      Module m(w);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_EQ(message({1, 2, 3}), "SPIR-V: 3 words, shorter than the 5-word header");
  EXPECT_EQ(message({0x03022307u, 0, 0, 0, 0}), "SPIR-V: word 0 is 0x3022307, not the magic number 0x07230203");
  auto w = handmade_module();
  w.resize(w.size() - 1);  // the last OpVariable loses its storage class
  EXPECT_NE(message(w).find("runs past the end of the module"), std::string::npos) << message(w);
  EXPECT_NE(message(w).find("opcode 59"), std::string::npos) << message(w);
  w = handmade_module();
  w.push_back(0);  // an instruction word with a word count of 0 would loop forever
  EXPECT_EQ(message(w), "SPIR-V: instruction at word " + std::to_string(w.size() - 1) + " has a word count of 0");
  w = handmade_module();
  w.push_back(1u << 16 | 59);  // OpVariable with no operands
  EXPECT_NE(message(w).find("lacks operand"), std::string::npos) << message(w);
}

TEST(SpirvReflect, compare_layout_names_the_first_wrong_field) {
  const Module m(handmade_module());
  const spirv::Struct& s = *m.find_struct("S");
  std::vector<FieldLayout> cpp{{"a", "float", 0, 4}, {"b", "vec4", 16, 16}, {"c", "mat3", 32, 48},
                               {"d", "float[4]", 80, 64}, {"e", "uint64_t", 144, 8}};
  EXPECT_EQ(spirv::compare_layout(s, cpp), "");
  auto with = [&](size_t i, FieldLayout f) {
    auto v = cpp;
    v[i] = f;
    return spirv::compare_layout(s, v);
  };
  EXPECT_EQ(with(1, {"b", "vec4", 20, 16}), "S.b: GLSL offset 16, C++ offsetof 20");
  EXPECT_EQ(with(2, {"c", "mat3", 32, 36}), "S.c: GLSL size 48 bytes, C++ sizeof 36");
  EXPECT_EQ(with(4, {"e", "uint", 144, 4}), "S.e: GLSL type uint64_t, C++ side expects uint");
  EXPECT_EQ(with(0, {"x", "float", 0, 4}), "S.x: the C++ field has no GLSL member of that name");
  auto fewer = cpp;
  fewer.pop_back();
  EXPECT_EQ(spirv::compare_layout(s, fewer), "S.e: GLSL member at offset 144 has no C++ field");
  // Two wrong fields: the first in table order is named.
  auto two = cpp;
  two[1].offset = 20;
  two[3].offset = 84;
  EXPECT_EQ(spirv::compare_layout(s, two), "S.b: GLSL offset 16, C++ offsetof 20");
}

}  // namespace
}  // namespace sc::testing
