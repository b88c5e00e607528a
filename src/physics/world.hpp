// The world: grains, walls, laws, and the time step.
//
// Integration is velocity Verlet (kick-drift-kick) for translation and rotation with a fixed dt:
//   v(t+dt/2) = v(t) + a(t) dt/2;  x(t+dt) = x(t) + v(t+dt/2) dt;
//   a(t+dt) = F(x(t+dt), v*) / m;  v(t+dt) = v(t+dt/2) + a(t+dt) dt/2.
// The damping and friction forces depend on velocity, so a(t+dt) needs v(t+dt), which is not
// known yet. Evaluating them at the half-step velocity v(t+dt/2) (what a naive scheme does) makes
// the dissipative forces lag by dt/2, a first-order error. We evaluate them at the predicted
// velocity v* = v(t+dt/2) + a(t) dt/2, which equals v(t+dt) up to O(dt^2), so the scheme stays
// second order for the dissipative forces as well; it stays explicit and costs one extra array.
//
// With Config::integrator = symplectic_euler (numerics.integrator) the same loops step
// semi-implicit Euler instead, v(t+dt) = v(t) + a(x(t), v(t)) dt, x(t+dt) = x(t) + v(t+dt) dt
// (first order; integrate.hpp): one kick in the drift, the forces at x(t+dt) with v(t+dt), the
// guard alone after them. Same structure, same meetings of the team, same determinism.
//
// The force loop is a template over the normal law, over friction (spin) on/off and over the
// tangential law (viscous, or the Cundall-Strack spring with its contact history), chosen once
// when the world is built; with friction off no torque is computed and spins are not integrated.
//
// Forces are computed in two passes so that every grain sums its contacts in one fixed order
// whatever the number of threads: (1) each listed pair's force is computed once and stored by
// pair (one flat loop, vectorised); (2) each grain sums its pairs in ascending pair order (adding
// those where it is first, subtracting those where it is second), then adds its wall contacts.
// f_ij = -f_ji holds exactly (one computation, two signs).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "physics/geometry.hpp"
#include "physics/grains.hpp"
#include "physics/laws.hpp"
#include "physics/neighbours.hpp"
#include "physics/parallel.hpp"
#include "physics/records.hpp"
#include "scene/scene.hpp"

namespace granflow::physics {

template <class Normal, bool Friction, bool Spring>
struct TeamStep;  // the team of World::advance_impl (world_team.cpp)

struct Laws {
    scene::NormalLaw normal = scene::NormalLaw::hertz;
    double k_n = 0, gamma_n = 0, gamma_s = 0, mu = 0;
    double wall_k = 0, wall_gamma = 0;
    double wall_mu =
        0;  // Coulomb cap of the channel's walls (wall.mu; general walls: WallProps::mu)
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Config {
    Laws laws;
    double gravity = 0;  // m/s^2 along -y
    double dt = 0;
    bool friction = true;      // tangential force and spin; off when mu = 0 or gamma_s = 0
    bool brute_force = false;  // O(N^2) neighbour search, rebuilt every step (test reference)
    double skin = 0;           // Verlet-list skin, m
    int threads = 1;           // OpenMP threads; results are the same bits for any count
    // numerics.precision = "mixed": the pair forces in single precision (16 lanes) and summed per
    // grain in single precision; positions, velocities, wall forces and the integration stay
    // double (pair_kernel.hpp). numerics.fma: the pair
    // formula's fused multiply-adds (pair_math_rel). Both off: the double formula as written.
    bool mixed = false;
    bool fma = false;
    std::vector<Segment> walls;
    // The walls' names, one per segment of `walls` ("left", "right", "floor-left", ...; made where
    // the walls are, in config_of): the contact outputs name a wall by it. World::wall_name.
    std::vector<std::string> wall_names;
    // Per wall, when the scene is not the paper's plain channel (physics/walls.hpp): then the
    // general wall loop runs (capsules, per-wall laws, the crossing guard) and gates are removed
    // at their time. Empty: the channel's original loop with the one [wall] law.
    std::vector<WallProps> wall_props;
    double sink_y = -kInf;  // a grain whose centre is below this has exited (Sources)
    Rect bounds{};  // area the cell grid covers (grains outside are clamped into edge cells)
    // Where a grain may be: outside it (or with a non-finite state) a step throws PhysicsError.
    Rect container{-kInf, -kInf, kInf, kInf};
    // Below this height (the floor; the lowest wall point) a grain has left through the opening:
    // the guard checks its y only, since nothing confines it sideways on its way to the sink (a
    // grain leaving a wide opening fast can pass under the floor beyond the side walls' x).
    double open_below = -kInf;
    double r_max = 0;
    // numerics.integrator: velocity Verlet (above) or symplectic Euler (integrate.hpp).
    scene::Integrator integrator = scene::Integrator::verlet;
    // contact.tangential = "spring": the Cundall-Strack spring with history (laws.hpp), k_t =
    // kt_ratio k_n delta^(p-1) between grains and kt_ratio wall_k at the walls. (Here, after the
    // fields the step reads, so that adding them moved none of those.)
    bool spring = false;
    double kt_ratio = 0;
    // contact.rolling = "sds" (only with the spring): the rolling spring-dashpot-slider of
    // laws.hpp (RollingLaw), between grains and at every wall; its history is kept beside the
    // spring's.
    bool rolling = false;
    RollingLaw roll{};
};

// A run-time failure inside the physics: coincident grains, or, from the guard run on every
// step's output, a non-finite value or a grain outside the container (message: step, grain id,
// its state).
class PhysicsError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// One contact of the current state with the force the last force evaluation gave it
// (World::contact_forces). Conventions of laws.hpp: n points from j (or the wall) to i, and the
// force on i is fn n + ft t with t = (-n_y, n_x); j gets the opposite.
struct ContactForce {
    int i = 0;            // grain index
    int j = -1;           // the other grain's index; -1 for a wall contact
    int wall = -1;        // the wall's index in Config::walls; -1 for a grain pair
    double x = 0, y = 0;  // contact point, m: the middle of the overlap, or the touched wall point
    double nx = 0, ny = 0;  // unit normal
    double overlap = 0;     // m
    double fn = 0, ft = 0;  // N
    double fx = 0, fy = 0;  // N: the force on i, as the force loop adds it
    double ti = 0, tj = 0;  // N m: the torques on i and on j (0 for a wall)
};

// One saved contact history of the spring (World::save_history).
struct HistoryEntry {
    std::uint64_t a, b;  // grain ids (pairs, lower first), or grain id and wall index (walls)
    double xi;           // stored tangential displacement, m
};

class World {
  public:
    explicit World(Config cfg);

