// Dynamics checks against analytic results: free fall, conservation laws, a bead on an incline,
// an elastic gas, and the neighbour search against brute force.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "physics/config.hpp"
#include "helpers.hpp"
#include "physics/sources.hpp"

using namespace granflow;

TEST(Dynamics, FreeFallFollowsTheParabola) {
    auto s = test::paper_scene();
    auto w = test::empty_world(s, 4.9);
    auto gp = physics::grain_props(s, s.grains.diameter);
    const double x0 = 0.01, y0 = 0.2, vx0 = 0.3, vy0 = 0.4;
    w.grains.add(0, x0, y0, vx0, vy0, gp.r, gp.m, gp.I, 0);
    w.compute_forces();
    for (int k = 0; k < 200000; ++k) w.step();
    const double t = w.time;
    // Velocity Verlet is exact for a constant force; what is left is rounding, about steps * eps *
    // |y| = 2e5 * 1e-16 * 1 m, so 1e-9 m is a bound with a wide margin.
    EXPECT_NEAR(w.grains.x[0], x0 + vx0 * t, 1e-9);
    EXPECT_NEAR(w.grains.y[0], y0 + vy0 * t - 0.5 * 4.9 * t * t, 1e-9);
    EXPECT_NEAR(w.grains.vy[0], vy0 - 4.9 * t, 1e-9);
}

TEST(Dynamics, PairForcesAreEqualAndOpposite) {
    auto s = test::paper_scene();
    auto w = test::empty_world(s);
    auto gp = physics::grain_props(s, s.grains.diameter);
    w.grains.add(0, 0.0, 0.0, 0.1, -0.05, gp.r, gp.m, gp.I, 0);
    w.grains.add(1, 0.0017, 0.0009, -0.2, 0.03, gp.r, gp.m, gp.I, 0);
    w.grains.w[0] = 30;
    w.grains.w[1] = -12;
    w.compute_forces();
    const auto& g = w.grains;
    EXPECT_NE(g.fx[0], 0);
    EXPECT_NE(g.tq[0], 0);
    EXPECT_EQ(g.fx[0], -g.fx[1]);  // exactly: the same numbers added with opposite signs
    EXPECT_EQ(g.fy[0], -g.fy[1]);
    // Swapping the grains' order gives the same force on the same grain (to rounding: the pair's
    // normal is computed from the other side).
    auto w2 = test::empty_world(s);
    w2.grains.add(1, 0.0017, 0.0009, -0.2, 0.03, gp.r, gp.m, gp.I, 0);
    w2.grains.add(0, 0.0, 0.0, 0.1, -0.05, gp.r, gp.m, gp.I, 0);
    w2.grains.w[1] = 30;
    w2.grains.w[0] = -12;
    w2.compute_forces();
    EXPECT_NEAR(w2.grains.fx[1], g.fx[0], 1e-12 * std::abs(g.fx[0]));
    EXPECT_NEAR(w2.grains.tq[1], g.tq[0], 1e-12 * std::abs(g.tq[0]));
}

TEST(Dynamics, MomentumAndAngularMomentumBalance) {
    // A frictional, damped cluster without walls or gravity: contact forces are internal, so
    // linear and angular momentum (orbital plus spin) are conserved; energy is lost.
    auto s = test::paper_scene();
    auto w = test::empty_world(s, 0, false);
    physics::Rng rng(7);
    for (int i = 0; i < 40; ++i) {
        const double d = s.grains.diameter * rng.uniform(0.8, 1.2);
        auto gp = physics::grain_props(s, d);
        w.grains.add(i, 0.01 + 0.0021 * (i % 8), 0.01 + 0.0021 * (i / 8), rng.uniform(-0.5, 0.5),
                     rng.uniform(-0.5, 0.5), gp.r, gp.m, gp.I, 0);
        w.grains.w.back() = rng.uniform(-100, 100);
    }
    auto momenta = [&](double& px, double& py, double& L) {
        const auto& g = w.grains;
        px = py = L = 0;
        for (std::size_t i = 0; i < g.size(); ++i) {
            px += g.m[i] * g.vx[i];
            py += g.m[i] * g.vy[i];
            L += g.m[i] * (g.x[i] * g.vy[i] - g.y[i] * g.vx[i]) + g.w[i] / g.inv_I[i];
        }
    };
    double px0, py0, L0;
    momenta(px0, py0, L0);
    w.compute_forces();
    for (int k = 0; k < 20000; ++k) w.step();
    double px, py, L;
    momenta(px, py, L);
    // Scale: total |p| ~ 40 * 1e-6 kg * 0.5 m/s = 2e-5; rounding over 2e4 steps of ~100 contacts
    // leaves ~1e-12 relative; 1e-9 of the scale is a wide but meaningful bound (a missing
    // lever-arm correction would break L by ~1e-3 of its value).
    const double pscale = 40 * 1e-6 * 0.5, Lscale = std::abs(L0) + 1e-12;
    EXPECT_NEAR(px, px0, 1e-9 * pscale);
    EXPECT_NEAR(py, py0, 1e-9 * pscale);
    EXPECT_NEAR(L, L0, 1e-8 * Lscale);
}

