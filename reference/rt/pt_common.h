// Port of glsl/rt/pt_common.glsl's interpolate_hit and the vertex it reads through
// GeometryInfo's buffer references (the renderer's 56-byte scalar vertex, interface.md).
// Templated on the scalar like the other ports: long double for the reference value,
// Interval for the set a conformant driver may return. The barycentrics are an input here:
// on the GPU they come from the ray-triangle intersection, which the Vulkan specification
// gives no precision for, so a judge takes the values the hardware reported.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include <glm/glm.hpp>

#include "reference/numerics/math.h"

namespace sc::ref {

// pt_common.glsl's PtVertex: scalar layout, 56 bytes, no padding.
struct PtVertex {
  glm::vec3 position;  //  0
  glm::vec3 normal;    // 12
  glm::vec2 uv0;       // 24
  glm::vec4 tangent;   // 32  xyz tangent, w bitangent sign
  glm::vec2 uv1;       // 48
};
static_assert(std::is_standard_layout_v<PtVertex>);
static_assert(sizeof(PtVertex) == 56);
static_assert(offsetof(PtVertex, position) == 0);
static_assert(offsetof(PtVertex, normal) == 12);
static_assert(offsetof(PtVertex, uv0) == 24);
static_assert(offsetof(PtVertex, tangent) == 32);
static_assert(offsetof(PtVertex, uv1) == 48);

template <int N, class T> using vec_t = glm::vec<N, T, glm::defaultp>;

template <class T>
struct HitAttributes {
  vec_t<3, T> position;
  vec_t<3, T> normal;       // normalize of the interpolated vertex normals
  vec_t<3, T> face_normal;  // normalize(cross(p1 - p0, p2 - p0))
  vec_t<4, T> tangent;      // interpolated xyz, w of vertex 0
  vec_t<2, T> uv0;
  vec_t<2, T> uv1;
  // The 17 scalars in the order above (position.x first, uv1.y last).
  static constexpr int kScalars = 17;
  T operator[](int i) const {
    if (i < 3) return position[i];
    if (i < 6) return normal[i - 3];
    if (i < 9) return face_normal[i - 6];
    if (i < 13) return tangent[i - 9];
    if (i < 15) return uv0[i - 13];
    return uv1[i - 15];
  }
};
// "position.x", ..., "uv1.y": the names of HitAttributes' scalars, for messages.
inline const char* hit_attribute_name(int i) {
  static const char* names[HitAttributes<float>::kScalars] = {
      "position.x", "position.y", "position.z", "normal.x", "normal.y", "normal.z",
      "face_normal.x", "face_normal.y", "face_normal.z", "tangent.x", "tangent.y", "tangent.z",
      "tangent.w", "uv0.x", "uv0.y", "uv1.x", "uv1.y"};
  return i >= 0 && i < HitAttributes<float>::kScalars ? names[i] : "?";
}

template <class T, int N>
vec_t<N, T> lift(const glm::vec<N, float, glm::defaultp>& v) {
  vec_t<N, T> r;
  for (int i = 0; i < N; ++i) r[i] = T(double(v[i]));
  return r;
}

// The three vertices of a triangle, bary = the hit attribute (weights of vertices 1 and 2),
// as the GLSL writes it.
template <class T>
HitAttributes<T> interpolate_hit(const PtVertex& v0, const PtVertex& v1, const PtVertex& v2, vec_t<2, T> bary) {
  const vec_t<3, T> w(T(1) - bary.x - bary.y, bary.x, bary.y);
  const auto interp3 = [&](const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    return lift<T>(a) * w.x + lift<T>(b) * w.y + lift<T>(c) * w.z;
  };
  const auto interp2 = [&](const glm::vec2& a, const glm::vec2& b, const glm::vec2& c) {
    return lift<T>(a) * w.x + lift<T>(b) * w.y + lift<T>(c) * w.z;
  };
  HitAttributes<T> h;
  h.position = interp3(v0.position, v1.position, v2.position);
  h.normal = math::normalize(interp3(v0.normal, v1.normal, v2.normal));
  h.face_normal = math::normalize(math::cross(lift<T>(v1.position) - lift<T>(v0.position),
                                              lift<T>(v2.position) - lift<T>(v0.position)));
  const vec_t<3, T> t = interp3(glm::vec3(v0.tangent), glm::vec3(v1.tangent), glm::vec3(v2.tangent));
  h.tangent = vec_t<4, T>(t.x, t.y, t.z, T(double(v0.tangent.w)));
  h.uv0 = interp2(v0.uv0, v1.uv0, v2.uv0);
  h.uv1 = interp2(v0.uv1, v1.uv1, v2.uv1);
  return h;
}

// The GLSL's lookup: triangle `primitive` of an index buffer into a vertex buffer.
template <class T>
HitAttributes<T> interpolate_hit(std::span<const PtVertex> vertices, std::span<const uint32_t> indices,
                                 vec_t<2, T> bary, int primitive) {
  const size_t base = size_t(primitive) * 3;
  return interpolate_hit<T>(vertices[indices[base]], vertices[indices[base + 1]], vertices[indices[base + 2]], bary);
}

}  // namespace sc::ref
