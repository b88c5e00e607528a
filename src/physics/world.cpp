#include "physics/world.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <utility>

#include "physics/integrate.hpp"
#include "physics/laws.hpp"
#include "physics/pair_kernel.hpp"
#include "physics/parallel.hpp"
#include "physics/walls.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace granflow::physics {

World::World(Config cfg) : cfg_(std::move(cfg)) {
    using scene::NormalLaw;
    list_.set_reference_differences(cfg_.mixed);  // the mixed kernel's per-pair inputs
    general_walls_ = !cfg_.wall_props.empty();
    if (general_walls_) {
        std::vector<double> radii;
        for (const WallProps& p : cfg_.wall_props) {
            radii.push_back(p.radius);
            next_gate_ = std::min(next_gate_, p.remove_at);
        }
        list_.set_wall_radii(std::move(radii));
    }
    run_walls_ = cfg_.walls;
    run_props_ = cfg_.wall_props;
    for (std::size_t k = 0; k < cfg_.walls.size(); ++k) {
        run_names_.push_back(wall_name(k));
        wall_ids_.push_back(k);
    }
    present_.assign(cfg_.walls.size(), 1);
    const bool f = cfg_.friction;
    if (f && cfg_.spring) {
        switch (cfg_.laws.normal) {
            case NormalLaw::hertz:
                advance_fn_ = &World::advance_impl<HertzB, true, true>;
                forces_fn_ = &World::forces_impl<HertzB, true, true>;
                return;
            case NormalLaw::hertz_literal:
                advance_fn_ = &World::advance_impl<HertzA, true, true>;
                forces_fn_ = &World::forces_impl<HertzA, true, true>;
                return;
            case NormalLaw::linear:
                advance_fn_ = &World::advance_impl<Linear, true, true>;
                forces_fn_ = &World::forces_impl<Linear, true, true>;
                return;
        }
    }
    switch (cfg_.laws.normal) {
        case NormalLaw::hertz:
            advance_fn_ =
                f ? &World::advance_impl<HertzB, true> : &World::advance_impl<HertzB, false>;
            forces_fn_ = f ? &World::forces_impl<HertzB, true> : &World::forces_impl<HertzB, false>;
            break;
        case NormalLaw::hertz_literal:
            advance_fn_ =
                f ? &World::advance_impl<HertzA, true> : &World::advance_impl<HertzA, false>;
            forces_fn_ = f ? &World::forces_impl<HertzA, true> : &World::forces_impl<HertzA, false>;
            break;
        case NormalLaw::linear:
            advance_fn_ =
                f ? &World::advance_impl<Linear, true> : &World::advance_impl<Linear, false>;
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
    ensure_neighbours(list_.max_displacement2(grains));
    if ((this->*forces_fn_)()) throw_coincident();
}

void World::ensure_neighbours(double max_disp2) {
    if (cfg_.brute_force || !list_.valid_for(grains, max_disp2)) rebuild_neighbours();
}

void World::rebuild_neighbours() {
    if (cfg_.spring) save_history();
    list_.build(grains, cfg_.bounds, cfg_.r_max, cfg_.brute_force ? 0.0 : cfg_.skin,
                cfg_.brute_force, cfg_.walls);
    if (cfg_.spring) remap_history();
}

// The history of the current list's contacts, by key (the grains' ids, the walls' indices), sorted:
// what remap_history() reads after the next build. Only contacts with a history are kept. When
// the saved entries are still pending (loaded from a checkpoint, not yet put on a list), they are
// the history.
void World::save_history() {
    if (history_pending_) return;
    history_entries(saved_pairs_, saved_walls_);
    history_pending_ = true;
}

void World::history_entries(std::vector<HistoryEntry>& pairs, std::vector<HistoryEntry>& walls) const {
    if (history_pending_) {
        pairs = saved_pairs_;
        walls = saved_walls_;
        return;
    }
    pairs.clear();
    walls.clear();
    for (std::size_t k = 0; k < hkey_.size(); ++k)
        if (hxi_[k] != 0) pairs.push_back({hkey_[k].first, hkey_[k].second, hxi_[k]});
    for (std::size_t q = 0; q < wkey_.size(); ++q)
        if (wxi_[q] != 0) walls.push_back({wkey_[q].first, wkey_[q].second, wxi_[q]});
    auto by_key = [](const HistoryEntry& u, const HistoryEntry& v) {
        return u.a < v.a || (u.a == v.a && u.b < v.b);
    };
    std::sort(pairs.begin(), pairs.end(), by_key);
    std::sort(walls.begin(), walls.end(), by_key);
}

namespace {
double find_history(const std::vector<HistoryEntry>& v, std::uint64_t a, std::uint64_t b) {
    auto it = std::lower_bound(v.begin(), v.end(), std::pair{a, b},
                               [](const HistoryEntry& e, const std::pair<std::uint64_t, std::uint64_t>& k) {
                                   return e.a < k.first || (e.a == k.first && e.b < k.second);
                               });
    return it != v.end() && it->a == a && it->b == b ? it->xi : 0.0;
}
}  // namespace

// The keys of the list just built and the saved history put on them (0 for a new contact).
void World::remap_history() {
    const Grains& g = grains;
    const std::size_t np = list_.nbr_.size(), nw = list_.wall_.size();
    hkey_.resize(np);
    hxi_.assign(np, 0.0);
    for (std::size_t k = 0; k < np; ++k) {
        const std::uint64_t a = g.id[list_.first_[k]], b = g.id[list_.nbr_[k]];
        hkey_[k] = {std::min(a, b), std::max(a, b)};
        if (!saved_pairs_.empty()) hxi_[k] = find_history(saved_pairs_, hkey_[k].first, hkey_[k].second);
    }
    wkey_.resize(nw);
    wxi_.assign(nw, 0.0);
    for (std::size_t q = 0; q < nw; ++q) {
        wkey_[q] = {g.id[list_.wall_first_[q]], static_cast<std::uint64_t>(list_.wall_[q])};
        if (!saved_walls_.empty()) wxi_[q] = find_history(saved_walls_, wkey_[q].first, wkey_[q].second);
    }
    saved_pairs_.clear();
    saved_walls_.clear();
    history_pending_ = false;
    size_history(0);
}

// Room for the new values of the list's pairs and `extra` more (a team's cross pairs) and of its
// wall candidates.
void World::size_history(std::size_t extra) {
    const std::size_t np = list_.nbr_.size() + extra, nw = list_.wall_.size();
    if (hxi_next_.size() < np) hxi_next_.resize(np);
    if (hxi_.size() < np) hxi_.resize(np);
    if (wxi_next_.size() < nw) wxi_next_.resize(nw);
}

double World::history(std::uint64_t a, std::uint64_t b, bool wall) const {
    std::vector<HistoryEntry> pairs, walls;
    history_entries(pairs, walls);
    return wall ? find_history(walls, a, b) : find_history(pairs, std::min(a, b), std::max(a, b));
}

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
    if constexpr (Spring) {
        // The spring's kernel is double only (numerics.precision = "mixed" and numerics.fma are
        // refused with it by the scene reader).
        const SpringHistory h{hxi_.data(), cross ? cross_pair_.data() : nullptr,
                              hxi_next_.data() + out, cfg_.kt_ratio, cfg_.dt};
        return pair_kernel_spring<Normal>(pa, h, k0, k1);
    }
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
        return cfg_.fma ? pair_kernel<Normal, Friction, true, true>(pa, k0, k1)
                        : pair_kernel<Normal, Friction, true, false>(pa, k0, k1);
    }
    return cfg_.fma ? pair_kernel<Normal, Friction, false, true>(pa, k0, k1)
                    : pair_kernel<Normal, Friction>(pa, k0, k1);
}