namespace {
// A bead resting on a long incline of angle theta (a wall segment), gravity -y; returns the
// acceleration along the slope and the spin's angular acceleration, from t = 0.05 s to 0.25 s.
void incline(const std::string& shape, double theta_deg, double mu, double& a, double& alpha) {
    auto s =
        test::paper_scene({"contact.mu=" + std::to_string(mu), "grains.shape=\"" + shape + "\""});
    physics::Config c = physics::configure(s);
    const double th = theta_deg * M_PI / 180, L = 1.0;
    c.walls = {{0, 0, L * std::cos(th), -L * std::sin(th)}};
    c.container = {-physics::kInf, -physics::kInf, physics::kInf, physics::kInf};
    c.brute_force = true;
    physics::World w(c);
    auto gp = physics::grain_props(s, s.grains.diameter);
    // Start at the static overlap of the normal load, k delta = m g cos(theta), on the surface.
    const double delta = gp.m * s.gravity * std::cos(th) / s.wall.k_n, h = gp.r - delta;
    const double nx = std::sin(th), ny = std::cos(th);  // outward normal of the slope
    const double x0 = 0.01 * std::cos(th) + h * nx, y0 = -0.01 * std::sin(th) + h * ny;
    w.grains.add(0, x0, y0, 0, 0, gp.r, gp.m, gp.I, 0);
    w.compute_forces();
    auto along = [&] {
        return (w.grains.x[0] - x0) * std::cos(th) - (w.grains.y[0] - y0) * std::sin(th);
    };
    while (w.time < 0.05) w.step();
    const double t1 = w.time, s1 = along(), w1 = w.grains.w[0];
    const double v1 = w.grains.vx[0] * std::cos(th) - w.grains.vy[0] * std::sin(th);
    while (w.time < 0.25) w.step();
    const double T = w.time - t1;
    a = 2 * (along() - s1 - v1 * T) / (T * T);
    alpha = (w.grains.w[0] - w1) / T;
}
}  // namespace

TEST(Dynamics, BeadOnInclineRollsOrSlidesAsCoulombPredicts) {
    const double g = 4.9;
    // Rolling without slip needs friction (2/7) m g sin(theta) for a bead, available while
    // tan(theta) < (7/2) mu. The viscous law then settles to a constant slip speed with exactly
    // that friction, so the centre accelerates at (5/7) g sin(theta) (textbook rolling).
    double a, alpha;
    incline("bead", 20, 0.4, a, alpha);
    const double th = 20 * M_PI / 180;
    // Tolerance: the wall spring's small normal oscillation and the slip transient (~m / gamma_s,
    // 1e-3 s) perturb the fitted acceleration by well under 0.5%.
    EXPECT_NEAR(a, 5.0 / 7.0 * g * std::sin(th), 0.005 * g);
    // Flat disk: I = (1/2) m r^2 rolls at (2/3) g sin(theta), needing tan(theta) < 3 mu.
    incline("disk", 20, 0.4, a, alpha);
    EXPECT_NEAR(a, 2.0 / 3.0 * g * std::sin(th), 0.005 * g);
    // Beyond tan(theta) = (7/2) mu the bead slides: a = g (sin - mu cos), and the Coulomb force
    // mu m g cos(theta) spins it up at alpha = mu m g cos(theta) r / I.
    const double mu = 0.1, th2 = 40 * M_PI / 180;
    incline("bead", 40, mu, a, alpha);
    EXPECT_NEAR(a, g * (std::sin(th2) - mu * std::cos(th2)), 0.005 * g);
    const double r = 0.001, alpha_ref = mu * g * std::cos(th2) * r / (0.4 * r * r);
    // alpha's sign: rolling down the slope to +x turns the bead clockwise (negative w).
    EXPECT_NEAR(-alpha, alpha_ref, 0.01 * alpha_ref);
}

