// The C++ side of set 0 of glsl/common/bindings.glsl: what the renderer uploads each frame.
//
// GLM's vectors and matrices are tightly packed with 4-byte alignment (GLM_FORCE_DEFAULT_-
// ALIGNED_GENTYPES is not used), so every gap std140 / std430 leaves is an explicit padding
// member and the structs have no implicit padding at all: sizeof and offsetof are what the
// GPU reads. The static_asserts pin the interface page's size and every field offset; the
// shaderconf tests additionally compare these offsets with the SPIR-V decorations of
// bindings.glsl and round-trip every field through the GPU (tests/test_bindings.cpp).
#pragma once

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace sc {

inline constexpr uint32_t MAX_SHADOW_CASCADES = 4;

// GlobalUBO.feature_flags bits.
inline constexpr uint32_t FEATURE_SHADOWS = 1u << 0;
inline constexpr uint32_t FEATURE_AO = 1u << 1;
inline constexpr uint32_t FEATURE_CONTACT_SHADOWS = 1u << 2;

// GlobalUBO.shadow_mode values.
inline constexpr uint32_t SHADOW_MODE_PCF = 0;
inline constexpr uint32_t SHADOW_MODE_PCSS = 1;

// Set 0, binding 0: `uniform GlobalUBO { ... } global;`, std140, 928 bytes.
struct GlobalUniformData {
  glm::mat4 view;                          //   0
  glm::mat4 projection;                    //  64  Reverse-Z
  glm::mat4 view_projection;               // 128
  glm::mat4 inv_view_projection;           // 192
  glm::vec4 camera_position_and_exposure;  // 256
  glm::vec2 screen_size;                   // 272
  float time;                              // 280
  uint32_t directional_light_count;        // 284
  float ibl_intensity;                     // 288
  uint32_t irradiance_cubemap_index;       // 292
  uint32_t prefiltered_cubemap_index;      // 296
  uint32_t brdf_lut_index;                 // 300
  uint32_t prefiltered_mip_count;          // 304
  uint32_t skybox_cubemap_index;           // 308
  float ibl_rotation_sin;                  // 312
  float ibl_rotation_cos;                  // 316
  uint32_t debug_render_mode;              // 320
  uint32_t feature_flags;                  // 324
  uint32_t shadow_cascade_count;           // 328
  float shadow_normal_offset;              // 332
  float shadow_texel_size;                 // 336
  float shadow_max_distance;               // 340
  float shadow_blend_width;                // 344
  uint32_t shadow_pcf_radius;              // 348
  glm::mat4 cascade_view_proj[MAX_SHADOW_CASCADES];  // 352
  glm::vec4 cascade_splits;                // 608
  float shadow_distance_fade_width;        // 624
  float _padding0[3];                      // 628  std140: the next vec4 starts at 640
  glm::vec4 cascade_texel_world_size;      // 640
  uint32_t shadow_mode;                    // 656
  uint32_t pcss_flags;                     // 660
  uint32_t pcss_blocker_samples;           // 664
  uint32_t pcss_pcf_samples;               // 668
  glm::vec4 cascade_light_size_uv;         // 672
  glm::vec4 cascade_pcss_scale;            // 688
  glm::vec4 cascade_uv_scale_y;            // 704
  glm::mat4 inv_projection;                // 720
  glm::mat4 prev_view_projection;          // 784
  uint32_t frame_index;                    // 848
  uint32_t ao_so_mode;                     // 852
  uint32_t _padding1[2];                   // 856  std140: the next mat4 starts at 864
  glm::mat4 inv_view;                      // 864
};

static_assert(std::is_standard_layout_v<GlobalUniformData>);
static_assert(sizeof(GlobalUniformData) == 928);
static_assert(offsetof(GlobalUniformData, view) == 0);
static_assert(offsetof(GlobalUniformData, projection) == 64);
static_assert(offsetof(GlobalUniformData, view_projection) == 128);
static_assert(offsetof(GlobalUniformData, inv_view_projection) == 192);
static_assert(offsetof(GlobalUniformData, camera_position_and_exposure) == 256);
static_assert(offsetof(GlobalUniformData, screen_size) == 272);
static_assert(offsetof(GlobalUniformData, time) == 280);
static_assert(offsetof(GlobalUniformData, directional_light_count) == 284);
static_assert(offsetof(GlobalUniformData, ibl_intensity) == 288);
static_assert(offsetof(GlobalUniformData, irradiance_cubemap_index) == 292);
static_assert(offsetof(GlobalUniformData, prefiltered_cubemap_index) == 296);
static_assert(offsetof(GlobalUniformData, brdf_lut_index) == 300);
static_assert(offsetof(GlobalUniformData, prefiltered_mip_count) == 304);
static_assert(offsetof(GlobalUniformData, skybox_cubemap_index) == 308);
static_assert(offsetof(GlobalUniformData, ibl_rotation_sin) == 312);
static_assert(offsetof(GlobalUniformData, ibl_rotation_cos) == 316);
static_assert(offsetof(GlobalUniformData, debug_render_mode) == 320);
static_assert(offsetof(GlobalUniformData, feature_flags) == 324);
static_assert(offsetof(GlobalUniformData, shadow_cascade_count) == 328);
static_assert(offsetof(GlobalUniformData, shadow_normal_offset) == 332);
static_assert(offsetof(GlobalUniformData, shadow_texel_size) == 336);
static_assert(offsetof(GlobalUniformData, shadow_max_distance) == 340);
static_assert(offsetof(GlobalUniformData, shadow_blend_width) == 344);
static_assert(offsetof(GlobalUniformData, shadow_pcf_radius) == 348);
static_assert(offsetof(GlobalUniformData, cascade_view_proj) == 352);
static_assert(offsetof(GlobalUniformData, cascade_splits) == 608);
static_assert(offsetof(GlobalUniformData, shadow_distance_fade_width) == 624);
static_assert(offsetof(GlobalUniformData, cascade_texel_world_size) == 640);
static_assert(offsetof(GlobalUniformData, shadow_mode) == 656);
static_assert(offsetof(GlobalUniformData, pcss_flags) == 660);
static_assert(offsetof(GlobalUniformData, pcss_blocker_samples) == 664);
static_assert(offsetof(GlobalUniformData, pcss_pcf_samples) == 668);
static_assert(offsetof(GlobalUniformData, cascade_light_size_uv) == 672);
static_assert(offsetof(GlobalUniformData, cascade_pcss_scale) == 688);
static_assert(offsetof(GlobalUniformData, cascade_uv_scale_y) == 704);
static_assert(offsetof(GlobalUniformData, inv_projection) == 720);
static_assert(offsetof(GlobalUniformData, prev_view_projection) == 784);
static_assert(offsetof(GlobalUniformData, frame_index) == 848);
static_assert(offsetof(GlobalUniformData, ao_so_mode) == 852);
static_assert(offsetof(GlobalUniformData, inv_view) == 864);

// Set 0, binding 1: `directional_lights[]`, std430, 32 bytes.
struct GPUDirectionalLight {
  glm::vec4 direction_and_intensity;  //  0  xyz direction, w intensity
  glm::vec4 color_and_shadow;         // 16  xyz colour, w cast-shadow flag 0 / 1
};

static_assert(std::is_standard_layout_v<GPUDirectionalLight>);
static_assert(sizeof(GPUDirectionalLight) == 32);
static_assert(offsetof(GPUDirectionalLight, direction_and_intensity) == 0);
static_assert(offsetof(GPUDirectionalLight, color_and_shadow) == 16);

// Set 0, binding 3: `instances[]`, std430, 128 bytes. GLSL's mat3 in std430 is three vec3
// columns at a 16-byte stride: glm::mat3x4 (three columns of vec4) has exactly that layout;
// the w of each column is unused by the shader.
struct GPUInstanceData {
  glm::mat4 model;             //   0
  glm::mat3x4 normal_matrix;   //  64  48 bytes
  uint32_t material_index;     // 112
  uint32_t _padding0;          // 116  the struct's size rounds up to its 16-byte alignment
  uint32_t _padding1;          // 120
  uint32_t _padding2;          // 124
};

static_assert(std::is_standard_layout_v<GPUInstanceData>);
static_assert(sizeof(GPUInstanceData) == 128);
static_assert(sizeof(glm::mat3x4) == 48);
static_assert(offsetof(GPUInstanceData, model) == 0);
static_assert(offsetof(GPUInstanceData, normal_matrix) == 64);
static_assert(offsetof(GPUInstanceData, material_index) == 112);
static_assert(offsetof(GPUInstanceData, _padding0) == 116);
static_assert(offsetof(GPUInstanceData, _padding1) == 120);
static_assert(offsetof(GPUInstanceData, _padding2) == 124);

// Set 0, binding 5 (HIMALAYA_RT): `geometry_infos[]` (GLSL struct GeometryInfo), std430,
// 24 bytes: 8-byte alignment from the device addresses, so an array of them strides 24.
struct GPUGeometryInfo {
  uint64_t vertex_buffer_address;   //  0
  uint64_t index_buffer_address;    //  8
  uint32_t material_buffer_offset;  // 16
  uint32_t _padding;                // 20
};

static_assert(std::is_standard_layout_v<GPUGeometryInfo>);
static_assert(sizeof(GPUGeometryInfo) == 24);
static_assert(offsetof(GPUGeometryInfo, vertex_buffer_address) == 0);
static_assert(offsetof(GPUGeometryInfo, index_buffer_address) == 8);
static_assert(offsetof(GPUGeometryInfo, material_buffer_offset) == 16);
static_assert(offsetof(GPUGeometryInfo, _padding) == 20);

// Set 0, binding 6 (HIMALAYA_RT): one entry of the environment alias table, std430, 8 bytes.
// The buffer is { float total_luminance; uint entry_count; EnvAliasEntry entries[]; }: the
// header below, then the entries at offset 8.
struct GPUEnvAliasEntry {
  float prob;            // 0
  uint32_t alias_index;  // 4
};
struct GPUEnvAliasTableHeader {
  float total_luminance;  // 0
  uint32_t entry_count;   // 4
};

static_assert(sizeof(GPUEnvAliasEntry) == 8);
static_assert(offsetof(GPUEnvAliasEntry, prob) == 0);
static_assert(offsetof(GPUEnvAliasEntry, alias_index) == 4);
static_assert(sizeof(GPUEnvAliasTableHeader) == 8);  // = the offset of entries[]
static_assert(offsetof(GPUEnvAliasTableHeader, total_luminance) == 0);
static_assert(offsetof(GPUEnvAliasTableHeader, entry_count) == 4);

// The C++ side of set 0, binding 2 of glsl/common/bindings.glsl: `materials[]`, std430,
// 80 bytes per material. See the top of this file for why every gap is an explicit member.

// GPUMaterialData.alpha_mode values (glTF 2.0 alphaMode).
inline constexpr uint32_t ALPHA_MODE_OPAQUE = 0;
inline constexpr uint32_t ALPHA_MODE_MASK = 1;
inline constexpr uint32_t ALPHA_MODE_BLEND = 2;

struct GPUMaterialData {
  glm::vec4 base_color_factor;      //  0
  glm::vec4 emissive_factor;        // 16
  float metallic_factor;            // 32
  float roughness_factor;           // 36
  float normal_scale;               // 40
  float occlusion_strength;         // 44
  uint32_t base_color_tex;          // 48  bindless indices into textures[]
  uint32_t emissive_tex;            // 52
  uint32_t metallic_roughness_tex;  // 56
  uint32_t normal_tex;              // 60
  uint32_t occlusion_tex;           // 64
  float alpha_cutoff;               // 68
  uint32_t alpha_mode;              // 72  ALPHA_MODE_*
  uint32_t _padding;                // 76  std430 rounds the struct up to 16-byte alignment
};

static_assert(std::is_standard_layout_v<GPUMaterialData>);
static_assert(sizeof(GPUMaterialData) == 80);
static_assert(offsetof(GPUMaterialData, base_color_factor) == 0);
static_assert(offsetof(GPUMaterialData, emissive_factor) == 16);
static_assert(offsetof(GPUMaterialData, metallic_factor) == 32);
static_assert(offsetof(GPUMaterialData, roughness_factor) == 36);
static_assert(offsetof(GPUMaterialData, normal_scale) == 40);
static_assert(offsetof(GPUMaterialData, occlusion_strength) == 44);
static_assert(offsetof(GPUMaterialData, base_color_tex) == 48);
static_assert(offsetof(GPUMaterialData, emissive_tex) == 52);
static_assert(offsetof(GPUMaterialData, metallic_roughness_tex) == 56);
static_assert(offsetof(GPUMaterialData, normal_tex) == 60);
static_assert(offsetof(GPUMaterialData, occlusion_tex) == 64);
static_assert(offsetof(GPUMaterialData, alpha_cutoff) == 68);
static_assert(offsetof(GPUMaterialData, alpha_mode) == 72);
static_assert(offsetof(GPUMaterialData, _padding) == 76);

}  // namespace sc

