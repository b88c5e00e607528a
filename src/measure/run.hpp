// Running a scene: the world, its sources, and the timeseries sampled at a fixed step interval.
// The loop only reads the physics state; what it writes goes to the output folder.
#pragma once
#include <csignal>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "measure/observables.hpp"
#include "measure/onset.hpp"
#include "physics/sources.hpp"
#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace granflow::measure {

// One timeseries row. Column names and units in kColumns.
struct Sample {
    double t = 0;
    int n_channel = 0;  // grains with centre at or above the floor line, y >= 0
    std::uint64_t n_inserted = 0, n_exited = 0, n_dropped = 0;
    double outflow_rate = 0;  // exits over the last output.outflow_window seconds, per second
    WindowStats window;
    double kinetic_energy = 0;
    // The dense-state onset as far as detected by this step (NaN: none yet). Not a column.
    double onset_time = std::numeric_limits<double>::quiet_NaN();
};

inline const std::vector<std::string> kColumns = {
    "t", "n_channel", "n_inserted", "n_exited", "n_dropped", "outflow_rate", "window_n",
    "window_density", "window_T_over_m", "window_contacts", "window_sin2", "kinetic_energy"};

std::vector<double> values(const Sample& s);  // in kColumns order

// A callback on its own simulated-time schedule, independent of the timeseries (movie frames,
// snapshots, dumps hook in here; measure knows nothing of what they draw or write). It is called
// with the world and a Sample taken at that step, at the step nearest each multiple
// k * interval (k = 0, 1, ...; t = 0 is the initial state) and at the step nearest each of
// `times`. "Nearest" (not "first at or past") so that a multiple equal to time.until is reached
// at the last step although until / dt is rounded to whole steps. A time beyond the end is never
// reached. A step due twice (an interval multiple and a listed time) calls once.
struct Capture {
    double interval = 0;        // s; <= 0: no periodic calls
    std::vector<double> times;  // s
    std::function<void(const physics::World&, const Sample&)> fn;
};

struct RunOptions {
    std::string out_dir;
    bool progress = false;
    // Set (from a signal handler) to end the run after the current step: the logs so far are
    // written, a checkpoint is taken and RunResult::interrupted is true. Checked once a step.
    const volatile std::sig_atomic_t* stop = nullptr;
    // Stored in checkpoints so that a resumed run rebuilds exactly this scene: the scene file's
    // text and the --set overrides it was read with.
    std::string scene_text;
    std::vector<std::string> overrides;
    // A checkpoint (DIR/checkpoint.bin of an earlier run of this scene) to continue from. It is
    // read, verified and loaded before any file is made (a bad one: physics::CheckpointError).
    std::string resume;
    // Threads of the physics (World::advance); the results are the same bits for any number.
    int threads = 1;
    // Called after each timeseries sample with the world and the sample.
    std::function<void(const physics::World&, const Sample&)> on_sample;
    std::vector<Capture> captures;
};

struct RunResult {
    std::uint64_t steps = 0;
    double grain_steps = 0;
    double wall_seconds = 0;     // the whole loop, captures included
    double capture_seconds = 0;  // inside Capture callbacks (rendering, encoding, dumps)
    double physics_seconds() const { return wall_seconds - capture_seconds; }
    double grain_steps_before = 0;  // of the run a resumed run continues (not timed here)
    double grain_steps_per_second() const {
        return physics_seconds() > 0 ? (grain_steps - grain_steps_before) / physics_seconds() : 0.0;
    }
    std::uint64_t inserted = 0, dropped = 0, exited = 0;
    std::vector<std::string> columns;
    std::vector<double> means;  // over samples with t >= output.mean_from (NaN values skipped)
    double mean_from = 0, mean_to = 0;
    std::uint64_t final_grains = 0;
    OnsetResult onset;  // dense-state onset and N crossing (only with inflow)
    bool interrupted = false;  // ended early by RunOptions::stop; DIR/checkpoint.bin continues it
};

// What a run checkpoint says about its scene, for rebuilding the Scene before resuming, and
// where it stands.
struct CheckpointScene {
    std::string source, text;
    std::vector<std::string> overrides;
    double time = 0;          // s: the simulated time of its state
    std::uint64_t steps = 0;  // steps done
};
// Reads DIR/checkpoint.bin whole and verifies all of it (format version, exact length and CRC-32
// of the run record and of the physics record in it: physics/checkpoint.hpp) before anything of
// it is used, then returns its scene part. Throws physics::CheckpointError whose message starts
// with the path: "PATH: damaged or truncated checkpoint (...)", "PATH: written by another
// version of granflow (...)", "PATH: not a granflow run checkpoint", "PATH: cannot read ...".
CheckpointScene read_checkpoint_scene(const std::string& path);

// Whether `--set key=...` may be given to a resumed run. A resumed run continues the interrupted
// one bit-identically, and its logs begin with the stored rows, so a key may change only what
// is drawn, encoded or dumped and when checkpoints are written, plus where the run ends:
// kSettableOnResume lists them. key as written before '=' (a dotted name, or a section).
bool settable_on_resume(const std::string& key);
extern const char* const kSettableOnResume;

// Checks, writing nothing, that the checkpoint at path loads into a World and Sources of s (the
// scene rebuilt from its scene part): everything run_scene will read of it, so that a resume
// that starts does not fail on its checkpoint. Throws physics::CheckpointError as above.
void check_resume(const scene::Scene& s, const std::string& path);

// The steps a run of s takes: round(until / dt), an integer so that sample times are exact
// multiples of dt (the run ends within dt / 2 of until). Step k is at t = k dt.
std::uint64_t total_steps(const scene::Scene& s);

// Runs the scene and writes DIR/timeseries.csv, DIR/exits.csv and DIR/summary.json.
RunResult run_scene(const scene::Scene& s, const RunOptions& opt);

// The build this binary came from (git commit, compiler, build type).
const char* build_id();

}  // namespace granflow::measure
