#version 330 core
// Premultiplied output for every mode: additive (ONE, ONE), alpha and premultiplied
// (ONE, ONE_MINUS_SRC_ALPHA). Depth test against the scene and soft fade done here,
// reading the scene depth texture (the pass has no depth attachment).
//
// Compiled per batch kind (game/render/particles.py), because a software rasterizer
// runs both sides of a branch on a uniform: TEXTURED (else a soft round dot), SOFT
// (fade over u_soft_distance, else a hard depth test), BLEND_MODE 0 additive,
// 1 alpha, 2 premultiplied, POINT_SPRITES (see particles.vert), LINEAR_SCENE_DEPTH
// (the low-res pass: its reduced depth holds view depth in g, no conversion needed).
#ifndef BLEND_MODE
#define BLEND_MODE 1
#endif
#ifdef POINT_SPRITES
flat in vec3 v_spin;
flat in vec2 v_cell;
uniform ivec2 u_flipbook;
#else
in vec2 v_uv;
in vec2 v_corner;
#endif
in vec4 v_colour;
in float v_view_depth;

#ifdef TEXTURED
uniform sampler2D u_texture;
#endif
uniform sampler2D u_scene_depth;
uniform vec2 u_near_far;
#ifdef SOFT
uniform float u_soft_distance;
#endif

out vec4 f_colour;

float linear_depth(float d) {
    float n = u_near_far.x, f = u_near_far.y;
    float z = d * 2.0 - 1.0;
    return 2.0 * n * f / (f + n - z * (f - n));
}

void main() {
#ifdef POINT_SPRITES
    // the point's square, in sprite units, turned back by the rotation: the quad's corner
    vec2 q = vec2(gl_PointCoord.x * 2.0 - 1.0, 1.0 - gl_PointCoord.y * 2.0) * v_spin.z;
    vec2 v_corner = vec2(v_spin.x * q.x + v_spin.y * q.y, -v_spin.y * q.x + v_spin.x * q.y);
    if (any(greaterThan(abs(v_corner), vec2(1.0)))) discard;   // outside the rotated sprite
    vec2 v_uv = (v_cell + vec2(v_corner.x * 0.5 + 0.5, 0.5 - v_corner.y * 0.5))
                / vec2(max(u_flipbook, ivec2(1)));
#endif
#ifdef TEXTURED
    vec4 tex = texture(u_texture, v_uv);
#else
    float r = length(v_corner);
    float dot_alpha = clamp(1.0 - r * r, 0.0, 1.0);
    vec4 tex = vec4(1.0, 1.0, 1.0, dot_alpha * dot_alpha);
#endif
    // same-size depth texture: fetch the texel under this fragment, no filtering
#ifdef LINEAR_SCENE_DEPTH
    float scene = texelFetch(u_scene_depth, ivec2(gl_FragCoord.xy), 0).g;   // reduced: view depth
#else
    float scene = linear_depth(texelFetch(u_scene_depth, ivec2(gl_FragCoord.xy), 0).r);
#endif
    float gap = scene - v_view_depth;
    if (gap <= 0.0) discard;
#ifdef SOFT
    float fade = clamp(gap / u_soft_distance, 0.0, 1.0);
#else
    float fade = 1.0;
#endif
    vec4 c = tex * v_colour;
#if BLEND_MODE == 2
    f_colour = c * fade;                    // colour already premultiplied
#else
    float a = c.a * fade;
    f_colour = vec4(c.rgb * a, BLEND_MODE == 0 ? 0.0 : a);
#endif
}
