// Disc with an anti-aliased rim: coverage falls from 1 to 0 over one pixel around the radius
// (smoothstep from r - 0.5 to r + 0.5 px); the outline ring [r - w, r] is blended in the same way.
// The distance is the fragment's pixel centre (gl_FragCoord, y turned to point down) from the
// disc's centre, so that a disc has the same pixels whether drawn as a quad (grain.vert) or as a
// point (grain_point.vert).
#version 330 core
flat in vec2 v_centre;
flat in vec2 v_radius_edge;
flat in vec4 v_fill;
flat in vec4 v_edge;
uniform vec2 u_viewport;
out vec4 frag_colour;

void main() {
    float d = length(vec2(gl_FragCoord.x, u_viewport.y - gl_FragCoord.y) - v_centre);
    float r = v_radius_edge.x;
    float w = v_radius_edge.y;
    float coverage = 1.0 - smoothstep(r - 0.5, r + 0.5, d);
    if (coverage <= 0.0) discard;
    float ring = (w > 0.0) ? smoothstep(r - w - 0.5, r - w + 0.5, d) : 0.0;
    vec4 c = mix(v_fill, v_edge, ring);
    frag_colour = vec4(c.rgb, c.a * coverage);
}