// Room for the list's pairs and `extra` more (a team's cross pairs); never shrinks, so a team's
// slots outlive the steps a thread takes alone in between.
void World::size_pair_arrays(std::size_t extra) {
    const std::size_t np = list_.nbr_.size() + extra;
    if (cfg_.mixed) {
        if (qfx_.size() >= np) return;
        qfx_.resize(np);
        qfy_.resize(np);
        if (cfg_.friction) {
            qti_.resize(np);
            qtj_.resize(np);
        }
        return;
    }
    if (pfx_.size() >= np) return;
    pfx_.resize(np);
    pfy_.resize(np);
    if (cfg_.friction) {
        pti_.resize(np);
        ptj_.resize(np);
    }
}

void World::throw_coincident() const {
    const Grains& g = grains;
    for (std::size_t k = 0; k < list_.nbr_.size(); ++k) {
        const int i = list_.first_[k], j = list_.nbr_[k];
        if (g.x[i] == g.x[j] && g.y[i] == g.y[j]) {
            std::ostringstream m;
            m << "grains " << g.id[i] << " and " << g.id[j] << " are at the same position ("
              << g.x[i] << ", " << g.y[i] << ") m: the contact normal is undefined";
            throw PhysicsError(m.str());
        }
    }
    throw PhysicsError("two grains share a centre");  // not reached: the kernel saw one
}

