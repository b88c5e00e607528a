#include "measure/run.hpp"

#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "measure/logs.hpp"
#include "physics/checkpoint.hpp"
#include "scene/reader.hpp"

namespace granflow::measure {

// Defined in the build directory's build_id.cpp (src/build_id.cmake), rewritten at each build.
extern const char* const build_id_text;

const char* build_id() {
    return build_id_text;
}

std::vector<double> values(const Sample& s) {
    return {s.t,
            static_cast<double>(s.n_channel),
            static_cast<double>(s.n_inserted),
            static_cast<double>(s.n_exited),
            static_cast<double>(s.n_dropped),
            s.outflow_rate,
            static_cast<double>(s.window.n),
            s.window.density,
            s.window.T_over_m,
            s.window.contacts,
            s.window.sin2,
            s.kinetic_energy};
}

namespace {

class Sampler {
  public:
    Sampler(const scene::Scene& s, const physics::Config& cfg)
        : s_(s),
          window_(window_rect(s)),
          r_max_(cfg.r_max) {}

    Sample take(const physics::World& w, const physics::Sources& src) {
        Sample out;
        out.t = w.time;
        for (double y : w.grains.y) out.n_channel += y >= 0;
        out.n_inserted = src.inserted();
        out.n_exited = src.exits().size();
        out.n_dropped = src.dropped();
        // Exits are appended in time order: advance the start of the sliding window.
        const auto& ex = src.exits();
        const double span = std::min(s_.output.outflow_window, w.time);
        while (first_ < ex.size() && ex[first_].t_exit <= w.time - span) ++first_;
        out.outflow_rate = span > 0 ? static_cast<double>(ex.size() - first_) / span : 0.0;
        if (s_.window.enabled) {
            out.window =
                window_stats(w.grains, window_, r_max_, s_.grains.diameter, s_.grains.mass);
        } else {  // not asked for: not computed
            const double nan = std::numeric_limits<double>::quiet_NaN();
            out.window = {0, nan, nan, nan, nan};
        }
        out.kinetic_energy = kinetic_energy(w.grains);
        return out;
    }

  private:
    const scene::Scene& s_;
    physics::Rect window_;
    double r_max_;
    std::size_t first_ = 0;
};

std::string header() {
    std::string h;
    for (const auto& c : kColumns) h += (h.empty() ? "" : ",") + c;
    return h + "\n";
}

std::string row(const Sample& s) {
    std::string out;
    for (double v : values(s)) {
        if (!out.empty()) out += ',';
        out += format_double(v);
    }
    return out + "\n";
}

// A run checkpoint: the scene as it was read (file text and overrides), the timeseries rows so
// far, the grain-steps so far, then the physics state (physics/checkpoint.hpp).
constexpr char kRunMagic[8] = {'G', 'F', 'R', 'U', 'N', '0', '0', '1'};

void put_string(std::ostream& o, const std::string& v) {
    const std::uint64_t n = v.size();
    o.write(reinterpret_cast<const char*>(&n), sizeof n);
    o.write(v.data(), static_cast<std::streamsize>(n));
}
std::string get_string(std::istream& in, const std::string& path) {
    std::uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), sizeof n) || n > (1ULL << 34))
        throw std::runtime_error(path + ": damaged or truncated checkpoint");
    std::string v(n, '\0');
    if (!in.read(v.data(), static_cast<std::streamsize>(n)))
        throw std::runtime_error(path + ": truncated checkpoint");
    return v;
}

void write_checkpoint(std::ostream& o, const RunOptions& opt, const std::string& rows,
                      double grain_steps, const physics::World& w, const physics::Sources& src,
                      const std::string& source) {
    o.write(kRunMagic, sizeof kRunMagic);
    put_string(o, source);
    put_string(o, opt.scene_text);
    const std::uint64_t n = opt.overrides.size();
    o.write(reinterpret_cast<const char*>(&n), sizeof n);
    for (const auto& ov : opt.overrides) put_string(o, ov);
    put_string(o, rows);
    o.write(reinterpret_cast<const char*>(&grain_steps), sizeof grain_steps);
    physics::Checkpoint::save(o, w, src);
}

