// Internal to the renderer (renderer*.cpp), not part of its API: what its files share.
//   renderer.cpp            Renderer's public methods and one picture's phases in order: check
//                           the frame, build the instances, draw them, read the pixels back
//   renderer_gl.cpp         the GL resources: context, programs, buffers, framebuffer, fonts
//   renderer_instances.cpp  the instances a frame gives in a colour mode: grains, contact lines
//                           (contact, chain, force), marks, walls and the window outline
//   renderer_ui.cpp         the UI layer: legend and text overlay
#pragma once
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "render/camera.hpp"
#include "render/font.hpp"
#include "render/gl.hpp"
#include "render/gl_context.hpp"
#include "render/renderer.hpp"
#include "render/shader.hpp"

namespace granflow::render {

namespace detail {

struct Rgba {
    std::uint8_t r, g, b, a;
};
inline Rgba rgba(Rgb c, std::uint8_t a = 255) {
    return {c.r, c.g, c.b, a};
}

// Instance layouts; they must match the attribute locations in the shaders.
struct GrainInst {
    float cx, cy, radius, edge_width;  // px
    Rgba fill, edge;
};
struct LineInst {
    float x0, y0, x1, y1, half_width;  // px
    Rgba colour;
};
struct RectInst {
    float x0, y0, x1, y1;  // px
    Rgba colour;
};
static_assert(sizeof(GrainInst) == 24 && sizeof(LineInst) == 24 && sizeof(RectInst) == 20 &&
              sizeof(GlyphQuad) == 32);

struct Attr {
    GLuint location;
    GLint size;
    GLenum type;
    bool normalised;
    std::size_t offset;
};

// The element buffer shared by every Batch: quad k's two triangles, 4k + {0, 1, 2} and
// 4k + {2, 1, 3}, the triangles (and their order and winding) that a 4-vertex GL_TRIANGLE_STRIP
// gives, so that the pixels are those of one instanced strip per quad. Grown, never shrunk.
class QuadIndices {
  public:
    void init() { glGenBuffers(1, &ebo_); }
    void release() {
        if (ebo_) glDeleteBuffers(1, &ebo_);
        ebo_ = 0;
    }
    GLuint buffer() const { return ebo_; }
    // Makes the buffer hold at least `quads` quads' indices; binds it to the bound vertex array.
    void reserve(std::size_t quads) {
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
        if (quads <= quads_) return;
        std::vector<GLuint> idx(6 * quads);
        for (std::size_t k = 0; k < quads; ++k) {
            const auto v = static_cast<GLuint>(4 * k);
            const GLuint q[6] = {v, v + 1, v + 2, v + 2, v + 1, v + 3};
            std::copy(q, q + 6, idx.begin() + static_cast<std::ptrdiff_t>(6 * k));
        }
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(GLuint)),
                     idx.data(), GL_STATIC_DRAW);
        quads_ = quads;
    }

  private:
    GLuint ebo_ = 0;
    std::size_t quads_ = 0;
};

// A vertex array and its one vertex buffer, the attributes `attrs` at `base` + their offset in
// vertices of `stride` bytes: what Batch and DiscPoints both draw from.
class VertexArray {
  public:
    void init(std::initializer_list<Attr> attrs, GLsizei stride, std::size_t base) {
        glGenVertexArrays(1, &vao_);
        glGenBuffers(1, &vbo_);
        glBindVertexArray(vao_);
        glBindBuffer(GL_ARRAY_BUFFER, vbo_);
        for (const Attr& a : attrs) {
            glEnableVertexAttribArray(a.location);
            glVertexAttribPointer(a.location, a.size, a.type, a.normalised ? GL_TRUE : GL_FALSE,
                                  stride, reinterpret_cast<const void*>(base + a.offset));
        }
    }
    void release() {
        if (vbo_) glDeleteBuffers(1, &vbo_);
        if (vao_) glDeleteVertexArrays(1, &vao_);
        vbo_ = vao_ = 0;
    }
    // Binds the array and fills its buffer with `bytes` bytes of `data`.
    void upload(const void* data, std::size_t bytes) const {
        glBindVertexArray(vao_);
        glBindBuffer(GL_ARRAY_BUFFER, vbo_);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STREAM_DRAW);
    }

  private:
    GLuint vao_ = 0, vbo_ = 0;
};

// One kind of instanced quad, drawn without instancing: each instance's attributes are repeated
// on its quad's four vertices, after the unit-square corner (location 0), and all quads go in one
// indexed GL_TRIANGLES call. llvmpipe runs an instanced draw through its vertex pipeline once per
// instance (4 vertices each); one call for all is faster than one per batch, the same pixels. The
// shaders are the same as for instancing (each vertex carries its instance's attributes).
template <class T>
class Batch {
  public:
    void init(QuadIndices& indices, std::initializer_list<Attr> attrs) {
        indices_ = &indices;
        constexpr auto stride = static_cast<GLsizei>(sizeof(Vertex));
        va_.init(attrs, stride, offsetof(Vertex, inst));
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, nullptr);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indices.buffer());
        glBindVertexArray(0);
    }
    void release() { va_.release(); }
    void draw(const std::vector<T>& instances) {
        if (instances.empty()) return;
        static constexpr float corners[4][2] = {{0.f, 0.f}, {1.f, 0.f}, {0.f, 1.f}, {1.f, 1.f}};
        vertices_.resize(4 * instances.size());
        for (std::size_t i = 0; i < instances.size(); ++i)
            for (int c = 0; c < 4; ++c)
                vertices_[4 * i + static_cast<std::size_t>(c)] = {corners[c][0], corners[c][1],
                                                                  instances[i]};
        va_.upload(vertices_.data(), vertices_.size() * sizeof(Vertex));
        indices_->reserve(instances.size());
        glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(6 * instances.size()), GL_UNSIGNED_INT,
                       nullptr);
    }

  private:
    struct Vertex {
        float corner_x, corner_y;  // the unit-square corner, (0,0)..(1,1)
        T inst;
    };
    QuadIndices* indices_ = nullptr;
    VertexArray va_;
    std::vector<Vertex> vertices_;  // reused
};