namespace {
// The worst relative energy error of the elastic gas below over 1e5 steps, with the given
// numerics choice (Config::mixed, Config::fma).
double elastic_gas_energy_error(bool mixed, bool fma);
}  // namespace

TEST(Dynamics, ElasticFrictionlessGasConservesEnergy) {
    const double worst = elastic_gas_energy_error(false, false);
    // Velocity Verlet is symplectic: with conservative forces its energy error stays bounded,
    // oscillating at O((dt/t_c)^2) of the energy held in contacts, rather than drifting. Here
    // t_c / dt >= 60 (shortest collision, 2 m/s relative), so (1/60)^2 ~ 3e-4 of the ~10% of the
    // energy in contacts at any time gives ~3e-5; the Hertz force's infinite stiffness at
    // delta -> 0 adds a small error at each contact onset. Measured: 5e-6. A bound of 1e-4 over 1e5
    // steps catches any drift (a damping left on, a sign error, the predictor mis-applied) by a
    // wide margin.
    EXPECT_LT(worst, 1e-4);
    RecordProperty("worst_relative_energy_error", std::to_string(worst));
}

// The same gas under each numerics choice (docs/ACCURACY.md "Numerics choices"). fma changes the
// rounding of each force by ~1e-16 relative: the Verlet bound above holds unchanged. Mixed
// rounds each pair force to float: a non-conservative error of relative ~1e-7 of each force (the
// overlap's absolute error ~6e-8 d against overlaps of ~1e-3 d make it up to ~6e-5 of the force
// near the contact's ends, where the force is small), whose work over a contact is a random sum
// that does not grow systematically; the positions and velocities, where the steps accumulate, stay
// double. The same 1e-4 bound, over 1e5 steps, then also says that single precision adds no drift
// beyond the integrator's own error.
TEST(Dynamics, ElasticGasConservesEnergyUnderEachNumericsChoice) {
    for (auto [mixed, fma] : {std::pair{false, true}, std::pair{true, false}, std::pair{true, true}}) {
        const double worst = elastic_gas_energy_error(mixed, fma);
        const std::string name = std::string(mixed ? "mixed" : "double") + (fma ? "+fma" : "");
        EXPECT_LT(worst, 1e-4) << name;
        RecordProperty("worst_relative_energy_error_" + name, std::to_string(worst));
        std::printf("elastic gas, %s: worst relative energy error %.3g over 1e5 steps\n",
                    name.c_str(), worst);
    }
}

namespace {
double elastic_gas_energy_error(bool mixed, bool fma) {
    // Undamped Hertz grains in a closed box with undamped walls, no gravity, no friction.
    auto s = scene::parse_scene(
        test::paper_text(), "gas.toml",
        {"contact.gamma_n=0", "contact.gamma_s=0", "contact.mu=0", "wall.gamma=0",
         "channel.opening=0", "time.dt=1e-6", "channel.length=0.048"});
    physics::Config c = physics::configure(s);
    c.gravity = 0;
    c.mixed = mixed;
    c.fma = fma;
    // Close the box with a lid.
    c.walls.push_back({0, s.channel.length, s.channel.width, s.channel.length});
    physics::World w(c);
    physics::Rng rng(3);
    auto gp = physics::grain_props(s, s.grains.diameter);
    for (int i = 0; i < 200; ++i)
        w.grains.add(i, 0.002 + 0.0029 * (i % 15), 0.002 + 0.0029 * (i / 15), rng.uniform(-1, 1),
                     rng.uniform(-1, 1), gp.r, gp.m, gp.I, 0);
    EXPECT_FALSE(c.friction);
    // Total mechanical energy: kinetic plus the elastic energy stored in overlaps, the integral of
    // the law: k delta^(5/2) / (5/2) for Hertz pairs and k delta^2 / 2 for the linear walls.
    auto energy = [&] {
        const auto& g = w.grains;
        double e = 0;
        for (std::size_t i = 0; i < g.size(); ++i) {
            e += 0.5 * g.m[i] * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i]);
            for (std::size_t j = i + 1; j < g.size(); ++j) {
                const double dl = g.r[i] + g.r[j] - std::hypot(g.x[i] - g.x[j], g.y[i] - g.y[j]);
                if (dl > 0) e += s.contact.k_n * std::pow(dl, 2.5) / 2.5;
            }
            for (const auto& seg : c.walls) {
                double dx, dy;
                const double dl =
                    g.r[i] - std::sqrt(physics::nearest_on_segment(seg, g.x[i], g.y[i], dx, dy));
                if (dl > 0) e += 0.5 * s.wall.k_n * dl * dl;
            }
        }
        return e;
    };
    w.compute_forces();
    const double e0 = energy();
    double worst = 0;
    for (int block = 0; block < 20; ++block) {
        for (int k = 0; k < 5000; ++k) w.step();
        worst = std::max(worst, std::abs(energy() - e0) / e0);
    }
    return worst;
}
}  // namespace

