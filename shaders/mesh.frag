#version 330 core
#include "common/lighting.glsl"

in vec3 v_world_position;
in vec3 v_world_normal;
in vec4 v_world_tangent;
in vec2 v_uv;

uniform vec3 u_camera_position;
uniform vec4 u_base_colour;        // linear RGBA factor
uniform sampler2D u_base_texture;  // sRGB texture (decoded by the sampler)
uniform sampler2D u_normal_texture;// tangent-space normal map, linear
uniform float u_normal_strength;
uniform float u_specular;
uniform float u_shininess;
uniform float u_alpha_cutoff;      // > 0: alpha-tested (cutout) material

out vec4 f_colour;

// MATTE (Material.matte): Lambert only, no normal map and no specular: a compile-time
// switch, since a software rasterizer pays for both sides of a runtime branch.
// ALPHA_TEST (Material.alpha_cutoff > 0): the cutout's discard, compiled in only for
// such materials, since any discard turns off early depth testing.
void main() {
    vec4 base = texture(u_base_texture, v_uv) * u_base_colour;
#ifdef ALPHA_TEST
    if (base.a < u_alpha_cutoff) discard;
#endif
    vec3 N = normalize(v_world_normal);
    if (!gl_FrontFacing) N = -N;
#ifdef MATTE
    vec3 V = vec3(0.0, 1.0, 0.0);   // unused: no specular term
    f_colour = vec4(shade(v_world_position, N, V, base.rgb, 0.0, 1.0), base.a);
#else
    vec3 T = v_world_tangent.xyz - N * dot(N, v_world_tangent.xyz);
    float tl = length(T);
    if (tl > 1e-5) {
        T /= tl;
        // B points along +v (down the image: UV origin top-left); normal maps are
        // OpenGL-convention (green = up the image = -B).
        vec3 B = cross(N, T) * (v_world_tangent.w < 0.0 ? -1.0 : 1.0);
        vec3 m = texture(u_normal_texture, v_uv).xyz * 2.0 - 1.0;
        m.xy *= u_normal_strength;
        N = normalize(mat3(T, -B, N) * m);
    }
    vec3 V = normalize(u_camera_position - v_world_position);
    f_colour = vec4(shade(v_world_position, N, V, base.rgb, u_specular, u_shininess), base.a);
#endif
}