// Pass 2 on one thread. A dense list (at least as many pairs as grains) is summed grain by grain
// (sum_gather); a dilute one pair by pair, scattering each pair's force onto both its grains: most
// rows are empty there, and a loop per grain would mispredict on each. Both add each grain's pairs
// in ascending pair order, starting from zero: the same bits (the two layouts' timings on states A
// and B are in bench/RESULTS.md).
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

namespace {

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

}  // namespace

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
        WallHit h;
        bool touch;
        if constexpr (Spring)
            touch = wall_contact<Friction, true>(walls[wall_seg[q]], g.x[j], g.y[j], g.r[j], g.px[j],
                                                 g.py[j], g.pw[j], wall, gs, mu, h, cfg_.kt_ratio,
                                                 cfg_.dt, wxi_[q], &wxi_next_[q]);
        else
            touch = wall_contact<Friction>(walls[wall_seg[q]], g.x[j], g.y[j], g.r[j], g.px[j],
                                           g.py[j], Friction ? g.pw[j] : 0.0, wall, gs, mu, h);
        if (!touch) continue;
        if constexpr (Friction) g.tq[j] -= h.dist_ft;
        g.fx[j] += h.fx;
        g.fy[j] += h.fy;
    }
}

template <class Normal, bool Friction, bool Spring>
std::vector<ContactForce> World::contacts_impl() const {
    const Grains& g = grains;
    std::vector<ContactForce> out;
    // The spring's stored displacements (those of the last committed step), by key.
    std::vector<HistoryEntry> pairs_xi, walls_xi;
    if constexpr (Spring) history_entries(pairs_xi, walls_xi);
    const Normal law{cfg_.laws.k_n, cfg_.laws.gamma_n};
    const double gs = cfg_.laws.gamma_s, mu = cfg_.laws.mu;
    // Pairs: the cell list of measure::contact_pairs (the same bounds and reach, so the same
    // order), each pair with its lower index first, as the neighbour list orders it.
    CellList cells;
    cells.build(g, cfg_.bounds, 2 * cfg_.r_max);
    cells.for_each_pair([&](int a, int b) {
        const int i = std::min(a, b), j = std::max(a, b);
        const double dx = g.x[i] - g.x[j], dy = g.y[i] - g.y[j], rs = g.r[i] + g.r[j];
        if (!(dx * dx + dy * dy < rs * rs)) return;
        const double pwi = Friction ? g.pw[i] : 0.0, pwj = Friction ? g.pw[j] : 0.0;
        bool bad = false;
        PairDetail<double> d;
        PairForce<double> o;
        if constexpr (Spring) {
            const std::uint64_t ida = g.id[i], idb = g.id[j];
            const double xi = find_history(pairs_xi, std::min(ida, idb), std::max(ida, idb));
            double unused = 0;
            o = pair_math_spring<false>(g.x[i], g.y[i], g.r[i], g.px[i], g.py[i], pwi, g.x[j],
                                        g.y[j], g.r[j], g.px[j], g.py[j], pwj, law, gs, mu,
                                        cfg_.kt_ratio, cfg_.dt, xi, unused, bad, d);
        } else {
            o = pair_math<Friction>(g.x[i], g.y[i], g.r[i], g.px[i], g.py[i], pwi, g.x[j], g.y[j],
                                    g.r[j], g.px[j], g.py[j], pwj, law, gs, mu, bad, d);
        }
        ContactForce c;
        c.i = i;
        c.j = j;
        const double ai = g.r[i] - 0.5 * d.delta;  // lever arm to the middle of the overlap
        c.x = g.x[i] - ai * d.nx;
        c.y = g.y[i] - ai * d.ny;
        c.nx = d.nx;
        c.ny = d.ny;
        c.overlap = d.delta;
        c.fn = d.fn;
        c.ft = d.ft;
        c.fx = o.fx;
        c.fy = o.fy;
        if constexpr (Friction) {
            c.ti = o.ti;
            c.tj = o.tj;
        }
        out.push_back(c);
    });
    const Linear wall{cfg_.laws.wall_k, cfg_.laws.wall_gamma};
    const bool general = !cfg_.wall_props.empty();
    for (std::size_t i = 0; i < g.size(); ++i)
        for (std::size_t k = 0; k < cfg_.walls.size(); ++k) {
            WallHit h;
            const double pwi = Friction ? g.pw[i] : 0.0;
            bool touch;
            if constexpr (Spring) {
                const double xi = find_history(walls_xi, g.id[i], k);
                double unused = 0;
                const double ktr = cfg_.kt_ratio;
                touch = general ? general_wall_contact<Friction, true, false>(
                                      cfg_.walls.data(), cfg_.wall_props.data(), static_cast<int>(k),
                                      g.x[i], g.y[i], g.r[i], g.px[i], g.py[i], pwi, cfg_.laws.wall_k,
                                      gs, h, ktr, cfg_.dt, xi, &unused)
                                : wall_contact<Friction, true, false>(
                                      cfg_.walls[k], g.x[i], g.y[i], g.r[i], g.px[i], g.py[i], pwi,
                                      wall, gs, cfg_.laws.wall_mu, h, ktr, cfg_.dt, xi, &unused);
            } else {
                touch = general ? general_wall_contact<Friction>(cfg_.walls.data(), cfg_.wall_props.data(), static_cast<int>(k),
                                                               g.x[i], g.y[i], g.r[i], g.px[i], g.py[i], pwi,
                                                               cfg_.laws.wall_k, gs, h)
                              : wall_contact<Friction>(cfg_.walls[k], g.x[i], g.y[i], g.r[i], g.px[i], g.py[i], pwi, wall,
                                                       gs, cfg_.laws.wall_mu, h);
            }
            if (!touch) continue;
            ContactForce c;
            c.i = static_cast<int>(i);
            c.wall = static_cast<int>(k);
            c.x = g.x[i] - h.dx;
            c.y = g.y[i] - h.dy;
            c.nx = h.nx;
            c.ny = h.ny;
            c.overlap = g.r[i] - h.dist;
            c.fn = h.fn;
            c.ft = h.ft;
            c.fx = h.fx;
            c.fy = h.fy;
            c.ti = -h.dist_ft;
            out.push_back(c);
        }
    return out;
}

