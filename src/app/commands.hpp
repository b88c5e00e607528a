// The subcommands of the granflow program. Each returns the process exit code:
// 0 success, 1 a failure while running, 2 bad input (scene, arguments, files).
#pragma once
#include <string>
#include <vector>

namespace granflow::app {

struct RunArgs {
    std::string scene, out;
    double until = 0;  // 0: the scene's time.until
    std::vector<std::string> sets;
    bool progress = false, force = false;
};
int cmd_run(const RunArgs& a);

struct RestitutionArgs {
    std::string scene;  // empty: the paper's laws
    double speed = 1.0;
    std::vector<std::string> sets;
};
int cmd_restitution(const RestitutionArgs& a);

}  // namespace granflow::app
