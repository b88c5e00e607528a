// The World's force loop as templates (private to src/physics, included by the world_*.cpp
// files that instantiate it): the pair forces (pass 1, the pair kernel), the per-grain sums
// (pass 2), the two wall loops and the one-thread step. world_team.cpp instantiates them for
// every law (World::advance_impl, World::forces_impl), world_contacts.cpp the contact list.
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "physics/integrate.hpp"
#include "physics/laws.hpp"
#include "physics/pair_kernel.hpp"
#include "physics/walls.hpp"
#include "physics/world.hpp"

namespace granflow::physics {

namespace detail {

// One grain against one wall segment (MODEL.md, F_wall): a linear spring-dashpot along the
// normal n from the touched wall point to the centre, and the tangential law as between grains,
// with the lever arm from the centre to that point. Returns false when they do not touch. Shared
// by the force loop (World::wall_forces) and the contact list (World::contact_forces), so both
// compute the same bits.
struct WallHit {
    double dx, dy;   // from the touched wall point to the centre
    double dist;     // its length
    double nx, ny;   // unit normal, from the wall to the centre
    double fn, ft;   // along n and t = (-ny, nx), on the grain
    double fx, fy;   // the force on the grain
    double dist_ft;  // dist * ft: the grain's torque is -dist_ft
};

// With Spring the tangential law is the Cundall-Strack spring (laws.hpp) of stiffness kt_ratio
// wall.k: Update, the force loop's (*xi_out = spring_update(xi_in)); otherwise the contact list's
// (xi_in is the stored displacement). *xi_out is 0 when they do not touch.
template <bool Friction, bool Spring = false, bool Update = true>
inline bool wall_contact(const Segment& sg, double xj, double yj, double rj, double vx, double vy,
                         double pwj, const Linear& wall, double gs, double mu, WallHit& h,
                         double kt_ratio = 0, double dt = 0, double xi_in = 0,
                         double* xi_out = nullptr) {
    if constexpr (Spring) *xi_out = 0;
    double dx, dy;
    const double d2 = nearest_on_segment(sg, xj, yj, dx, dy);
    if (d2 >= rj * rj) return false;
    const double dist = std::sqrt(d2);
    double nx, ny;
    // A centre (almost) on the wall line has no usable direction to the nearest point
    // (it is rounding residue): push along the segment's left normal, its inner side.
    if (dist > 1e-9 * rj) {
        nx = dx / dist;
        ny = dy / dist;
    } else {
        const double ex = sg.x1 - sg.x0, ey = sg.y1 - sg.y0, l = std::hypot(ex, ey);
        nx = -ey / l;
        ny = ex / l;
    }
    const double fn = wall(rj - dist, vx * nx + vy * ny);
    double fxx = fn * nx, fyy = fn * ny;
    h.ft = 0;
    h.dist_ft = 0;
    if constexpr (Friction) {
        const double tx = -ny, ty = nx;
        // Lever arm: centre to the touched wall point.
        const double vs = vx * tx + vy * ty - dist * pwj;
        double ft;
        if constexpr (Spring) {
            const double kt = kt_ratio * wall.stiffness(rj - dist), cap = mu * fn;
            const double s = Update ? spring_update(xi_in, vs, dt, kt, gs, cap) : xi_in;
            ft = spring_force(s, vs, kt, gs, cap);
            *xi_out = s;
        } else {
            ft = tangential(vs, gs, mu, fn);
        }
        fxx += ft * tx;
        fyy += ft * ty;
        h.ft = ft;
        h.dist_ft = dist * ft;
    }
    h.dx = dx;
    h.dy = dy;
    h.dist = dist;
    h.nx = nx;
    h.ny = ny;
    h.fn = fn;
    h.fx = fxx;
    h.fy = fyy;
    return true;
}

// One grain's contact with wall k of the general geometry (World::general_wall_forces, and the
// contact list for the outputs): a capsule of radius R around its segment, each wall's own
// dashpot and Coulomb cap. h.dist is the lever arm dist - R (the centre to the touched surface
// point), h.dx, h.dy that arm along the normal. False when the grain does not touch it, or when
// the touched point is a polyline vertex counted by the neighbouring segment.
template <bool Friction, bool Spring = false, bool Update = true>
inline bool general_wall_contact(const Segment* walls, const WallProps* props, int k, double xj,
                                 double yj, double rj, double vx, double vy, double pwj,
                                 double kwall, double gs, WallHit& h, double kt_ratio = 0,
                                 double dt = 0, double xi_in = 0, double* xi_out = nullptr) {
    if constexpr (Spring) *xi_out = 0;
    const Segment& sg = walls[k];
    const WallProps& wp = props[k];
    const double ex = sg.x1 - sg.x0, ey = sg.y1 - sg.y0, len2 = ex * ex + ey * ey;
    const double u = len2 > 0 ? ((xj - sg.x0) * ex + (yj - sg.y0) * ey) / len2 : 0.0;
    // A vertex shared by two segments of a polyline is one contact: the later segment's (its
    // start), and only when the grain lies beyond the earlier segment's end too; otherwise
    // the earlier segment's face is the nearest feature (the rule mesh walls use for edges
    // and corners, e.g. LIGGGHTS' mesh contact: one contact per touched point).
    if (u >= 1 && wp.next != 0) return false;
    if (u <= 0 && wp.prev != 0) {
        const Segment& pv = walls[k + wp.prev];
        const double pex = pv.x1 - pv.x0, pey = pv.y1 - pv.y0;
        if ((xj - pv.x0) * pex + (yj - pv.y0) * pey < pex * pex + pey * pey) return false;
    }
    double dx, dy;
    const double d2 = nearest_on_segment(sg, xj, yj, dx, dy);
    const double reach = rj + wp.radius;
    if (d2 >= reach * reach) return false;
    const double dist = std::sqrt(d2);
    double nx, ny;
    if (dist > 1e-9 * rj) {
        nx = dx / dist;
        ny = dy / dist;
    } else if (len2 > 0) {  // on the line: its left normal, the container's side
        const double l = std::sqrt(len2);
        nx = -ey / l;
        ny = ex / l;
    } else {  // at a disk's centre: up
        nx = 0;
        ny = 1;
    }
    const double fn = Linear{kwall, wp.gamma}(reach - dist, vx * nx + vy * ny);
    const double arm = dist - wp.radius;
    double fxx = fn * nx, fyy = fn * ny;
    h.ft = 0;
    h.dist_ft = 0;
    if constexpr (Friction) {
        const double tx = -ny, ty = nx;
        const double vs = vx * tx + vy * ty - arm * pwj;
        double ft;
        if constexpr (Spring) {  // as wall_contact
            const double kt = kt_ratio * kwall, cap = wp.mu * fn;
            const double s = Update ? spring_update(xi_in, vs, dt, kt, gs, cap) : xi_in;
            ft = spring_force(s, vs, kt, gs, cap);
            *xi_out = s;
        } else {
            ft = tangential(vs, gs, wp.mu, fn);
        }
        fxx += ft * tx;
        fyy += ft * ty;
        h.ft = ft;
        h.dist_ft = arm * ft;
    }
    h.dx = arm * nx;
    h.dy = arm * ny;
    h.dist = arm;
    h.nx = nx;
    h.ny = ny;
    h.fn = fn;
    h.fx = fxx;
    h.fy = fyy;
    return true;
}

inline StepArrays step_arrays(Grains& g, const NeighbourList& list) {
    return {g.x.data(),  g.y.data(),     g.vx.data(),    g.vy.data(), g.w.data(),
            g.px.data(), g.py.data(),    g.pw.data(),    g.fx.data(), g.fy.data(),
            g.tq.data(), g.inv_m.data(), g.inv_I.data(), list.x0(),   list.y0()};
}

// The stored displacement of key (a, b) in entries sorted by key, or 0 (world_history.cpp).
double find_history(const std::vector<HistoryEntry>& v, std::uint64_t a, std::uint64_t b);

}  // namespace detail

template <class Normal, bool Friction, bool Spring>
int World::pair_forces(int k0, int k1, bool cross) {
    Grains& g = grains;
    const std::size_t out = cross ? list_.nbr_.size() : 0;
    const std::size_t tout = cfg_.friction ? out : 0;
    const bool mixed = cfg_.mixed;
    // The outputs of the configured precision (the other set is empty).
    auto pa = PairArrays<Normal>::of(
        g, cross ? cross_first_.data() : list_.first_.data(),
        cross ? cross_nbr_.data() : list_.nbr_.data(), mixed ? nullptr : pfx_.data() + out,
        mixed ? nullptr : pfy_.data() + out, mixed ? nullptr : pti_.data() + tout,
        mixed ? nullptr : ptj_.data() + tout, Normal{cfg_.laws.k_n, cfg_.laws.gamma_n},
        cfg_.laws.gamma_s, cfg_.laws.mu, use_records_ && !mixed ? rec_.data() : nullptr);
    if (mixed) {
        pa.qfx = qfx_.data() + out;
        pa.qfy = qfy_.data() + out;
        pa.qti = qti_.data() + tout;
        pa.qtj = qtj_.data() + tout;
        pa.x0 = list_.x0();
        pa.y0 = list_.y0();
        pa.drx = cross ? cross_drx_.data() : list_.drx_.data();
        pa.dry = cross ? cross_dry_.data() : list_.dry_.data();
        pa.frec = use_records_ ? &frec_ : nullptr;
    }
    if constexpr (Spring) {
        // (numerics.fma is refused with the spring by the scene reader: its formula is unfused.)
        SpringHistory h{hxi_.data(), cross ? cross_pair_.data() : nullptr, hxi_next_.data() + out,
                        cfg_.kt_ratio, cfg_.dt};
        if (cfg_.rolling) {
            h.roll = cfg_.roll;
            h.roll_in = hroll_.data();
            h.roll_out = hroll_next_.data() + out;
            return mixed ? pair_kernel_spring<Normal, true, true>(pa, h, k0, k1)
                         : pair_kernel_spring<Normal, true>(pa, h, k0, k1);
        }
        return mixed ? pair_kernel_spring<Normal, false, true>(pa, h, k0, k1)
                     : pair_kernel_spring<Normal>(pa, h, k0, k1);
    }
    if (mixed)
        return cfg_.fma ? pair_kernel<Normal, Friction, true, true>(pa, k0, k1)
                        : pair_kernel<Normal, Friction, true, false>(pa, k0, k1);
    return cfg_.fma ? pair_kernel<Normal, Friction, false, true>(pa, k0, k1)
                    : pair_kernel<Normal, Friction>(pa, k0, k1);
}

// Pass 2 on one thread. A dense list (at least as many pairs as grains) is summed grain by grain
// (sum_gather); a dilute one pair by pair, scattering each pair's force onto both its grains: most
// rows are empty there, and a loop per grain would mispredict on each. Both add each grain's pairs
// in ascending pair order, starting from zero: the same bits.
template <bool Friction, class P>
void World::sum_serial() {
    Grains& g = grains;
    const int n = static_cast<int>(g.size());
    const int np = static_cast<int>(list_.nbr_.size());
    if (np >= n) {
        sum_gather<Friction, P>(0, n, list_.in_pair_.data());
        return;
    }
    double* __restrict fx = g.fx.data();
    double* __restrict fy = g.fy.data();
    double* __restrict tq = g.tq.data();
    const int* __restrict first = list_.first_.data();
    const int* __restrict nbr = list_.nbr_.data();
    const auto po = pair_out<P>();
    const P* __restrict pfx = po[0];
    const P* __restrict pfy = po[1];
    const P* __restrict pti = po[2];
    const P* __restrict ptj = po[3];
    for (int j = 0; j < n; ++j) fx[j] = fy[j] = 0;
    if constexpr (Friction)
        for (int j = 0; j < n; ++j) tq[j] = 0;
    if constexpr (std::is_same_v<P, float>) {
        // The float sums of sum_gather, in the same order: every partial sum is a float held
        // exactly in the double arrays, so each step is one float addition (the same bits).
        auto add = [](double& acc, float v) { acc = static_cast<float>(acc) + v; };
        auto sub = [](double& acc, float v) { acc = static_cast<float>(acc) - v; };
        for (int k = 0; k < np; ++k) {
            const int i = first[k], j = nbr[k];
            add(fx[i], pfx[k]);
            add(fy[i], pfy[k]);
            sub(fx[j], pfx[k]);
            sub(fy[j], pfy[k]);
            if constexpr (Friction) {
                add(tq[i], pti[k]);
                add(tq[j], ptj[k]);
            }
        }
        return;
    }
    for (int k = 0; k < np; ++k) {
        const int i = first[k], j = nbr[k];
        fx[i] += pfx[k];
        fy[i] += pfy[k];
        fx[j] -= pfx[k];
        fy[j] -= pfy[k];
        if constexpr (Friction) {
            tq[i] += pti[k];
            tq[j] += ptj[k];
        }
    }
}

// Pass 2 for grains [b, e): each grain gathers its pairs through the transposed list (those
// where it is second, ascending, then its own row), in ascending pair order. in_pair: the list's
// in_pair_, or the team's copy that points the cross pairs at their second computation.
template <bool Friction, class P>
void World::sum_gather(int b, int e, const int* in_pair_of) {
    Grains& g = grains;
    double* __restrict fx = g.fx.data();
    double* __restrict fy = g.fy.data();
    double* __restrict tq = g.tq.data();
    const int* __restrict row = list_.row_.data();
    const int* __restrict in_row = list_.in_row_.data();
    const int* __restrict in_pair = in_pair_of;
    const auto po = pair_out<P>();
    const P* __restrict pfx = po[0];
    const P* __restrict pfy = po[1];
    const P* __restrict pti = po[2];
    const P* __restrict ptj = po[3];
    for (int j = b; j < e; ++j) {
        P fxj = 0, fyj = 0, tqj = 0;  // in the pair forces' precision (World::sums)
        for (int q = in_row[j]; q < in_row[j + 1]; ++q) {
            const int k = in_pair[q];
            fxj -= pfx[k];
            fyj -= pfy[k];
            if constexpr (Friction) tqj += ptj[k];
        }
        for (int k = row[j]; k < row[j + 1]; ++k) {
            fxj += pfx[k];
            fyj += pfy[k];
            if constexpr (Friction) tqj += pti[k];
        }
        fx[j] = fxj;
        fy[j] = fyj;
        if constexpr (Friction) tq[j] = tqj;
    }
}

template <class Normal, bool Friction, bool Spring>
int World::forces_impl() {
    // Pass 1: every listed pair, one flat loop without branches (non-contacts give exact zeros),
    // so that the compiler can vectorise it; each pair's force on its first grain and the torques
    // on both are stored by pair. Same arithmetic in every lane and in the scalar remainder, so
    // how the pairs are split between threads and lanes does not change any bit.
    size_pair_arrays();
    if constexpr (Spring) size_history(0);
    use_records_ = records_pay();
    if (use_records_) {
        size_records();
        pack_records(0, static_cast<int>(grains.size()));
    }
    const int coincident =
        pair_forces<Normal, Friction, Spring>(0, static_cast<int>(list_.nbr_.size()));
    // Pass 2: each grain sums the forces of its pairs in ascending pair order, then its walls.
    // (A coincident pair is reported after the step's kick, where a team learns of it.)
    sums<Friction>();
    crossed_ = walls_of<Friction, Spring>(0, static_cast<int>(grains.size()));
    return coincident;
}

// The rolling resistance of wall candidate q (grain j; laws.hpp, RollingLaw, R_eff = r_j): its
// torque added to grain j's when it touches (normal force fn), its new rolling displacement
// stored (0 when it does not touch).
inline void World::wall_rolling(int q, int j, bool touch, double fn) {
    Grains& g = grains;
    double out = 0;
    if (touch)
        g.tq[j] +=
            rolling_torque<true>(cfg_.roll, g.r[j], g.pw[j], 0.0, fn, cfg_.dt, wroll_[q], out);
    wroll_next_[q] = out;
}

template <bool Friction, bool Spring>
void World::wall_forces(int b, int e) {
    Grains& g = grains;
    const Linear wall{cfg_.laws.wall_k, cfg_.laws.wall_gamma};
    const double gs = cfg_.laws.gamma_s, mu = cfg_.laws.wall_mu;
    const Segment* walls = cfg_.walls.data();
    const int* wall_row = list_.wall_row_.data();
    const int* wall_seg = list_.wall_.data();
    const int* wall_grain = list_.wall_first_.data();
    // One flat loop over the wall candidates of grains [b, e) (most grains have none, and a loop
    // per grain would branch on each), in grain order: each grain gets its walls in list order.
    for (int q = wall_row[b]; q < wall_row[e]; ++q) {
        const int j = wall_grain[q];
        detail::WallHit h;
        bool touch;
        if constexpr (Spring) {
            touch = detail::wall_contact<Friction, true>(
                walls[wall_seg[q]], g.x[j], g.y[j], g.r[j], g.px[j], g.py[j], g.pw[j], wall, gs, mu,
                h, cfg_.kt_ratio, cfg_.dt, wxi_[q], &wxi_next_[q]);
            if (cfg_.rolling) wall_rolling(q, j, touch, touch ? h.fn : 0.0);
        } else
            touch =
                detail::wall_contact<Friction>(walls[wall_seg[q]], g.x[j], g.y[j], g.r[j], g.px[j],
                                               g.py[j], Friction ? g.pw[j] : 0.0, wall, gs, mu, h);
        if (!touch) continue;
        if constexpr (Friction) g.tq[j] -= h.dist_ft;
        g.fx[j] += h.fx;
        g.fy[j] += h.fy;
    }
}

// The same law as wall_forces, for any wall: a capsule of radius R around its segment (R = 0 a
// line, a zero-length segment a disk), so the overlap is r + R - dist and the normal points from
// the nearest point of the segment (the disk's centre) to the grain's centre; the lever arm is
// dist - R, the grain's centre to the touched surface point; each wall's own dashpot and
// Coulomb cap. A grain whose centre is on the other side of a line segment (R = 0) than at the
// list build, with its projection inside the segment, has crossed it: within one list period a
// centre moves at most skin / 2, so it cannot have gone round the segment's end instead.
template <bool Friction, bool Spring>
int World::general_wall_forces(int b, int e) {
    Grains& g = grains;
    const double k = cfg_.laws.wall_k, gs = cfg_.laws.gamma_s;
    const Segment* walls = cfg_.walls.data();
    const WallProps* props = cfg_.wall_props.data();
    const int* wall_row = list_.wall_row_.data();
    const int* wall_seg = list_.wall_.data();
    const int* wall_grain = list_.wall_first_.data();
    const signed char* side = list_.wall_side_.data();
    int crossed = -1;
    for (int q = wall_row[b]; q < wall_row[e]; ++q) {
        const int j = wall_grain[q];
        const Segment& sg = walls[wall_seg[q]];
        const double xj = g.x[j], yj = g.y[j], rj = g.r[j];
        const double ex = sg.x1 - sg.x0, ey = sg.y1 - sg.y0, len2 = ex * ex + ey * ey;
        const double u = len2 > 0 ? ((xj - sg.x0) * ex + (yj - sg.y0) * ey) / len2 : 0.0;
        if (side[q] != 0 && crossed < 0) {
            const double cross = ex * (yj - sg.y0) - ey * (xj - sg.x0);
            if (u > 0 && u < 1 && (cross >= 0 ? 1 : -1) != side[q]) crossed = q;
        }
        detail::WallHit h;
        bool touch;
        if constexpr (Spring) {
            touch = detail::general_wall_contact<Friction, true>(
                walls, props, wall_seg[q], xj, yj, rj, g.px[j], g.py[j], g.pw[j], k, gs, h,
                cfg_.kt_ratio, cfg_.dt, wxi_[q], &wxi_next_[q]);
            if (cfg_.rolling) wall_rolling(q, j, touch, touch ? h.fn : 0.0);
        } else
            touch = detail::general_wall_contact<Friction>(walls, props, wall_seg[q], xj, yj, rj,
                                                           g.px[j], g.py[j],
                                                           Friction ? g.pw[j] : 0.0, k, gs, h);
        if (!touch) continue;
        if constexpr (Friction) g.tq[j] -= h.dist_ft;
        g.fx[j] += h.fx;
        g.fy[j] += h.fy;
    }
    return crossed;
}

template <class Normal, bool Friction, bool Spring>
void World::step_impl() {
    Grains& g = grains;
    const int n = static_cast<int>(g.size());
    const double dt = cfg_.dt, grav = cfg_.gravity;
    const bool euler = cfg_.integrator == scene::Integrator::symplectic_euler;
    // The neighbour list's displacement check rides on the drift.
    double disp2 = std::numeric_limits<double>::infinity();
    {
        const StepArrays a = detail::step_arrays(g, list_);
        if (list_.matches(g))
            disp2 = drift_any<Friction, true>(a, 0, n, dt, grav, euler);
        else
            drift_any<Friction, false>(a, 0, n, dt, grav, euler);
    }
    ensure_neighbours(disp2);  // may reorder the grains
    const int coincident = forces_impl<Normal, Friction, Spring>();
    if constexpr (Spring) commit_history();
    const KickOut out = kick_any<Friction>(detail::step_arrays(g, list_), 0, n, dt, grav,
                                           cfg_.container, cfg_.open_below, euler);
    if (coincident) throw_coincident();
    finish_step(out.ymin, out.bad | (crossed_ >= 0));
}

}  // namespace granflow::physics
