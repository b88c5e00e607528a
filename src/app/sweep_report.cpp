#include "app/sweep_report.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <toml++/toml.h>

#include "measure/logs.hpp"
#include "measure/run_folder.hpp"
#include "scene/reader.hpp"

namespace granflow::app::sweep {

namespace {

// Row of sweep.csv: what a complete run's summary.json says.
struct Row {
    std::optional<double> onset, crossing;
    double outflow = NAN, density = NAN, packing = NAN, T = NAN, contacts = NAN, sin2 = NAN, from = NAN, to = NAN;
    double final_n = NAN;
};

Row summarise(const measure::RunSummary& m) {
    auto mean = [&](const char* c) {
        const auto it = m.means.find(c);
        return it == m.means.end() ? NAN : it->second;
    };
    Row r;
    r.onset = m.onset;
    r.crossing = m.contacts_crossing;
    r.outflow = mean("outflow_rate");
    r.density = mean("window_density");
    r.packing = mean("window_packing");
    r.T = mean("window_T_over_m");
    r.contacts = mean("window_contacts");
    r.sin2 = mean("window_sin2");
    r.from = m.mean_from;
    r.to = m.mean_to;
    const auto n = m.last_row.find("n_channel");
    r.final_n = n == m.last_row.end() ? NAN : n->second;
    return r;
}

}  // namespace

void write_report(const Sweep& s) {
    const std::size_t n = s.jobs.size();
    std::vector<std::optional<Row>> rows(n);
    for (std::size_t i = 0; i < n; ++i)
        if (s.state[i] == RunState::complete)
            if (const auto m = measure::RunFolder(s.dir(i)).read_summary()) rows[i] = summarise(*m);
    measure::AtomicFile csv(s.out + "/sweep.csv");
    auto& o = csv.out();
    for (const auto& ax : s.plan.axes) o << ax.key << ',' << ax.key << "_si,";
    o << "seed,folder,onset_time,contacts_crossing_time,stats_from,stats_to,mean_outflow,"
         "window_density,window_packing,window_T_over_m,window_contacts,window_sin2,final_n_channel\n";
    auto num = [](double v) { return measure::format_double(v); };
    auto opt = [](const std::optional<double>& v) {
        return v ? measure::format_double(*v) : std::string("none");
    };
    auto quoted = [](const std::string& v) {
        std::string q = "\"";
        for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
        return q + "\"";
    };
    for (std::size_t i = 0; i < n; ++i) {
        if (!rows[i]) continue;
        const Row& r = *rows[i];
        const toml::table resolved = scene::to_table(s.scenes[i]);
        for (const auto& [k, v] : s.jobs[i].params) {
            // The value as given, and resolved to SI (empty when the key is not a number).
            const auto si = resolved.at_path(k).value<double>();
            o << quoted(v) << ',' << (si ? num(*si) : std::string()) << ',';
        }
        o << s.jobs[i].seed << ',' << s.jobs[i].folder << ',' << opt(r.onset) << ',' << opt(r.crossing)
          << ',' << num(r.from) << ',' << num(r.to) << ',' << num(r.outflow) << ','
          << num(r.density) << ',' << num(r.packing) << ',' << num(r.T) << ',' << num(r.contacts) << ',' << num(r.sin2)
          << ',' << num(r.final_n) << '\n';
    }
    csv.commit();
    // Fraction of runs that turned dense at each parameter set, with its binomial standard error
    // sqrt(p (1 - p) / n).
    std::map<std::string, std::pair<int, int>> dense;  // label -> (dense, total)
    std::vector<std::string> order;
    for (std::size_t i = 0; i < n; ++i) {
        if (!rows[i]) continue;
        std::string lab;
        for (const auto& [k, v] : s.jobs[i].params) lab.append(k).append("=").append(v).append(" ");
        if (!dense.count(lab)) order.push_back(lab);
        auto& [d, total] = dense[lab];
        d += rows[i]->onset ? 1 : 0;
        ++total;
    }
    for (const auto& lab : order) {
        const auto [d, total] = dense[lab];
        const double p = static_cast<double>(d) / total;
        std::fprintf(stderr, "granflow sweep: %s dense in %d of %d runs (fraction %.2f +- %.2f)\n",
                     lab.c_str(), d, total, p, std::sqrt(p * (1 - p) / total));
    }
}

}  // namespace granflow::app::sweep
