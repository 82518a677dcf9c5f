// Low-resolution particles: the premultiplied colour + coverage for this full-res pixel,
// upsampled nearest-depth. Where the four low-res texels around the pixel all saw about
// this pixel's scene depth, the colour is filtered bilinearly (smooth); across a depth
// edge, the texel whose depth is nearest this pixel's is used alone, so particles behind
// a silhouette do not bleed over it (no halo) and those in front are not cut.
uniform sampler2D u_particles;   // low-res RGBA16F, premultiplied colour + coverage
uniform sampler2D u_low_depth;   // low-res RG32F: window depth, linear depth (nearest of each block)
uniform sampler2D u_scene_depth; // full-res window depth
uniform vec2 u_near_far;
uniform float u_depth_tolerance; // relative view-depth difference treated as "same surface"

vec4 upsampled_particles() {
    ivec2 low_size = textureSize(u_particles, 0);
    vec2 uv = gl_FragCoord.xy / vec2(textureSize(u_scene_depth, 0));
    vec4 filtered = texture(u_particles, uv);
    float n = u_near_far.x, f = u_near_far.y;
    float z = texelFetch(u_scene_depth, ivec2(gl_FragCoord.xy), 0).r * 2.0 - 1.0;
    float here = 2.0 * n * f / (f + n - z * (f - n));
    ivec2 corner = ivec2(floor(uv * vec2(low_size) - 0.5));
    ivec2 a = clamp(corner, ivec2(0), low_size - 1);
    ivec2 b = clamp(corner + 1, ivec2(0), low_size - 1);
    vec4 depths = vec4(texelFetch(u_low_depth, a, 0).g, texelFetch(u_low_depth, ivec2(b.x, a.y), 0).g,
                       texelFetch(u_low_depth, ivec2(a.x, b.y), 0).g, texelFetch(u_low_depth, b, 0).g);
    vec4 gaps = abs(depths - here);
    if (max(max(gaps.x, gaps.y), max(gaps.z, gaps.w)) <= u_depth_tolerance * here)
        return filtered;
    ivec2 pick = a;
    float best = gaps.x;
    if (gaps.y < best) { best = gaps.y; pick = ivec2(b.x, a.y); }
    if (gaps.z < best) { best = gaps.z; pick = ivec2(a.x, b.y); }
    if (gaps.w < best) { pick = b; }
    return texelFetch(u_particles, pick, 0);
}
