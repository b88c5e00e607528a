// The geometry's section readers (sections.hpp): [channel], [geometry], [[walls]] and
// [[obstacles]].
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scene/sections.hpp"

namespace granflow::scene::detail {

void read_shape(Reader& r, Scene& s) {
    s.geometry.shape = r.choice<ShapeKind>(s, "geometry.shape",
                                           {{"channel", ShapeKind::channel},
                                            {"silo", ShapeKind::silo},
                                            {"hopper", ShapeKind::hopper},
                                            {"none", ShapeKind::none}},
                                           ShapeKind::channel);
}

namespace {

// [geometry], [[walls]] and [[obstacles]] (docs/SCENE.md, "Geometry"). Values are range-checked
// here; the geometric checks that need the expanded segments (zero length, an opening, overlaps,
// window and band inside the walls) are physics::check_walls, run by physics::configure.

// A point [x, y] of a wall, each coordinate in m or { reduced = X }.
std::array<double, 2> read_point(Reader& r, const std::string& key, const toml::node& n) {
    const toml::array* a = n.as_array();
    const std::string form = "each point must be [x, y], each in m or { reduced = X }";
    if (!a || a->size() != 2) r.fail(key, &n, form);
    std::array<double, 2> p{};
    for (int k = 0; k < 2; ++k) {
        const toml::node& c = *a->get(static_cast<std::size_t>(k));
        double v = 0;
        if (c.is_number()) {
            v = as_double(c);
        } else if (const toml::table* t = c.as_table();
                   t && t->size() == 1 && t->get("reduced") && t->get("reduced")->is_number()) {
            if (!(r.units.g > 0)) r.fail(key, &n, "reduced units need gravity.g > 0");
            v = as_double(*t->get("reduced")) * r.units.factor(kLength);
        } else {
            r.fail(key, &n, form);
        }
        if (!std::isfinite(v)) r.fail(key, &n, "coordinates must be finite");
        p[static_cast<std::size_t>(k)] = v;
    }
    return p;
}

// A number of an entry table (m, s, or dimensionless; { reduced = X } allowed when dim has one).
double entry_number(Reader& r, const std::string& key, const toml::node& n, const Dim& dim,
                    const Check& check) {
    double v = 0;
    if (n.is_number()) {
        v = as_double(n);
    } else if (const toml::table* t = n.as_table(); t && dim.si_unit() != "1" && t->size() == 1 &&
                                                    t->get("reduced") &&
                                                    t->get("reduced")->is_number()) {
        if (!(r.units.g > 0)) r.fail(key, &n, "reduced units need gravity.g > 0");
        v = as_double(*t->get("reduced")) * r.units.factor(dim);
    } else {
        r.fail(key, &n,
               dim.si_unit() == "1"
                   ? "expected a number"
                   : "expected a number in " + dim.si_unit() + " or { reduced = X }");
    }
    if (!std::isfinite(v) || !check.ok(v)) r.fail(key, &n, check.allowed);
    return v;
}

// One entry of [[walls]] (obstacle = false) or [[obstacles]].
WallSpec read_wall_entry(Reader& r, const toml::table& t, const std::string& key, bool obstacle) {
    WallSpec w;
    w.key = key;
    w.name = key;
    static const std::set<std::string> wall_keys{
        "name", "points", "closed", "remove_at", "gamma", "restitution", "restitution_speed", "mu"};
    for (auto&& [k, v] : t) {
        const std::string name(k.str());
        if (wall_keys.count(name) || (obstacle && name == "disk")) continue;
        r.fail(key + "." + name, &v,
               std::string("unknown key (allowed: name, points, closed, ") +
                   (obstacle ? "disk, " : "") +
                   "remove_at, gamma, restitution, restitution_speed, mu)",
               true);
    }
    if (const toml::node* n = t.get("name")) {
        if (!n->is_string() || n->as_string()->get().empty())
            r.fail(key + ".name", n, "expected a non-empty string");
        w.name = n->as_string()->get();
    }
    const toml::node* pts = t.get("points");
    const toml::node* disk = t.get("disk");
    if (disk) {
        if (pts) r.fail(key + ".disk", disk, "give either disk or points, not both");
        const toml::table* d = disk->as_table();
        if (!d || d->size() != 3 || !d->get("x") || !d->get("y") || !d->get("diameter"))
            r.fail(key + ".disk", disk,
                   "expected { x = .., y = .., diameter = .. } (m or { reduced = X })");
        const Check any{[](double) { return true; }, ""};
        w.disk = true;
        w.points.push_back({entry_number(r, key + ".disk.x", *d->get("x"), kLength, any),
                            entry_number(r, key + ".disk.y", *d->get("y"), kLength, any)});
        w.radius =
            entry_number(r, key + ".disk.diameter", *d->get("diameter"), kLength, positive()) / 2;
    } else {
        if (!pts)
            r.fail(key, &t,
                   obstacle ? "needs points = [[x, y], ...] or disk = { x, y, diameter }"
                            : "needs points = [[x, y], [x, y], ...]");
        const toml::array* a = pts->as_array();
        if (!a || a->size() < 2)
            r.fail(key + ".points", pts,
                   "expected a list of at least two points [[x, y], [x, y], ...]");
        for (const toml::node& p : *a) w.points.push_back(read_point(r, key + ".points", p));
    }
    if (const toml::node* n = t.get("closed")) {
        if (!n->is_boolean()) r.fail(key + ".closed", n, "expected true or false");
        w.closed = n->as_boolean()->get();
        if (w.closed && w.points.size() < 3)
            r.fail(key + ".closed", n, "a closed polyline needs at least three points");
    }
    if (const toml::node* n = t.get("remove_at"))
        w.remove_at = entry_number(r, key + ".remove_at", *n, kTime, nonnegative());
    WallMaterial& m = w.material;
    const toml::node* g = t.get("gamma");
    const toml::node* e = t.get("restitution");
    const toml::node* v = t.get("restitution_speed");
    if (g && e) r.fail(key + ".restitution", e, "give either gamma or restitution, not both");
    if (v && !e) r.fail(key + ".restitution_speed", v, "only meaningful with restitution");
    if (g) {
        m.has_damping = true;
        m.gamma = entry_number(r, key + ".gamma", *g, Dim{0, 1, -1}, nonnegative());
    }
    if (e) {
        m.has_damping = m.from_restitution = true;
        m.restitution =
            entry_number(r, key + ".restitution", *e, kDimless,
                         {[](double x) { return x > 0 && x <= 1; }, "must be in (0, 1]"});
        m.restitution_speed = 1.0;
        if (v)
            m.restitution_speed =
                entry_number(r, key + ".restitution_speed", *v, kSpeed, positive());
    }
    if (const toml::node* n = t.get("mu")) {
        m.has_mu = true;
        m.mu = entry_number(r, key + ".mu", *n, kDimless, nonnegative());
    }
    return w;
}

std::vector<WallSpec> read_wall_list(Reader& r, toml::table& root, Scene& s, const char* section) {
    std::vector<WallSpec> out;
    const toml::node* n = r.find(section);
    if (!n) return out;
    r.record(s, section, n);
    const toml::array* a = n->as_array();
    // An empty list is none (e.g. --set obstacles=[] takes a scene's obstacles away).
    if (!a || (!a->empty() && !a->is_array_of_tables()))
        r.fail(section, n,
               std::string("expected a list of tables, [[") + section + "]] (or [] for none)");
    const bool obstacle = std::string(section) == "obstacles";
    for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::table& t = *a->get(k)->as_table();
        const std::string key = std::string(section) + "[" + std::to_string(k) + "]";
        out.push_back(read_wall_entry(r, t, key, obstacle));
        // Where each entry is, for the geometric checks' errors (physics/walls.cpp).
        r.record(s, key, &t);
        for (const char* sub : {"points", "disk", "remove_at"})
            if (const toml::node* sn = t.get(sub)) r.record(s, key + "." + sub, sn);
    }
    (void)root;
    return out;
}

// The law of a silo's or hopper's own walls (the gate's too): geometry.mu, and geometry.restitution
// (with geometry.restitution_speed) or geometry.gamma; what is left out is the scene's [wall] law.
void read_shape_material(Reader& r, toml::table& root, Scene& s) {
    WallMaterial& m = s.geometry.material;
    const bool has_g = r.present("geometry.gamma"), has_e = r.present("geometry.restitution");
    if (has_g && has_e)
        r.fail("geometry.restitution", root.at_path("geometry.restitution").node(),
               "give either geometry.gamma or geometry.restitution, not both");
    if (r.present("geometry.restitution_speed") && !has_e)
        r.fail("geometry.restitution_speed", root.at_path("geometry.restitution_speed").node(),
               "only meaningful with geometry.restitution");
    if (has_g) {
        m.has_damping = true;
        m.gamma = r.number(s, "geometry.gamma", Dim{0, 1, -1}, nonnegative(), std::nullopt);
    }
    if (has_e) {
        m.has_damping = m.from_restitution = true;
        m.restitution =
            r.number(s, "geometry.restitution", kDimless,
                     {[](double v) { return v > 0 && v <= 1; }, "must be in (0, 1]"}, std::nullopt);
        m.restitution_speed = r.number(s, "geometry.restitution_speed", kSpeed, positive(), 1.0);
    }
    if (r.present("geometry.mu")) {
        m.has_mu = true;
        m.mu = r.number(s, "geometry.mu", kDimless, nonnegative(), std::nullopt);
    }
}

// The keys of a shape other than the channel; channel.width, .length and .opening then hold its
// bounding box (the frame the inflow, the fill and the window are placed in) and opening.
void read_shape_keys(Reader& r, toml::table& root, Scene& s, double d_max) {
    Geometry& g = s.geometry;
    for (const char* k : {"channel.width", "channel.length", "channel.opening"})
        if (const toml::node* n = root.at_path(k).node())
            r.fail(k, n,
                   std::string("has no effect with geometry.shape = \"") + to_string(g.shape) +
                       "\"; give the geometry.* keys (docs/SCENE.md)");
    const bool shaped = g.shape != ShapeKind::none;
    auto unused = [&](const char* key, const char* used_by) {
        if (const toml::node* n = root.at_path(key).node())
            r.fail(key, n,
                   std::string("has no effect with geometry.shape = \"") + to_string(g.shape) +
                       "\"; it is used by " + used_by);
    };
    if (!shaped) {
        for (const char* k : {"geometry.width", "geometry.height", "geometry.opening",
                              "geometry.gate", "geometry.mu", "geometry.restitution",
                              "geometry.restitution_speed", "geometry.gamma"})
            unused(k, "the shapes \"silo\" and \"hopper\"");
    }
    if (g.shape != ShapeKind::hopper) {
        unused("geometry.angle", "geometry.shape = \"hopper\"");
        unused("geometry.vertical", "geometry.shape = \"hopper\"");
    }
    if (g.shape == ShapeKind::hopper)
        unused("geometry.height",
               "geometry.shape = \"silo\" (a hopper's height follows from its angle and "
               "geometry.vertical)");
    if (shaped) {
        g.width = r.number(s, "geometry.width", kLength, positive(), std::nullopt);
        if (g.width <= d_max)
            r.fail("geometry.width", root.at_path("geometry.width").node(),
                   "must be wider than the largest grain (" + fmt(d_max) + " m)");
        g.opening = r.number(s, "geometry.opening", kLength,
                             {[&](double v) { return v > 0 && v < g.width; },
                              "must be in (0, geometry.width) = (0, " + fmt(g.width) + ") m"},
                             std::nullopt);
        if (r.present("geometry.gate"))
            g.gate = r.number(s, "geometry.gate", kTime, nonnegative(), std::nullopt);
    }
    if (shaped) read_shape_material(r, root, s);
    if (g.shape == ShapeKind::silo) {
        g.height = r.number(s, "geometry.height", kLength, positive(), std::nullopt);
        s.channel = {g.width, g.height, g.opening};
    } else if (g.shape == ShapeKind::hopper) {
        g.angle = r.number(s, "geometry.angle", kDimless,
                           {[](double v) { return v > 0 && v < 90; },
                            "must be in (0, 90) degrees to the horizontal"},
                           std::nullopt);
        g.vertical = r.number(s, "geometry.vertical", kLength, nonnegative(), 0.0);
        // The inclines rise from the opening's edges to the vertical walls at x = 0 and W.
        const double incline = (g.width - g.opening) / 2 * std::tan(g.angle * M_PI / 180);
        g.height = incline + g.vertical;
        s.channel = {g.width, g.height, g.opening};
    }
}

}  // namespace

