// Cook-Torrance microfacet specular (GGX distribution, height-correlated Smith visibility,
// Schlick Fresnel) and the Lambertian diffuse term.
//   specular = D_GGX(NdotH, r) * V_SmithGGX(NdotV, NdotL, r) * F_Schlick(VdotH, F0)
//   diffuse  = Fd_Lambert(diffuse_color)
// Roughness is perceptual ("linear") roughness in [0, 1]; alpha = roughness^2.
#ifndef BRDF_GLSL
#define BRDF_GLSL

#include "common/constants.glsl"

// GGX / Trowbridge-Reitz normal distribution.
// Walter, Marschner, Li, Torrance 2007, "Microfacet Models for Refraction through Rough
// Surfaces", eq. 33: D(h) = a^2 / (pi * ((n.h)^2 (a^2 - 1) + 1)^2).
// Domain: NdotH in [0, 1], roughness in [0, 1]. At roughness 0 the distribution is a Dirac
// delta: the result is exactly 0 for NdotH < 1 and undefined (0/0) at NdotH = 1; renderers
// clamp roughness away from 0 before calling.
float D_GGX(float NdotH, float roughness) {
    float a  = roughness * roughness;
    float a2 = a * a;
    float d  = NdotH * NdotH * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// Smith height-correlated masking-shadowing, folded with the 1 / (4 NdotV NdotL) of the
// Cook-Torrance denominator into a visibility term.
// Heitz 2014, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", eq. 99;
// the form 0.5 / (NdotL sqrt(NdotV^2 (1 - a2) + a2) + NdotV sqrt(NdotL^2 (1 - a2) + a2)).
// The denominator vanishes when NdotV = NdotL = 0; EPSILON keeps the result finite there.
float V_SmithGGX(float NdotV, float NdotL, float roughness) {
    float a  = roughness * roughness;
    float a2 = a * a;
    float ggxV = NdotL * sqrt(NdotV * NdotV * (1.0 - a2) + a2);
    float ggxL = NdotV * sqrt(NdotL * NdotL * (1.0 - a2) + a2);
    return 0.5 / max(ggxV + ggxL, EPSILON);
}

// Schlick 1994, "An Inexpensive BRDF Model for Physically-based Rendering", eq. 15:
// F = F0 + (1 - F0) (1 - cos theta)^5.
vec3 F_Schlick(float VdotH, vec3 F0) {
    return F0 + (vec3(1.0) - F0) * pow(1.0 - VdotH, 5.0);
}

// Lambertian diffuse: albedo / pi, through INV_PI to avoid the division.
vec3 Fd_Lambert(vec3 diffuse_color) {
    return diffuse_color * INV_PI;
}

#endif // BRDF_GLSL
