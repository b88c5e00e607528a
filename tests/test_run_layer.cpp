// The run layer on its own: the observers (means, onset, capture and checkpoint schedules), the
// run folder and summary.json, and continuing a run from any of its checkpoints.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "helpers.hpp"
#include "measure/discharge.hpp"
#include "measure/observers.hpp"
#include "measure/onset.hpp"
#include "measure/row_stats.hpp"
#include "measure/run.hpp"
#include "measure/run_folder.hpp"
#include "measure/sample.hpp"

using namespace granflow;
namespace fs = std::filesystem;

namespace {

using test::slurp;

std::string fresh_dir(const std::string& name) {
    return test::fresh_dir("layer_" + name);
}

// The paper's scene with inflow at a coarse step (dt = 2e-4 tau, ~68 steps per collision).
scene::Scene busy(double until, std::vector<std::string> extra = {}) {
    std::vector<std::string> sets = {"inflow.rate=2000", "inflow.speed=0.4", "output.interval=0.005"};
    sets.insert(sets.end(), extra.begin(), extra.end());
    std::ostringstream u;
    u << until;
    return scene::parse_scene(test::paper_text("dt = { reduced = 2e-4 }\nuntil = " + u.str() + "\n"), "busy.toml",
                              sets);
}

measure::Sample row(double t, double outflow, double contacts) {
    measure::Sample s;
    s.t = t;
    s.outflow_rate = outflow;
    s.window.contacts = contacts;
    return s;
}

// Records every call of the schedule's function: the step it came at.
std::vector<std::uint64_t> capture_steps(const scene::Scene& s, measure::Capture c) {
    std::vector<std::uint64_t> steps;
    c.fn = [&](const physics::World& w, const measure::Sample&) { steps.push_back(w.steps); };
    measure::Run run(s, {});
    measure::CaptureCalls calls(c, run);
    run.attach(calls);
    run.execute();
    return steps;
}

void run_into(const scene::Scene& s, const std::string& dir, const std::string& resume = "") {
    measure::RunOptions opt;
    opt.out_dir = dir;
    opt.resume = resume;
    measure::run_scene(s, opt);
}

std::string logs(const std::string& dir) {
    return slurp(dir + "/timeseries.csv") + slurp(dir + "/state.csv") + slurp(dir + "/exits.csv");
}

}  // namespace

// The means of a column over the rows at or after `from` (half a step of slack, since row times
// are multiples of dt), NaN values skipped, computed by hand: rows at 0, 0.1, ..., 0.4 with
// from = 0.2 average the last three.
TEST(RunLayer, MeansCountRowsFromTheirStartAndSkipNaN) {
    measure::Means m(0.2, 1e-3);
    const double nan = std::nan("");
    const double outflow[] = {100, 200, 300, nan, 500};
    for (int k = 0; k < 5; ++k) m.add(row(0.1 * k + (k == 2 ? -4e-4 : 0), outflow[k], 1.0 * k));
    const auto v = m.means();
    const auto& c = measure::kColumns;
    const auto at = [&](const char* name) { return v[static_cast<std::size_t>(std::find(c.begin(), c.end(), name) - c.begin())]; };
    EXPECT_DOUBLE_EQ(at("outflow_rate"), (300.0 + 500.0) / 2);   // the NaN row skipped
    EXPECT_DOUBLE_EQ(at("window_contacts"), (2.0 + 3.0 + 4.0) / 3);
    EXPECT_NEAR(m.first(), 0.2, 1e-3);
    EXPECT_DOUBLE_EQ(m.last(), 0.4);
    EXPECT_TRUE(std::isnan(measure::Means(1.0, 1e-3).means()[0]));  // no row counted
}

