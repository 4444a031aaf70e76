// The C++ side of set 0, binding 2 of glsl/common/bindings.glsl: `materials[]`, std430,
// 80 bytes per material. See scene_data.h for why every gap is an explicit member.
#pragma once

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace sc {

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
