// The Cundall-Strack tangential spring (contact.tangential = "spring", physics/laws.hpp): static
// friction on an incline against the analytic threshold, the period of a stuck contact's
// tangential oscillation, the exact Coulomb cap while sliding, the history across list rebuilds,
// thread counts and checkpoints, and the keys' validation.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "physics/checkpoint.hpp"
#include "physics/config.hpp"
#include "physics/sources.hpp"

using namespace granflow;

namespace {

const std::string kSpring = "contact.tangential=\"spring\"";
const std::string kMixed = "numerics.precision=\"mixed\"";

// A world with one wall segment from (0, 0) along the slope of angle theta (down to +x), gravity
// g along -y, brute-force neighbours unless `skin` is given.
physics::World slope_world(const scene::Scene& s, double theta, bool brute = true) {
    physics::Config c = physics::configure(s);
    c.walls = {{0, 0, 1.0 * std::cos(theta), -1.0 * std::sin(theta)}};
    c.wall_names.clear();
    c.container = {-physics::kInf, -physics::kInf, physics::kInf, physics::kInf};
    c.brute_force = brute;
    return physics::World(c);
}

// A bead on the slope at distance u along it, at the static overlap of the normal load
// m g cos(theta) = k_wall delta (the wall law is linear).
void add_on_slope(physics::World& w, const scene::Scene& s, std::uint64_t id, double theta, double u) {
    const auto gp = physics::grain_props(s, s.grains.diameter);
    const double delta = gp.m * s.gravity * std::cos(theta) / s.wall.k_n, h = gp.r - delta;
    const double nx = std::sin(theta), ny = std::cos(theta);  // the slope's outward normal
    w.grains.add(id, u * std::cos(theta) + h * nx, -u * std::sin(theta) + h * ny, 0, 0, gp.r, gp.m,
                 gp.I, 0);
}

double along(const physics::World& w, int i, double theta) {
    return w.grains.x[i] * std::cos(theta) - w.grains.y[i] * std::sin(theta);
}
double speed_along(const physics::World& w, int i, double theta) {
    return w.grains.vx[i] * std::cos(theta) - w.grains.vy[i] * std::sin(theta);
}

}  // namespace

// A bead that cannot turn (inv_I = 0: no rolling) on a slope: below tan(theta) = mu the spring
// holds it (Coulomb's static friction), while the viscous law lets it creep at the speed where
// gamma_s v = m g sin(theta); above, both slide at a = g (sin(theta) - mu cos(theta)).
TEST(Spring, PinnedBeadOnSlopeSticksBelowTheFrictionAngleAndSlidesAbove) {
    const double mu = 0.4;
    auto run = [&](bool spring, double theta, double& v_end, double& a) {
        std::vector<std::string> sets = {"contact.mu=0.4"};
        if (spring) sets.push_back(kSpring);
        const auto s = test::paper_scene(sets);
        auto w = slope_world(s, theta);
        add_on_slope(w, s, 0, theta, 0.01);
        w.grains.inv_I[0] = 0;  // pinned against rotation
        w.compute_forces();
        while (w.time < 0.02) w.step();  // the start's transient (~m / gamma_s = 5e-4 s) is over
        const double t1 = w.time, s1 = along(w, 0, theta), v1 = speed_along(w, 0, theta);
        while (w.time < 0.06) w.step();
        const double T = w.time - t1;
        a = 2 * (along(w, 0, theta) - s1 - v1 * T) / (T * T);
        v_end = speed_along(w, 0, theta);
    };
    const auto s = test::paper_scene({"contact.mu=0.4"});
    const double g = s.gravity, m = s.grains.mass, gs = s.contact.gamma_s;
    double v, a;
    // Below: tan(theta) = 0.9 mu.
    const double below = std::atan(0.9 * mu);
    run(true, below, v, a);
    // Stuck: what is left is the spring's settling, damped at gamma_s / (2 m) ~ 1e3 /s, long gone
    // at 0.02 s; 1e-6 m/s is 1e-4 of the viscous creep below.
    EXPECT_LT(std::abs(v), 1e-6);
    EXPECT_LT(std::abs(a), 1e-4 * g);
    run(false, below, v, a);
    const double creep = m * g * std::sin(below) / gs;  // gamma_s v = m g sin(theta), under the cap
    EXPECT_NEAR(v, creep, 0.01 * creep);  // (tolerance: the transient e^(-t gamma_s/m) is gone)
    // Above: tan(theta) = 1.1 mu: kinetic friction mu m g cos(theta) for both laws.
    const double above = std::atan(1.1 * mu);
    const double a_ref = g * (std::sin(above) - mu * std::cos(above));
    for (bool spring : {true, false}) {
        run(spring, above, v, a);
        // Tolerance: the wall spring's small normal oscillation; 1% of a_ref (0.018 g).
        EXPECT_NEAR(a, a_ref, 0.01 * a_ref) << (spring ? "spring" : "viscous");
    }
}

