#version 330 core
// Premultiplied output for every mode: additive (ONE, ONE), alpha and premultiplied
// (ONE, ONE_MINUS_SRC_ALPHA). Depth test against the scene and soft fade done here,
// reading the scene depth texture (the pass has no depth attachment).
in vec2 v_uv;
in vec2 v_corner;
in vec4 v_colour;
in float v_view_depth;

uniform sampler2D u_texture;
uniform bool u_has_texture;
uniform sampler2D u_scene_depth;
uniform vec2 u_near_far;
uniform vec2 u_viewport;
uniform float u_soft_distance;
uniform int u_blend_mode;  // 0 additive, 1 alpha, 2 premultiplied

out vec4 f_colour;

float linear_depth(float d) {
    float n = u_near_far.x, f = u_near_far.y;
    float z = d * 2.0 - 1.0;
    return 2.0 * n * f / (f + n - z * (f - n));
}

void main() {
    vec4 tex;
    if (u_has_texture) {
        tex = texture(u_texture, v_uv);
    } else {
        float r = length(v_corner);
        float a = clamp(1.0 - r * r, 0.0, 1.0);  // a soft round dot
        tex = vec4(1.0, 1.0, 1.0, a * a);
    }
    float scene = linear_depth(texture(u_scene_depth, gl_FragCoord.xy / u_viewport).r);
    float gap = scene - v_view_depth;
    if (gap <= 0.0) discard;
    float fade = u_soft_distance > 0.0 ? clamp(gap / u_soft_distance, 0.0, 1.0) : 1.0;
    vec4 c = tex * v_colour;
    if (u_blend_mode == 2) {
        f_colour = c * fade;                    // colour already premultiplied
    } else {
        float a = c.a * fade;
        f_colour = vec4(c.rgb * a, u_blend_mode == 0 ? 0.0 : a);
    }
}
