// Sampling maths of the path tracer: hashes, the Sobol sequence, Cranley-Patterson rotation,
// BRDF importance sampling and its densities, Russian roulette and MIS. Pure maths apart from
// the Sobol table (a storage buffer) and rand_pt's blue-noise texture, so that it compiles
// in a compute shader: the default driver (lavapipe) has no ray tracing, and shaderconf
// tests these functions there. rt/pt_common.glsl includes this file and adds what needs
// ray-tracing stages.
//
// Conventions: tangent space with z along the shading normal; linear ("perceptual")
// roughness, alpha = roughness^2, as brdf.glsl; directions point away from the surface.
#ifndef PT_SAMPLING_GLSL
#define PT_SAMPLING_GLSL

#include "common/brdf.glsl"

// ---- Hashes and sequences -----------------------------------------------------------------

// PCG hash: one step of the PCG-RXS-M-XS 32-bit generator as a hash. Jarzynski, Olano 2020,
// "Hash Functions for GPU Rendering", JCGT 9(3), sec. 2 and the pcg listing; O'Neill 2014,
// "PCG: A Family of Simple Fast Space-Efficient Statistically Good Algorithms for Random
// Number Generation". Integer maths only: every driver returns the same bits.
uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// The Sobol table: SOBOL_DIMS dimensions x 32 direction numbers, dimension-major
// (sobol_directions[dim * 32 + bit]), from Joe & Kuo's new-joe-kuo-6.21201 primitive
// polynomials and initial direction numbers (Joe, Kuo 2008, "Constructing Sobol sequences
// with better two-dimensional projections", SIAM J. Sci. Comput. 30). The renderer uploads
// it once; shaderconf generates it with tools/generators/gen_sobol from the table Boost ships.
const uint SOBOL_DIMS = 128u;
const uint SOBOL_BITS = 32u;
layout(std430, set = 3, binding = 3) readonly buffer SobolDirections {
    uint sobol_directions[];  // SOBOL_DIMS * SOBOL_BITS
};

// 2^-24: a 24-bit integer times this is exact in float, and below 1.
const float PT_INV_2_24 = 5.9604644775390625e-8;

// The Sobol point of index sample_index in dimension dim (Sobol 1967; Bratley, Fox 1988,
// ACM TOMS 14, algorithm 659): the XOR of the direction numbers of the index's set bits, in
// natural (not Gray-code) order, so that any index is reachable directly. Dimensions past the
// table fall back to a PCG hash of (dim, index): uniform, not low-discrepancy.
// The 32-bit result keeps its top 24 bits: float(bits >> 8) * 2^-24 is exact, so the value
// is the same on every driver and lies in [0, 1 - 2^-24] (float(bits) * 2^-32 would round
// the largest integers up to 1.0).
uint sobol_bits(uint dim, uint sample_index) {
    if (dim >= SOBOL_DIMS) return pcg_hash(sample_index ^ pcg_hash(dim));
    uint result = 0u;
    uint base = dim * SOBOL_BITS;
    for (uint bit = 0u; sample_index != 0u; ++bit, sample_index >>= 1u)
        if ((sample_index & 1u) != 0u) result ^= sobol_directions[base + bit];
    return result;
}
float sobol_sample(uint dim, uint sample_index) {
    return float(sobol_bits(dim, sample_index) >> 8u) * PT_INV_2_24;
}

// Cranley-Patterson rotation (Cranley, Patterson 1976, "Randomization of number theoretic
// methods for multiple integration", SIAM J. Numer. Anal. 13): shift a point by an offset
// modulo 1. With u <= 1 - 2^-24 and offset <= 1 the sum is below 2, and fract of a value in
// [1, 2) is exact, so the result lies in [0, 1).
float cranley_patterson(float u, float offset) {
    return fract(u + offset);
}