// Grain-grain static friction: a bead A pinned against rotation resting on a heavy bead B (1000 m,
// also pinned) that sits on a flat floor, A's centre at angle theta from B's vertical. A on B is a
// block on a slope of angle theta: with the spring it stays put while tan(theta) < mu (the
// viscous law lets it creep round B at gamma_s v = m g sin(theta)); above, it slides at
// g (sin(theta) - mu cos(theta)) (at the start, before the angle has changed). The same in both
// precisions (numerics.precision: the pair contact's kernel is the float one with "mixed").
namespace {
void bead_on_bead(bool mixed) {
    const double mu = 0.4;
    // Speed and acceleration of A against B along the contact's tangent (down the "slope").
    auto run = [&](bool spring, double theta, double t_start, double t_end, double& v, double& a) {
        std::vector<std::string> sets = {"contact.mu=0.4"};
        if (spring) sets.push_back(kSpring);
        if (mixed) sets.push_back(kMixed);
        const auto s = test::paper_scene(sets);
        auto w = slope_world(s, 0.0);
        const auto gp = physics::grain_props(s, s.grains.diameter);
        const double M = 1000 * gp.m, dw = M * s.gravity / s.wall.k_n;  // B's floor overlap
        w.grains.add(1, 0.01, gp.r - dw, 0, 0, gp.r, M, 1000 * gp.I, 0);
        // Hertz overlap of A's normal load: k_n delta^(3/2) = m g cos(theta).
        const double delta = std::pow(gp.m * s.gravity * std::cos(theta) / s.contact.k_n, 2.0 / 3.0);
        const double l = 2 * gp.r - delta;
        w.grains.add(0, 0.01 + l * std::sin(theta), gp.r - dw + l * std::cos(theta), 0, 0, gp.r, gp.m,
                     gp.I, 0);
        w.grains.inv_I[0] = w.grains.inv_I[1] = 0;
        const double tx = std::cos(theta), ty = -std::sin(theta);
        auto pos = [&] {
            const int i = w.grains.id[0] == 0 ? 0 : 1, j = 1 - i;
            return (w.grains.x[i] - w.grains.x[j]) * tx + (w.grains.y[i] - w.grains.y[j]) * ty;
        };
        w.compute_forces();
        while (w.time < t_start) w.step();
        const double t1 = w.time, s1 = pos();
        w.step();
        const double v1 = (pos() - s1) / (w.time - t1);
        while (w.time < t_end) w.step();
        const double T = w.time - t1;
        a = 2 * (pos() - s1 - v1 * T) / (T * T);
        v = (pos() - s1) / T;
    };
    const auto s = test::paper_scene({"contact.mu=0.4"});
    const double g = s.gravity, m = s.grains.mass, gs = s.contact.gamma_s;
    double v, a;
    const double below = std::atan(0.9 * mu);
    run(true, below, 0.02, 0.06, v, a);
    // Stuck: 1e-7 m/s is 1e-4 of the viscous creep below (the settling is damped within 1e-3 s).
    EXPECT_LT(std::abs(v), 1e-7);
    // The viscous creep, early (the transient e^(-t gamma_s / m), m / gamma_s = 5e-4 s, is down to
    // e^-6 at 3 ms): by 8 ms A has crept 7e-6 m round B, turning theta by 0.0035 rad, which
    // raises sin(theta) by 1%; tolerance 2%.
    run(false, below, 0.003, 0.008, v, a);
    const double creep = m * g * std::sin(below) / gs;
    EXPECT_NEAR(v, creep, 0.02 * creep);
    // Above: tan(theta) = 2 mu. Measured over 1-4 ms, after the spring has reached the cap (a
    // stuck quarter period is 2e-4 s) and the viscous force too (it reaches mu F_n at a sliding
    // speed of 1e-3 m/s, by 0.4 ms); by 4 ms A has moved 1.2e-5 m round B, turning theta by
    // 0.006 rad, which raises a by 2%: tolerance 4%.
    const double above = std::atan(2 * mu);
    const double a_ref = g * (std::sin(above) - mu * std::cos(above));
    for (bool spring : {true, false}) {
        run(spring, above, 0.001, 0.004, v, a);
        EXPECT_NEAR(a, a_ref, 0.04 * a_ref) << (spring ? "spring" : "viscous");
    }
}
}  // namespace

