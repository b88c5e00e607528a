#include "physics/walls.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "physics/laws.hpp"

namespace granflow::physics {

namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}
std::string point(double x, double y) {
    std::ostringstream s;
    s.precision(6);
    s << '(' << x << ", " << y << ')';
    return s.str();
}

// The contact law of a wall: its own where the scene gives one, else the scene's.
WallProps law_of(const scene::Scene& s, const Config& c, const scene::WallMaterial& m,
                 const std::string& key) {
    WallProps p;
    p.gamma = c.laws.wall_gamma;
    p.mu = s.wall.mu;
    if (m.has_damping && !m.from_restitution) p.gamma = m.gamma;
    if (m.from_restitution) {
        try {
            p.gamma = solve_wall_gamma(s.wall.k_n, s.grains.mass, m.restitution_speed,
                                       m.restitution);
        } catch (const std::invalid_argument&) {
            s.fail(key + ".restitution", num(m.restitution),
                   "not reachable with a linear dashpot on wall.k_n = " + num(s.wall.k_n) + " N/m");
        }
    }
    if (m.has_mu) p.mu = m.mu;
    return p;
}

// The channel with a floor slab (channel.floor_thickness t > 0): the floor's top at y = 0 and the
// opening a slot with vertical sides from y = 0 down to y = -t, as two polylines (left wall,
// floor, slot side; slot side, floor, right wall), so that a grain on the slot's edge, a convex
// corner, gets one vertex contact (World::general_wall_forces). Every segment runs with the
// container on its left. The slab's underside is no wall: a grain below it has left the slot and
// falls to the sink, sink.depth below the slot's bottom (the lowest wall point).
void add_slab_channel(const scene::Scene& s, Config& c, const WallProps& law) {
    const double W = s.channel.width, L = s.channel.length, D = s.channel.opening;
    const double t = s.geometry.floor_thickness, a = (W - D) / 2, b = (W + D) / 2;
    auto polyline = [&](const std::vector<std::array<double, 2>>& pts, const std::vector<const char*>& names) {
        const int group = static_cast<int>(c.wall_props.size());
        const int m = static_cast<int>(names.size());
        for (int k = 0; k < m; ++k) {
            const auto& p0 = pts[static_cast<std::size_t>(k)];
            const auto& p1 = pts[static_cast<std::size_t>(k) + 1];
            c.walls.push_back({p0[0], p0[1], p1[0], p1[1]});
            WallProps p = law;
            p.name = names[static_cast<std::size_t>(k)];
            p.key = "channel.floor_thickness";
            p.group = group;
            p.prev = k > 0 ? -1 : 0;
            p.next = k + 1 < m ? 1 : 0;
            c.wall_props.push_back(p);
        }
    };
    polyline({{0, L}, {0, 0}, {a, 0}, {a, -t}}, {"left", "floor_left", "slot_left"});
    polyline({{b, -t}, {b, 0}, {W, 0}, {W, L}}, {"slot_right", "floor_right", "right"});
}

// The shape's segments, each with its name, under the scene's wall law; a gate over the opening
// when geometry.gate is given.
void add_shape(const scene::Scene& s, Config& c, const WallProps& law) {
    const scene::Geometry& g = s.geometry;
    auto add = [&](const char* name, double x0, double y0, double x1, double y1) {
        c.walls.push_back({x0, y0, x1, y1});
        WallProps p = law;
        p.name = name;
        p.key = "geometry.shape";
        p.group = static_cast<int>(c.wall_props.size());
        c.wall_props.push_back(p);
    };
    const double W = s.channel.width, L = s.channel.length, D = s.channel.opening;
    const double a = (W - D) / 2, b = (W + D) / 2;
    if (g.shape == scene::ShapeKind::channel && g.floor_thickness > 0) return add_slab_channel(s, c, law);
    switch (g.shape) {
        case scene::ShapeKind::channel:
        case scene::ShapeKind::silo:
            add("left", 0, L, 0, 0);
            add("right", W, 0, W, L);
            if (D > 0) {
                add("floor_left", 0, 0, a, 0);
                add("floor_right", b, 0, W, 0);
            } else {
                add("floor", 0, 0, W, 0);
            }
            break;
        case scene::ShapeKind::hopper: {
            const double h = L - g.vertical;  // top of the inclines
            if (g.vertical > 0) add("left", 0, L, 0, h);
            add("incline_left", 0, h, a, 0);
            add("incline_right", b, 0, W, h);
            if (g.vertical > 0) add("right", W, h, W, L);
            break;
        }
        case scene::ShapeKind::none: break;
    }
    if (g.gate >= 0 && g.shape != scene::ShapeKind::none && g.shape != scene::ShapeKind::channel) {
        add("gate", a, 0, b, 0);
        c.wall_props.back().remove_at = g.gate;
    }
}