    Grains grains;
    double time = 0;
    std::uint64_t steps = 0;

    // One step of dt: the state goes from time to time + dt.
    void step() { advance(1, {}); }
    // Up to n steps; after each one, after() (if given) runs on the calling thread while any
    // other threads wait, and returning false stops there. Returns the steps taken. With
    // config().threads > 1 (and n > 1) the whole call runs in one thread team, with spin barriers
    // between the phases of a step, so that a team is not started several times per step.
    std::uint64_t advance(std::uint64_t n, const std::function<bool()>& after);
    // Forces and torques of the current state (velocities as they are), without moving: used to
    // start a run and by the tests.
    void compute_forces();
    const Config& config() const { return cfg_; }
    const NeighbourList& neighbours() const { return list_; }
    // Lowest grain centre after the last step (the sink skips its scan when nothing is low).
    double min_y() const { return min_y_; }
    // Every contact of the current state, grain pairs (each once, i < j, in a cell-list order)
    // then wall contacts (grain by grain, walls in order), with the forces of the last force
    // evaluation: the pair and wall formulas of the force loop (pair_math, the wall contact) on the
    // positions and the velocities it used (px, py, pw), so that for each grain the contacts'
    // forces and torques add up to fx, fy and tq up to the order of the sums. Grains are found
    // touching by geometry (centres closer than the sum of the radii, as the force loop tests), so
    // the list is right also after the sources added or removed grains since the step; a grain
    // inserted since has no contact, and a contact with a grain removed at the sink since is gone.
    // For outputs only: costs a cell-list search, never called by a step.
    std::vector<ContactForce> contact_forces() const;
    // The name of wall k (Config::wall_names), or "wall<k>" when the Config gives none.
    std::string wall_name(std::size_t k) const;
    // The walls present now (gates disappear at their time), with their props (empty for the
    // paper's channel).
    const std::vector<Segment>& walls() const { return cfg_.walls; }
    const std::vector<WallProps>& wall_props() const { return cfg_.wall_props; }
    // Every wall of the run, as the World was built (removed gates too), in the Config's order:
    // a wall's index here is its index for the whole run. wall_index(k): that index of wall k
    // of walls(); run_wall_present(i) whether wall i is still there.
    const std::vector<Segment>& run_walls() const { return run_walls_; }
    const std::vector<WallProps>& run_wall_props() const { return run_props_; }
    std::size_t wall_index(std::size_t k) const { return wall_ids_[k]; }
    bool run_wall_present(std::size_t i) const { return present_[i] != 0; }
    std::string run_wall_name(std::size_t i) const;
    // The spring's stored tangential displacement (m) of the contact of grains with ids a and b, or
    // of grain id a with wall index b (wall = true); 0 when it has none. For tests and outputs.
    double history(std::uint64_t a, std::uint64_t b, bool wall = false) const;
    // The same for the rolling displacement (Config::rolling), m.
    double rolling_history(std::uint64_t a, std::uint64_t b, bool wall = false) const;
    // How many contacts (pairs and walls) have a stored displacement.
    std::size_t history_count() const {
        std::vector<HistoryEntry> p, w;
        history_entries(p, w);
        return p.size() + w.size();
    }

