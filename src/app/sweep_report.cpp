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
    measure::RunSummary m;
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
    r.m = m;
    return r;
}

// A derived number for the report: 4 significant digits.
std::string sig4(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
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
         "window_density,window_packing,window_T_over_m,window_contacts,window_sin2,final_n_"
         "channel,"
         "exited,discharge_rate,discharge_rate_std_error,clogs,clogged_at_end,full_avalanches,"
         "mean_avalanche,mean_avalanche_std_error\n";
    auto num = [](double v) { return measure::format_double(v); };
    // A value the run does not have (no onset, no discharge rate, no clogs in this scene): empty,
    // which pandas reads as NaN in a numeric column.
    auto opt = [](const std::optional<double>& v) {
        return v ? measure::format_double(*v) : std::string();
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
        o << s.jobs[i].seed << ',' << s.jobs[i].folder << ',' << opt(r.onset) << ','
          << opt(r.crossing) << ',' << num(r.from) << ',' << num(r.to) << ',' << num(r.outflow)
          << ',' << num(r.density) << ',' << num(r.packing) << ',' << num(r.T) << ','
          << num(r.contacts) << ',' << num(r.sin2) << ',' << num(r.final_n) << ','
          << num(r.m.exited) << ',' << opt(r.m.discharge_rate) << ','
          << opt(r.m.discharge_std_error) << ',' << opt(r.m.clog_count) << ','
          << (r.m.clogged_at_end ? std::string(*r.m.clogged_at_end ? "1" : "0") : std::string())
          << ',' << opt(r.m.full_avalanches) << ',' << opt(r.m.mean_avalanche) << ','
          << opt(r.m.mean_avalanche_std_error) << '\n';
    }
    csv.commit();
    // Per parameter set: with inflow, the fraction of runs that turned dense with its binomial
    // standard error sqrt(p (1 - p) / n); without, the discharge rate (the mean over the runs and
    // its standard error s / sqrt(n), s the sample standard deviation; one run: its fit's
    // error) and, where grains can clog, how many runs ended clogged and the clogs per run.
    std::map<std::string, std::vector<const Row*>> sets;  // label -> its complete runs
    std::vector<std::string> order;
    for (std::size_t i = 0; i < n; ++i) {
        if (!rows[i]) continue;
        std::string lab;
        for (const auto& [k, v] : s.jobs[i].params) lab.append(k).append("=").append(v).append(" ");
        if (!sets.count(lab)) order.push_back(lab);
        sets[lab].push_back(&*rows[i]);
    }
    for (const auto& lab : order) {
        const auto& rs = sets[lab];
        const int total = static_cast<int>(rs.size());
        if (!rs.front()->m.discharge) {
            int d = 0;
            for (const Row* r : rs) d += r->onset ? 1 : 0;
            const double p = static_cast<double>(d) / total;
            std::fprintf(stderr,
                         "granflow sweep: %s dense in %d of %d runs (fraction %.2f +- %.2f)\n",
                         lab.c_str(), d, total, p, std::sqrt(p * (1 - p) / total));
            continue;
        }
        std::vector<double> q;
        for (const Row* r : rs)
            if (r->m.discharge_rate) q.push_back(*r->m.discharge_rate);
        std::string text;
        if (q.empty()) {
            text = "no discharge rate (too few exits) in " + std::to_string(total) + " runs";
        } else {
            double mean = 0, ss = 0;
            for (double v : q) mean += v;
            mean /= static_cast<double>(q.size());
            for (double v : q) ss += (v - mean) * (v - mean);
            const double se = q.size() > 1 ? std::sqrt(ss / static_cast<double>(q.size() - 1) /
                                                       static_cast<double>(q.size()))
                                           : rs.front()->m.discharge_std_error.value_or(NAN);
            text =
                "discharge rate " + sig4(mean) + " +- " + sig4(se) + " 1/s (" +
                (q.size() > 1 ? "mean of " + std::to_string(q.size()) + " runs"
                              : std::string("1 run, its fit's error")) +
                (static_cast<int>(q.size()) < total
                     ? ", " + std::to_string(total - static_cast<int>(q.size())) + " without a rate"
                     : "") +
                ")";
        }
        if (rs.front()->m.clogs) {
            int clogged = 0;
            double clogs = 0;
            for (const Row* r : rs) {
                clogged += r->m.clogged_at_end.value_or(false) ? 1 : 0;
                clogs += r->m.clog_count.value_or(0);
            }
            text += "; clogged at the end in " + std::to_string(clogged) + " of " +
                    std::to_string(total) + " runs, " + sig4(clogs / total) + " clogs per run";
        }
        std::fprintf(stderr, "granflow sweep: %s%s\n", lab.c_str(), text.c_str());
    }
}

}  // namespace granflow::app::sweep
