#include "physics/world.hpp"

#include <cmath>
#include <sstream>

#include "physics/laws.hpp"

namespace granflow::physics {

World::World(Config cfg) : cfg_(std::move(cfg)) {
    using scene::NormalLaw;
    const bool f = cfg_.friction;
    switch (cfg_.laws.normal) {
        case NormalLaw::hertz:
            step_fn_ = f ? &World::step_impl<HertzB, true> : &World::step_impl<HertzB, false>;
            forces_fn_ = f ? &World::forces_impl<HertzB, true> : &World::forces_impl<HertzB, false>;
            break;
        case NormalLaw::hertz_literal:
            step_fn_ = f ? &World::step_impl<HertzA, true> : &World::step_impl<HertzA, false>;
            forces_fn_ = f ? &World::forces_impl<HertzA, true> : &World::forces_impl<HertzA, false>;
            break;
        case NormalLaw::linear:
            step_fn_ = f ? &World::step_impl<Linear, true> : &World::step_impl<Linear, false>;
            forces_fn_ = f ? &World::forces_impl<Linear, true> : &World::forces_impl<Linear, false>;
            break;
    }
}

void World::compute_forces() {
    Grains& g = grains;
    for (std::size_t i = 0; i < g.size(); ++i) {
        g.px[i] = g.vx[i];
        g.py[i] = g.vy[i];
        g.pw[i] = g.w[i];
    }
    (this->*forces_fn_)();
}

template <class Normal, bool Friction>
void World::forces_impl() {
    Grains& g = grains;
    const std::size_t n = g.size();
    double* __restrict fx = g.fx.data();
    double* __restrict fy = g.fy.data();
    double* __restrict tq = g.tq.data();
    const double* x = g.x.data();
    const double* y = g.y.data();
    const double* px = g.px.data();
    const double* py = g.py.data();
    const double* pw = g.pw.data();
    const double* r = g.r.data();
    for (std::size_t i = 0; i < n; ++i) fx[i] = fy[i] = tq[i] = 0;

    const Normal law{cfg_.laws.k_n, cfg_.laws.gamma_n};
    const double gs = cfg_.laws.gamma_s, mu = cfg_.laws.mu;

    auto pair = [&](int i, int j) {
        const double dx = x[i] - x[j], dy = y[i] - y[j];
        const double rs = r[i] + r[j];
        const double d2 = dx * dx + dy * dy;
        if (d2 >= rs * rs) return;
        if (d2 == 0) {
            std::ostringstream m;
            m << "grains " << g.id[i] << " and " << g.id[j] << " are at the same position ("
              << x[i] << ", " << y[i] << ") m: the contact normal is undefined";
            throw PhysicsError(m.str());
        }
        const double dist = std::sqrt(d2);
        const double nx = dx / dist, ny = dy / dist;
        const double dvx = px[i] - px[j], dvy = py[i] - py[j];
        const double delta = rs - dist;
        const double fn = law(delta, dvx * nx + dvy * ny);
        double fxx = fn * nx, fyy = fn * ny;
        if constexpr (Friction) {
            // The contact point is the middle of the overlap: lever arms a_i = r_i - delta/2 and
            // a_j = r_j - delta/2 add up to the distance of the centres, so the pair's torques
            // cancel its orbital torque and angular momentum is conserved exactly.
            const double ai = r[i] - 0.5 * delta, aj = r[j] - 0.5 * delta;
            const double tx = -ny, ty = nx;
            const double vs = dvx * tx + dvy * ty - (ai * pw[i] + aj * pw[j]);
            const double ft = tangential(vs, gs, mu, fn);
            fxx += ft * tx;
            fyy += ft * ty;
            // Torque of f t applied at -a_i n on i and of -f t at +a_j n on j: -a f on both.
            tq[i] -= ai * ft;
            tq[j] -= aj * ft;
        }
        fx[i] += fxx;
        fy[i] += fyy;
        fx[j] -= fxx;
        fy[j] -= fyy;
    };
    if (cfg_.brute_force) {
        brute_force_pairs(g, pair);
    } else {
        cells_.build(g, cfg_.bounds, 2 * cfg_.r_max);
        cells_.for_each_pair(pair);
    }

    const Linear wall{cfg_.laws.wall_k, cfg_.laws.wall_gamma};
    for (const Segment& s : cfg_.walls) {
        for (std::size_t i = 0; i < n; ++i) {
            double dx, dy;
            const double d2 = nearest_on_segment(s, x[i], y[i], dx, dy);
            if (d2 >= r[i] * r[i]) continue;
            double dist = std::sqrt(d2), nx, ny;
            if (dist > 0) {
                nx = dx / dist;
                ny = dy / dist;
            } else {  // centre exactly on the wall line: push along the segment's left normal
                const double ex = s.x1 - s.x0, ey = s.y1 - s.y0, l = std::hypot(ex, ey);
                nx = -ey / l;
                ny = ex / l;
            }
            const double fn = wall(r[i] - dist, px[i] * nx + py[i] * ny);
            double fxx = fn * nx, fyy = fn * ny;
            if constexpr (Friction) {
                const double tx = -ny, ty = nx;
                // Lever arm: centre to the touched wall point.
                const double vs = px[i] * tx + py[i] * ty - dist * pw[i];
                const double ft = tangential(vs, gs, mu, fn);
                fxx += ft * tx;
                fyy += ft * ty;
                tq[i] -= dist * ft;
            }
            fx[i] += fxx;
            fy[i] += fyy;
        }
    }
}

template <class Normal, bool Friction>
void World::step_impl() {
    Grains& g = grains;
    const std::size_t n = g.size();
    const double dt = cfg_.dt, h = 0.5 * dt, grav = cfg_.gravity;
    for (std::size_t i = 0; i < n; ++i) {
        const double ax = g.fx[i] * g.inv_m[i], ay = g.fy[i] * g.inv_m[i] - grav;
        g.vx[i] += h * ax;
        g.vy[i] += h * ay;
        g.x[i] += dt * g.vx[i];
        g.y[i] += dt * g.vy[i];
        g.px[i] = g.vx[i] + h * ax;  // predicted v(t+dt), see the header
        g.py[i] = g.vy[i] + h * ay;
        if constexpr (Friction) {
            const double al = g.tq[i] * g.inv_I[i];
            g.w[i] += h * al;
            g.pw[i] = g.w[i] + h * al;
        }
    }
    forces_impl<Normal, Friction>();
    for (std::size_t i = 0; i < n; ++i) {
        g.vx[i] += h * g.fx[i] * g.inv_m[i];
        g.vy[i] += h * (g.fy[i] * g.inv_m[i] - grav);
        if constexpr (Friction) g.w[i] += h * g.tq[i] * g.inv_I[i];
    }
    time = static_cast<double>(++steps) * dt;
}

GrainProps grain_props(const scene::Scene& s, double diameter) {
    const double ratio = diameter / s.grains.diameter;
    const double r = diameter / 2;
    if (s.grains.shape == scene::Shape::bead) {
        const double m = s.grains.mass * ratio * ratio * ratio;  // a sphere's mass ~ d^3
        return {r, m, 0.4 * m * r * r};                         // I = (2/5) m r^2
    }
    const double m = s.grains.mass * ratio * ratio;  // a flat disk's mass ~ d^2
    return {r, m, 0.5 * m * r * r};                   // I = (1/2) m r^2
}

namespace {

std::string fmt(double v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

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
    d.impact_speed = std::sqrt(s.inflow.speed * s.inflow.speed + 2 * s.gravity * s.channel.length);
    // The Hertz time shrinks with speed as v^(-1/5): the largest expected speed gives the
    // shortest collision. Without any motion source fall back to the reduced unit sqrt(g d).
    const double v = d.impact_speed > 0 ? d.impact_speed : 1.0;
    d.collision_time = collision_time(p, cfg.laws.k_n, small.m / 2, v);
    d.wall_collision_time = collision_time(1.0, cfg.laws.wall_k, small.m, v);
    d.steps_per_collision = std::min(d.collision_time, d.wall_collision_time) / s.dt;
    if (s.inflow.rate > 0) {
        const double r_mean = s.grains.diameter / 2;
        const double n_band = s.inflow.rate * mean_band_time(s.inflow.band, s.inflow.speed, s.gravity);
        d.inflow_packing = n_band * M_PI * r_mean * r_mean /
                           ((s.channel.width - s.grains.diameter) * s.inflow.band);
    }
    return d;
}

// Fewer steps than this per collision and the collision is not resolved (the restitution error of
// velocity Verlet grows as (dt/t_c)^2 and the overlap overshoots); issue 5 measures the real curve.
constexpr double kMinStepsPerCollision = 10;
// Above this mean area fraction the random insertion in the band blocks most attempts (random
// sequential adsorption of disks jams at 0.547; we stay well below).
constexpr double kMaxInflowPacking = 0.35;

Config configure(const scene::Scene& s) {
    Config c;
    c.laws.normal = s.contact.normal;
    c.laws.k_n = s.contact.k_n;
    c.laws.gamma_n = s.contact.gamma_n;
    c.laws.gamma_s = s.contact.gamma_s;
    c.laws.mu = s.contact.mu;
    c.laws.wall_k = s.wall.k_n;
    c.gravity = s.gravity;
    c.dt = s.dt;
    c.friction = s.contact.mu > 0 && s.contact.gamma_s > 0;
    c.r_max = s.grains.diameter * (1 + s.grains.polydispersity) / 2;

    if (s.wall.damping_from_restitution) {
        try {
            c.laws.wall_gamma = solve_wall_gamma(s.wall.k_n, s.grains.mass, s.wall.restitution_speed,
                                                 s.wall.restitution);
        } catch (const std::invalid_argument&) {
            s.fail("wall.restitution", fmt(s.wall.restitution),
                   "not reachable with a linear dashpot on wall.k_n = " + fmt(s.wall.k_n) + " N/m");
        }
    } else {
        c.laws.wall_gamma = s.wall.gamma;
    }

    const double W = s.channel.width, L = s.channel.length, D = s.channel.opening;
    c.walls.push_back({0, 0, 0, L});
    c.walls.push_back({W, 0, W, L});
    if (D > 0) {
        c.walls.push_back({0, 0, (W - D) / 2, 0});
        c.walls.push_back({(W + D) / 2, 0, W, 0});
    } else {
        c.walls.push_back({0, 0, W, 0});
    }
    const double margin = 2 * c.r_max;
    c.bounds = {0, -s.sink.depth - margin, W, L + margin};

    const Derived d = derive(s, c);
    if (d.steps_per_collision < kMinStepsPerCollision)
        s.fail("time.dt", fmt(s.dt),
               "too large for the contact law: the shortest collision (grain-grain " +
                   fmt(d.collision_time) + " s, grain-wall " + fmt(d.wall_collision_time) +
                   " s at the largest expected impact speed " + fmt(d.impact_speed) +
                   " m/s) needs at least " + fmt(kMinStepsPerCollision) + " steps, so dt <= " +
                   fmt(std::min(d.collision_time, d.wall_collision_time) / kMinStepsPerCollision) + " s");
    // Explicit integration of a dashpot gamma on mass m is stable only for dt gamma / m < 2; keep a
    // factor 2 margin. The wall dashpot acts on the grain's full mass.
    const double m_min = grain_props(s, s.grains.diameter * (1 - s.grains.polydispersity)).m;
    if (s.dt * c.laws.wall_gamma / m_min > 1)
        s.fail("time.dt", fmt(s.dt),
               "too large for the wall damping gamma = " + fmt(c.laws.wall_gamma) +
                   " kg/s: explicit damping needs dt < m / gamma = " + fmt(m_min / c.laws.wall_gamma) + " s");
    if (s.inflow.rate > 0 && s.inflow.speed == 0 && s.gravity == 0)
        s.fail("inflow.speed", "0", "must be > 0 when gravity.g is 0, or inserted grains never leave the band");
    if (d.inflow_packing > kMaxInflowPacking)
        s.fail("inflow.rate", fmt(s.inflow.rate),
               "faster than the top can take: the insertion band would hold an area fraction of " +
                   fmt(d.inflow_packing) + " (at most " + fmt(kMaxInflowPacking) +
                   "); lower inflow.rate or raise inflow.speed or inflow.band");
    return c;
}

}  // namespace granflow::physics
