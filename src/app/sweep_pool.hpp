// Where a sweep's runs execute: a pool takes `granflow run` invocations (tasks) and runs them, at
// most some number at a time, handing out the next task as soon as one ends (so slow and fast
// runs mix), and reports each end. The plan (app/sweep_plan.hpp) decides what the tasks are and
// what an end means; a pool only runs them. ProcessPool runs them as child processes of this
// machine.
#pragma once
#include <sys/types.h>

#include <csignal>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace granflow::app::sweep {

struct Task {
    std::size_t index = 0;          // the run's index in the plan
    std::vector<std::string> args;  // after the program: "run", ...
    std::string log;                // stdout and stderr go here
    bool append_log = false;        // continue the log (a resumed run) instead of starting it
    std::function<void()> before;   // called just before the task starts (may be empty)
};

struct TaskEnd {
    std::size_t index = 0;
    int exit_code = -1;  // -1 when it did not exit normally
    int signal = 0;      // the signal that killed it, 0 if none
    std::string error;   // why it could not be started (then nothing ran), empty otherwise
};

class RunPool {
  public:
    virtual ~RunPool() = default;
    // Runs the tasks in order, calling ended() on this thread as each ends. Once *stop is set no
    // task is started and the same signal goes to those running (each stops cleanly after its
    // current step, with a checkpoint); run() returns when none is left. Returns the tasks started.
    virtual std::size_t run(const std::vector<Task>& tasks, const volatile std::sig_atomic_t* stop,
                            const std::function<void(const TaskEnd&)>& ended) = 0;
};

// This program's path (/proc/self/exe), which the tasks run.
std::string self_path();
// Starts the task as a child of this process, its output in its log (task.before is not called):
// the pid, or -1 with the reason in err. With tied, the child gets SIGTERM when this process ends
// (app/stop_signals.hpp: stop_with_parent_if_asked).
pid_t spawn_task(const std::string& self, const Task& t, std::string& err, bool tied = false);

// Child processes of this program (/proc/self/exe), `at_once` at a time.
class ProcessPool : public RunPool {
  public:
    explicit ProcessPool(int at_once) : at_once_(at_once) {}
    std::size_t run(const std::vector<Task>& tasks, const volatile std::sig_atomic_t* stop,
                    const std::function<void(const TaskEnd&)>& ended) override;

  private:
    int at_once_;
};

}  // namespace granflow::app::sweep
