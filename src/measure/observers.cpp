#include "measure/observers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "measure/run_folder.hpp"
#include "physics/checkpoint.hpp"

namespace granflow::measure {

// --- Logs -----------------------------------------------------------------------------------

TimeseriesFile::TimeseriesFile(const std::string& path) : file_(path) {
    file_.out() << csv_header();
}

void TimeseriesFile::on_row(const Run&, const Sample& s, bool) {
    file_.out() << csv_row(s);
}

void TimeseriesFile::on_end(Run&, bool failed) {
    if (failed)
        file_.out().flush();  // stays a .part file, with the rows so far
    else
        file_.commit();
}

void ExitsFile::on_end(Run& run, bool failed) {
    if (failed) return;
    AtomicFile f(path_);
    f.out() << "id,t_insert,t_exit,x_exit\n";
    for (const auto& e : run.sources().exits())
        f.out() << e.id << ',' << format_double(e.t_insert) << ',' << format_double(e.t_exit) << ','
                << format_double(e.x) << '\n';
    f.commit();
}

void ClogFiles::on_end(Run& run, bool failed) {
    const ClogDetector& det = run.clog_detector();
    if (failed || !det.active()) return;
    write_text_file(clogs_path_, clogs_csv(det.clogs()));
    write_text_file(avalanches_path_, avalanches_csv(det.avalanches(run.sources().exits())));
}

void StateFile::on_end(Run& run, bool failed) {
    AtomicFile f(failed ? failed_path_ : path_);
    physics::write_state(f.out(), run.world().grains, format_double);
    f.commit();
}

CheckpointFile::CheckpointFile(std::string path, const Run& run) : path_(std::move(path)) {
    const double interval = run.scene().checkpoint.interval;
    if (interval > 0) every_ = std::max<std::uint64_t>(1, run.step_of(interval));
}

void CheckpointFile::on_step(Run& run) {
    const std::uint64_t k = run.step();
    if (every_ && k > run.first_step() && k % every_ == 0 && k != run.total_steps()) write(run);
}

void CheckpointFile::on_end(Run& run, bool failed) {
    if (!failed) write(run);
}

void SummaryFile::on_end(Run& run, bool failed) {
    if (failed) return;
    folder_.write_summary(summary_json(run));
}

// --- Calls on a schedule --------------------------------------------------------------------

CaptureCalls::CaptureCalls(Capture c, const Run& run) : c_(std::move(c)) {
    for (double t : c_.times)
        if (t >= 0) steps_.push_back(run.step_of(t));
    std::sort(steps_.begin(), steps_.end());
}

void CaptureCalls::on_step(Run& run) {
    const std::uint64_t k = run.step();
    auto advance = [&](std::uint64_t upto) {
        bool due = false;
        if (c_.interval > 0)
            while (run.step_of(static_cast<double>(next_multiple_) * c_.interval) <= upto) {
                due = true;
                ++next_multiple_;
            }
        while (next_time_ < steps_.size() && steps_[next_time_] <= upto) {
            due = true;
            ++next_time_;
        }
        return due;
    };
    if (!primed_) {
        primed_ = true;
        // On resume the calls due up to the checkpoint's step were made by the run it continues.
        if (run.resuming()) advance(run.first_step());
    }
    if (!advance(k) || !c_.fn) return;
    const Sample& smp = run.sample();
    const auto c0 = std::chrono::steady_clock::now();
    c_.fn(run.world(), smp);
    run.add_capture_seconds(std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count());
}

void RowCalls::on_row(const Run& run, const Sample& s, bool replayed) {
    if (!replayed) fn_(run.world(), s);
}

void Progress::on_step(Run& run) {
    const std::uint64_t k = run.step(), total = run.total_steps();
    if (!run.row_step() || k == run.first_step()) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ <= std::chrono::seconds(1) && k != total) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const double done = static_cast<double>(k - run.first_step());
    const double eta = el / done * static_cast<double>(total - k);
    const RunResult& r = run.result();
    std::fprintf(stderr, "\rt = %.3f / %.3f s  grains %zu  %.3g grain-steps/s  ETA %.0f s   ",
                 run.world().time, run.scene().until, run.world().grains.size(),
                 (r.grain_steps - r.grain_steps_before) / std::max(1e-9, el - r.capture_seconds), eta);
    if (k == total) std::fprintf(stderr, "\n");
}

}  // namespace granflow::measure
