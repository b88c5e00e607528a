// A run of a scene: the Run object (built once from a Scene: its checked configuration, the
// world, the sources, and the loaded checkpoint when it continues an earlier run), the observers
// the run loop calls on their schedules (measure/observers.hpp), and run_scene, which runs a scene
// into a folder with the standard logs.
//
// The loop only advances the world; everything else is an observer. Per step, in this order: the
// sources (insertion, sink), then each observer's on_step in the order attached; at a timeseries
// step the row is taken first and every observer's on_row sees it before any on_step of that step.
#pragma once
#include <chrono>
#include <csignal>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "measure/clogs.hpp"
#include "measure/onset.hpp"
#include "measure/row_stats.hpp"
#include "measure/sample.hpp"
#include "physics/config.hpp"
#include "physics/sources.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace granflow::measure {

// A run checkpoint (DIR/checkpoint.bin) read whole and verified (format version, exact length,
// CRC-32 of the run record and of the physics record in it: physics/checkpoint.hpp) before any
// of it is used. Its scene part rebuilds the scene; the rest continues the run.
struct RunCheckpoint {
    std::string path;
    std::string source, text;            // the scene file's name and text as the run read them
    std::vector<std::string> overrides;  // the --set overrides it was read with
    double time = 0;                     // s: the simulated time of its state
    std::uint64_t steps = 0;             // steps done
    std::string rows;                    // the timeseries rows so far (csv_row text)
    double grain_steps = 0;
    std::string clogs;    // the clog detector's record (ClogDetector::save)
    std::string physics;  // the physics record
};
// Throws physics::CheckpointError whose message starts with the path: "PATH: damaged or truncated
// checkpoint (...)", "PATH: written by another version of granflow (...)", "PATH: not a granflow
// run checkpoint", "PATH: cannot read ...".
RunCheckpoint read_checkpoint(const std::string& path);

// The steps a run of s takes: round(until / dt), an integer so that sample times are exact
// multiples of dt (the run ends within dt / 2 of until). Step k is at t = k dt.
std::uint64_t total_steps(const scene::Scene& s);

// The keys of the run layer that `--set` may change on resume (the run goes on bit-identically):
// when checkpoints are written, and where the run ends. The app adds its output keys.
bool run_key_settable_on_resume(std::string_view key);

class Run;

// Something the run loop calls. Every hook has a default that does nothing.
class Observer {
  public:
    virtual ~Observer() = default;
    // Every timeseries row, in time order. On resume the rows of the run it continues come first
    // with replayed = true (the world is then the checkpoint's state, not the row's).
    virtual void on_row(const Run&, const Sample&, bool /*replayed*/) {}
    // After every step (and once at the start of a fresh run, step 0); cheap unless due.
    virtual void on_step(Run&) {}
    // At the step a clog is detected (measure/clogs.hpp), right after that step's sources and
    // before its row and on_step calls: the record (start, detection time, the arch's grain ids)
    // is run.clogs().back(), and the world still holds the arch (clog.restart removes it only
    // after every on_clog), so a picture drawn here shows it. Not called on resume for the clogs
    // of the run it continues (run.clogs() has them).
    virtual void on_clog(Run&, const ClogRecord&) {}
    // After the last step, or when the run was interrupted or its physics failed (failed = true:
    // the state is the one the step guard stopped at; write nothing that looks complete).
    virtual void on_end(Run&, bool /*failed*/) {}
};

struct RunSetup {
    int threads = 1;  // of the physics (World::advance); the results are the same bits for any
    // Set (from a signal handler) to end the run after the current step. Checked once a step.
    const volatile std::sig_atomic_t* stop = nullptr;
    // Stored in checkpoints so that a resumed run rebuilds exactly this scene.
    std::string scene_text;
    std::vector<std::string> overrides;
    // The checkpoint to continue from (already read and verified), loaded by the constructor.
    const RunCheckpoint* resume = nullptr;
};

