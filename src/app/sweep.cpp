// `granflow sweep SWEEP.toml --out DIR`: the plan (app/sweep_plan.hpp: which runs, which are
// done), run by a pool (app/sweep_pool.hpp: child processes here; app/sweep_mpi.hpp: the ranks of
// an MPI job with --mpi), then the report (app/sweep_report.hpp).
#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "app/stop_signals.hpp"
#include "app/sweep_plan.hpp"
#include "app/sweep_pool.hpp"
#include "app/sweep_report.hpp"
#ifdef GRANFLOW_HAVE_MPI
#include "app/sweep_mpi.hpp"
#endif
#include "measure/run_folder.hpp"

namespace granflow::app {

namespace fs = std::filesystem;
using namespace sweep;

namespace {

volatile std::sig_atomic_t g_stop = 0;  // the signal that stops the sweep
void on_signal(int sig) {
    if (!g_stop) g_stop = sig;  // the first one names the interrupt
}

// Seconds as `granflow run` prints them (six significant digits).
std::string seconds(double t) {
    std::ostringstream o;
    o << t;
    return o.str();
}

std::string list(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out.append(out.empty() ? "" : ", ").append(s);
    return out;
}

// How many runs are complete, to continue and to start: the start of the line that says what the
// sweep will do.
std::string counts(const Sweep& s, std::size_t todo) {
    std::size_t complete = 0, resume = 0;
    for (RunState st : s.state) {
        complete += st == RunState::complete;
        resume += st == RunState::resumable;
    }
    std::ostringstream o;
    o << "granflow sweep: " << s.jobs.size() << " runs: " << complete << " complete, " << resume
      << " to continue from their checkpoint, " << todo - resume << " to start; ";
    return o.str();
}

// The line that says what the sweep will do.
void announce(const Sweep& s, std::size_t todo, int at_once, int jobs_asked, int asked, int cores) {
    std::ostringstream o;
    o << counts(s, todo);
    if (todo == 0) {
        o << "nothing to run";
    } else {
        o << at_once << " at a time";
        if (at_once < jobs_asked)
            o << " (" << (asked > 0 ? "--jobs " + std::to_string(asked) : "one per core") << ", but only " << todo
              << " to run)";
        else if (asked == 0)
            o << " (one per core)";
        if (at_once > cores) o << ", on " << cores << " cores (they share them, each runs slower)";
    }
    std::cerr << o.str() << "\n";
}

// The same line for a sweep across `ranks` MPI ranks.
void announce_mpi(const Sweep& s, std::size_t todo, int ranks) {
    std::cerr << counts(s, todo);
    if (todo == 0)
        std::cerr << "nothing to run\n";
    else if (ranks == 1)
        std::cerr << "on 1 MPI rank, which runs them one at a time\n";
    else if (ranks == 2)
        std::cerr << "on 2 MPI ranks: rank 0 hands them out, rank 1 runs them one at a time\n";
    else
        std::cerr << "on " << ranks << " MPI ranks: rank 0 hands them out, the other " << ranks - 1
                  << " run one at a time each\n";
}

// What the runs' ends were, as the pool reports them.
struct Outcomes {
    std::vector<std::string> interrupted, failed;
    int ended = 0;
};

// Classifies one end and says it: done (complete), interrupted (continued next time from its
// checkpoint), or failed (started over next time: its checkpoint and summary go, its run.log and
// failed_state.csv stay until then).
void judge(Sweep& s, const TaskEnd& e, Outcomes& out, std::chrono::steady_clock::time_point t0) {
    const std::size_t i = e.index;
    const Job& j = s.jobs[i];
    const std::string dir = s.dir(i);
    const measure::RunFolder folder(dir);
    ++out.ended;
    std::ostringstream o;
    o << "granflow sweep: ";
    if (!e.error.empty()) {
        std::cerr << o.str() << j.folder << " FAILED: " << e.error << "\n";
        out.failed.push_back(j.folder);
        return;
    }
    o << "[" << out.ended << "/" << s.jobs.size() << "] " << j.folder;
    const int code = e.exit_code, sig = e.signal;
    if (code == 0 && is_complete(dir, s.scenes[i])) {
        s.state[i] = RunState::complete;
        o << " done";
    } else if (code == 128 + SIGINT || code == 128 + SIGTERM || sig == SIGINT || sig == SIGTERM) {
        out.interrupted.push_back(j.folder);
        if (is_resumable(dir, j))
            o << " interrupted at t = " << seconds(simulated_seconds(dir)) << " s of " << seconds(s.scenes[i].until)
              << " s; the same command continues it from its checkpoint";
        else
            o << " interrupted before its first checkpoint; the same command starts it again";
    } else {
        std::error_code ec;
        fs::remove(folder.path(measure::run_files::checkpoint), ec);
        fs::remove(folder.path(measure::run_files::summary), ec);
        out.failed.push_back(j.folder);
        o << " FAILED ("
          << (sig    ? "killed by signal " + std::to_string(sig)
              : code ? "exit " + std::to_string(code)
                     : std::string("exit 0, but its summary.json is not of a complete run"))
          << "; see " << folder.path(measure::run_files::log) << ")";
    }
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    o << ", " << static_cast<long>(el) << " s since start";
    std::cerr << o.str() << "\n";
}

// The tasks of the runs not complete, in plan order.
std::vector<Task> tasks_of(const Sweep& s) {
    std::vector<Task> tasks;
    for (std::size_t i = 0; i < s.jobs.size(); ++i) {
        if (s.state[i] == RunState::complete) continue;
        const std::string dir = s.dir(i);
        const bool resume = s.state[i] == RunState::resumable;
        Task t;
        t.index = i;
        t.args = s.run_args(i);
        t.log = measure::RunFolder(dir).path(measure::run_files::log);
        t.append_log = resume;
        t.before = [dir, resume] {
            std::error_code ec;
            fs::create_directories(dir, ec);
            if (resume) {
                std::ofstream l(measure::RunFolder(dir).path(measure::run_files::log), std::ios::app);
                l << "granflow sweep: continuing this run from its checkpoint.bin (t = "
                  << seconds(simulated_seconds(dir)) << " s)\n";
            }
        };
        tasks.push_back(std::move(t));
    }
    return tasks;
}

// The last lines; the exit code.
int conclude(const Sweep& s, const Outcomes& out, std::size_t not_started) {
    int n_done = 0;
    for (RunState st : s.state) n_done += st == RunState::complete;
    const int n = static_cast<int>(s.jobs.size());
    const std::string failed_note =
        out.failed.empty() ? ""
                           : "; " + std::to_string(out.failed.size()) + " FAILED: " + list(out.failed) +
                                 " (see their run.log; the same command runs them again from the start)";
    if (g_stop) {
        // The complete runs' rows are written all the same (the continued sweep rewrites it).
        if (n_done > 0) write_report(s);
        std::cerr
            << "granflow sweep: interrupted by signal " << g_stop << ": " << n_done << " of " << n
            << " runs complete, " << out.interrupted.size() << " interrupted"
            << (out.interrupted.empty() ? "" : " (" + list(out.interrupted) + ")") << ", "
            << not_started << " not started" << failed_note
            << (n_done > 0 ? "; wrote " + s.out + "/sweep.csv of the complete runs" : "")
            << "; the same command continues the sweep (interrupted runs from their checkpoints)\n";
        return 128 + static_cast<int>(g_stop);
    }
    write_report(s);
    if (n_done == n) {
        std::cerr << "granflow sweep: wrote " << s.out << "/sweep.csv (" << n << " runs, all complete)\n";
        return 0;
    }
    std::cerr << "granflow sweep: wrote " << s.out << "/sweep.csv: " << n_done << " of " << n << " runs complete"
              << failed_note
              << (out.interrupted.empty() ? ""
                                          : "; " + std::to_string(out.interrupted.size()) +
                                                " interrupted: " + list(out.interrupted) +
                                                " (the same command continues them)")
              << "\n";
    return 1;
}

// Under MPI: the job's ranks, their pool (when there are others than rank 0) and what MPI cost
// per run. Size 0: not under MPI.
struct Mpi {
    int size = 0;
    RunPool* pool = nullptr;
    std::function<std::string()> cost;
};

// The sweep itself, on this machine or on rank 0 of an MPI job.
int sweep_with(const SweepArgs& a, const Mpi& mpi) {
    const int mpi_ranks = mpi.size;
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (a.jobs < 0) {  // (0: one per core; main.cpp refuses a given --jobs 0)
        std::cerr << "granflow sweep: --jobs " << a.jobs
                  << ": must be at least 1 (runs at a time; without --jobs, one per core: " << cores << " here)\n";
        return 2;
    }
    if (mpi_ranks > 0 && a.jobs != 0) {
        std::cerr << "granflow sweep: --jobs with --mpi: under MPI every rank but rank 0 runs one run at a time; "
                     "give the number of ranks to mpirun or srun instead\n";
        return 2;
    }
    Sweep s;
    try {
        s = make_sweep(a.sweep, a.out);
    } catch (const scene::SceneError& e) {
        std::cerr << "granflow: " << e.what() << "\n";
        return 2;
    }
    if (const std::string why = claim_folder(s); !why.empty()) {
        std::cerr << "granflow sweep: " << why << "\n";
        return 2;
    }
    survey(s);
    const std::vector<Task> tasks = tasks_of(s);
    const int jobs_asked = mpi_ranks > 0 ? 1 : a.jobs > 0 ? a.jobs : cores;
    const int at_once = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(jobs_asked), tasks.size()));
    if (mpi_ranks > 0)
        announce_mpi(s, tasks.size(), mpi_ranks);
    else
        announce(s, tasks.size(), at_once, jobs_asked, a.jobs, cores);

