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
    ensure_neighbours();
    (this->*forces_fn_)();
}

void World::ensure_neighbours() {
    if (cfg_.brute_force || !list_.valid_for(grains, list_.max_displacement2(grains)))
        list_.build(grains, cfg_.bounds, cfg_.r_max, cfg_.brute_force ? 0.0 : cfg_.skin, cfg_.brute_force);
}

template <class Normal, bool Friction>
void World::forces_impl() {
    Grains& g = grains;
    const int n = static_cast<int>(g.size());
    double* __restrict fx = g.fx.data();
    double* __restrict fy = g.fy.data();
    double* __restrict tq = g.tq.data();
    const double* x = g.x.data();
    const double* y = g.y.data();
    const double* px = g.px.data();
    const double* py = g.py.data();
    const double* pw = g.pw.data();
    const double* r = g.r.data();
    const int* row = list_.row_.data();
    const int* nbr = list_.nbr_.data();
    const int* in_row = list_.in_row_.data();
    const int* in_pair = list_.in_pair_.data();
    const std::size_t np = list_.nbr_.size();
    pfx_.resize(np);
    pfy_.resize(np);
    if (Friction) ptq_.resize(np);
    double* __restrict pfx = pfx_.data();
    double* __restrict pfy = pfy_.data();
    double* __restrict ptq = ptq_.data();

    const Normal law{cfg_.laws.k_n, cfg_.laws.gamma_n};
    const double gs = cfg_.laws.gamma_s, mu = cfg_.laws.mu;
    int coincident = -1;

    // Pass 1: pairs, row by row.
#pragma omp parallel for schedule(static) num_threads(cfg_.threads) reduction(max : coincident)
    for (int i = 0; i < n; ++i) {
        const double xi = x[i], yi = y[i], ri = r[i], vxi = px[i], vyi = py[i];
        double wi = 0;
        if constexpr (Friction) wi = pw[i];
        double fxi = 0, fyi = 0, tqi = 0;
        for (int k = row[i]; k < row[i + 1]; ++k) {
            const int j = nbr[k];
            const double dx = xi - x[j], dy = yi - y[j];
            const double rs = ri + r[j];
            const double d2 = dx * dx + dy * dy;
            if (d2 >= rs * rs) {
                pfx[k] = 0;
                pfy[k] = 0;
                if constexpr (Friction) ptq[k] = 0;
                continue;
            }
            if (d2 == 0) {
                coincident = std::max(coincident, i);
                pfx[k] = pfy[k] = 0;
                if constexpr (Friction) ptq[k] = 0;
                continue;
            }
            const double dist = std::sqrt(d2), inv = 1 / dist;
            const double nx = dx * inv, ny = dy * inv;
            const double dvx = vxi - px[j], dvy = vyi - py[j];
            const double delta = rs - dist;
            const double fn = law(delta, dvx * nx + dvy * ny);
            double fxx = fn * nx, fyy = fn * ny;
            if constexpr (Friction) {
                // The contact point is the middle of the overlap: lever arms a_i = r_i - delta/2
                // and a_j = r_j - delta/2 add up to the distance of the centres, so the pair's
                // torques cancel its orbital torque and angular momentum is conserved exactly.
                const double ai = ri - 0.5 * delta, aj = r[j] - 0.5 * delta;
                const double tx = -ny, ty = nx;
                const double vs = dvx * tx + dvy * ty - (ai * wi + aj * pw[j]);
                const double ft = tangential(vs, gs, mu, fn);
                fxx += ft * tx;
                fyy += ft * ty;
                // Torque of f t applied at -a_i n on i and of -f t at +a_j n on j: -a f on both.
                tqi -= ai * ft;
                ptq[k] = -aj * ft;
            }
            fxi += fxx;
            fyi += fyy;
            pfx[k] = fxx;
            pfy[k] = fyy;
        }
        fx[i] = fxi;
        fy[i] = fyi;
        if constexpr (Friction) tq[i] = tqi;
    }
    if (coincident >= 0) {
        std::ostringstream m;
        m << "grain " << g.id[coincident] << " and another grain are at the same position ("
          << x[coincident] << ", " << y[coincident] << ") m: the contact normal is undefined";
        throw PhysicsError(m.str());
    }

    // Pass 2: each grain takes the pairs where it is second, then its walls.
    const Linear wall{cfg_.laws.wall_k, cfg_.laws.wall_gamma};
    const Segment* walls = cfg_.walls.data();
    const int nw = static_cast<int>(cfg_.walls.size());
    const double r_max = cfg_.r_max;
#pragma omp parallel for schedule(static) num_threads(cfg_.threads)
    for (int j = 0; j < n; ++j) {
        double fxj = fx[j], fyj = fy[j], tqj = 0;
        if constexpr (Friction) tqj = tq[j];
        for (int e = in_row[j]; e < in_row[j + 1]; ++e) {
            const int k = in_pair[e];
            fxj -= pfx[k];
            fyj -= pfy[k];
            if constexpr (Friction) tqj += ptq[k];
        }
        const double xj = x[j], yj = y[j], rj = r[j];
        for (int s = 0; s < nw; ++s) {
            const Segment& sg = walls[s];
            // Cheap reject: outside the segment's box grown by the largest radius.
            if (xj < std::min(sg.x0, sg.x1) - r_max || xj > std::max(sg.x0, sg.x1) + r_max ||
                yj < std::min(sg.y0, sg.y1) - r_max || yj > std::max(sg.y0, sg.y1) + r_max)
                continue;
            double dx, dy;
            const double d2 = nearest_on_segment(sg, xj, yj, dx, dy);
            if (d2 >= rj * rj) continue;
            const double dist = std::sqrt(d2);
            double nx, ny;
            if (dist > 0) {
                nx = dx / dist;
                ny = dy / dist;
            } else {  // centre exactly on the wall line: push along the segment's left normal
                const double ex = sg.x1 - sg.x0, ey = sg.y1 - sg.y0, l = std::hypot(ex, ey);
                nx = -ey / l;
                ny = ex / l;
            }
            const double fn = wall(rj - dist, px[j] * nx + py[j] * ny);
            double fxx = fn * nx, fyy = fn * ny;
            if constexpr (Friction) {
                const double tx = -ny, ty = nx;
                // Lever arm: centre to the touched wall point.
                const double vs = px[j] * tx + py[j] * ty - dist * pw[j];
                const double ft = tangential(vs, gs, mu, fn);
                fxx += ft * tx;
                fyy += ft * ty;
                tqj -= dist * ft;
            }
            fxj += fxx;
            fyj += fyy;
        }
        fx[j] = fxj;
        fy[j] = fyj;
        if constexpr (Friction) tq[j] = tqj;
    }
}

template <class Normal, bool Friction>
void World::step_impl() {
    Grains& g = grains;
    const int n = static_cast<int>(g.size());
    const double dt = cfg_.dt, h = 0.5 * dt, grav = cfg_.gravity;
#pragma omp parallel for schedule(static) num_threads(cfg_.threads)
    for (int i = 0; i < n; ++i) {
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
    ensure_neighbours();
    forces_impl<Normal, Friction>();
#pragma omp parallel for schedule(static) num_threads(cfg_.threads)
    for (int i = 0; i < n; ++i) {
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
    c.skin = s.neighbours.skin;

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
