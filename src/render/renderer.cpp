// The OSMesa/OpenGL renderer (see renderer.hpp). All geometry is transformed to pixel
// coordinates (origin top-left, y down) on the CPU in double precision through the Camera, then
// drawn as one quad per item by four small programs (shaders/*.vert|frag, embedded at build
// time; see Batch): discs, round-capped thick lines, solid rectangles and glyph quads. The image is
// drawn into an RGBA8 framebuffer object and read back with glReadPixels, flipping rows to
// top-first.
#include "render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "render/camera.hpp"
#include "render/gl.hpp"
#include "render/gl_context.hpp"
#include "render/shader.hpp"
#include "render/shader_sources.hpp"

namespace granflow::render {

namespace {

struct Rgba {
    std::uint8_t r, g, b, a;
};
Rgba rgba(Rgb c, std::uint8_t a = 255) {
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

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// Per-grain arrays must be consistent; optional ones may be empty.
void validate(const Frame& f) {
    const std::size_t n = f.x.size();
    auto check = [&](std::size_t m, const char* name, bool optional) {
        if (m != n && !(optional && m == 0))
            throw std::invalid_argument(std::string("render: Frame::") + name + " has " +
                                        std::to_string(m) + " entries, x has " + std::to_string(n));
    };
    check(f.y.size(), "y", false);
    check(f.radius.size(), "radius", false);
    check(f.vx.size(), "vx", true);
    check(f.vy.size(), "vy", true);
    check(f.contacts.size(), "contacts", true);
    check(f.mean_sin2.size(), "mean_sin2", true);
    for (const auto& p : f.contact_pairs)
        if (p[0] < 0 || p[1] < 0 || static_cast<std::size_t>(p[0]) >= n ||
            static_cast<std::size_t>(p[1]) >= n)
            throw std::invalid_argument("render: contact pair (" + std::to_string(p[0]) + ", " +
                                        std::to_string(p[1]) + ") out of range for " +
                                        std::to_string(n) + " grains");
    for (const std::int32_t m : f.marked)
        if (m < 0 || static_cast<std::size_t>(m) >= n)
            throw std::invalid_argument("render: marked grain " + std::to_string(m) +
                                        " out of range for " + std::to_string(n) + " grains");
    for (const Contact& c : f.contact_forces)
        if (c.a < 0 || static_cast<std::size_t>(c.a) >= n || c.b < -1 ||
            (c.b >= 0 && static_cast<std::size_t>(c.b) >= n))
            throw std::invalid_argument("render: contact force (" + std::to_string(c.a) + ", " +
                                        std::to_string(c.b) + ") out of range for " +
                                        std::to_string(n) + " grains");
}

// The force unit of the colour bar in newtons (1 for newtons, m g for the grain's weight), and
// its label.
double force_unit(const Frame& f, const RenderOptions& opt, std::string& label) {
    const double mg = f.grain_mass * f.gravity;
    if (opt.force_unit == RenderOptions::ForceUnit::mg && mg > 0.0) {
        label = "normal force (m g)";
        return mg;
    }
    label = "normal force (N)";
    return 1.0;
}

// Contact counts: Frame::contacts, or counted from the pairs when that array is empty.
std::vector<int> contact_counts(const Frame& f) {
    if (!f.contacts.empty()) return f.contacts;
    std::vector<int> c(f.x.size(), 0);
    for (const auto& p : f.contact_pairs) {
        ++c[static_cast<std::size_t>(p[0])];
        ++c[static_cast<std::size_t>(p[1])];
    }
    return c;
}

double reference_diameter(const Frame& f) {
    if (f.grain_diameter > 0.0) return f.grain_diameter;
    if (f.radius.empty()) return 0.0;
    double s = 0.0;
    for (double r : f.radius) s += r;
    return 2.0 * s / static_cast<double>(f.radius.size());
}

// Degrees from horizontal of the line between two centres, in [0, 90].
double line_angle_deg(double dx, double dy) {
    return std::atan2(std::abs(dy), std::abs(dx)) * 180.0 / std::numbers::pi;
}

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

// Speed range for the speed mode: the largest speed among the grains in the picture (a disk
// that reaches into the view), so that a zoomed camera is not scaled by a fast grain out of
// sight.
double speed_range(const Frame& frame, const RenderOptions& opt, const Camera& cam) {
    double vmax = opt.speed_max;
    if (opt.mode == ColourMode::speed && vmax <= 0.0) {
        for (std::size_t i = 0; i < frame.vx.size(); ++i) {
            const double r = i < frame.radius.size() ? frame.radius[i] : 0.0;
            if (frame.x[i] + r < cam.view_x0 || frame.x[i] - r > cam.view_x1() ||
                frame.y[i] + r < cam.view_y0() || frame.y[i] - r > cam.view_y1)
                continue;
            vmax = std::max(vmax, std::hypot(frame.vx[i], frame.vy.empty() ? 0.0 : frame.vy[i]));
        }
        if (vmax <= 0.0) vmax = 1.0;
    }
    return vmax;
}

// Force range for the force mode: the largest normal force among the contacts whose line
// reaches into the view.
double force_range(const Frame& frame, const RenderOptions& opt, const Camera& cam) {
    double fmax = opt.force_max;
    if (opt.mode == ColourMode::force && fmax <= 0.0) {
        for (const Contact& c : frame.contact_forces) {
            const auto a = static_cast<std::size_t>(c.a);
            const double bx = c.b >= 0 ? frame.x[static_cast<std::size_t>(c.b)] : c.x;
            const double by = c.b >= 0 ? frame.y[static_cast<std::size_t>(c.b)] : c.y;
            if (std::max(frame.x[a], bx) < cam.view_x0 ||
                std::min(frame.x[a], bx) > cam.view_x1() ||
                std::max(frame.y[a], by) < cam.view_y0() || std::min(frame.y[a], by) > cam.view_y1)
                continue;
            if (std::isfinite(c.fn)) fmax = std::max(fmax, c.fn);
        }
        if (fmax <= 0.0) fmax = 1.0;
    }
    return fmax;
}

struct GrainStyle {
    Rgb fill, edge;
    double edge_width;  // px
};

// The colours of grain i (c contacts, radius r px) in the colour mode.
GrainStyle grain_style(const Frame& frame, const RenderOptions& opt, std::size_t i, int c, double r,
                       double vmax) {
    const double thin = std::clamp(0.06 * r, 0.6, 2.0);
    Rgb fill = kPlain, edge = {70, 70, 80};
    double edge_w = thin;
    switch (opt.mode) {
        case ColourMode::contact:
            if (c >= 1) {
                fill = edge = kBlack;
                edge_w = 0.0;
            } else {
                fill = kWhite;
                edge = kOutline;
                edge_w = std::clamp(0.1 * r, 0.8, 2.5);
            }
            break;
        case ColourMode::contacts:
            fill = contact_count_colour(c);
            edge = {60, 60, 60};
            break;
        case ColourMode::chain: {
            fill = kWhite;
            if (c >= 1 && !frame.mean_sin2.empty()) {
                const double s2 = std::clamp(frame.mean_sin2[i], 0.0, 1.0);
                const double deg = std::asin(std::sqrt(s2)) * 180.0 / std::numbers::pi;
                fill = mix(kWhite, angle_colour(deg), 0.45);
            }
            edge = {110, 110, 110};
            break;
        }
        case ColourMode::speed: {
            const double v = std::hypot(frame.vx.empty() ? 0.0 : frame.vx[i],
                                        frame.vy.empty() ? 0.0 : frame.vy[i]);
            fill = sequential_colour(v / vmax);
            edge = mix(fill, kBlack, 0.4);
            break;
        }
        case ColourMode::none:
            break;
        case ColourMode::force:
            fill = kForceGrain;
            edge = kForceGrainEdge;
            break;
    }
    return {fill, edge, edge_w};
}

// The grains in (or near) the W x H picture, then the disk obstacles.
std::vector<GrainInst> grain_instances(const Frame& frame, const RenderOptions& opt,
                                       const Camera& cam, int W, int H, double vmax) {
    const std::vector<int> counts = contact_counts(frame);
    const std::size_t n = frame.x.size();
    std::vector<GrainInst> grain_insts;
    grain_insts.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double r = std::max(frame.radius[i] * cam.scale, 0.5);
        const double cx = cam.px(frame.x[i]), cy = cam.py(frame.y[i]);
        if (cx + r < -2.0 || cx - r > W + 2.0 || cy + r < -2.0 || cy - r > H + 2.0) continue;
        const int c = counts.empty() ? 0 : counts[i];
        const GrainStyle g = grain_style(frame, opt, i, c, r, vmax);
        grain_insts.push_back({static_cast<float>(cx), static_cast<float>(cy),
                               static_cast<float>(r), static_cast<float>(g.edge_width),
                               rgba(g.fill), rgba(g.edge)});
    }
    // Disk obstacles (walls with a radius): the grains' disk instances, filled grey with the
    // walls' outline.
    for (std::size_t k = 0; k < frame.walls.size(); ++k) {
        if (!(frame.wall_r(k) > 0) || !frame.wall_shown(k)) continue;
        const Segment& d = frame.walls[k];
        const double r = frame.wall_r(k) * cam.scale;
        grain_insts.push_back(
            {static_cast<float>(cam.px(d.x0)), static_cast<float>(cam.py(d.y0)),
             static_cast<float>(r),
             static_cast<float>(std::max(1.0, 0.1 * reference_diameter(frame) * cam.scale)),
             rgba(kObstacle), rgba(kWall)});
    }
    return grain_insts;
}

// The marked grains' rings, drawn over the grains and contact lines: per grain of radius r px, a
// band of width w = clamp(0.45 r, 3, r) px inside its rim, black with a cyan core (the black
// edges e = max(1, 0.22 w) px wide). Two disc instances each: a black ring, then a narrower cyan
// ring inside it (transparent fills). Nothing when no grain is marked.
std::vector<GrainInst> mark_instances(const Frame& frame, const Camera& cam, int W, int H) {
    std::vector<GrainInst> insts;
    if (frame.marked.empty()) return insts;
    insts.reserve(2 * frame.marked.size());
    for (const std::int32_t m : frame.marked) {
        const auto i = static_cast<std::size_t>(m);
        const double r = std::max(frame.radius[i] * cam.scale, 0.5);
        const double cx = cam.px(frame.x[i]), cy = cam.py(frame.y[i]);
        if (cx + r < -2.0 || cx - r > W + 2.0 || cy + r < -2.0 || cy - r > H + 2.0) continue;
        const double w = std::min(std::max(0.45 * r, 3.0), r);
        const double e = std::max(1.0, 0.22 * w);
        insts.push_back({static_cast<float>(cx), static_cast<float>(cy), static_cast<float>(r),
                         static_cast<float>(w), rgba(kMarkEdge, 0), rgba(kMarkEdge)});
        if (w > 2.0 * e)
            insts.push_back({static_cast<float>(cx), static_cast<float>(cy),
                             static_cast<float>(r - e), static_cast<float>(w - 2.0 * e),
                             rgba(kMark, 0), rgba(kMark)});
    }
    return insts;
}

// The force mode's contact lines, coloured and widened by the normal force over fmax, weakest
// first, so that the strong chains lie on top.
std::vector<LineInst> force_lines(const Frame& frame, const Camera& cam, double fmax) {
    std::vector<const Contact*> order;
    order.reserve(frame.contact_forces.size());
    for (const Contact& c : frame.contact_forces) order.push_back(&c);
    auto fn_of = [](const Contact* c) { return std::isfinite(c->fn) ? c->fn : 0.0; };
    std::stable_sort(order.begin(), order.end(),
                     [&](const Contact* p, const Contact* q) { return fn_of(p) < fn_of(q); });
    std::vector<LineInst> line_insts;
    line_insts.reserve(order.size());
    for (const Contact* c : order) {
        const auto a = static_cast<std::size_t>(c->a);
        const bool pair = c->b >= 0;
        const auto b = static_cast<std::size_t>(pair ? c->b : 0);
        const double bx = pair ? frame.x[b] : c->x, by = pair ? frame.y[b] : c->y;
        const double rmin =
            (pair ? std::min(frame.radius[a], frame.radius[b]) : frame.radius[a]) * cam.scale;
        const double t = std::clamp(fn_of(c) / fmax, 0.0, 1.0);
        line_insts.push_back(
            {static_cast<float>(cam.px(frame.x[a])), static_cast<float>(cam.py(frame.y[a])),
             static_cast<float>(cam.px(bx)), static_cast<float>(cam.py(by)),
             static_cast<float>(std::max(0.6, 0.4 * t * rmin)), rgba(force_colour(t))});
    }
    return line_insts;
}

// The contact pairs' lines: coloured by their angle in the chain mode, plain otherwise.
std::vector<LineInst> pair_lines(const Frame& frame, const RenderOptions& opt, const Camera& cam) {
    const bool chain = opt.mode == ColourMode::chain;
    std::vector<LineInst> line_insts;
    line_insts.reserve(frame.contact_pairs.size());
    const Rgb plain_line = opt.mode == ColourMode::contact ? Rgb{220, 30, 30} : Rgb{30, 30, 30};
    for (const auto& p : frame.contact_pairs) {
        const auto a = static_cast<std::size_t>(p[0]), b = static_cast<std::size_t>(p[1]);
        const double rmin = std::min(frame.radius[a], frame.radius[b]) * cam.scale;
        const double half = chain ? std::max(0.8, 0.2 * rmin) : std::max(0.6, 0.12 * rmin);
        const Rgb col =
            chain ? angle_colour(line_angle_deg(frame.x[b] - frame.x[a], frame.y[b] - frame.y[a]))
                  : plain_line;
        line_insts.push_back(
            {static_cast<float>(cam.px(frame.x[a])), static_cast<float>(cam.py(frame.y[a])),
             static_cast<float>(cam.px(frame.x[b])), static_cast<float>(cam.py(frame.y[b])),
             static_cast<float>(half), rgba(col)});
    }
    return line_insts;
}

// The contact lines of the colour mode: the forces, the pairs, or none.
std::vector<LineInst> contact_lines(const Frame& frame, const RenderOptions& opt, const Camera& cam,
                                    double fmax) {
    if (opt.mode == ColourMode::force) return force_lines(frame, cam, fmax);
    if (opt.mode == ColourMode::chain || opt.show_contacts) return pair_lines(frame, opt, cam);
    return {};
}

// The walls and the window outline (dashed).
std::vector<LineInst> wall_lines(const Frame& frame, const RenderOptions& opt, const Camera& cam,
                                 double ui) {
    std::vector<LineInst> wall_insts;
    const double d_ref = reference_diameter(frame);
    const double wall_half = std::max(1.0, 0.1 * d_ref * cam.scale);
    for (std::size_t k = 0; k < frame.walls.size(); ++k) {
        if (frame.wall_r(k) > 0 || !frame.wall_shown(k)) continue;  // disks: grain_instances
        const Segment& s = frame.walls[k];
        wall_insts.push_back({static_cast<float>(cam.px(s.x0)), static_cast<float>(cam.py(s.y0)),
                              static_cast<float>(cam.px(s.x1)), static_cast<float>(cam.py(s.y1)),
                              static_cast<float>(wall_half), rgba(kWall)});
    }
    if (opt.show_window && frame.has_window) {
        const Rect& w = frame.window;
        const double x0 = cam.px(w.x0), x1 = cam.px(w.x1), y0 = cam.py(w.y1), y1 = cam.py(w.y0);
        const double dash = std::max(4.0, 9.0 * ui), gap = std::max(3.0, 6.0 * ui);
        const auto half = static_cast<float>(std::max(1.0, 1.3 * ui));
        auto dashed = [&](double ax, double ay, double bx, double by) {
            const double len = std::hypot(bx - ax, by - ay);
            if (len <= 0.0) return;
            for (double s = 0.0; s < len; s += dash + gap) {
                const double e = std::min(s + dash, len);
                wall_insts.push_back({static_cast<float>(ax + (bx - ax) * s / len),
                                      static_cast<float>(ay + (by - ay) * s / len),
                                      static_cast<float>(ax + (bx - ax) * e / len),
                                      static_cast<float>(ay + (by - ay) * e / len), half,
                                      rgba(kWindow)});
            }
        };
        dashed(x0, y0, x1, y0);
        dashed(x1, y0, x1, y1);
        dashed(x1, y1, x0, y1);
        dashed(x0, y1, x0, y0);
    }
    return wall_insts;
}

// The font's pixel size at UI scale ui.
int ui_font_px(double ui) {
    return std::max(10, static_cast<int>(std::lround(19.0 * ui)));
}

}  // namespace

struct Renderer::Impl {
    GlContext ctx;  // first member: destroyed last, after every GL object
    std::string font_path;
    std::unique_ptr<ShaderProgram> grain_prog, grain_point_prog, line_prog, rect_prog, text_prog;
    QuadIndices quad_indices;
    Batch<GrainInst> grains;
    Batch<LineInst> lines;
    Batch<RectInst> rects;
    Batch<GlyphQuad> texts;
    DiscPoints disc_points;
    float max_point_size = 0.0f;  // px, GL_POINT_SIZE_RANGE's upper end
    GLuint fbo = 0, colour_rb = 0;
    int fb_w = 0, fb_h = 0;
    struct Font {
        std::unique_ptr<FontAtlas> atlas;
        GLuint texture = 0;
    };
    std::map<int, Font> fonts;           // by pixel size
    std::vector<std::uint8_t> readback;  // RGBA rows from glReadPixels, reused

