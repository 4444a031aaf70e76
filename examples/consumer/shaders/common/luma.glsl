// Relative luminance of linear Rec. 709 RGB (ITU-R BT.709-6, item 3.2 weights).
#ifndef LUMA_GLSL
#define LUMA_GLSL

const vec3 LUMA_REC709 = vec3(0.2126, 0.7152, 0.0722);

float luminance(vec3 rgb) {
    return dot(rgb, LUMA_REC709);
}

#endif // LUMA_GLSL
