// Binary collisions with the engine against analytic and independently computed references.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "physics/config.hpp"
#include "helpers.hpp"
#include "physics/laws.hpp"
#include "physics/restitution.hpp"

using namespace granflow;

namespace {

// An independent reference for the restitution of reading B, written from MODEL.md's formula
// directly (reduced units: d = m = g = 1, reduced mass 1/2, impact speed 10.10 for 1 m/s):
// x'' = -(k x^1.5 + gamma x^0.5 x') / mu_eff with the force clipped at 0, by midpoint (RK2) steps
// of 1e-7 tau, far below the 0.016 tau collision. Shares no code with the engine.
double reference_restitution_B(double v0) {
    const double k = 1e5, gam = 80, mu_eff = 0.5, h = 1e-7;
    double x = 0, u = v0;  // overlap and its rate
    auto acc = [&](double xx, double uu) {
        if (xx <= 0) return 0.0;
        double f = k * std::pow(xx, 1.5) + gam * uu * std::sqrt(xx);
        return -std::max(f, 0.0) / mu_eff;
    };
    do {
        const double xm = x + 0.5 * h * u, um = u + 0.5 * h * acc(x, u);
        x += h * um;
        u += h * acc(xm, um);
    } while (x > 0);
    return -u / v0;
}

}  // namespace

TEST(Collision, UndampedHertzDurationMatchesAnalytic) {
    auto s = test::paper_scene({"contact.gamma_n=0", "contact.gamma_s=0", "contact.mu=0"});
    auto cfg = physics::configure(s);
    for (double v : {0.1, 1.0, 3.0}) {
        const auto res = physics::grain_collision(s, cfg, v);
        // Hertz: t_c = 2.9432 delta_max / v, delta_max = (5 m_eff v^2 / (4 k))^(2/5), m_eff = m/2
        // (Johnson, Contact Mechanics, sec. 11.2), written out here rather than taken from the
        // code.
        const double m_eff = s.grains.mass / 2;
        const double dmax = std::pow(5 * m_eff * v * v / (4 * s.contact.k_n), 0.4);
        const double tc = 2.9432 * dmax / v;
        // The engine resolves contact in whole steps: the measured duration is short by up to
        // 2 dt (first and last step in contact), and the collision spans > 200 steps here.
        EXPECT_NEAR(res.duration, tc, 2.5 * s.dt) << "v = " << v;
        EXPECT_NEAR(res.max_overlap, dmax, 1e-3 * dmax) << "v = " << v;
        // Undamped: energy comes back whole, to the O((dt/t_c)^2) error of Verlet.
        EXPECT_NEAR(res.restitution, 1.0, 1e-4) << "v = " << v;
    }
}

TEST(Collision, RestitutionReadingBMatchesReferenceAndPaper) {
    auto s = test::paper_scene();
    auto cfg = physics::configure(s);
    const auto res = physics::grain_collision(s, cfg, 1.0);
    const double ref = reference_restitution_B(1.0 / std::sqrt(s.gravity * s.grains.diameter));
    // The engine's Verlet at ~310 steps per collision against an RK2 reference at 1.6e5 steps:
    // both errors are O(h^2) and below 1e-4 here; the 0.002 allows for when the engine stops
    // (at the first step with zero overlap) against the reference's exact crossing.
    EXPECT_NEAR(res.restitution, ref, 2e-3);
    // The paper's stated 0.82 and MODEL.md's 0.827 (issue: 0.83 +- 0.01).
    EXPECT_NEAR(res.restitution, 0.83, 0.01);
    // MODEL.md: under B the restitution depends on speed: about 0.89 at 0.1 m/s, 0.80 at 2 m/s.
    EXPECT_NEAR(physics::grain_collision(s, cfg, 0.1).restitution, 0.89, 0.015);
    EXPECT_NEAR(physics::grain_collision(s, cfg, 2.0).restitution, 0.80, 0.015);
}