// The blue-noise texel that rotates dimension dim of pixel `pixel`: the pixel's own texel,
// tiled every BLUE_NOISE_SIZE pixels, shifted by a hash of (dim, frame_seed) so that the
// dimensions of one pixel, and the frames, use decorrelated offsets (Heitz, Belcour 2019,
// "Distributing Monte Carlo Errors as a Blue Noise in Screen Space by Permuting Pixel
// Seeds Between Frames", likewise give each dimension its own offset of one blue-noise mask).
const int BLUE_NOISE_SIZE = 128;
ivec2 blue_noise_texel(uint dim, ivec2 pixel, uint frame_seed) {
    uint h = pcg_hash(frame_seed ^ pcg_hash(dim));
    ivec2 shift = ivec2(int(h & 127u), int((h >> 7u) & 127u));
    return (pixel + shift) & (BLUE_NOISE_SIZE - 1);
}

#ifdef BINDINGS_GLSL
// The path tracer's random number for dimension dim of sample sample_index at a pixel:
// Sobol, rotated by the pixel's blue-noise value (blue_noise_index: the 128 x 128
// single-channel blue-noise texture in textures[], read unfiltered with texelFetch). The
// index is the same for every invocation (it comes from the UBO or push constants), so the
// nonuniformEXT is only a qualifier for the bindless array.
float rand_pt(uint dim, uint sample_index, ivec2 pixel, uint frame_seed, uint blue_noise_index) {
    float u = sobol_sample(dim, sample_index);
    float offset = texelFetch(textures[nonuniformEXT(blue_noise_index)],
                              blue_noise_texel(dim, pixel, frame_seed), 0).r;
    return cranley_patterson(u, offset);
}
#endif // BINDINGS_GLSL

// ---- Angles -------------------------------------------------------------------------------

// sin and cos are only bounded for arguments in [-pi, pi] (precision.md; outside, nothing is
// promised), and float(PI) is above pi. Azimuths are therefore drawn as
// PT_PI_BELOW * (2 xi - 1) in [-pi, pi): the float just below pi keeps every rounding of the
// product inside the bounded range. That is the usual 2 pi xi shifted by pi, which only
// rotates a uniform azimuth.
const float PT_PI_BELOW = 3.1415925;  // 0x40490fda, the float below pi

// ---- Cosine-weighted hemisphere -----------------------------------------------------------

// Malley's method: a uniform point of the unit disk (r = sqrt(xi.x), polar), lifted to the
// hemisphere. Density cos(theta) / pi (Pharr, Jakob, Humphreys, "Physically Based Rendering",
// 3rd ed., sec. 13.6.3).
vec3 sample_cosine_hemisphere(vec2 xi) {
    float r = sqrt(xi.x);
    float phi = PT_PI_BELOW * (2.0 * xi.y - 1.0);
    return vec3(r * cos(phi), r * sin(phi), sqrt(max(1.0 - xi.x, 0.0)));
}

float pdf_cosine_hemisphere(float NdotL) {
    return NdotL * INV_PI;
}

// ---- GGX visible normals --------------------------------------------------------------------

// Samples a microfacet normal H from the distribution of normals visible from Ve (tangent
// space, z = normal): Heitz 2018, "Sampling the GGX Distribution of Visible Normals", JCGT
// 7(4), listing 1. Ve is stretched to the hemisphere configuration, a point of the projected
// disk is drawn (warped towards the visible half), lifted to the hemisphere and unstretched.
// Only back-facing microfacets get zero weight. L = reflect(-Ve, H) is the sampled direction.
vec3 sample_ggx_vndf(vec3 Ve, float roughness, vec2 xi) {
    float alpha = roughness * roughness;
    vec3 Vh = normalize(vec3(alpha * Ve.x, alpha * Ve.y, Ve.z));
    float lensq = Vh.x * Vh.x + Vh.y * Vh.y;
    vec3 T1 = lensq > 0.0 ? vec3(-Vh.y, Vh.x, 0.0) * inversesqrt(lensq) : vec3(1.0, 0.0, 0.0);
    vec3 T2 = cross(Vh, T1);
    float r = sqrt(xi.x);
    float phi = PT_PI_BELOW * (2.0 * xi.y - 1.0);
    float t1 = r * cos(phi);
    float t2 = r * sin(phi);
    float s = 0.5 * (1.0 + Vh.z);
    t2 = (1.0 - s) * sqrt(max(1.0 - t1 * t1, 0.0)) + s * t2;
    vec3 Nh = t1 * T1 + t2 * T2 + sqrt(max(0.0, 1.0 - t1 * t1 - t2 * t2)) * Vh;
    return normalize(vec3(alpha * Nh.x, alpha * Nh.y, max(0.0, Nh.z)));
}

