#version 330 core
// Camera-facing sprites, one per particle: instanced quads (four strip corners each),
// or with POINT_SPRITES one point each, sized to the rotated sprite's square bound,
// the fragment shader cutting the sprite out of it (cheaper for small sprites on a
// software rasterizer: a quarter of the vertices and one primitive instead of two).
in vec3 in_center;
in float in_size;
in float in_rotation;
in vec4 in_colour;
in float in_frame;

uniform mat4 u_view;
uniform mat4 u_proj;
uniform ivec2 u_flipbook;  // columns, rows

#ifdef POINT_SPRITES
uniform float u_viewport_height;   // pixels of the target drawn into
flat out vec3 v_spin;              // cos, sin of the rotation, and the point's size / sprite's
flat out vec2 v_cell;              // flipbook cell, in cells
#else
out vec2 v_uv;
out vec2 v_corner;
#endif
out vec4 v_colour;
out float v_view_depth;

void main() {
    float c = cos(in_rotation), s = sin(in_rotation);
    vec4 view = u_view * vec4(in_center, 1.0);
    int frames = max(u_flipbook.x * u_flipbook.y, 1);
    int frame = int(mod(floor(in_frame), float(frames)));
    vec2 cell = vec2(frame % max(u_flipbook.x, 1), frame / max(u_flipbook.x, 1));
    v_colour = in_colour;
    v_view_depth = -view.z;
#ifdef POINT_SPRITES
    float bound = abs(c) + abs(s);     // the rotated unit square's axis-aligned extent
    gl_Position = u_proj * view;
    gl_PointSize = in_size * bound * u_proj[1][1] * 0.5 * u_viewport_height / max(gl_Position.w, 1e-6);
    v_spin = vec3(c, s, bound);
    v_cell = cell;
#else
    vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1)) * 2.0 - 1.0;
    vec2 rotated = vec2(c * corner.x - s * corner.y, s * corner.x + c * corner.y) * (0.5 * in_size);
    view.xy += rotated;  // camera-facing: offset in view space
    vec2 local = vec2(corner.x * 0.5 + 0.5, 0.5 - corner.y * 0.5);  // image rows top first
    v_uv = (cell + local) / vec2(max(u_flipbook, ivec2(1)));
    v_corner = corner;
    gl_Position = u_proj * view;
#endif
}
