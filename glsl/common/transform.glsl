// Spatial transformations.
#ifndef TRANSFORM_GLSL
#define TRANSFORM_GLSL

// Rotates a direction about +Y by the yaw theta whose sine and cosine are s and c (the IBL
// rotation: GlobalUBO.ibl_rotation_sin / _cos, computed once on the CPU). The rotation matrix
//   | c  0  s |
//   | 0  1  0 |
//   |-s  0  c |
// turns +Z towards +X for positive theta (right-handed, counter-clockwise seen from +Y).
vec3 rotate_y(vec3 d, float s, float c) {
    return vec3(c * d.x + s * d.z, d.y, c * d.z - s * d.x);
}

#endif // TRANSFORM_GLSL
