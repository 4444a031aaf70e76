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
#include "harness/vulkan/compute.h"
#include "harness/compile/spirv_reflect.h"
#include "reference/common/bindings.h"
#include "reference/common/bindings.h"
#include "tests/gpu_test.h"
#include "harness/core/warnings.h"

namespace sc::testing {
namespace {

// ---- The C++ side of the contract as a table --------------------------------------------

// One scalar of a field as both sides see it: a GLSL expression giving its bits as a uint,
// and the bits C++ reads through the member.
struct Word {
  std::string glsl;
  uint32_t cpp;
};

// The GLSL spelling of a C++ member type and its scalars, by type. glm::mat3x4 stands for
// GLSL's mat3: three vec4-aligned columns, whose w is not part of the GLSL value.
std::string glsl_type(float) { return "float"; }
std::string glsl_type(uint32_t) { return "uint"; }
std::string glsl_type(uint64_t) { return "uint64_t"; }
std::string glsl_type(const glm::vec2&) { return "vec2"; }
std::string glsl_type(const glm::vec4&) { return "vec4"; }
std::string glsl_type(const glm::mat4&) { return "mat4"; }
std::string glsl_type(const glm::mat3x4&) { return "mat3"; }
std::string glsl_type(const glm::mat3&) { return "mat3"; }  // only in the packed counter-example
template <class T, size_t N>
std::string glsl_type(const T (&a)[N]) { return glsl_type(a[0]) + "[" + std::to_string(N) + "]"; }

uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }
void words(float v, const std::string& e, std::vector<Word>& out) { out.push_back({"floatBitsToUint(" + e + ")", bits(v)}); }
void words(uint32_t v, const std::string& e, std::vector<Word>& out) { out.push_back({e, v}); }
void words(uint64_t v, const std::string& e, std::vector<Word>& out) {
  out.push_back({"unpackUint2x32(" + e + ").x", uint32_t(v)});
  out.push_back({"unpackUint2x32(" + e + ").y", uint32_t(v >> 32)});
}
template <int N>
void words(const glm::vec<N, float>& v, const std::string& e, std::vector<Word>& out) {
  for (int i = 0; i < N; ++i) words(v[i], e + "[" + std::to_string(i) + "]", out);
}
template <int C, int R>
void words(const glm::mat<C, R, float>& m, const std::string& e, std::vector<Word>& out) {
  const int rows = (C == 3 && R == 4) ? 3 : R;  // mat3x4 is GLSL's mat3
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < rows; ++r) words(m[c][r], e + "[" + std::to_string(c) + "][" + std::to_string(r) + "]", out);
}
template <class T, size_t N>
void words(const T (&a)[N], const std::string& e, std::vector<Word>& out) {
  for (size_t i = 0; i < N; ++i) words(a[i], e + "[" + std::to_string(i) + "]", out);
}

// Distinct values: every scalar gets the next number of one counter. Floats are small
// integers + 0.5 (exact, normal, never NaN: a load and floatBitsToUint keep their bits);
// uints and both halves of a uint64_t are tagged so that no float's bits equal them.
void fill(float& v, uint32_t& k) { v = float(k++) + 0.5f; }
void fill(uint32_t& v, uint32_t& k) { v = 0x00a50000u + k++; }
void fill(uint64_t& v, uint32_t& k) {
  v = (uint64_t(0x00b60000u + k) << 32) | (0x00c70000u + k + 1);
  k += 2;
}
template <int N>
void fill(glm::vec<N, float>& v, uint32_t& k) { for (int i = 0; i < N; ++i) fill(v[i], k); }
template <int C, int R>
void fill(glm::mat<C, R, float>& m, uint32_t& k) {
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) fill(m[c][r], k);
}
template <class T, size_t N>
void fill(T (&a)[N], uint32_t& k) { for (auto& x : a) fill(x, k); }

template <class S>
struct Field {
  std::string name, type;
  uint32_t offset, size;
  std::function<void(const S&, const std::string& prefix, std::vector<Word>&)> words;
  std::function<void(S&, uint32_t&)> fill;
};

template <class S, class M>
Field<S> field(const char* name, M S::*member) {
  static const S probe{};
  const uint32_t offset = uint32_t(reinterpret_cast<const char*>(&(probe.*member)) -
                                   reinterpret_cast<const char*>(&probe));
  return Field<S>{name, glsl_type(probe.*member), offset, uint32_t(sizeof(M)),
                  [name, member](const S& s, const std::string& prefix, std::vector<Word>& out) {
                    words(s.*member, prefix + name, out);
                  },
                  [member](S& s, uint32_t& k) { fill(s.*member, k); }};
}

template <class S>
std::vector<spirv::FieldLayout> layout_of(const std::vector<Field<S>>& fields) {
  std::vector<spirv::FieldLayout> out;
  for (const auto& f : fields) out.push_back({f.name, f.type, f.offset, f.size});
  return out;
}

