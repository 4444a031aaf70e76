// The CPU-GPU contract of the Himalaya renderer: every descriptor the common library and the
// renderer's passes read. It must match the C++ structs of scene_data.h and
// material_system.h byte for byte (the offsets in the comments are the interface page's;
// shaderconf checks them three ways: static_asserts on the C++ side, the Offset/ArrayStride/
// MatrixStride decorations of this file's SPIR-V, and a GPU round trip of every field).
//
//   Set 0  per frame: GlobalUBO (std140), lights / materials / instances (std430 runtime
//          arrays); with HIMALAYA_RT also the TLAS, geometry infos and the environment alias
//          table.
//   Set 1  bindless textures: textures[], cubemaps[].
//   Set 2  render-target intermediates (partially bound: only the bindings of passes that
//          are in the frame graph are written; feature_flags says which may be read).
//   Set 3  not used here: pass-specific data (shaderconf's kernels put their I/O there).
//
// Knobs, defined before this file is included:
//   HIMALAYA_RT                  ray-tracing stages: adds bindings 4-6 of set 0.
//   HIMALAYA_BINDLESS_CAPACITY   compile-time size of the bindless arrays, for devices
//                                without descriptor indexing (see Set 1 below). The
//                                renderer never defines it.
#ifndef BINDINGS_GLSL
#define BINDINGS_GLSL

#ifdef HIMALAYA_RT
// accelerationStructureEXT needs the ray-tracing extension; the 64-bit device addresses of
// GeometryInfo need 64-bit integer types (GL_ARB_gpu_shader_int64 would do as well; the EXT
// one is what the ray-tracing samples and buffer references use).
#extension GL_EXT_ray_tracing : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#endif

// Cascades of the CSM shadow map; the size of GlobalUBO.cascade_view_proj and the number of
// components of the per-cascade vec4s.
#define MAX_SHADOW_CASCADES 4

// GlobalUBO.feature_flags bits.
#define FEATURE_SHADOWS         (1u << 0)
#define FEATURE_AO              (1u << 1)
#define FEATURE_CONTACT_SHADOWS (1u << 2)

// GlobalUBO.shadow_mode values.
#define SHADOW_MODE_PCF  0u
#define SHADOW_MODE_PCSS 1u

// GPUMaterialData.alpha_mode values (glTF 2.0 alphaMode).
#define ALPHA_MODE_OPAQUE 0u
#define ALPHA_MODE_MASK   1u
#define ALPHA_MODE_BLEND  2u

// ---- Set 0: per-frame data -------------------------------------------------------------