CheckpointScene read_scene_part(std::istream& in, const std::string& path) {
    char magic[sizeof kRunMagic];
    if (!in.read(magic, sizeof magic) || std::memcmp(magic, kRunMagic, sizeof magic) != 0)
        throw std::runtime_error(path + ": not a granflow run checkpoint");
    CheckpointScene c;
    c.source = get_string(in, path);
    c.text = get_string(in, path);
    std::uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), sizeof n) || n > 100000)
        throw std::runtime_error(path + ": damaged checkpoint");
    for (std::uint64_t i = 0; i < n; ++i) c.overrides.push_back(get_string(in, path));
    return c;
}

std::string read_checkpoint_state(std::istream& in, const std::string& path, double& grain_steps,
                                  physics::World& w, physics::Sources& src) {
    if (!in) throw std::runtime_error(path + ": cannot read the checkpoint");
    read_scene_part(in, path);
    std::string rows = get_string(in, path);
    if (!in.read(reinterpret_cast<char*>(&grain_steps), sizeof grain_steps))
        throw std::runtime_error(path + ": truncated checkpoint");
    try {
        physics::Checkpoint::load(in, w, src);
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(path + ": " + e.what());
    }
    return rows;
}

}  // namespace

CheckpointScene read_checkpoint_scene(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot read the checkpoint");
    return read_scene_part(in, path);
}

