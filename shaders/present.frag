#version 330 core
// The window's frame from a 3D frame drawn smaller (a quality tier's render scale):
// the resolved sRGB scene scaled up (bilinear) with the HUD overlay (straight alpha,
// sRGB-encoded, at the window's own size) laid over it, in one pass.
in vec2 v_uv;
uniform sampler2D u_scene;
uniform sampler2D u_overlay;
out vec4 f_colour;
void main() {
    vec3 scene = texture(u_scene, v_uv).rgb;
#ifdef OVERLAY
    vec4 hud = texture(u_overlay, v_uv);
    scene = mix(scene, hud.rgb, hud.a);
#endif
    f_colour = vec4(scene, 1.0);
}