  private:
    friend struct Checkpoint;
    template <class Normal, bool Friction, bool Spring>
    friend struct TeamStep;
    // Spring: the Cundall-Strack tangential spring (Config::spring; only with Friction).
    template <class Normal, bool Friction, bool Spring = false>
    std::uint64_t advance_impl(std::uint64_t n, const std::function<bool()>& after);
    template <class Normal, bool Friction, bool Spring = false>
    void step_impl();
    template <class Normal, bool Friction, bool Spring = false>
    int forces_impl();  // returns 1 when two touching grains share a centre
    // Pairs [k0, k1) of the list, or with `cross` of the team's cross-pair list (balance()).
    template <class Normal, bool Friction, bool Spring = false>
    int pair_forces(int k0, int k1, bool cross = false);
    template <class Normal, bool Friction, bool Spring = false>
    std::vector<ContactForce> contacts_impl() const;
    void size_pair_arrays(std::size_t extra = 0);
    [[noreturn]] void throw_coincident() const;
    // The pair sums over the stored pair forces: P = double, or float with Config::mixed, summed
    // in P in the same fixed order (so the same bits for any thread count). Mixed sums in float:
    // adding each float to a double accumulator makes GCC convert with cvtss2sd into one
    // register, a false dependency that chains every conversion of the loop; a float sum of
    // a grain's few pair forces adds an error of the order of their own float rounding
    // (docs/ACCURACY.md "Numerics choices"). sums() and gathers() pick P.
    template <bool Friction, class P>
    void sum_serial();
    template <bool Friction, class P>
    void sum_gather(int b, int e, const int* in_pair);
    template <bool Friction>
    void sums() {
        if (cfg_.mixed)
            sum_serial<Friction, float>();
        else
            sum_serial<Friction, double>();
    }
    template <bool Friction>
    void gathers(int b, int e, const int* in_pair) {
        if (cfg_.mixed)
            sum_gather<Friction, float>(b, e, in_pair);
        else
            sum_gather<Friction, double>(b, e, in_pair);
    }
    // The stored pair forces of precision P (pfx_ .. ptj_ or qfx_ .. qtj_).
    template <class P>
    std::array<const P*, 4> pair_out() const {
        if constexpr (std::is_same_v<P, float>)
            return {qfx_.data(), qfy_.data(), qti_.data(), qtj_.data()};
        else
            return {pfx_.data(), pfy_.data(), pti_.data(), ptj_.data()};
    }
    template <bool Friction, bool Spring = false>
    void wall_forces(int b, int e);
    // The general wall loop (Config::wall_props): capsules, each wall's own law, and the crossing
    // guard. Returns the first wall candidate (list index) of grains [b, e) whose centre has
    // crossed its segment's line since the list was built, or -1.
    template <bool Friction, bool Spring = false>
    int general_wall_forces(int b, int e);
    template <bool Friction, bool Spring = false>
    int walls_of(int b, int e) {
        if (general_walls_) return general_wall_forces<Friction, Spring>(b, e);
        wall_forces<Friction, Spring>(b, e);
        return -1;
    }
    // The spring's contact history (Config::spring; laws.hpp). Per listed pair k: hkey_[k], the ids
    // of its grains (lower first), and its stored tangential displacement hxi_[k]; per wall
    // candidate q of the list: wkey_[q] (grain id, wall index) and wxi_[q]. A force evaluation
    // reads hxi_/wxi_ and writes the new values to hxi_next_/wxi_next_ (a team's cross pairs, read
    // through cross_pair_, write theirs after the list's own slots, where nothing reads them), and
    // a step's end swaps the two (commit_history), so every thread reads the last step's values and
    // each value is written once: the bits do not depend on the thread count. At a list build the
    // history is carried over by key (save_history, then remap_history), so it survives the
    // reordering of the grains, their removal at the sink and a gate's removal.
    void save_history();
    // The history of the current contacts by key, sorted (save_history's entries).
    void history_entries(std::vector<HistoryEntry>& pairs, std::vector<HistoryEntry>& walls) const;
    void remap_history();
    void size_history(std::size_t extra);
    void commit_history() {
        hxi_.swap(hxi_next_);
        wxi_.swap(wxi_next_);
        hroll_.swap(hroll_next_);
        wroll_.swap(wroll_next_);
    }
    // The rolling displacements (Config::rolling) of the current contacts by key, sorted, as
    // history_entries gives the tangential ones.
    void rolling_entries(std::vector<HistoryEntry>& pairs, std::vector<HistoryEntry>& walls) const;
    void wall_rolling(int q, int j, bool touch, double fn);
    // Removes the gates due by time t (Config::wall_props[k].remove_at <= t); true if any.
    bool remove_due_walls(double t);
    void finish_step(double ymin, int bad);
    void balance(int nt, const double* busy);
    [[noreturn]] void report_bad_grain() const;
    void ensure_neighbours(double max_disp2);
    void rebuild_neighbours();