// After the shape: the listed walls and obstacles; with geometry.shape = "none" the walls'
// bounding box becomes the frame (geometry.x0, y0 and channel.width, length).
void read_walls(Reader& r, toml::table& root, Scene& s) {
    Geometry& g = s.geometry;
    g.walls = read_wall_list(r, root, s, "walls");
    g.obstacles = read_wall_list(r, root, s, "obstacles");
    if (g.shape != ShapeKind::none) return;
    if (g.walls.empty())
        r.fail("geometry.shape", root.at_path("geometry.shape").node(),
               "\"none\" needs at least one [[walls]] entry");
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const WallSpec& w : g.walls)
        for (const auto& p : w.points) {
            x0 = std::min(x0, p[0]);
            x1 = std::max(x1, p[0]);
            y0 = std::min(y0, p[1]);
            y1 = std::max(y1, p[1]);
        }
    if (!(x1 > x0) || !(y1 > y0))
        r.fail("walls", root.at_path("walls").node(),
               "with geometry.shape = \"none\" the walls must span an area (their bounding box is "
               "the frame of the inflow, the fill and the window)");
    g.x0 = x0;
    g.y0 = y0;
    s.channel = {x1 - x0, y1 - y0, 0.0};
}

// Gates must open within the run: a gate time after time.until never happens. When time.until
// comes from the command line (--until, --set: a shortened trial run), it is a warning.
void check_gate_times(Reader& r, toml::table& root, Scene& s) {
    const auto until_at = s.where.find("time.until");
    const bool trial = until_at != s.where.end() && until_at->second.rfind("--set", 0) == 0;
    if (s.geometry.gate > s.until && trial)
        s.warnings.push_back("geometry.gate = " + fmt(s.geometry.gate) +
                             " s is after time.until = " + fmt(s.until) + " s (" +
                             until_at->second + "): the gate never opens in this run");
    else if (s.geometry.gate > s.until)
        r.fail("geometry.gate", root.at_path("geometry.gate").node(),
               "must be at most time.until = " + fmt(s.until) + " s (the gate would never open)");
    for (const auto* list : {&s.geometry.walls, &s.geometry.obstacles})
        for (std::size_t k = 0; k < list->size(); ++k) {
            const WallSpec& w = (*list)[k];
            if (w.remove_at > s.until && trial) {
                s.warnings.push_back(w.key + ".remove_at = " + fmt(w.remove_at) +
                                     " s is after time.until = " + fmt(s.until) + " s (" +
                                     until_at->second + "): this gate never opens in this run");
            } else if (w.remove_at > s.until) {
                const toml::node* sec = root.get(list == &s.geometry.walls ? "walls" : "obstacles");
                const toml::node* n = sec->as_array()->get(k)->as_table()->get("remove_at");
                r.fail(w.key + ".remove_at", n,
                       "must be at most time.until = " + fmt(s.until) +
                           " s (the gate would never open)");
            }
        }
}

