// `granflow accuracy`: runs measure::accuracy_study and writes DIR/accuracy.csv, a table on stdout
// and DIR/accuracy.png (gnuplot with scripts/plot_accuracy.gp, when both are found).
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "app/commands.hpp"
#include "measure/accuracy.hpp"
#include "measure/logs.hpp"
#include "scene/reader.hpp"

namespace granflow::app {

namespace fs = std::filesystem;

namespace {

// scripts/plot_accuracy.gp from the working folder, or beside the binary's build folder.
std::string find_plot_script() {
    std::vector<fs::path> tries = {"scripts/plot_accuracy.gp"};
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        tries.push_back(exe.parent_path().parent_path() / "scripts/plot_accuracy.gp");
        tries.push_back(exe.parent_path().parent_path().parent_path() / "scripts/plot_accuracy.gp");
    }
    for (const auto& p : tries)
        if (fs::exists(p, ec)) return p.string();
    return "";
}

std::string quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

}  // namespace

int cmd_accuracy(const AccuracyArgs& a) {
    measure::AccuracyOptions opt;
    opt.scene_path = a.scene;
    opt.sets = a.sets;
    opt.until = a.until;
    opt.seeds = a.seeds;
    std::stringstream st(a.studies);
    std::string item;
    opt.study_normal = opt.study_skin = opt.study_numerics = false;
    while (std::getline(st, item, ',')) {
        if (item == "normal") opt.study_normal = true;
        else if (item == "skin") opt.study_skin = true;
        else if (item == "numerics") opt.study_numerics = true;
        else if (item == "integrator") opt.study_integrator = true;
        else if (item != "dt") {
            std::cerr << "granflow accuracy: --studies " << a.studies << ": '" << item
                      << "' is not one of dt, normal, skin, numerics, integrator\n";
            return 2;
        }
    }
    if (a.seeds < 1 || a.seeds > 100) {
        std::cerr << "granflow accuracy: --seeds " << a.seeds << ": must be in [1, 100]\n";
        return 2;
    }
    if (a.until < 0) {
        std::cerr << "granflow accuracy: --until " << a.until << ": must be > 0 s\n";
        return 2;
    }
    try {
        const scene::Scene s = scene::load_scene(a.scene, a.sets);
        if (!(s.gravity > 0)) {
            std::cerr << "granflow accuracy: " << a.scene << ": needs gravity.g > 0 (dt is given in tau = sqrt(d/g))\n";
            return 2;
        }
        try {
            const double tau = std::sqrt(s.grains.diameter / s.gravity);
            opt.dts = measure::parse_dt_list(a.dt, tau);
            if (!a.variants_dt.empty()) {
                const auto v = measure::parse_dt_list(a.variants_dt, tau);
                if (v.size() != 1) throw std::invalid_argument("--variants-dt: one value");
                opt.variants_dt = v.front();
            }
        } catch (const std::invalid_argument& e) {
            std::cerr << "granflow accuracy: --dt " << a.dt << ": " << e.what() << "\n";
            return 2;
        }
    } catch (const scene::SceneError& e) {
        std::cerr << "granflow: " << e.what() << "\n";
        return 2;
    }
    std::error_code ec;
    fs::create_directories(a.out, ec);
    if (ec || access(a.out.c_str(), W_OK) != 0) {
        std::cerr << "granflow accuracy: --out " << a.out << ": cannot create or write the folder\n";
        return 2;
    }
    opt.log = [](const std::string& m) { std::cerr << "accuracy: " << m << "\n"; };
    std::vector<measure::AccuracyRow> rows;
    try {
        rows = measure::accuracy_study(opt);
    } catch (const scene::SceneError& e) {
        std::cerr << "granflow: " << e.what() << "\n";
        return 2;
    } catch (const std::invalid_argument& e) {
        std::cerr << "granflow accuracy: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "granflow accuracy: failed: " << e.what() << "\n";
        return 1;
    }
    const std::string csv = a.out + "/accuracy.csv", png = a.out + "/accuracy.png";
    measure::write_text_file(csv, measure::accuracy_csv(rows));
    std::cout << measure::accuracy_table(rows);
    for (const auto& r : rows)
        if (r.guard != "ok" && r.study == "dt") std::cout << r.variant << ": " << r.guard_message << "\n";
    std::cout << "wrote " << csv << "\n";
    const std::string script = find_plot_script();
    const std::string cmd = "gnuplot -e " + quote("csv='" + csv + "'; png='" + png + "'") + " " +
                            (script.empty() ? std::string("scripts/plot_accuracy.gp") : quote(script));
    if (!script.empty() && std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
        if (std::system(cmd.c_str()) == 0) {
            std::cout << "wrote " << png << "\n";
            return 0;
        }
        std::cerr << "granflow accuracy: gnuplot failed; the plot can be made with: " << cmd << "\n";
        return 0;
    }
    std::cout << "no gnuplot (or no scripts/plot_accuracy.gp): make the plot with, from the source folder:\n  "
              << cmd << "\n";
    return 0;
}

}  // namespace granflow::app
