#include "app/commands.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "measure/logs.hpp"
#include "measure/run.hpp"
#include "physics/restitution.hpp"
#include "physics/world.hpp"
#include "scene/reader.hpp"

namespace granflow::app {

namespace fs = std::filesystem;

namespace {

// The output folder must be new or empty unless --force; created before anything is written.
bool prepare_out(const std::string& out, bool force) {
    std::error_code ec;
    if (fs::exists(out, ec)) {
        if (!fs::is_directory(out, ec)) {
            std::cerr << "granflow: --out " << out << ": exists and is not a folder\n";
            return false;
        }
        if (!fs::is_empty(out, ec) && !force) {
            std::cerr << "granflow: --out " << out
                      << ": folder exists and is not empty; pass --force to write into it\n";
            return false;
        }
    }
    fs::create_directories(out, ec);
    if (ec) {
        std::cerr << "granflow: --out " << out << ": cannot create folder: " << ec.message() << "\n";
        return false;
    }
    if (access(out.c_str(), W_OK) != 0) {
        std::cerr << "granflow: --out " << out << ": folder is not writable\n";
        return false;
    }
    return true;
}

}  // namespace

int cmd_run(const RunArgs& a) {
    scene::Scene s;
    std::vector<std::string> sets = a.sets;
    if (a.until > 0) sets.push_back("time.until=" + measure::format_double(a.until));
    try {
        s = scene::load_scene(a.scene, sets);
        physics::configure(s);  // the law-dependent checks, before anything is written
    } catch (const scene::SceneError& e) {
        std::cerr << "granflow: " << e.what() << "\n";
        return 2;
    }
    if (!prepare_out(a.out, a.force)) return 2;
    measure::RunOptions opt;
    opt.out_dir = a.out;
    opt.progress = a.progress || isatty(STDERR_FILENO);
    try {
        const auto res = measure::run_scene(s, opt);
        std::cout << "granflow run: " << res.steps << " steps, " << res.wall_seconds << " s wall, "
                  << res.grain_steps / res.wall_seconds << " grain-steps/s; inserted " << res.inserted
                  << ", dropped " << res.dropped << ", exited " << res.exited << "; wrote " << a.out
                  << "/{timeseries.csv,exits.csv,state.csv,summary.json}\n";
    } catch (const physics::PhysicsError& e) {
        std::cerr << "granflow: run failed: " << e.what() << "\n";
        return 1;
    } catch (const scene::SceneError& e) {
        std::cerr << "granflow: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "granflow: run failed: " << e.what() << "\n";
        return 1;
    }
    return 0;
}

// The paper's laws when no scene is given: the channel and time values are only there because a
// scene needs them; a collision uses the laws, the grain and dt.
constexpr const char* kPaperLaws = R"(
[channel]
width = { reduced = 24 }
length = { reduced = 150 }
opening = { reduced = 9.5 }
[time]
dt = { reduced = 5e-5 }
until = 1.0
)";

int cmd_restitution(const RestitutionArgs& a) {
    scene::Scene s;
    physics::Config cfg;
    try {
        s = a.scene.empty() ? scene::parse_scene(kPaperLaws, "(built-in paper laws)", a.sets)
                            : scene::load_scene(a.scene, a.sets);
        cfg = physics::configure(s);
    } catch (const scene::SceneError& e) {
        std::cerr << "granflow: " << e.what() << "\n";
        return 2;
    }
    if (!(a.speed > 0)) {
        std::cerr << "granflow: --speed " << a.speed << ": must be > 0 m/s\n";
        return 2;
    }
    const auto gg = physics::grain_collision(s, cfg, a.speed);
    const auto gw = physics::wall_collision(s, cfg, a.speed);
    std::printf("impact speed %g m/s, normal law %s, dt %g s\n", a.speed, scene::to_string(s.contact.normal), s.dt);
    std::printf("grain-grain restitution %.4f  (contact %.4g s, max overlap %.4g d)\n", gg.restitution,
                gg.duration, gg.max_overlap / s.grains.diameter);
    std::printf("grain-wall  restitution %.4f  (contact %.4g s, max overlap %.4g d, wall gamma %.6g kg/s)\n",
                gw.restitution, gw.duration, gw.max_overlap / s.grains.diameter, cfg.laws.wall_gamma);
    return 0;
}

}  // namespace granflow::app
