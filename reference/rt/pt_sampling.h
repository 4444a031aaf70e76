// Port of glsl/rt/pt_sampling.glsl: the integer functions exactly, the float ones templated
// on the scalar (long double: the reference; Interval: what a conformant driver may return).
// See the GLSL file for the papers.
#pragma once

#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "reference/common/brdf.h"
#include "reference/numerics/branch.h"
#include "reference/numerics/math.h"

namespace sc::ref {

inline constexpr uint32_t SOBOL_DIMS = 128, SOBOL_BITS = 32;
inline constexpr float PT_PI_BELOW = 3.1415925f;  // the float below pi
static_assert(double(PT_PI_BELOW) < 3.14159265358979323846 && double(0x1.921fb6p+1f) > 3.14159265358979323846);

constexpr uint32_t pcg_hash(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

// directions: SOBOL_DIMS * SOBOL_BITS direction numbers, dimension-major.
inline uint32_t sobol_bits(std::span<const uint32_t> directions, uint32_t dim, uint32_t index) {
  if (dim >= SOBOL_DIMS) return pcg_hash(index ^ pcg_hash(dim));
  uint32_t r = 0;
  for (uint32_t bit = 0; index != 0; ++bit, index >>= 1)
    if (index & 1u) r ^= directions[dim * SOBOL_BITS + bit];
  return r;
}
inline float sobol_sample(std::span<const uint32_t> directions, uint32_t dim, uint32_t index) {
  return float(sobol_bits(directions, dim, index) >> 8) * 0x1p-24f;
}

// The blue-noise texel of dimension dim at a pixel (pt_sampling.glsl's blue_noise_texel).
inline glm::ivec2 blue_noise_texel(uint32_t dim, glm::ivec2 pixel, uint32_t frame_seed) {
  const uint32_t h = pcg_hash(frame_seed ^ pcg_hash(dim));
  return glm::ivec2((pixel.x + int(h & 127u)) & 127, (pixel.y + int((h >> 7) & 127u)) & 127);
}

template <class T> using v2 = glm::vec<2, T, glm::defaultp>;
template <class T> using v3 = glm::vec<3, T, glm::defaultp>;

template <class T>
v3<T> sample_cosine_hemisphere(v2<T> xi) {
  const T r = math::sqrt(xi.x);
  const T phi = T(PT_PI_BELOW) * (T(2) * xi.y - T(1));
  return {r * math::cos(phi), r * math::sin(phi), math::sqrt(math::max(T(1) - xi.x, T(0)))};
}

template <class T>
T pdf_cosine_hemisphere(T NdotL) {
  return NdotL * T(INV_PI);
}

template <class T>
v3<T> sample_ggx_vndf(v3<T> Ve, T roughness, v2<T> xi) {
  const T alpha = roughness * roughness;
  const v3<T> Vh = math::normalize(v3<T>(alpha * Ve.x, alpha * Ve.y, Ve.z));
  const T lensq = Vh.x * Vh.x + Vh.y * Vh.y;
  v3<T> T1;
  switch (greater_than(lensq, 0.0)) {
    case Branch::yes: T1 = v3<T>(-Vh.y, Vh.x, T(0)) * math::inversesqrt(lensq); break;
    case Branch::no: T1 = decided(v3<T>(T(1), T(0), T(0)), lensq); break;
    case Branch::either: return undecided_vec<3, T>();
  }
  const v3<T> T2 = math::cross(Vh, T1);
  const T r = math::sqrt(xi.x);
  const T phi = T(PT_PI_BELOW) * (T(2) * xi.y - T(1));
  const T t1 = r * math::cos(phi);
  T t2 = r * math::sin(phi);
  const T s = T(0.5) * (T(1) + Vh.z);
  t2 = (T(1) - s) * math::sqrt(math::max(T(1) - t1 * t1, T(0))) + s * t2;
  const v3<T> Nh = T1 * t1 + T2 * t2 + Vh * math::sqrt(math::max(T(0), T(1) - t1 * t1 - t2 * t2));
  return math::normalize(v3<T>(alpha * Nh.x, alpha * Nh.y, math::max(T(0), Nh.z)));
}

template <class T>
T G1_over_NdotV_SmithGGX(T NdotV, T a2) {
  return T(2) / (NdotV + math::sqrt(a2 + (T(1) - a2) * NdotV * NdotV));
}

template <class T>
T pdf_ggx_vndf(T NdotH, T NdotV, T VdotH, T roughness) {
  // if (VdotH <= 0 || NdotV <= 0 || NdotH <= 0) return 0
  const Branch fv = greater_than(VdotH, 0.0), fn = greater_than(NdotV, 0.0), fh = greater_than(NdotH, 0.0);
  if (fv == Branch::no || fn == Branch::no || fh == Branch::no) return decided(T(0), VdotH, NdotV, NdotH);
  if (fv == Branch::either || fn == Branch::either || fh == Branch::either) return undecided<T>();
  const T alpha = roughness * roughness;
  const T a2 = alpha * alpha;
  return T(0.25) * G1_over_NdotV_SmithGGX(NdotV, a2) * D_GGX(NdotH, roughness);
}

template <class T>
T luminance(v3<T> c) {
  return math::dot(c, v3<T>(T(0.2126f), T(0.7152f), T(0.0722f)));
}

// russian_roulette's two results: (survival probability, survive ? 1 : 0).
template <class T>
v2<T> russian_roulette(v3<T> throughput, uint32_t bounce, T rand_val) {
  if (bounce < 2) return {T(1), T(1)};
  const T p = math::clamp(luminance(throughput), T(0.05f), T(0.95f));
  // survive = rand_val < p: rand_val is an exact input, p an allowed set.
  T survive;
  switch (less_than(rand_val - p, 0.0)) {  // on an exact rand_val, rand_val < p
    case Branch::yes: survive = T(1); break;
    case Branch::no: survive = T(0); break;
    case Branch::either: survive = undecided<T>(); break;
  }
  return {p, survive};
}

template <class T>
T mis_power_heuristic(T pdf_a, T pdf_b) {
  const T a2 = pdf_a * pdf_a;
  const T d = a2 + pdf_b * pdf_b;
  switch (greater_than(d, 0.0)) {
    case Branch::yes: return a2 / d;
    case Branch::no: return decided(T(0), d);
    case Branch::either: break;
  }
  return undecided<T>();
}

}  // namespace sc::ref