// The onset observer reads the grains in the channel, the outflow, the window contacts and the
// exits from the sample's named fields: fed the same points by hand, the detector finds the same
// onset and crossing. A ramp of n_channel at 30% of the inflow with no outflow after a first exit
// is dense; the contact number steps over the 1.2 level at 0.9 s.
TEST(RunLayer, OnsetReadsTheNamedFieldsOfARow) {
    auto s = busy(2.0);
    measure::Onset obs(s);
    measure::OnsetDetector by_hand(s.inflow.rate, {s.onset.window, s.onset.rise_fraction,
                                                   s.onset.outflow_fraction, s.onset.contacts_level});
    for (int k = 0; k <= 200; ++k) {
        measure::Sample smp;
        smp.t = 0.01 * k;
        smp.n_channel = static_cast<int>(0.3 * s.inflow.rate * smp.t);
        smp.n_exited = smp.t >= 0.1 ? 1 : 0;
        smp.outflow_rate = 0;
        smp.window.contacts = smp.t >= 0.9 ? 2.0 : 0.5;
        smp.n_inserted = 7;  // fields the detector must not read
        smp.kinetic_energy = 1e9;
        obs.add(smp);
        by_hand.add({smp.t, static_cast<double>(smp.n_channel), 0.0, smp.window.contacts}, smp.n_exited > 0);
    }
    ASSERT_TRUE(by_hand.result().onset.has_value());
    EXPECT_EQ(obs.result().onset, by_hand.result().onset);
    ASSERT_TRUE(obs.result().contacts_crossing.has_value());
    EXPECT_EQ(obs.result().contacts_crossing, by_hand.result().contacts_crossing);
    EXPECT_GE(*obs.result().contacts_crossing, 0.9);
    // Without inflow there is no onset to look for.
    measure::Onset none(busy(2.0, {"inflow.rate=0"}));
    measure::Sample smp = row(1.0, 0, 5.0);
    none.add(smp);
    EXPECT_FALSE(none.result().contacts_crossing.has_value());
}

// A capture comes at the step nearest each multiple of its interval (t = 0 included) and at the
// step nearest each listed time, once per step; a time past the end never comes. The expected
// steps are round(t / dt), computed here from the scene's dt.
TEST(RunLayer, CapturesComeAtTheStepNearestEachDueTime) {
    const auto s = busy(0.004);
    const auto near = [&](double t) { return static_cast<std::uint64_t>(std::llround(t / s.dt)); };
    std::vector<std::uint64_t> want;
    for (int k = 0; k * 0.001 <= 0.004 + 1e-12; ++k) want.push_back(near(k * 0.001));
    EXPECT_EQ(capture_steps(s, {0.001, {}, {}}), want);
    // Listed times: one shared with a multiple (called once), one between, one after the end.
    std::vector<std::uint64_t> both = want;
    both.insert(both.begin() + 2, near(0.0015));
    EXPECT_EQ(capture_steps(s, {0.001, {0.002, 0.0015, 0.5}, {}}), both);
    EXPECT_EQ(capture_steps(s, {0.0, {0.003}, {}}), std::vector<std::uint64_t>{near(0.003)});
}

// A run continued from its periodic checkpoint (taken after that step's row) has the logs of the
// uninterrupted run, row for row. The checkpoint interval is a multiple of the row interval, so
// its step is a row step: the row there must be in the checkpoint.
TEST(RunLayer, APeriodicCheckpointOnARowStepContinuesWithThatRow) {
    const auto s = busy(0.03, {"checkpoint.interval=0.01"});
    const std::string whole = fresh_dir("whole"), part = fresh_dir("part"), rest = fresh_dir("rest");
    run_into(s, whole);
    // The checkpoint file as it is right after the periodic write at 0.02 s (an observer attached
    // after the checkpoint's is called after it at the same step).
    struct CopyAt : measure::Observer {
        std::uint64_t at;
        std::string from, to;
        void on_step(measure::Run& run) override {
            if (run.step() == at) fs::copy_file(from, to);
        }
    };
    {
        measure::Run run(s, {});
        measure::CheckpointFile ck(part + "/checkpoint.bin", run);
        CopyAt copy;
        copy.at = run.step_of(0.02);
        copy.from = part + "/checkpoint.bin";
        copy.to = part + "/at_0.02.bin";
        run.attach(ck);
        run.attach(copy);
        run.execute();
    }
    const auto c = measure::read_checkpoint(part + "/at_0.02.bin");
    ASSERT_EQ(c.steps, s.dt > 0 ? static_cast<std::uint64_t>(std::llround(0.02 / s.dt)) : 0);
    run_into(s, rest, part + "/at_0.02.bin");
    EXPECT_EQ(slurp(rest + "/timeseries.csv"), slurp(whole + "/timeseries.csv"));
    EXPECT_EQ(logs(rest), logs(whole));
    fs::remove_all(whole);
    fs::remove_all(part);
    fs::remove_all(rest);
}

