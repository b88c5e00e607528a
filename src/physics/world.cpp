// The world's state (world.hpp): its construction (the law picked once), the neighbour list's
// upkeep, the walls' removal at their time, the step's end and its guard's report. The force
// loop is in world_impl.hpp, the team in world_team.cpp, the spring's history in
// world_history.cpp, the contact list in world_contacts.cpp.
#include "physics/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <utility>

#include "physics/integrate.hpp"
#include "physics/laws.hpp"

namespace granflow::physics {

World::World(Config cfg) : cfg_(std::move(cfg)) {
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
    // The force loop's instance for the law (the law table's row), friction and the spring.
    const bool f = cfg_.friction, spring = f && cfg_.spring;
    with_normal_law(cfg_.laws.normal, [&](auto law) {
        using N = typename decltype(law)::type;
        if (spring) {
            advance_fn_ = &World::advance_impl<N, true, true>;
            forces_fn_ = &World::forces_impl<N, true, true>;
        } else {
            advance_fn_ = f ? &World::advance_impl<N, true> : &World::advance_impl<N, false>;
            forces_fn_ = f ? &World::forces_impl<N, true> : &World::forces_impl<N, false>;
        }
    });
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

std::string World::run_wall_name(std::size_t i) const {
    return run_names_[i];
}

std::string World::wall_name(std::size_t k) const {
    if (k < cfg_.wall_props.size() && !cfg_.wall_props[k].name.empty())
        return cfg_.wall_props[k].name;
    if (k < cfg_.wall_names.size() && !cfg_.wall_names[k].empty()) return cfg_.wall_names[k];
    return "wall" + std::to_string(k);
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
            if (wkey_[q].second == kGone) {
                wxi_[q] = 0;
                if (q < wroll_.size()) wroll_[q] = 0;
            }
        }
        for (std::vector<HistoryEntry>* saved : {&saved_walls_, &saved_rwalls_}) {
            std::vector<HistoryEntry> kept;  // still sorted: the renumbering keeps the order
            for (HistoryEntry e : *saved)
                if ((e.b = renumber[e.b]) != kGone) kept.push_back(e);
            *saved = std::move(kept);
        }
    }
    return true;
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
          << ") - (" << w.x1 << ", " << w.y1
          << ") m): its centre is on the far side, x = " << g.x[i] << " m, y = " << g.y[i]
          << " m, vx = " << g.vx[i] << " m/s, vy = " << g.vy[i] << " m/s, r = " << g.r[i] << " m";
        throw PhysicsError(m.str());
    }
    for (std::size_t i = 0; i < g.size(); ++i) {
        const bool finite =
            std::isfinite(g.x[i]) && std::isfinite(g.y[i]) && std::isfinite(g.vx[i]) &&
            std::isfinite(g.vy[i]) && std::isfinite(g.w[i]) &&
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
            m << ", fx = " << g.fx[i] << " N, fy = " << g.fy[i] << " N, torque = " << g.tq[i]
              << " N m";
        if (!inside && finite)
            m << " (container: x in [" << c.x0 << ", " << c.x1 << "] above y = " << cfg_.open_below
              << ", y in [" << c.y0 << ", " << c.y1 << "])";
        throw PhysicsError(m.str());
    }
    throw PhysicsError("step " + std::to_string(steps) +
                       ": the step guard fired but no grain is out of bounds");
}

}  // namespace granflow::physics