// std140, 928 bytes. No explicit padding members: std140 puts the vec4 after
// shadow_distance_fade_width at 640 and the mat4 after ao_so_mode at 864 by itself; the C++
// struct spells those gaps out.
layout(std140, set = 0, binding = 0) uniform GlobalUBO {
    mat4  view;                          //   0
    mat4  projection;                    //  64  Reverse-Z, see depth.glsl
    mat4  view_projection;               // 128
    mat4  inv_view_projection;           // 192
    vec4  camera_position_and_exposure;  // 256  xyz world position, w exposure
    vec2  screen_size;                   // 272  pixels
    float time;                          // 280  seconds
    uint  directional_light_count;       // 284
    float ibl_intensity;                 // 288
    uint  irradiance_cubemap_index;      // 292  into cubemaps[]
    uint  prefiltered_cubemap_index;     // 296  into cubemaps[]
    uint  brdf_lut_index;                // 300  into textures[]
    uint  prefiltered_mip_count;         // 304
    uint  skybox_cubemap_index;          // 308  into cubemaps[]
    float ibl_rotation_sin;              // 312  yaw of the environment (transform.glsl)
    float ibl_rotation_cos;              // 316
    uint  debug_render_mode;             // 320
    uint  feature_flags;                 // 324  FEATURE_* bits
    uint  shadow_cascade_count;          // 328  1..MAX_SHADOW_CASCADES
    float shadow_normal_offset;          // 332  world units per texel of normal offset
    float shadow_texel_size;             // 336  1 / shadow map resolution
    float shadow_max_distance;           // 340  view depth where shadows have faded out
    float shadow_blend_width;            // 344  fraction of a cascade's split distance
    uint  shadow_pcf_radius;             // 348  0 = a single comparison
    mat4  cascade_view_proj[MAX_SHADOW_CASCADES];  // 352  world -> light clip, per cascade
    vec4  cascade_splits;                // 608  far boundary of each cascade (view depth)
    float shadow_distance_fade_width;    // 624  fraction of shadow_max_distance
    vec4  cascade_texel_world_size;      // 640  world size of one shadow texel, per cascade
    uint  shadow_mode;                   // 656  SHADOW_MODE_*
    uint  pcss_flags;                    // 660  PCSS_FLAG_* (shadow.glsl)
    uint  pcss_blocker_samples;          // 664  taps of kBlockerSearchSamples used
    uint  pcss_pcf_samples;              // 668  taps of kPCFSamples used
    vec4  cascade_light_size_uv;         // 672  light size in shadow-map UV, per cascade
    vec4  cascade_pcss_scale;            // 688  depth difference -> penumbra UV, per cascade
    vec4  cascade_uv_scale_y;            // 704  v / u aspect of a cascade's texel footprint
    mat4  inv_projection;                // 720  GTAO position reconstruction
    mat4  prev_view_projection;          // 784  temporal reprojection
    uint  frame_index;                   // 848  temporal noise
    uint  ao_so_mode;                    // 852
    mat4  inv_view;                      // 864
} global;                                // 928

struct GPUDirectionalLight {             // std430, 32 bytes
    vec4 direction_and_intensity;        //  0  xyz direction the light travels, w intensity
    vec4 color_and_shadow;               // 16  xyz linear colour, w casts shadows (0 / 1)
};

struct GPUMaterialData {                 // std430, 80 bytes
    vec4  base_color_factor;             //  0
    vec4  emissive_factor;               // 16
    float metallic_factor;               // 32
    float roughness_factor;              // 36
    float normal_scale;                  // 40
    float occlusion_strength;            // 44
    uint  base_color_tex;                // 48  indices into textures[]
    uint  emissive_tex;                  // 52
    uint  metallic_roughness_tex;        // 56
    uint  normal_tex;                    // 60
    uint  occlusion_tex;                 // 64
    float alpha_cutoff;                  // 68
    uint  alpha_mode;                    // 72  ALPHA_MODE_*
    uint  _padding;                      // 76
};

struct GPUInstanceData {                 // std430, 128 bytes
    mat4 model;                          //   0
    mat3 normal_matrix;                  //  64  transpose(inverse(mat3(model))); std430
                                         //      lays its vec3 columns at a 16-byte stride
    uint material_index;                 // 112  into materials[]
    uint _padding0;                      // 116  the struct's size rounds up to its
    uint _padding1;                      // 120  16-byte alignment anyway; spelled out to
    uint _padding2;                      // 124  mirror the C++ struct
};

layout(std430, set = 0, binding = 1) readonly buffer DirectionalLightBuffer {
    GPUDirectionalLight directional_lights[];  // directional_light_count used
};

layout(std430, set = 0, binding = 2) readonly buffer MaterialBuffer {
    GPUMaterialData materials[];
};

layout(std430, set = 0, binding = 3) readonly buffer InstanceBuffer {
    GPUInstanceData instances[];
};

#ifdef HIMALAYA_RT
layout(set = 0, binding = 4) uniform accelerationStructureEXT tlas;

struct GeometryInfo {                    // std430, 24 bytes; GPUGeometryInfo in C++
    uint64_t vertex_buffer_address;      //  0  56-byte scalar vertices (pt_common.glsl)
    uint64_t index_buffer_address;       //  8  uint indices
    uint     material_buffer_offset;     // 16  index into materials[]
    uint     _padding;                   // 20
};

