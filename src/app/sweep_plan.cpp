#include "app/sweep_plan.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "measure/logs.hpp"
#include "measure/run.hpp"
#include "measure/run_folder.hpp"
#include "physics/config.hpp"
#include "scene/reader.hpp"

namespace granflow::app::sweep {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

Plan read_plan(const std::string& path) {
    toml::table t;
    try {
        t = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        const std::string desc(e.description());
        if (e.source().begin.line == 0)  // as load_scene: no line to point at
            throw scene::SceneError(path + ": cannot read the sweep file (" + desc + ")");
        throw scene::SceneError(path + ":" + std::to_string(e.source().begin.line) + ":" +
                                std::to_string(e.source().begin.column) + ": malformed TOML: " + desc);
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

namespace {

// --- What the sweep was asked: DIR/sweep_definition.toml ------------------------------------

constexpr const char* kDefinitionFile = "sweep_definition.toml";

std::string toml_key(const std::string& k) {
    bool bare = !k.empty();
    for (char c : k)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') bare = false;
    return bare ? k : node_text(toml::value<std::string>(k));
}

std::string value_text(const toml::node& n) {
    if (const auto* d = n.as_floating_point()) return measure::format_double(d->get());
    if (const auto* a = n.as_array()) {
        std::string out = "[";
        for (std::size_t i = 0; i < a->size(); ++i)
            out.append(i ? ", " : "").append(value_text(*a->get(i)));
        return out + "]";
    }
    return node_text(n);
}

// One "dotted.key = value" line per leaf, in the table's (sorted) key order.
void flatten(const toml::table& t, const std::string& prefix, std::string& out) {
    for (auto&& [k, v] : t) {
        const std::string key = prefix + "." + toml_key(std::string(k.str()));
        if (const auto* sub = v.as_table())
            flatten(*sub, key, out);
        else
            out.append(key).append(" = ").append(value_text(v)).append("\n");
    }
}

// The part of the record that is compared: a TOML table per run (its folder), holding the values
// it varies as given and its whole resolved scene (SI), so a change of the sweep file or of the
// base scene that changes any run is seen, and a mere reformatting is not.
std::string definition_body(const std::vector<Job>& jobs, const std::vector<scene::Scene>& scenes) {
    std::string d;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        d.append("\n[").append(toml_key(jobs[i].folder)).append("]\n");
        for (const auto& [k, v] : jobs[i].params)
            d.append("vary.")
                .append(toml_key(k))
                .append(" = ")
                .append(node_text(toml::value<std::string>(v)))
                .append("\n");
        flatten(scene::to_table(scenes[i]), "scene", d);
    }
    return d;
}

std::string definition_file(const std::string& sweep_path, const std::string& body) {
    std::ostringstream o;
    o << "# What the sweep in this folder was asked to run, written by `granflow sweep` when\n"
         "# it began: each run's folder, the values it varies (as given) and its resolved scene\n"
         "# (SI). The same command continues the sweep in this folder only while its sweep file\n"
         "# and base scene give exactly these runs; any other sweep needs its own --out folder.\n"
         "# Lines starting with # are not compared. The sweep file then, "
      << sweep_path << ":\n";
    std::ifstream in(sweep_path);
    for (std::string line; std::getline(in, line);) o << "#   " << line << "\n";
    o << body;
    return o.str();
}

struct Section {
    std::string name;
    std::vector<std::string> lines;
};

std::vector<Section> sections(const std::string& text) {
    std::vector<Section> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        if (line[0] == '[') {
            out.push_back({line.substr(1, line.size() - 2), {}});
        } else {
            if (out.empty()) out.push_back({"", {}});
            out.back().lines.push_back(line);
        }
    }
    return out;
}

// Empty when the recorded definition equals this one, else where they first differ.
std::string definition_difference(const std::string& recorded, const std::string& now,
                                  const std::string& here) {
    const auto a = sections(recorded), b = sections(now);
    std::ostringstream o;
    for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
        if (i >= a.size()) {
            o << "it has " << a.size() << " runs, " << here << " gives " << b.size() << " (run "
              << b[i].name << " is new)";
            return o.str();
        }
        if (i >= b.size()) {
            o << "it has " << a.size() << " runs, " << here << " gives " << b.size() << " (its run "
              << a[i].name << " is not in this sweep)";
            return o.str();
        }
        if (a[i].name != b[i].name) {
            o << "its runs differ from " << here << "'s: " << a[i].name << " there, " << b[i].name
              << " in " << here;
            return o.str();
        }
        const auto& la = a[i].lines;
        const auto& lb = b[i].lines;
        for (std::size_t j = 0; j < std::max(la.size(), lb.size()); ++j) {
            const std::string x = j < la.size() ? la[j] : "(nothing)";
            const std::string y = j < lb.size() ? lb[j] : "(nothing)";
            if (x == y) continue;
            const auto kx = x.find(" = "), ky = y.find(" = ");
            if (kx != std::string::npos && ky != std::string::npos &&
                x.substr(0, kx) == y.substr(0, ky))
                o << "run " << a[i].name << " has " << x << " there, " << y.substr(ky + 3) << " in "
                  << here;
            else
                o << "run " << a[i].name << " has " << x << " there, " << y << " in " << here;
            return o.str();
        }
    }
    return "";
}


}  // namespace

