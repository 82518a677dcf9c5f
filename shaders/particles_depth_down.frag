#version 330 core
// Low-resolution particles, step 1: the scene depth reduced to the particle target's
// size. Each low-res texel keeps the NEAREST depth of the full-res texels it covers, so
// a particle is never drawn over geometry that hides any part of the texel; the
// composite's nearest-depth upsampling puts the background's particles back at edges.
// r: window depth (what particles.frag reads), g: the same as linear view depth (metres,
// what the composite compares).
uniform sampler2D u_depth;      // full-resolution window depth
uniform vec2 u_ratio;           // full-res texels per low-res texel (x, y), >= 1
uniform vec2 u_near_far;
out vec2 f_depth;

float linear_depth(float d) {
    float n = u_near_far.x, f = u_near_far.y;
    float z = d * 2.0 - 1.0;
    return 2.0 * n * f / (f + n - z * (f - n));
}

void main() {
    ivec2 full = textureSize(u_depth, 0);
    ivec2 lo = ivec2(floor((gl_FragCoord.xy - 0.5) * u_ratio));
    ivec2 hi = min(ivec2(ceil((gl_FragCoord.xy + 0.5) * u_ratio)), full) - 1;
    float nearest = 1.0;
    for (int y = lo.y; y <= hi.y; ++y)
        for (int x = lo.x; x <= hi.x; ++x)
            nearest = min(nearest, texelFetch(u_depth, ivec2(x, y), 0).r);
    f_depth = vec2(nearest, linear_depth(nearest));
}