// Every run ends with a checkpoint, so a finished run can be extended: 0.0325 s (not on the
// 0.005 s row grid: its last row is the end's own) then continued to 0.05 s gives the logs of one
// 0.05 s run, bit for bit.
TEST(RunLayer, AFinishedRunExtendedEqualsOneLongRun) {
    const std::string longrun = fresh_dir("long"), first = fresh_dir("first"), more = fresh_dir("more");
    run_into(busy(0.05), longrun);
    run_into(busy(0.0325), first);
    ASSERT_TRUE(fs::exists(first + "/checkpoint.bin"));
    const auto c = measure::read_checkpoint(first + "/checkpoint.bin");
    EXPECT_EQ(c.steps, measure::total_steps(busy(0.0325)));
    run_into(busy(0.05), more, first + "/checkpoint.bin");
    EXPECT_EQ(slurp(more + "/timeseries.csv"), slurp(longrun + "/timeseries.csv"));
    EXPECT_EQ(slurp(more + "/state.csv"), slurp(longrun + "/state.csv"));
    EXPECT_EQ(slurp(more + "/exits.csv"), slurp(longrun + "/exits.csv"));
    fs::remove_all(longrun);
    fs::remove_all(first);
    fs::remove_all(more);
}

// summary.json: values that do not exist are JSON null (no onset without inflow, window means
// with the window off), read back as nullopt / NaN; the numbers read back exactly.
TEST(RunLayer, TheSummaryHasNullWhereNoValueExists) {
    const std::string dir = fresh_dir("summary");
    measure::RunOptions opt;
    opt.out_dir = dir;
    const auto res = measure::run_scene(busy(0.01, {"inflow.rate=0", "fill.kind=\"lattice\"", "fill.count=50",
                                                    "window.enabled=false"}),
                                        opt);
    const std::string text = slurp(dir + "/summary.json");
    EXPECT_NE(text.find("\"time\": null"), std::string::npos) << text;
    EXPECT_NE(text.find("\"window_T_over_m\": null"), std::string::npos);
    EXPECT_EQ(text.find("\"none\""), std::string::npos);
    EXPECT_EQ(text.find("nan"), std::string::npos);
    const auto m = measure::RunFolder(dir).read_summary();
    ASSERT_TRUE(m);
    EXPECT_FALSE(m->onset);
    EXPECT_EQ(m->steps, res.steps);
    EXPECT_FALSE(m->interrupted);
    EXPECT_TRUE(std::isnan(m->means.at("window_T_over_m")));
    EXPECT_EQ(m->means.at("kinetic_energy"), res.mean("kinetic_energy"));  // exact round trip
    EXPECT_EQ(m->last_row.at("n_channel"), 50);
    // Not a summary: nothing.
    measure::write_text_file(dir + "/summary.json", "{\"steps\": \"many\"}");
    EXPECT_FALSE(measure::RunFolder(dir).read_summary());
    fs::remove_all(dir);
}

// --force clears what a run writes (logs, the named outputs, files matching a pattern, each also
// as .part), keeps the file a resume reads and anything else.
TEST(RunLayer, ForceClearsARunsFilesAndKeepsTheRest) {
    const std::string dir = fresh_dir("force");
    for (const char* f : {"timeseries.csv", "summary.json.part", "checkpoint.bin", "movie.mp4", "snapshot_t1.png",
                          "snapshot_t2.png.part", "notes.txt", "keep.bin"})
        measure::write_text_file(dir + "/" + f, "x");
    fs::create_directories(dir + "/frames");
    measure::write_text_file(dir + "/frames/frame_0.png", "x");
    const measure::RunFolder folder(dir);
    EXPECT_NE(folder.prepare(false, {}, ""), "");  // not empty, no --force
    EXPECT_EQ(folder.prepare(true, {"movie.mp4", "frames", "snapshot_t*.png"}, dir + "/checkpoint.bin"), "");
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
    std::sort(left.begin(), left.end());
    EXPECT_EQ(left, (std::vector<std::string>{"checkpoint.bin", "keep.bin", "notes.txt"}));
    fs::remove_all(dir);
}

