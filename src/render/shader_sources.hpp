// The GLSL sources from shaders/, embedded at build time by embed_shaders.cmake (one
// NUL-terminated array per file, named <stem>_<ext>). Internal to granflow_render.
#pragma once

namespace granflow::render::shader_src {
extern const char grain_vert[];
extern const char grain_frag[];
extern const char grain_point_vert[];
extern const char line_vert[];
extern const char line_frag[];
extern const char rect_vert[];
extern const char rect_frag[];
extern const char text_vert[];
extern const char text_frag[];
}  // namespace granflow::render::shader_src
