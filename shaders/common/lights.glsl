// The light uniform block, shared by every lit shader (layout mirrored in game/render/lights.py).
#define MAX_LIGHTS 16
#define MAX_SHADOWS 4
#define LIGHT_DIRECTIONAL 0
#define LIGHT_POINT 1
#define LIGHT_SPOT 2

struct Light {
    vec4 position_type;    // xyz world position, w type
    vec4 direction_range;  // xyz direction the light travels (unit), w range (m)
    vec4 colour;           // rgb linear colour * intensity
    vec4 spot_shadow;      // x cos(inner), y cos(outer), z shadow slot (-1 none), w unused
};

layout(std140) uniform Lights {
    vec4 u_ambient;                      // rgb linear ambient
    ivec4 u_counts;                      // x light count
    Light u_lights[MAX_LIGHTS];
    mat4 u_shadow_matrix[MAX_SHADOWS];   // world -> atlas (uv, depth) in [0,1]
    vec4 u_shadow_rect[MAX_SHADOWS];     // atlas uv min.xy, max.zw of the slot
    vec4 u_shadow_params[MAX_SHADOWS];   // x texel size (world m; per metre if y=1), y perspective, z texel uv
};