void add_specs(const scene::Scene& s, Config& c, const std::vector<scene::WallSpec>& list,
               bool obstacle) {
    for (const scene::WallSpec& w : list) {
        WallProps p = law_of(s, c, w.material, w.key);
        p.obstacle = obstacle;
        p.key = w.key;
        p.group = static_cast<int>(c.wall_props.size());
        p.closed = w.closed;
        if (w.remove_at >= 0) p.remove_at = w.remove_at;
        if (w.disk) {
            p.name = w.name;
            p.radius = w.radius;
            c.walls.push_back({w.points[0][0], w.points[0][1], w.points[0][0], w.points[0][1]});
            c.wall_props.push_back(p);
            continue;
        }
        const std::size_t n = w.points.size(), segs = w.closed ? n : n - 1;
        const int m = static_cast<int>(segs);
        for (std::size_t k = 0; k < segs; ++k) {
            const auto& a = w.points[k];
            const auto& b = w.points[(k + 1) % n];
            p.name = segs == 1 ? w.name : w.name + "#" + std::to_string(k);
            const int i = static_cast<int>(k);
            p.prev = i > 0 ? -1 : (w.closed ? m - 1 : 0);
            p.next = i + 1 < m ? 1 : (w.closed ? 1 - m : 0);
            c.walls.push_back({a[0], a[1], b[0], b[1]});
            c.wall_props.push_back(p);
        }
    }
}

// The paper's channel as it always was: four segments (three with a closed floor) and no props,
// so the force loop is the original one.
void plain_channel(const scene::Scene& s, Config& c) {
    const double W = s.channel.width, L = s.channel.length, D = s.channel.opening;
    // Each wall with its name (Config::wall_names), the one the contact outputs use.
    auto wall = [&c](const Segment& sg, const char* name) {
        c.walls.push_back(sg);
        c.wall_names.emplace_back(name);
    };
    wall({0, L, 0, 0}, "left");
    wall({W, 0, W, L}, "right");
    if (D > 0) {
        wall({0, 0, (W - D) / 2, 0}, "floor-left");
        wall({(W + D) / 2, 0, W, 0}, "floor-right");
    } else {
        wall({0, 0, W, 0}, "floor");
    }
    const double margin = 2 * c.r_max;
    c.bounds = {0, -s.sink.depth - margin, W, L + margin};
    // A grain may overlap a side wall by its radius at most before it counts as escaped; below
    // the floor it is removed at the sink; above the top it may fly up to one channel length (a
    // grain thrown that high means the integration has failed).
    c.container = {-c.r_max, -s.sink.depth - margin, W + c.r_max, 2 * L};
    c.open_below = 0;
    c.sink_y = -s.sink.depth;
}

// Segment-segment distance: 0 when they cross, else the least end-to-segment distance.
double segment_distance(const Segment& p, const Segment& q) {
    auto cross = [](double ax, double ay, double bx, double by) { return ax * by - ay * bx; };
    const double rx = p.x1 - p.x0, ry = p.y1 - p.y0, sx = q.x1 - q.x0, sy = q.y1 - q.y0;
    const double den = cross(rx, ry, sx, sy);
    if (den != 0) {
        const double t = cross(q.x0 - p.x0, q.y0 - p.y0, sx, sy) / den;
        const double u = cross(q.x0 - p.x0, q.y0 - p.y0, rx, ry) / den;
        if (t >= 0 && t <= 1 && u >= 0 && u <= 1) return 0;
    }
    double dx, dy, best = 1e300;
    best = std::min(best, nearest_on_segment(q, p.x0, p.y0, dx, dy));
    best = std::min(best, nearest_on_segment(q, p.x1, p.y1, dx, dy));
    best = std::min(best, nearest_on_segment(p, q.x0, q.y0, dx, dy));
    best = std::min(best, nearest_on_segment(p, q.x1, q.y1, dx, dy));
    return std::sqrt(best);
}

}  // namespace

