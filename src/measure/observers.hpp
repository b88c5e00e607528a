// The observers of a run (measure/run.hpp): each does one thing on its own schedule and is
// tested on its own. The Run owns a Means and an Onset (their results are the run's); the rest are
// attached by whoever runs it (run_in_folder attaches the standard logs).
#pragma once
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "measure/logs.hpp"
#include "measure/onset.hpp"
#include "measure/run.hpp"
#include "measure/run_folder.hpp"
#include "measure/sample.hpp"

namespace granflow::measure {

// DIR/timeseries.csv: the header, then every row (replayed ones included, so a resumed run's
// file equals the uninterrupted run's). Renamed into place at the end; a failed run leaves it as
// timeseries.csv.part with the rows so far.
class TimeseriesFile : public Observer {
  public:
    explicit TimeseriesFile(const std::string& path);
    void on_row(const Run&, const Sample& s, bool replayed) override;
    void on_end(Run&, bool failed) override;

  private:
    AtomicFile file_;
};

// DIR/exits.csv at the end: id, t_insert, t_exit, x_exit of every grain the sink took.
class ExitsFile : public Observer {
  public:
    explicit ExitsFile(std::string path) : path_(std::move(path)) {}
    void on_end(Run& run, bool failed) override;

  private:
    std::string path_;
};

// DIR/clogs.csv and DIR/avalanches.csv at the end of a run that did not fail, when the scene
// detects clogs (measure/clogs.hpp: the columns and the rules); each written whole and renamed.
class ClogFiles : public Observer {
  public:
    ClogFiles(std::string clogs_path, std::string avalanches_path)
        : clogs_path_(std::move(clogs_path)), avalanches_path_(std::move(avalanches_path)) {}
    void on_end(Run& run, bool failed) override;

  private:
    std::string clogs_path_, avalanches_path_;
};

// DIR/state.csv at the end, or, when the step guard stopped the run, DIR/failed_state.csv: the
// state at that step, for inspection (same columns).
class StateFile : public Observer {
  public:
    StateFile(std::string path, std::string failed_path)
        : path_(std::move(path)), failed_path_(std::move(failed_path)) {}
    void on_end(Run& run, bool failed) override;

  private:
    std::string path_, failed_path_;
};

// DIR/checkpoint.bin every checkpoint.interval of simulated time (at the step nearest each
// multiple, after that step's row) and at the end of every run that did not fail, complete or
// interrupted, so any run can be continued: `granflow run --resume DIR/checkpoint.bin`.
class CheckpointFile : public Observer {
  public:
    CheckpointFile(std::string path, const Run& run);
    void on_step(Run& run) override;
    void on_end(Run& run, bool failed) override;
    void write(const Run& run) const;

  private:
    std::string path_;
    std::uint64_t every_ = 0;  // steps; 0: only at the end
};

// One Capture (measure/run.hpp) as an observer: calls its function at its due steps with the
// step's sample, and adds the time spent to the run's capture seconds.
class CaptureCalls : public Observer {
  public:
    CaptureCalls(Capture c, const Run& run);
    void on_step(Run& run) override;

  private:
    Capture c_;
    std::uint64_t next_multiple_ = 0;  // k of the next k * interval
    std::vector<std::uint64_t> steps_;  // of the listed times, ascending
    std::size_t next_time_ = 0;
    bool primed_ = false;
};

// Calls fn with every row this run takes (not the replayed ones), with the world at that row.
class RowCalls : public Observer {
  public:
    explicit RowCalls(std::function<void(const physics::World&, const Sample&)> fn) : fn_(std::move(fn)) {}
    void on_row(const Run& run, const Sample& s, bool replayed) override;

  private:
    std::function<void(const physics::World&, const Sample&)> fn_;
};

// Calls fn at each clog this run detects (RunOptions::on_clog), with the world holding the arch.
class ClogCalls : public Observer {
  public:
    explicit ClogCalls(std::function<void(const physics::World&, const Sample&, const ClogRecord&)> fn)
        : fn_(std::move(fn)) {}
    void on_clog(Run& run, const ClogRecord& c) override { fn_(run.world(), run.sample(), c); }

  private:
    std::function<void(const physics::World&, const Sample&, const ClogRecord&)> fn_;
};

// A progress line on stderr at a row step at most once a second, and at the end.
class Progress : public Observer {
  public:
    Progress() : t0_(std::chrono::steady_clock::now()), last_(t0_) {}
    void on_step(Run& run) override;

  private:
    std::chrono::steady_clock::time_point t0_, last_;
};

// DIR/summary.json at the end of a run that did not fail (RunFolder::write_summary).
class SummaryFile : public Observer {
  public:
    explicit SummaryFile(RunFolder folder) : folder_(std::move(folder)) {}
    void on_end(Run& run, bool failed) override;

  private:
    RunFolder folder_;
};

}  // namespace granflow::measure
