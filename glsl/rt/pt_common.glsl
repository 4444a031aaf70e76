// The path tracer's shared code for ray-tracing stages: ray payloads, the vertex and index
// data behind GeometryInfo's device addresses, hit attribute interpolation, and (through
// rt/pt_sampling.glsl) the sampling maths.
//
// Needs first: #define HIMALAYA_RT, then #include "common/bindings.glsl" (GeometryInfo,
// tlas). The sampling maths alone compiles in any stage: include rt/pt_sampling.glsl.
#ifndef PT_COMMON_GLSL
#define PT_COMMON_GLSL

#if !defined(HIMALAYA_RT) || !defined(BINDINGS_GLSL)
#error "rt/pt_common.glsl needs #define HIMALAYA_RT and common/bindings.glsl before it"
#endif

#extension GL_EXT_buffer_reference : require
#extension GL_EXT_scalar_block_layout : require

#include "rt/pt_sampling.glsl"

// ---- Payloads --------------------------------------------------------------------------------

// Locations of the payloads in traceRayEXT / rayPayloadEXT declarations.
#define PT_PAYLOAD_PRIMARY 0
#define PT_PAYLOAD_SHADOW  1

// What the closest-hit shader hands back to the ray generation shader for one bounce.
struct PrimaryPayload {
    vec3  position;        // world-space hit point
    float hit_distance;    // < 0: the ray missed (the miss shader sets it)
    vec3  shading_normal;  // world space, facing the ray's origin side
    uint  material_index;  // into materials[]
    vec3  face_normal;     // geometric normal of the triangle, world space
    uint  _padding;
    vec2  uv0;
    vec2  uv1;
    vec4  tangent;         // world-space xyz, w the bitangent sign
};

// Shadow rays only ask whether anything is in the way (the miss shader clears `occluded`).
struct ShadowPayload {
    uint occluded;
};

// ---- Geometry through buffer references ----------------------------------------------------

// The renderer's vertex: 56 bytes, scalar layout (interface.md).
struct PtVertex {
    vec3 position;  //  0
    vec3 normal;    // 12
    vec2 uv0;       // 24
    vec4 tangent;   // 32
    vec2 uv1;       // 48
};
layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer PtVertexBuffer {
    PtVertex vertices[];
};
layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer PtIndexBuffer {
    uint indices[];
};

// The attributes at a hit, in the geometry's object space (the caller applies
// gl_ObjectToWorldEXT): barycentric interpolation of the three vertices of triangle
// `primitive` (gl_PrimitiveID), with bary = the hit attribute (weights of vertices 1 and 2).
struct HitAttributes {
    vec3 position;
    vec3 normal;       // interpolated vertex normal, normalised
    vec3 face_normal;  // normalize(cross(p1 - p0, p2 - p0)): winding order decides the side
    vec4 tangent;      // interpolated xyz (not normalised: get_shading_normal handles that), w of vertex 0
    vec2 uv0;
    vec2 uv1;
};

HitAttributes interpolate_hit(GeometryInfo geo, vec2 bary, int primitive) {
    PtIndexBuffer ib = PtIndexBuffer(geo.index_buffer_address);
    PtVertexBuffer vb = PtVertexBuffer(geo.vertex_buffer_address);
    uint base = uint(primitive) * 3u;
    PtVertex v0 = vb.vertices[ib.indices[base]];
    PtVertex v1 = vb.vertices[ib.indices[base + 1u]];
    PtVertex v2 = vb.vertices[ib.indices[base + 2u]];
    vec3 w = vec3(1.0 - bary.x - bary.y, bary.x, bary.y);

    HitAttributes h;
    h.position = v0.position * w.x + v1.position * w.y + v2.position * w.z;
    h.normal = normalize(v0.normal * w.x + v1.normal * w.y + v2.normal * w.z);
    h.face_normal = normalize(cross(v1.position - v0.position, v2.position - v0.position));
    h.tangent = vec4(v0.tangent.xyz * w.x + v1.tangent.xyz * w.y + v2.tangent.xyz * w.z, v0.tangent.w);
    h.uv0 = v0.uv0 * w.x + v1.uv0 * w.y + v2.uv0 * w.z;
    h.uv1 = v0.uv1 * w.x + v1.uv1 * w.y + v2.uv1 * w.z;
    return h;
}

#endif // PT_COMMON_GLSL
