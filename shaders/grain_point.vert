// Grains as points, one vertex per grain: the point is the disc's bounding square grown by half a
// pixel (as the quads of grain.vert), gl_PointSize = 2 (r + 0.5) px, shaded by grain.frag. llvmpipe
// sets up and rasterises a point as one primitive, where a quad is two triangles that both shade
// the 4x4-pixel blocks along their shared diagonal. The renderer draws discs this way only when
// every disc of the call has its centre inside the image (GL discards a point whose centre is
// outside) and fits the largest point size.
#version 330 core
layout(location = 1) in vec4 a_disc;      // centre x, centre y, radius, outline width (px)
layout(location = 2) in vec4 a_fill;      // fill colour, sRGB + alpha (normalised bytes)
layout(location = 3) in vec4 a_edge;      // outline colour
uniform vec2 u_viewport;                  // image width, height (px)
flat out vec2 v_centre;                   // disc centre (px)
flat out vec2 v_radius_edge;              // radius, outline width (px)
flat out vec4 v_fill;
flat out vec4 v_edge;
flat out vec4 v_steps;                    // the smoothsteps' lower edges and 1 / their widths

void main() {
    gl_PointSize = 2.0 * (a_disc.z + 0.5);
    v_centre = a_disc.xy;
    v_radius_edge = a_disc.zw;
    float r = a_disc.z, w = a_disc.w;
    v_steps = vec4(r - 0.5, 1.0 / ((r + 0.5) - (r - 0.5)), r - w - 0.5,
                   1.0 / ((r - w + 0.5) - (r - w - 0.5)));
    v_fill = a_fill;
    v_edge = a_edge;
    gl_Position = vec4(2.0 * a_disc.x / u_viewport.x - 1.0, 1.0 - 2.0 * a_disc.y / u_viewport.y,
                       0.0, 1.0);
}