std::vector<ContactForce> World::contact_forces() const {
    using scene::NormalLaw;
    const bool f = cfg_.friction;
    if (f && cfg_.spring) switch (cfg_.laws.normal) {
            case NormalLaw::hertz: return contacts_impl<HertzB, true, true>();
            case NormalLaw::hertz_literal: return contacts_impl<HertzA, true, true>();
            case NormalLaw::linear: return contacts_impl<Linear, true, true>();
        }
    switch (cfg_.laws.normal) {
        case NormalLaw::hertz:
            return f ? contacts_impl<HertzB, true>() : contacts_impl<HertzB, false>();
        case NormalLaw::hertz_literal:
            return f ? contacts_impl<HertzA, true>() : contacts_impl<HertzA, false>();
        case NormalLaw::linear:
            return f ? contacts_impl<Linear, true>() : contacts_impl<Linear, false>();
    }
    return {};
}

std::string World::run_wall_name(std::size_t i) const {
    return run_names_[i];
}

std::string World::wall_name(std::size_t k) const {
    if (k < cfg_.wall_props.size() && !cfg_.wall_props[k].name.empty()) return cfg_.wall_props[k].name;
    if (k < cfg_.wall_names.size() && !cfg_.wall_names[k].empty()) return cfg_.wall_names[k];
    return "wall" + std::to_string(k);
}

// One grain's contact with wall k of the general geometry (World::general_wall_forces, and the
// contact list for the outputs): a capsule of radius R around its segment, each wall's own
// dashpot and Coulomb cap. h.dist is the lever arm dist - R (the centre to the touched surface
// point), h.dx, h.dy that arm along the normal. False when the grain does not touch it, or when
// the touched point is a polyline vertex counted by the neighbouring segment.
template <bool Friction, bool Spring = false, bool Update = true>
inline bool general_wall_contact(const Segment* walls, const WallProps* props, int k, double xj, double yj,
                                 double rj, double vx, double vy, double pwj, double kwall, double gs,
                                 WallHit& h, double kt_ratio = 0, double dt = 0, double xi_in = 0,
                                 double* xi_out = nullptr) {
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
        WallHit h;
        bool touch;
        if constexpr (Spring)
            touch = general_wall_contact<Friction, true>(walls, props, wall_seg[q], xj, yj, rj, g.px[j],
                                                         g.py[j], g.pw[j], k, gs, h, cfg_.kt_ratio,
                                                         cfg_.dt, wxi_[q], &wxi_next_[q]);
        else
            touch = general_wall_contact<Friction>(walls, props, wall_seg[q], xj, yj, rj, g.px[j],
                                                   g.py[j], Friction ? g.pw[j] : 0.0, k, gs, h);
        if (!touch) continue;
        if constexpr (Friction) g.tq[j] -= h.dist_ft;
        g.fx[j] += h.fx;
        g.fy[j] += h.fy;
    }
    return crossed;
}

