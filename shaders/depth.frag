#version 330 core
// Shadow casters write depth only; alpha-cutout materials (u_alpha_cutoff > 0) cut holes.
in vec2 v_uv;
uniform sampler2D u_base_texture;
uniform vec4 u_base_colour;
uniform float u_alpha_cutoff;
void main() {
    if (u_alpha_cutoff > 0.0 && texture(u_base_texture, v_uv).a * u_base_colour.a < u_alpha_cutoff) discard;
}
