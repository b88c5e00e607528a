// Distance from the fragment to the segment (round caps), with coverage falling from 1 to 0 over
// one pixel around the half width (smoothstep from h - 0.5 to h + 0.5 px).
#version 330 core
in vec2 v_pos;
flat in float v_length;
flat in float v_half;
flat in vec4 v_colour;
out vec4 frag_colour;

void main() {
    float beyond = max(max(-v_pos.x, v_pos.x - v_length), 0.0);
    float d = length(vec2(beyond, v_pos.y));
    float coverage = 1.0 - smoothstep(v_half - 0.5, v_half + 0.5, d);
    if (coverage <= 0.0) discard;
    frag_colour = vec4(v_colour.rgb, v_colour.a * coverage);
}