    Config cfg_;
    NeighbourList list_;
    // Per listed pair: the force on its first grain, and the torques on both.
    Doubles pfx_, pfy_, pti_, ptj_;  // (line-aligned: the kernel stores whole lines from pair 0)
    // The same in single precision, with Config::mixed (then pfx_ .. ptj_ stay empty).
    std::vector<float, LineAllocator<float>> qfx_, qfy_, qti_, qtj_;
    // The grains' data packed for the pair kernel, when it reads records and the list has more
    // pairs than grains (use_records_, decided at each list build): sized by size_records()
    // while one thread runs, packed after each drift and each list build.
    // With Config::mixed the float records instead (FloatRecords: displacements since the list's
    // build, so packed only while the list matches the grains; after a build all are packed).
    GrainRecords rec_;
    FloatRecords frec_;
    bool use_records_ = false;
    bool records_pay() const {
        return pair_kernel_reads_records() && !grains.x.empty() && list_.pairs() >= grains.size();
    }
    void size_records() {
        if (!pair_kernel_reads_records()) return;
        if (cfg_.mixed)
            frec_.resize(grains.size());
        else
            rec_.resize(grains.size());
    }
    void pack_records(int b, int e) {
        if (!use_records_) return;
        if (!cfg_.mixed)
            rec_.pack(grains, b, e);
        else if (list_.matches(grains))
            frec_.pack(grains, list_.x0(), list_.y0(), b, e);
    }
    double min_y_ = -std::numeric_limits<double>::infinity();
    bool general_walls_ = false;  // Config::wall_props given: general_wall_forces
    double next_gate_ = kInf;     // the earliest removal time of a wall still present
    std::vector<Segment> run_walls_;      // the Config's walls as built (run_walls)
    std::vector<WallProps> run_props_;    // and their props
    std::vector<std::string> run_names_;  // and names (wall_name as built)
    std::vector<std::size_t> wall_ids_;   // per wall present, its index in run_walls_
    std::vector<unsigned char> present_;  // per wall of run_walls_: 1 while it is there
    int crossed_ = -1;            // the wall candidate a crossing was found at in this step
    // A team's split of the grains (World::balance), made for list build split_build_, and its
    // cross pairs: pairs whose first grain belongs to a thread before the second grain's, which
    // the second grain's thread computes again (cross_first_/cross_nbr_[cross_at_[t] ..
    // cross_at_[t+1]), forces stored after the list's own at pfx_[pairs + m]) so that each thread
    // sums only forces it computed; team_in_pair_ is the list's in_pair_ pointing there.
    TeamSplit split_;
    std::vector<int> cross_first_, cross_nbr_, cross_at_, team_in_pair_;
    std::vector<float> cross_drx_, cross_dry_;  // with Config::mixed: the cross pairs' drx_, dry_
    std::uint64_t split_build_ = ~0ULL;
    std::uint64_t (World::*advance_fn_)(std::uint64_t, const std::function<bool()>&) = nullptr;
    int (World::*forces_fn_)() = nullptr;
    // The spring's history (see save_history above); last, so that the members the viscous law's
    // step reads keep their places.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> hkey_, wkey_;
    Doubles hxi_, hxi_next_;  // (line-aligned: the AVX-512 kernel streams them in whole lines)
    std::vector<double> wxi_, wxi_next_;
    // Between save and remap (unsorted), or a checkpoint's (sorted by key) until put on a list.
    std::vector<HistoryEntry> saved_pairs_, saved_walls_;
    bool history_pending_ = false;  // saved_* hold the history (a checkpoint's, or a save's)
    std::vector<int> cross_pair_;   // the list pair each cross pair repeats
    // With Config::rolling: the rolling displacement of each listed pair and wall candidate, on
    // the same keys and slots as hxi_ and wxi_, committed, saved and remapped with them.
    Doubles hroll_, hroll_next_;
    std::vector<double> wroll_, wroll_next_;
    std::vector<HistoryEntry> saved_rpairs_, saved_rwalls_;
};

}  // namespace granflow::physics