TEST(Dynamics, CellListGivesTheBruteForceForces) {
    for (double poly : {0.0, 0.3}) {
        auto s = test::paper_scene({"grains.polydispersity=" + std::to_string(poly)});
        physics::Config c = physics::configure(s);
        physics::Rng rng(11);
        physics::World cell(c);
        for (int i = 0; i < 600; ++i) {
            const double d = s.grains.diameter * rng.uniform(1 - poly, 1 + poly);
            auto gp = physics::grain_props(s, d);
            // A dense random packing (overlaps allowed) over the channel's width, some grains
            // below the grid (under the sink) to exercise the clamping into edge cells.
            cell.grains.add(i, rng.uniform(0, s.channel.width), rng.uniform(-0.01, 0.03),
                            rng.uniform(-1, 1), rng.uniform(-1, 1), gp.r, gp.m, gp.I, 0);
            cell.grains.w.back() = rng.uniform(-50, 50);
        }
        // Two touching grains far above the grid: both clamped into the same top cell.
        auto gp = physics::grain_props(s, s.grains.diameter);
        cell.grains.add(900, 0.02, 5.0, 0, 0, gp.r, gp.m, gp.I, 0);
        cell.grains.add(901, 0.0215, 5.0, 0, 0, gp.r, gp.m, gp.I, 0);
        physics::Config cb = c;
        cb.brute_force = true;
        physics::World brute(cb);
        brute.grains = cell.grains;
        cell.compute_forces();
        brute.compute_forces();
        double fmax = 0;
        for (double f : brute.grains.fx) fmax = std::max(fmax, std::abs(f));
        ASSERT_GT(fmax, 0);
        // The cell-list world sorts its grains by cell: match grains by id.
        std::map<std::uint64_t, std::size_t> at;
        for (std::size_t i = 0; i < cell.grains.size(); ++i) at[cell.grains.id[i]] = i;
        ASSERT_EQ(at.size(), brute.grains.size());
        int touching = 0;
        for (std::size_t b = 0; b < brute.grains.size(); ++b) {
            const std::size_t i = at.at(brute.grains.id[b]);
            // Same contacts summed in another order: equal to rounding, ~1e-15 of the largest force
            // times the few contacts per grain.
            EXPECT_NEAR(cell.grains.fx[i], brute.grains.fx[b], 1e-12 * fmax) << b;
            EXPECT_NEAR(cell.grains.fy[i], brute.grains.fy[b], 1e-12 * fmax) << b;
            EXPECT_NEAR(cell.grains.tq[i], brute.grains.tq[b], 1e-12 * fmax * s.grains.diameter)
                << b;
            touching += brute.grains.fx[b] != 0;
        }
        EXPECT_GT(touching, 300);
        EXPECT_NE(cell.grains.fx[at.at(901)], 0);  // the pair outside the grid found
    }
}

