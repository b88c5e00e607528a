#include "measure/sample.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "measure/logs.hpp"

namespace granflow::measure {

namespace {
double as_double(std::uint64_t v) {
    return static_cast<double>(v);
}
std::uint64_t as_count(double v) {
    return static_cast<std::uint64_t>(v);
}
}  // namespace

const std::vector<Column>& columns() {
    static const std::vector<Column> c = {
        {"t", [](const Sample& s) { return s.t; }, [](Sample& s, double v) { s.t = v; }},
        {"n_channel", [](const Sample& s) { return static_cast<double>(s.n_channel); },
         [](Sample& s, double v) { s.n_channel = static_cast<int>(v); }},
        {"n_inserted", [](const Sample& s) { return as_double(s.n_inserted); },
         [](Sample& s, double v) { s.n_inserted = as_count(v); }},
        {"n_exited", [](const Sample& s) { return as_double(s.n_exited); },
         [](Sample& s, double v) { s.n_exited = as_count(v); }},
        {"n_dropped", [](const Sample& s) { return as_double(s.n_dropped); },
         [](Sample& s, double v) { s.n_dropped = as_count(v); }},
        {"outflow_rate", [](const Sample& s) { return s.outflow_rate; },
         [](Sample& s, double v) { s.outflow_rate = v; }},
        {"window_n", [](const Sample& s) { return static_cast<double>(s.window.n); },
         [](Sample& s, double v) { s.window.n = static_cast<int>(v); }},
        {"window_density", [](const Sample& s) { return s.window.density; },
         [](Sample& s, double v) { s.window.density = v; }},
        {"window_packing", [](const Sample& s) { return s.window.packing; },
         [](Sample& s, double v) { s.window.packing = v; }},
        {"window_T_over_m", [](const Sample& s) { return s.window.T_over_m; },
         [](Sample& s, double v) { s.window.T_over_m = v; }},
        {"window_contacts", [](const Sample& s) { return s.window.contacts; },
         [](Sample& s, double v) { s.window.contacts = v; }},
        {"window_sin2", [](const Sample& s) { return s.window.sin2; },
         [](Sample& s, double v) { s.window.sin2 = v; }},
        {"kinetic_energy", [](const Sample& s) { return s.kinetic_energy; },
         [](Sample& s, double v) { s.kinetic_energy = v; }},
    };
    return c;
}

std::vector<double> values(const Sample& s) {
    std::vector<double> v;
    v.reserve(columns().size());
    for (const Column& c : columns()) v.push_back(c.get(s));
    return v;
}

std::string csv_header() {
    std::string h;
    for (const Column& c : columns()) h.append(h.empty() ? "" : ",").append(c.name);
    return h + "\n";
}

std::string csv_row(const Sample& s) {
    std::string out;
    for (const Column& c : columns()) {
        if (!out.empty()) out += ',';
        out += format_double(c.get(s));
    }
    return out + "\n";
}

Sample parse_row(std::string_view line) {
    Sample s;
    std::size_t at = 0;
    for (const Column& c : columns()) {
        const std::size_t end = std::min(line.find(',', at), line.size());
        // strtod reads "nan" and "inf" as format_double writes them.
        const std::string field(line.substr(std::min(at, line.size()), end - std::min(at, line.size())));
        c.set(s, std::strtod(field.c_str(), nullptr));
        at = end + 1;
    }
    return s;
}

Sampler::Sampler(const scene::Scene& s, const physics::Config& cfg)
    : s_(s), window_(window_rect(s)), r_max_(cfg.r_max) {}

Sample Sampler::take(const physics::World& w, const physics::Sources& src) {
    Sample out;
    out.t = w.time;
    // Grains at or above the lowest point of the frame (the channel's floor, y = 0).
    const double floor_y = s_.geometry.y0;
    for (double y : w.grains.y) out.n_channel += y >= floor_y;
    out.n_inserted = src.inserted();
    out.n_exited = src.exits().size();
    out.n_dropped = src.dropped();
    const auto& ex = src.exits();
    const double span = std::min(s_.output.outflow_window, w.time);
    while (first_ < ex.size() && ex[first_].t_exit <= w.time - span) ++first_;
    out.outflow_rate = span > 0 ? static_cast<double>(ex.size() - first_) / span : 0.0;
    if (s_.window.enabled) {
        out.window = window_stats(w.grains, window_, r_max_, s_.grains.diameter, s_.grains.mass,
                                  s_.window.contact_gap);
    } else {  // not asked for: not computed
        const double nan = std::numeric_limits<double>::quiet_NaN();
        out.window = {0, nan, nan, nan, nan, nan};
    }
    out.kinetic_energy = kinetic_energy(w.grains);
    return out;
}

}  // namespace granflow::measure