bool World::remove_due_walls(double t) {
    if (!(t >= next_gate_)) return false;
    std::vector<Segment> walls;
    std::vector<WallProps> props;
    std::vector<double> radii;
    std::vector<std::size_t> ids;
    next_gate_ = kInf;
    // The spring's wall history is keyed by wall index: renumbered with the walls that stay, and
    // dropped for those removed (their contacts are gone).
    constexpr std::uint64_t kGone = ~0ULL;
    std::vector<std::uint64_t> renumber(cfg_.walls.size(), kGone);
    for (std::size_t k = 0; k < cfg_.walls.size(); ++k) {
        if (cfg_.wall_props[k].remove_at <= t) {
            present_[wall_ids_[k]] = 0;
            continue;
        }
        renumber[k] = walls.size();
        ids.push_back(wall_ids_[k]);
        walls.push_back(cfg_.walls[k]);
        props.push_back(cfg_.wall_props[k]);
        radii.push_back(cfg_.wall_props[k].radius);
        next_gate_ = std::min(next_gate_, cfg_.wall_props[k].remove_at);
    }
    cfg_.walls = std::move(walls);
    cfg_.wall_props = std::move(props);
    wall_ids_ = std::move(ids);
    list_.set_wall_radii(std::move(radii));
    if (cfg_.spring) {
        for (std::size_t q = 0; q < wkey_.size(); ++q) {
            wkey_[q].second = renumber[wkey_[q].second];
            if (wkey_[q].second == kGone) wxi_[q] = 0;
        }
        std::vector<HistoryEntry> kept;  // still sorted: the renumbering keeps the order
        for (HistoryEntry e : saved_walls_)
            if ((e.b = renumber[e.b]) != kGone) kept.push_back(e);
        saved_walls_ = std::move(kept);
    }
    return true;
}

namespace {

StepArrays step_arrays(Grains& g, const NeighbourList& list) {
    return {g.x.data(),  g.y.data(),     g.vx.data(),    g.vy.data(), g.w.data(),
            g.px.data(), g.py.data(),    g.pw.data(),    g.fx.data(), g.fy.data(),
            g.tq.data(), g.inv_m.data(), g.inv_I.data(), list.x0(),   list.y0()};
}

}  // namespace

template <class Normal, bool Friction, bool Spring>
void World::step_impl() {
    Grains& g = grains;
    const int n = static_cast<int>(g.size());
    const double dt = cfg_.dt, grav = cfg_.gravity;
    const bool euler = cfg_.integrator == scene::Integrator::symplectic_euler;
    // The neighbour list's displacement check rides on the drift.
    double disp2 = std::numeric_limits<double>::infinity();
    {
        const StepArrays a = step_arrays(g, list_);
        if (list_.matches(g))
            disp2 = drift_any<Friction, true>(a, 0, n, dt, grav, euler);
        else
            drift_any<Friction, false>(a, 0, n, dt, grav, euler);
    }
    ensure_neighbours(disp2);  // may reorder the grains
    const int coincident = forces_impl<Normal, Friction, Spring>();
    if constexpr (Spring) commit_history();
    const KickOut out = kick_any<Friction>(step_arrays(g, list_), 0, n, dt, grav, cfg_.container,
                                                 cfg_.open_below, euler);
    if (coincident) throw_coincident();
    finish_step(out.ymin, out.bad | (crossed_ >= 0));
}

void World::finish_step(double ymin, int bad) {
    min_y_ = ymin;
    time = static_cast<double>(++steps) * cfg_.dt;
    if (bad) report_bad_grain();
    // A gate due goes at the end of this step; the changed generation makes every list stale.
    if (time >= next_gate_ && remove_due_walls(time)) ++grains.generation;
}

std::uint64_t World::advance(std::uint64_t n, const std::function<bool()>& after) {
    return (this->*advance_fn_)(n, after);
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Fewest grains for which a team shares a step: below it the barriers of a step cost more than
// the work they share (bench/threads.sh; the readings are in bench/RESULTS.md).
constexpr std::size_t kMinTeam = 1000;
}  // namespace