TEST(Collision, LinearLawRestitutionIsAnalytic) {
    // Linear spring-dashpot without the clip: e = exp(-pi beta / sqrt(w0^2 - beta^2)),
    // w0^2 = k / m_eff, beta = gamma / (2 m_eff) (any mechanics text, damped oscillator). The clip
    // (no attraction) ends the contact where k x = gamma |x'|, slightly before x = 0, which gives a
    // larger e; for the damping here the difference is a few percent, so we bound from below.
    auto s = test::paper_scene({"contact.normal=linear"});
    auto cfg = physics::configure(s);
    const double m_eff = s.grains.mass / 2, w0 = std::sqrt(s.contact.k_n / m_eff);
    const double beta = s.contact.gamma_n / (2 * m_eff);
    const double e_lin = std::exp(-M_PI * beta / std::sqrt(w0 * w0 - beta * beta));
    const auto res = physics::grain_collision(s, cfg, 1.0);
    EXPECT_GT(res.restitution, e_lin);
    EXPECT_LT(res.restitution, e_lin + 0.05);
    // MODEL.md's table gives 0.57 for this law (unclipped); our clipped value is larger.
    EXPECT_NEAR(e_lin, 0.57, 0.01);
}

TEST(Collision, WallRestitutionHitsTarget) {
    for (double e : {0.5, 0.83, 0.95}) {
        auto s = test::paper_scene({"wall.restitution=" + std::to_string(e)});
        auto cfg = physics::configure(s);
        const auto res = physics::wall_collision(s, cfg, 1.0);
        // The damping is solved with RK4 and replayed with the engine's Verlet (~200 steps per
        // collision): they agree to the engine's step error, well inside 0.005.
        EXPECT_NEAR(res.restitution, e, 5e-3) << "target " << e;
    }
}

// A linear wall stops a grain within its radius only below v* = r sqrt(k_w / m) (undamped
// maximum overlap v sqrt(m / k_w); damping only shortens it): at half of v* the collision is
// resolved, at twice v* the grain passes the wall line and the result says so instead of
// reporting a restitution.
TEST(Collision, WallCollisionBeyondTheSpringIsNotResolved) {
    const auto s = test::paper_scene();
    const auto cfg = physics::configure(s);
    const auto gp = physics::grain_props(s, s.grains.diameter);
    const double v_star = gp.r * std::sqrt(cfg.laws.wall_k / gp.m);
    const auto slow = physics::wall_collision(s, cfg, 0.5 * v_star);
    EXPECT_TRUE(slow.resolved);
    EXPECT_LT(slow.max_overlap, gp.r);
    const auto fast = physics::wall_collision(s, cfg, 2.0 * v_star);
    EXPECT_FALSE(fast.resolved);
    EXPECT_TRUE(physics::grain_collision(s, cfg, 1.0).resolved);
}

TEST(Collision, CollisionTimeFormulaLimits) {
    // Linear spring: half a period, pi sqrt(m/k), independent of speed.
    EXPECT_NEAR(physics::collision_time(1.0, 4.0, 1.0, 0.3), M_PI / 2, 1e-12);
    EXPECT_NEAR(physics::collision_time(1.0, 4.0, 1.0, 7.0), M_PI / 2, 1e-12);
    // Hertz constant 2.9432 (Johnson 11.2).
    const double dmax = std::pow(5.0 / 4.0, 0.4);
    EXPECT_NEAR(physics::collision_time(1.5, 1.0, 1.0, 1.0), 2.9432 * dmax, 1e-4);
}

