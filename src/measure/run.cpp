#include "measure/run.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "measure/observers.hpp"
#include "measure/run_folder.hpp"
#include "physics/checkpoint.hpp"
#include "physics/restitution.hpp"

namespace granflow::measure {

// Defined in the build directory's build_id.cpp (src/build_id.cmake), rewritten at each build.
extern const char* const build_id_text;

const char* build_id() {
    return build_id_text;
}

double RunResult::mean(std::string_view column) const {
    for (std::size_t c = 0; c < columns.size() && c < means.size(); ++c)
        if (columns[c] == column) return means[c];
    return std::nan("");
}

// --- The run checkpoint ---------------------------------------------------------------------

namespace {

// A run checkpoint (format 3): one record (physics/checkpoint.hpp: magic, length, payload,
// CRC-32) holding the scene as it was read (its file's name and text, the --set overrides), the
// timeseries rows so far (as text, in the column layout of measure/sample.hpp), the grain-steps
// so far, the clog detector's record (the clogs so far and the state of the detection, so a
// resumed run's clogs.csv equals the uninterrupted run's; arches cannot be replayed from the
// exits), then the physics record. Format history: 2 had no clog record and the rows without
// window_packing, so a format-2 checkpoint is refused (another version) instead of misread.
constexpr physics::RecordFormat kRunFormat{"GFRUN", 3, "run checkpoint"};

// The scene a resumed run's Sources are made with: its grains come from the checkpoint, so no
// fill is placed (nor its fill.file read) only to be replaced.
scene::Scene without_fill(const scene::Scene& s) {
    scene::Scene out = s;
    out.fill.kind = scene::FillKind::none;
    return out;
}

}  // namespace

RunCheckpoint read_checkpoint(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw physics::CheckpointError(path + ": cannot read the checkpoint (" +
                                       std::strerror(errno) + ")");
    const std::string bytes = physics::read_all(f);
    if (f.bad()) throw physics::CheckpointError(path + ": reading the checkpoint failed");
    try {
        physics::RecordReader in(kRunFormat, bytes);
        RunCheckpoint c;
        c.path = path;
        c.source = in.get_string();
        c.text = in.get_string();
        const auto n = in.get<std::uint64_t>();
        if (n > 100000) in.fail(std::to_string(n) + " overrides");
        for (std::uint64_t i = 0; i < n; ++i) c.overrides.emplace_back(in.get_string());
        c.rows = in.get_string();
        c.grain_steps = in.get<double>();
        c.clogs = in.get_string();
        c.physics = in.get_string();
        in.finish();
        const auto info = physics::Checkpoint::info(c.physics);
        c.time = info.time;
        c.steps = info.steps;
        return c;
    } catch (const physics::CheckpointError& e) {
        throw physics::CheckpointError(path + ": " + e.what());
    }
}

void CheckpointFile::write(const Run& run) const {
    physics::RecordWriter o(kRunFormat);
    o.put_string(run.scene().source);
    o.put_string(run.setup().scene_text);
    o.put<std::uint64_t>(run.setup().overrides.size());
    for (const auto& ov : run.setup().overrides) o.put_string(ov);
    o.put_string(run.checkpoint_rows());
    o.put(run.grain_steps());
    o.put_string(run.clog_detector().save());
    o.put_string(physics::Checkpoint::record(run.world(), run.sources()));
    AtomicFile f(path_);
    f.out() << o.finish();
    f.commit();
}

bool run_key_settable_on_resume(std::string_view key) {
    return key == "checkpoint.interval" || key == "time.until" || key == "onset.stop";
}

std::uint64_t total_steps(const scene::Scene& s) {
    return static_cast<std::uint64_t>(std::llround(s.until / s.dt));
}

// --- The Run --------------------------------------------------------------------------------

namespace {
physics::Config configured(const scene::Scene& s, int threads) {
    physics::Config c = physics::configure(s);
    c.threads = std::max(1, threads);
    return c;
}
}  // namespace

Run::Run(const scene::Scene& s, RunSetup setup)
    : s_(s),
      setup_(std::move(setup)),
      cfg_(configured(s_, setup_.threads)),
      derived_(physics::derive(s_, cfg_)),
      dt_warning_(physics::dt_warning(s_, cfg_)),
      overlap_warning_(physics::overlap_warning(s_, cfg_, derived_.impact_speed)),
      arch_warning_(physics::arch_warning(s_)),
      world_(cfg_),
      sources_scene_(setup_.resume ? without_fill(s_) : s_),
      sources_(std::make_unique<physics::Sources>(sources_scene_, world_)),
      sampler_(s_, cfg_),
      means_(s_.output.mean_from, s_.dt),
      onset_(s_),
      clogs_(s_),
      total_(measure::total_steps(s_)) {
    world_.compute_forces();
    if (setup_.resume) {
        try {
            physics::Checkpoint::load(setup_.resume->physics, world_, *sources_);
            clogs_.load(setup_.resume->clogs);
        } catch (const physics::CheckpointError& e) {
            throw physics::CheckpointError(setup_.resume->path + ": " + e.what());
        }
        res_.grain_steps = res_.grain_steps_before = setup_.resume->grain_steps;
        k0_ = world_.steps;
    }
    k_ = k0_;
    res_.columns = kColumns;
}

Run::~Run() = default;

void Run::attach(Observer& o) {
    observers_.push_back(&o);
}

std::uint64_t Run::step_of(double t) const {
    return static_cast<std::uint64_t>(std::llround(t / s_.dt));
}

// Rows fall at the first step at or past each multiple of output.interval.
std::uint64_t Run::slot(std::uint64_t k) const {
    return static_cast<std::uint64_t>(
        std::floor(static_cast<double>(k) * s_.dt / s_.output.interval + 1e-9));
}

const Sample& Run::sample() {
    if (sample_step_ != k_) {
        sample_ = sampler_.take(world_, *sources_);
        sample_.onset_time = onset_.result().onset.value_or(std::nan(""));
        sample_step_ = k_;
    }
    return sample_;
}

void Run::record(Sample& smp, bool replayed, bool on_grid) {
    means_.add(smp);
    onset_.add(smp);
    smp.onset_time = onset_.result().onset.value_or(std::nan(""));
    if (on_grid && !replayed) ckpt_rows_ += csv_row(smp);
    last_row_ = smp;
    for (Observer* o : observers_) o->on_row(*this, smp, replayed);
}

bool Run::before_step() {
    if (setup_.stop && *setup_.stop) {
        res_.interrupted = true;
        return false;
    }
    res_.grain_steps += static_cast<double>(world_.grains.size());
    return true;
}

// Everything a run does between two steps, on the calling thread (World::advance's team waits).
bool Run::after_step() {
    ++k_;
    sources_->after_step(world_);
    if (clogs_.active()) check_clogs();
    const bool on_grid = slot(k_) != slot(k_ - 1);
    row_due_ = on_grid || k_ == total_;
    if (row_due_) {
        sample_ = sampler_.take(world_, *sources_);
        sample_step_ = k_;
        record(sample_, false, on_grid);
    }
    for (Observer* o : observers_) o->on_step(*this);
    if (s_.onset.stop && onset_.result().onset && k_ < total_) {
        res_.stopped_at_onset = true;
        return false;
    }
    return k_ == limit_ || before_step();
}

// The clog detection of a step (measure/clogs.hpp): observers see a new clog with its arch in the
// world; with clog.restart the arch's grains are then removed.
void Run::check_clogs() {
    const ClogEvent e = clogs_.after_step(world_, sources_->exits());
    if (e == ClogEvent::none) return;
    if (e == ClogEvent::detected)
        for (Observer* o : observers_) o->on_clog(*this, clogs_.clogs().back());
    if (s_.clog.restart == scene::ClogRestart::remove_arch) remove_grains(clogs_.arch_now());
}

// Removes the grains with these ids (swap-remove, as the sink does: Grains::swap_remove marks the
// generation, so the world rebuilds its lists before the next force evaluation).
void Run::remove_grains(const std::vector<std::uint64_t>& ids) {
    std::uint64_t n = 0;
    for (std::uint64_t id : ids)
        for (std::size_t i = 0; i < world_.grains.size(); ++i)
            if (world_.grains.id[i] == id) {
                world_.grains.swap_remove(i);
                ++n;
                break;
            }
    clogs_.add_removed(n);
}

namespace {
// CPU time of the whole process, every thread (POSIX clock_gettime, CLOCK_PROCESS_CPUTIME_ID).
double process_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

void Run::finish_result(double wall_seconds) {
    res_.wall_seconds = wall_seconds;
    res_.cpu_seconds = process_cpu_seconds() - cpu0_;
    res_.steps = world_.steps;
    res_.inserted = sources_->inserted();
    res_.dropped = sources_->dropped();
    res_.exited = sources_->exits().size();
    res_.final_grains = world_.grains.size();
    res_.onset = onset_.result();
    res_.means = means_.means();
    res_.mean_from = means_.first();
    res_.mean_to = means_.last();
}

void Run::start() {
    if (started_) throw std::logic_error("Run::start: the run has started already");
    started_ = true;
    t0_ = std::chrono::steady_clock::now();
    cpu0_ = process_cpu_seconds();
    if (setup_.resume) {
        // The stored rows feed the means, the onset and the observers as the interrupted run's
        // rows did, so both see the same sequence.
        ckpt_rows_ = setup_.resume->rows;
        std::istringstream rs(setup_.resume->rows);
        for (std::string line; std::getline(rs, line);) {
            Sample smp = parse_row(line);
            record(smp, true, true);
        }
    } else {
        row_due_ = true;
        sample_ = sampler_.take(world_, *sources_);
        sample_step_ = 0;
        record(sample_, false, true);
        for (Observer* o : observers_) o->on_step(*this);
    }
}

std::uint64_t Run::advance(std::uint64_t n) {
    if (!started_ || finished_) throw std::logic_error("Run::advance: the run is not under way");
    res_.interrupted = false;
    if (done() || n == 0) return 0;
    const std::uint64_t k_begin = k_;
    limit_ = k_ + std::min(n, total_ - k_);
    if (!before_step()) return 0;
    try {
        world_.advance(limit_ - k_, [this] { return after_step(); });
    } catch (const physics::PhysicsError&) {
        finished_ = true;
        finish_result(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
        for (Observer* o : observers_) o->on_end(*this, true);
        throw;
    }
    return k_ - k_begin;
}

const RunResult& Run::finish() {
    if (!started_ || finished_) throw std::logic_error("Run::finish: the run is not under way");
    finished_ = true;
    if (k_ < total_ && !res_.stopped_at_onset) res_.interrupted = true;
    finish_result(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
    for (Observer* o : observers_) o->on_end(*this, false);
    return res_;
}

RunResult Run::execute() {
    start();
    advance(total_ - k0_);
    return finish();
}

// --- A run into a folder ------------------------------------------------------------------------

std::vector<std::unique_ptr<Observer>> attach_folder_observers(Run& run, const RunOptions& opt) {
    const RunFolder dir(opt.out_dir);
    std::vector<std::unique_ptr<Observer>> obs;
    for (const Capture& c : opt.captures) obs.push_back(std::make_unique<CaptureCalls>(c, run));
    if (opt.on_sample) obs.push_back(std::make_unique<RowCalls>(opt.on_sample));
    if (opt.on_clog) obs.push_back(std::make_unique<ClogCalls>(opt.on_clog));
    // The logs; the summary last, so that a summary.json means the run's other files are there.
    obs.push_back(std::make_unique<TimeseriesFile>(dir.path(run_files::timeseries)));
    obs.push_back(std::make_unique<ExitsFile>(dir.path(run_files::exits)));
    obs.push_back(
        std::make_unique<ClogFiles>(dir.path(run_files::clogs), dir.path(run_files::avalanches)));
    obs.push_back(
        std::make_unique<StateFile>(dir.path(run_files::state), dir.path(run_files::failed_state)));
    obs.push_back(std::make_unique<CheckpointFile>(dir.path(run_files::checkpoint), run));
    if (opt.progress) obs.push_back(std::make_unique<Progress>());
    obs.push_back(std::make_unique<SummaryFile>(dir));
    for (auto& o : obs) run.attach(*o);
    return obs;
}

RunResult run_in_folder(Run& run, const RunOptions& opt) {
    const auto observers = attach_folder_observers(run, opt);
    return run.execute();
}

RunResult run_scene(const scene::Scene& s, const RunOptions& opt) {
    std::optional<RunCheckpoint> ckpt;
    if (!opt.resume.empty()) ckpt = read_checkpoint(opt.resume);
    RunSetup setup;
    setup.threads = opt.threads;
    setup.stop = opt.stop;
    setup.scene_text = opt.scene_text;
    setup.overrides = opt.overrides;
    setup.resume = ckpt ? &*ckpt : nullptr;
    Run run(s, setup);
    return run_in_folder(run, opt);
}

}  // namespace granflow::measure
