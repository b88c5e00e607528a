// The onset detector on synthetic timeseries whose onset is known by construction.
#include <gtest/gtest.h>

#include "measure/onset.hpp"

using namespace granflow::measure;

namespace {
// Inflow 2000/s. Filling: n rises at 2000/s until the first exit at t_exit; then steady (n flat,
// outflow = inflow) until t_dense, after which n rises at `rise` per second and the outflow drops
// to 2000 - rise. Window contacts step from 0.5 to 2 at t_dense + 0.1.
OnsetResult detect(double t_exit, double t_dense, double rise) {
    OnsetDetector d(2000);
    for (int k = 0; k <= 400; ++k) {
        const double t = 0.01 * k;
        OnsetPoint p;
        p.t = t;
        const double n_fill = 2000 * std::min(t, t_exit);
        p.n_channel = n_fill + (t > t_dense ? rise * (t - t_dense) : 0.0);
        p.outflow_rate = t < t_exit ? 0 : (t > t_dense ? 2000 - rise : 2000);
        p.window_contacts = t > t_dense + 0.1 ? 2.0 : 0.5;
        d.add(p, t >= t_exit);
    }
    return d.result();
}
}  // namespace

TEST(Onset, FindsTheStartOfSustainedAccumulation) {
    const auto r = detect(0.35, 2.2, 800);
    ASSERT_TRUE(r.onset.has_value());
    // The first window that passes starts where its least-squares slope of a kinked line reaches
    // 200/s (10% of the inflow): a little before the kink, at most one window (0.5 s) early.
    EXPECT_GT(*r.onset, 2.2 - 0.5);
    EXPECT_LE(*r.onset, 2.2 + 0.01);
    ASSERT_TRUE(r.contacts_crossing.has_value());
    // The 0.05 s running mean of a step from 0.5 to 2 passes 1.2 within 0.05 s of the step.
    EXPECT_NEAR(*r.contacts_crossing, 2.3, 0.05);
}

TEST(Onset, NoOnsetInASteadyDiluteFlowOrWhileFilling) {
    const auto r = detect(0.35, 99, 800);  // never dense: filling then flat
    EXPECT_FALSE(r.onset.has_value());
    EXPECT_FALSE(r.contacts_crossing.has_value());
    // A slow drift below the rise threshold (5% of the inflow) is not an onset either.
    EXPECT_FALSE(detect(0.35, 1.0, 100).onset.has_value());
}
