#include "app/sweep_pool.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <thread>

#include "app/stop_signals.hpp"

extern char** environ;

namespace granflow::app::sweep {

std::string self_path() {
    std::error_code ec;
    return std::filesystem::read_symlink("/proc/self/exe", ec).string();
}

pid_t spawn_task(const std::string& self, const Task& t, std::string& err, bool tied) {
    std::vector<std::string> args = {self};
    args.insert(args.end(), t.args.begin(), t.args.end());
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, t.log.c_str(), O_WRONLY | O_CREAT | (t.append_log ? O_APPEND : O_TRUNC),
                                     0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = -1;
    std::vector<std::string> env_text;
    const std::string tie = std::string(kStopWithParent) + "=";
    for (char** e = environ; *e; ++e)
        if (std::string(*e).rfind(tie, 0) != 0) env_text.emplace_back(*e);
    if (tied) env_text.push_back(tie + std::to_string(getpid()));
    std::vector<char*> envp;
    for (auto& s : env_text) envp.push_back(s.data());
    envp.push_back(nullptr);
    const int e = posix_spawn(&pid, self.c_str(), &fa, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (e != 0) {
        err = "cannot start " + self + ": " + std::strerror(e);
        return -1;
    }
    return pid;
}

std::size_t ProcessPool::run(const std::vector<Task>& tasks, const volatile std::sig_atomic_t* stop,
                             const std::function<void(const TaskEnd&)>& ended) {
    const std::string self = self_path();
    std::map<pid_t, std::size_t> running;  // pid -> task
    std::size_t next = 0;
    bool forwarded = false;
    while (true) {
        if (*stop && !forwarded) {
            // The signal the sweep got, so that each run's log names it.
            for (auto& [p, i] : running) kill(p, static_cast<int>(*stop));
            forwarded = true;
        }
        while (!*stop && next < tasks.size() && static_cast<int>(running.size()) < at_once_) {
            const Task& t = tasks[next++];
            if (t.before) t.before();
            std::string err;
            const pid_t pid = spawn_task(self, t, err);
            if (pid < 0) {
                ended({t.index, -1, 0, err});
                continue;
            }
            running[pid] = next - 1;
        }
        if (running.empty()) break;
        int status = 0;
        const pid_t pid = waitpid(-1, &status, WNOHANG);
        if (pid == 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            continue;
        }
        if (pid < 0) {
            if (errno == EINTR) continue;
            break;
        }
        const auto it = running.find(pid);
        if (it == running.end()) continue;
        const Task& t = tasks[it->second];
        running.erase(it);
        ended({t.index, WIFEXITED(status) ? WEXITSTATUS(status) : -1, WIFSIGNALED(status) ? WTERMSIG(status) : 0, ""});
    }
    return next;
}

}  // namespace granflow::app::sweep
