#include "measure/run_folder.hpp"

#include <toml++/toml.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "measure/discharge.hpp"
#include "measure/logs.hpp"
#include "measure/run.hpp"
#include "physics/walls.hpp"
#include "scene/reader.hpp"

namespace granflow::measure {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

bool matches(const std::string& name, const std::string& pattern) {
    const auto star = pattern.find('*');
    if (star == std::string::npos) return name == pattern || name == pattern + ".part";
    const std::string pre = pattern.substr(0, star), suf = pattern.substr(star + 1);
    auto ends = [&](const std::string& s) {
        return name.size() >= pre.size() + s.size() && name.rfind(pre, 0) == 0 &&
               name.compare(name.size() - s.size(), s.size(), s) == 0;
    };
    return ends(suf) || ends(suf + ".part");
}

// A number, or null when it is not finite (JSON has no NaN: readers such as pandas then keep the
// column numeric).
json number(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}
json time_or_null(const std::optional<double>& t) {
    return t ? json(*t) : json(nullptr);
}

json to_json(const toml::node& n) {
    if (const auto* t = n.as_table()) {
        json o = json::object();
        for (auto&& [k, v] : *t) o[std::string(k.str())] = to_json(v);
        return o;
    }
    if (const auto* a = n.as_array()) {
        json o = json::array();
        for (auto&& v : *a) o.push_back(to_json(v));
        return o;
    }
    if (const auto* v = n.as_floating_point()) return number(v->get());
    if (const auto* v = n.as_integer()) return v->get();
    if (const auto* v = n.as_boolean()) return v->get();
    if (const auto* v = n.as_string()) return v->get();
    return nullptr;
}

std::optional<double> optional_number(const json& j) {
    if (!j.is_number()) return std::nullopt;
    return j.get<double>();
}
double number_or_nan(const json& j) {
    return j.is_number() ? j.get<double>() : std::nan("");
}

// The clogs block: the clog time, the restart, the count, and the avalanche size over the "full"
// avalanches (mean and its standard error s / sqrt(n)).
json clogs_json(const Run& run) {
    const ClogDetector& det = run.clog_detector();
    if (!det.active()) return nullptr;
    const std::vector<Avalanche> av = det.avalanches(run.sources().exits());
    const AvalancheStats st = ClogDetector::stats(av);
    return {{"time", run.scene().clog.time},
            {"restart", scene::to_string(run.scene().clog.restart)},
            {"count", det.clogs().size()},
            {"clogged_at_end", det.clogged()},
            {"removed_grains", det.removed()},
            {"avalanches", av.size()},
            {"full_avalanches", st.full},
            {"mean_avalanche", number(st.mean)},
            {"mean_avalanche_std_error", number(st.std_error)},
            {"avalanche_rule", "full: between two clogs; the first (from the first exit) and the cut one "
                               "(flowing at the run's end) are not counted"}};
}

}  // namespace

void RunFolder::clear(const std::vector<std::string>& outputs, const std::string& keep) const {
    std::vector<std::string> names = {run_files::timeseries, run_files::exits,      run_files::state,
                                      run_files::summary,    run_files::checkpoint, run_files::failed_state,
                                      run_files::clogs,      run_files::avalanches};
    names.insert(names.end(), outputs.begin(), outputs.end());
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) return;
    for (const auto& e : fs::directory_iterator(dir_, ec)) {
        const std::string n = e.path().filename().string();
        if (!keep.empty() && fs::equivalent(e.path(), keep, ec)) continue;
        for (const auto& pattern : names)
            if (matches(n, pattern)) {
                // A named folder (frames/, dumps/) goes whole; a pattern takes files only.
                if (pattern.find('*') == std::string::npos)
                    fs::remove_all(e.path(), ec);
                else
                    fs::remove(e.path(), ec);
                break;
            }
    }
}

std::string RunFolder::prepare(bool force, const std::vector<std::string>& outputs,
                               const std::string& keep) const {
    std::error_code ec;
    if (fs::exists(dir_, ec)) {
        if (!fs::is_directory(dir_, ec)) return "--out " + dir_ + ": exists and is not a folder";
        if (!fs::is_empty(dir_, ec) && !force)
            return "--out " + dir_ + ": folder exists and is not empty; pass --force to write into it";
    }
    if (force) clear(outputs, keep);
    fs::create_directories(dir_, ec);
    if (ec) return "--out " + dir_ + ": cannot create folder: " + ec.message();
    if (access(dir_.c_str(), W_OK) != 0) return "--out " + dir_ + ": folder is not writable";
    return "";
}

void RunFolder::write_summary(const json& j) const {
    write_text_file(path(run_files::summary), j.dump(2) + "\n");
}

