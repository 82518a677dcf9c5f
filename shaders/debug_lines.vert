#version 330 core
in vec3 in_position;
in vec4 in_colour;
uniform mat4 u_view_proj;
out vec4 v_colour;
void main() {
    v_colour = in_colour;
    gl_Position = u_view_proj * vec4(in_position, 1.0);
}