// The discharge rate's window and fit (measure/discharge.hpp). Reference: numpy.linalg.lstsq of
// the cumulative count on time over the same window, for exits at 0.013 k s with a deterministic
// wobble of up to 4 ms (computed once with Debian's python3-numpy: slope 76.876215324784 1/s,
// standard error 0.35245651826854063 1/s); the tolerances are rounding of two summation orders.
TEST(RunLayer, DischargeRateIsTheLeastSquaresSlopeOverTheMiddleSixtyPercent) {
    std::vector<double> t;
    for (int k = 1; k <= 50; ++k) t.push_back(0.013 * k + 0.002 * ((k * 7) % 5 - 2));
    const auto q = measure::discharge_rate(t);
    ASSERT_TRUE(q);
    EXPECT_EQ(q->exits, 31);  // exits 10 to 40 of 50
    EXPECT_DOUBLE_EQ(q->from, t[9]);
    EXPECT_DOUBLE_EQ(q->to, t[39]);
    EXPECT_NEAR(q->rate, 76.876215324784, 1e-9);
    EXPECT_NEAR(q->std_error, 0.35245651826854063, 1e-9);
    // Exits at an exact rate: that rate, no error.
    std::vector<double> even;
    for (int k = 1; k <= 200; ++k) even.push_back(k / 100.0);
    const auto e = measure::discharge_rate(even);
    ASSERT_TRUE(e);
    EXPECT_NEAR(e->rate, 100.0, 1e-9);
    EXPECT_LT(e->std_error, 1e-9);
    // Too few exits in the window (12 exits: 3rd to 9th, 7 points): no rate.
    EXPECT_FALSE(measure::discharge_rate(std::vector<double>(even.begin(), even.begin() + 12)));
    EXPECT_FALSE(measure::discharge_rate({}));
}

// onset.stop: a narrow channel whose 5 d opening cannot pass the 2000 grains/s (it turns dense at
// 0.78 s, one window after its first exits) ends at the step its onset is found, complete and not
// interrupted; up to there its timeseries is the same bits as the run without the stop (the stop
// only ends the run), and the onset is found one window (0.5 s) after the onset time, at the first
// row that closes that window (rows every 0.005 s: within 0.005 s). At the recommended dt
// (docs/ACCURACY.md) to keep the two runs at a few seconds.
TEST(RunLayer, OnsetStopEndsTheRunWhereItsOnsetIsFound) {
    auto scene = [](bool stop) {
        std::vector<std::string> sets = {"inflow.rate=2000", "inflow.speed=0.4", "output.interval=0.005",
                                         "channel.width={ reduced = 14 }", "channel.opening={ reduced = 5 }",
                                         "window.width={ reduced = 5 }"};
        if (stop) sets.push_back("onset.stop=true");
        return scene::parse_scene(test::paper_text("dt = { reduced = 5e-4 }\nuntil = 1.5\n"), "narrow.toml", sets);
    };
    const std::string a = fresh_dir("onset_stop"), b = fresh_dir("onset_nostop");
    run_into(scene(true), a);
    run_into(scene(false), b);
    const auto sa = measure::RunFolder(a).read_summary(), sb = measure::RunFolder(b).read_summary();
    ASSERT_TRUE(sa && sb);
    ASSERT_TRUE(sb->onset) << "the narrow channel did not turn dense: no onset to stop at";
    EXPECT_TRUE(sa->stopped_at_onset);
    EXPECT_FALSE(sa->interrupted);
    EXPECT_FALSE(sb->stopped_at_onset);
    EXPECT_EQ(sa->onset, sb->onset);
    EXPECT_LT(sa->simulated_seconds, 1.5 - 0.1);
    EXPECT_NEAR(sa->simulated_seconds, *sa->onset + 0.5, 0.005 + 1e-9);
    const std::string ta = slurp(a + "/timeseries.csv"), tb = slurp(b + "/timeseries.csv");
    ASSERT_LT(ta.size(), tb.size());
    EXPECT_EQ(tb.substr(0, ta.size()), ta);
}
