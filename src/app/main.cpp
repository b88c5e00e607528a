// granflow: command line. Subcommands parse their arguments here and call app/commands.
#include <CLI/CLI.hpp>

#include "app/commands.hpp"

int main(int argc, char** argv) {
    CLI::App app{"granflow: 2D granular flow through a channel and an opening (soft-sphere DEM)"};
    app.require_subcommand(1);

    granflow::app::RunArgs run;
    auto* r = app.add_subcommand("run", "Run a scene, writing timeseries.csv, exits.csv and summary.json");
    r->add_option("scene", run.scene, "Scene file (TOML)")->required();
    r->add_option("--out", run.out, "Output folder (new or empty, unless --force)")->required();
    r->add_option("--until", run.until, "Simulated seconds (overrides time.until)");
    r->add_option("--set", run.sets, "Override a scene key, key=value in TOML syntax (repeatable)");
    r->add_flag("--progress", run.progress, "Progress on stderr even when it is not a terminal");
    r->add_flag("--force", run.force, "Write into a non-empty output folder");

    granflow::app::RestitutionArgs rest;
    auto* re = app.add_subcommand("restitution", "Measure grain-grain and grain-wall restitution with the scene's laws");
    re->add_option("scene", rest.scene, "Scene file (default: the paper's laws)");
    re->add_option("--speed", rest.speed, "Impact speed, m/s")->capture_default_str();
    re->add_option("--set", rest.sets, "Override a scene key (repeatable)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }
    if (*r) return granflow::app::cmd_run(run);
    if (*re) return granflow::app::cmd_restitution(rest);
    return 2;
}
