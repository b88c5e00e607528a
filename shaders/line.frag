// Distance from the fragment to the segment (round caps), with coverage falling from 1 to 0 over
// one pixel around the half width (smoothstep from h - 0.5 to h + 0.5 px, written out with its
// lower edge and reciprocal width from the vertex shader, v_step, as in grain.frag).
#version 330 core
in vec2 v_pos;
flat in float v_length;
flat in vec4 v_colour;
flat in vec2 v_step;
out vec4 frag_colour;

void main() {
    float beyond = max(max(-v_pos.x, v_pos.x - v_length), 0.0);
    float d = length(vec2(beyond, v_pos.y));
    float t = clamp((d - v_step.x) * v_step.y, 0.0, 1.0);
    float coverage = 1.0 - t * t * (3.0 - 2.0 * t);
    if (coverage <= 0.0) discard;
    frag_colour = vec4(v_colour.rgb, v_colour.a * coverage);
}