void build_walls(const scene::Scene& s, Config& c) {
    c.walls.clear();
    c.wall_props.clear();
    c.wall_names.clear();
    if (s.geometry.plain()) return plain_channel(s, c);
    add_shape(s, c, law_of(s, c, s.geometry.material, "geometry"));
    add_specs(s, c, s.geometry.walls, false);
    add_specs(s, c, s.geometry.obstacles, true);
    // A wall with its own friction turns the tangential force on even when contact.mu is 0.
    for (const WallProps& p : c.wall_props)
        if (p.mu > 0 && (s.contact.gamma_s > 0 || c.spring)) c.friction = true;
    // The bounding box of everything (walls, obstacles, the frame the inflow and fill use).
    double x0 = s.geometry.x0, y0 = s.geometry.y0;
    double x1 = x0 + s.channel.width, y1 = y0 + s.channel.length, low = kInf;
    for (std::size_t k = 0; k < c.walls.size(); ++k) {
        const Segment& g = c.walls[k];
        const double r = c.wall_props[k].radius;
        x0 = std::min({x0, g.x0 - r, g.x1 - r});
        x1 = std::max({x1, g.x0 + r, g.x1 + r});
        y0 = std::min({y0, g.y0 - r, g.y1 - r});
        y1 = std::max({y1, g.y0 + r, g.y1 + r});
        if (!c.wall_props[k].obstacle) low = std::min({low, g.y0, g.y1});
    }
    c.sink_y = low - s.sink.depth;
    const double margin = 2 * c.r_max;
    c.bounds = {x0, c.sink_y - margin, x1, y1 + margin};
    // As the channel's: a radius beyond the outermost wall, and one height above the top.
    c.container = {x0 - c.r_max, c.sink_y - margin, x1 + c.r_max, y1 + (y1 - low)};
    c.open_below = low < kInf ? low : -kInf;
}

bool inside_container(const Config& c, double x, double y) {
    bool left = false, right = false;
    for (std::size_t k = 0; k < c.walls.size(); ++k) {
        const Segment& g = c.walls[k];
        const WallProps& p = c.wall_props[k];
        if (p.obstacle) continue;
        // Half-open in y, so a joint of two segments counts once.
        const double lo = std::min(g.y0, g.y1), hi = std::max(g.y0, g.y1);
        if (!(y >= lo && y < hi)) continue;
        const double xc = g.x0 + (y - g.y0) * (g.x1 - g.x0) / (g.y1 - g.y0);
        (xc < x ? left : right) = true;
    }
    return left && right;
}

bool inside_walls(const Config& c, double x, double y) {
    if (!inside_container(c, x, y)) return false;
    // Not inside a disk or a closed obstacle (ray parity over its segments).
    for (std::size_t k = 0; k < c.walls.size();) {
        const WallProps& p = c.wall_props[k];
        std::size_t e = k + 1;
        while (e < c.walls.size() && c.wall_props[e].group == p.group) ++e;
        if (p.obstacle && p.radius > 0) {
            double dx, dy;
            if (nearest_on_segment(c.walls[k], x, y, dx, dy) < p.radius * p.radius) return false;
        } else if (p.obstacle && p.closed) {
            bool in = false;
            for (std::size_t q = k; q < e; ++q) {
                const Segment& g = c.walls[q];
                if ((g.y0 > y) != (g.y1 > y) &&
                    x < g.x0 + (y - g.y0) * (g.x1 - g.x0) / (g.y1 - g.y0))
                    in = !in;
            }
            if (in) return false;
        }
        k = e;
    }
    return true;
}

bool fits_walls(const Config& c, double x, double y, double r) {
    if (!inside_walls(c, x, y)) return false;
    for (std::size_t k = 0; k < c.walls.size(); ++k) {
        const double reach = r + c.wall_props[k].radius;
        double dx, dy;
        if (nearest_on_segment(c.walls[k], x, y, dx, dy) < reach * reach) return false;
    }
    return true;
}

