#version 330 core
// The HUD / menu overlay (straight alpha, already sRGB-encoded) over the resolved frame.
in vec2 v_uv;
uniform sampler2D u_overlay;
out vec4 f_colour;
void main() {
    f_colour = texture(u_overlay, v_uv);
}