// The interface page's fields of each struct. A macro over the struct type, so that the
// test-local copies with a field moved get the same table.
#define SC_GLOBAL_FIELDS(S)                                                                   \
  std::vector<Field<S>> {                                                                     \
    field("view", &S::view), field("projection", &S::projection),                             \
    field("view_projection", &S::view_projection),                                            \
    field("inv_view_projection", &S::inv_view_projection),                                    \
    field("camera_position_and_exposure", &S::camera_position_and_exposure),                  \
    field("screen_size", &S::screen_size), field("time", &S::time),                           \
    field("directional_light_count", &S::directional_light_count),                            \
    field("ibl_intensity", &S::ibl_intensity),                                                \
    field("irradiance_cubemap_index", &S::irradiance_cubemap_index),                          \
    field("prefiltered_cubemap_index", &S::prefiltered_cubemap_index),                        \
    field("brdf_lut_index", &S::brdf_lut_index),                                              \
    field("prefiltered_mip_count", &S::prefiltered_mip_count),                                \
    field("skybox_cubemap_index", &S::skybox_cubemap_index),                                  \
    field("ibl_rotation_sin", &S::ibl_rotation_sin),                                          \
    field("ibl_rotation_cos", &S::ibl_rotation_cos),                                          \
    field("debug_render_mode", &S::debug_render_mode),                                        \
    field("feature_flags", &S::feature_flags),                                                \
    field("shadow_cascade_count", &S::shadow_cascade_count),                                  \
    field("shadow_normal_offset", &S::shadow_normal_offset),                                  \
    field("shadow_texel_size", &S::shadow_texel_size),                                        \
    field("shadow_max_distance", &S::shadow_max_distance),                                    \
    field("shadow_blend_width", &S::shadow_blend_width),                                      \
    field("shadow_pcf_radius", &S::shadow_pcf_radius),                                        \
    field("cascade_view_proj", &S::cascade_view_proj),                                        \
    field("cascade_splits", &S::cascade_splits),                                              \
    field("shadow_distance_fade_width", &S::shadow_distance_fade_width),                      \
    field("cascade_texel_world_size", &S::cascade_texel_world_size),                          \
    field("shadow_mode", &S::shadow_mode), field("pcss_flags", &S::pcss_flags),               \
    field("pcss_blocker_samples", &S::pcss_blocker_samples),                                  \
    field("pcss_pcf_samples", &S::pcss_pcf_samples),                                          \
    field("cascade_light_size_uv", &S::cascade_light_size_uv),                                \
    field("cascade_pcss_scale", &S::cascade_pcss_scale),                                      \
    field("cascade_uv_scale_y", &S::cascade_uv_scale_y),                                      \
    field("inv_projection", &S::inv_projection),                                              \
    field("prev_view_projection", &S::prev_view_projection),                                  \
    field("frame_index", &S::frame_index), field("ao_so_mode", &S::ao_so_mode),               \
    field("inv_view", &S::inv_view),                                                          \
  }

#define SC_INSTANCE_FIELDS(S)                                                                 \
  std::vector<Field<S>> {                                                                     \
    field("model", &S::model), field("normal_matrix", &S::normal_matrix),                     \
    field("material_index", &S::material_index), field("_padding0", &S::_padding0),           \
    field("_padding1", &S::_padding1), field("_padding2", &S::_padding2),                     \
  }

const auto& global_fields() { static const auto f = SC_GLOBAL_FIELDS(GlobalUniformData); return f; }
const auto& instance_fields() { static const auto f = SC_INSTANCE_FIELDS(GPUInstanceData); return f; }
const auto& light_fields() {
  using S = GPUDirectionalLight;
  static const std::vector<Field<S>> f{field("direction_and_intensity", &S::direction_and_intensity),
                                       field("color_and_shadow", &S::color_and_shadow)};
  return f;
}
const auto& material_fields() {
  using S = GPUMaterialData;
  static const std::vector<Field<S>> f{
      field("base_color_factor", &S::base_color_factor), field("emissive_factor", &S::emissive_factor),
      field("metallic_factor", &S::metallic_factor), field("roughness_factor", &S::roughness_factor),
      field("normal_scale", &S::normal_scale), field("occlusion_strength", &S::occlusion_strength),
      field("base_color_tex", &S::base_color_tex), field("emissive_tex", &S::emissive_tex),
      field("metallic_roughness_tex", &S::metallic_roughness_tex), field("normal_tex", &S::normal_tex),
      field("occlusion_tex", &S::occlusion_tex), field("alpha_cutoff", &S::alpha_cutoff),
      field("alpha_mode", &S::alpha_mode), field("_padding", &S::_padding)};
  return f;
}
const auto& geometry_fields() {
  using S = GPUGeometryInfo;
  static const std::vector<Field<S>> f{
      field("vertex_buffer_address", &S::vertex_buffer_address),
      field("index_buffer_address", &S::index_buffer_address),
      field("material_buffer_offset", &S::material_buffer_offset), field("_padding", &S::_padding)};
  return f;
}
const auto& alias_entry_fields() {
  using S = GPUEnvAliasEntry;
  static const std::vector<Field<S>> f{field("prob", &S::prob), field("alias_index", &S::alias_index)};
  return f;
}
const auto& alias_header_fields() {
  using S = GPUEnvAliasTableHeader;
  static const std::vector<Field<S>> f{field("total_luminance", &S::total_luminance),
                                       field("entry_count", &S::entry_count)};
  return f;
}

