// The renderer's GL resources (renderer_impl.hpp): the context, the programs, the batches, the
// framebuffer at the picture's size, and a glyph atlas texture per font size.
#include <stdexcept>
#include <utility>

#include "render/renderer_impl.hpp"
#include "render/shader_sources.hpp"

namespace granflow::render {

using namespace detail;

Renderer::Impl::Impl(int w, int h, std::string font) : font_path(std::move(font)) {
    grain_prog =
        std::make_unique<ShaderProgram>("grain", shader_src::grain_vert, shader_src::grain_frag);
    grain_point_prog = std::make_unique<ShaderProgram>("grain_point", shader_src::grain_point_vert,
                                                       shader_src::grain_frag);
    line_prog =
        std::make_unique<ShaderProgram>("line", shader_src::line_vert, shader_src::line_frag);
    rect_prog =
        std::make_unique<ShaderProgram>("rect", shader_src::rect_vert, shader_src::rect_frag);
    text_prog =
        std::make_unique<ShaderProgram>("text", shader_src::text_vert, shader_src::text_frag);
    quad_indices.init();
    const std::initializer_list<Attr> disc_attrs = {{1, 4, GL_FLOAT, false, 0},
                                                    {2, 4, GL_UNSIGNED_BYTE, true, 16},
                                                    {3, 4, GL_UNSIGNED_BYTE, true, 20}};
    grains.init(quad_indices, disc_attrs);
    disc_points.init(disc_attrs);
    GLfloat point_range[2] = {0.0f, 0.0f};
    glGetFloatv(GL_POINT_SIZE_RANGE, point_range);
    max_point_size = point_range[1];
    lines.init(quad_indices, {{1, 4, GL_FLOAT, false, 0},
                              {2, 1, GL_FLOAT, false, 16},
                              {3, 4, GL_UNSIGNED_BYTE, true, 20}});
    rects.init(quad_indices, {{1, 4, GL_FLOAT, false, 0}, {2, 4, GL_UNSIGNED_BYTE, true, 16}});
    texts.init(quad_indices, {{1, 4, GL_FLOAT, false, 0}, {2, 4, GL_FLOAT, false, 16}});
    glGenFramebuffers(1, &fbo);
    resize(w, h);
    check_gl("renderer setup");
}

Renderer::Impl::~Impl() {
    try {
        ctx.make_current();
    } catch (...) {
        return;  // nothing sensible to do; the context goes away with ctx anyway
    }
    for (auto& [size, f] : fonts) glDeleteTextures(1, &f.texture);
    grains.release();
    disc_points.release();
    lines.release();
    rects.release();
    texts.release();
    quad_indices.release();
    glDeleteRenderbuffers(1, &colour_rb);
    glDeleteFramebuffers(1, &fbo);
    grain_prog.reset();
    grain_point_prog.reset();
    line_prog.reset();
    rect_prog.reset();
    text_prog.reset();
}

void Renderer::Impl::resize(int w, int h) {
    if (w == fb_w && h == fb_h) return;
    if (w <= 0 || h <= 0)
        throw std::invalid_argument("renderer: image size must be positive, got " +
                                    std::to_string(w) + "x" + std::to_string(h));
    GLint max_size = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    if (w > max_size || h > max_size)
        throw std::invalid_argument("renderer: image size " + std::to_string(w) + "x" +
                                    std::to_string(h) + " exceeds the GL limit " +
                                    std::to_string(max_size));
    fb_w = fb_h = 0;  // until the new storage is complete
    if (colour_rb) glDeleteRenderbuffers(1, &colour_rb);
    glGenRenderbuffers(1, &colour_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("renderer: framebuffer incomplete at " + std::to_string(w) + "x" +
                                 std::to_string(h));
    fb_w = w;
    fb_h = h;
}

Renderer::Impl::Font& Renderer::Impl::font(int pixel_size) {
    auto it = fonts.find(pixel_size);
    if (it != fonts.end()) return it->second;
    Font f;
    f.atlas = std::make_unique<FontAtlas>(font_path, pixel_size);
    glGenTextures(1, &f.texture);
    glBindTexture(GL_TEXTURE_2D, f.texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, f.atlas->atlas_width(), f.atlas->atlas_height(), 0,
                 GL_RED, GL_UNSIGNED_BYTE, f.atlas->bitmap().data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    check_gl("font texture upload");
    return fonts.emplace(pixel_size, std::move(f)).first->second;
}

}  // namespace granflow::render