// How far a run's summary.json says it got, in s (NaN: no summary).
double simulated_seconds(const std::string& dir) {
    const auto m = measure::RunFolder(dir).read_summary();
    return m ? m->simulated_seconds : NAN;
}

// Complete: the run reached its `until` and was not interrupted (the summary is written last, and
// a failed run's folder has its summary removed by the sweep).
bool is_complete(const std::string& dir, const scene::Scene& s) {
    const auto m = measure::RunFolder(dir).read_summary();
    return m && !m->interrupted && (m->steps == measure::total_steps(s) || m->stopped_at_onset);
}

// Resumable: a checkpoint of this very run (the same overrides of the same base scene).
bool is_resumable(const std::string& dir, const Job& j) {
    std::error_code ec;
    if (!fs::exists(dir + "/checkpoint.bin", ec)) return false;
    try {
        return measure::read_checkpoint(dir + "/checkpoint.bin").overrides == j.sets;
    } catch (const std::runtime_error&) {
        return false;
    }
}

Sweep make_sweep(const std::string& path, const std::string& out) {
    Sweep s;
    s.path = path;
    s.out = out;
    s.plan = read_plan(path);
    s.jobs = expand(s.plan);
    // Every run's scene is read and checked (with the law-dependent checks of `granflow run`)
    // before anything starts.
    for (const auto& j : s.jobs) {
        s.scenes.push_back(scene::load_scene(s.plan.scene, j.sets));
        physics::configure(s.scenes.back());
    }
    return s;
}

std::vector<std::string> Sweep::run_args(std::size_t i) const {
    const std::string d = dir(i);
    // --force: the folder is the sweep's own and holds the run's log already.
    if (state[i] == RunState::resumable)
        return {"run", "--resume", d + "/" + measure::run_files::checkpoint, "--out", d, "--force"};
    std::vector<std::string> args = {"run", plan.scene, "--out", d, "--force"};
    for (const auto& set : jobs[i].sets) args.insert(args.end(), {"--set", set});
    return args;
}

std::string claim_folder(const Sweep& s) {
    const std::string body = definition_body(s.jobs, s.scenes);
    const std::string def_path = s.out + "/" + kDefinitionFile;
    std::error_code ec;
    if (fs::exists(s.out, ec) && !fs::is_directory(s.out, ec)) return "--out " + s.out + ": exists and is not a folder";
    if (fs::exists(def_path, ec)) {
        const std::string diff = definition_difference(measure::read_text_file(def_path), body, s.path);
        if (diff.empty()) return "";
        return "--out " + s.out + " holds a different sweep (" + def_path + "): " + diff +
               "; its runs are not this sweep's and are left as they are. Give this sweep a new --out folder.";
    }
    if (fs::exists(s.out, ec) && !fs::is_empty(s.out, ec))
        return "--out " + s.out + ": folder is not empty and holds no " + kDefinitionFile +
               ", so it is not a sweep's folder (or one made by an older granflow); give this sweep a new --out "
               "folder.";
    fs::create_directories(s.out, ec);
    if (ec) return "--out " + s.out + ": cannot create folder: " + ec.message();
    try {
        measure::write_text_file(def_path, definition_file(s.path, body));
    } catch (const std::exception& e) {
        return "--out " + s.out + ": cannot write " + kDefinitionFile + ": " + e.what();
    }
    return "";
}

void survey(Sweep& s) {
    s.state.assign(s.jobs.size(), RunState::to_start);
    std::error_code ec;
    for (std::size_t i = 0; i < s.jobs.size(); ++i) {
        const std::string d = s.dir(i);
        if (is_complete(d, s.scenes[i]))
            s.state[i] = RunState::complete;
        else if (is_resumable(d, s.jobs[i]))
            s.state[i] = RunState::resumable;
        else
            fs::remove_all(d, ec);
    }
}

}  // namespace granflow::app::sweep
