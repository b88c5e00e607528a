#include "app/sweep_plan.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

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

// The part of the record that is compared: under [runs], a table per run (its folder), holding
// the values it varies as given (vary) and its whole resolved scene (scene, SI), so a change of
// the sweep file or of the base scene that changes any run is seen, and a mere reformatting is
// not. Written by toml++ (every scene round-trips, obstacles and walls included), read back and
// compared as parsed tables.
toml::table definition_table(const std::vector<Job>& jobs,
                             const std::vector<scene::Scene>& scenes) {
    toml::table runs;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        toml::table vary;
        for (const auto& [k, v] : jobs[i].params) vary.insert(k, v);
        runs.insert(jobs[i].folder,
                    toml::table{{"vary", std::move(vary)}, {"scene", scene::to_table(scenes[i])}});
    }
    return toml::table{{"runs", std::move(runs)}};
}

std::string definition_file(const std::string& sweep_path, const toml::table& body) {
    std::ostringstream o;
    o << "# What the sweep in this folder was asked to run, written by `granflow sweep` when\n"
         "# it began: each run's folder, the values it varies (as given) and its resolved scene\n"
         "# (SI). The same command continues the sweep in this folder only while its sweep file\n"
         "# and base scene give exactly these runs; any other sweep needs its own --out folder.\n"
         "# The tables are compared as parsed, so comments and layout do not count. The sweep\n"
         "# file then, "
      << sweep_path << ":\n";
    std::ifstream in(sweep_path);
    for (std::string line; std::getline(in, line);) o << "#   " << line << "\n";
    o << body << "\n";
    return o.str();
}

// A value as a message shows it: numbers as the shortest text that reads back the same,
// strings quoted, arrays and tables inline.
std::string shown(const toml::node* n) {
    if (!n) return "(nothing)";
    if (const auto* d = n->as_floating_point()) return measure::format_double(d->get());
    if (const auto* a = n->as_array()) {
        std::string out = "[";
        for (std::size_t i = 0; i < a->size(); ++i)
            out.append(i ? ", " : "").append(shown(a->get(i)));
        return out + "]";
    }
    if (const auto* t = n->as_table()) {
        std::string out = "{";
        bool first = true;
        for (auto&& [k, v] : *t) {
            out.append(first ? " " : ", ").append(k.str()).append(" = ").append(shown(&v));
            first = false;
        }
        return out + (first ? "}" : " }");
    }
    if (const auto* str = n->as_string()) return node_text(toml::value<std::string>(str->get()));
    return node_text(*n);
}

// Two values of the same type and the same value (numbers exactly; NaN equals NaN).
bool same_value(const toml::node& a, const toml::node& b) {
    if (a.type() != b.type()) return false;
    if (const auto* f = a.as_floating_point()) {
        const double x = f->get(), y = b.as_floating_point()->get();
        return x == y || (std::isnan(x) && std::isnan(y));
    }
    if (const auto* i = a.as_integer()) return i->get() == b.as_integer()->get();
    if (const auto* t = a.as_string()) return t->get() == b.as_string()->get();
    if (const auto* v = a.as_boolean()) return v->get() == b.as_boolean()->get();
    return node_text(a) == node_text(b);
}

struct Difference {
    std::string path;
    const toml::node *was, *now;
};

// Every path under which a and b differ, with what each holds there, in key order.
void differences(const toml::node* a, const toml::node* b, const std::string& path,
                 std::vector<Difference>& out) {
    const toml::table* ta = a ? a->as_table() : nullptr;
    const toml::table* tb = b ? b->as_table() : nullptr;
    if (ta && tb) {
        std::vector<std::string> keys;
        for (auto&& [k, v] : *ta) keys.emplace_back(k.str());
        for (auto&& [k, v] : *tb)
            if (!ta->contains(k.str())) keys.emplace_back(k.str());
        for (const std::string& k : keys)
            differences(ta->get(k), tb->get(k), path.empty() ? k : path + "." + k, out);
        return;
    }
    const toml::array* aa = a ? a->as_array() : nullptr;
    const toml::array* ab = b ? b->as_array() : nullptr;
    if (aa && ab && aa->size() == ab->size()) {
        for (std::size_t i = 0; i < aa->size(); ++i)
            differences(aa->get(i), ab->get(i), path + "[" + std::to_string(i) + "]", out);
        return;
    }
    if (a && b && !aa && !ab && !ta && !tb && same_value(*a, *b)) return;
    out.push_back({path, a, b});
}