// The keys of geometry.shape (read by read_shape, before [contact]): [channel] for the plain
// channel, else read_shape_keys.
void read_frame(Reader& r, toml::table& root, Scene& s, double d_max) {
    if (s.geometry.shape == ShapeKind::channel) {
        s.channel.width = r.number(s, "channel.width", kLength, positive(), std::nullopt);
        if (s.channel.width <= d_max)
            r.fail("channel.width", root.at_path("channel.width").node(),
                   "must be wider than the largest grain (" + fmt(d_max) + " m)");
        s.channel.length = r.number(s, "channel.length", kLength, positive(), std::nullopt);
        s.channel.opening =
            r.number(s, "channel.opening", kLength,
                     {[&](double v) { return v >= 0 && v < s.channel.width; },
                      "must be in [0, channel.width) = [0, " + fmt(s.channel.width) + ")"},
                     std::nullopt);
        s.geometry.floor_thickness =
            r.number(s, "channel.floor_thickness", kLength, nonnegative(), 0.0, "0: a line");
        if (s.geometry.floor_thickness > 0 && s.channel.opening == 0)
            r.fail_value(
                s, "channel.floor_thickness", s.geometry.floor_thickness,
                "a floor slab needs an opening to make a slot: channel.opening is 0; use 0");
    } else {
        read_shape_keys(r, root, s, d_max);
    }
}

}  // namespace granflow::scene::detail