// The speeds at which undamped collisions reach kValidOverlap d, against the analytic maximum
// overlap of an undamped spring F = k delta^p (energy conservation, laws.hpp collision_time:
// delta_max = ((p+1) m_eff v^2 / (2k))^(1/(p+1)), so v = sqrt(2 k delta^(p+1) / ((p+1) m_eff)),
// written out here): Hertz p = 3/2 grain on grain (m_eff = m/2), the linear wall p = 1 (m_eff =
// m). The engine's maximum overlap is within 1e-3 of the analytic one at > 200 steps per
// collision (UndampedHertzDurationMatchesAnalytic), and v goes as delta^((p+1)/2), so 2e-3 in v.
TEST(Collision, ValidSpeedsMatchAnalyticUndampedSprings) {
    auto s = test::paper_scene({"contact.gamma_n=0", "contact.gamma_s=0", "contact.mu=0", "wall.gamma=0"});
    auto cfg = physics::configure(s);
    ASSERT_EQ(cfg.laws.wall_gamma, 0.0);
    const double limit = physics::kValidOverlap * s.grains.diameter;
    const double m = s.grains.mass;
    const double v_grain = std::sqrt(2 * s.contact.k_n * std::pow(limit, 2.5) / (2.5 * m / 2));
    const double v_wall = std::sqrt(2 * s.wall.k_n * std::pow(limit, 2.0) / (2.0 * m));
    const auto v = physics::valid_speeds(s, cfg);
    EXPECT_NEAR(v.grain, v_grain, 2e-3 * v_grain);
    EXPECT_NEAR(v.wall, v_wall, 2e-3 * v_wall);
    // Below both: no warning; above either: a warning naming the overlap reached.
    EXPECT_EQ(physics::overlap_warning(s, cfg, 0.9 * std::min(v_grain, v_wall)), "");
    const double fast = 1.1 * std::max(v_grain, v_wall);
    const std::string w = physics::overlap_warning(s, cfg, fast);
    const double dmax = std::pow(2.5 * (m / 2) * fast * fast / (2 * s.contact.k_n), 0.4);
    char expect[64];
    std::snprintf(expect, sizeof expect, "maximum overlap of %.4g d grain on grain", dmax / s.grains.diameter);
    EXPECT_NE(w.find(expect), std::string::npos) << w;
}

// The case: at 50 m/s the paper's laws let the grains nearly pass through each other
// (0.9975 d) and the wall does not stop the grain; both are named in the warning.
TEST(Collision, OverlapWarningAtFiftyMetresPerSecond) {
    const auto s = test::paper_scene();
    const auto cfg = physics::configure(s);
    const std::string w = physics::overlap_warning(s, cfg, 50.0);
    EXPECT_NE(w.find("0.9975 d grain on grain"), std::string::npos) << w;
    EXPECT_NE(w.find("d (not stopped) grain on wall"), std::string::npos) << w;
    EXPECT_EQ(physics::overlap_warning(s, cfg, 1.0), "");  // 0.049 d at 1 m/s
}

// The numerics choices (numerics.precision, numerics.fma; docs/ACCURACY.md "Numerics choices")
// against the same references as the double formula: the restitution of reading B at 1 m/s
// within the 2e-3 of RestitutionReadingBMatchesReferenceAndPaper of the independent RK2 reference,
// and near the double formula's own value. Bounds on the difference to double: fma rounds fewer
// times (each step's force moves by ~1e-16 relative, and over the ~310 steps of the collision the
// outgoing speed by ~310 x 1e-16 ~ 3e-14): 1e-12. Mixed rounds each step's force to float
// (relative ~1e-7; the overlap delta = r_i + r_j - |d|, of up to ~2e-3 d at 1 m/s, carries an
// absolute error of ~6e-8 d, so a relative ~3e-5 near the peak and more at the contact's ends,
// where the force is small); the restitution integrates these errors over ~310 steps, partly
// cancelling: 1e-4 bounds a systematic error of 3e-5 relative over the whole contact.
TEST(Collision, RestitutionUnderEachNumericsChoice) {
    auto s = test::paper_scene();
    const auto base = physics::configure(s);
    const double e_double = physics::grain_collision(s, base, 1.0).restitution;
    const double ref = reference_restitution_B(1.0 / std::sqrt(s.gravity * s.grains.diameter));
    for (auto [mixed, fma] : {std::pair{false, true}, std::pair{true, false}, std::pair{true, true}}) {
        auto cfg = base;
        cfg.mixed = mixed;
        cfg.fma = fma;
        const double e = physics::grain_collision(s, cfg, 1.0).restitution;
        const std::string name = std::string(mixed ? "mixed" : "double") + (fma ? "+fma" : "");
        EXPECT_NEAR(e, ref, 2e-3) << name;
        EXPECT_NEAR(e, e_double, mixed ? 1e-4 : 1e-12) << name;
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g", e - e_double);
        RecordProperty("restitution_minus_double_" + name, buf);
        std::printf("restitution at 1 m/s, %s: %.9f (double %.9f, difference %.3g; RK2 reference %.6f)\n",
                    name.c_str(), e, e_double, e - e_double, ref);
    }
}