// Smith's masking for GGX over NdotV: G1(V) / NdotV = 2 / (NdotV + sqrt(a2 + (1 - a2)
// NdotV^2)) (Heitz 2014, "Understanding the Masking-Shadowing Function", eq. 72 and 86, with
// Lambda = (-1 + sqrt(1 + alpha^2 tan^2)) / 2). Kept as a quotient so that a grazing view
// (NdotV near 0) does not underflow G1 before the division by NdotV.
float G1_over_NdotV_SmithGGX(float NdotV, float a2) {
    return 2.0 / (NdotV + sqrt(a2 + (1.0 - a2) * NdotV * NdotV));
}

// Density of L = reflect(-V, H) when H is drawn by sample_ggx_vndf, per unit solid angle of
// L: D_V(H) / (4 VdotH), with the visible-normal density D_V(H) = G1(V) max(0, VdotH) D(H) /
// NdotV (Heitz 2018, eq. 1 and 17), i.e. G1(V) D(H) / (4 NdotV) once VdotH cancels (computed
// that way: no underflow of G1 * VdotH at grazing angles). VdotH still decides the support:
// a microfacet facing away from V, or below the surface (NdotH <= 0, which D_GGX's even
// polynomial alone would not reject), has density 0; so has a view below the horizon.
float pdf_ggx_vndf(float NdotH, float NdotV, float VdotH, float roughness) {
    if (VdotH <= 0.0 || NdotV <= 0.0 || NdotH <= 0.0) return 0.0;
    float alpha = roughness * roughness;
    float a2 = alpha * alpha;
    return 0.25 * G1_over_NdotV_SmithGGX(NdotV, a2) * D_GGX(NdotH, roughness);
}

// ---- Path termination and combination -----------------------------------------------------

// Rec. 709 / sRGB luminance of linear RGB (ITU-R BT.709-6, item 3.3).
float luminance(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// Russian roulette (Arvo, Kirk 1990, "Particle Transport and Image Synthesis"): from bounce 2
// on, a path survives with probability p = clamp(luminance(throughput), 0.05, 0.95), and the
// caller divides the throughput by p on survival, which keeps the estimator unbiased. The
// clamp keeps dim paths alive sometimes and bright ones from living forever. Before bounce 2
// every path survives (p = 1).
float russian_roulette(vec3 throughput, uint bounce, float rand_val, out bool survive) {
    if (bounce < 2u) {
        survive = true;
        return 1.0;
    }
    float p = clamp(luminance(throughput), 0.05, 0.95);
    survive = rand_val < p;
    return p;
}

// Veach's power heuristic with beta = 2 (Veach 1997, thesis, sec. 9.2.4): the weight of a
// sample drawn from strategy a, pdf_a^2 / (pdf_a^2 + pdf_b^2); 0 when both densities are 0.
float mis_power_heuristic(float pdf_a, float pdf_b) {
    float a2 = pdf_a * pdf_a;
    float d = a2 + pdf_b * pdf_b;
    return d > 0.0 ? a2 / d : 0.0;
}

#endif // PT_SAMPLING_GLSL
