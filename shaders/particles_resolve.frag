#version 330 core
// Low-resolution particles, step 2 fused with the sRGB resolve (saves a blended pass into
// the RGBA16F frame): frame' = particles.rgb + (1 - particles.a) * frame, then exposure,
// clamp and sRGB encoding exactly as resolve.frag.
#include "common/colour.glsl"
#include "common/particles_upsample.glsl"
in vec2 v_uv;
uniform sampler2D u_colour;
uniform float u_exposure;
out vec4 f_colour;
void main() {
    vec4 p = upsampled_particles();
    vec4 c = texture(u_colour, v_uv);
    c = p + (1.0 - p.a) * c;
    f_colour = vec4(linear_to_srgb(c.rgb * u_exposure), clamp(c.a, 0.0, 1.0));
}