std::optional<RunSummary> RunFolder::read_summary() const {
    const std::string text = read_text_file(path(run_files::summary));
    if (text.empty()) return std::nullopt;
    const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("steps") || !j["steps"].is_number_unsigned() ||
        !j.contains("interrupted") || !j["interrupted"].is_boolean())
        return std::nullopt;
    RunSummary s;
    s.steps = j["steps"].get<std::uint64_t>();
    s.interrupted = j["interrupted"].get<bool>();
    s.stopped_at_onset = j.value("stopped_at_onset", false);
    s.simulated_seconds = number_or_nan(j.value("simulated_seconds", json()));
    if (j.contains("onset") && j["onset"].is_object()) {
        s.onset = optional_number(j["onset"].value("time", json()));
        s.contacts_crossing = optional_number(j["onset"].value("contacts_crossing", json()));
    }
    if (j.contains("means") && j["means"].is_object()) {
        const json& m = j["means"];
        s.mean_from = number_or_nan(m.value("from", json()));
        s.mean_to = number_or_nan(m.value("to", json()));
        if (m.contains("values") && m["values"].is_object())
            for (auto it = m["values"].begin(); it != m["values"].end(); ++it)
                s.means[it.key()] = number_or_nan(it.value());
    }
    if (j.contains("last_row") && j["last_row"].is_object())
        for (auto it = j["last_row"].begin(); it != j["last_row"].end(); ++it)
            s.last_row[it.key()] = number_or_nan(it.value());
    s.exited = number_or_nan(j.value("exited", json()));
    if (j.contains("discharge")) {
        s.discharge = true;
        if (j["discharge"].is_object()) {
            s.discharge_rate = optional_number(j["discharge"].value("rate", json()));
            s.discharge_std_error = optional_number(j["discharge"].value("std_error", json()));
        }
    }
    if (j.contains("clogs") && j["clogs"].is_object()) {
        const json& c = j["clogs"];
        s.clogs = true;
        s.clog_count = optional_number(c.value("count", json()));
        s.full_avalanches = optional_number(c.value("full_avalanches", json()));
        s.mean_avalanche = optional_number(c.value("mean_avalanche", json()));
        s.mean_avalanche_std_error = optional_number(c.value("mean_avalanche_std_error", json()));
        if (c.contains("clogged_at_end") && c["clogged_at_end"].is_boolean())
            s.clogged_at_end = c["clogged_at_end"].get<bool>();
    }
    return s;
}

json summary_json(const Run& run) {
    const scene::Scene& s = run.scene();
    const RunResult& res = run.result();
    const physics::Derived& d = run.derived();
    json means = json::object(), last = json::object();
    for (std::size_t c = 0; c < res.columns.size(); ++c) means[res.columns[c]] = number(res.means[c]);
    const std::vector<double> last_values = values(run.last_row());
    for (std::size_t c = 0; c < res.columns.size(); ++c) last[res.columns[c]] = number(last_values[c]);
    json j;
    j["scene_file"] = s.source;
    j["scene"] = to_json(scene::to_table(s));
    j["derived"] = {{"wall_gamma", number(run.config().laws.wall_gamma)},
                    {"friction_and_spin", run.config().friction},
                    {"collision_time", number(d.collision_time)},
                    {"wall_collision_time", number(d.wall_collision_time)},
                    {"impact_speed", number(d.impact_speed)},
                    {"steps_per_collision", number(d.steps_per_collision)},
                    {"inflow_band_packing", number(d.inflow_packing)}};
    j["seed"] = s.seed;
    j["build_id"] = build_id();
    j["steps"] = res.steps;
    j["simulated_seconds"] = number(run.world().time);
    j["wall_seconds"] = number(res.wall_seconds);
    j["threads"] = run.config().threads;
    j["grain_steps"] = number(res.grain_steps);
    j["capture_seconds"] = number(res.capture_seconds);
    j["grain_steps_per_second"] = number(res.grain_steps_per_second());
    j["inserted"] = res.inserted;
    j["dropped"] = res.dropped;
    j["exited"] = res.exited;
    j["final_grains"] = res.final_grains;
    j["interrupted"] = res.interrupted;
    j["stopped_at_onset"] = res.stopped_at_onset;
    // The segments the geometry expanded into, as the run began (gates included).
    j["walls"] = physics::describe_walls(run.config());
    j["means"] = {{"from", number(res.mean_from)}, {"to", number(res.mean_to)}, {"values", means}};
    j["last_row"] = last;
    // Without inflow: the discharge rate over the steady part (measure/discharge.hpp), or null.
    if (!(s.inflow.rate > 0)) {
        std::vector<double> times;
        for (const auto& e : run.sources().exits()) times.push_back(e.t_exit);
        const auto q = discharge_rate(times);
        j["discharge"] = q ? json{{"rate", q->rate},
                                  {"std_error", q->std_error},
                                  {"from", q->from},
                                  {"to", q->to},
                                  {"exits", q->exits},
                                  {"window", "from the ceil(0.2 N)-th to the floor(0.8 N)-th exit of the N in the run"}}
                           : json(nullptr);
    }
    // Clogs (measure/clogs.hpp): null when the scene has no opening to clog.
    j["clogs"] = clogs_json(run);
    // The onset: a time in s, or null when the criterion never held (docs/REPRODUCTION.md).
    j["onset"] = {{"time", time_or_null(res.onset.onset)},
                  {"contacts_crossing", time_or_null(res.onset.contacts_crossing)}};
    return j;
}

}  // namespace granflow::measure
