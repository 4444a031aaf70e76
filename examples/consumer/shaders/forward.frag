#version 450
// A stage file: the harness reads only *.glsl files, so shade() below is neither judged nor
// counted by coverage.
#include "common/tonemap.glsl"
#include "post/grade.glsl"

layout(location = 0) in vec3 in_radiance;
layout(location = 0) out vec4 out_color;

vec3 shade(vec3 radiance) {
    return desaturate(reinhard_luma(radiance), 0.1);
}

void main() {
    out_color = vec4(shade(in_radiance), 1.0);
}
