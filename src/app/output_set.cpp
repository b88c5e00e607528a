#include "app/output_set.hpp"

#include <cstring>

namespace granflow::app {

const std::vector<std::string>& output_names() {
    static const std::vector<std::string> names = {"movie.mp4", "onset_snapshot.png", "onset_movie.mp4",
                                                   "frames",    "dumps",              "snapshot_t*.png",
                                                   "vtk",       "contacts",           "clog_*.png",
                                                   "clog_movie.mp4"};
    return names;
}

bool settable_on_resume(const std::string& key) {
    if (measure::run_key_settable_on_resume(key)) return true;
    for (const char* section : {"render", "movie", "snapshots", "frames", "dump", "vtk", "contacts"}) {
        const std::size_t n = std::strlen(section);
        if (key.compare(0, n, section) == 0 && (key.size() == n || key[n] == '.')) return true;
    }
    for (const char* k : {"onset.snapshot", "onset.movie", "onset.before", "onset.after",
                          "onset.movie_interval", "onset.height", "clog.snapshot", "clog.movie", "clog.before",
                          "clog.after", "clog.movie_interval", "clog.height"})
        if (key == k) return true;
    return false;
}

const char* const kSettableOnResume =
    "[render], [movie], [snapshots], [frames], [dump], [vtk], [contacts], checkpoint.interval, onset.snapshot, "
    "onset.movie, onset.before, onset.after, onset.movie_interval, onset.height, the clog.* picture keys "
    "(snapshot, movie, before, after, movie_interval, height) and time.until "
    "(or --until)";

}  // namespace granflow::app