RunResult run_scene(const scene::Scene& s, const RunOptions& opt) {
    physics::Config cfg = physics::configure(s);
    cfg.threads = std::max(1, opt.threads);
    const physics::Derived derived = physics::derive(s, cfg);
    physics::World world(cfg);
    physics::Sources sources(s, world);
    world.compute_forces();
    Sampler sampler(s, cfg);

    AtomicFile ts(opt.out_dir + "/timeseries.csv");
    ts.out() << header();

    RunResult res;
    res.columns = kColumns;
    std::vector<double> sum(kColumns.size(), 0.0);
    std::vector<long> count(kColumns.size(), 0);
    OnsetDetector onset(s.inflow.rate,
                        OnsetCriterion{s.onset.window, s.onset.rise_fraction,
                                       s.onset.outflow_fraction, s.onset.contacts_level});
    // Onset and means from one row's values (kColumns order): fed by the run, and on resume by
    // the rows of the checkpoint, so both see the same sequence.
    auto accumulate = [&](const std::vector<double>& v) {
        const double t = v[0];
        if (s.inflow.rate > 0) onset.add({t, v[1], v[5], v[9]}, v[3] > 0);
        if (t >= s.output.mean_from - 0.5 * s.dt) {
            if (count[0] == 0) res.mean_from = t;
            res.mean_to = t;
            for (std::size_t c = 0; c < v.size(); ++c)
                if (!std::isnan(v[c])) {
                    sum[c] += v[c];
                    ++count[c];
                }
        }
    };
    std::string rows;  // the timeseries so far, for checkpoints
    auto record = [&](Sample& smp) {
        const std::string line = row(smp);
        ts.out() << line;
        rows += line;
        accumulate(values(smp));  // feeds the onset detector
        smp.onset_time = onset.result().onset.value_or(std::nan(""));
        if (opt.on_sample) opt.on_sample(world, smp);
    };

    // Step counts are integers so that sample times are exact multiples of dt.
    const auto total = static_cast<std::uint64_t>(std::llround(s.until / s.dt));
    // A row at the first step at or past each multiple of output.interval, and at the end.
    auto slot = [&](std::uint64_t k) {
        return static_cast<std::uint64_t>(
            std::floor(static_cast<double>(k) * s.dt / s.output.interval + 1e-9));
    };
    // Each capture's due steps, in order: the step nearest each multiple and each listed time.
    struct Due {
        const Capture* c;
        std::uint64_t next_multiple = 0;   // k of the next k * interval
        std::vector<std::uint64_t> steps;  // of the listed times, ascending
        std::size_t next_time = 0;
    };
    std::vector<Due> dues;
    auto step_of = [&](double t) { return static_cast<std::uint64_t>(std::llround(t / s.dt)); };
    for (const auto& c : opt.captures) {
        Due d{&c, 0, {}, 0};
        for (double t : c.times)
            if (t >= 0) d.steps.push_back(step_of(t));
        std::sort(d.steps.begin(), d.steps.end());
        dues.push_back(std::move(d));
    }
    // Called at every step: cheap unless something is due.
    auto capture = [&](std::uint64_t k, const Sample* sample) {
        std::optional<Sample> taken;
        for (auto& d : dues) {
            bool due = false;
            if (d.c->interval > 0)
                while (step_of(static_cast<double>(d.next_multiple) * d.c->interval) <= k) {
                    due = true;
                    ++d.next_multiple;
                }
            while (d.next_time < d.steps.size() && d.steps[d.next_time] <= k) {
                due = true;
                ++d.next_time;
            }
            if (!due || !d.c->fn) continue;
            if (!sample) {
                if (!taken) {
                    taken = sampler.take(world, sources);
                    taken->onset_time = onset.result().onset.value_or(std::nan(""));
                }
                sample = &*taken;
            }
            const auto c0 = std::chrono::steady_clock::now();
            d.c->fn(world, *sample);
            res.capture_seconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
        }
    };

    const std::string ckpt_path = opt.out_dir + "/checkpoint.bin";
    auto checkpoint = [&] {
        AtomicFile f(ckpt_path);
        write_checkpoint(f.out(), opt, rows, res.grain_steps, world, sources, s.source);
        f.commit();
    };
    const std::uint64_t ckpt_every =
        s.checkpoint.interval > 0 ? std::max<std::uint64_t>(1, step_of(s.checkpoint.interval)) : 0;

    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    auto last_report = t0;
    std::uint64_t k0 = 0;
    if (!opt.resume.empty()) {
        std::ifstream in(opt.resume, std::ios::binary);
        rows = read_checkpoint_state(in, opt.resume, res.grain_steps, world, sources);
        ts.out() << rows;
        // Replay the rows into the onset detector and the means.
        std::istringstream rs(rows);
        for (std::string line; std::getline(rs, line);) {
            std::vector<double> v;
            std::istringstream ls(line);
            for (std::string f; std::getline(ls, f, ',');)
                v.push_back(std::strtod(f.c_str(), nullptr));
            accumulate(v);
        }
        k0 = world.steps;
        res.grain_steps_before = res.grain_steps;
        // Captures due up to the checkpoint's step happened before it was written.
        for (auto& d : dues) {
            if (d.c->interval > 0)
                while (step_of(static_cast<double>(d.next_multiple) * d.c->interval) <= k0)
                    ++d.next_multiple;
            while (d.next_time < d.steps.size() && d.steps[d.next_time] <= k0) ++d.next_time;
        }
    } else {
        Sample first = sampler.take(world, sources);
        record(first);
        capture(0, &first);
    }
    // Everything a run does between two steps, on the calling thread: the sources, checkpoints,
    // samples and captures. World::advance calls it after each step (its thread team waits).
    std::uint64_t k = k0;
    auto before_step = [&] {
        if (opt.stop && *opt.stop) {
            res.interrupted = true;
            return false;
        }
        res.grain_steps += static_cast<double>(world.grains.size());
        return true;
    };
    auto after_step = [&]() -> bool {
        ++k;
        sources.after_step(world);
        if (ckpt_every && k % ckpt_every == 0 && k != total) checkpoint();
        const bool sampling = slot(k) != slot(k - 1) || k == total;
        if (!sampling) {
            if (!dues.empty()) capture(k, nullptr);
        } else {
            Sample smp = sampler.take(world, sources);
            record(smp);
            if (!dues.empty()) capture(k, &smp);
            if (opt.progress) {
                const auto now = clock::now();
                if (now - last_report > std::chrono::seconds(1) || k == total) {
                    last_report = now;
                    const double el = std::chrono::duration<double>(now - t0).count();
                    const double eta = el / static_cast<double>(k) * static_cast<double>(total - k);
                    std::fprintf(
                        stderr,
                        "\rt = %.3f / %.3f s  grains %zu  %.3g grain-steps/s  ETA %.0f s   ",
                        world.time, s.until, world.grains.size(),
                        res.grain_steps / std::max(1e-9, el - res.capture_seconds), eta);
                    if (k == total) std::fprintf(stderr, "\n");
                }
            }
        }
        return k == total || before_step();
    };
    if (k0 < total && before_step()) {
        try {
            world.advance(total - k0, after_step);
        } catch (const physics::PhysicsError&) {
            // The step guard (or a coincident pair) stopped the run: keep the state as it was
            // then, for inspection (same columns as state.csv; ts stays a .part file), and the
            // rows so far.
            AtomicFile f(opt.out_dir + "/failed_state.csv");
            physics::write_state(f.out(), world.grains, format_double);
            f.commit();
            ts.out().flush();
            throw;
        }
    }
    res.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
    res.steps = world.steps;
    res.inserted = sources.inserted();
    res.dropped = sources.dropped();
    res.exited = sources.exits().size();
    res.final_grains = world.grains.size();
    res.onset = onset.result();
    for (std::size_t c = 0; c < sum.size(); ++c)
        res.means.push_back(count[c] ? sum[c] / static_cast<double>(count[c]) : std::nan(""));
    ts.commit();
    if (res.interrupted) checkpoint();

    {
        AtomicFile f(opt.out_dir + "/exits.csv");
        f.out() << "id,t_insert,t_exit,x_exit\n";
        for (const auto& e : sources.exits())
            f.out() << e.id << ',' << format_double(e.t_insert) << ',' << format_double(e.t_exit)
                    << ',' << format_double(e.x) << '\n';
        f.commit();
    }

    {
        AtomicFile f(opt.out_dir + "/state.csv");
        physics::write_state(f.out(), world.grains, format_double);
        f.commit();
    }

    toml::table means;
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
        if (std::isnan(res.means[c]))
            means.insert(kColumns[c], "nan");
        else
            means.insert(kColumns[c], res.means[c]);
    }
    toml::table summary{
        {"scene_file", s.source},
        {"scene", scene::to_table(s)},
        {"derived", toml::table{{"wall_gamma", cfg.laws.wall_gamma},
                                {"friction_and_spin", cfg.friction},
                                {"collision_time", derived.collision_time},
                                {"wall_collision_time", derived.wall_collision_time},
                                {"impact_speed", derived.impact_speed},
                                {"steps_per_collision", derived.steps_per_collision},
                                {"inflow_band_packing", derived.inflow_packing}}},
        {"seed", static_cast<std::int64_t>(s.seed)},
        {"build_id", build_id()},
        {"steps", static_cast<std::int64_t>(res.steps)},
        {"simulated_seconds", world.time},
        {"wall_seconds", res.wall_seconds},
        {"threads", static_cast<std::int64_t>(std::max(1, opt.threads))},
        {"grain_steps", res.grain_steps},
        {"capture_seconds", res.capture_seconds},
        {"grain_steps_per_second", res.grain_steps_per_second()},
        {"inserted", static_cast<std::int64_t>(res.inserted)},
        {"dropped", static_cast<std::int64_t>(res.dropped)},
        {"exited", static_cast<std::int64_t>(res.exited)},
        {"final_grains", static_cast<std::int64_t>(res.final_grains)},
        {"interrupted", res.interrupted},
        {"means", toml::table{{"from", res.mean_from}, {"to", res.mean_to}, {"values", means}}},
    };
    // The onset: a time in s, or "none" when the criterion never held (docs/REPRODUCTION.md).
    toml::table onset_tbl;
    auto put_time = [&](const char* key, const std::optional<double>& t) {
        if (t)
            onset_tbl.insert(key, *t);
        else
            onset_tbl.insert(key, "none");
    };
    put_time("time", res.onset.onset);
    put_time("contacts_crossing", res.onset.contacts_crossing);
    summary.insert("onset", onset_tbl);
    std::ostringstream js;
    js << toml::json_formatter{summary} << "\n";
    write_text_file(opt.out_dir + "/summary.json", js.str());
    return res;
}

}  // namespace granflow::measure