    Impl(int w, int h, std::string font) : font_path(std::move(font)) {
        grain_prog = std::make_unique<ShaderProgram>("grain", shader_src::grain_vert,
                                                     shader_src::grain_frag);
        grain_point_prog = std::make_unique<ShaderProgram>(
            "grain_point", shader_src::grain_point_vert, shader_src::grain_frag);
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

    ~Impl() {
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

    void resize(int w, int h) {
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
            throw std::runtime_error("renderer: framebuffer incomplete at " + std::to_string(w) +
                                     "x" + std::to_string(h));
        fb_w = w;
        fb_h = h;
    }

    Font& font(int pixel_size) {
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

    void use(const ShaderProgram& p) const {
        glUseProgram(p.id());
        glUniform2f(p.uniform("u_viewport"), static_cast<float>(fb_w), static_cast<float>(fb_h));
    }

    void render(const Frame& frame, const RenderOptions& opt, Image& out);
    // The legend and the overlay as the options ask for them (vmax, fmax: the speed and force
    // ranges).
    Ui build_ui(const Frame& frame, const RenderOptions& opt, double ui, double vmax, double fmax);
    void draw(const RenderOptions& opt, double ui, const std::vector<GrainInst>& grain_insts,
              const std::vector<LineInst>& line_insts, const std::vector<GrainInst>& mark_insts,
              const std::vector<LineInst>& wall_insts, const Ui& ui_items);
    void read_back(Image& out);
    void draw_discs(const std::vector<GrainInst>& discs);
    // vmax: the top of the speed bar (m/s) or of the force bar (in the bar's unit, force_label).
    void build_legend(const RenderOptions& opt, double vmax, const std::string& force_label,
                      const FontAtlas& font, double ui, Ui& out) const;
    void build_overlay(const Frame& frame, const FontAtlas& font, double ui, Ui& out) const;
};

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

Ui Renderer::Impl::build_ui(const Frame& frame, const RenderOptions& opt, double ui, double vmax,
                            double fmax) {
    Ui ui_items;
    const bool legend = opt.show_legend && opt.mode != ColourMode::none;
    if (!legend && !opt.show_overlay) return ui_items;
    const FontAtlas& f = *font(ui_font_px(ui)).atlas;
    if (opt.show_overlay) build_overlay(frame, f, ui, ui_items);
    if (legend) {
        Ui leg;
        std::string force_label;
        const double unit = force_unit(frame, opt, force_label);
        build_legend(opt, opt.mode == ColourMode::force ? fmax / unit : vmax, force_label, f, ui,
                     leg);
        // The legend sits top right; where it would cover the overlay (a narrow portrait
        // picture of a tall channel) it moves to the bottom right instead.
        if (opt.show_overlay && !ui_items.rects.empty() && !leg.rects.empty() &&
            leg.rects.front().x0 < ui_items.rects.front().x1 + 2.0f) {
            const float pad = static_cast<float>(std::round(std::max(5.0, 10.0 * ui)));
            const float dy = static_cast<float>(fb_h) - pad - leg.rects.front().y1;
            for (auto& r : leg.rects) r.y0 += dy, r.y1 += dy;
            for (auto& d : leg.discs) d.cy += dy;
            for (auto& g : leg.glyphs) g.y0 += dy, g.y1 += dy;
        }
        ui_items.rects.insert(ui_items.rects.end(), leg.rects.begin(), leg.rects.end());
        ui_items.discs.insert(ui_items.discs.end(), leg.discs.begin(), leg.discs.end());
        ui_items.glyphs.insert(ui_items.glyphs.end(), leg.glyphs.begin(), leg.glyphs.end());
    }
    return ui_items;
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

namespace {

// The contact and contacts modes' legend: disc swatches, one row each, in a panel whose top right
// corner is (right, top).
void legend_swatches(const RenderOptions& opt, const FontAtlas& font, double pad, double right,
                     double top, Ui& out) {
    const double lh = font.line_height();
    const double asc = font.ascender();
    std::vector<std::pair<std::string, GrainInst>> rows;
    const auto rs = static_cast<float>(0.36 * lh);
    const auto thin = static_cast<float>(std::clamp(0.1 * rs, 0.8, 2.0));
    std::string title;
    if (opt.mode == ColourMode::contact) {
        rows.push_back({"in contact", {0, 0, rs, 0.0f, rgba(kBlack), rgba(kBlack)}});
        rows.push_back({"no contact", {0, 0, rs, thin, rgba(kWhite), rgba(kOutline)}});
    } else {
        title = "contacts";
        for (int c = 0; c < kContactCountClasses; ++c) {
            const std::string label =
                c == kContactCountClasses - 1 ? std::to_string(c) + "+" : std::to_string(c);
            rows.push_back(
                {label, {0, 0, rs, thin, rgba(contact_count_colour(c)), rgba({60, 60, 60})}});
        }
    }
    double text_w = font.text_width(title);
    for (const auto& r : rows)
        text_w = std::max(text_w, 2.0 * rs + 0.5 * lh + font.text_width(r.first));
    const double w = std::ceil(text_w + 2.0 * pad);
    const double h =
        std::ceil(lh * static_cast<double>(rows.size() + (title.empty() ? 0 : 1)) + 2.0 * pad);
    const double x0 = right - w;
    out.panel(x0, top, right, top + h);
    double y = top + pad;
    if (!title.empty()) {
        font.layout(title, static_cast<float>(x0 + pad), static_cast<float>(y + asc), out.glyphs);
        y += lh;
    }
    for (auto& [label, disc] : rows) {
        disc.cx = static_cast<float>(x0 + pad + rs);
        disc.cy = static_cast<float>(y + 0.5 * lh);
        out.discs.push_back(disc);
        font.layout(label, static_cast<float>(x0 + pad + 2.0 * rs + 0.5 * lh),
                    static_cast<float>(y + asc), out.glyphs);
        y += lh;
    }
}

// The chain, speed and force modes' legend: a colour bar (chain: angle 0..90 degrees; speed:
// 0..vmax m/s; force: 0..vmax in the force unit), horizontal, ticks below, in a panel whose top
// right corner is (right, top).
void legend_colour_bar(const RenderOptions& opt, double vmax, const std::string& force_label,
                       const FontAtlas& font, double ui, double pad, double right, double top,
                       Ui& out) {
    const double lh = font.line_height();
    const double asc = font.ascender();
    const bool chain = opt.mode == ColourMode::chain;
    const bool force = opt.mode == ColourMode::force;
    const std::string title = chain   ? "contact angle from horizontal"
                              : force ? force_label
                                      : "speed (m/s)";
    std::array<std::string, 3> ticks;
    if (chain) {
        ticks = {"0\u00B0", "45\u00B0", "90\u00B0"};
    } else {
        const char* f = vmax >= 100 ? "%.0f" : vmax >= 1 ? "%.3g" : "%.2g";
        ticks = {"0", fmt(f, 0.5 * vmax), fmt(f, vmax)};
    }
    const double bar_w =
        std::round(std::max(static_cast<double>(font.text_width(title)), 180.0 * ui));
    const double bar_h = std::round(std::max(6.0, 14.0 * ui));
    const double tick_h = std::round(std::max(2.0, 4.0 * ui));
    const double half_tick =
        0.5 * static_cast<double>(std::max(font.text_width(ticks[0]), font.text_width(ticks[2])));
    // In chain mode a last line says what the grain tint is: the colour of the angle whose sin^2
    // is the grain's mean sin^2, at 45% over white.
    // In force mode it says that the width follows the force too.
    const std::string note = chain   ? "grains tinted by mean sin\u00B2\u03B8"
                             : force ? "line width follows the force"
                                     : "";
    const bool has_note = !note.empty();
    const double w = std::ceil(
        std::max(bar_w + 2.0 * half_tick, static_cast<double>(font.text_width(note))) + 2.0 * pad);
    const double h = std::ceil((has_note ? 3.0 : 2.0) * lh + bar_h + tick_h + 2.0 * pad);
    const double x0 = right - w;
    out.panel(x0, top, right, top + h);
    const double bx = std::round(x0 + pad + half_tick);
    font.layout(title, static_cast<float>(x0 + pad), static_cast<float>(top + pad + asc),
                out.glyphs);
    const double by = top + pad + lh;
    for (int i = 0; i < static_cast<int>(bar_w); ++i) {
        const double t = (i + 0.5) / bar_w;
        const Rgb c = chain   ? angle_colour(90.0 * t)
                      : force ? force_colour(t)
                              : sequential_colour(t);
        out.rect(bx + i, by, bx + i + 1, by + bar_h, rgba(c));
    }
    for (int k = 0; k < 3; ++k) {
        const double tx = std::round(bx + bar_w * 0.5 * k);
        out.rect(tx - (k == 2 ? 1 : 0), by + bar_h, tx + (k == 2 ? 0 : 1), by + bar_h + tick_h,
                 rgba(kText));
        const double tw = font.text_width(ticks[static_cast<std::size_t>(k)]);
        font.layout(ticks[static_cast<std::size_t>(k)], static_cast<float>(tx - 0.5 * tw),
                    static_cast<float>(by + bar_h + tick_h + asc), out.glyphs);
    }
    if (has_note)
        font.layout(note, static_cast<float>(x0 + pad),
                    static_cast<float>(by + bar_h + tick_h + lh + asc), out.glyphs);
}

}  // namespace

void Renderer::Impl::build_legend(const RenderOptions& opt, double vmax,
                                  const std::string& force_label, const FontAtlas& font, double ui,
                                  Ui& out) const {
    const double pad = std::round(std::max(5.0, 10.0 * ui));
    const double right = fb_w - pad;  // panel's right edge
    const double top = pad;
    if (opt.mode == ColourMode::contact || opt.mode == ColourMode::contacts)
        legend_swatches(opt, font, pad, right, top, out);
    else
        legend_colour_bar(opt, vmax, force_label, font, ui, pad, right, top, out);
}

void Renderer::Impl::build_overlay(const Frame& frame, const FontAtlas& font, double ui,
                                   Ui& out) const {
    const double pad = std::round(std::max(5.0, 10.0 * ui));
    std::vector<std::string> text;
    text.push_back(fmt("t = %.3f s", frame.time));
    // The container by its kind: "channel width", "silo width", "hopper width"; "width" for walls
    // of no named shape.
    const std::string kind = frame.geometry.empty() ? "channel" : frame.geometry;
    const std::string name = kind == "none" ? "container" : kind;
    const std::string width = (kind == "none" ? std::string("width") : kind + " width");
    if (frame.grain_diameter > 0.0)
        text.push_back(width + fmt(" = %.2f d", frame.channel_width / frame.grain_diameter));
    else
        text.push_back(width + fmt(" = %.4g m", frame.channel_width));
    text.push_back("grains in " + name + ": " + std::to_string(frame.n_channel));
    text.push_back(fmt("outflow rate: %.1f grains/s", frame.outflow_rate));
    text.push_back(fmt("window contact number: %.2f", frame.window_contacts));
    double w = 0.0;
    for (const auto& l : text) w = std::max(w, static_cast<double>(font.text_width(l)));
    const double lh = font.line_height();
    out.panel(pad, pad, std::ceil(pad + w + 2.0 * pad),
              std::ceil(pad + lh * static_cast<double>(text.size()) + 2.0 * pad));
    double y = 2.0 * pad + font.ascender();
    for (const auto& l : text) {
        font.layout(l, static_cast<float>(2.0 * pad), static_cast<float>(y), out.glyphs);
        y += lh;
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