// A team's split of the grains, remade at each list build: thread t computes the pairs of rows
// [at[t], at[t+1]) and its cross pairs, then sums, walls and kicks the same grains. A grain costs
// its integration and walls (weight 4), its row's pairs computed and summed (6 each) and its other
// pairs summed (3 each): the ratios of the per-phase costs of the pair kernel, the sums and the
// integration (bench/RESULTS.md); the threads' measured speeds scale it (TeamSplit). Then the cross pairs of each thread, in
// ascending pair order (so first grains ascend, as the kernel needs).
void World::balance(int nt, const double* busy) {
    const int n = static_cast<int>(grains.size());
    const int* row = list_.row_.data();
    const int* in_row = list_.in_row_.data();
    const std::vector<int>& in_pair = list_.in_pair_;
    split_.rebalance(n, nt, busy, [&](int i) {
        return 4.0 + 6.0 * (row[i + 1] - row[i]) + 3.0 * (in_row[i + 1] - in_row[i]);
    });
    const int np = static_cast<int>(list_.nbr_.size());
    team_in_pair_.assign(in_pair.begin(), in_pair.end());
    cross_first_.clear();
    cross_nbr_.clear();
    cross_pair_.clear();
    cross_drx_.clear();
    cross_dry_.clear();
    cross_at_.assign(nt + 1, 0);
    std::vector<std::pair<int, int>> cross;  // (pair, its place in in_pair)
    for (int t = 1; t < nt; ++t) {
        cross.clear();
        const int b = split_.at[t], e = split_.at[t + 1], own = row[b];
        for (int j = b; j < e; ++j)
            for (int q = in_row[j]; q < in_row[j + 1]; ++q)
                if (in_pair[q] < own) cross.emplace_back(in_pair[q], q);
        std::sort(cross.begin(), cross.end());
        for (const auto& [k, q] : cross) {
            team_in_pair_[q] = np + static_cast<int>(cross_first_.size());
            cross_first_.push_back(list_.first_[k]);
            cross_nbr_.push_back(list_.nbr_[k]);
            cross_pair_.push_back(k);
            if (cfg_.mixed) {
                cross_drx_.push_back(list_.drx_[k]);
                cross_dry_.push_back(list_.dry_[k]);
            }
        }
        cross_at_[t + 1] = static_cast<int>(cross_first_.size());
    }
    split_build_ = list_.builds();
}

