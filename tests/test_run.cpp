// Whole runs: inflow statistics, sink, determinism of the logs.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "helpers.hpp"
#include "measure/logs.hpp"
#include "measure/run.hpp"
#include "physics/config.hpp"
#include "physics/sources.hpp"

using namespace granflow;
namespace fs = std::filesystem;

namespace {

using test::slurp;

std::string fresh_dir(const std::string& name) {
    return test::fresh_dir("test_" + name);
}

// A short, coarse-stepped version of the paper's scene (dt = 2e-4 tau still gives ~68 steps per
// collision) so that whole runs fit in a test.
scene::Scene short_scene(double until, std::uint64_t seed, std::vector<std::string> extra = {}) {
    std::vector<std::string> sets = {"inflow.rate=2000", "inflow.speed=0.4", "run.seed=" + std::to_string(seed),
                                     "output.interval=0.005"};
    sets.insert(sets.end(), extra.begin(), extra.end());
    return scene::parse_scene(test::paper_text("dt = { reduced = 2e-4 }\nuntil = " + std::to_string(until) + "\n"),
                              "short.toml", sets);
}

}  // namespace

TEST(Run, InflowCountWithinPoissonBounds) {
    // Arrivals are a Poisson process of rate 2000/s: over T = 0.25 s the count (inserted plus
    // dropped) is Poisson with mean 500, standard deviation 22.4. Four standard deviations:
    // a false failure once in ~16000 seeds; we check several seeds, each must pass.
    for (std::uint64_t seed : {1, 2, 3}) {
        auto s = short_scene(0.25, seed);
        auto cfg = physics::configure(s);
        physics::World w(cfg);
        physics::Sources src(s, w);
        w.compute_forces();
        while (w.time < 0.25 - 0.5 * s.dt) {
            w.step();
            src.after_step(w);
        }
        const double n = static_cast<double>(src.inserted() + src.dropped()), mean = 2000 * w.time;
        EXPECT_NEAR(n, mean, 4 * std::sqrt(mean)) << "seed " << seed;
        // The band holds an area fraction of ~0.16: almost every arrival finds room.
        EXPECT_LT(src.dropped(), 0.02 * n);
        // No inserted grain overlaps another grain or a wall at insertion (checked at the end for
        // the grains still in the band, which have barely moved).
        const auto& g = w.grains;
        for (std::size_t i = 0; i < g.size(); ++i) {
            EXPECT_GE(g.x[i], g.r[i] * 0.9);
            EXPECT_LE(g.x[i], s.channel.width - g.r[i] * 0.9);
        }
    }
}

TEST(Run, GrainsLeaveThroughTheOpeningAndAreCounted) {
    auto s = short_scene(0.5, 1);
    auto dir = fresh_dir("sink");
    measure::RunOptions opt;
    opt.out_dir = dir;
    auto res = measure::run_scene(s, opt);
    // The first grains fall 150 d = 0.3 m from rest-ish in sqrt(2 L / g) ~ 0.3 s: by 0.5 s many exited.
    EXPECT_GT(res.exited, 50u);
    EXPECT_EQ(res.inserted, res.exited + res.final_grains);
    // Every exit happened through the opening. The x is taken at the sink, 2 d below the floor;
    // on the way there a grain falling at >= 1 m/s drifts sideways by at most its horizontal speed
    // (well under 1 m/s) times the ~2 ms fall: below 1 d. Slack of 3 d keeps the test robust while
    // a grain passing through a floor segment (x out by >= 5 d on either side) still fails it.
    std::ifstream ex(dir + "/exits.csv");
    std::string line;
    std::getline(ex, line);
    EXPECT_EQ(line, "id,t_insert,t_exit,x_exit");
    int rows = 0;
    const double lo = (s.channel.width - s.channel.opening) / 2, hi = lo + s.channel.opening;
    while (std::getline(ex, line)) {
        double id, ti, te, x;
        ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &id, &ti, &te, &x), 4);
        EXPECT_GT(te, ti);
        EXPECT_GT(x, lo - 3 * s.grains.diameter);
        EXPECT_LT(x, hi + 3 * s.grains.diameter);
        ++rows;
    }
    EXPECT_EQ(rows, static_cast<int>(res.exited));
    // The logs exist under their final names only, and no .part file is left.
    for (auto f : {"timeseries.csv", "exits.csv", "summary.json"}) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
    for (auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".part") << e.path();
    fs::remove_all(dir);
}

TEST(Run, SameSceneAndSeedGiveBitIdenticalTimeseries) {
    auto run = [](std::uint64_t seed, const std::string& name) {
        auto dir = fresh_dir(name);
        measure::RunOptions opt;
        opt.out_dir = dir;
        measure::run_scene(short_scene(0.4, seed, {"grains.polydispersity=0.1"}), opt);
        auto text = slurp(dir + "/timeseries.csv");
        fs::remove_all(dir);
        return text;
    };
    const auto a = run(5, "det_a"), b = run(5, "det_b"), c = run(6, "det_c");
    EXPECT_GT(a.size(), 1000u);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);  // the check can fail: another seed gives other bits
}