TEST(Spring, PinnedBeadOnABeadSticksBelowTheFrictionAngleAndSlidesAbove) {
    for (bool mixed : {false, true}) {
        SCOPED_TRACE(mixed ? "mixed precision" : "double precision");
        bead_on_bead(mixed);
    }
}

// A bead at rest on a horizontal floor kicked sideways by v0, small enough that the contact stays
// stuck (k_t amplitude < mu m g): a damped oscillator of stiffness k_t = k_t_ratio k_wall (the
// wall law is linear) and damping gamma_s on the contact point's motion. Pinned against rotation
// its mass is m; free, the contact point moves as a mass m_eff with 1/m_eff = 1/m + a^2/I, a the
// lever arm (r - delta). Period 2 pi / sqrt(k_t/m_eff - (gamma_s/(2 m_eff))^2) (damped harmonic
// oscillator, e.g. Landau-Lifshitz, Mechanics, sec. 25).
TEST(Spring, StuckContactOscillatesWithThePeriodOfKt) {
    for (bool pinned : {true, false}) {
        const auto s = test::paper_scene({kSpring});
        auto w = slope_world(s, 0.0);
        const auto gp = physics::grain_props(s, s.grains.diameter);
        add_on_slope(w, s, 0, 0.0, 0.01);
        if (pinned) w.grains.inv_I[0] = 0;
        const double v0 = 1e-5;
        w.grains.vx[0] = w.grains.px[0] = v0;
        w.compute_forces();
        const double delta = gp.m * s.gravity / s.wall.k_n, arm = gp.r - delta;
        const double kt = s.contact.k_t_ratio * s.wall.k_n;
        const double inv_meff = 1 / gp.m + (pinned ? 0.0 : arm * arm / gp.I);
        const double gam = s.contact.gamma_s * inv_meff / 2;
        const double period = 2 * M_PI / std::sqrt(kt * inv_meff - gam * gam);
        // The contact point's tangential speed crosses zero every half period: time the first
        // four crossings (downward and upward), fitted as t_k = t_0 + k T/2.
        std::vector<double> cross;
        auto vs = [&] { return w.grains.vx[0] + arm * w.grains.w[0]; };
        double prev = vs();
        while (cross.size() < 5 && w.time < 20 * period) {
            w.step();
            const double now = vs();
            if ((prev > 0) != (now > 0))  // linear interpolation within the step
                cross.push_back(w.time - s.dt * now / (now - prev));
            prev = now;
        }
        ASSERT_EQ(cross.size(), 5u);
        const double measured = (cross[4] - cross[0]) / 2;
        // Tolerance: velocity Verlet's phase error is O((omega dt)^2) ~ 1e-4 here (dt = 1e-6 s,
        // omega ~ 1e4 /s), and the floor's normal response adds nothing at first order; 0.5%.
        EXPECT_NEAR(measured, period, 0.005 * period) << (pinned ? "pinned" : "free");
        // And the contact stayed stuck: |F_t| < mu F_n throughout is what made it an oscillator.
        const auto c = w.contact_forces();
        ASSERT_EQ(c.size(), 1u);
        EXPECT_LT(std::abs(c[0].ft), s.contact.mu * c[0].fn);
    }
}

