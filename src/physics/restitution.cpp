#include "physics/config.hpp"
#include "physics/restitution.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>


namespace granflow::physics {

namespace {

Config isolated(const Config& cfg) {
    Config c = cfg;
    c.gravity = 0;
    c.walls.clear();
    c.wall_props.clear();  // the channel's loop with the [wall] law (wall_collision adds one wall)
    c.wall_names.clear();
    c.container = {-kInf, -kInf, kInf, kInf};
    c.brute_force = true;
    return c;
}

// Steps until the bodies have separated; overlap(w) is the current overlap, vn(w) the normal
// relative speed (negative approaching).
template <class Overlap, class Vn>
CollisionResult run(World& w, double speed, double through, Overlap overlap, Vn vn) {
    CollisionResult res;
    w.compute_forces();
    bool touched = false;
    double t_first = 0, t_last = 0;
    // A bound of 10^7 steps: far beyond any collision the dt guard lets through.
    for (long k = 0; k < 10000000; ++k) {
        w.step();
        const double ov = overlap(w);
        if (ov > 0) {
            if (!touched) t_first = w.time;
            touched = true;
            t_last = w.time;
            res.max_overlap = std::max(res.max_overlap, ov);
            if (!(ov < through)) break;  // passed through: not resolved
        } else if (touched) {
            res.resolved = true;
            break;
        }
    }
    // (an overlap of `through` or more: the centres have passed each other or the wall)
    if (!(res.max_overlap < through)) res.resolved = false;
    res.duration = t_last - t_first;
    res.restitution = std::abs(vn(w)) / speed;
    return res;
}

}  // namespace

CollisionResult grain_collision(const scene::Scene& s, const Config& cfg, double speed) {
    World w(isolated(cfg));
    const GrainProps gp = grain_props(s, s.grains.diameter);
    const double gap = 0.5 * speed * cfg.dt * 5;  // touch within a few steps
    w.grains.add(0, -gp.r - gap, 0, speed / 2, 0, gp.r, gp.m, gp.I, 0);
    w.grains.add(1, gp.r + gap, 0, -speed / 2, 0, gp.r, gp.m, gp.I, 0);
    auto overlap = [](const World& ww) {
        const Grains& g = ww.grains;
        return g.r[0] + g.r[1] - std::hypot(g.x[1] - g.x[0], g.y[1] - g.y[0]);
    };
    auto vn = [](const World& ww) { return ww.grains.vx[1] - ww.grains.vx[0]; };
    return run(w, speed, 2 * gp.r, overlap, vn);
}

CollisionResult wall_collision(const scene::Scene& s, const Config& cfg, double speed) {
    Config c = isolated(cfg);
    c.walls.push_back({-1, 0, 1, 0});
    World w(c);
    const GrainProps gp = grain_props(s, s.grains.diameter);
    w.grains.add(0, 0, gp.r + speed * cfg.dt * 5, 0, -speed, gp.r, gp.m, gp.I, 0);
    auto overlap = [](const World& ww) { return ww.grains.r[0] - ww.grains.y[0]; };
    auto vn = [](const World& ww) { return ww.grains.vy[0]; };
    return run(w, speed, gp.r, overlap, vn);
}

namespace {

// The speed in [1e-3, 1e3] m/s at which collide(speed).max_overlap reaches `limit` (bisection
// on log speed to 1e-4 relative: the overlap is monotone in the impact speed). A collision that
// is not resolved counts as beyond the limit.
template <class Collide>
double speed_at_overlap(Collide collide, double limit) {
    auto beyond = [&](double v) {
        const CollisionResult r = collide(v);
        return !r.resolved || r.max_overlap >= limit;
    };
    double lo = 1e-3, hi = 1e3;
    if (!beyond(hi)) return std::numeric_limits<double>::infinity();
    if (beyond(lo)) return lo;
    while (hi / lo > 1 + 1e-4) {
        const double mid = std::sqrt(lo * hi);
        (beyond(mid) ? hi : lo) = mid;
    }
    return lo;
}

}  // namespace

ValidSpeeds valid_speeds(const scene::Scene& s, const Config& cfg) {
    const double limit = kValidOverlap * s.grains.diameter;
    ValidSpeeds v;
    v.grain = speed_at_overlap([&](double u) { return grain_collision(s, cfg, u); }, limit);
    v.wall = speed_at_overlap([&](double u) { return wall_collision(s, cfg, u); }, limit);
    return v;
}

std::string overlap_warning(const scene::Scene& s, const Config& cfg, double speed) {
    if (!(speed > 0) || !std::isfinite(speed)) return "";  // no impacts expected: nothing to check
    const double d = s.grains.diameter;
    const CollisionResult gg = grain_collision(s, cfg, speed);
    const CollisionResult gw = wall_collision(s, cfg, speed);
    const bool grain_out = !gg.resolved || gg.max_overlap > kValidOverlap * d;
    const bool wall_out = !gw.resolved || gw.max_overlap > kValidOverlap * d;
    if (!grain_out && !wall_out) return "";
    auto format_number = [](double x) {  // 4 significant digits: a message, not a log
        char b[32];
        std::snprintf(b, sizeof b, "%.4g", x);
        return std::string(b);
    };
    auto overlap = [&](const CollisionResult& r) {
        return format_number(r.max_overlap / d) + " d" + (r.resolved ? "" : " (not stopped)");
    };
    const ValidSpeeds v = valid_speeds(s, cfg);
    return "at an impact speed of " + format_number(speed) + " m/s the collisions reach a maximum overlap of " +
           overlap(gg) + " grain on grain and " + overlap(gw) + " grain on wall, beyond " +
           format_number(kValidOverlap) + " d, where the contact laws stop being valid; the scene's laws stay within it up to " +
           format_number(v.grain) + " m/s grain on grain and " + format_number(v.wall) +
           " m/s grain on wall (docs/ACCURACY.md)";
}

}  // namespace granflow::physics
