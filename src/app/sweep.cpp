// `granflow sweep SWEEP.toml --out DIR`: one base scene run over a list of values of any scene
// keys (their Cartesian product) and seeds, several runs at a time, each a `granflow run` child
// process in its own folder DIR/NNN_<values>_seed<S>/. A run whose folder holds a summary.json is
// finished and is not redone, so an interrupted sweep continues where it stopped when the same
// command is given again. DIR/sweep.csv gets one row per run, computed from the run's
// timeseries.csv: the onset (measure::OnsetDetector, the criterion of the scene) and the means of
// the window columns and the outflow over [stats_from, until].
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include <toml++/toml.h>

#include "app/commands.hpp"
#include "measure/logs.hpp"
#include "measure/onset.hpp"
#include "scene/reader.hpp"

extern char** environ;

namespace granflow::app {

namespace fs = std::filesystem;

namespace {

struct Axis {
    std::string key;
    std::vector<std::string> values;  // TOML text of each value, as --set takes it
};

struct Plan {
    std::string scene;  // base scene path
    std::vector<Axis> axes;
    std::vector<long long> seeds;
    std::vector<std::string> sets;  // for every run
    double stats_from = 0;
    double until = 0;  // 0: the scene's
};

struct Job {
    std::string folder;
    std::vector<std::pair<std::string, std::string>> params;  // key, TOML value text
    long long seed = 1;
    std::vector<std::string> sets;
};

std::string node_text(const toml::node& n) {
    std::ostringstream o;
    n.visit([&](auto&& v) { o << v; });
    return o.str();
}

// Folder-safe text of a value: letters, digits, '.', '-' kept, the rest dropped.
std::string label(const std::string& v) {
    std::string out;
    for (char c : v)
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') out += c;
    return out.empty() ? "v" : out;
}

[[noreturn]] void bad(const std::string& file, const toml::node* n, const std::string& what) {
    std::string where = file;
    if (n) where.append(":").append(std::to_string(n->source().begin.line));
    where.append(": ").append(what);
    throw scene::SceneError(where);
}

Plan read_plan(const std::string& path) {
    toml::table t;
    try {
        t = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        throw scene::SceneError(path + ":" + std::to_string(e.source().begin.line) + ": " +
                                std::string(e.description()));
    }
    Plan p;
    const std::string dir = fs::path(path).parent_path().string();
    for (auto&& [k, v] : t) {
        const std::string key(k.str());
        if (key != "scene" && key != "seeds" && key != "set" && key != "stats_from" && key != "until" &&
            key != "vary")
            bad(path, &v, "unknown key '" + key + "' (allowed: scene, seeds, set, stats_from, until, [[vary]])");
    }
    const toml::node* sc = t.get("scene");
    if (!sc || !sc->is_string()) bad(path, sc, "scene = \"FILE.toml\" (the base scene, relative to this file) is required");
    p.scene = sc->as_string()->get();
    if (!p.scene.empty() && p.scene[0] != '/' && !dir.empty()) p.scene = dir + "/" + p.scene;
    if (const toml::node* s = t.get("seeds")) {
        const toml::array* a = s->as_array();
        if (!a || a->empty()) bad(path, s, "seeds must be a non-empty array of integers");
        for (auto&& e : *a) {
            if (!e.is_integer() || e.as_integer()->get() < 0) bad(path, &e, "seeds must be integers >= 0");
            p.seeds.push_back(e.as_integer()->get());
        }
    } else {
        p.seeds = {1};
    }
    if (const toml::node* s = t.get("set")) {
        const toml::array* a = s->as_array();
        if (!a) bad(path, s, "set must be an array of \"key=value\" strings");
        for (auto&& e : *a) {
            if (!e.is_string()) bad(path, &e, "set must be an array of \"key=value\" strings");
            p.sets.push_back(e.as_string()->get());
        }
    }
    for (const char* key : {"stats_from", "until"}) {
        if (const toml::node* s = t.get(key)) {
            const double v = s->is_number() ? s->value_or(0.0) : 0.0;
            if (!(v > 0) || !std::isfinite(v)) bad(path, s, std::string(key) + " must be a number of seconds > 0");
            (std::string(key) == "until" ? p.until : p.stats_from) = v;
        }
    }
    const toml::node* vary = t.get("vary");
    const toml::array* va = vary ? vary->as_array() : nullptr;
    if (!va || va->empty()) bad(path, vary, "[[vary]] tables with key = \"section.name\" and values = [...] are required");
    for (auto&& e : *va) {
        const toml::table* vt = e.as_table();
        if (!vt) bad(path, &e, "each [[vary]] must be a table");
        Axis ax;
        for (auto&& [k, v] : *vt)
            if (k.str() != "key" && k.str() != "values")
                bad(path, &v, "unknown key '" + std::string(k.str()) + "' in [[vary]] (allowed: key, values)");
        const toml::node* kn = vt->get("key");
        const toml::node* vn = vt->get("values");
        if (!kn || !kn->is_string()) bad(path, &e, "[[vary]] needs key = \"section.name\"");
        if (!vn || !vn->is_array() || vn->as_array()->empty()) bad(path, &e, "[[vary]] needs a non-empty values = [...]");
        ax.key = kn->as_string()->get();
        for (auto&& v : *vn->as_array()) ax.values.push_back(node_text(v));
        p.axes.push_back(ax);
    }
    return p;
}

std::vector<Job> expand(const Plan& p) {
    std::vector<Job> jobs;
    std::vector<std::size_t> idx(p.axes.size(), 0);
    int n = 0;
    while (true) {
        for (long long seed : p.seeds) {
            Job j;
            j.seed = seed;
            std::string name;
            for (std::size_t a = 0; a < p.axes.size(); ++a) {
                const std::string& v = p.axes[a].values[idx[a]];
                j.params.emplace_back(p.axes[a].key, v);
                j.sets.push_back(p.axes[a].key + "=" + v);
                const std::string& k = p.axes[a].key;
                name.append("_").append(k.substr(k.rfind('.') + 1)).append("-").append(label(v));
            }
            char num[16];
            std::snprintf(num, sizeof num, "%03d", n++);
            j.folder = std::string(num).append(name).append("_seed").append(std::to_string(seed));
            for (const auto& s : p.sets) j.sets.push_back(s);
            j.sets.push_back("run.seed=" + std::to_string(seed));
            if (p.stats_from > 0) j.sets.push_back("output.mean_from=" + measure::format_double(p.stats_from));
            if (p.until > 0) j.sets.push_back("time.until=" + measure::format_double(p.until));
            jobs.push_back(j);
        }
        std::size_t a = 0;
        for (; a < idx.size(); ++a) {
            if (++idx[a] < p.axes[a].values.size()) break;
            idx[a] = 0;
        }
        if (a == idx.size()) break;
    }
    return jobs;
}

// Row of sweep.csv from a finished run's timeseries.
struct Row {
    std::optional<double> onset, crossing;
    double outflow = NAN, density = NAN, T = NAN, contacts = NAN, sin2 = NAN, from = NAN, to = NAN;
    double final_n = NAN;
};

Row summarise(const std::string& dir, const scene::Scene& s) {
    std::ifstream in(dir + "/timeseries.csv");
    std::string line;
    std::getline(in, line);
    std::map<std::string, int> col;
    {
        std::stringstream h(line);
        std::string c;
        for (int i = 0; std::getline(h, c, ','); ++i) col[c] = i;
    }
    measure::OnsetDetector det(s.inflow.rate, {s.onset.window, s.onset.rise_fraction, s.onset.outflow_fraction,
                                               s.onset.contacts_level});
    Row r;
    double sums[5] = {0, 0, 0, 0, 0};
    int counts[5] = {0, 0, 0, 0, 0};
    const char* names[5] = {"outflow_rate", "window_density", "window_T_over_m", "window_contacts", "window_sin2"};
    while (std::getline(in, line)) {
        std::vector<double> v;
        std::stringstream ls(line);
        std::string f;
        while (std::getline(ls, f, ',')) v.push_back(f == "nan" ? NAN : std::strtod(f.c_str(), nullptr));
        const double t = v[col["t"]];
        if (s.inflow.rate > 0)
            det.add({t, v[col["n_channel"]], v[col["outflow_rate"]], v[col["window_contacts"]]}, v[col["n_exited"]] > 0);
        r.final_n = v[col["n_channel"]];
        if (t >= s.output.mean_from - 0.5 * s.dt) {
            if (std::isnan(r.from)) r.from = t;
            r.to = t;
            for (int c = 0; c < 5; ++c) {
                const double x = v[col[names[c]]];
                if (!std::isnan(x)) {
                    sums[c] += x;
                    ++counts[c];
                }
            }
        }
    }
    double* out[5] = {&r.outflow, &r.density, &r.T, &r.contacts, &r.sin2};
    for (int c = 0; c < 5; ++c) *out[c] = counts[c] ? sums[c] / counts[c] : NAN;
    r.onset = det.result().onset;
    r.crossing = det.result().contacts_crossing;
    return r;
}

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

}  // namespace

int cmd_sweep(const SweepArgs& a) {
    Plan plan;
    std::vector<Job> jobs;
    std::vector<scene::Scene> scenes;
    try {
        plan = read_plan(a.sweep);
        jobs = expand(plan);
        // Every run's scene is read and checked before anything starts.
        for (const auto& j : jobs) {
            scenes.push_back(scene::load_scene(plan.scene, j.sets));
        }
    } catch (const scene::SceneError& e) {
        std::cerr << "granflow: " << e.what() << "\n";
        return 2;
    }
    std::error_code ec;
    fs::create_directories(a.out, ec);
    if (ec) {
        std::cerr << "granflow: --out " << a.out << ": cannot create folder: " << ec.message() << "\n";
        return 2;
    }
    const std::string self = fs::read_symlink("/proc/self/exe", ec).string();
    const int jobs_at_once = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    std::vector<std::size_t> todo;
    int done = 0, failed = 0;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        const std::string dir = a.out + "/" + jobs[i].folder;
        if (fs::exists(dir + "/summary.json")) {
            ++done;
        } else {
            fs::remove_all(dir, ec);  // an interrupted run is redone from the start
            todo.push_back(i);
        }
    }
    std::cerr << "granflow sweep: " << jobs.size() << " runs, " << done << " already finished, " << jobs_at_once
              << " at a time\n";
    std::map<pid_t, std::size_t> running;
    std::size_t next = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while ((next < todo.size() && !g_stop) || !running.empty()) {
        while (!g_stop && next < todo.size() && static_cast<int>(running.size()) < jobs_at_once) {
            const Job& j = jobs[todo[next]];
            const std::string dir = a.out + "/" + j.folder;
            // --force: the folder is the sweep's own and holds the run's log already.
            std::vector<std::string> args = {self, "run", plan.scene, "--out", dir, "--force"};
            for (const auto& s : j.sets) {
                args.push_back("--set");
                args.push_back(s);
            }
            std::vector<char*> argv;
            for (auto& s : args) argv.push_back(s.data());
            argv.push_back(nullptr);
            posix_spawn_file_actions_t fa;
            posix_spawn_file_actions_init(&fa);
            fs::create_directories(dir, ec);
            const std::string log = dir + "/run.log";
            posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            posix_spawn_file_actions_adddup2(&fa, 1, 2);
            pid_t pid;
            if (posix_spawn(&pid, self.c_str(), &fa, nullptr, argv.data(), environ) != 0) {
                std::cerr << "granflow sweep: cannot start " << self << "\n";
                posix_spawn_file_actions_destroy(&fa);
                return 1;
            }
            posix_spawn_file_actions_destroy(&fa);
            running[pid] = todo[next++];
        }
        int status = 0;
        const pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) {
            if (errno == EINTR) {
                if (g_stop)
                    for (auto& [p, i] : running) kill(p, SIGTERM);
                continue;
            }
            break;
        }
        auto it = running.find(pid);
        if (it == running.end()) continue;
        const Job& j = jobs[it->second];
        running.erase(it);
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        ok ? ++done : ++failed;
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cerr << "granflow sweep: [" << done + failed << "/" << jobs.size() << "] " << j.folder
                  << (ok ? " done" : " FAILED (see its run.log)") << ", " << static_cast<long>(el) << " s since start\n";
    }
    if (g_stop) {
        std::cerr << "granflow sweep: interrupted; finished runs are kept, the same command continues\n";
        return 130;
    }

    // sweep.csv, from every finished run.
    measure::AtomicFile csv(a.out + "/sweep.csv");
    auto& o = csv.out();
    for (const auto& ax : plan.axes) o << ax.key << ',' << ax.key << "_si,";
    o << "seed,folder,onset_time,contacts_crossing_time,stats_from,stats_to,mean_outflow,window_density,"
         "window_T_over_m,window_contacts,window_sin2,final_n_channel\n";
    auto num = [](double v) { return measure::format_double(v); };
    auto opt = [](const std::optional<double>& v) { return v ? measure::format_double(*v) : std::string("none"); };
    auto quoted = [](const std::string& v) {
        std::string q = "\"";
        for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
        return q + "\"";
    };
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        const std::string dir = a.out + "/" + jobs[i].folder;
        if (!fs::exists(dir + "/summary.json")) continue;
        const Row r = summarise(dir, scenes[i]);
        const toml::table resolved = scene::to_table(scenes[i]);
        for (const auto& [k, v] : jobs[i].params) {
            // The value as given, and resolved to SI (empty when the key is not a number).
            const auto si = resolved.at_path(k).value<double>();
            o << quoted(v) << ',' << (si ? num(*si) : std::string()) << ',';
        }
        o << jobs[i].seed << ',' << jobs[i].folder << ',' << opt(r.onset) << ',' << opt(r.crossing) << ',' << num(r.from)
          << ',' << num(r.to) << ',' << num(r.outflow) << ',' << num(r.density) << ',' << num(r.T) << ','
          << num(r.contacts) << ',' << num(r.sin2) << ',' << num(r.final_n) << '\n';
    }
    csv.commit();
    // Fraction of runs that turned dense at each parameter set, with its binomial standard error
    // sqrt(p (1 - p) / n).
    std::map<std::string, std::pair<int, int>> dense;  // label -> (dense, total)
    std::vector<std::string> order;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        const std::string dir = a.out + "/" + jobs[i].folder;
        if (!fs::exists(dir + "/summary.json")) continue;
        std::string lab;
        for (const auto& [k, v] : jobs[i].params) lab.append(k).append("=").append(v).append(" ");
        if (!dense.count(lab)) order.push_back(lab);
        auto& [d, n] = dense[lab];
        d += summarise(dir, scenes[i]).onset ? 1 : 0;
        ++n;
    }
    for (const auto& lab : order) {
        const auto [d, n] = dense[lab];
        const double p = static_cast<double>(d) / n;
        std::fprintf(stderr, "granflow sweep: %s dense in %d of %d runs (fraction %.2f +- %.2f)\n", lab.c_str(), d, n,
                     p, std::sqrt(p * (1 - p) / n));
    }
    std::cerr << "granflow sweep: wrote " << a.out << "/sweep.csv (" << done << " runs" << (failed ? ", " : "")
              << (failed ? std::to_string(failed) + " failed" : "") << ")\n";
    return failed ? 1 : 0;
}

}  // namespace granflow::app
