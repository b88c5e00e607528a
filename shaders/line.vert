// Thick line segments with round caps as quads, one per segment, in pixel coordinates (origin
// top-left, y down). The quad covers the segment grown by half the width plus half a pixel, as far
// as the anti-aliased edge of line.frag reaches (coverage 0 from h + 0.5 on). Used for walls,
// contact lines and the window outline.
#version 330 core
layout(location = 0) in vec2 a_corner;    // unit square corner: x along, y across
layout(location = 1) in vec4 a_segment;   // x0, y0, x1, y1 (px)
layout(location = 2) in float a_half;     // half the line width (px)
layout(location = 3) in vec4 a_colour;
uniform vec2 u_viewport;
out vec2 v_pos;                           // (along, across) relative to the start point (px)
flat out float v_length;
flat out vec4 v_colour;
flat out vec2 v_step;                     // the smoothstep's lower edge and 1 / its width

void main() {
    vec2 d = a_segment.zw - a_segment.xy;
    float len = length(d);
    vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
    vec2 normal = vec2(-dir.y, dir.x);
    float extent = a_half + 0.5;
    float along = mix(-extent, len + extent, a_corner.x);
    float across = (a_corner.y * 2.0 - 1.0) * extent;
    vec2 p = a_segment.xy + dir * along + normal * across;
    v_pos = vec2(along, across);
    v_length = len;
    v_step = vec2(a_half - 0.5, 1.0 / ((a_half + 0.5) - (a_half - 0.5)));
    v_colour = a_colour;
    gl_Position = vec4(2.0 * p.x / u_viewport.x - 1.0, 1.0 - 2.0 * p.y / u_viewport.y, 0.0, 1.0);
}