namespace {
// A falling, colliding polydisperse pile in the channel: lattice fill released under gravity with
// random initial velocities, stepped n times with the given neighbour mode and thread count.
physics::World pile(bool brute, int threads, int steps, double skin_d = 0.1, int count = 600,
                    bool mixed = false, bool fma = false) {
    auto s = test::paper_scene({"fill.kind=lattice", "fill.count=" + std::to_string(count),
                                "grains.polydispersity=0.2",
                                "neighbours.skin={reduced=" + std::to_string(skin_d) + "}"});
    physics::Config c = physics::configure(s);
    c.brute_force = brute;
    c.threads = threads;
    c.mixed = mixed;
    c.fma = fma;
    physics::World w(c);
    physics::Sources src(s, w);
    physics::Rng rng(5);
    for (std::size_t i = 0; i < w.grains.size(); ++i) {
        w.grains.vx[i] = rng.uniform(-0.5, 0.5);
        w.grains.vy[i] = rng.uniform(-0.5, 0.5);
    }
    w.compute_forces();
    w.advance(static_cast<std::uint64_t>(steps), {});
    return w;
}
std::map<std::uint64_t, std::array<double, 3>> by_id(const physics::World& w) {
    std::map<std::uint64_t, std::array<double, 3>> m;
    for (std::size_t i = 0; i < w.grains.size(); ++i)
        m[w.grains.id[i]] = {w.grains.x[i], w.grains.y[i], w.grains.w[i]};
    return m;
}
}  // namespace

TEST(Dynamics, VerletListFollowsBruteForceOverManySteps) {
    // 3000 steps at 0.5 m/s move grains ~1.5e-3 m = 0.75 d, so the list is rebuilt many times.
    // The two runs sum forces in different orders, so they part by rounding (1e-16) amplified by
    // the collisions' sensitivity; over this short window that stays below 1e-9 m (measured: see
    // the test's worst_position_difference_m property), while a missed contact (a stale list) would
    // shift a grain by ~1e-6 m or more.
    const auto a = by_id(pile(true, 1, 3000)), b = by_id(pile(false, 1, 3000, 0.05));
    ASSERT_EQ(a.size(), b.size());
    double worst = 0;
    for (const auto& [id, p] : a)
        worst = std::max({worst, std::abs(p[0] - b.at(id)[0]), std::abs(p[1] - b.at(id)[1])});
    EXPECT_LT(worst, 1e-9);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", worst);
    RecordProperty("worst_position_difference_m", buf);
}

TEST(Dynamics, BitIdenticalForAnyThreadCount) {
    // 1500 grains, above World's kMinTeam = 1000: the team shares every step (its own rows, the
    // cross pairs recomputed by the later thread, the gathered sums), in a pile whose random
    // velocities make contacts across the split.
    const auto one = pile(false, 1, 2000, 0.1, 1500);
    for (int t : {2, 3}) {
        const auto many = pile(false, t, 2000, 0.1, 1500);
        ASSERT_EQ(one.grains.size(), many.grains.size());
        // Same grain order (the sort does not depend on threads) and the same bits.
        EXPECT_EQ(one.grains.id, many.grains.id);
        EXPECT_EQ(one.grains.x, many.grains.x) << t << " threads";
        EXPECT_EQ(one.grains.vy, many.grains.vy) << t << " threads";
        EXPECT_EQ(one.grains.w, many.grains.w) << t << " threads";
    }
}

namespace {
// The paper's 24 d channel filled with 900 grains, with inflow and the sink (so the set of grains
// changes: insertions, removals, list rebuilds), run for `steps` steps in one advance() call
// with the given thread count; the sources run in its after-step hook, as in granflow run.
struct Flow {
    std::vector<std::uint64_t> id;
    physics::Doubles x, vy, w;
    std::uint64_t steps = 0, inserted = 0;
};
Flow flow(int threads, std::uint64_t steps, int fill, const char* precision = "double") {
    auto s = test::paper_scene({"fill.kind=lattice", "fill.count=" + std::to_string(fill),
                                "grains.polydispersity=0.1", "inflow.rate=2000", "inflow.speed=0.4",
                                std::string("numerics.precision=") + precision});
    physics::Config c = physics::configure(s);
    c.threads = threads;
    physics::World w(c);
    physics::Sources src(s, w);
    w.compute_forces();
    Flow f;
    f.steps = w.advance(steps, [&] {
        src.after_step(w);
        return true;
    });
    f.id = w.grains.id;
    f.x = w.grains.x;
    f.vy = w.grains.vy;
    f.w = w.grains.w;
    f.inserted = src.inserted();
    return f;
}
}  // namespace

