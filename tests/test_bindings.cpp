// glsl/common/bindings.glsl against reference/common/bindings.h and reference/common/bindings.h,
// the CPU-GPU contract, verified three ways:
//   (a) the static_asserts in the headers (sizes and every offset of the interface page);
//   (b) reflection: the Offset / MatrixStride / ArrayStride decorations glslang wrote for
//       bindings.glsl, member by member against a C++ table of (name, type, offsetof, sizeof);
//   (c) the GPU: each C++ struct filled with a distinct value per scalar, uploaded as its raw
//       bytes, every field read back through the GLSL declaration by a generated kernel and
//       compared with what C++ reads through its own member.
// A test-local copy of a struct with one field moved shows that (b) and (c) each catch it.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <functional>
#include <sstream>

#include "harness/core/error.h"
#include "harness/run/suite_runner.h"
#include "harness/vulkan/compute.h"
#include "harness/compile/spirv_reflect.h"
#include "reference/common/bindings.h"
#include "suite/bindings.h"
#include "tests/gpu_test.h"
#include "harness/core/warnings.h"

namespace sc::testing {
namespace {

using namespace sc::contract;  // the C++ side of the contract as tables (suite/bindings.h)


// ---- Test-local copies with one field moved ----------------------------------------------

// GlobalUniformData without the std140 gap after shadow_distance_fade_width (the classic slip:
// a vec4 after a float in std140 starts at the next 16-byte boundary); the 12 bytes are moved
// to the end so that the size still matches. From cascade_texel_world_size on every field
// sits 12 bytes early.
struct ShiftedGlobal {
  glm::mat4 view, projection, view_projection, inv_view_projection;
  glm::vec4 camera_position_and_exposure;
  glm::vec2 screen_size;
  float time;
  uint32_t directional_light_count;
  float ibl_intensity;
  uint32_t irradiance_cubemap_index, prefiltered_cubemap_index, brdf_lut_index, prefiltered_mip_count,
      skybox_cubemap_index;
  float ibl_rotation_sin, ibl_rotation_cos;
  uint32_t debug_render_mode, feature_flags, shadow_cascade_count;
  float shadow_normal_offset, shadow_texel_size, shadow_max_distance, shadow_blend_width;
  uint32_t shadow_pcf_radius;
  glm::mat4 cascade_view_proj[MAX_SHADOW_CASCADES];
  glm::vec4 cascade_splits;
  float shadow_distance_fade_width;
  glm::vec4 cascade_texel_world_size;  // 628: the gap is missing
  uint32_t shadow_mode, pcss_flags, pcss_blocker_samples, pcss_pcf_samples;
  glm::vec4 cascade_light_size_uv, cascade_pcss_scale, cascade_uv_scale_y;
  glm::mat4 inv_projection, prev_view_projection;
  uint32_t frame_index, ao_so_mode;
  uint32_t _padding1[2];
  glm::mat4 inv_view;
  float _moved_padding[3];
};
static_assert(sizeof(ShiftedGlobal) == sizeof(GlobalUniformData));
static_assert(offsetof(ShiftedGlobal, cascade_texel_world_size) == 628);

// GPUInstanceData with a tightly packed glm::mat3 (36 bytes) as the normal matrix, padded to
// 128 at the end: the std430 mat3 has 16-byte column stride, so the last two columns and
// material_index are read from the wrong place.
struct PackedMat3Instance {
  glm::mat4 model;
  glm::mat3 normal_matrix;
  uint32_t material_index;
  uint32_t _padding0, _padding1, _padding2;
  uint32_t _tail[3];
};
static_assert(sizeof(PackedMat3Instance) == 128);

// ---- The kernels -------------------------------------------------------------------------

// A compute kernel that includes bindings.glsl (with `defines`) and writes every word's
// expression to a uint output at set 3 = kHarnessSet, binding 0.
// (uint64_t fields exist only with HIMALAYA_RT, under which bindings.glsl enables 64-bit types.)
std::string copy_kernel(const std::vector<Word>& w) {
  return "#version 460\n#include \"common/bindings.glsl\"\n" + copy_kernel_body(w);
}

// Compares the GPU's words with the C++ words: "" when all equal, else the first differing
// word's GLSL expression, both values, and how many words differ.
std::string compare_words(const std::vector<Word>& expected, std::span<const uint32_t> gpu) {
  size_t bad = 0;
  std::ostringstream first;
  for (size_t i = 0; i < expected.size(); ++i) {
    if (gpu[i] == expected[i].cpp) continue;
    if (bad++ == 0)
      first << expected[i].glsl << ": GPU read 0x" << std::hex << gpu[i] << ", C++ wrote 0x" << expected[i].cpp
            << std::dec;
  }
  if (!bad) return "";
  first << " (" << bad << " of " << expected.size() << " words differ)";
  return first.str();
}

// Runs the copy kernel over the uploads (set 0) and compares.
std::string round_trip(Compiler& with, const std::vector<Word>& expected, const std::vector<Upload>& uploads,
                       const std::vector<std::pair<std::string, std::string>>& defines = {}) {
  const auto spirv = with.compile({"kernel bindings round trip", copy_kernel(expected), Stage::compute, defines});
  std::vector<Buffer> buffers;
  buffers.reserve(uploads.size() + 1);
  std::vector<BufferBinding> bindings;
  for (const auto& u : uploads) {
    buffers.push_back(u.uniform ? uniform_buffer(gpu(), u.bytes.size())
                                : Buffer(gpu(), u.bytes.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
    std::memcpy(buffers.back().data(), u.bytes.data(), u.bytes.size());
    bindings.push_back({u.binding, &buffers.back(), u.uniform, 0});
  }
  buffers.push_back(storage_buffer<uint32_t>(gpu(), expected.size()));
  for (auto& x : buffers.back().as<uint32_t>()) x = 0xfefefefeu;
  bindings.push_back({0, &buffers.back(), false, kHarnessSet});
  ComputeKernel k(gpu(), "bindings round trip", spirv, bindings, 0, 1);
  k.run(1);
  return compare_words(expected, buffers.back().as<uint32_t>());
}

std::vector<uint32_t> compile_raster_module() {
  return compiler().compile({"kernel bindings reflection", copy_kernel(RasterData().words()), Stage::compute, {}});
}

// The ray-tracing block compiled in a ray generation shader, the stage it is written for.
std::vector<uint32_t> compile_rt_module() {
  return compiler().compile({"raygen bindings reflection",
                             "#version 460\n#include \"common/bindings.glsl\"\n"
                             "void main() { }\n",
                             Stage::raygen, {{"HIMALAYA_RT", ""}}});
}

// ---- (b) reflection ----------------------------------------------------------------------

class BindingsReflection : public ::testing::Test {};

TEST_F(BindingsReflection, GlobalUBO_matches_GlobalUniformData) {
  const spirv::Module m(compile_raster_module());
  const spirv::Struct* s = m.find_struct("GlobalUBO");
  ASSERT_NE(s, nullptr);
  EXPECT_TRUE(s->block);
  EXPECT_EQ(spirv::compare_layout(*s, layout_of(global_fields())), "");
  EXPECT_EQ(s->members.back().offset.value_or(0) + s->members.back().size, sizeof(GlobalUniformData));
  // Every matrix of a std140 block is column-major with 16-byte columns; the array of
  // cascade matrices strides one mat4.
  for (const auto& mem : s->members) {
    if (mem.type.rfind("mat4", 0) != 0) continue;
    EXPECT_EQ(mem.matrix_stride, 16u) << mem.name;
    EXPECT_FALSE(mem.row_major) << mem.name;
  }
  const auto it = std::find_if(s->members.begin(), s->members.end(),
                               [](const spirv::Member& x) { return x.name == "cascade_view_proj"; });
  ASSERT_NE(it, s->members.end());
  EXPECT_EQ(it->array_stride, 64u);
}

TEST_F(BindingsReflection, storage_buffer_elements_match_the_cpp_structs) {
  const spirv::Module m(compile_raster_module());
  struct Case { const char* glsl; std::vector<spirv::FieldLayout> cpp; const char* block; uint32_t stride; };
  const Case cases[] = {
      {"GPUDirectionalLight", layout_of(light_fields()), "DirectionalLightBuffer", sizeof(GPUDirectionalLight)},
      {"GPUMaterialData", layout_of(material_fields()), "MaterialBuffer", sizeof(GPUMaterialData)},
      {"GPUInstanceData", layout_of(instance_fields()), "InstanceBuffer", sizeof(GPUInstanceData)},
  };
  for (const auto& c : cases) {
    const spirv::Struct* s = m.find_struct(c.glsl);
    ASSERT_NE(s, nullptr) << c.glsl;
    EXPECT_EQ(spirv::compare_layout(*s, c.cpp), "");
    // The runtime array of the buffer block strides exactly sizeof(C++ struct).
    const spirv::Struct* b = m.find_struct(c.block);
    ASSERT_NE(b, nullptr) << c.block;
    ASSERT_EQ(b->members.size(), 1u) << c.block;
    EXPECT_EQ(b->members[0].type, std::string(c.glsl) + "[]");
    EXPECT_EQ(b->members[0].array_stride, c.stride) << c.block;
  }
  const spirv::Struct* inst = m.find_struct("GPUInstanceData");
  EXPECT_EQ(inst->members[1].matrix_stride, 16u) << "std430 mat3 columns are vec4-aligned";
}

TEST_F(BindingsReflection, descriptor_sets_and_bindings) {
  const spirv::Module m(compile_raster_module());
  constexpr uint32_t kUniform = 2, kStorageBuffer = 12, kUniformConstant = 0;
  struct Case { uint32_t set, binding; std::string type; uint32_t storage; };
  const Case cases[] = {
      {0, 0, "GlobalUBO", kUniform},
      {0, 1, "DirectionalLightBuffer", kStorageBuffer},
      {0, 2, "MaterialBuffer", kStorageBuffer},
      {0, 3, "InstanceBuffer", kStorageBuffer},
      // Unsized: the harness gives them kBindlessElements elements (the renderer's non-uniform
      // indexing makes them runtime arrays, see the bindless test below).
      {1, 0, "sampler2D[" + std::to_string(kBindlessElements) + "]", kUniformConstant},
      {1, 1, "samplerCube[" + std::to_string(kBindlessElements) + "]", kUniformConstant},
      {2, 0, "sampler2D", kUniformConstant},
      {2, 1, "sampler2D", kUniformConstant},
      {2, 2, "sampler2D", kUniformConstant},
      {2, 3, "sampler2D", kUniformConstant},
      {2, 4, "sampler2D", kUniformConstant},
      {2, 5, "sampler2DArrayShadow", kUniformConstant},
      {2, 6, "sampler2DArray", kUniformConstant},
  };
  for (const auto& c : cases) {
    const spirv::Variable* v = m.find_binding(c.set, c.binding);
    ASSERT_NE(v, nullptr) << "set " << c.set << " binding " << c.binding;
    EXPECT_EQ(v->type, c.type) << "set " << c.set << " binding " << c.binding;
    EXPECT_EQ(v->storage_class, c.storage) << "set " << c.set << " binding " << c.binding;
  }
  EXPECT_EQ(m.find_binding(2, 5)->name, "rt_shadow_map");
  EXPECT_EQ(m.find_binding(2, 6)->name, "rt_shadow_map_depth");
  EXPECT_EQ(m.find_binding(0, 4), nullptr) << "tlas exists only with HIMALAYA_RT";
}

TEST_F(BindingsReflection, ray_tracing_block_matches_the_cpp_structs) {
  const spirv::Module m(compile_rt_module());
  const spirv::Struct* g = m.find_struct("GeometryInfo");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(spirv::compare_layout(*g, layout_of(geometry_fields())), "");
  const spirv::Struct* gb = m.find_struct("GeometryInfoBuffer");
  ASSERT_NE(gb, nullptr);
  EXPECT_EQ(gb->members[0].array_stride, sizeof(GPUGeometryInfo));
  const spirv::Struct* e = m.find_struct("EnvAliasEntry");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(spirv::compare_layout(*e, layout_of(alias_entry_fields())), "");
  const spirv::Struct* t = m.find_struct("EnvAliasTable");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->members.size(), 3u);
  EXPECT_EQ(t->members[0].name, "total_luminance");
  EXPECT_EQ(t->members[0].offset, offsetof(GPUEnvAliasTableHeader, total_luminance));
  EXPECT_EQ(t->members[1].name, "entry_count");
  EXPECT_EQ(t->members[1].offset, offsetof(GPUEnvAliasTableHeader, entry_count));
  EXPECT_EQ(t->members[2].name, "entries");
  EXPECT_EQ(t->members[2].offset, sizeof(GPUEnvAliasTableHeader));
  EXPECT_EQ(t->members[2].array_stride, sizeof(GPUEnvAliasEntry));
  const spirv::Variable* tlas = m.find_binding(0, 4);
  ASSERT_NE(tlas, nullptr);
  EXPECT_EQ(tlas->type, "accelerationStructureEXT");
  EXPECT_EQ(tlas->name, "tlas");
  ASSERT_NE(m.find_binding(0, 5), nullptr);
  EXPECT_EQ(m.find_binding(0, 5)->type, "GeometryInfoBuffer");
  ASSERT_NE(m.find_binding(0, 6), nullptr);
  EXPECT_EQ(m.find_binding(0, 6)->type, "EnvAliasTable");
}

// Without the define, bindings.glsl declares the bindless arrays unsized, as the renderer
// does (a runtime descriptor array once indexed with nonuniformEXT); the harness compiles
// every library file with such arrays given kBindlessElements elements and nonuniformEXT as the identity
// (fixed_descriptor_arrays, harness/compile/glsl_source.h), so lavapipe, which has no
// runtimeDescriptorArray, can create the kernel. With HIMALAYA_BINDLESS_CAPACITY the file
// sizes them itself.
TEST_F(BindingsReflection, bindless_arrays_get_several_elements_or_the_capacity_the_library_gives) {
  const std::string body =
      "#version 460\n#include \"common/bindings.glsl\"\nlayout(local_size_x = 1) in;\n"
      "layout(std430, set = 3, binding = 0) writeonly buffer O { vec4 o[]; };\n"
      "void main() {\n"
      "    o[0] = texture(textures[nonuniformEXT(materials[gl_LocalInvocationIndex].base_color_tex)], vec2(0.5))\n"
      "         + texture(cubemaps[nonuniformEXT(global.skybox_cubemap_index)], vec3(1.0));\n"
      "}\n";
  const spirv::Module renderer(compiler().compile({"bindless renderer", body, Stage::compute, {}}));
  const std::string n = std::to_string(kBindlessElements);
  EXPECT_EQ(renderer.find_binding(1, 0)->type, "sampler2D[" + n + "]");
  EXPECT_EQ(renderer.find_binding(1, 1)->type, "samplerCube[" + n + "]");
  const spirv::Module harness(
      compiler().compile({"bindless harness", body, Stage::compute, {{"HIMALAYA_BINDLESS_CAPACITY", "16"}}}));
  EXPECT_EQ(harness.find_binding(1, 0)->type, "sampler2D[16]");
  EXPECT_EQ(harness.find_binding(1, 1)->type, "samplerCube[16]");
}

// (b) catches a moved field: the message names the first wrong field with both offsets.
TEST_F(BindingsReflection, a_moved_cpp_field_is_named_with_both_offsets) {
  const spirv::Module m(compile_raster_module());
  EXPECT_EQ(spirv::compare_layout(*m.find_struct("GlobalUBO"), layout_of(SC_GLOBAL_FIELDS(ShiftedGlobal))),
            "GlobalUBO.cascade_texel_world_size: GLSL offset 640, C++ offsetof 628");
  EXPECT_EQ(spirv::compare_layout(*m.find_struct("GPUInstanceData"), layout_of(SC_INSTANCE_FIELDS(PackedMat3Instance))),
            "GPUInstanceData.normal_matrix: GLSL size 48 bytes, C++ sizeof 36");
}

// The contract rows' comparison (compare_struct, suite/bindings.h) on a tree that names its
// padding otherwise (issue 26): padding meets the member at its offset whatever its name, and
// only a difference of type is a finding, naming both sides' names; a field both sides name is
// still matched by name, so a moved field and two fields swapped stay findings.
TEST_F(BindingsReflection, padding_is_matched_by_offset_and_type_not_by_its_name) {
  ScratchLibrary lib;
  lib.replace("common/bindings.glsl", "uint _padding0;", "uint pad0;");
  lib.replace("common/bindings.glsl", "uint _padding1;", "float reserved1;");
  lib.replace("common/bindings.glsl", "uint  _padding;  ", "uint  reserved;  ");
  // frame_index and ao_so_mode swapped on the GLSL side: the same type at each offset.
  lib.replace("common/bindings.glsl", "uint  frame_index; ", "uint  sc_swap_a; ");
  lib.replace("common/bindings.glsl", "uint  ao_so_mode;  ", "uint  frame_index; ");
  lib.replace("common/bindings.glsl", "uint  sc_swap_a; ", "uint  ao_so_mode;  ");
  Compiler scratch(lib.root());
  const spirv::Module m(scratch.compile({"declarations", "#version 460\n#include \"common/bindings.glsl\"\n"
                                         "layout(local_size_x = 1) in;\nvoid main() {}\n", Stage::compute, {}}));
  std::vector<std::string> findings;
  size_t checks = 0;
  const Check check = [&](double glsl, double cpp, const std::string& finding) {
    ++checks;
    if (glsl != cpp) findings.push_back(finding);
  };
  const auto inst = compare_struct(*m.find_struct("GPUInstanceData"), layout_of(instance_fields()), sizeof(GPUInstanceData), check);
  EXPECT_EQ(findings, std::vector<std::string>{"GPUInstanceData._padding1 (GLSL reserved1): GLSL type float, the C++ side expects uint"});
  EXPECT_EQ(checks, 6u * 3 + 1);  // offset, type and size of each field, the struct's size
  ASSERT_EQ(inst.size(), 6u);
  ASSERT_NE(inst[3], nullptr);
  EXPECT_EQ(inst[3]->name, "pad0");
  EXPECT_EQ(inst[4]->name, "reserved1");

  findings.clear();
  const auto mat = compare_struct(*m.find_struct("GPUMaterialData"), layout_of(material_fields()), sizeof(GPUMaterialData), check);
  EXPECT_TRUE(findings.empty()) << findings.front();
  EXPECT_EQ(mat.back()->name, "reserved");

  findings.clear();
  compare_struct(*m.find_struct("GlobalUBO"), layout_of(global_fields()), sizeof(GlobalUniformData), check);
  EXPECT_EQ(findings, (std::vector<std::string>{"GlobalUBO.frame_index: GLSL offset 852, C++ offsetof 848",
                                                "GlobalUBO.ao_so_mode: GLSL offset 848, C++ offsetof 852"}));

  // A C++ field moved (the std140 gap missing) is named with both offsets, field by field.
  findings.clear();
  compare_struct(*m.find_struct("GlobalUBO"), layout_of(SC_GLOBAL_FIELDS(ShiftedGlobal)), sizeof(ShiftedGlobal), check);
  ASSERT_FALSE(findings.empty());
  EXPECT_EQ(findings.front(), "GlobalUBO.cascade_texel_world_size: GLSL offset 640, C++ offsetof 628");
}

// ---- (c) the GPU round trip --------------------------------------------------------------

class BindingsOnGpu : public GpuTest {};

TEST_F(BindingsOnGpu, every_field_of_set_0_round_trips) {
  const RasterData d;
  EXPECT_EQ(round_trip(compiler(), d.words(), d.uploads()), "");
}

// The HIMALAYA_RT buffers (bindings 5 and 6) through the library's own declarations. The
// TLAS line is the only one that needs a ray-tracing device (its type needs the RayTracing or
// RayQuery capability, which lavapipe lacks): a scratch copy of the library without that one
// line lets a compute kernel read the other two bindings of the same file.
TEST_F(BindingsOnGpu, ray_tracing_buffers_round_trip) {
  ScratchLibrary lib;
  lib.replace("common/bindings.glsl", "layout(set = 0, binding = 4) uniform accelerationStructureEXT tlas;", "");
  Compiler scratch(lib.root());
  uint32_t k = 1;
  const auto geos = distinct(geometry_fields(), 2, k);
  const auto header = distinct(alias_header_fields(), 1, k);
  const auto entries = distinct(alias_entry_fields(), 3, k);
  std::vector<Word> w;
  for (int i = 0; i < 2; ++i)
    append_words(geometry_fields(), geos[size_t(i)], "geometry_infos[" + std::to_string(i) + "].", w);
  append_words(alias_header_fields(), header[0], "env_alias_table.", w);
  for (int i = 0; i < 3; ++i)
    append_words(alias_entry_fields(), entries[size_t(i)], "env_alias_table.entries[" + std::to_string(i) + "].", w);
  std::vector<std::byte> table = bytes_of(header);
  const auto e = bytes_of(entries);
  table.insert(table.end(), e.begin(), e.end());
  EXPECT_EQ(round_trip(scratch, w, {{5, false, bytes_of(geos)}, {6, false, table}}, {{"HIMALAYA_RT", ""}}), "");
}

// (c) catches the same moved fields: the GPU reads other bytes than C++ wrote.
TEST_F(BindingsOnGpu, a_moved_cpp_field_is_caught) {
  {
    uint32_t k = 1;
    const auto fields = SC_GLOBAL_FIELDS(ShiftedGlobal);
    const auto g = distinct(fields, 1, k);
    std::vector<Word> w;
    append_words(fields, g[0], "global.", w);
    const std::string msg = round_trip(compiler(), w, {{0, true, bytes_of(g)}});
    // The first word read wrong is the first component of the field that moved.
    EXPECT_EQ(msg.rfind("floatBitsToUint(global.cascade_texel_world_size[0]): GPU read 0x", 0), 0u) << msg;
  }
  {
    uint32_t k = 1;
    const auto fields = SC_INSTANCE_FIELDS(PackedMat3Instance);
    const auto v = distinct(fields, 2, k);
    std::vector<Word> w;
    for (int i = 0; i < 2; ++i) append_words(fields, v[size_t(i)], "instances[" + std::to_string(i) + "].", w);
    const std::string msg = round_trip(compiler(), w, {{3, false, bytes_of(v)}});
    // Column 0 of the mat3 sits where both layouts agree; column 1 starts 12 bytes early.
    EXPECT_EQ(msg.rfind("floatBitsToUint(instances[0].normal_matrix[1][0]): GPU read 0x", 0), 0u) << msg;
  }
}

// contract_layout needs no device (contract_check): a run's first function of that kind is
// judged while the device is being made (SuiteRunner::prepare), and that result is the one
// the row gives when it runs after the device. The round trip needs the device: nothing of it
// is done ahead.
TEST(ContractRows, TheLayoutRowJudgedAheadIsTheRowRunAfterTheDevice) {
  const FunctionUnderTest& f = function("contract_layout");
  auto p = SuiteRunner::prepare(f, compiler(), {}, [] { return true; });
  ASSERT_TRUE(p && p->checked);
  SuiteRunner runner(gpu(), compiler());
  const FunctionResult ahead = runner.run(*std::move(p)), after = runner.run(f);
  EXPECT_EQ(ahead.verdict, Verdict::pass) << ahead.report(f);
  EXPECT_EQ(ahead.verdict, after.verdict);
  EXPECT_EQ(ahead.file, "common/bindings.glsl");
  EXPECT_GT(ahead.samples, 100u);
  EXPECT_EQ(ahead.samples, after.samples);
  EXPECT_EQ(ahead.judgement.values, after.judgement.values);
  EXPECT_EQ(ahead.judgement.failed, after.judgement.failed);
  EXPECT_EQ(ahead.judgement.findings, after.judgement.findings);
  EXPECT_FALSE(SuiteRunner::prepare(function("contract_round_trip"), compiler(), {}, [] { return true; }));
}

}  // namespace
}  // namespace sc::testing