TEST(Run, TimeseriesHasTheDocumentedColumns) {
    auto dir = fresh_dir("cols");
    measure::RunOptions opt;
    opt.out_dir = dir;
    const measure::RunResult res = measure::run_scene(short_scene(0.05, 1), opt);
    // The process's CPU time over the run: some, and no more than every core busy for its wall
    // time (plus the clocks' granularity).
    EXPECT_GT(res.cpu_seconds, 0.0);
    EXPECT_LE(res.cpu_seconds, res.wall_seconds * std::thread::hardware_concurrency() + 0.01);
    std::ifstream in(dir + "/timeseries.csv");
    std::string header;
    std::getline(in, header);
    for (auto col : {"t", "n_channel", "n_inserted", "n_exited", "outflow_rate", "window_n", "window_density",
                     "window_packing", "window_T_over_m", "window_contacts", "window_sin2", "kinetic_energy"})
        EXPECT_NE(("," + header + ",").find(std::string(",") + col + ","), std::string::npos) << col;
    auto summary = slurp(dir + "/summary.json");
    for (auto key : {"\"scene\"", "\"seed\"", "\"build_id\"", "\"steps\"", "\"wall_seconds\"",
                     "\"cpu_seconds\"", "\"grain_steps_per_second\"", "\"means\""})
        EXPECT_NE(summary.find(key), std::string::npos) << key;
    fs::remove_all(dir);
}

TEST(Run, InitialFillPlacesNonOverlappingGrainsInside) {
    struct Case {
        std::vector<std::string> sets;
        std::size_t want;  // 0: as many as fit below the height
    };
    for (const auto& c : {Case{{"fill.kind=lattice", "fill.count=500"}, 500},
                          Case{{"fill.kind=random", "fill.count=400", "grains.polydispersity=0.2"}, 400},
                          Case{{"fill.kind=lattice", "fill.height=0.02"}, 0},
                          Case{{"fill.kind=random", "fill.height=0.02"}, 0}}) {
        auto s = test::paper_scene(c.sets);
        auto cfg = physics::configure(s);
        physics::World w(cfg);
        physics::Sources src(s, w);
        const auto& g = w.grains;
        if (c.want) {
            EXPECT_EQ(g.size(), c.want);
        } else {
            EXPECT_GT(g.size(), 100u);
        }
        for (std::size_t i = 0; i < g.size(); ++i) {
            EXPECT_GE(g.x[i] - g.r[i], -1e-12);
            EXPECT_LE(g.x[i] + g.r[i], s.channel.width + 1e-12);
            EXPECT_GE(g.y[i] - g.r[i], -1e-12);
            if (!c.want) {
                EXPECT_LE(g.y[i], 0.02);
            }
            for (std::size_t j = i + 1; j < g.size(); ++j)
                EXPECT_GE(std::hypot(g.x[i] - g.x[j], g.y[i] - g.y[j]), g.r[i] + g.r[j] - 1e-12);
        }
    }
    // A fill that cannot fit is a scene error naming fill.count.
    auto s = test::paper_scene({"fill.kind=lattice", "fill.count=100000"});
    auto cfg = physics::configure(s);
    physics::World w(cfg);
    EXPECT_THROW(physics::Sources(s, w), scene::SceneError);
}

TEST(Run, StateFileRoundTripsThroughFillFile) {
    auto dir = fresh_dir("state");
    measure::RunOptions opt;
    opt.out_dir = dir;
    measure::run_scene(short_scene(0.1, 3), opt);
    // Start a scene from that state: the same grains, bit for bit (shortest round-trip text).
    auto s = test::paper_scene({"fill.kind=file", "fill.file=\"" + dir + "/state.csv\""});
    auto cfg = physics::configure(s);
    physics::World w(cfg);
    physics::Sources src(s, w);
    std::ifstream in(dir + "/state.csv");
    std::string line;
    std::getline(in, line);
    std::size_t n = 0;
    while (std::getline(in, line)) ++n;
    ASSERT_GT(n, 100u);
    ASSERT_EQ(w.grains.size(), n);
    std::ostringstream again;
    physics::write_state(again, w.grains, measure::format_double);
    EXPECT_EQ(again.str(), slurp(dir + "/state.csv"));
    // A damaged file is a scene error naming the file and line.
    {
        std::ofstream bad(dir + "/bad.csv");
        bad << physics::kStateHeader << "\n1,0.01,0.02,0,0,0,0.001,1e-6\n2,0.01,zz\n";
    }
    auto sb = test::paper_scene({"fill.kind=file", "fill.file=\"" + dir + "/bad.csv\""});
    physics::World wb(physics::configure(sb));
    try {
        physics::Sources bad_src(sb, wb);
        FAIL() << "expected an error";
    } catch (const scene::SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
    }
    fs::remove_all(dir);
}

