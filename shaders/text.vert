// Glyph quads for the text overlay: each instance is a glyph's pixel rectangle (origin top-left,
// y down) and its rectangle in the glyph atlas texture (normalised texture coordinates).
#version 330 core
layout(location = 0) in vec2 a_corner;    // unit square corner
layout(location = 1) in vec4 a_rect;      // x0, y0, x1, y1 (px)
layout(location = 2) in vec4 a_uv;        // u0, v0, u1, v1
uniform vec2 u_viewport;
out vec2 v_uv;

void main() {
    vec2 p = mix(a_rect.xy, a_rect.zw, a_corner);
    v_uv = mix(a_uv.xy, a_uv.zw, a_corner);
    gl_Position = vec4(2.0 * p.x / u_viewport.x - 1.0, 1.0 - 2.0 * p.y / u_viewport.y, 0.0, 1.0);
}
