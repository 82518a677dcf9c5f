// Per-pixel Blinn-Phong in linear light: diffuse albedo * N.L, energy-normalized
// specular ((n + 8) / 8) * (N.H)^n * N.L, per light, plus ambient * albedo.
// NO_SHADOWS (the renderer's choice for frames without a shadowed light): a software
// rasterizer runs the shadow lookups of a uniform branch even when no light has one.
#include "lights.glsl"
#include "shadows.glsl"

float light_attenuation(float dist, float range) {
    // inverse square, windowed to reach exactly zero at the range (smooth)
    float r = dist / max(range, 1e-4);
    float window = clamp(1.0 - r * r * r * r, 0.0, 1.0);
    return window * window / max(dist * dist, 1e-4);
}

vec3 shade(vec3 P, vec3 N, vec3 V, vec3 albedo, float specular, float shininess) {
    vec3 result = u_ambient.rgb * albedo;
    for (int i = 0; i < u_counts.x; ++i) {
        Light light = u_lights[i];
        int type = int(light.position_type.w);
        vec3 L;
        float dist = 0.0;
        vec3 radiance = light.colour.rgb;
        if (type == LIGHT_DIRECTIONAL) {
            L = -light.direction_range.xyz;
        } else {
            vec3 d = light.position_type.xyz - P;
            dist = length(d);
            L = d / max(dist, 1e-5);
            radiance *= light_attenuation(dist, light.direction_range.w);
            if (type == LIGHT_SPOT) {
                float cd = dot(-L, light.direction_range.xyz);
                radiance *= smoothstep(light.spot_shadow.y, light.spot_shadow.x, cd);
            }
        }
        float ndl = dot(N, L);
        if (ndl <= 0.0 || dot(radiance, radiance) <= 0.0) continue;
        int slot = int(light.spot_shadow.z);
#ifdef NO_SHADOWS
        float lit = 1.0;
#else
        float lit = slot >= 0 ? shadow_factor(slot, P, N, L, dist) : 1.0;
#endif
        vec3 H = normalize(L + V);
        float spec = specular * (shininess + 8.0) / 8.0 * pow(max(dot(N, H), 0.0), shininess);
        result += (albedo + vec3(spec)) * radiance * (ndl * lit);
    }
    return result;
}
