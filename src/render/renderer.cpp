// The OSMesa/OpenGL renderer (see renderer.hpp). All geometry is transformed to pixel
// coordinates (origin top-left, y down) on the CPU in double precision through the Camera, then
// drawn as one quad per item by four small programs (shaders/*.vert|frag, embedded at build
// time; see Batch): discs, round-capped thick lines, solid rectangles and glyph quads. The image is
// drawn into an RGBA8 framebuffer object and read back with glReadPixels, flipping rows to
// top-first.
// The files: renderer_impl.hpp says which holds what.
#include "render/renderer.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "render/renderer_impl.hpp"

namespace granflow::render {

using namespace detail;

void Renderer::Impl::render(const Frame& frame, const RenderOptions& opt, Image& out) {
    validate(frame);
    if (opt.mode == ColourMode::force && !frame.has_forces)
        throw std::invalid_argument(
            "render: the force mode needs the contacts' forces, and this frame has none (a dump "
            "without the contact_id and contact_fn columns)");
    ctx.make_current();
    if (opt.width < 0 || opt.height < 0)
        throw std::invalid_argument("render: negative image size " + std::to_string(opt.width) +
                                    "x" + std::to_string(opt.height));
    resize(opt.width > 0 ? opt.width : fb_w, opt.height > 0 ? opt.height : fb_h);
    const int W = fb_w, H = fb_h;
    const Camera cam = make_camera(frame, opt.camera, W, H);
    // UI scale: sizes below are in pixels at 720p; a narrow portrait picture (a tall channel)
    // scales by its width instead, so that the text still fits across it.
    const double ui = std::min(H / 720.0, W / 540.0);
    const double vmax = speed_range(frame, opt, cam);
    const double fmax = force_range(frame, opt, cam);

    const std::vector<GrainInst> grain_insts = grain_instances(frame, opt, cam, W, H, vmax);
    const std::vector<LineInst> line_insts = contact_lines(frame, opt, cam, fmax);
    const std::vector<GrainInst> mark_insts = mark_instances(frame, cam, W, H);
    const std::vector<LineInst> wall_insts = wall_lines(frame, opt, cam, ui);
    const Ui ui_items = build_ui(frame, opt, ui, vmax, fmax);
    draw(opt, ui, grain_insts, line_insts, mark_insts, wall_insts, ui_items);
    read_back(out);
}

// Grains, then contact lines, the marks (only when a grain is marked) and walls, then the legend
// and overlay (rects, discs, text).
void Renderer::Impl::draw(const RenderOptions& opt, double ui,
                          const std::vector<GrainInst>& grain_insts,
                          const std::vector<LineInst>& line_insts,
                          const std::vector<GrainInst>& mark_insts,
                          const std::vector<LineInst>& wall_insts, const Ui& ui_items) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, fb_w, fb_h);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    // One blend function for colour and alpha: the framebuffer's alpha is never read (read_back
    // keeps RGB), and llvmpipe's blend is cheaper than with a separate alpha function (ONE,
    // ONE_MINUS_SRC_ALPHA, which kept it opaque), the same RGB.
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glClearColor(opt.background.r / 255.0f, opt.background.g / 255.0f, opt.background.b / 255.0f,
                 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_PROGRAM_POINT_SIZE);  // grain_point.vert sets gl_PointSize
    draw_discs(grain_insts);
    use(*line_prog);
    lines.draw(line_insts);
    if (!mark_insts.empty()) {
        draw_discs(mark_insts);
        use(*line_prog);
    }
    lines.draw(wall_insts);
    use(*rect_prog);
    rects.draw(ui_items.rects);
    draw_discs(ui_items.discs);
    if (!ui_items.glyphs.empty()) {
        use(*text_prog);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, font(ui_font_px(ui)).texture);
        glUniform1i(text_prog->uniform("u_atlas"), 0);
        glUniform4f(text_prog->uniform("u_colour"), kText.r / 255.0f, kText.g / 255.0f,
                    kText.b / 255.0f, 1.0f);
        texts.draw(ui_items.glyphs);
    }
    check_gl("drawing");
}

// Discs as points where every disc of the call can be one (its centre inside the image, by half
// a pixel, as GL discards a point whose centre is outside; its size within the largest point
// size), else all as quads: one call either way, so that the discs overlap in their order, and
// grain.frag gives a disc the same pixels either way. Points are faster (grain_point.vert says
// why).
void Renderer::Impl::draw_discs(const std::vector<GrainInst>& discs) {
    if (discs.empty()) return;
    const auto w = static_cast<float>(fb_w), h = static_cast<float>(fb_h);
    const bool points = std::all_of(discs.begin(), discs.end(), [&](const GrainInst& g) {
        return g.cx >= 0.5f && g.cx <= w - 0.5f && g.cy >= 0.5f && g.cy <= h - 0.5f &&
               2.0f * (g.radius + 0.5f) <= max_point_size;
    });
    if (points) {
        use(*grain_point_prog);
        disc_points.draw(discs);
    } else {
        use(*grain_prog);
        grains.draw(discs);
    }
}

// Reads back as RGBA (Mesa's fast path; GL_RGB goes through a slow generic conversion),
// bottom row first in GL, into RGB rows top first. `out` keeps its buffer when the size is the
// same, so a reused Image costs no allocation or zero fill.
void Renderer::Impl::read_back(Image& out) {
    const int W = fb_w, H = fb_h;
    out.width = W;
    out.height = H;
    out.pixels.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H) * 3);
    readback.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H) * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
    check_gl("glReadPixels");
    // Each pixel's 4 bytes are copied to its 3-byte slot, the 4th (alpha) overwritten by the next
    // pixel's red: one 32-bit load and store per pixel instead of 3 byte copies, on any byte
    // order. The row's last pixel copies 3 bytes, so
    // that nothing is written beyond the image.
    for (int y = 0; y < H; ++y) {
        const std::uint8_t* src = readback.data() + static_cast<std::size_t>(H - 1 - y) * W * 4;
        std::uint8_t* dst = out.pixels.data() + static_cast<std::size_t>(y) * W * 3;
        for (int x = 0; x + 1 < W; ++x, src += 4, dst += 3) std::memcpy(dst, src, 4);
        std::memcpy(dst, src, 3);
    }
}

Renderer::Renderer(int width, int height, std::string font_path)
    : impl_(std::make_unique<Impl>(width, height, std::move(font_path))) {}

Renderer::~Renderer() = default;

Image Renderer::render(const Frame& frame, const RenderOptions& options) {
    Image img;
    impl_->render(frame, options, img);
    return img;
}

void Renderer::render_into(const Frame& frame, const RenderOptions& options, Image& out) {
    impl_->render(frame, options, out);
}

std::string Renderer::gl_version() const {
    return impl_->ctx.version();
}

}  // namespace granflow::render