namespace {

// The walls must leave a way down to the sink: looking down from above, some x-range wider than
// the smallest grain is covered by no container wall (gates excepted: they open).
void check_opening(const scene::Scene& s, const Config& c) {
    if (!s.sink.enabled) return;
    const double d_min = s.grains.diameter * (1 - s.grains.polydispersity);
    std::vector<std::pair<double, double>> cover;
    double x_lo = kInf, x_hi = -kInf;
    for (std::size_t k = 0; k < c.walls.size(); ++k) {
        const WallProps& p = c.wall_props[k];
        const Segment& g = c.walls[k];
        if (p.obstacle) continue;
        x_lo = std::min({x_lo, g.x0, g.x1});
        x_hi = std::max({x_hi, g.x0, g.x1});
        if (p.remove_at < kInf) continue;
        cover.emplace_back(std::min(g.x0, g.x1) - p.radius, std::max(g.x0, g.x1) + p.radius);
    }
    std::sort(cover.begin(), cover.end());
    double reach = x_lo, widest = 0;
    for (const auto& [a, b] : cover) {
        widest = std::max(widest, a - reach);
        reach = std::max(reach, b);
    }
    widest = std::max(widest, x_hi - reach);
    if (widest > d_min) return;
    const bool shaped = s.geometry.shape != scene::ShapeKind::none;
    s.fail(shaped && s.geometry.walls.empty() ? "geometry.opening" : "walls",
           shaped && s.geometry.walls.empty() ? num(s.geometry.opening) : "(the listed walls)",
           "the walls leave no opening for the sink: seen from above, no gap between them is "
           "wider than the smallest grain (" +
               num(d_min) + " m; the widest is " + num(widest) +
               " m), so no grain can fall below the lowest wall point; leave a gap, or set "
               "sink.enabled = false for a closed container");
}

// Zero-length segments, obstacles overlapping a container wall.
void check_segments(const scene::Scene& s, const Config& c) {
    for (const auto* list : {&s.geometry.walls, &s.geometry.obstacles})
        for (const scene::WallSpec& w : *list) {
            if (w.disk) continue;
            const std::size_t n = w.points.size(), segs = w.closed ? n : n - 1;
            for (std::size_t k = 0; k < segs; ++k) {
                const auto& a = w.points[k];
                const auto& b = w.points[(k + 1) % n];
                if (a[0] == b[0] && a[1] == b[1])
                    s.fail(w.key + ".points", point(a[0], a[1]),
                           "segment " + std::to_string(k) + " of \"" + w.name +
                               "\" has zero length (two equal points in a row" +
                               (w.closed && k + 1 == n ? ", the last equals the first: closed joins them already" : "") +
                               ")");
            }
        }
    for (std::size_t i = 0; i < c.walls.size(); ++i) {
        if (!c.wall_props[i].obstacle) continue;
        for (std::size_t k = 0; k < c.walls.size(); ++k) {
            if (c.wall_props[k].obstacle) continue;
            const double gap = segment_distance(c.walls[i], c.walls[k]) - c.wall_props[i].radius -
                               c.wall_props[k].radius;
            if (gap > 0) continue;
            s.fail(c.wall_props[i].key, "\"" + c.wall_props[i].name + "\"",
                   "overlaps the wall \"" + c.wall_props[k].name + "\" (" +
                       point(c.walls[k].x0, c.walls[k].y0) + " - " +
                       point(c.walls[k].x1, c.walls[k].y1) +
                       " m): an obstacle must lie inside the container, clear of its walls");
        }
    }
}

// The window and the inflow band inside the walls: their corners and edge midpoints, moved in by
// a part in a million of their size (a window standing on the floor is inside).
void check_regions(const scene::Scene& s, const Config& c) {
    auto outside = [&](double x0, double y0, double x1, double y1, double& bx, double& by) {
        const double ex = 1e-6 * (x1 - x0), ey = 1e-6 * (y1 - y0);
        const double xs[3] = {x0 + ex, (x0 + x1) / 2, x1 - ex};
        const double ys[3] = {y0 + ey, (y0 + y1) / 2, y1 - ey};
        for (double x : xs)
            for (double y : ys)
                if (!inside_container(c, x, y)) {
                    bx = x;
                    by = y;
                    return true;
                }
        return false;
    };
    double bx = 0, by = 0;
    const scene::Window& w = s.window;
    if (w.enabled && outside(w.x_center - w.width / 2, w.y_bottom, w.x_center + w.width / 2,
                             w.y_bottom + w.height, bx, by))
        s.fail("window.y_bottom", num(w.y_bottom),
               "the observation window (window.x_center = " + num(w.x_center) +
                   " m, window.width = " + num(w.width) + " m, window.height = " + num(w.height) +
                   " m) must lie inside the walls, but its point " + point(bx, by) +
                   " m is outside; move or shrink it, or set window.enabled = false");
    if (s.inflow.rate > 0) {
        const double x0 = s.geometry.x0 + c.r_max, x1 = s.geometry.x0 + s.channel.width - c.r_max;
        const double top = s.geometry.y0 + s.channel.length;
        if (outside(x0, top - s.inflow.band + c.r_max, x1, top - c.r_max, bx, by))
            s.fail("inflow.band", num(s.inflow.band),
                   "the inflow band (the top inflow.band of the frame, x in [" + num(x0) + ", " +
                       num(x1) + "] m) must lie inside the walls, but its point " + point(bx, by) +
                       " m is outside (a hopper needs geometry.vertical >= inflow.band)");
    }
}

}  // namespace

void check_walls(const scene::Scene& s, const Config& c) {
    if (s.geometry.plain()) return;
    check_segments(s, c);
    check_opening(s, c);
    check_regions(s, c);
}

std::vector<std::string> describe_walls(const Config& c) {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < c.walls.size(); ++k) {
        const Segment& g = c.walls[k];
        if (c.wall_props.empty()) {
            out.push_back(point(g.x0, g.y0) + " - " + point(g.x1, g.y1) + " m");
            continue;
        }
        const WallProps& p = c.wall_props[k];
        std::string line = p.name + ": ";
        if (p.radius > 0 && g.x0 == g.x1 && g.y0 == g.y1)
            line += "disk at " + point(g.x0, g.y0) + " m, diameter " + num(2 * p.radius) + " m";
        else
            line += point(g.x0, g.y0) + " - " + point(g.x1, g.y1) + " m";
        if (p.remove_at < kInf) line += ", removed at " + num(p.remove_at) + " s";
        out.push_back(line);
    }
    return out;
}

}  // namespace granflow::physics
