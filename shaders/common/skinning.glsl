// GPU linear-blend skinning: joint palette in an RGBA32F texture, K = 4 or 8 influences.
// Palette layout: joint k (palette base + local joint index) occupies 4 texels of row
// k / 64, starting at column (k % 64) * 4; texel c holds column c of the 4x4 matrix
// (matrices act on column vectors: v' = M v). Rows: up to 16384 -> 1M joints in all.
uniform sampler2D u_palette;

in uvec4 in_joints0;
in vec4 in_weights0;
#if INFLUENCES > 4
in uvec4 in_joints1;
in vec4 in_weights1;
#endif

mat4 palette_matrix(int k) {
    ivec2 p = ivec2((k % 64) * 4, k / 64);
    return mat4(texelFetch(u_palette, p, 0),
                texelFetch(u_palette, p + ivec2(1, 0), 0),
                texelFetch(u_palette, p + ivec2(2, 0), 0),
                texelFetch(u_palette, p + ivec2(3, 0), 0));
}

mat4 skin_matrix(int base) {
    mat4 m = in_weights0.x * palette_matrix(base + int(in_joints0.x))
           + in_weights0.y * palette_matrix(base + int(in_joints0.y))
           + in_weights0.z * palette_matrix(base + int(in_joints0.z))
           + in_weights0.w * palette_matrix(base + int(in_joints0.w));
#if INFLUENCES > 4
    m += in_weights1.x * palette_matrix(base + int(in_joints1.x))
       + in_weights1.y * palette_matrix(base + int(in_joints1.y))
       + in_weights1.z * palette_matrix(base + int(in_joints1.z))
       + in_weights1.w * palette_matrix(base + int(in_joints1.w));
#endif
    return m;
}

// Skins position, normal and tangent in place (normal and tangent by the blended
// matrix's upper 3x3, renormalized: palettes carry rotation and uniform scale).
void skin(int base, inout vec3 position, inout vec3 normal, inout vec3 tangent) {
    mat4 m = skin_matrix(base);
    position = (m * vec4(position, 1.0)).xyz;
    mat3 r = mat3(m);
    normal = normalize(r * normal);
    tangent = normalize(r * tangent);
}
