// Solid colour of the rectangle.
#version 330 core
flat in vec4 v_colour;
out vec4 frag_colour;

void main() { frag_colour = v_colour; }
