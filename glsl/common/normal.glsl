// Tangent-space normal mapping and the R10G10B10A2 normal-buffer encoding.
//
// Callers pass pre-sampled values (the BC5 RG texel, the interpolated vertex normal and
// tangent): this file reads no resource and includes nothing.
#ifndef NORMAL_GLSL
#define NORMAL_GLSL

// Squared length below which a tangent (after removing its component along N) counts as
// degenerate: 1e-8, a length of 1e-4 (constants.glsl's EPSILON). Malformed meshes carry zero
// tangents, and a tangent parallel to N spans no plane; both would give NaN from normalize.
const float NORMAL_TANGENT_EPSILON2 = 1e-8;

// World-space shading normal from a BC5 tangent-space normal map.
//   N            interpolated geometric normal (world space)
//   tangent      xyz interpolated tangent, w the bitangent sign (glTF / MikkTSpace:
//                B = cross(N, T) * w; Mikkelsen 2008, "Simulation of Wrinkled Surfaces
//                Revisited")
//   normal_rg    the BC5 RG texel in [0, 1]; BC5 stores x and y only, and the normal points
//                out of the surface, so z = sqrt(1 - dot(xy, xy)) (clamped at 0 for texels
//                just outside the unit disk after compression)
//   normal_scale glTF normalTexture.scale: scales x and y of the tangent-space normal
//                (glTF 2.0, 3.9.3: normalize((n * 2 - 1) * vec3(scale, scale, 1)))
// The tangent is re-orthogonalised against N (Gram-Schmidt) so that an interpolated tangent
// still forms an orthonormal frame. A degenerate tangent returns N unchanged; so does a
// mapped normal of zero length (normal_scale 0 on a texel at the rim of the disk, where z = 0).
vec3 get_shading_normal(vec3 N, vec4 tangent, vec2 normal_rg, float normal_scale) {
    vec3 t = tangent.xyz - N * dot(N, tangent.xyz);
    float t2 = dot(t, t);
    if (t2 < NORMAL_TANGENT_EPSILON2) return N;
    vec3 T = t * inversesqrt(t2);
    vec3 B = cross(N, T) * tangent.w;

    vec2 xy = normal_rg * 2.0 - 1.0;
    float z = sqrt(max(1.0 - dot(xy, xy), 0.0));
    xy *= normal_scale;

    vec3 n = T * xy.x + B * xy.y + N * z;
    float n2 = dot(n, n);
    if (n2 < NORMAL_TANGENT_EPSILON2) return N;
    return n * inversesqrt(n2);
}

// Unit normal -> R10G10B10A2_UNORM texel: [-1, 1] mapped linearly onto [0, 1], alpha 1.
// Linear, so the average of encodings (an MSAA resolve) decodes to the average normal.
vec4 encode_normal_r10g10b10a2(vec3 n) {
    return vec4(n * 0.5 + 0.5, 1.0);
}

// R10G10B10A2_UNORM texel -> unit normal: the inverse map, renormalised (quantisation and
// averaging shorten the vector). Undefined for the texel (0.5, 0.5, 0.5), the zero vector.
vec3 decode_normal_r10g10b10a2(vec4 encoded) {
    return normalize(encoded.xyz * 2.0 - 1.0);
}

#endif // NORMAL_GLSL
