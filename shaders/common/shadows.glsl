// Shadow lookups into one depth atlas with hardware depth compare (bilinear PCF),
// 3x3 taps kept inside the light's slot, plus normal-offset receivers: together with
// the casters' slope-scaled polygon offset this gives neither acne nor peter-panning.
uniform sampler2DShadow u_shadow_atlas;

// light_distance: metres from a spot light (perspective slots), ignored for directional.
float shadow_factor(int slot, vec3 world_pos, vec3 normal, vec3 to_light, float light_distance) {
    vec4 params = u_shadow_params[slot];
    float texel = params.y > 0.5 ? params.x * light_distance : params.x;
    float ndl = clamp(dot(normal, to_light), 0.0, 1.0);
    vec3 offset_pos = world_pos + normal * texel * (0.6 + 1.4 * (1.0 - ndl));
    vec4 s = u_shadow_matrix[slot] * vec4(offset_pos, 1.0);
    s.xyz /= s.w;
    if (s.z >= 1.0) return 1.0;  // beyond the shadow's far plane: lit
    vec4 rect = u_shadow_rect[slot];
    float step_uv = params.z;
    vec2 lo = rect.xy + 1.5 * step_uv;
    vec2 hi = rect.zw - 1.5 * step_uv;
    if (any(lessThan(s.xy, rect.xy)) || any(greaterThan(s.xy, rect.zw))) return 1.0;
#ifdef SHADOW_SINGLE_TAP
    return texture(u_shadow_atlas, vec3(clamp(s.xy, lo, hi), s.z));   // hardware 2x2 PCF
#endif
    float sum = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            vec2 uv = clamp(s.xy + vec2(x, y) * step_uv, lo, hi);
            sum += texture(u_shadow_atlas, vec3(uv, s.z));
        }
    }
    return sum / 9.0;
}
