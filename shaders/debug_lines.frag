#version 330 core
in vec4 v_colour;
out vec4 f_colour;
void main() {
    f_colour = vec4(v_colour.rgb * v_colour.a, v_colour.a);
}
