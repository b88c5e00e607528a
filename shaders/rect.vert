// Axis-aligned solid rectangles in pixel coordinates (origin top-left, y down), for legend and
// overlay panels, colour bars and swatches. Callers align them to whole pixels; no anti-aliasing.
#version 330 core
layout(location = 0) in vec2 a_corner;    // unit square corner
layout(location = 1) in vec4 a_rect;      // x0, y0, x1, y1 (px)
layout(location = 2) in vec4 a_colour;
uniform vec2 u_viewport;
flat out vec4 v_colour;

void main() {
    vec2 p = mix(a_rect.xy, a_rect.zw, a_corner);
    v_colour = a_colour;
    gl_Position = vec4(2.0 * p.x / u_viewport.x - 1.0, 1.0 - 2.0 * p.y / u_viewport.y, 0.0, 1.0);
}