// Two grains pressed together and sliding fast past each other: the spring is truncated, and
// the tangential force is exactly mu F_n in the contact list (the force loop's formula on the
// stored displacement); the list's forces add up to the force loop's on each grain.
TEST(Spring, SlidingContactIsCappedExactlyAndTheContactListMatchesTheForceLoop) {
    const auto s = test::paper_scene({kSpring});
    auto w = test::empty_world(s);
    const auto gp = physics::grain_props(s, s.grains.diameter);
    w.grains.add(0, 0.0, 0.0, 0, 0.5, gp.r, gp.m, gp.I, 0);
    w.grains.add(1, 2 * gp.r * (1 - 1e-3), 0.0, 0, -0.5, gp.r, gp.m, gp.I, 0);
    w.compute_forces();
    for (int k = 0; k < 5; ++k) w.step();
    const auto c = w.contact_forces();
    ASSERT_EQ(c.size(), 1u);
    EXPECT_GT(c[0].fn, 0);
    // At the cap to rounding: the truncated displacement gives k_t xi + gamma_s v_s = mu F_n
    // within an ulp or two, and the clamp leaves it there or at mu F_n.
    EXPECT_NEAR(std::abs(c[0].ft), s.contact.mu * c[0].fn, 1e-14 * c[0].fn);
    EXPECT_NE(w.history(0, 1), 0.0);
    EXPECT_EQ(c[0].fx, w.grains.fx[c[0].i]);
    EXPECT_EQ(c[0].fy, w.grains.fy[c[0].i]);
    EXPECT_EQ(c[0].ti, w.grains.tq[c[0].i]);
    EXPECT_EQ(-c[0].fx, w.grains.fx[c[0].j]);
    EXPECT_EQ(c[0].tj, w.grains.tq[c[0].j]);
}

namespace {
// The md5-free fingerprint of a run: every grain's state, by id.
std::vector<double> state_of(const physics::World& w) {
    std::vector<std::pair<std::uint64_t, int>> by_id;
    for (std::size_t i = 0; i < w.grains.size(); ++i) by_id.emplace_back(w.grains.id[i], static_cast<int>(i));
    std::sort(by_id.begin(), by_id.end());
    std::vector<double> out;
    for (auto [id, i] : by_id)
        for (double v : {w.grains.x[i], w.grains.y[i], w.grains.vx[i], w.grains.vy[i], w.grains.w[i]})
            out.push_back(v);
    return out;
}

// A filled, flowing channel (the paper's scene with inflow and sink), stepped `steps` steps.
struct Flow {
    scene::Scene s;
    physics::Config c;
    physics::World w;
    physics::Sources src;
    Flow(const std::vector<std::string>& sets, int threads, bool brute = false)
        : s(scene::parse_scene(test::paper_text("dt = { reduced = 5e-4 }\nuntil = 1.0\n"), "flow.toml",
                               with_flow(sets))),
          c(configured(s, threads, brute)),
          w(c),
          src(s, w) {
        w.compute_forces();
    }
    static std::vector<std::string> with_flow(std::vector<std::string> sets) {
        // As test_checkpoint's busy scene (inflow, sink) with a fill past kMinTeam, equal grains
        // (so that dt = 5e-4 tau passes the tangential damping's check).
        for (const char* k : {"inflow.rate=4000", "inflow.speed=0.4", "fill.kind=\"lattice\"",
                              "fill.count=1200", "run.seed=9"})
            sets.emplace_back(k);
        return sets;
    }
    static physics::Config configured(const scene::Scene& s, int threads, bool brute) {
        physics::Config c = physics::configure(s);
        c.threads = threads;
        c.brute_force = brute;
        return c;
    }
    void advance(std::uint64_t n) {
        w.advance(n, [&] {
            src.after_step(w);
            return true;
        });
    }
};
}  // namespace