struct RunResult {
    std::uint64_t steps = 0;
    double grain_steps = 0;
    double wall_seconds = 0;     // the whole loop, observers included
    double capture_seconds = 0;  // inside Capture callbacks (rendering, encoding, dumps)
    // The process's CPU time (user + system, every thread: the team's, the picture worker's and
    // the libraries' it starts) over the same span as wall_seconds.
    double cpu_seconds = 0;
    double physics_seconds() const { return wall_seconds - capture_seconds; }
    double grain_steps_before = 0;  // of the run a resumed run continues (not timed here)
    double grain_steps_per_second() const {
        return physics_seconds() > 0 ? (grain_steps - grain_steps_before) / physics_seconds() : 0.0;
    }
    std::uint64_t inserted = 0, dropped = 0, exited = 0;
    std::vector<std::string> columns;
    std::vector<double> means;  // over samples with t >= output.mean_from (NaN values skipped)
    double mean_from = 0, mean_to = 0;
    // The mean of the named column (NaN for an unknown name or no value).
    double mean(std::string_view column) const;
    std::uint64_t final_grains = 0;
    OnsetResult onset;              // dense-state onset and N crossing (only with inflow)
    bool interrupted = false;       // ended early by RunSetup::stop
    bool stopped_at_onset = false;  // ended, complete, at its onset (onset.stop)
};

class Run {
  public:
    // Configures the scene once (physics::configure: throws SceneError), builds the world and its
    // sources (placing the fill: throws SceneError when it does not fit), and loads the checkpoint
    // of setup.resume (throws physics::CheckpointError naming its path). Writes nothing.
    Run(const scene::Scene& s, RunSetup setup);
    ~Run();
    Run(const Run&) = delete;
    Run& operator=(const Run&) = delete;

    // Observers are called in the order attached; each must outlive execute().
    void attach(Observer& o);
    // Runs to the scene's until or the stop signal. A physics::PhysicsError from the step guard
    // propagates after every observer's on_end(failed = true). The same as start(), then
    // advance(total_steps() - step()), then finish().
    RunResult execute();
    // The run in pieces (for callers that look at the state between steps): start() once (the
    // first row and on_step, or the replayed rows on resume), advance(n) any number of times,
    // finish() once (every observer's on_end). A run advanced in pieces takes the same steps,
    // rows and observer calls as one advanced at once, so its logs are the same bits.
    void start();
    // Up to n more steps, never past total_steps(); stops early after a step that sees the stop
    // signal (then result().interrupted) or finds the onset with onset.stop. Returns the steps
    // taken. A physics::PhysicsError from the step guard propagates after every observer's
    // on_end(failed = true); the run is then finished.
    std::uint64_t advance(std::uint64_t n);
    // Whether the run can take no more steps: at its end, stopped at its onset, failed, finished.
    bool done() const { return k_ >= total_ || res_.stopped_at_onset || finished_; }
    // Ends the run: every observer's on_end(failed = false). A run ended before total_steps()
    // (by the stop signal or by the caller) is marked interrupted, as the signal marks it.
    const RunResult& finish();
    bool started() const { return started_; }
    bool finished() const { return finished_; }

    const scene::Scene& scene() const { return s_; }
    const physics::Config& config() const { return cfg_; }
    const physics::Derived& derived() const { return derived_; }
    const std::string& dt_warning() const { return dt_warning_; }
    // physics::overlap_warning at the scene's largest expected impact speed
    // (Derived::impact_speed): empty when its collisions stay within the contact laws' range of
    // validity.
    const std::string& overlap_warning() const { return overlap_warning_; }
    // physics::arch_warning: empty unless the scene studies clogs with a law that cannot hold
    // an arch.
    const std::string& arch_warning() const { return arch_warning_; }
    const physics::World& world() const { return world_; }
    const physics::Sources& sources() const { return *sources_; }
    const RunSetup& setup() const { return setup_; }
    bool resuming() const { return setup_.resume != nullptr; }

    std::uint64_t step() const { return world_.steps; }
    std::uint64_t total_steps() const { return total_; }
    std::uint64_t first_step() const { return k0_; }  // 0, or the checkpoint's step
    // The step of simulated time t: the nearest one, round(t / dt).
    std::uint64_t step_of(double t) const;
    // Whether the current step is a timeseries step (a multiple of output.interval, or the end).
    bool row_step() const { return row_due_; }
    // The sample at the current step: the timeseries row when this is a row step, else taken on
    // first use and kept for the step. Its onset_time is the onset found so far.
    const Sample& sample();
    // Rows of the timeseries so far (csv_row text) that a checkpoint stores: the rows on the
    // output.interval grid, so that a run continued from a checkpoint at its end has the rows a
    // longer run has.
    const std::string& checkpoint_rows() const { return ckpt_rows_; }
    // The last timeseries row (replayed or taken).
    const Sample& last_row() const { return last_row_; }
    double grain_steps() const { return res_.grain_steps; }
    const OnsetResult& onset() const { return onset_.result(); }
    // The clog detector (measure/clogs.hpp): its opening (nullopt: no detection in this scene),
    // the clogs so far, the grains removed to break them.
    const ClogDetector& clog_detector() const { return clogs_; }
    const std::vector<ClogRecord>& clogs() const { return clogs_.clogs(); }
    // The result so far (complete when on_end is called).
    const RunResult& result() const { return res_; }
    // Time spent inside picture callbacks, added by them (RunResult::capture_seconds).
    void add_capture_seconds(double s) { res_.capture_seconds += s; }

