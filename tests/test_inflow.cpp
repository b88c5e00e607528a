// The inflow's arrival choices (inflow.arrivals, inflow.speed_spread; physics/sources.hpp): the
// Sources are driven by setting the world's clock and calling after_step, with each arrival taken
// out of the world after it is recorded, so that the band never blocks and no arrival is dropped.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "helpers.hpp"
#include "physics/sources.hpp"

using namespace granflow;

namespace {

struct Arrival {
    double t, vy;
};

// Every arrival up to `until`, the clock advanced in steps of dt.
std::vector<Arrival> arrivals(const scene::Scene& s, double until, double dt, std::uint64_t& dropped) {
    physics::World w(physics::configure(s));
    physics::Sources src(s, w);
    std::vector<Arrival> out;
    const long steps = std::lround(until / dt);
    for (long k = 1; k <= steps; ++k) {
        w.time = static_cast<double>(k) * dt;
        src.after_step(w);
        while (w.grains.size() > 0) {
            out.push_back({w.grains.t_insert[0], w.grains.vy[0]});
            w.grains.swap_remove(0);
        }
    }
    dropped = src.dropped();
    return out;
}

}  // namespace

// A regular stream: the k-th arrival is due at k / rate, so by t there are floor(rate t) of them,
// each inserted at the first clock tick at or after its time (here ticks of dt = 1e-5 s, so its
// insertion time lies in [k / rate, k / rate + dt)).
TEST(Inflow, RegularArrivalsAreEvenlySpaced) {
    const double rate = 2000, until = 0.5, dt = 1e-5;
    const scene::Scene s = test::paper_scene({"inflow.rate=2000", "inflow.speed=0.4", "inflow.arrivals=\"regular\""});
    std::uint64_t dropped = 0;
    const auto a = arrivals(s, until, dt, dropped);
    EXPECT_EQ(dropped, 0u);
    const double want = std::floor(rate * until);
    EXPECT_LE(std::abs(static_cast<double>(a.size()) - want), 1.0) << a.size();
    for (std::size_t k = 0; k < a.size(); ++k) {
        const double due = static_cast<double>(k + 1) / rate;
        // 1e-9 s: the sum of k gaps of 1/rate drifts from k / rate by rounding only (~1e-13 s).
        EXPECT_GE(a[k].t, due - 1e-9) << k;
        EXPECT_LT(a[k].t, due + dt + 1e-9) << k;
    }
    // Poisson arrivals (the default) on the same clock are not evenly spaced: their gaps spread
    // (an exponential's standard deviation is its mean, 1/rate = 5e-4 s).
    const auto p = arrivals(test::paper_scene({"inflow.rate=2000", "inflow.speed=0.4"}), until, dt, dropped);
    double big = 0;
    for (std::size_t k = 1; k < p.size(); ++k) big = std::max(big, p[k].t - p[k - 1].t);
    EXPECT_GT(big, 3 / rate);  // P(no gap above 3/rate in ~1000) = (1 - e^-3)^1000 ~ 1e-22
}

// Each arrival's downward speed is uniform in [v - s, v + s]: mean v, variance s^2 / 3. The
// tolerances are 5 standard errors of the sample mean, s / sqrt(3 n), and of the sample variance,
// sqrt((mu4 - sigma^4) / n) with mu4 = s^4 / 5 and sigma^4 = s^4 / 9 for the uniform law.
TEST(Inflow, SpeedSpreadIsUniformAroundTheSpeed) {
    const double v = 0.4, sp = 0.3;
    const scene::Scene s = test::paper_scene({"inflow.rate=2000", "inflow.speed=0.4", "inflow.speed_spread=0.3"});
    std::uint64_t dropped = 0;
    const auto a = arrivals(s, 5.0, 1e-4, dropped);
    const double n = static_cast<double>(a.size());
    ASSERT_GT(n, 9000);
    double sum = 0, lo = 1e9, hi = -1e9;
    for (const Arrival& x : a) {
        sum += -x.vy;
        lo = std::min(lo, -x.vy);
        hi = std::max(hi, -x.vy);
    }
    const double mean = sum / n;
    double var = 0;
    for (const Arrival& x : a) var += (-x.vy - mean) * (-x.vy - mean);
    var /= n - 1;
    EXPECT_NEAR(mean, v, 5 * sp / std::sqrt(3 * n));
    EXPECT_NEAR(var, sp * sp / 3, 5 * sp * sp * std::sqrt((1.0 / 5 - 1.0 / 9) / n));
    EXPECT_GE(lo, v - sp);
    EXPECT_LE(hi, v + sp);
    // Without the spread every arrival has the speed itself.
    for (const Arrival& x : arrivals(test::paper_scene({"inflow.rate=2000", "inflow.speed=0.4"}), 0.1, 1e-4, dropped))
        EXPECT_EQ(x.vy, -v);
}

// A spread above the speed would start some grains upwards: refused, naming the key.
TEST(Inflow, SpeedSpreadAboveTheSpeedIsRefused) {
    try {
        test::paper_scene({"inflow.rate=2000", "inflow.speed=0.4", "inflow.speed_spread=0.5"});
        ADD_FAILURE() << "accepted";
    } catch (const scene::SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("inflow.speed_spread = 0.5: must be in [0, inflow.speed] = [0, 0.4]"),
                  std::string::npos)
            << e.what();
    }
}