// 1, 2 and 3 threads (a team with cross pairs computed twice) give the same bits with the
// spring, through list rebuilds, inflow and the sink's removals.
TEST(Spring, SameBitsForOneTwoAndThreeThreads) {
    Flow one({kSpring}, 1), two({kSpring}, 2), three({kSpring}, 3);
    for (Flow* f : {&one, &two, &three}) f->advance(8000);  // 0.08 s: grains exit from 0.05 s
    EXPECT_GT(one.src.exits().size(), 0u);
    ASSERT_GT(one.w.grains.size(), 1000u);  // a team shares the steps (kMinTeam)
    EXPECT_GT(one.w.neighbours().builds(), 5u);
    const auto a = state_of(one.w);
    EXPECT_EQ(a, state_of(two.w));
    EXPECT_EQ(a, state_of(three.w));
    // And the spring did something: the viscous law's trajectory differs.
    Flow visc({}, 1);
    visc.advance(8000);
    EXPECT_NE(a, state_of(visc.w));
}

// The same in mixed precision (numerics.precision = "mixed": the spring's float kernels, the
// history in float values): 1, 2 and 3 threads give the same bits, and the trajectory is not the
// double one (the float kernel is in use).
TEST(Spring, MixedPrecisionSameBitsForOneTwoAndThreeThreads) {
    Flow one({kSpring, kMixed}, 1), two({kSpring, kMixed}, 2), three({kSpring, kMixed}, 3);
    for (Flow* f : {&one, &two, &three}) f->advance(8000);
    EXPECT_GT(one.src.exits().size(), 0u);
    ASSERT_GT(one.w.grains.size(), 1000u);
    EXPECT_GT(one.w.neighbours().builds(), 5u);
    const auto a = state_of(one.w);
    EXPECT_EQ(a, state_of(two.w));
    EXPECT_EQ(a, state_of(three.w));
    Flow dbl({kSpring}, 1);
    dbl.advance(8000);
    EXPECT_NE(a, state_of(dbl.w));
}

// The general wall loop with the spring (capsules, a disk obstacle, per-wall laws, the gate
// removed after 40 steps, which renumbers the walls the wall history is keyed by): the same bits
// on 1, 2 and 3 threads, and wall contacts with a history after the gate has gone.
TEST(Spring, GeneralWallsAndAGateGiveTheSameBitsOnOneTwoAndThreeThreads) {
    const scene::Scene s = scene::parse_scene(
        "[contact]\ntangential = \"spring\"\n"
        "[geometry]\nshape = \"hopper\"\nwidth = { reduced = 40 }\n"
        "opening = { reduced = 7 }\nangle = 60\nvertical = { reduced = 20 }\ngate = 0.0004\n"
        "[[obstacles]]\ndisk = { x = { reduced = 20 }, y = { reduced = 10 }, diameter = { reduced = 4 } }\n"
        "[window]\nenabled = false\n[fill]\nkind = \"lattice\"\nheight = { reduced = 46 }\n"
        "[time]\ndt = { reduced = 5e-4 }\nuntil = 0.1\n",
        "hopper.toml");
    std::vector<double> x[3];
    for (int t = 1; t <= 3; ++t) {
        physics::Config c = physics::configure(s);
        c.threads = t;
        physics::World w(c);
        physics::Sources src(s, w);
        ASSERT_GT(w.grains.size(), 1000u);
        w.compute_forces();
        // 0.05 s: the lattice, laid out in rows above the slopes, has fallen onto them (3 d).
        w.advance(5000, [&] {
            src.after_step(w);
            return true;
        });
        EXPECT_EQ(w.walls().size(), 4u + 1u);  // the gate is gone, the disk stays
        std::size_t wall_contacts = 0;
        for (const auto& k : w.contact_forces())
            if (k.wall >= 0 && k.ft != 0) ++wall_contacts;
        EXPECT_GT(wall_contacts, 10u);
        x[t - 1].assign(w.grains.x.begin(), w.grains.x.end());
    }
    EXPECT_EQ(x[0], x[1]);
    EXPECT_EQ(x[0], x[2]);
}