// `count` copies of S: bytes that are not a field stay 0xcd, every field distinct.
template <class S>
std::vector<S> distinct(const std::vector<Field<S>>& fields, size_t count, uint32_t& k) {
  std::vector<S> v(count);
  std::memset(static_cast<void*>(v.data()), 0xcd, sizeof(S) * count);
  for (auto& s : v)
    for (const auto& f : fields) f.fill(s, k);
  return v;
}

template <class S>
void append_words(const std::vector<Field<S>>& fields, const S& s, const std::string& prefix,
                  std::vector<Word>& out) {
  for (const auto& f : fields) f.words(s, prefix, out);
}

template <class S>
std::vector<std::byte> bytes_of(const std::vector<S>& v) {
  std::vector<std::byte> b(sizeof(S) * v.size());
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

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
  std::ostringstream s;
  s << "#version 460\n#include \"common/bindings.glsl\"\n";
  s << "layout(local_size_x = 1) in;\n"
    << "layout(std430, set = " << kHarnessSet << ", binding = 0) writeonly buffer ScOut { uint sc_out[]; };\n"
    << "void main() {\n";
  for (size_t i = 0; i < w.size(); ++i) s << "    sc_out[" << i << "] = " << w[i].glsl << ";\n";
  s << "}\n";
  return s.str();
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

struct Upload {
  uint32_t binding;
  bool uniform;
  std::vector<std::byte> bytes;
};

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

// The raster-side contract: GlobalUBO and two elements of each SSBO (the second element checks
// the array stride).
struct RasterData {
  std::vector<GlobalUniformData> global;
  std::vector<GPUDirectionalLight> lights;
  std::vector<GPUMaterialData> materials;
  std::vector<GPUInstanceData> instances;
  RasterData() {
    uint32_t k = 1;
    global = distinct(global_fields(), 1, k);
    lights = distinct(light_fields(), 2, k);
    materials = distinct(material_fields(), 2, k);
    instances = distinct(instance_fields(), 2, k);
  }
  SC_GCC12_FALSE_POSITIVES_BEGIN
  std::vector<Word> words() const {
    std::vector<Word> w;
    append_words(global_fields(), global[0], "global.", w);
    for (int i = 0; i < 2; ++i) {
      const std::string ix = "[" + std::to_string(i) + "].";
      append_words(light_fields(), lights[size_t(i)], "directional_lights" + ix, w);
      append_words(material_fields(), materials[size_t(i)], "materials" + ix, w);
      append_words(instance_fields(), instances[size_t(i)], "instances" + ix, w);
    }
    return w;
  }
  SC_GCC12_FALSE_POSITIVES_END
  std::vector<Upload> uploads() const {
    return {{0, true, bytes_of(global)}, {1, false, bytes_of(lights)}, {2, false, bytes_of(materials)},
            {3, false, bytes_of(instances)}};
  }
};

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
      // Unsized and never indexed: glslang sizes them to 1 (the renderer's non-uniform
      // indexing makes them runtime arrays, see the bindless test below).
      {1, 0, "sampler2D[1]", kUniformConstant},
      {1, 1, "samplerCube[1]", kUniformConstant},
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
// every library file with such arrays given one element and nonuniformEXT as the identity
// (fixed_descriptor_arrays, harness/compile/glsl_source.h), so lavapipe, which has no
// runtimeDescriptorArray, can create the kernel. With HIMALAYA_BINDLESS_CAPACITY the file
// sizes them itself.
TEST_F(BindingsReflection, bindless_arrays_get_one_element_or_the_capacity_the_library_gives) {
  const std::string body =
      "#version 460\n#include \"common/bindings.glsl\"\nlayout(local_size_x = 1) in;\n"
      "layout(std430, set = 3, binding = 0) writeonly buffer O { vec4 o[]; };\n"
      "void main() {\n"
      "    o[0] = texture(textures[nonuniformEXT(materials[gl_LocalInvocationIndex].base_color_tex)], vec2(0.5))\n"
      "         + texture(cubemaps[nonuniformEXT(global.skybox_cubemap_index)], vec3(1.0));\n"
      "}\n";
  const spirv::Module renderer(compiler().compile({"bindless renderer", body, Stage::compute, {}}));
  EXPECT_EQ(renderer.find_binding(1, 0)->type, "sampler2D[1]");
  EXPECT_EQ(renderer.find_binding(1, 1)->type, "samplerCube[1]");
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

}  // namespace
}  // namespace sc::testing
