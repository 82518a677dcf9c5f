#version 330 core
// Instanced camera-facing quads: one instance per particle, four strip corners each.
in vec3 in_center;
in float in_size;
in float in_rotation;
in vec4 in_colour;
in float in_frame;

uniform mat4 u_view;
uniform mat4 u_proj;
uniform ivec2 u_flipbook;  // columns, rows

out vec2 v_uv;
out vec2 v_corner;
out vec4 v_colour;
out float v_view_depth;

void main() {
    vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1)) * 2.0 - 1.0;
    float c = cos(in_rotation), s = sin(in_rotation);
    vec2 rotated = vec2(c * corner.x - s * corner.y, s * corner.x + c * corner.y) * (0.5 * in_size);
    vec4 view = u_view * vec4(in_center, 1.0);
    view.xy += rotated;  // camera-facing: offset in view space
    int frames = max(u_flipbook.x * u_flipbook.y, 1);
    int frame = int(mod(floor(in_frame), float(frames)));
    vec2 cell = vec2(frame % max(u_flipbook.x, 1), frame / max(u_flipbook.x, 1));
    vec2 local = vec2(corner.x * 0.5 + 0.5, 0.5 - corner.y * 0.5);  // image rows top first
    v_uv = (cell + local) / vec2(max(u_flipbook, ivec2(1)));
    v_corner = corner;
    v_colour = in_colour;
    v_view_depth = -view.z;
    gl_Position = u_proj * view;
}
