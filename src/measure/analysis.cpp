#include "measure/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "measure/logs.hpp"
#include "measure/observables.hpp"
#include "physics/walls.hpp"
#include "scene/reader.hpp"

namespace granflow::measure {

namespace {
nlohmann::ordered_json number(double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}
}  // namespace

TrajectoryAnalysis::TrajectoryAnalysis(const scene::Scene& s, const physics::Config& cfg)
    : s_(s), cfg_(cfg), window_(window_rect(s)), onset_(s), clogs_(s) {}

const Sample& TrajectoryAnalysis::add(double t, const physics::Grains& g,
                                      const std::vector<std::array<std::int32_t, 2>>& pairs) {
    Sample out;
    out.t = t;
    // Exits: an id seen before that is gone now, or a centre below the sink line (once each).
    std::unordered_set<std::uint64_t> now;
    auto exit = [&](std::uint64_t id) {
        const auto& [t_in, x] = first_t_last_x_[id];
        exits_.push_back({id, t_in, t, x});
    };
    for (std::size_t i = 0; i < g.size(); ++i) {
        const std::uint64_t id = g.id[i];
        now.insert(id);
        if (seen_.insert(id).second) first_t_last_x_[id] = {t, g.x[i]};
        first_t_last_x_[id].second = g.x[i];
        if (g.y[i] < cfg_.sink_y && exited_.insert(id).second) exit(id);
    }
    // Gone since the last frame, in id order (not the hash set's).
    std::vector<std::uint64_t> gone;
    for (std::uint64_t id : present_)
        if (!now.count(id) && !exited_.count(id)) gone.push_back(id);
    std::sort(gone.begin(), gone.end());
    for (std::uint64_t id : gone) {
        exited_.insert(id);
        exit(id);
    }
    present_ = std::move(now);
    // As a run's step: the exits first, then the clog check (on this frame's contacts).
    clogs_.after_frame(t, g, exits_, [&] {
        return find_arch(g, pairs, wall_touches(g, cfg_, t), *clogs_.opening());
    });
    const double floor_y = s_.geometry.y0;
    for (std::size_t i = 0; i < g.size(); ++i) out.n_channel += g.y[i] >= floor_y;
    out.n_inserted = seen_.size();
    out.n_exited = exits_.size();
    out.n_dropped = 0;
    // As Sampler::take, the exits of the last output.outflow_window seconds per second, at the
    // frames' resolution: an exit is known only to lie after the previous frame, so the window
    // runs from the latest frame at or before t - span (the first frame when none is) to t, and
    // the rate is its exits over its length. (The exits stamped after t - span would take in the
    // whole interval of the frame that straddles t - span: a rate too high by up to one frame
    // interval over the span.)
    frame_exits_.emplace_back(t, exits_.size());
    const double span = std::min(s_.output.outflow_window, t);
    const double from = t - span + 1e-9 * span;  // a frame at t - span, up to rounding
    while (first_ + 1 < frame_exits_.size() && frame_exits_[first_ + 1].first <= from) ++first_;
    const auto [t0, n0] = frame_exits_[first_];
    out.outflow_rate = t > t0 ? static_cast<double>(exits_.size() - n0) / (t - t0) : 0.0;
    if (s_.window.enabled) {
        out.window = window_stats(g, window_, pairs, s_.grains.diameter, s_.grains.mass);
    } else {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        out.window = {0, nan, nan, nan, nan, nan};
    }
    out.kinetic_energy = kinetic_energy(g);
    onset_.add(out);
    out.onset_time = onset_.result().onset.value_or(std::numeric_limits<double>::quiet_NaN());
    rows_.push_back(out);
    return rows_.back();
}

void TrajectoryAnalysis::write(const RunFolder& folder, const nlohmann::ordered_json& about) const {
    AtomicFile ts(folder.path("timeseries.csv"));
    ts.out() << csv_header();
    for (const Sample& r : rows_) ts.out() << csv_row(r);
    ts.commit();
    // The means over the rows from output.mean_from, as a run's (Means; half a frame spacing of
    // slack, as a run has half a step).
    const double spacing = rows_.size() > 1 ? rows_[1].t - rows_[0].t : 0.0;
    Means means(s_.output.mean_from, spacing);
    for (const Sample& r : rows_) means.add(r);
    nlohmann::ordered_json m = nlohmann::ordered_json::object(), last = m;
    const std::vector<double> mv = means.means();
    for (std::size_t c = 0; c < kColumns.size(); ++c) m[kColumns[c]] = number(mv[c]);
    if (!rows_.empty()) {
        const std::vector<double> lv = values(rows_.back());
        for (std::size_t c = 0; c < kColumns.size(); ++c) last[kColumns[c]] = number(lv[c]);
    }
    nlohmann::ordered_json j = about;
    j["scene_file"] = s_.source;
    j["frames"] = rows_.size();
    j["exits_at_frame_resolution"] = true;
    j["inserted"] = seen_.size();
    j["exited"] = exits_.size();
    j["final_grains"] = present_.size();
    j["walls"] = physics::describe_walls(cfg_);
    j["means"] = {{"from", number(means.first())}, {"to", number(means.last())}, {"values", m}};
    j["last_row"] = last;
    const OnsetResult& o = onset_.result();
    auto time_or_null = [](const std::optional<double>& v) {
        return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    };
    j["onset"] = {{"time", time_or_null(o.onset)},
                  {"contacts_crossing", time_or_null(o.contacts_crossing)}};
    if (clogs_.active()) {
        const std::vector<Avalanche> av = clogs_.avalanches(exits_);
        const AvalancheStats st = ClogDetector::stats(av);
        // summary.json's clogs block as a run's (run_folder.cpp); removed_grains is 0: a
        // trajectory's grains are not removed by the analysis.
        j["clogs"] = {{"time", s_.clog.time},
                      {"restart", scene::to_string(s_.clog.restart)},
                      {"count", clogs_.clogs().size()},
                      {"clogged_at_end", clogs_.clogged()},
                      {"removed_grains", clogs_.removed()},
                      {"avalanches", av.size()},
                      {"full_avalanches", st.full},
                      {"mean_avalanche", number(st.mean)},
                      {"mean_avalanche_std_error", number(st.std_error)},
                      {"avalanche_rule",
                       "full: between two clogs; the first (from the first exit) "
                       "and the cut one (flowing at the end) are not counted"},
                      {"at_frame_resolution", true}};
        write_text_file(folder.path(run_files::clogs), clogs_csv(clogs_.clogs()));
        write_text_file(folder.path(run_files::avalanches), avalanches_csv(av));
    } else {
        j["clogs"] = nullptr;
    }
    folder.write_summary(j);
}

}  // namespace granflow::measure
