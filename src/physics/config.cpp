#include "physics/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "physics/laws.hpp"
#include "physics/walls.hpp"
#include "scene/units.hpp"

namespace granflow::physics {

GrainProps grain_props(const scene::Scene& s, double diameter) {
    const double ratio = diameter / s.grains.diameter;
    const double r = diameter / 2;
    if (s.grains.shape == scene::Shape::bead) {
        const double m = s.grains.mass * ratio * ratio * ratio;  // a sphere's mass ~ d^3
        return {r, m, 0.4 * m * r * r};                          // I = (2/5) m r^2
    }
    const double m = s.grains.mass * ratio * ratio;  // a flat disk's mass ~ d^2
    return {r, m, 0.5 * m * r * r};                  // I = (1/2) m r^2
}

namespace {

// Numbers in messages: the shortest text that reads back the same (scene::format_number).
std::string fmt(double v) {
    return scene::format_number(v);
}

// A value derived from the scene (a collision time, a bound on dt): 4 significant digits, which is
// what it is known to (the messages say so with kRounded); the user's own values go through fmt.
std::string fmt4(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}
constexpr const char* kRounded = " (derived values to 4 significant digits)";

// Mean time an inflow grain spends in the insertion band: inserted at a uniform depth below the
// band's top, it falls the rest s of the band in t(s) with s = v0 t + g t^2 / 2.
double mean_band_time(double band, double v0, double g) {
    const int n = 200;
    double sum = 0;
    for (int k = 0; k < n; ++k) {
        const double s = band * (k + 0.5) / n;
        sum += g > 0 ? (-v0 + std::sqrt(v0 * v0 + 2 * g * s)) / g : s / v0;
    }
    return sum / n;
}

}  // namespace

Derived derive(const scene::Scene& s, const Config& cfg) {
    Derived d;
    double p = 1.5, q = 0.5;
    exponents(s.contact.normal, p, q);
    const double d_min = s.grains.diameter * (1 - s.grains.polydispersity);
    const GrainProps small = grain_props(s, d_min);
    // The fastest arrival starts at inflow.speed + inflow.speed_spread.
    const double v0 = s.inflow.speed + s.inflow.speed_spread;
    d.impact_speed = std::sqrt(v0 * v0 + 2 * s.gravity * s.channel.length);
    // The Hertz time shrinks with speed as v^(-1/5): the largest expected speed gives the
    // shortest collision. Without any motion source fall back to the reduced unit sqrt(g d).
    const double v = d.impact_speed > 0 ? d.impact_speed : 1.0;
    d.collision_time = collision_time(p, cfg.laws.k_n, small.m / 2, v);
    d.wall_collision_time = collision_time(1.0, cfg.laws.wall_k, small.m, v);
    d.steps_per_collision = std::min(d.collision_time, d.wall_collision_time) / s.dt;
    if (s.inflow.rate > 0) {
        const double r_mean = s.grains.diameter / 2;
        const double n_band =
            s.inflow.rate * mean_band_time(s.inflow.band, s.inflow.speed, s.gravity);
        d.inflow_packing = n_band * M_PI * r_mean * r_mean /
                           ((s.channel.width - s.grains.diameter) * s.inflow.band);
    }
    return d;
}

// Steps per collision (the shortest of grain-grain and grain-wall at the largest expected impact
// speed, derive()): below kMinStepsPerCollision configure() refuses dt, below
// kRecommendedStepsPerCollision dt_warning() warns. Both from the measurements in docs/ACCURACY.md
// (`granflow accuracy`): the restitution error of velocity Verlet grows as (dt/t_c)^2.
constexpr double kMinStepsPerCollision = 8;
constexpr double kRecommendedStepsPerCollision = 15;
// Above this mean area fraction the random insertion in the band blocks most attempts (random
// sequential adsorption of disks jams at 0.547; we stay well below).
constexpr double kMaxInflowPacking = 0.35;

Config config_of(const scene::Scene& s) {
    Config c;
    c.laws.normal = s.contact.normal;
    c.laws.k_n = s.contact.k_n;
    c.laws.gamma_n = s.contact.gamma_n;
    c.laws.gamma_s = s.contact.gamma_s;
    c.laws.mu = s.contact.mu;
    c.laws.wall_k = s.wall.k_n;
    c.laws.wall_mu = s.wall.mu;
    c.gravity = s.gravity;
    c.dt = s.dt;
    // Friction (the tangential force and spin) is on when either cap is: wall.mu > 0 with
    // contact.mu = 0 still needs the spin (as a general wall's own mu does, build_walls).
    c.friction = (s.contact.mu > 0 || s.wall.mu > 0) && s.contact.gamma_s > 0;
    if (s.contact.tangential == scene::TangentialLaw::spring) {
        // The spring acts without a dashpot too (k_t > 0), so only the caps turn it off.
        c.spring = true;
        c.kt_ratio = s.contact.k_t_ratio;
        c.friction = s.contact.mu > 0 || s.wall.mu > 0;
        // Rolling resistance acts on the spins, which friction switches on (the reader allows it
        // only with the spring).
        c.rolling = s.contact.rolling == scene::RollingLaw::sds && c.friction;
        c.roll = {s.contact.k_roll, s.contact.gamma_roll, s.contact.mu_roll};
    }
    c.r_max = s.grains.diameter * (1 + s.grains.polydispersity) / 2;
    c.skin = s.neighbours.skin;
    c.mixed = s.numerics.precision == scene::Precision::mixed;
    c.fma = s.numerics.fma;
    c.integrator = s.numerics.integrator;

    if (s.wall.damping_from_restitution) {
        try {
            c.laws.wall_gamma = solve_wall_gamma(s.wall.k_n, s.grains.mass,
                                                 s.wall.restitution_speed, s.wall.restitution);
        } catch (const std::invalid_argument&) {
            s.fail("wall.restitution", fmt(s.wall.restitution),
                   "not reachable with a linear dashpot on wall.k_n = " + fmt(s.wall.k_n) + " N/m");
        }
    } else {
        c.laws.wall_gamma = s.wall.gamma;
    }

    // Each segment runs so that its left normal points into the container: that side is where a
    // centre found exactly on the wall line is pushed (World::wall_forces).
    build_walls(s, c);
    return c;
}

Config configure(const scene::Scene& s) {
    const Config c = config_of(s);
    check_walls(s, c);
    const Derived d = derive(s, c);
    if (d.steps_per_collision < kMinStepsPerCollision)
        s.fail("time.dt", fmt(s.dt),
               "too large for the contact law: the shortest collision (grain-grain " +
                   fmt4(d.collision_time) + " s, grain-wall " + fmt4(d.wall_collision_time) +
                   " s at the largest expected impact speed " + fmt4(d.impact_speed) +
                   " m/s) needs at least " + fmt(kMinStepsPerCollision) + " steps, so dt <= " +
                   fmt4(std::min(d.collision_time, d.wall_collision_time) / kMinStepsPerCollision) +
                   " s" + kRounded);
    // Explicit integration of a dashpot gamma on mass m is stable only for dt gamma / m < 2; keep a
    // factor 2 margin. The wall dashpot acts on the grain's full mass.
    const double m_min = grain_props(s, s.grains.diameter * (1 - s.grains.polydispersity)).m;
    if (s.dt * c.laws.wall_gamma / m_min > 1)
        s.fail("time.dt", fmt(s.dt),
               "too large for the wall damping gamma = " + fmt4(c.laws.wall_gamma) +
                   " kg/s: explicit damping needs dt < m / gamma = " +
                   fmt4(m_min / c.laws.wall_gamma) + " s" + kRounded);
    // The tangential dashpot acts on the sliding speeds, which it changes at the rate
    // gamma_s (1/m + r^2/I) for one contact; in a packing a grain's spin is damped by all its
    // contacts at once, and with neighbours spinning the other way each contact counts twice:
    // gamma_s (1/m + 2 z r^2/I) with z = 6 contacts (the most a disk has among equal disks). The
    // explicit-damping bound, with the usual factor 2 margin, keeps the spins from chattering at
    // the Coulomb cap (Hard.DensePileComesToRestAtTheCoarsestAcceptedDt checks a pile at this
    // bound settles).
    if (c.friction) {
        const GrainProps gp = grain_props(s, s.grains.diameter * (1 - s.grains.polydispersity));
        const double rate = s.contact.gamma_s * (1 / gp.m + 2 * 6 * gp.r * gp.r / gp.I);
        if (s.dt * rate > 1)
            s.fail(
                "time.dt", fmt(s.dt),
                "too large for the tangential damping contact.gamma_s = " + fmt(s.contact.gamma_s) +
                    " kg/s: explicit damping in a packing needs dt gamma_s (1/m + 12 r^2/I) < 1, "
                    "so dt < " +
                    fmt4(1 / rate) + " s (or lower contact.gamma_s)" + kRounded);
    }
    if (s.inflow.rate > 0 && s.inflow.speed == 0 && s.gravity == 0)
        s.fail("inflow.speed", "0",
               "must be > 0 when gravity.g is 0, or inserted grains never leave the band");
    if (d.inflow_packing > kMaxInflowPacking)
        s.fail("inflow.rate", fmt(s.inflow.rate),
               "faster than the top can take: the insertion band would hold an area fraction of " +
                   fmt4(d.inflow_packing) + " (at most " + fmt(kMaxInflowPacking) +
                   "); lower inflow.rate or raise inflow.speed or inflow.band" + kRounded);
    return c;
}

std::string arch_warning(const scene::Scene& s) {
    const bool friction = s.contact.mu > 0 && s.contact.gamma_s > 0;
    if (!s.clog_detection() || s.clog.restart == scene::ClogRestart::off || !friction ||
        s.contact.tangential != scene::TangentialLaw::viscous)
        return "";
    return "contact.tangential = \"viscous\" cannot hold a static arch (its force vanishes as the "
           "sliding stops, so arches creep and break by themselves): with clog.restart = "
           "\"remove_arch\" the avalanches come out larger than with the spring (2.4 and 2.7 times "
           "the spring's mean at 2.5 d and 3 d in a 24 d silo, docs/GEOMETRY.md, \"Clogging\"); "
           "set "
           "contact.tangential = \"spring\"";
}

std::string dt_warning(const scene::Scene& s) {
    return dt_warning(s, config_of(s));
}

std::string dt_warning(const scene::Scene& s, const Config& c) {
    const Derived d = derive(s, c);
    if (d.steps_per_collision >= kRecommendedStepsPerCollision ||
        d.steps_per_collision < kMinStepsPerCollision)
        return "";
    const double tc = std::min(d.collision_time, d.wall_collision_time);
    return "time.dt = " + fmt(s.dt) + " s gives " + fmt4(d.steps_per_collision) +
           " steps per collision (shortest collision " + fmt4(tc) +
           " s at the largest expected impact speed " + fmt4(d.impact_speed) +
           " m/s), fewer than the recommended " + fmt(kRecommendedStepsPerCollision) +
           ": recommended dt <= " + fmt4(tc / kRecommendedStepsPerCollision) + " s" + kRounded +
           " (docs/ACCURACY.md)";
}

}  // namespace granflow::physics
