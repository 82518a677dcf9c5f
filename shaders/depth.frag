#version 330 core
// Shadow casters write depth only; alpha-cutout materials (ALPHA_TEST, Material.alpha_cutoff
// > 0) cut holes; the others compile to an empty shader, keeping early depth tests.
in vec2 v_uv;
uniform sampler2D u_base_texture;
uniform vec4 u_base_colour;
uniform float u_alpha_cutoff;
void main() {
#ifdef ALPHA_TEST
    if (texture(u_base_texture, v_uv).a * u_base_colour.a < u_alpha_cutoff) discard;
#endif
}