TEST(Dynamics, ThreadTeamGivesTheSameBitsWithInflow) {
    // 0.02 s: the lattice falls and collides while grains come in (about 40 at 2000/s), so the
    // team's splits are remade many times on a changing set of grains. 1300 grains: the team
    // shares every step; 980: the first steps run on one thread (below World's kMinTeam = 1000),
    // the later ones shared, once the inflow has passed 1000.
    for (int fill : {1300, 980}) {
        const std::uint64_t n = 28000;
        const Flow one = flow(1, n, fill);
        ASSERT_EQ(one.steps, n);
        ASSERT_GT(one.inserted, 30u);  // the set of grains changed
        if (fill < 1000) {
            ASSERT_GT(one.id.size(), 1000u);
        }
        // Three threads on this 2-core machine are oversubscribed (slow, but the same bits): once.
        for (int t : fill < 1000 ? std::vector<int>{2} : std::vector<int>{2, 3}) {
            const Flow many = flow(t, n, fill);
            EXPECT_EQ(many.steps, n);
            EXPECT_EQ(one.inserted, many.inserted) << t << " threads";
            EXPECT_EQ(one.id, many.id) << t << " threads";
            EXPECT_EQ(one.x, many.x) << t << " threads";
            EXPECT_EQ(one.vy, many.vy) << t << " threads";
            EXPECT_EQ(one.w, many.w) << t << " threads";
        }
    }
}

// The mixed choice's dilute sums: a thread alone sums a list with fewer pairs than grains pair
// by pair (World::sum_serial), a team grain by grain (sum_gather); in float both must add in the
// same order with the same roundings. The falling lattice of ThreadTeamGivesTheSameBitsWithInflow
// is dilute at first.
TEST(Dynamics, ThreadTeamGivesTheSameBitsWithInflowMixed) {
    const std::uint64_t n = 28000;
    const Flow one = flow(1, n, 1300, "mixed");
    const Flow many = flow(2, n, 1300, "mixed");
    ASSERT_EQ(one.steps, n);
    EXPECT_EQ(one.inserted, many.inserted);
    EXPECT_EQ(one.id, many.id);
    EXPECT_EQ(one.x, many.x);
    EXPECT_EQ(one.vy, many.vy);
    EXPECT_EQ(one.w, many.w);
    EXPECT_NE(one.vy, flow(1, n, 1300).vy);  // the choice in effect
}

// Each numerics choice keeps the rule: the same bits for 1, 2 and 3 threads on the colliding
// pile of BitIdenticalForAnyThreadCount (the team's cross pairs, sixteen-lane blocks starting
// inside a thread's range, the float pair arrays), and each choice changes the bits.
TEST(Dynamics, BitIdenticalForAnyThreadCountUnderEachNumericsChoice) {
    const auto plain = pile(false, 1, 2000, 0.1, 1500);
    for (auto [mixed, fma] : {std::pair{false, true}, std::pair{true, false}, std::pair{true, true}}) {
        const std::string name = std::string(mixed ? "mixed" : "double") + (fma ? "+fma" : "");
        const auto one = pile(false, 1, 2000, 0.1, 1500, mixed, fma);
        EXPECT_NE(one.grains.vy, plain.grains.vy) << name << ": the choice changed nothing";
        for (int t : {2, 3}) {
            const auto many = pile(false, t, 2000, 0.1, 1500, mixed, fma);
            ASSERT_EQ(one.grains.size(), many.grains.size());
            EXPECT_EQ(one.grains.id, many.grains.id) << name;
            EXPECT_EQ(one.grains.x, many.grains.x) << name << ", " << t << " threads";
            EXPECT_EQ(one.grains.vy, many.grains.vy) << name << ", " << t << " threads";
            EXPECT_EQ(one.grains.w, many.grains.w) << name << ", " << t << " threads";
        }
    }
}

TEST(Dynamics, AdvanceStopsWhenTheHookSaysSoAndPassesItsErrors) {
    // 1200 grains: a team shares the steps; 700: thread 0 steps alone inside the team (below
    // World's kMinTeam = 1000); one thread: no team.
    for (int fill : {1200, 700}) {
        for (int t : {1, 2}) {
            auto s = test::paper_scene({"fill.kind=lattice", "fill.count=" + std::to_string(fill)});
            physics::Config c = physics::configure(s);
            c.threads = t;
            physics::World w(c);
            physics::Sources src(s, w);  // the lattice fill
            ASSERT_EQ(w.grains.size(), static_cast<std::size_t>(fill));
            w.compute_forces();
            int calls = 0;
            EXPECT_EQ(w.advance(100, [&] { return ++calls < 7; }), 7u) << t << " threads";
            EXPECT_EQ(calls, 7);
            EXPECT_EQ(w.steps, 7u);
            EXPECT_THROW(w.advance(100, [&]() -> bool { throw std::runtime_error("hook failed"); }),
                         std::runtime_error)
                << t << " threads";
            EXPECT_EQ(w.steps, 8u);           // the step before the hook's error was taken
            EXPECT_EQ(w.advance(5, {}), 5u);  // and the world goes on after it
        }
    }
}

