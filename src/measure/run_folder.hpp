// The layout of a run's folder: the names of the files a run writes, how the folder is made
// (new, empty, or cleared with --force), and summary.json, written and read with a JSON library.
// Used by run, resume, sweep and accuracy alike; nothing else spells a run file's name.
#pragma once
#include <cmath>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace granflow::measure {

class Run;

namespace run_files {
inline constexpr const char* timeseries = "timeseries.csv";
inline constexpr const char* exits = "exits.csv";
inline constexpr const char* clogs = "clogs.csv";            // measure/clogs.hpp
inline constexpr const char* avalanches = "avalanches.csv";  // measure/clogs.hpp
inline constexpr const char* state = "state.csv";
inline constexpr const char* summary = "summary.json";
inline constexpr const char* checkpoint = "checkpoint.bin";
inline constexpr const char* failed_state = "failed_state.csv";
inline constexpr const char* log = "run.log";  // a sweep's run: its stdout and stderr
}  // namespace run_files

// What summary.json says, as far as other commands read it. A value the run did not reach
// (no onset, a mean without values) is JSON null there and nullopt / NaN here.
struct RunSummary {
    std::uint64_t steps = 0;
    bool interrupted = false;
    bool stopped_at_onset = false;  // complete, ended at its onset by onset.stop
    double simulated_seconds = 0;
    std::optional<double> onset, contacts_crossing;
    double mean_from = 0, mean_to = 0;
    std::map<std::string, double> means;     // by column name
    std::map<std::string, double> last_row;  // the last timeseries row, by column name
    double exited = NAN;                     // grains that left through the sink
    // A scene without inflow: the discharge rate and its standard error (1/s), nullopt when the
    // run had too few exits (summary.json's discharge); discharge false for a scene with inflow.
    bool discharge = false;
    std::optional<double> discharge_rate, discharge_std_error;
    // A scene that can clog (summary.json's clogs, measure/clogs.hpp); clogs false otherwise.
    bool clogs = false;
    std::optional<double> clog_count, full_avalanches, mean_avalanche, mean_avalanche_std_error;
    std::optional<bool> clogged_at_end;
};

class RunFolder {
  public:
    explicit RunFolder(std::string dir) : dir_(std::move(dir)) {}
    const std::string& dir() const { return dir_; }
    std::string path(std::string_view name) const { return dir_ + "/" + std::string(name); }

    // Makes the folder for a run: it must be new or empty unless force; with force, first
    // removes what a run writes there: its logs and `outputs` (the app's pictures: names of files
    // or folders, or "prefix*suffix" patterns), each also as NAME.part, sparing the file `keep`
    // (the checkpoint a resume reads, which may lie in this folder). Other files stay.
    // Returns a message for the user when it cannot, empty on success.
    std::string prepare(bool force, const std::vector<std::string>& outputs,
                        const std::string& keep) const;

    void write_summary(const nlohmann::ordered_json& j) const;
    // nullopt when there is no summary.json or it is not a granflow summary.
    std::optional<RunSummary> read_summary() const;

  private:
    void clear(const std::vector<std::string>& outputs, const std::string& keep) const;
    std::string dir_;
};

// The summary of a finished (or interrupted) run: the scene as resolved, what configure
// derived, the build, counts, timings, the means and the onset (JSON null where none).
nlohmann::ordered_json summary_json(const Run& run);

}  // namespace granflow::measure
