// The instances a Frame gives in a colour mode (renderer_impl.hpp), in pixel coordinates through
// the Camera: grains and disk obstacles, contact lines (plain, chain or force), the marks, walls
// and the window outline.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "render/renderer_impl.hpp"

namespace granflow::render::detail {

namespace {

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

}  // namespace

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

}  // namespace granflow::render::detail
