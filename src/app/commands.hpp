// The subcommands of the granflow program. Each returns the process exit code:
// 0 success, 1 a failure while running, 2 bad input (scene, arguments, files).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace granflow::app {

struct RunArgs {
    std::string scene, out;
    double until = 0;  // 0: the scene's time.until
    std::vector<std::string> sets;
    bool progress = false, force = false;
    std::string resume;  // a checkpoint.bin to continue (then no scene)
    int threads = 1;     // physics threads (same results for any number)
};
int cmd_run(const RunArgs& a);

// `granflow check SCENE.toml`: every error and warning of the scene, and when it has no error the
// resolved scene (TOML, SI), the walls its geometry expands into and the cost of the run (its
// grains once the fill is placed, steps, grain-steps), without running it or writing anything.
struct CheckArgs {
    std::string scene;
    double until = 0;
    std::vector<std::string> sets;
};
int cmd_check(const CheckArgs& a);

struct RestitutionArgs {
    std::string scene;  // empty: the paper's laws
    double speed = 1.0;
    std::vector<std::string> sets;
};
int cmd_restitution(const RestitutionArgs& a);

// `granflow accuracy SCENE --dt LIST`: the accuracy-for-cost study (measure/accuracy.hpp,
// docs/ACCURACY.md). dt values in tau = sqrt(d/g), or seconds with a trailing "s".
struct AccuracyArgs {
    std::string scene, dt, out = "out/accuracy";
    double until = 0;  // 0: the scene's time.until
    int seeds = 3;
    std::vector<std::string> sets;
    std::string studies = "dt,normal,skin";
    std::string
        variants_dt;  // one of the --dt values (same units): where the normal and skin studies run
};
int cmd_accuracy(const AccuracyArgs& a);

// `granflow sweep SWEEP.toml --out DIR`: a base scene over values of scene keys and seeds, in
// parallel child processes; finished runs are kept, so the same command continues a sweep.
// With mpi, across the ranks of an MPI job (app/sweep_mpi.hpp; docs/CLUSTER.md).
struct SweepArgs {
    std::string sweep, out;
    int jobs = 0;  // 0: the machine's cores
    bool mpi = false;
};
int cmd_sweep(const SweepArgs& a);

// The trajectory files of `render` and `analyze` and how to read them (render/trajectory.hpp,
// docs/TRAJECTORIES.md), and where the walls come from.
struct TrajectoryArgs {
    std::vector<std::string> files;  // files or patterns, in any order (ordered by timestep)
    double radius = 0;               // every grain's radius when the files give none
    std::string type_radius;         // "TYPE=R,TYPE=R": a radius per type or species
    std::vector<std::string> local;  // LAMMPS dump local files of pair contacts
    std::string local_columns;      // their columns' meanings, comma-separated (id1,id2,fn,fx,fy,-)
    double contact_gap = 0;         // geometry contacts: centres within r_i + r_j + gap
    std::string project;            // "xy": accept a 3D file's z spread (a quasi-2D layer)
    double timestep = 0;            // s per step, for LAMMPS frames without ITEM: TIME
    std::string scene;              // walls, obstacles, window and domain from a scene
    std::vector<std::string> sets;  // --set key=value on that scene, as `granflow run` takes them
    std::string walls;              // "x0,y0,x1,y1;...": wall segments, m
};

// `granflow render FILES... --out FILE.png | --movie OUT.mp4 | --frames DIR`: draws a per-grain
// dump or any trajectory (render::Trajectory): one frame into a PNG, or every (--every N-th)
// frame into a movie or numbered PNGs.
struct RenderArgs {
    TrajectoryArgs in;
    std::string out, movie, frames;
    int every = 1;    // --movie/--frames: every N-th frame
    double fps = 30;  // --movie
    std::string color = "contact";
    int width = 0, height = 0;  // 0: from the camera region's aspect (height 1280 when both are 0)
    std::string camera;         // "x0,y0,x1,y1" in metres; empty: the whole domain
    std::string background = "#f5f5f0";
    bool contacts = false, overlay = false, no_legend = false, no_window = false;
    std::string force_unit = "mg";  // force mode: "mg" (the dump's grain_mass times gravity) or "N"
    double force_max = 0;           // force mode: the bar's top in force_unit; 0: the largest in view
    bool force_options =
        false;  // --force-unit or --force-max given (only the force mode has a bar)
    std::vector<std::uint64_t> mark;  // grain ids drawn with the mark (an arch); each must be in the dump
};
int cmd_render(const RenderArgs& a);
}  // namespace granflow::app

#ifdef GRANFLOW_HAVE_RENDER
#include "render/frame.hpp"
#include "render/renderer.hpp"
namespace granflow::app {
// What cmd_render draws with, in its two halves (also for other callers of the renderer, such as
// the Python module): the options alone (throws std::invalid_argument with the command's message,
// the option named as on the command line), then what depends on the frame (the marks, the size
// from the camera region's aspect, the force mode's checks; a.dump names the frame in messages).
render::RenderOptions render_options_of(const RenderArgs& a);
void fit_render_options(const RenderArgs& a, render::Frame& f, render::RenderOptions& o);
}  // namespace granflow::app
#endif

namespace granflow::app {

// `granflow imgdiff A.png B.png`: 0 within tolerance, 1 beyond it (or sizes differ), 2 unreadable.
struct ImgdiffArgs {
    std::string a, b, diff;
    int tol = 0;              // per-channel difference a pixel may have and still count as equal
    double max_fraction = 0;  // fraction of pixels allowed beyond tol
};
int cmd_imgdiff(const ImgdiffArgs& a);

// `granflow analyze FILES... --scene SCENE.toml --out DIR`: a run's measurements of a trajectory
// (timeseries.csv, summary.json, clogs.csv, avalanches.csv), from the measure layer.
struct AnalyzeArgs {
    TrajectoryArgs in;
    std::string out;
    bool force = false;
};
int cmd_analyze(const AnalyzeArgs& a);

}  // namespace granflow::app
