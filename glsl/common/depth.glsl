// Reverse-Z depth to linear view distance.
//
// Reverse-Z (near plane at depth 1, far plane at 0) spends the float's dense range near 0 on
// the far distances, where a conventional [0, 1] depth loses almost all precision.
// Needs common/bindings.glsl first: it reads global.projection.
#ifndef DEPTH_GLSL
#define DEPTH_GLSL

// Raw depth d (Reverse-Z, in [0, 1]) to the positive view-space distance -vz.
//
// A perspective projection P (column-major, P[col][row]) gives clip z = P[2][2] vz + P[3][2]
// and clip w = -vz, so d = (P[2][2] vz + P[3][2]) / (-vz). Solved for -vz:
//     -vz = P[3][2] / (d + P[2][2]),
// one addition and one division instead of unprojecting through inv_projection. For a finite
// Reverse-Z frustum P[2][2] = n / (f - n) and P[3][2] = n f / (f - n): d = 1 gives n, d = 0
// gives f. With an infinite far plane P[2][2] = 0 and P[3][2] = n: the distance is n / d, and
// d = 0 (a cleared depth, the sky) is +infinity.
float linearize_depth(float d) {
    return global.projection[3][2] / (d + global.projection[2][2]);
}

#endif // DEPTH_GLSL