// The steps of a thread team. Per step: (1) all: drift own grains; (2) when the list is stale,
// its rebuild (shared: NeighbourList::begin/search/finish) and a new split; (3) all: pair forces
// of own rows and own cross pairs, then own grains' pair sums (gather), walls and kick, all from
// forces the thread computed itself (no meeting between); (4) thread 0: the step's end (guard,
// time) and after(). A spin barrier separates the phases: three a step. Every grain and pair is
// computed by the same arithmetic whatever thread does it, and the per-thread results (largest
// displacement, lowest centre, flags) are combined by exact max, min and or, so the bits do not
// depend on the number of threads. Exceptions are caught on the thread that raised them and
// rethrown on the caller's after the team has stopped. One hot loop kept whole (about 200 lines):
// the phases and their barriers read in order, and splitting it would pass the team's shared
// state through every call.
template <class Normal, bool Friction, bool Spring>
std::uint64_t World::advance_impl(std::uint64_t n, const std::function<bool()>& after) {
    std::uint64_t done = 0;
    // One step, or one thread: no team (starting one costs more than a step of most systems).
    const int threads = n > 1 ? std::clamp(cfg_.threads, 1, kMaxThreads) : 1;
    if (threads == 1) {
        while (done < n) {
            step_impl<Normal, Friction, Spring>();
            ++done;
            if (after && !after()) break;
        }
        return done;
    }
    struct alignas(64) Part {
        double disp2 = 0, ymin = 0;
        // Seconds this thread spent on its pair forces, sums, walls and kick since the last
        // split. (Its drift and records are left out: they end at their own meeting, and
        // counting them moved the wait there, 8.19 against 8.08 ns on state A, bench/RESULTS.md.)
        double busy = 0;
        int coincident = 0, bad = 0, crossed = -1;
        std::exception_ptr error;  // from this thread's part of a shared list build
    };
    std::array<Part, kMaxThreads> part{};
    SpinBarrier barrier;
    size_records();
    // Flags thread 0 sets for all: each exists twice, by the parity of the loop's round, so that
    // thread 0 writing a round's flag never meets another thread still reading the same flag of
    // an earlier round (two rounds apart there is always a barrier between them). stop[r]: the
    // team stops in round r; solo[r]: round r is stepped by thread 0 alone.
    bool stop[2] = {false, false}, solo[2] = {grains.size() < kMinTeam, false};
    bool first_split = true;
    std::exception_ptr error;
    const double dt = cfg_.dt, grav = cfg_.gravity;
    const bool euler = cfg_.integrator == scene::Integrator::symplectic_euler;
#pragma omp parallel num_threads(threads)
    {
        int t = 0, nt = 1;
#ifdef _OPENMP
        t = omp_get_thread_num();
        nt = omp_get_num_threads();
#endif
#pragma omp single
        barrier.reset(nt);
        // (the single's implied barrier publishes the reset)
        for (unsigned round = 0;; ++round) {
            const int cur = static_cast<int>(round & 1), nxt = cur ^ 1;
            // A small system steps on thread 0 alone (the serial step) while the others wait,
            // asleep after a while, at one barrier: below kMinTeam grains the barriers of a shared
            // step cost more than the work they share. Thread 0 goes on alone until the system
            // has grown past kMinTeam (or the call ends).
            if (solo[cur]) {
                if (t == 0) {
                    try {
                        do {
                            step_impl<Normal, Friction, Spring>();
                            ++done;
                            const bool go_on = !after || after();
                            stop[cur] = !go_on || done >= n;
                        } while (!stop[cur] && grains.size() < kMinTeam);
                        size_records();  // after() may have added or removed grains
                    } catch (...) {
                        error = std::current_exception();
                        stop[cur] = true;
                    }
                    solo[nxt] = grains.size() < kMinTeam;
                }
                barrier.wait();
                if (stop[cur]) break;
                continue;
            }
            // Read before the barrier below, after which thread 0 may rebuild the list: every
            // thread decides on the rebuild from these and the displacements, so all agree.
            const bool check = list_.matches(grains) && !cfg_.brute_force;
            const bool splits_ok = split_build_ == list_.builds() && split_.valid_for(nt);
            {
                // The grains this thread kicked last step (their data is in its cache), unless
                // the set of grains has changed since.
                const bool same = check && splits_ok;
                const auto [b, e] = same ? std::pair{split_.at[t], split_.at[t + 1]}
                                         : line_share(static_cast<int>(grains.size()), t, nt);
                const StepArrays a = step_arrays(grains, list_);
                if (check)
                    part[t].disp2 = drift_any<Friction, true>(a, b, e, dt, grav, euler);
                else
                    drift_any<Friction, false>(a, b, e, dt, grav, euler);
                pack_records(b, e);  // (all packed again below after a list build)
            }
            barrier.wait();
            double disp2 = 0;
            for (int q = 0; q < nt; ++q) disp2 = std::max(disp2, part[q].disp2);
            // As NeighbourList::valid_for, from values no thread changes until the next drift.
            const bool rebuild = !check || !(disp2 <= 0.25 * cfg_.skin * cfg_.skin);
            if (rebuild && !cfg_.brute_force) {
                // The list build, shared (NeighbourList::begin/search/finish): thread 0 bins the
                // grains, all reorder their part of the arrays (Grains::permute_part) and search
                // their part, thread 0 joins the parts.
                // A thread's failure (an allocation) is kept in its part; the later parts skip.
                auto guarded = [&](auto&& f) {
                    try {
                        f();
                    } catch (...) {
                        part[t].error = std::current_exception();
                    }
                };
                auto failed = [&] {
                    for (int q = 0; q < nt; ++q)
                        if (part[q].error) return true;
                    return false;
                };
                if (t == 0)
                    guarded([&] {
                        if constexpr (Spring) save_history();
                        list_.begin(grains, cfg_.bounds, cfg_.r_max, cfg_.skin, cfg_.walls, nt);
                        grains.permute_begin(list_.order());
                    });
                barrier.wait();
                if (!failed()) guarded([&] { grains.permute_part(list_.order(), t, nt); });
                barrier.wait();
                if (t == 0 && !failed()) grains.permute_end();
                barrier.wait();
                if (!failed()) guarded([&] { list_.search(grains, t); });
                barrier.wait();
                if (t == 0 && !failed()) guarded([&] { list_.finish(grains); });
            }
            if (rebuild || !splits_ok) {
                // Thread 0 rebalances while the others wait; most steps skip this and its barrier.
                if (t == 0) {
                    try {
                        for (int q = 0; q < nt; ++q)
                            if (part[q].error) std::rethrow_exception(part[q].error);
                        if (rebuild && cfg_.brute_force) rebuild_neighbours();
                        if constexpr (Spring)
                            if (rebuild && !cfg_.brute_force) remap_history();
                        std::array<double, kMaxThreads> busy{};
                        for (int q = 0; q < nt; ++q) busy[q] = std::exchange(part[q].busy, 0.0);
                        balance(nt, first_split ? nullptr : busy.data());
                        first_split = false;
                        size_pair_arrays(cross_first_.size());
                        if constexpr (Spring) size_history(cross_first_.size());
                        // The drift packed the records if they were in use; a rebuild may have
                        // reordered the grains, and a new list may start using them.
                        const bool had = use_records_;
                        use_records_ = records_pay();
                        if (rebuild || !had) pack_records(0, static_cast<int>(grains.size()));
                    } catch (...) {
                        error = std::current_exception();
                        stop[cur] = true;
                    }
                }
                barrier.wait();
                if (stop[cur]) break;
            }
            {
                const auto t0 = std::chrono::steady_clock::now();
                const int gb = split_.at[t], ge = split_.at[t + 1];
                const int* row = list_.row_.data();
                part[t].coincident =
                    pair_forces<Normal, Friction, Spring>(row[gb], row[ge]) |
                    pair_forces<Normal, Friction, Spring>(cross_at_[t], cross_at_[t + 1], true);
                gathers<Friction>(gb, ge, team_in_pair_.data());
                part[t].crossed = walls_of<Friction, Spring>(gb, ge);
                const KickOut out = kick_any<Friction>(step_arrays(grains, list_), gb, ge, dt, grav,
                                                       cfg_.container, cfg_.open_below, euler);
                part[t].ymin = out.ymin;
                part[t].bad = out.bad;
                part[t].busy += seconds_since(t0);
            }
            barrier.wait();
            int coincident = 0;
            for (int q = 0; q < nt; ++q) coincident |= part[q].coincident;
            if (coincident) {  // reported after the kick, as a step on one thread does
                if (t == 0) {
                    try {
                        throw_coincident();
                    } catch (...) {
                        error = std::current_exception();
                    }
                }
                break;
            }
            if (t == 0) {
                try {
                    double ymin = std::numeric_limits<double>::infinity();
                    int bad = 0;
                    crossed_ = -1;
                    for (int q = 0; q < nt; ++q) {
                        ymin = std::min(ymin, part[q].ymin);
                        bad |= part[q].bad;
                        if (crossed_ < 0) crossed_ = part[q].crossed;
                    }
                    bad |= crossed_ >= 0;
                    if constexpr (Spring) commit_history();
                    finish_step(ymin, bad);
                    ++done;
                    const bool go_on = !after || after();  // after() runs after every step
                    stop[cur] = !go_on || done >= n;
                    solo[nxt] = grains.size() < kMinTeam;
                    size_records();
                } catch (...) {
                    error = std::current_exception();
                    stop[cur] = true;
                }
            }
            barrier.wait();
            if (stop[cur]) break;
        }
    }
    if (error) std::rethrow_exception(error);
    return done;
}