TEST(Run, EffectsOffChangeNothingButCost) {
    auto final_state = [](std::vector<std::string> extra, bool force_spin) {
        auto s = short_scene(0.15, 4, extra);
        auto cfg = physics::configure(s);
        if (force_spin) cfg.friction = true;
        physics::World w(cfg);
        physics::Sources src(s, w);
        w.compute_forces();
        while (w.time < 0.15 - 0.5 * s.dt) {
            w.step();
            src.after_step(w);
        }
        std::ostringstream out;
        physics::write_state(out, w.grains, measure::format_double);
        return out.str();
    };
    // mu = 0 and gamma_s = 0: friction is off, so spins are not integrated. Forcing the
    // friction-and-spin code path on must give the same trajectories bit for bit (it adds exact
    // zeros), so switching the effect off is pure saving.
    const std::vector<std::string> frictionless = {"contact.mu=0", "contact.gamma_s=0"};
    EXPECT_FALSE(physics::configure(short_scene(0.1, 4, frictionless)).friction);
    const auto off = final_state(frictionless, false), on = final_state(frictionless, true);
    EXPECT_GT(off.size(), 1000u);
    EXPECT_EQ(off, on);
    EXPECT_NE(off, final_state({}, false));  // with friction the trajectories do differ

    // Observables only read the state: a run without the window gives the same final state.
    auto run_state = [](bool window) {
        auto dir = fresh_dir(window ? "win_on" : "win_off");
        measure::RunOptions opt;
        opt.out_dir = dir;
        measure::run_scene(short_scene(0.1, 2, {std::string("window.enabled=") + (window ? "true" : "false")}), opt);
        auto st = slurp(dir + "/state.csv");
        auto ts = slurp(dir + "/timeseries.csv");
        fs::remove_all(dir);
        return std::make_pair(st, ts);
    };
    const auto with = run_state(true), without = run_state(false);
    EXPECT_EQ(with.first, without.first);
    EXPECT_NE(with.second, without.second);  // the window columns differ (nan when off)
}

TEST(Run, InterruptedRunResumesBitIdentically) {
    // Uninterrupted: 0.25 s. Interrupted: a stop request at t = 0.1 s (as SIGINT would set it),
    // then resumed from the checkpoint it wrote. Logs and final state must match byte for byte.
    const std::vector<std::string> sets = {"checkpoint.interval=0.04", "grains.polydispersity=0.1"};
    auto s = short_scene(0.25, 7, sets);
    auto whole = fresh_dir("whole"), part = fresh_dir("part"), rest = fresh_dir("rest");
    {
        measure::RunOptions opt;
        opt.out_dir = whole;
        measure::run_scene(s, opt);
    }
    volatile std::sig_atomic_t stop = 0;
    {
        measure::RunOptions opt;
        opt.out_dir = part;
        opt.stop = &stop;
        opt.captures.push_back({0, {0.1}, [&](const physics::World&, const measure::Sample&) { stop = 1; }});
        const auto r = measure::run_scene(s, opt);
        EXPECT_TRUE(r.interrupted);
        ASSERT_TRUE(fs::exists(part + "/checkpoint.bin"));
        EXPECT_LT(r.steps, static_cast<std::uint64_t>(0.25 / s.dt));
    }
    {
        measure::RunOptions opt;
        opt.out_dir = rest;
        opt.resume = part + "/checkpoint.bin";
        const auto r = measure::run_scene(s, opt);
        EXPECT_FALSE(r.interrupted);
    }
    for (auto f : {"timeseries.csv", "state.csv", "exits.csv"})
        EXPECT_EQ(slurp(whole + "/" + f), slurp(rest + "/" + f)) << f;
    EXPECT_NE(slurp(whole + "/state.csv"), slurp(part + "/state.csv"));  // the interrupted state differs
    // A damaged checkpoint is a clear error, not a crash.
    {
        std::ofstream bad(part + "/bad.bin");
        bad << "GFRUN001garbage";
    }
    measure::RunOptions opt;
    opt.out_dir = fresh_dir("bad");
    opt.resume = part + "/bad.bin";
    EXPECT_THROW(measure::run_scene(s, opt), std::runtime_error);
    for (const auto& d : {whole, part, rest, opt.out_dir}) fs::remove_all(d);
}

TEST(Run, AFailedStepLeavesTheStateForInspection) {
    // A grain given an infinite speed: the step guard stops the run at the first step, and the
    // run leaves failed_state.csv with that grain, while timeseries.csv stays a .part file.
    auto dir = fresh_dir("failed");
    auto s = short_scene(0.05, 1, {"fill.kind=lattice", "fill.count=50", "inflow.rate=0"});
    auto cfg = physics::configure(s);
    measure::RunOptions opt;
    opt.out_dir = dir;
    // Poison the state through a capture at t = 0 (the first call), as a diverging force would.
    opt.captures.push_back({0, {0.0}, [](const physics::World& w, const measure::Sample&) {
                                const_cast<physics::World&>(w).grains.vx[0] = std::numeric_limits<double>::infinity();
                            }});
    try {
        measure::run_scene(s, opt);
        FAIL() << "the guard did not stop the run";
    } catch (const physics::PhysicsError& e) {
        EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::exists(dir + "/failed_state.csv"));
    EXPECT_NE(slurp(dir + "/failed_state.csv").find("inf"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir + "/timeseries.csv"));
    EXPECT_TRUE(fs::exists(dir + "/timeseries.csv.part"));
    fs::remove_all(dir);
}
