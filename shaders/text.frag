// Text colour with the glyph atlas (single channel, FreeType's anti-aliased coverage) as alpha.
#version 330 core
in vec2 v_uv;
uniform sampler2D u_atlas;
uniform vec4 u_colour;
out vec4 frag_colour;

void main() {
    float a = texture(u_atlas, v_uv).r;
    if (a <= 0.0) discard;
    frag_colour = vec4(u_colour.rgb, u_colour.a * a);
}
