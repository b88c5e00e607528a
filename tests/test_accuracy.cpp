// Accuracy of the integrator and the dt guard (issue 5, docs/ACCURACY.md).
//
// Convergence orders are fitted by least squares on log(error) against log(dt) over four step
// sizes doubling from 1e-4 tau, each error taken against an analytic solution or a step 80 times
// finer than the finest fitted one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "physics/config.hpp"
#include "helpers.hpp"
#include "measure/accuracy.hpp"
#include "physics/laws.hpp"
#include "physics/restitution.hpp"
#include "physics/world.hpp"

using namespace granflow;

namespace {

const double kTau = std::sqrt(0.002 / 4.9);  // the paper's tau = sqrt(d/g), s

// Least-squares slope of log(err) against log(dt).
double order(const std::vector<double>& dts, const std::vector<double>& errs) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(dts.size());
    for (std::size_t k = 0; k < dts.size(); ++k) {
        const double x = std::log(dts[k]), y = std::log(errs[k]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

const std::vector<double> kDts = {1e-4 * kTau, 2e-4 * kTau, 4e-4 * kTau, 8e-4 * kTau};

// A grain resting on a long flat floor (wall spring at its equilibrium overlap m g / k, so the
// normal force is m g throughout) that slides at vx0 without spin: the viscous tangential force
// -gamma_s u acts on the slip u = vx + a w (a the lever arm, centre to wall) and stays below the
// Coulomb cap, so u decays as exp(-lambda t) with lambda = gamma_s (1/m + a^2/I), and
// vx(t) = vx0 - (gamma_s / m) u0 (1 - exp(-lambda t)) / lambda.
struct Slide {
    double m, I, a, gs, g, k, vx0;
    double lambda() const { return gs * (1 / m + a * a / I); }
    double vx(double t) const { return vx0 - gs / m * vx0 * (1 - std::exp(-lambda() * t)) / lambda(); }
};

Slide slide_of(const scene::Scene& s) {
    const auto gp = physics::grain_props(s, s.grains.diameter);
    const double delta0 = gp.m * s.gravity / s.wall.k_n;
    return {gp.m, gp.I, gp.r - delta0, s.contact.gamma_s, s.gravity, s.wall.k_n, 5e-4};
}

// The engine's vx after time T.
double engine_slide(const scene::Scene& s, double dt, double T) {
    physics::Config c = physics::configure(s);
    c.dt = dt;
    c.walls = {{-1, 0, 1, 0}};
    c.container = {-physics::kInf, -physics::kInf, physics::kInf, physics::kInf};
    c.brute_force = true;
    physics::World w(c);
    const auto gp = physics::grain_props(s, s.grains.diameter);
    const Slide sl = slide_of(s);
    w.grains.add(0, 0, gp.r - gp.m * s.gravity / s.wall.k_n, sl.vx0, 0, gp.r, gp.m, gp.I, 0);
    w.compute_forces();
    const auto n = std::llround(T / dt);
    for (long long k = 0; k < n; ++k) w.step();
    return w.grains.vx[0];
}

// The same slide integrated by the naive velocity Verlet, which evaluates the viscous force at the
// half-step velocities v(t + dt/2) instead of the predicted v(t + dt): written here only to show
// what the predictor buys (the engine never does this).
double naive_slide(const Slide& sl, double dt, double T) {
    double vx = sl.vx0, w = 0;
    auto force = [&](double vxh, double wh, double& fx, double& tq) {
        const double u = vxh + sl.a * wh;  // slip
        const double ft = -sl.gs * u;
        fx = ft;
        tq = sl.a * ft;
    };
    double fx = 0, tq = 0;
    force(vx, w, fx, tq);
    const auto n = std::llround(T / dt);
    for (long long k = 0; k < n; ++k) {
        const double vxh = vx + 0.5 * dt * fx / sl.m, wh = w + 0.5 * dt * tq / sl.I;
        force(vxh, wh, fx, tq);
        vx = vxh + 0.5 * dt * fx / sl.m;
        w = wh + 0.5 * dt * tq / sl.I;
    }
    return vx;
}

}  // namespace

// Constant gravity, no contact: velocity Verlet integrates a quadratic trajectory exactly, so there
// is no order to measure, only rounding.
TEST(Accuracy, FreeFlightUnderGravityIsExact) {
    const auto s = test::paper_scene();
    for (double dt : {1e-4 * kTau, 1e-3 * kTau, 1e-2 * kTau}) {
        physics::World w = test::empty_world(s, s.gravity);
        const auto gp = physics::grain_props(s, s.grains.diameter);
        const double vx0 = 0.3, vy0 = 0.8;
        physics::Config c = w.config();
        c.dt = dt;
        physics::World ww(c);
        ww.grains.add(0, 0, 0, vx0, vy0, gp.r, gp.m, gp.I, 0);
        ww.compute_forces();
        for (int k = 0; k < 2000; ++k) ww.step();
        const double t = 2000 * dt;
        EXPECT_NEAR(ww.grains.x[0], vx0 * t, 1e-12 * std::abs(vx0 * t)) << "dt " << dt;
        const double y = vy0 * t - 0.5 * s.gravity * t * t;
        EXPECT_NEAR(ww.grains.y[0], y, 1e-11 * std::abs(y) + 1e-15) << "dt " << dt;
        EXPECT_NEAR(ww.grains.vy[0], vy0 - s.gravity * t, 1e-11) << "dt " << dt;
    }
}

// A two-body collision whose force is Lipschitz in the overlap and its rate (hertz_literal,
// F = delta (k delta - gamma v_n), damped): the outgoing velocity converges as dt^2.
TEST(Accuracy, DampedCollisionConvergesAtSecondOrder) {
    const auto s = test::paper_scene({"contact.normal=hertz_literal"});
    const double ref = measure::restitution_at(s, kDts.front() / 80, 1.0);
    std::vector<double> errs;
    for (double dt : kDts) errs.push_back(std::abs(measure::restitution_at(s, dt, 1.0) - ref));
    const double p = order(kDts, errs);
    std::printf("collision (hertz_literal): fitted order p = %.3f\n", p);
    EXPECT_NEAR(p, 2.0, 0.25) << "errors " << errs[0] << " " << errs[1] << " " << errs[2] << " " << errs[3];
}

// The default law (hertz, reading B) damps with gamma v_n delta^(1/2): that force is not Lipschitz
// at first touch, so its restitution does not show a clean order (docs/ACCURACY.md); what the
// report relies on is its size: within 5e-4 of the finest step up to the hard limit (1e-3 tau
// here, 9.9 steps per collision), and within 0.005 even at 2e-3 tau (4.97, refused for scenes).
TEST(Accuracy, DefaultLawRestitutionErrorIsWithinTheDocumentedBounds) {
    const auto s = test::paper_scene();
    {
        const double fine = measure::restitution_at(s, kDts.front() / 80, 1.0);
        std::vector<double> errs;
        for (double dt : kDts) errs.push_back(std::abs(measure::restitution_at(s, dt, 1.0) - fine));
        std::printf("collision (hertz, reading B): errors %.3g %.3g %.3g %.3g, fitted slope %.3f (no clean order)\n",
                    errs[0], errs[1], errs[2], errs[3], order(kDts, errs));
    }
    const double ref = measure::restitution_at(s, 5e-5 * kTau, 1.0);
    EXPECT_LT(std::abs(measure::restitution_at(s, 5e-4 * kTau, 1.0) - ref), 5e-4);
    EXPECT_LT(std::abs(measure::restitution_at(s, 1e-3 * kTau, 1.0) - ref), 5e-4);
    EXPECT_LT(std::abs(measure::restitution_at(s, 2e-3 * kTau, 1.0) - ref), 5e-3);
}

// The undamped gas of the accuracy study lives in its own 35.2 d box, whatever the scene's
// channel: on the paper's 24 d scene it used to stop at step 1 (a grain outside the channel's
// container). Its energy is conserved by the physics; velocity Verlet's error over 0.01 s of
// collisions at dt = 5e-5 tau (about 200 steps per collision) is far below the 1e-3 that
// docs/ACCURACY.md takes as the criterion (it reports 3.5e-6 over 0.05 s at this step).
TEST(Accuracy, GasDriftRunsInItsOwnBoxOnANarrowChannel) {
    const auto s = test::paper_scene();
    ASSERT_LT(s.channel.width, 16 * 2.2 * s.grains.diameter);
    double drift = 1;
    ASSERT_NO_THROW(drift = measure::gas_energy_drift(s, 5e-5 * kTau, 0.01));
    EXPECT_LT(std::abs(drift), 1e-3);
}

// A trajectory under a velocity-dependent force (viscous sliding on a wall): the engine with the
// predicted velocity converges as dt^2 against the analytic solution; the naive half-step
// evaluation only as dt^1.
TEST(Accuracy, ViscousSlidingConvergesAtSecondOrderAndNaiveAtFirst) {
    const auto s = test::paper_scene();
    const Slide sl = slide_of(s);
    ASSERT_LT(s.contact.gamma_s * sl.vx0, s.contact.mu * sl.m * s.gravity);  // below the Coulomb cap
    const double T = 2 / sl.lambda();
    std::vector<double> e_engine, e_naive;
    for (double dt : kDts) {
        const double T_steps = static_cast<double>(std::llround(T / dt)) * dt;
        e_engine.push_back(std::abs(engine_slide(s, dt, T) - sl.vx(T_steps)));
        e_naive.push_back(std::abs(naive_slide(sl, dt, T) - sl.vx(T_steps)));
    }
    std::printf("viscous slide: fitted order engine p = %.3f, naive half-step p = %.3f\n", order(kDts, e_engine),
                order(kDts, e_naive));
    EXPECT_NEAR(order(kDts, e_engine), 2.0, 0.25)
        << "errors " << e_engine[0] << " " << e_engine[1] << " " << e_engine[2] << " " << e_engine[3];
    EXPECT_NEAR(order(kDts, e_naive), 1.0, 0.25)
        << "errors " << e_naive[0] << " " << e_naive[1] << " " << e_naive[2] << " " << e_naive[3];
    EXPECT_LT(e_engine.back(), 0.1 * e_naive.back());
}

// The same slide with numerics.integrator = "symplectic_euler": its viscous force from the current
// velocity (no prediction) and its one kick per step make it first order (integrate.hpp).
TEST(Accuracy, ViscousSlidingWithSymplecticEulerConvergesAtFirstOrder) {
    const auto s = test::paper_scene({"numerics.integrator=symplectic_euler"});
    const Slide sl = slide_of(s);
    const double T = 2 / sl.lambda();
    std::vector<double> e;
    for (double dt : kDts) {
        const double T_steps = static_cast<double>(std::llround(T / dt)) * dt;
        e.push_back(std::abs(engine_slide(s, dt, T) - sl.vx(T_steps)));
    }
    std::printf("viscous slide, symplectic Euler: fitted order p = %.3f\n", order(kDts, e));
    // As the test above: +-0.25 about the scheme's order tells 1 from 2.
    EXPECT_NEAR(order(kDts, e), 1.0, 0.25) << "errors " << e[0] << " " << e[1] << " " << e[2] << " " << e[3];
}

// hertz_literal's Lipschitz force with symplectic Euler: the restitution shows no clean order
// (measured errors 3e-6 to 1.6e-5 against fine-step Verlet over kDts, scattered, against Verlet's
// clean second order above): between contacts the scheme's velocity is the leapfrog's half-step
// velocity, exact in free flight, so what remains is the damping's lag and where the contact
// starts and ends between steps (test_integrator.cpp). The bound 1e-4 is ten times the scatter;
// a lost damping or a doubled kick moves e by more than 1e-2.
TEST(Accuracy, DampedCollisionWithSymplecticEulerIsCloseToTheReference) {
    const auto s = test::paper_scene({"contact.normal=hertz_literal", "numerics.integrator=symplectic_euler"});
    const auto sv = test::paper_scene({"contact.normal=hertz_literal"});
    const double ref = measure::restitution_at(sv, kDts.front() / 80, 1.0);  // fine-step Verlet
    for (double dt : kDts) EXPECT_NEAR(measure::restitution_at(s, dt, 1.0), ref, 1e-4) << "dt " << dt;
}

// The guard (docs/ACCURACY.md): configure() refuses fewer than 8 steps per collision, and
// dt_warning() warns from 8 up to 15; the estimate is the shortest of the grain-grain and
// grain-wall collisions at the largest expected impact speed (physics::derive).
TEST(Accuracy, GuardRefusesAndWarnsExactlyAtTheDocumentedThresholds) {
    // gamma_s a tenth of the paper's, so that only the steps-per-collision limits bind here; the
    // tangential bound is checked below with the paper's laws.
    const auto base = test::paper_scene({"contact.gamma_s={reduced=4}"});
    physics::Config c0 = physics::configure(base);
    const physics::Derived d = physics::derive(base, c0);
    const double tc = std::min(d.collision_time, d.wall_collision_time);
    auto at = [&](double steps) {
        scene::Scene s = base;
        s.dt = tc / steps;
        return s;
    };
    const double eps = 1e-6;
    EXPECT_THROW(physics::configure(at(8 * (1 - eps))), scene::SceneError);
    EXPECT_NO_THROW(physics::configure(at(8 * (1 + eps))));
    EXPECT_NE(physics::dt_warning(at(8 * (1 + eps))), "");
    EXPECT_NE(physics::dt_warning(at(15 * (1 - eps))), "");
    EXPECT_EQ(physics::dt_warning(at(15 * (1 + eps))), "");
    EXPECT_EQ(physics::dt_warning(base), "");  // the paper's dt, 199 steps per collision
    try {
        physics::configure(at(7));
        FAIL() << "dt at 7 steps per collision accepted";
    } catch (const scene::SceneError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("time.dt"), std::string::npos) << m;
        EXPECT_NE(m.find("at least 8 steps"), std::string::npos) << m;
    }
    const std::string w = physics::dt_warning(at(10));
    EXPECT_NE(w.find("recommended dt <="), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << "one line: " << w;
    // In the paper's units: 1.5e-3 tau (6.6 steps) is refused, 5e-4 tau (19.9) runs without a
    // warning; 1e-3 tau (9.93 steps) passes the collision limit with a warning but is refused by
    // the tangential dashpot's packing bound, dt < 1 / (gamma_s (1/m + 12 r^2/I)) = 8.06e-4 tau.
    const auto paper = test::paper_scene();
    auto tau_dt = [&](double r) {
        scene::Scene s = paper;
        s.dt = r * kTau;
        return s;
    };
    EXPECT_NE(physics::dt_warning(tau_dt(1e-3)), "");
    try {
        physics::configure(tau_dt(1e-3));
        FAIL() << "1e-3 tau accepted";
    } catch (const scene::SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("gamma_s"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(physics::configure(tau_dt(7.9e-4)));
    EXPECT_THROW(physics::configure(tau_dt(8.2e-4)), scene::SceneError);
    EXPECT_THROW(physics::configure(tau_dt(1.5e-3)), scene::SceneError);
    EXPECT_NO_THROW(physics::configure(tau_dt(5e-4)));
    EXPECT_EQ(physics::dt_warning(tau_dt(5e-4)), "");
}

TEST(Accuracy, DtListInTauOrSeconds) {
    const auto v = measure::parse_dt_list("1e-4, 5e-5,3e-6s", 0.02);
    ASSERT_EQ(v.size(), 3u);
    EXPECT_DOUBLE_EQ(v[0], 1e-6);
    EXPECT_DOUBLE_EQ(v[1], 2e-6);
    EXPECT_DOUBLE_EQ(v[2], 3e-6);
    EXPECT_THROW(measure::parse_dt_list("1e-4,x", 0.02), std::invalid_argument);
    EXPECT_THROW(measure::parse_dt_list("-1e-4", 0.02), std::invalid_argument);
    EXPECT_THROW(measure::parse_dt_list("", 0.02), std::invalid_argument);
}
