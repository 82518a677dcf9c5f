#version 330 core
// The game's mesh vertex shader: static or skinned (define SKINNED, INFLUENCES = 4 | 8),
// instanced (per-instance model matrix and palette base). gpu_skinning.py runs this same
// file through transform feedback, capturing v_world_position and v_world_normal.
#ifdef SKINNED
#include "common/skinning.glsl"
#endif

in vec3 in_position;
in vec3 in_normal;
in vec4 in_tangent;
in vec2 in_uv;
in vec4 in_model0;
in vec4 in_model1;
in vec4 in_model2;
in vec4 in_model3;
in float in_palette_base;

uniform mat4 u_view_proj;

out vec3 v_world_position;
out vec3 v_world_normal;
out vec4 v_world_tangent;
out vec2 v_uv;

void main() {
    vec3 position = in_position;
    vec3 normal = in_normal;
    vec3 tangent = in_tangent.xyz;
#ifdef SKINNED
    skin(int(in_palette_base + 0.5), position, normal, tangent);
#endif
    mat4 model = mat4(in_model0, in_model1, in_model2, in_model3);
    vec4 world = model * vec4(position, 1.0);
    mat3 rotation = mat3(model);  // rotation + uniform scale (levels bake other scales)
    v_world_position = world.xyz;
    v_world_normal = normalize(rotation * normal);
    v_world_tangent = vec4(normalize(rotation * tangent), in_tangent.w);
    v_uv = in_uv;
    gl_Position = u_view_proj * world;
}
