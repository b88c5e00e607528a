// What accuracy costs: the scene run at several time steps (and with the other choices that trade
// accuracy for speed: the normal law, the neighbour-list skin, the numerics choices), each compared
// with the finest step.
// docs/ACCURACY.md describes the study, its measurements and the dt thresholds taken from them.
//
// Per variant:
//   (a) grain-grain restitution at 1 m/s (physics::grain_collision with the variant's laws and dt);
//   (b) relative energy error of an undamped, frictionless gas in a closed box, no gravity, after a
//       fixed time (built here: the scene's normal law and stiffnesses, every damping and friction 0);
//   (c) the mean outflow rate and mean window contact number of the scene over [until/2, until],
//       from measure::run_scene into temporary folders, over several seeds (mean and standard
//       deviation, and the largest per-seed difference from the reference with the same seed);
//   (e) whether a resting pile comes to rest (300 grains on a closed floor 10 d wide, the scene's
//       laws and gravity, 2 s): the largest kinetic energy over the second second, over the rest
//       bound N m (1e-3 d / s)^2 / 2 (below 1: at rest; the multi-contact stability limit);
//   (d) the onset time of the dense state (measure/onset.hpp, RunResult::onset) per seed: its mean
//       and spread over the seeds that found one, and how many did.
// Scene runs use only time steps that physics::configure accepts (no bypass); a refused dt still
// gets (a) and (b), which build their worlds from a Config whose dt is set directly.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace granflow::measure {

// "5e-5,1e-4,2e-6s": plain numbers are in tau = sqrt(d/g), a trailing "s" means seconds.
// Returns seconds, ascending; throws std::invalid_argument naming the bad item.
std::vector<double> parse_dt_list(const std::string& text, double tau);

struct SeedStat {
    double mean = 0, sd = 0;   // over seeds (sd with n - 1; 0 for one seed)
    std::vector<double> values;  // per seed, in seed order
};

struct AccuracyRow {
    std::string study;    // "dt", "normal", "skin", "numerics" or "integrator"
    std::string variant;  // what changed: "dt=5e-05tau", "normal=linear", "skin=0.3d", "numerics=mixed",
                          // "euler dt=5e-05tau"
    bool reference = false;  // the finest dt: the row the others are compared with
    std::string compared_with;  // the variant this row's errors are against
    double dt = 0, dt_tau = 0;
    double steps_per_collision = 0;  // the guard's estimate (physics::derive)
    std::string guard = "ok";        // "ok", "warn" (above the recommended dt), "refused" or "failed" (a run broke down)
    std::string guard_message;
    bool ran = false;              // scene runs done (false when the guard refused the dt)
    double wall_per_sim_s = 0;     // physics wall seconds per simulated second, mean over seeds
    double cpu_per_sim_s = 0;      // process CPU seconds of run_scene per simulated second (the cost:
                                   // unlike wall time, not inflated by other work on a shared machine)
    double restitution = 0, err_restitution = 0;  // (a), absolute error
    double gas_drift = 0, err_gas = 0;            // (b), relative energy error, and its difference
    SeedStat outflow, contacts;                   // (c)
    double err_outflow = 0, err_contacts = 0;     // (c) |mean - mean_ref| / mean_ref
    double max_seed_diff_outflow = 0, max_seed_diff_contacts = 0;  // max per-seed |x - x_ref| / mean_ref
    bool identical = false;  // every per-seed mean equal to the reference's, bit for bit
    double pile_ke_ratio = 0;  // (e) late kinetic energy of the resting pile over its rest bound
    SeedStat onset;        // (d) s, over the seeds whose run found an onset
    int onset_found = 0;   // how many seeds found one
    double err_onset = 0;  // |mean - mean_ref| s, when both found one in every seed
};

struct AccuracyOptions {
    std::string scene_path;
    std::vector<std::string> sets;  // --set overrides applied to every variant
    std::vector<double> dts;        // s
    double until = 0;               // simulated seconds per scene run (0: the scene's time.until)
    int seeds = 3;                  // seeds 1..seeds
    bool study_normal = true, study_skin = true;
    // The numerics choices (numerics.precision, numerics.fma: double+fma, mixed, mixed+fma) at
    // the variants' dt, against the scene's own choice (--studies numerics).
    bool study_numerics = false;
    // The other integrator (numerics.integrator) at every dt of the list, against the scene's own
    // integrator at the finest dt (the time-step study's reference).
    bool study_integrator = false;
    double variants_dt = 0;  // s, one of dts: the normal-law and skin studies run there (0: the finest)
    std::vector<double> skins_d = {0.02, 0.1, 0.3, 1.0};  // neighbours.skin values, in d
    double gas_time = 0.05;         // s of the undamped gas
    std::function<void(const std::string&)> log;  // progress lines (may be empty)
};

// Runs the whole study. Throws scene::SceneError when the scene itself is bad.
std::vector<AccuracyRow> accuracy_study(const AccuracyOptions& opt);

// The relative energy error (E_end - E_0) / E_0 of the undamped, frictionless gas of the scene's
// normal law at time step dt, after `duration` seconds (256 grains at area fraction 0.16 in a
// closed box, speeds 1 m/s in random directions).
double gas_energy_drift(const scene::Scene& s, double dt, double duration);

// (e): the resting pile's largest kinetic energy over [1, 2] s at time step dt, over the rest bound.
double pile_rest_ratio(const scene::Scene& s, double dt);

// Grain-grain restitution at `speed` with the scene's laws at time step dt (no dt check).
double restitution_at(const scene::Scene& s, double dt, double speed);

// CSV (one row per variant) and a fixed-width table.
std::string accuracy_csv(const std::vector<AccuracyRow>& rows);
std::string accuracy_table(const std::vector<AccuracyRow>& rows);

}  // namespace granflow::measure