// The history survives the list rebuilds: a list rebuilt at every step (brute force, every pair
// within reach) gives the same trajectory as the Verlet list with its skin. Rebuilt at every
// step, the pairs' order and the grains' order change, but each contact's displacement goes with
// its two ids; losing it at a rebuild would change the forces.
TEST(Spring, HistorySurvivesListRebuilds) {
    // A small pile on a floor, stuck contacts under load: brute force against the skinned list.
    auto pile = [&](bool brute) {
        const auto s = test::paper_scene({kSpring, "neighbours.skin={ reduced = 0.5 }"});
        auto w = slope_world(s, 0.05, brute);
        const auto gp = physics::grain_props(s, s.grains.diameter);
        for (int k = 0; k < 6; ++k) add_on_slope(w, s, k, 0.05, 0.01 + k * 2.05 * gp.r);
        for (int k = 0; k < 5; ++k)
            w.grains.add(10 + k, 0.01 + (2 * k + 1.02) * 2.05 * gp.r / 2, 2.9 * gp.r, 0, 0, gp.r, gp.m, gp.I, 0);
        w.compute_forces();
        for (int k = 0; k < 20000; ++k) w.step();
        return std::pair{state_of(w), w.neighbours().builds()};
    };
    const auto [a, builds_a] = pile(true);
    const auto [b, builds_b] = pile(false);
    EXPECT_GT(builds_a, 10000u);
    EXPECT_LT(builds_b, 100u);
    ASSERT_EQ(a.size(), b.size());
    // The same forces in the same order whatever the list (each grain sums its pairs in list
    // order, which differs between the two lists, so rounding differs): equal to 1e-9 of a
    // diameter (positions) after 20000 steps; a lost history would move grains by ~ the spring's
    // displacement, 1e-7 m and more.
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], 1e-9 * (1 + std::abs(a[k]))) << k;
}

// A checkpoint written mid-run and loaded into a fresh world continues with the same bits as the
// uninterrupted run; the history is in it (a checkpoint with the history dropped does not).
namespace {
// In both precisions (the mixed one keeps the history's double arrays: the same record).
void checkpoint_resume(bool mixed) {
    std::vector<std::string> sets = {kSpring};
    if (mixed) sets.push_back(kMixed);
    Flow a(sets, 1);
    a.advance(3000);
    std::stringstream ck;
    physics::Checkpoint::save(ck, a.w, a.src);
    const std::string rec = ck.str();
    const std::size_t stored = a.w.history_count();
    a.advance(5000);
    ASSERT_GT(a.src.exits().size(), 0u);  // the sink removed grains in the resumed part
    // Resumed on 2 threads: the same bits still.
    Flow b(sets, 2);
    physics::Checkpoint::load(rec, b.w, b.src);
    b.advance(5000);
    EXPECT_EQ(state_of(a.w), state_of(b.w));
    // The history travelled in the record: the loaded world holds every stored displacement.
    physics::World c(a.c);
    physics::Sources sc(a.s, c);
    physics::Checkpoint::load(rec, c, sc);
    EXPECT_GT(stored, 100u);
    EXPECT_EQ(c.history_count(), stored);
}
}  // namespace

TEST(Spring, CheckpointResumeGivesTheSameBits) {
    for (bool mixed : {false, true}) {
        SCOPED_TRACE(mixed ? "mixed precision" : "double precision");
        checkpoint_resume(mixed);
    }
}

TEST(Spring, KeysAreValidated) {
    auto fails = [](const std::vector<std::string>& sets, const std::string& part) {
        try {
            test::paper_scene(sets);
        } catch (const scene::SceneError& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
            return;
        }
        ADD_FAILURE() << "no SceneError for " << sets[0];
    };
    fails({"contact.tangential=\"sticky\""}, "contact.tangential");
    fails({kSpring, "contact.k_t_ratio=0"}, "contact.k_t_ratio = 0: must be in (0, 1]");
    fails({kSpring, "contact.k_t_ratio=1.5"}, "must be in (0, 1]");
    fails({"contact.k_t_ratio=0.3"}, "only meaningful with contact.tangential = \"spring\"");
    const auto s = test::paper_scene({kSpring});
    EXPECT_EQ(s.contact.tangential, scene::TangentialLaw::spring);
    EXPECT_DOUBLE_EQ(s.contact.k_t_ratio, 2.0 / 7.0);
    EXPECT_EQ(test::paper_scene().contact.tangential, scene::TangentialLaw::viscous);
}