TEST(Dynamics, ThreadTeamReportsAGrainLeavingTheContainer) {
    auto s = test::paper_scene({"fill.kind=lattice", "fill.count=1200"});
    physics::Config c = physics::configure(s);
    c.threads = 2;
    physics::World w(c);
    physics::Sources src(s, w);         // the lattice fill
    ASSERT_GE(w.grains.size(), 1100u);  // above World's kMinTeam, so the team shares the step
    w.compute_forces();
    w.grains.vx[w.grains.size() / 2] = 1e6;  // leaves through the right wall within a step
    try {
        w.advance(10, {});
        FAIL() << "no error";
    } catch (const physics::PhysicsError& e) {
        EXPECT_NE(std::string(e.what()).find("left the container"), std::string::npos) << e.what();
    }
}

// Below the floor a grain has left through the opening; nothing confines it sideways on its way
// to the sink, so the guard checks only its height there (a run of the phase diagram at W = 18 d,
// D = 11.5 d failed when a grain shot out of the opening at 0.87 m/s passed under the floor
// beyond x = W + r before reaching the sink 2 d down). Above the floor the same x still fails:
// the channel's side walls have no other escape check. One thread and two (the team's guard).
TEST(Dynamics, BelowTheFloorOnlyTheHeightIsGuarded) {
    for (int threads : {1, 2}) {
        auto s = test::paper_scene({"fill.kind=lattice", "fill.count=1200"});
        physics::Config c = physics::configure(s);
        c.threads = threads;
        const double W = s.channel.width, d = s.grains.diameter;
        for (double y : {-0.5 * d, 3 * d}) {
            physics::World w(c);
            physics::Sources src(s, w);
            const physics::GrainProps gp = physics::grain_props(s, d);
            // beyond the right wall by 1.5 d, moving outwards and down
            w.grains.add(999999, W + 1.5 * d, y, 0.8, -0.3, gp.r, gp.m, gp.I, 0);
            w.compute_forces();
            if (y < 0) {
                EXPECT_NO_THROW(w.advance(20, {})) << threads << " threads";
            } else {
                EXPECT_THROW(w.advance(20, {}), physics::PhysicsError) << threads << " threads";
            }
        }
    }
}

// Grains::permute_part splits a reordering by ranges of positions (a thread team's list build):
// whatever the number of parts and the order they run in, the result is the reference
// reordering written out element by element here (grain k of the result is grain order[k]).
TEST(Dynamics, PermuteByPartsGivesTheSameReordering) {
    const int n = 203;  // not a multiple of the parts' 8-grain alignment
    physics::Grains g;
    for (int i = 0; i < n; ++i)
        g.add(1000 + static_cast<std::uint64_t>(i), 0.1 * i, -0.2 * i, 1.0 + i, 2.0 - i,
              0.001 * (1 + i % 5), 1.0 + 0.01 * i, 2.0 + 0.02 * i, 0.5 * i);
    for (int i = 0; i < n; ++i) g.w[i] = 3.0 * i, g.fx[i] = -1.0 * i, g.pw[i] = 7.0 + i;
    std::vector<int> order(n);
    for (int k = 0; k < n; ++k) order[k] = (k * 37 + 11) % n;  // 37 and 203 are coprime
    for (int parts : {1, 2, 3, 7}) {
        physics::Grains p = g;
        p.permute_begin(order);
        for (int q = parts - 1; q >= 0; --q) p.permute_part(order, q, parts);  // any order
        p.permute_end();
        ASSERT_EQ(p.size(), g.size());
        const auto got = p.doubles();
        const auto want = g.doubles();
        for (int k = 0; k < n; ++k) {
            const int s = order[k];
            ASSERT_EQ(p.id[k], g.id[s]) << parts << " parts, position " << k;
            for (std::size_t a = 0; a < got.size(); ++a)
                ASSERT_EQ((*got[a])[k], (*want[a])[s]) << parts << " parts, array " << a;
        }
    }
}
