// Tone mapping of the forward pass's HDR colour.
#ifndef TONEMAP_GLSL
#define TONEMAP_GLSL

#include "luma.glsl" // beside this file: common/luma.glsl

// Reinhard on luminance: the colour scaled by 1 / (1 + L), so that hue and saturation stay and
// L maps [0, inf) onto [0, 1). Domain: linear RGB >= 0.
vec3 reinhard_luma(vec3 rgb) {
    return rgb / (1.0 + luminance(rgb));
}

#endif // TONEMAP_GLSL