  private:
    void record(Sample& smp, bool replayed, bool on_grid);
    bool before_step();
    bool after_step();
    void check_clogs();
    void remove_grains(const std::vector<std::uint64_t>& ids);
    void finish_result(double wall_seconds);
    std::uint64_t slot(std::uint64_t k) const;

    scene::Scene s_;
    RunSetup setup_;
    physics::Config cfg_;
    physics::Derived derived_;
    std::string dt_warning_;
    std::string overlap_warning_;
    std::string arch_warning_;
    physics::World world_;
    scene::Scene sources_scene_;
    std::unique_ptr<physics::Sources> sources_;
    Sampler sampler_;
    Means means_;
    Onset onset_;
    ClogDetector clogs_;
    std::vector<Observer*> observers_;
    RunResult res_;
    std::uint64_t total_ = 0, k0_ = 0;
    bool row_due_ = false;
    std::uint64_t sample_step_ = ~std::uint64_t{0};
    Sample sample_;
    std::string ckpt_rows_;
    Sample last_row_;
    std::uint64_t k_ = 0;
    std::uint64_t limit_ = 0;  // the step the current advance() ends at
    bool started_ = false, finished_ = false;
    std::chrono::steady_clock::time_point t0_{};
    double cpu0_ = 0;  // process_cpu_seconds() at start()
};

// A callback on its own simulated-time schedule (movie frames, snapshots, dumps hook in here;
// measure knows nothing of what they draw or write), with the world and the Sample of that step,
// at the step nearest each multiple k * interval (k = 0, 1, ...; t = 0 is the initial state) and
// at the step nearest each of `times`. "Nearest" so that a multiple equal to time.until is
// reached at the last step although until / dt is rounded to whole steps. A time beyond the end is
// never reached. A step due twice (an interval multiple and a listed time) calls once. On resume
// the calls due up to the checkpoint's step are taken as made.
struct Capture {
    double interval = 0;        // s; <= 0: no periodic calls
    std::vector<double> times;  // s
    std::function<void(const physics::World&, const Sample&)> fn;
};

// What run_scene writes and what it attaches besides its own logs.
struct RunOptions {
    std::string out_dir;
    bool progress = false;
    const volatile std::sig_atomic_t* stop = nullptr;
    std::string scene_text;
    std::vector<std::string> overrides;
    // A checkpoint to continue from; read and verified first (a bad one: CheckpointError).
    std::string resume;
    int threads = 1;
    // Called with every timeseries row this run takes (not the replayed ones).
    std::function<void(const physics::World&, const Sample&)> on_sample;
    // Called at each clog this run detects (Observer::on_clog: the world still holds the arch),
    // e.g. to draw it; not for the clogs of the run a resume continues.
    std::function<void(const physics::World&, const Sample&, const ClogRecord&)> on_clog;
    std::vector<Capture> captures;
};

// Runs the scene into opt.out_dir with the standard logs: timeseries.csv, exits.csv, state.csv,
// summary.json, checkpoint.bin (every checkpoint.interval, and at the end), failed_state.csv when
// the step guard stops the run.
RunResult run_scene(const scene::Scene& s, const RunOptions& opt);
// The same with a Run built by the caller (who may have attached observers of its own).
RunResult run_in_folder(Run& run, const RunOptions& opt);
// The observers run_in_folder attaches (opt's captures and calls, the logs, the summary), in its
// order, attached to run; they must outlive it. For a run stepped in pieces (Run::start ..).
std::vector<std::unique_ptr<Observer>> attach_folder_observers(Run& run, const RunOptions& opt);

// The build this binary came from (git commit, compiler, build type).
const char* build_id();

}  // namespace granflow::measure
