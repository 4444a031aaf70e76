// The CPU-GPU contract of common/bindings.glsl, the C++ side as tables: every field of each
// struct of reference/common/bindings.h with its name, its type as GLSL spells it, offsetof
// and sizeof, and per scalar the GLSL expression that reads it and the bits C++ wrote. The
// contract rows of `shaderconf run` (suite/bindings.cpp: reflection of the library's own
// declarations, and a GPU round trip of every field) and tests/test_bindings.cpp judge the
// library against them.
#pragma once

#include <bit>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "harness/compile/kernel_source.h"
#include "harness/compile/spirv_reflect.h"
#include "harness/core/warnings.h"
#include "reference/common/bindings.h"

namespace sc::contract {

// ---- The C++ side of the contract as a table --------------------------------------------

// One scalar of a field as both sides see it: a GLSL expression giving its bits as a uint,
// and the bits C++ reads through the member.
struct Word {
  std::string glsl;
  uint32_t cpp;
};

// The GLSL spelling of a C++ member type and its scalars, by type. glm::mat3x4 stands for
// GLSL's mat3: three vec4-aligned columns, whose w is not part of the GLSL value.
inline std::string glsl_type(float) { return "float"; }
inline std::string glsl_type(uint32_t) { return "uint"; }
inline std::string glsl_type(uint64_t) { return "uint64_t"; }
inline std::string glsl_type(const glm::vec2&) { return "vec2"; }
inline std::string glsl_type(const glm::vec4&) { return "vec4"; }
inline std::string glsl_type(const glm::mat4&) { return "mat4"; }
inline std::string glsl_type(const glm::mat3x4&) { return "mat3"; }
inline std::string glsl_type(const glm::mat3&) { return "mat3"; }  // only in the packed counter-example
template <class T, size_t N>
inline std::string glsl_type(const T (&a)[N]) { return glsl_type(a[0]) + "[" + std::to_string(N) + "]"; }

inline uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }
inline void words(float v, const std::string& e, std::vector<Word>& out) { out.push_back({"floatBitsToUint(" + e + ")", bits(v)}); }
inline void words(uint32_t v, const std::string& e, std::vector<Word>& out) { out.push_back({e, v}); }
inline void words(uint64_t v, const std::string& e, std::vector<Word>& out) {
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
inline void fill(float& v, uint32_t& k) { v = float(k++) + 0.5f; }
inline void fill(uint32_t& v, uint32_t& k) { v = 0x00a50000u + k++; }
inline void fill(uint64_t& v, uint32_t& k) {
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
  // The words of the field read through `member`, the GLSL expression of the member (by
  // default prefix + name; the GLSL side may name it otherwise, see compare_struct).
  std::function<void(const S&, const std::string& member, std::vector<Word>&)> words;
  std::function<void(S&, uint32_t&)> fill;
};

template <class S, class M>
Field<S> field(const char* name, M S::*member) {
  static const S probe{};
  const uint32_t offset = uint32_t(reinterpret_cast<const char*>(&(probe.*member)) -
                                   reinterpret_cast<const char*>(&probe));
  return Field<S>{name, glsl_type(probe.*member), offset, uint32_t(sizeof(M)),
                  [member](const S& s, const std::string& glsl, std::vector<Word>& out) { words(s.*member, glsl, out); },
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

inline const auto& global_fields() { static const auto f = SC_GLOBAL_FIELDS(GlobalUniformData); return f; }
inline const auto& instance_fields() { static const auto f = SC_INSTANCE_FIELDS(GPUInstanceData); return f; }
inline const auto& light_fields() {
  using S = GPUDirectionalLight;
  static const std::vector<Field<S>> f{field("direction_and_intensity", &S::direction_and_intensity),
                                       field("color_and_shadow", &S::color_and_shadow)};
  return f;
}
inline const auto& material_fields() {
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
inline const auto& geometry_fields() {
  using S = GPUGeometryInfo;
  static const std::vector<Field<S>> f{
      field("vertex_buffer_address", &S::vertex_buffer_address),
      field("index_buffer_address", &S::index_buffer_address),
      field("material_buffer_offset", &S::material_buffer_offset), field("_padding", &S::_padding)};
  return f;
}
inline const auto& alias_entry_fields() {
  using S = GPUEnvAliasEntry;
  static const std::vector<Field<S>> f{field("prob", &S::prob), field("alias_index", &S::alias_index)};
  return f;
}
inline const auto& alias_header_fields() {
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

// The words of every field, each read as prefix + its GLSL member's name: `members` holds one
// per field ("": not read, the GLSL side has no member of its type for it), else the C++ names.
template <class S>
void append_words(const std::vector<Field<S>>& fields, const S& s, const std::string& prefix,
                  std::vector<Word>& out, const std::vector<std::string>* members = nullptr) {
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string& name = members ? (*members)[i] : fields[i].name;
    if (!name.empty()) fields[i].words(s, prefix + name, out);
  }
}

// ---- The C++ side against the reflection of the GLSL side ------------------------------

// One checked quantity: the GLSL side's number, the C++ side's, and the finding that names the
// difference when they differ.
using Check = std::function<void(double glsl, double cpp, const std::string& finding)>;

// A struct of the SPIR-V (every member's Offset, type and size) against the C++ table. Each
// C++ field meets the GLSL member of its name; failing that, the member at its offset that no
// C++ field names. So padding (`_padding0` in C++, `pad0` or `reserved` in a renderer's tree)
// and a field the tree calls otherwise are judged by offset and type, their names no part of
// the layout, while a field both sides name but at different offsets is still a moved field
// (two fields swapped are not taken for each other by offset). Checks: per field with a
// member its offset, type and size; a field with no member; each member no field met; the
// struct's size (the GLSL end of its last member). Returns per field its member, or nullptr.
std::vector<const spirv::Member*> compare_struct(const spirv::Struct& glsl, const std::vector<spirv::FieldLayout>& cpp,
                                                 uint32_t cpp_size, const Check& check);

template <class S>
std::vector<std::byte> bytes_of(const std::vector<S>& v) {
  std::vector<std::byte> b(sizeof(S) * v.size());
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// The body of a compute kernel (after the library's includes) that writes every word's
// expression to a uint output at `io` (set 3, the lowest free binding: the library's own
// bindings stay where it declares them).
inline std::string copy_kernel_body(const std::vector<Word>& w, HarnessBindings io = {}) {
  std::ostringstream s;
  s << "layout(local_size_x = 1) in;\n"
    << "layout(std430, set = " << io.set << ", binding = " << io.in << ") writeonly buffer ScOut { uint sc_out[]; };\n"
    << "void main() {\n";
  for (size_t i = 0; i < w.size(); ++i) s << "    sc_out[" << i << "] = " << w[i].glsl << ";\n";
  s << "}\n";
  return s.str();
}

struct Upload {
  uint32_t binding;  // in set 0
  bool uniform;
  std::vector<std::byte> bytes;
};

// How a copy kernel reaches one struct of the raster-side contract: `path` the block's instance
// ("global") or the runtime array of a buffer block ("directional_lights"), "" for the members
// of an anonymous uniform block, and per C++ field the GLSL member it reads ("": none).
struct Access {
  std::string path;
  bool array = false;
  std::vector<std::string> members;
  std::string prefix(size_t element) const {
    std::string p = path;
    if (array) p.append("[").append(std::to_string(element)).append("]");
    if (!p.empty()) p += '.';
    return p;
  }
};
template <class S>
Access by_cpp_names(const std::string& path, bool array, const std::vector<Field<S>>& fields) {
  Access a{path, array, {}};
  for (const auto& f : fields) a.members.push_back(f.name);
  return a;
}

// The raster-side contract: GlobalUBO and two elements of each SSBO (the second element checks
// the array stride), every scalar distinct.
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
  // How the GLSL side reaches each struct: this library's names, or what reflection found.
  struct Accesses {
    Access global, lights, materials, instances;
  };
  static Accesses cpp_names() {
    return {by_cpp_names("global", false, global_fields()), by_cpp_names("directional_lights", true, light_fields()),
            by_cpp_names("materials", true, material_fields()), by_cpp_names("instances", true, instance_fields())};
  }
  SC_GCC12_FALSE_POSITIVES_BEGIN
  std::vector<Word> words(const Accesses& a = cpp_names()) const {
    std::vector<Word> w;
    append_words(global_fields(), global[0], a.global.prefix(0), w, &a.global.members);
    for (size_t i = 0; i < 2; ++i) {
      append_words(light_fields(), lights[i], a.lights.prefix(i), w, &a.lights.members);
      append_words(material_fields(), materials[i], a.materials.prefix(i), w, &a.materials.members);
      append_words(instance_fields(), instances[i], a.instances.prefix(i), w, &a.instances.members);
    }
    return w;
  }
  SC_GCC12_FALSE_POSITIVES_END
  std::vector<Upload> uploads() const {
    return {{0, true, bytes_of(global)}, {1, false, bytes_of(lights)}, {2, false, bytes_of(materials)},
            {3, false, bytes_of(instances)}};
  }
};

}  // namespace sc::contract
