// The two integrators of numerics.integrator (physics/integrate.hpp): velocity Verlet (the
// default) and semi-implicit (symplectic) Euler, each against analytic or independent references:
// the order of the global error on a damped harmonic oscillator, the undamped gas's energy, the
// restitution of the paper's law, and the bits for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "measure/accuracy.hpp"
#include "physics/restitution.hpp"
#include "physics/sources.hpp"

using namespace granflow;

namespace {

const char* kEuler = "numerics.integrator=symplectic_euler";

// A grain released at rest just touching a floor (overlap 0), under gravity, on the linear wall
// law with its dashpot: f = k x + gamma x' (x the overlap, laws.hpp). The overlap obeys the
// damped oscillator m x'' + gamma x' + k x = m g with x(0) = x'(0) = 0, whose solution is
// (any mechanics text, the underdamped oscillator; A = m g / k, beta = gamma / (2 m),
// w0^2 = k / m, wd^2 = w0^2 - beta^2):
//   x(t) = A (1 - e^(-beta t) (cos wd t + (beta / wd) sin wd t)).
// Its force is smooth (no contact onset or release: the force stays > 0, checked), so each
// scheme shows its own order. Returns the largest |x_n - x(t_n)| over two periods, with
// N steps per undamped period.
struct Oscillator {
    double k = 0, gamma = 0, m = 0, g = 0, r = 0;
    double A() const { return m * g / k; }
    double beta() const { return gamma / (2 * m); }
    double w0() const { return std::sqrt(k / m); }
    double wd() const { return std::sqrt(w0() * w0() - beta() * beta()); }
    double x(double t) const {
        return A() * (1 - std::exp(-beta() * t) *
                              (std::cos(wd() * t) + beta() / wd() * std::sin(wd() * t)));
    }
    double v(double t) const {  // x'(t) = A (w0^2 / wd) e^(-beta t) sin wd t
        return A() * w0() * w0() / wd() * std::exp(-beta() * t) * std::sin(wd() * t);
    }
};

double oscillator_error(const scene::Scene& s, const Oscillator& o, int n_per_period) {
    physics::Config c = physics::configure(s);
    const double period = 2 * M_PI / o.w0();
    c.dt = period / n_per_period;
    c.walls = {{-0.01, 0, 0.01, 0}};  // left normal +y: the floor's inside is above
    c.container = {-physics::kInf, -physics::kInf, physics::kInf, physics::kInf};
    c.friction = false;
    c.laws.wall_k = o.k;
    c.laws.wall_gamma = o.gamma;
    c.gravity = o.g;
    c.brute_force = true;
    physics::World w(c);
    w.grains.add(0, 0, o.r, 0, 0, o.r, o.m, 0.4 * o.m * o.r * o.r, 0);
    w.compute_forces();
    double worst = 0;
    for (int k = 1; k <= 2 * n_per_period; ++k) {
        w.step();
        worst = std::max(worst, std::abs((o.r - w.grains.y[0]) - o.x(w.time)));
    }
    return worst;
}

// The slope of log(error) against log(dt) by least squares.
double slope(const std::vector<double>& dts, const std::vector<double>& errs) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(dts.size());
    for (std::size_t i = 0; i < dts.size(); ++i) {
        const double lx = std::log(dts[i]), ly = std::log(errs[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

TEST(Integrator, SceneKeyIsReadValidatedAndStored) {
    EXPECT_EQ(test::paper_scene().numerics.integrator, scene::Integrator::verlet);
    const auto s = test::paper_scene({kEuler});
    EXPECT_EQ(s.numerics.integrator, scene::Integrator::symplectic_euler);
    EXPECT_EQ(physics::configure(s).integrator, scene::Integrator::symplectic_euler);
    EXPECT_EQ(physics::configure(test::paper_scene()).integrator, scene::Integrator::verlet);
    // The resolved scene (summary.json, the sweep's columns) names it.
    EXPECT_EQ(scene::to_table(s).at_path("numerics.integrator").value_or(std::string()),
              "symplectic_euler");
    try {
        test::paper_scene({"numerics.integrator=gear"});
        FAIL() << "a bad integrator was accepted";
    } catch (const scene::SceneError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("numerics.integrator"), std::string::npos) << m;
        EXPECT_NE(m.find("gear"), std::string::npos) << m;
        EXPECT_NE(m.find("\"verlet\" \"symplectic_euler\""), std::string::npos) << m;
    }
    EXPECT_THROW(test::paper_scene({"numerics.integrator=2"}), scene::SceneError);
    EXPECT_THROW(test::paper_scene({"numerics.stepper=\"verlet\""}),
                 scene::SceneError);  // unknown key
}

TEST(Integrator, OrderOnADampedOscillatorIsTwoForVerletAndOneForEuler) {
    const auto s = test::paper_scene({"wall.gamma=0"});
    Oscillator o;
    o.k = s.wall.k_n;
    o.m = s.grains.mass;
    o.g = s.gravity;
    o.r = s.grains.diameter / 2;
    o.gamma = 2 * 0.1 * std::sqrt(o.k * o.m);  // damping ratio 0.1
    // The analytic force k x + gamma x' stays positive over the two periods (no release, where
    // the clip would make the force non-smooth): checked on a fine grid (x > 0 for t > 0).
    const double period = 2 * M_PI / o.w0();
    for (int i = 1; i <= 4000; ++i) {
        const double t = 2 * period * i / 4000;
        ASSERT_GT(o.k * o.x(t) + o.gamma * o.v(t), 0.0) << "t = " << t;
    }
    for (const char* integ : {"verlet", "symplectic_euler"}) {
        auto si = test::paper_scene({std::string("numerics.integrator=") + integ});
        std::vector<double> dts, errs;
        for (int n : {25, 50, 100, 200, 400}) {
            dts.push_back(period / n);
            errs.push_back(oscillator_error(si, o, n));
        }
        const double p = slope(dts, errs);
        char buf[160];
        std::snprintf(buf, sizeof buf, "slope %.4f, errors/A %.3g %.3g %.3g %.3g %.3g", p,
                      errs[0] / o.A(), errs[1] / o.A(), errs[2] / o.A(), errs[3] / o.A(),
                      errs[4] / o.A());
        RecordProperty(std::string(integ) + "_order", buf);
        // A smooth problem: the global error is C dt^p (1 + O(dt)); from 25 to 400 steps per
        // period the higher-order term moves a least-squares slope by a few hundredths. +-0.15
        // tells 1 from 2 with room and fails for a scheme of the wrong order (a Verlet whose
        // velocity-dependent force lags by dt/2 is first order: slope ~1).
        const double want = std::string(integ) == "verlet" ? 2.0 : 1.0;
        EXPECT_NEAR(p, want, 0.15) << integ << ": " << buf;
    }
}

namespace {
// The undamped gas of Dynamics.ElasticFrictionlessGasConservesEnergy (200 Hertz grains, no
// damping, no friction, no gravity, a closed box of linear walls) at time step dt: the RMS and
// the largest of |E(t) - E(0)| / E(0) over 100 samples in `duration` seconds, E kinetic plus
// the elastic energy of the laws (k delta^2.5 / 2.5 per Hertz pair, k delta^2 / 2 per wall).
std::pair<double, double> gas_energy_error(const char* integ, double dt, double duration) {
    auto s = scene::parse_scene(
        test::paper_text(), "gas.toml",
        {"contact.gamma_n=0", "contact.gamma_s=0", "contact.mu=0", "wall.gamma=0",
         "channel.opening=0", "channel.length=0.048", std::string("numerics.integrator=") + integ});
    physics::Config c = physics::configure(s);
    c.gravity = 0;
    c.dt = dt;
    c.walls.push_back({0, s.channel.length, s.channel.width, s.channel.length});
    physics::World w(c);
    physics::Rng rng(3);
    auto gp = physics::grain_props(s, s.grains.diameter);
    for (int i = 0; i < 200; ++i)
        w.grains.add(i, 0.002 + 0.0029 * (i % 15), 0.002 + 0.0029 * (i / 15), rng.uniform(-1, 1),
                     rng.uniform(-1, 1), gp.r, gp.m, gp.I, 0);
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
    const auto per = static_cast<std::uint64_t>(std::llround(duration / dt / 100));
    double sum2 = 0, worst = 0;
    for (int k = 0; k < 100; ++k) {
        w.advance(per, {});
        const double err = std::abs(energy() - e0) / e0;
        sum2 += err * err;
        worst = std::max(worst, err);
    }
    return {std::sqrt(sum2 / 100), worst};
}
}  // namespace

TEST(Integrator, UndampedGasEnergyErrorIsBoundedAndOfTheSchemesOrder) {
    // Both schemes are symplectic: with conservative forces each conserves a modified energy
    // H + O(dt^p) (Hairer, Lubich & Wanner 2006, IX.8), so the energy error oscillates at
    // O(dt^p) without drifting: p = 1 for symplectic Euler, whose error while grains are in
    // contact is about (dt/2) sum F.v, and p = 2 for Verlet. The error at one instant depends on
    // which contacts are open then (a chaotic gas: a different dt, a different configuration), so
    // the test compares the RMS over 100 samples in 0.02 s (1e-6 s and 2e-6 s steps, >= 60 and
    // >= 30 steps per collision).
    const auto [e_fine, w_fine] = gas_energy_error("symplectic_euler", 1e-6, 0.02);
    const auto [e_coarse, w_coarse] = gas_energy_error("symplectic_euler", 2e-6, 0.02);
    const auto [v_fine, vw_fine] = gas_energy_error("verlet", 1e-6, 0.02);
    const auto [v_coarse, vw_coarse] = gas_energy_error("verlet", 2e-6, 0.02);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "RMS (max) relative error: euler %.3g (%.3g) at 2e-6 s, %.3g (%.3g) at 1e-6 s; "
                  "verlet %.3g (%.3g), %.3g (%.3g)",
                  e_coarse, w_coarse, e_fine, w_fine, v_coarse, vw_coarse, v_fine, vw_fine);
    RecordProperty("gas_energy_errors", buf);
    // Halving dt: ratio 2 for first order, 4 for second; the sampling scatters it, so Euler's in
    // [1.4, 2.8] and Verlet's above 2.8.
    EXPECT_GT(e_coarse / e_fine, 1.4) << buf;
    EXPECT_LT(e_coarse / e_fine, 2.8) << buf;
    EXPECT_GT(v_coarse / v_fine, 2.8) << buf;
    // Bounded: a drift (a damping left on, a wrong kick) would exceed a percent; and the
    // first-order scheme's error is the larger at the same step.
    EXPECT_LT(w_coarse, 1e-2) << buf;
    EXPECT_GT(e_fine, v_fine) << buf;
}

TEST(Integrator, EulerRestitutionConvergesToTheReference) {
    // The paper's law B at 1 m/s, by physics::grain_collision with each scheme, against the
    // fine-step Verlet value (1e-5 tau; Verlet itself is within 2e-3 of an independent RK2
    // reference and 0.83 +- 0.01, test_collision.cpp).
    const auto sv = test::paper_scene();
    const double tau = std::sqrt(sv.grains.diameter / sv.gravity);
    physics::Config cv = physics::configure(sv);
    cv.dt = 1e-5 * tau;
    const double ref = physics::grain_collision(sv, cv, 1.0).restitution;
    const auto se = test::paper_scene({kEuler});
    std::vector<double> errs, verlet;
    for (double dt : {4e-4, 2e-4, 1e-4}) {
        physics::Config ce = physics::configure(se), cv2 = physics::configure(sv);
        ce.dt = cv2.dt = dt * tau;
        const auto res = physics::grain_collision(se, ce, 1.0);
        ASSERT_TRUE(res.resolved);
        errs.push_back(res.restitution - ref);
        verlet.push_back(physics::grain_collision(sv, cv2, 1.0).restitution -
                         ref);  // for the record
    }
    char buf[200];
    std::snprintf(
        buf, sizeof buf,
        "e - e_ref: euler %.3g %.3g %.3g, verlet %.3g %.3g %.3g at 4e-4, 2e-4, 1e-4 tau (ref %.6f)",
        errs[0], errs[1], errs[2], verlet[0], verlet[1], verlet[2], ref);
    RecordProperty("euler_restitution", buf);
    // The position error is first order (the oscillator test), but the restitution, a quantity
    // of the free flights before and after, converges faster: symplectic Euler's velocity
    // between contacts is the leapfrog's half-step velocity (exact in free flight), so only the
    // damping's lag of dt/2 and the contact's start and end between steps remain. Measured
    // 2.9 and 5.4 for the two halvings; at least first order (a ratio >= 1.8) is required, and
    // each error positive (the lagging damping dissipates too little: e too high).
    EXPECT_GT(errs[0], 0) << buf;
    EXPECT_GT(errs[0] / errs[1], 1.8) << buf;
    EXPECT_GT(errs[1] / errs[2], 1.8) << buf;
    EXPECT_LT(errs[0], 2e-3) << buf;
}

namespace {
physics::World euler_pile(int threads, int steps) {
    auto s = test::paper_scene(
        {"fill.kind=lattice", "fill.count=1500", "grains.polydispersity=0.2", kEuler});
    physics::Config c = physics::configure(s);
    c.threads = threads;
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
}  // namespace

TEST(Integrator, EulerIsBitIdenticalForAnyThreadCount) {
    // As Dynamics.BitIdenticalForAnyThreadCount, with symplectic Euler: 1500 grains (the team
    // shares every step), random velocities, friction on (spins integrated).
    const auto one = euler_pile(1, 2000);
    ASSERT_TRUE(one.config().friction);
    for (int t : {2, 3}) {
        const auto many = euler_pile(t, 2000);
        ASSERT_EQ(one.grains.size(), many.grains.size());
        EXPECT_EQ(one.grains.id, many.grains.id);
        EXPECT_EQ(one.grains.x, many.grains.x) << t << " threads";
        EXPECT_EQ(one.grains.vy, many.grains.vy) << t << " threads";
        EXPECT_EQ(one.grains.w, many.grains.w) << t << " threads";
    }
}

TEST(Integrator, EulerStepsDifferentlyFromVerletAndGuardsTheStep) {
    // One grain in free fall for one step from rest: Verlet gives y = -g dt^2 / 2, symplectic
    // Euler v = -g dt then y = -g dt^2 (the schemes' own formulas, integrate.hpp).
    for (const char* integ : {"verlet", "symplectic_euler"}) {
        auto s = test::paper_scene({std::string("numerics.integrator=") + integ});
        physics::World w = test::empty_world(s, 9.8);
        const auto gp = physics::grain_props(s, s.grains.diameter);
        w.grains.add(0, 0, 0, 0, 0, gp.r, gp.m, gp.I, 0);
        w.compute_forces();
        w.step();
        const double dt = s.dt, g = 9.8;
        const bool euler = std::string(integ) != "verlet";
        EXPECT_DOUBLE_EQ(w.grains.y[0], euler ? -g * dt * dt : -0.5 * g * dt * dt) << integ;
        EXPECT_DOUBLE_EQ(w.grains.vy[0], -g * dt) << integ;
    }
    // The guard: a grain leaving the container is reported by the step, also with Euler.
    auto s = test::paper_scene({kEuler});
    physics::Config c = physics::configure(s);
    physics::World w(c);
    const auto gp = physics::grain_props(s, s.grains.diameter);
    w.grains.add(0, c.container.x1 - 1e-9, 0.05, 10.0, 0, gp.r, gp.m, gp.I, 0);
    w.compute_forces();
    EXPECT_THROW(w.step(), physics::PhysicsError);
}