// Discs as points (grain_point.vert): one vertex per disc, carrying the instance as it is.
class DiscPoints {
  public:
    void init(std::initializer_list<Attr> attrs) {
        va_.init(attrs, static_cast<GLsizei>(sizeof(GrainInst)), 0);
        glBindVertexArray(0);
    }
    void release() { va_.release(); }
    void draw(const std::vector<GrainInst>& discs) const {
        va_.upload(discs.data(), discs.size() * sizeof(GrainInst));
        glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(discs.size()));
    }

  private:
    VertexArray va_;
};

constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kText{25, 25, 25};
constexpr Rgb kOutline{40, 40, 40};
constexpr Rgb kWall{50, 50, 60};
constexpr Rgb kObstacle{150, 150, 160};  // fill of a disk obstacle
constexpr Rgb kWindow{200, 0, 150};
constexpr Rgb kPlain{170, 172, 185};
// The mark (Frame::marked): a bright cyan ring between two black ones (renderer.hpp says why).
constexpr Rgb kMark{0, 235, 255};
constexpr Rgb kMarkEdge = kBlack;

// What the legend and overlay draw, collected before drawing (rects, then discs, then text).
struct Ui {
    std::vector<RectInst> rects;
    std::vector<GrainInst> discs;
    std::vector<GlyphQuad> glyphs;

    void rect(double x0, double y0, double x1, double y1, Rgba c) {
        rects.push_back({static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(x1),
                         static_cast<float>(y1), c});
    }
    // An opaque white panel with a 1 px grey border.
    void panel(double x0, double y0, double x1, double y1) {
        rect(x0, y0, x1, y1, rgba({150, 150, 150}));
        rect(x0 + 1, y0 + 1, x1 - 1, y1 - 1, rgba(kWhite));
    }
};

// Throws std::invalid_argument for inconsistent per-grain arrays (optional ones may be empty)
// and for contact pairs, marks or contact forces out of range.
void validate(const Frame& f);
// The top of the speed mode's scale (RenderOptions::speed_max, or the fastest grain in view) and
// of the force mode's (RenderOptions::force_max, or the strongest contact in view), in SI.
double speed_range(const Frame& frame, const RenderOptions& opt, const Camera& cam);
double force_range(const Frame& frame, const RenderOptions& opt, const Camera& cam);
// The instances of a W x H picture, in drawing order (renderer_instances.cpp).
std::vector<GrainInst> grain_instances(const Frame& frame, const RenderOptions& opt,
                                       const Camera& cam, int W, int H, double vmax);
std::vector<LineInst> contact_lines(const Frame& frame, const RenderOptions& opt, const Camera& cam,
                                    double fmax);
std::vector<GrainInst> mark_instances(const Frame& frame, const Camera& cam, int W, int H);
std::vector<LineInst> wall_lines(const Frame& frame, const RenderOptions& opt, const Camera& cam,
                                 double ui);
// The font's pixel size at UI scale ui.
int ui_font_px(double ui);

}  // namespace detail

struct Renderer::Impl {
    GlContext ctx;  // first member: destroyed last, after every GL object
    std::string font_path;
    std::unique_ptr<ShaderProgram> grain_prog, grain_point_prog, line_prog, rect_prog, text_prog;
    detail::QuadIndices quad_indices;
    detail::Batch<detail::GrainInst> grains;
    detail::Batch<detail::LineInst> lines;
    detail::Batch<detail::RectInst> rects;
    detail::Batch<GlyphQuad> texts;
    detail::DiscPoints disc_points;
    float max_point_size = 0.0f;  // px, GL_POINT_SIZE_RANGE's upper end
    GLuint fbo = 0, colour_rb = 0;
    int fb_w = 0, fb_h = 0;
    struct Font {
        std::unique_ptr<FontAtlas> atlas;
        GLuint texture = 0;
    };
    std::map<int, Font> fonts;           // by pixel size
    std::vector<std::uint8_t> readback;  // RGBA rows from glReadPixels, reused

    Impl(int w, int h, std::string font);
    ~Impl();
    void resize(int w, int h);
    Font& font(int pixel_size);

    void use(const ShaderProgram& p) const {
        glUseProgram(p.id());
        glUniform2f(p.uniform("u_viewport"), static_cast<float>(fb_w), static_cast<float>(fb_h));
    }

    void render(const Frame& frame, const RenderOptions& opt, Image& out);
    // The legend and the overlay as the options ask for them (vmax, fmax: the speed and force
    // ranges).
    detail::Ui build_ui(const Frame& frame, const RenderOptions& opt, double ui, double vmax,
                        double fmax);
    void draw(const RenderOptions& opt, double ui,
              const std::vector<detail::GrainInst>& grain_insts,
              const std::vector<detail::LineInst>& line_insts,
              const std::vector<detail::GrainInst>& mark_insts,
              const std::vector<detail::LineInst>& wall_insts, const detail::Ui& ui_items);
    void read_back(Image& out);
    void draw_discs(const std::vector<detail::GrainInst>& discs);
    // vmax: the top of the speed bar (m/s) or of the force bar (in the bar's unit, force_label).
    void build_legend(const RenderOptions& opt, double vmax, const std::string& force_label,
                      const FontAtlas& font, double ui, detail::Ui& out) const;
    void build_overlay(const Frame& frame, const FontAtlas& font, double ui, detail::Ui& out) const;
};

}  // namespace granflow::render
