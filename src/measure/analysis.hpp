// A run's measurements of a trajectory (`granflow analyze`): the frames of any simulation, in time
// order, each given as its grains (physics::Grains: ids, positions, velocities, spins, radii and
// masses) and its contact set, give the timeseries rows a run takes (measure/sample.hpp), from the
// same observables (window_stats on the given contacts, kinetic_energy) and the same means and
// onset (row_stats.hpp). The file format is not known here: the app reads the frames
// (render::Trajectory) and hands them over.
//
// What differs from a run (docs/TRAJECTORIES.md): a row per frame (not per output.interval); a
// grain has exited at the first frame where its centre is below the sink line (Config::sink_y) or
// its id is gone, so exits have the frames' time resolution; n_inserted counts the ids seen so
// far (the first frame's grains included); n_dropped is 0 (unknown); the outflow rate counts the
// exits since the latest frame at or before t - output.outflow_window, over that time. Clogs and
// avalanches: the run's ClogDetector (clogs.hpp) fed the frames' exits and checked at the frames
// (after_frame), its arch searched in the frame's contact set with the scene's walls
// (wall_touches), so clog starts and ends have the frames' resolution and a detection happens at a
// frame.
#pragma once
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "measure/clogs.hpp"
#include "measure/row_stats.hpp"
#include "measure/run_folder.hpp"
#include "measure/sample.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace granflow::measure {

class TrajectoryAnalysis {
  public:
    TrajectoryAnalysis(const scene::Scene& s, const physics::Config& cfg);
    // The row of one frame at time t (after the previous frame's): g its grains (ids needed for
    // exits), pairs its contacts (grain indices, i < j).
    const Sample& add(double t, const physics::Grains& g,
                      const std::vector<std::array<std::int32_t, 2>>& pairs);
    const std::vector<Sample>& rows() const { return rows_; }
    const OnsetResult& onset() const { return onset_.result(); }
    const ClogDetector& clog_detector() const { return clogs_; }
    // The exits so far (t_exit: the first frame without the grain or with it below the sink line;
    // t_insert: the first frame with it; x: its last x seen).
    const std::vector<physics::Exit>& exits() const { return exits_; }
    // DIR/timeseries.csv, DIR/summary.json (about: what the app adds, e.g. the files read) and,
    // when the scene detects clogs, DIR/clogs.csv and DIR/avalanches.csv.
    void write(const RunFolder& folder, const nlohmann::ordered_json& about) const;

  private:
    const scene::Scene& s_;
    const physics::Config& cfg_;
    physics::Rect window_;
    std::vector<Sample> rows_;
    std::unordered_set<std::uint64_t> seen_, exited_, present_;
    std::vector<physics::Exit> exits_;
    std::unordered_map<std::uint64_t, std::pair<double, double>> first_t_last_x_;
    std::vector<std::pair<double, std::size_t>> frame_exits_;  // each frame's time, exits so far
    std::size_t first_ = 0;  // the frame the outflow window starts at
    Onset onset_;
    ClogDetector clogs_;
};

}  // namespace granflow::measure