    g_stop = 0;
    const StopSignals signals(on_signal);
    Outcomes out;
    for (RunState st : s.state) out.ended += st == RunState::complete;
    const auto t0 = std::chrono::steady_clock::now();
    ProcessPool local(std::max(1, at_once));
    RunPool& pool = mpi.pool ? *mpi.pool : local;
    const std::size_t started = pool.run(tasks, &g_stop, [&](const TaskEnd& e) { judge(s, e, out, t0); });
    if (mpi.cost)
        if (const std::string c = mpi.cost(); !c.empty()) std::cerr << "granflow sweep: " << c << "\n";
    return conclude(s, out, tasks.size() - started);
}

}  // namespace

int cmd_sweep(const SweepArgs& a) {
    if (!a.mpi) return sweep_with(a, {});
#ifdef GRANFLOW_HAVE_MPI
    MpiSession mpi;
    if (mpi.rank() > 0) {
        g_stop = 0;
        const StopSignals signals(on_signal);
        return serve_tasks(&g_stop);
    }
    std::optional<MpiPool> pool;  // (ends before the session, telling the other ranks to stop)
    if (mpi.size() > 1) pool.emplace(mpi.size());
    Mpi m{mpi.size(), nullptr, {}};
    if (pool) {
        m.pool = &*pool;
        m.cost = [&] { return pool->cost_line(mpi.init_seconds()); };
    }
    return sweep_with(a, m);
#else
    std::cerr << "granflow sweep: --mpi: this granflow was built without MPI (CMake found none); install an MPI "
                 "(Debian: libopenmpi-dev) and build again, or run the sweep without --mpi\n";
    return 2;
#endif
}

}  // namespace granflow::app
