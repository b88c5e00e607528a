// The window observables (measure/observables.hpp): the packing fraction and the contact gap,
// each against values the test computes itself from the grains it places.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "measure/observables.hpp"
#include "physics/sources.hpp"

using namespace granflow;

namespace {

constexpr double d = 0.002;  // reference diameter, m
constexpr double m = 1e-6;   // reference mass, kg

void put(physics::Grains& g, double x, double y, double r = d / 2) {
    g.add(static_cast<std::uint64_t>(g.size()), x, y, 0, 0, r, m, 0.4 * m * r * r, 0);
}

// The window contact number and <sin^2> by their definition, with a plain double loop over all
// grains (no candidate pruning): the reference the gap and the gap = 0 default are checked against.
struct Ref {
    double contacts, sin2;
};
Ref reference(const physics::Grains& g, const physics::Rect& w, double gap) {
    long c = 0, distinct = 0;
    double s2 = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
        if (!w.contains(g.x[i], g.y[i])) continue;
        for (std::size_t j = 0; j < g.size(); ++j) {
            if (j == i) continue;
            const double dx = g.x[i] - g.x[j], dy = g.y[i] - g.y[j];
            const double dist = std::sqrt(dx * dx + dy * dy);
            if (dist >= g.r[i] + g.r[j] + gap) continue;
            ++c;
            if (w.contains(g.x[j], g.y[j]) && j < i) continue;
            ++distinct;
            s2 += dy * dy / (dist * dist);
        }
    }
    int n = 0;
    for (std::size_t i = 0; i < g.size(); ++i) n += w.contains(g.x[i], g.y[i]);
    return {static_cast<double>(c) / n, s2 / static_cast<double>(distinct)};
}

}  // namespace

// A square lattice of spacing d tiling the window exactly: each grain's cell is d^2 and holds a
// disk of area pi d^2 / 4, so the area fraction is pi / 4 (and the density 1 per d^2).
TEST(Observables, PackingOfASquareLatticeIsPiOverFour) {
    physics::Grains g;
    const physics::Rect w{0, 0, 10 * d, 8 * d};
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 8; ++j) put(g, (i + 0.5) * d, (j + 0.5) * d);
    put(g, 10.5 * d, 0.5 * d);  // outside the window: not counted
    const auto st = measure::window_stats(g, w, d / 2, d, m);
    EXPECT_EQ(st.n, 80);
    // Tolerance: a sum of 80 products of doubles, relative error a few 1e-16 per term.
    EXPECT_NEAR(st.packing, M_PI / 4, 1e-13);
    EXPECT_NEAR(st.density, 1.0, 1e-13);
}

// Grains of different radii, counted by centre: a grain whose centre is inside counts whole, one
// whose centre is outside not at all, though its disk reaches in.
TEST(Observables, PackingCountsWholeDisksByCentre) {
    physics::Grains g;
    const physics::Rect w{0, 0, 4 * d, 3 * d};
    put(g, 1 * d, 1 * d, 0.45 * d);
    put(g, 3 * d, 1.5 * d, 0.55 * d);
    put(g, 3.9 * d, 2.9 * d, 0.5 * d);    // centre inside, disk reaching out: whole
    put(g, 4.2 * d, 1 * d, 0.5 * d);      // centre outside, disk reaching in: not at all
    const double area = 4 * d * 3 * d;
    const double want = M_PI * d * d * (0.45 * 0.45 + 0.55 * 0.55 + 0.5 * 0.5) / area;
    const auto st = measure::window_stats(g, w, 0.55 * d, d, m);
    EXPECT_EQ(st.n, 3);
    EXPECT_NEAR(st.packing, want, 1e-15);  // three terms: rounding only
}

// Isolated pairs at known surface gaps (centre distance - d), each pair 3 d from the next: a gap
// counts exactly the pairs closer than r_i + r_j + gap, and gap = 0 only the overlapping one.
TEST(Observables, ContactGapCountsThePairsWithinTheGap) {
    physics::Grains g;
    const physics::Rect w{0, 0, 20 * d, 10 * d};
    const std::vector<double> gaps = {-0.01 * d, 0.01 * d, 0.03 * d, 0.049 * d, 0.051 * d, 0.2 * d};
    for (std::size_t k = 0; k < gaps.size(); ++k) {
        const double kk = static_cast<double>(k);
        const double x = (2 + 3.0 * kk) * d, y = 5 * d, a = 0.3 * kk, dist = d + gaps[k];
        put(g, x, y);
        put(g, x + dist * std::cos(a), y + dist * std::sin(a));
    }
    const int n = static_cast<int>(g.size());
    for (double gap : {0.0, 0.02 * d, 0.05 * d, 0.1 * d, 0.3 * d}) {
        int pairs = 0;
        for (double s : gaps) pairs += s < gap;
        const auto st = measure::window_stats(g, w, d / 2, d, m, gap);
        // Each pair counts for both of its grains (all are in the window).
        EXPECT_DOUBLE_EQ(st.contacts, 2.0 * pairs / n) << "gap " << gap / d << " d";
        const Ref ref = reference(g, w, gap);
        EXPECT_DOUBLE_EQ(st.contacts, ref.contacts) << "gap " << gap / d << " d";
        if (pairs > 0) {
            // <sin^2> over the counted pairs, pair k at angle 0.3 k: tolerance for rounding only.
            double want = 0;
            for (std::size_t k = 0; k < gaps.size(); ++k)
                if (gaps[k] < gap) want += std::pow(std::sin(0.3 * static_cast<double>(k)), 2);
            EXPECT_NEAR(st.sin2, want / pairs, 1e-14) << "gap " << gap / d << " d";
        } else {
            EXPECT_TRUE(std::isnan(st.sin2));
        }
    }
}

// gap = 0 (the default) is the definition without a gap, bit for bit, on a random packing with
// many overlapping pairs and grains outside the window.
TEST(Observables, ZeroGapIsTheOverlapCount) {
    physics::Grains g;
    physics::Rng rng(7);
    const physics::Rect w{2 * d, 2 * d, 11.5 * d, 10 * d};
    for (int k = 0; k < 400; ++k) {
        const double r = d / 2 * rng.uniform(0.9, 1.1);
        put(g, rng.uniform(0, 14 * d), rng.uniform(0, 12 * d), r);
    }
    const auto a = measure::window_stats(g, w, 0.55 * d, d, m);
    const auto b = measure::window_stats(g, w, 0.55 * d, d, m, 0.0);
    EXPECT_EQ(a.contacts, b.contacts);
    EXPECT_EQ(a.sin2, b.sin2);
    const Ref ref = reference(g, w, 0);
    EXPECT_GT(a.contacts, 1);  // the packing is dense enough to test something
    EXPECT_DOUBLE_EQ(a.contacts, ref.contacts);
    EXPECT_NEAR(a.sin2, ref.sin2, 1e-14);  // sums in another order: rounding only
    // And a gap counts at least as many.
    EXPECT_GE(measure::window_stats(g, w, 0.55 * d, d, m, 0.05 * d).contacts, a.contacts);
}