// Empty when the recorded definition equals this one, else where they first differ.
// A difference is named by a key the run's scene gives (in its file or a --set) before one that
// is derived from others or defaulted (the bounding box of a shape, channel.length, follows from
// its angle): `given` says which scene keys are given.
std::string definition_difference(
    const std::string& recorded_path, const toml::table& now, const std::string& here,
    const std::function<bool(const std::string&, const std::string&)>& given) {
    toml::table recorded;
    try {
        recorded = toml::parse_file(recorded_path);
    } catch (const toml::parse_error& e) {
        return "it cannot be read as TOML (line " + std::to_string(e.source().begin.line) + ": " +
               std::string(e.description()) + "; written by an older granflow?)";
    }
    const toml::table* ra = recorded["runs"].as_table();
    const toml::table* rb = now["runs"].as_table();
    if (!ra) return "it has no [runs] table (written by an older granflow?)";
    std::vector<std::string> na, nb;
    for (auto&& [k, v] : *ra) na.emplace_back(k.str());
    for (auto&& [k, v] : *rb) nb.emplace_back(k.str());
    std::ostringstream o;
    for (std::size_t i = 0; i < std::max(na.size(), nb.size()); ++i) {
        if (i >= na.size()) {
            o << "it has " << na.size() << " runs, " << here << " gives " << nb.size() << " (run "
              << nb[i] << " is new)";
            return o.str();
        }
        if (i >= nb.size()) {
            o << "it has " << na.size() << " runs, " << here << " gives " << nb.size()
              << " (its run " << na[i] << " is not in this sweep)";
            return o.str();
        }
        if (na[i] != nb[i]) {
            o << "its runs differ from " << here << "'s: " << na[i] << " there, " << nb[i] << " in "
              << here;
            return o.str();
        }
        std::vector<Difference> diff;
        differences(ra->get(na[i]), rb->get(nb[i]), "", diff);
        if (diff.empty()) continue;
        const Difference* d = &diff.front();
        for (const Difference& e : diff) {
            std::string key = e.path.rfind("scene.", 0) == 0 ? e.path.substr(6) : "";
            key = key.substr(0, key.find('['));
            if (e.path.rfind("vary.", 0) == 0 || (!key.empty() && given(na[i], key))) {
                d = &e;
                break;
            }
        }
        o << "run " << na[i] << " has " << d->path << " = " << shown(d->was) << " there, "
          << shown(d->now) << " in " << here;
        if (diff.size() > 1) o << " (and " << diff.size() - 1 << " more differences)";
        return o.str();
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
    const toml::table body = definition_table(s.jobs, s.scenes);
    const std::string def_path = s.out + "/" + kDefinitionFile;
    std::error_code ec;
    if (fs::exists(s.out, ec) && !fs::is_directory(s.out, ec)) return "--out " + s.out + ": exists and is not a folder";
    if (fs::exists(def_path, ec)) {
        // A key is given when the reader found it in the scene file or a --set, not a default
        // (Scene::where); a list's entries ("geometry.obstacles") by the list.
        auto given = [&](const std::string& run, const std::string& key) {
            std::size_t i = 0;
            while (i < s.jobs.size() && s.jobs[i].folder != run) ++i;
            if (i == s.jobs.size()) return false;
            const auto& where = s.scenes[i].where;
            std::string k =
                key.rfind("geometry.", 0) == 0 && (key.rfind("geometry.obstacles", 0) == 0 ||
                                                   key.rfind("geometry.walls", 0) == 0)
                    ? key.substr(9, key.find('.', 9) == std::string::npos ? std::string::npos
                                                                          : key.find('.', 9) - 9)
                    : key;
            const auto it = where.find(k);
            return it != where.end() && it->second.find(" (default") == std::string::npos;
        };
        const std::string diff = definition_difference(def_path, body, s.path, given);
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