void World::report_bad_grain() const {
    const Grains& g = grains;
    const Rect& c = cfg_.container;
    if (crossed_ >= 0) {
        const int i = list_.wall_first_[crossed_], k = list_.wall_[crossed_];
        const Segment& w = cfg_.walls[k];
        std::ostringstream m;
        m.precision(17);
        m << "step " << steps << " (t = " << time << " s): grain " << g.id[i]
          << " crossed the wall \"" << cfg_.wall_props[k].name << "\" ((" << w.x0 << ", " << w.y0
          << ") - (" << w.x1 << ", " << w.y1 << ") m): its centre is on the far side, x = "
          << g.x[i] << " m, y = " << g.y[i] << " m, vx = " << g.vx[i] << " m/s, vy = " << g.vy[i]
          << " m/s, r = " << g.r[i] << " m";
        throw PhysicsError(m.str());
    }
    for (std::size_t i = 0; i < g.size(); ++i) {
        const bool finite = std::isfinite(g.x[i]) && std::isfinite(g.y[i]) &&
                            std::isfinite(g.vx[i]) && std::isfinite(g.vy[i]) &&
                            std::isfinite(g.w[i]) &&
                            // symplectic Euler's guard also tests the new forces (integrate.hpp)
                            (cfg_.integrator != scene::Integrator::symplectic_euler ||
                             (std::isfinite(g.fx[i]) && std::isfinite(g.fy[i]) && std::isfinite(g.tq[i])));
        const bool inside = guard_inside(g.x[i], g.y[i], c, cfg_.open_below);
        if (finite && inside) continue;
        std::ostringstream m;
        m.precision(17);
        m << "step " << steps << " (t = " << time << " s): grain " << g.id[i]
          << (finite ? " left the container" : " has a non-finite state") << ": x = " << g.x[i]
          << " m, y = " << g.y[i] << " m, vx = " << g.vx[i] << " m/s, vy = " << g.vy[i]
          << " m/s, w = " << g.w[i] << " rad/s, r = " << g.r[i] << " m";
        if (!finite && cfg_.integrator == scene::Integrator::symplectic_euler)
            m << ", fx = " << g.fx[i] << " N, fy = " << g.fy[i] << " N, torque = " << g.tq[i] << " N m";
        if (!inside && finite)
            m << " (container: x in [" << c.x0 << ", " << c.x1 << "] above y = " << cfg_.open_below
              << ", y in [" << c.y0 << ", " << c.y1 << "])";
        throw PhysicsError(m.str());
    }
    throw PhysicsError("step " + std::to_string(steps) +
                       ": the step guard fired but no grain is out of bounds");
}

}  // namespace granflow::physics