layout(std430, set = 0, binding = 5) readonly buffer GeometryInfoBuffer {
    GeometryInfo geometry_infos[];       // one per BLAS geometry (gl_InstanceCustomIndexEXT
                                         // + gl_GeometryIndexEXT)
};

// Walker/Vose alias table over the environment map's texels, weighted by luminance: pick an
// entry uniformly, keep it with probability `prob`, else take `alias_index`.
struct EnvAliasEntry {                   // std430, 8 bytes
    float prob;                          // 0
    uint  alias_index;                   // 4
};

layout(std430, set = 0, binding = 6) readonly buffer EnvAliasTable {
    float total_luminance;               // 0  sum over texels, for the sampling pdf
    uint  entry_count;                   // 4
    EnvAliasEntry entries[];             // 8
} env_alias_table;
#endif // HIMALAYA_RT

// ---- Set 1: bindless textures ----------------------------------------------------------
//
// The renderer indexes these with material / UBO indices, wrapped in nonuniformEXT() where
// the index may differ between invocations; it needs descriptor indexing
// (runtimeDescriptorArray, partially bound descriptors, non-uniform indexing of sampled
// images), so the arrays are unsized.
//
// A device without descriptor indexing (Mesa lavapipe, where shaderconf runs the library)
// cannot create a pipeline whose SPIR-V has a runtime descriptor array or non-uniform
// indexing. Its kernels define HIMALAYA_BINDLESS_CAPACITY (the harness passes it as a
// compiler define, e.g. 16): the arrays then have that fixed size, which core Vulkan
// supports with dynamically uniform indices (shaderSampledImageArrayDynamicIndexing), and
// nonuniformEXT() becomes the identity so that code written for the renderer compiles
// unchanged. That is exact only while every index is dynamically uniform, which the
// harness's kernels guarantee (their texture indices come from the UBO or push constants).
// An unsized array that is never indexed also works there (glslang sizes it to 1), so
// files that only declare these arrays need no define.
#ifdef HIMALAYA_BINDLESS_CAPACITY
#define nonuniformEXT(i) (i)
layout(set = 1, binding = 0) uniform sampler2D textures[HIMALAYA_BINDLESS_CAPACITY];
layout(set = 1, binding = 1) uniform samplerCube cubemaps[HIMALAYA_BINDLESS_CAPACITY];
#else
#extension GL_EXT_nonuniform_qualifier : require
layout(set = 1, binding = 0) uniform sampler2D textures[];
layout(set = 1, binding = 1) uniform samplerCube cubemaps[];
#endif

// ---- Set 2: render-target intermediates (partially bound) ------------------------------
//
// Written as their producing passes join the frame graph; a shader reads one only behind the
// FEATURE_* bit of its pass.
layout(set = 2, binding = 0) uniform sampler2D rt_hdr_color;
layout(set = 2, binding = 1) uniform sampler2D rt_depth_resolved;       // Reverse-Z depth
layout(set = 2, binding = 2) uniform sampler2D rt_normal_resolved;      // R10G10B10A2 (normal.glsl)
layout(set = 2, binding = 3) uniform sampler2D rt_ao_texture;           // FEATURE_AO
layout(set = 2, binding = 4) uniform sampler2D rt_contact_shadow_mask;  // FEATURE_CONTACT_SHADOWS
// Cascades as array layers. The sampler compares with GREATER_OR_EQUAL (Reverse-Z: a
// receiver is lit when its depth is >= the occluder depth stored in the map).
layout(set = 2, binding = 5) uniform sampler2DArrayShadow rt_shadow_map;
// The same image through a non-comparing sampler: raw depth for the PCSS blocker search.
layout(set = 2, binding = 6) uniform sampler2DArray rt_shadow_map_depth;

#endif // BINDINGS_GLSL
