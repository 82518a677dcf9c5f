#version 330 core
// Low-resolution particles, step 2 (when the frame is not resolved in the same pass):
// the upsampled premultiplied colour + coverage laid over the full-resolution linear frame
// with blend (ONE, ONE_MINUS_SRC_ALPHA).
#include "common/particles_upsample.glsl"
out vec4 f_colour;
void main() {
    f_colour = upsampled_particles();
}
