// Colour grading of the post pass.
#ifndef GRADE_GLSL
#define GRADE_GLSL

#include "common/luma.glsl" // from the library root

// Towards grey by `amount` in [0, 1], keeping luminance.
vec3 desaturate(vec3 rgb, float amount) {
    return mix(rgb, vec3(luminance(rgb)), amount);
}

#endif // GRADE_GLSL
