#include "physics/config.hpp"
#include "measure/accuracy.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "measure/run.hpp"
#include "physics/laws.hpp"
#include "physics/restitution.hpp"
#include "physics/sources.hpp"
#include "physics/world.hpp"
#include "scene/reader.hpp"

namespace granflow::measure {

namespace fs = std::filesystem;

namespace {

const double kNaN = std::nan("");

std::string g6(double v) {
    if (std::isnan(v)) return "nan";
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

std::string g3(double v) {
    if (std::isnan(v)) return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double tau_of(const scene::Scene& s) { return std::sqrt(s.grains.diameter / s.gravity); }

// The scene's Config at any dt, without configure()'s checks (so refused steps can be probed).
physics::Config raw_config(const scene::Scene& s, double dt) {
    physics::Config c = physics::config_of(s);
    c.dt = dt;
    return c;
}

// Elastic energy of a contact of overlap delta under F = k delta^p: k delta^(p+1) / (p+1).
double spring_energy(double k, double p, double delta) {
    return delta > 0 ? k * std::pow(delta, p + 1) / (p + 1) : 0.0;
}

double gas_energy(const physics::World& w, double p) {
    const physics::Grains& g = w.grains;
    const physics::Config& c = w.config();
    double e = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
        e += 0.5 * g.m[i] * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i]);
        for (std::size_t j = i + 1; j < g.size(); ++j) {
            const double d = g.r[i] + g.r[j] - std::hypot(g.x[i] - g.x[j], g.y[i] - g.y[j]);
            e += spring_energy(c.laws.k_n, p, d);
        }
        for (const auto& sg : c.walls) {
            double dx, dy;
            const double d2 = physics::nearest_on_segment(sg, g.x[i], g.y[i], dx, dy);
            e += spring_energy(c.laws.wall_k, 1.0, g.r[i] - std::sqrt(d2));
        }
    }
    return e;
}

double sd_of(const std::vector<double>& v, double mean) {
    if (v.size() < 2) return 0;
    double s = 0;
    for (double x : v) s += (x - mean) * (x - mean);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
}

SeedStat stat(std::vector<double> v) {
    SeedStat st;
    double m = 0;
    for (double x : v) m += x;
    st.mean = v.empty() ? kNaN : m / static_cast<double>(v.size());
    st.sd = sd_of(v, st.mean);
    st.values = std::move(v);
    return st;
}

// A fresh folder under the system's temporary folder, removed when the study ends.
struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() /
               ("granflow-accuracy-" + std::to_string(getpid()) + "-" +
                std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

}  // namespace

std::vector<double> parse_dt_list(const std::string& text, double tau) {
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        item.erase(0, item.find_first_not_of(" \t"));
        item.erase(item.find_last_not_of(" \t") + 1);
        bool seconds = false;
        std::string num = item;
        if (!num.empty() && (num.back() == 's' || num.back() == 'S')) {
            seconds = true;
            num.pop_back();
        }
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(num, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (num.empty() || used != num.size() || !(v > 0) || !std::isfinite(v))
            throw std::invalid_argument("'" + item +
                                        "': expected a positive number in tau, or in seconds with a trailing s");
        out.push_back(seconds ? v : v * tau);
    }
    if (out.empty()) throw std::invalid_argument("empty list");
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

double restitution_at(const scene::Scene& s, double dt, double speed) {
    return physics::grain_collision(s, raw_config(s, dt), speed).restitution;
}

double gas_energy_drift(const scene::Scene& s, double dt, double duration) {
    physics::Config c = raw_config(s, dt);
    c.laws.gamma_n = c.laws.gamma_s = c.laws.mu = c.laws.wall_mu = c.laws.wall_gamma = 0;
    c.friction = false;
    c.gravity = 0;
    const double d = s.grains.diameter, a = 2.2 * d;  // lattice spacing: area fraction 0.16
    const int side = 16;
    const double box = side * a;
    c.walls = {{0, 0, box, 0}, {box, 0, box, box}, {box, box, 0, box}, {0, box, 0, 0}};
    c.bounds = {0, 0, box, box};
    // The box, not the scene's channel, is the container (a grain may overlap a wall by its
    // radius, as configure() allows the channel's side walls): the box is 35.2 d wide, wider
    // than the paper's 24 d channel, whose container the lattice's right columns would leave.
    c.container = {-c.r_max, -c.r_max, box + c.r_max, box + c.r_max};
    const physics::GrainProps gp = physics::grain_props(s, d);
    physics::World w(c);
    physics::Rng rng(12345);
    const double speed = 1.0;  // m/s, the restitution's impact speed
    for (int i = 0; i < side; ++i)
        for (int j = 0; j < side; ++j) {
            const double th = 2 * M_PI * rng.uniform();
            w.grains.add(static_cast<std::uint64_t>(i * side + j), (i + 0.5) * a, (j + 0.5) * a,
                         speed * std::cos(th), speed * std::sin(th), gp.r, gp.m, gp.I, 0);
        }
    double p = 1.5, q = 0.5;
    physics::exponents(c.laws.normal, p, q);
    w.compute_forces();
    const double e0 = gas_energy(w, p);
    const auto n = static_cast<std::uint64_t>(std::llround(duration / dt));
    for (std::uint64_t k = 0; k < n; ++k) w.step();
    return (gas_energy(w, p) - e0) / e0;
}

double pile_rest_ratio(const scene::Scene& scene_in, double dt) {
    scene::Scene s = scene_in;
    const double d = s.grains.diameter;
    s.channel = {10 * d, 60 * d, 0};
    s.inflow.rate = 0;
    s.fill.kind = scene::FillKind::lattice;
    s.fill.count = 300;
    s.fill.height = 0;
    s.window.enabled = false;
    // The walls, wall damping and container of configure(), at a step it accepts; then dt is set.
    scene::Scene fine = s;
    fine.dt = 1e-8;
    physics::Config c = physics::configure(fine);
    c.dt = dt;
    s.dt = dt;
    physics::World w(c);
    physics::Sources src(s, w);
    w.compute_forces();
    const auto steps = static_cast<std::uint64_t>(std::llround(2.0 / dt));
    double late = 0;
    for (std::uint64_t k = 1; k <= steps; ++k) {
        w.step();
        if (2 * k > steps) late = std::max(late, kinetic_energy(w.grains));
    }
    const double v_rest = 1e-3 * d;  // 0.1% of a diameter per second
    return late / (0.5 * static_cast<double>(w.grains.size()) * s.grains.mass * v_rest * v_rest);
}

namespace {

// What every variant of one study shares: the options, the run length, the unit of time, the
// folder the runs go to and the log.
struct Study {
    const AccuracyOptions& opt;
    double until, tau;
    TempDir tmp;
    int run_no = 0;
    void log(const std::string& m) const {
        if (opt.log) opt.log(m);
    }
};

void mark_not_run(AccuracyRow& row) {
    row.wall_per_sim_s = row.cpu_per_sim_s = kNaN;
    row.outflow = row.contacts = row.onset = SeedStat{kNaN, kNaN, {}};
}

// The guard's verdict on dt and the single-collision, gas and pile measurements (no run).
void probe(const Study& st, const scene::Scene& s, double dt, AccuracyRow& row) {
    row.steps_per_collision = physics::derive(s, raw_config(s, dt)).steps_per_collision;
    try {
        physics::configure(s);
        const std::string w = physics::dt_warning(s);
        if (!w.empty()) {
            row.guard = "warn";
            row.guard_message = w;
        }
    } catch (const scene::SceneError& e) {
        row.guard = "refused";
        row.guard_message = e.what();
    }
    row.restitution = restitution_at(s, dt, 1.0);
    row.gas_drift = gas_energy_drift(s, dt, st.opt.gas_time);
    row.pile_ke_ratio = pile_rest_ratio(s, dt);
    st.log(row.variant + ": " + std::to_string(row.steps_per_collision) + " steps per collision, guard " + row.guard +
           ", restitution " + g6(row.restitution) + ", gas energy drift " + g6(row.gas_drift) +
           ", resting pile KE / rest bound " + g6(row.pile_ke_ratio));
}

// The scene run once per seed: outflow, window contacts and onset over the seeds, and the cost.
void run_seeds(Study& st, scene::Scene s, AccuracyRow& row) {
    std::vector<double> outflow, contacts, onset;
    double wall = 0, cpu = 0;
    for (int seed = 1; seed <= st.opt.seeds; ++seed) {
        s.seed = static_cast<std::uint64_t>(seed);
        RunOptions ro;
        ro.out_dir = (st.tmp.path / ("run" + std::to_string(++st.run_no))).string();
        fs::create_directories(ro.out_dir);
        RunResult r;
        const double c0 = cpu_seconds();
        try {
            r = run_scene(s, ro);
        } catch (const physics::PhysicsError& e) {  // the integration broke down: say so
            fs::remove_all(ro.out_dir);
            row.guard_message = std::string("seed ") + std::to_string(seed) + " failed: " + e.what();
            row.guard = "failed";
            st.log("  " + row.guard_message);
            mark_not_run(row);
            return;
        }
        cpu += (cpu_seconds() - c0) / s.until;
        fs::remove_all(ro.out_dir);
        outflow.push_back(r.mean("outflow_rate"));
        contacts.push_back(r.mean("window_contacts"));
        if (r.onset.onset) onset.push_back(*r.onset.onset);
        wall += r.physics_seconds() / s.until;
        st.log("  seed " + std::to_string(seed) + ": outflow " + g6(outflow.back()) + " 1/s, window contacts " +
               g6(contacts.back()) + ", onset " + (r.onset.onset ? g6(*r.onset.onset) + " s" : "none") + ", " +
               g6(r.physics_seconds()) + " s wall, " + g6(cpu_seconds() - c0) + " s cpu");
    }
    row.ran = true;
    row.wall_per_sim_s = wall / st.opt.seeds;
    row.cpu_per_sim_s = cpu / st.opt.seeds;
    row.outflow = stat(outflow);
    row.contacts = stat(contacts);
    row.onset_found = static_cast<int>(onset.size());
    row.onset = onset.empty() ? SeedStat{kNaN, kNaN, {}} : stat(onset);
}

// One variant: the scene as loaded with `extra` overrides, then dt (and skin when > 0) set.
AccuracyRow measure_variant(Study& st, const std::string& study, const std::string& variant,
                            const std::vector<std::string>& extra, double dt, double skin) {
    std::vector<std::string> sets = st.opt.sets;
    sets.insert(sets.end(), extra.begin(), extra.end());
    scene::Scene s = scene::load_scene(st.opt.scene_path, sets);
    s.dt = dt;
    if (skin > 0) s.neighbours.skin = skin;
    s.until = st.until;
    s.output.mean_from = st.until / 2;
    s.movie.enabled = s.frames.enabled = s.dump.enabled = false;
    s.snapshots.times.clear();
    AccuracyRow row;
    row.study = study;
    row.variant = variant;
    row.dt = dt;
    row.dt_tau = dt / st.tau;
    probe(st, s, dt, row);
    if (row.guard == "refused")
        mark_not_run(row);
    else
        run_seeds(st, s, row);
    return row;
}

// The row's errors against the row it is compared with.
void compare(AccuracyRow& r, const AccuracyRow& base_row) {
    r.err_restitution = std::abs(r.restitution - base_row.restitution);
    r.err_gas = std::abs(r.gas_drift - base_row.gas_drift);
    if (!r.ran) {
        r.err_outflow = r.err_contacts = r.max_seed_diff_outflow = r.max_seed_diff_contacts = r.err_onset = kNaN;
        return;
    }
    r.err_outflow = std::abs(r.outflow.mean - base_row.outflow.mean) / base_row.outflow.mean;
    r.err_contacts = std::abs(r.contacts.mean - base_row.contacts.mean) / base_row.contacts.mean;
    const int n = static_cast<int>(r.outflow.values.size());
    r.err_onset = r.onset_found == n && base_row.onset_found == n ? std::abs(r.onset.mean - base_row.onset.mean) : kNaN;
    r.identical = true;
    // NaN (no exit or no window grain in the averaging interval) matches NaN.
    const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
    for (std::size_t k = 0; k < r.outflow.values.size(); ++k) {
        r.max_seed_diff_outflow = std::max(
            r.max_seed_diff_outflow, std::abs(r.outflow.values[k] - base_row.outflow.values[k]) / base_row.outflow.mean);
        r.max_seed_diff_contacts =
            std::max(r.max_seed_diff_contacts,
                     std::abs(r.contacts.values[k] - base_row.contacts.values[k]) / base_row.contacts.mean);
        r.identical = r.identical && same(r.outflow.values[k], base_row.outflow.values[k]) &&
                      same(r.contacts.values[k], base_row.contacts.values[k]);
    }
}

// The index of the --dt row the normal-law and skin variants run at (0 when not given).
std::size_t variants_row(const AccuracyOptions& opt, const std::vector<AccuracyRow>& rows) {
    if (!(opt.variants_dt > 0)) return 0;
    std::size_t vi = rows.size();
    for (std::size_t k = 0; k < opt.dts.size(); ++k)
        if (std::abs(opt.dts[k] - opt.variants_dt) <= 1e-9 * opt.variants_dt) vi = k;
    if (vi == rows.size())
        throw std::invalid_argument("the variants' dt " + g6(opt.variants_dt) + " s is not in the --dt list");
    if (!rows[vi].ran)
        throw std::invalid_argument("the variants' dt " + g6(opt.variants_dt) + " s could not be run: " +
                                    rows[vi].guard_message);
    return vi;
}

}  // namespace

std::vector<AccuracyRow> accuracy_study(const AccuracyOptions& opt) {
    const scene::Scene base = scene::load_scene(opt.scene_path, opt.sets);
    Study st{opt, opt.until > 0 ? opt.until : base.until, tau_of(base), {}, 0};
    std::vector<AccuracyRow> rows;
    // The time step: the finest is the reference.
    for (double dt : opt.dts) {
        char v[64];
        std::snprintf(v, sizeof v, "dt=%gtau", dt / st.tau);
        rows.push_back(measure_variant(st, "dt", v, {}, dt, 0));
    }
    rows.front().reference = true;
    if (!rows.front().ran)
        throw std::invalid_argument("the finest dt " + g6(opt.dts.front()) + " s is refused by the guard: " +
                                    rows.front().guard_message);
    const AccuracyRow ref = rows.front();
    for (auto& r : rows) r.compared_with = ref.variant;
    // The normal-law and skin variants run at one dt of the list and are compared with that dt's row.
    const AccuracyRow vref = rows[variants_row(opt, rows)];
    auto as_reference = [&](const std::string& study, const std::string& variant) {
        AccuracyRow r = vref;
        r.study = study;
        r.variant = variant;
        r.reference = false;
        return r;
    };
    // The normal law at the reference dt, against the scene's own law.
    if (opt.study_normal)
        for (auto law : {scene::NormalLaw::hertz, scene::NormalLaw::hertz_literal, scene::NormalLaw::linear}) {
            const std::string name = std::string("normal=") + scene::to_string(law);
            if (law == base.contact.normal)
                rows.push_back(as_reference("normal", name));
            else
                rows.push_back(measure_variant(st, "normal", name,
                                               {std::string("contact.normal=") + scene::to_string(law)}, vref.dt, 0));
        }
    // The neighbour-list skin at the reference dt, against the scene's own skin.
    if (opt.study_skin)
        for (double sk : opt.skins_d) {
            char v[64];
            std::snprintf(v, sizeof v, "skin=%gd", sk);
            const double skin = sk * base.grains.diameter;
            if (std::abs(skin - base.neighbours.skin) <= 1e-9 * base.grains.diameter)
                rows.push_back(as_reference("skin", v));
            else
                rows.push_back(measure_variant(st, "skin", v, {}, vref.dt, skin));
        }
    // The numerics choices at the reference dt, against the scene's own choice.
    if (opt.study_numerics) {
        const auto name_of = [](scene::Precision p, bool fma) {
            return std::string("numerics=") + scene::to_string(p) + (fma ? "+fma" : "");
        };
        for (auto [p, fma] : {std::pair{scene::Precision::double_, false}, std::pair{scene::Precision::double_, true},
                              std::pair{scene::Precision::mixed, false}, std::pair{scene::Precision::mixed, true}}) {
            const std::string name = name_of(p, fma);
            if (p == base.numerics.precision && fma == base.numerics.fma)
                rows.push_back(as_reference("numerics", name));
            else
                rows.push_back(measure_variant(st, "numerics", name,
                                               {std::string("numerics.precision=") + scene::to_string(p),
                                                std::string("numerics.fma=") + (fma ? "true" : "false")},
                                               vref.dt, 0));
        }
    }
    for (auto& r : rows) {
        if (r.study != "dt") r.compared_with = vref.variant;
        compare(r, r.study == "dt" ? ref : vref);
    }
    // The other integrator at every dt, against the scene's own integrator at the finest dt: the
    // error of each (scheme, dt) against one reference, beside its cost.
    if (opt.study_integrator) {
        const bool verlet = base.numerics.integrator == scene::Integrator::verlet;
        const scene::Integrator other = verlet ? scene::Integrator::symplectic_euler : scene::Integrator::verlet;
        for (double dt : opt.dts) {
            char v[64];
            std::snprintf(v, sizeof v, "%s dt=%gtau", verlet ? "euler" : "verlet", dt / st.tau);
            AccuracyRow r = measure_variant(st, "integrator", v,
                                            {std::string("numerics.integrator=") + scene::to_string(other)}, dt, 0);
            r.compared_with = ref.variant;
            compare(r, ref);
            rows.push_back(std::move(r));
        }
    }
    return rows;
}

namespace {
const char* kCsvHeader =
    "study,variant,reference,compared_with,dt_tau,dt_s,steps_per_collision,guard,wall_s_per_sim_s,cpu_s_per_sim_s,"
    "speedup,restitution,"
    "err_restitution,gas_drift,err_gas,outflow_mean,outflow_sd,err_outflow,max_seed_diff_outflow,contacts_mean,"
    "contacts_sd,err_contacts,max_seed_diff_contacts,identical_to_reference,pile_ke_over_rest_bound,seeds,onset_found,onset_mean,onset_sd,err_onset";

double speedup(const AccuracyRow& r, const std::vector<AccuracyRow>& rows) {
    for (const auto& q : rows)
        if (q.reference && q.study == "dt") return q.cpu_per_sim_s / r.cpu_per_sim_s;
    return kNaN;
}
}  // namespace

std::string accuracy_csv(const std::vector<AccuracyRow>& rows) {
    std::string out = std::string(kCsvHeader) + "\n";
    for (const auto& r : rows) {
        const std::vector<std::string> f = {r.study,
                                            r.variant,
                                            r.reference ? "1" : "0",
                                            r.compared_with,
                                            g6(r.dt_tau),
                                            g6(r.dt),
                                            g6(r.steps_per_collision),
                                            r.guard,
                                            g6(r.wall_per_sim_s),
                                            g6(r.cpu_per_sim_s),
                                            g6(r.ran ? speedup(r, rows) : kNaN),
                                            g6(r.restitution),
                                            g6(r.err_restitution),
                                            g6(r.gas_drift),
                                            g6(r.err_gas),
                                            g6(r.outflow.mean),
                                            g6(r.outflow.sd),
                                            g6(r.err_outflow),
                                            g6(r.max_seed_diff_outflow),
                                            g6(r.contacts.mean),
                                            g6(r.contacts.sd),
                                            g6(r.err_contacts),
                                            g6(r.max_seed_diff_contacts),
                                            r.ran ? (r.identical ? "yes" : "no") : "nan",
                                            g6(r.pile_ke_ratio),
                                            std::to_string(r.ran ? r.outflow.values.size() : 0),
                                            std::to_string(r.onset_found),
                                            g6(r.onset.mean),
                                            g6(r.onset.sd),
                                            g6(r.err_onset)};
        for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + f[k];
        out += "\n";
    }
    return out;
}

std::string accuracy_table(const std::vector<AccuracyRow>& rows) {
    std::ostringstream o;
    char b[512];
    std::snprintf(b, sizeof b, "%-20s %8s %7s %7s %7s %7s %8s %8s %9s %8s %12s %7s %7s %11s %7s %5s %8s\n", "variant",
                  "dt/tau", "steps/c", "guard", "cpu/s", "speedup", "e_rest", "d_rest", "gas_drift", "d_gas",
                  "outflow", "d_out", "seed_d", "contacts", "d_cont", "same", "pile");
    o << b;
    std::string study;
    for (const auto& r : rows) {
        if (r.study != study) {
            study = r.study;
            o << "# "
              << (study == "dt"         ? "time step"
                  : study == "normal"   ? "normal law"
                  : study == "numerics" ? "numerics choice"
                  : study == "skin"     ? "neighbour-list skin"
                                        : "integrator")
              << " (d_*: against " << r.compared_with << ")\n";
        }
        const std::string out = r.ran ? g3(r.outflow.mean) + "+-" + g3(r.outflow.sd) : "-";
        const std::string con = r.ran ? g3(r.contacts.mean) + "+-" + g3(r.contacts.sd) : "-";
        std::snprintf(b, sizeof b, "%-20s %8s %7s %7s %7s %7s %8.5f %8s %9s %8s %12s %7s %7s %11s %7s %5s %8s\n",
                      (r.variant + (r.reference ? "*" : "")).c_str(), g3(r.dt_tau).c_str(),
                      g3(r.steps_per_collision).c_str(), r.guard.c_str(), g3(r.ran ? r.cpu_per_sim_s : kNaN).c_str(),
                      g3(r.ran ? speedup(r, rows) : kNaN).c_str(), r.restitution, g3(r.err_restitution).c_str(),
                      g3(r.gas_drift).c_str(), g3(r.err_gas).c_str(), out.c_str(), g3(r.err_outflow).c_str(),
                      g3(r.max_seed_diff_outflow).c_str(), con.c_str(), g3(r.err_contacts).c_str(),
                      r.ran ? (r.identical ? "yes" : "no") : "-", g3(r.pile_ke_ratio).c_str());
        o << b;
    }
    o << "onset (d), seeds that found one: ";
    for (const auto& r : rows)
        if (r.ran && (!r.reference || r.study == "dt"))
            o << r.variant << " " << r.onset_found << "/" << r.outflow.values.size()
              << (r.onset_found ? " at " + g3(r.onset.mean) + "+-" + g3(r.onset.sd) + " s" : "") << "; ";
    o << "\n";
    return o.str();
}

}  // namespace granflow::measure
