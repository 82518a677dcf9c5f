#version 330 core
// Linear HDR colour -> 8-bit sRGB output (exposure, then clamp; no tone curve).
#include "common/colour.glsl"
in vec2 v_uv;
uniform sampler2D u_colour;
uniform float u_exposure;
out vec4 f_colour;
void main() {
    vec4 c = texture(u_colour, v_uv);
    f_colour = vec4(linear_to_srgb(c.rgb * u_exposure), clamp(c.a, 0.0, 1.0));
}
