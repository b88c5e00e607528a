// ffprobe on a video file, for the movie tests of test_render and test_app.
#pragma once
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

namespace granflow::render::test {

// ffprobe's key=value lines for the first video stream and the container (codec_name,
// nb_read_frames, pix_fmt, width, height, duration), plus "error" (other output) and "exit".
inline std::map<std::string, std::string> probe(const std::filesystem::path& file) {
    const std::string cmd =
        "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
        "stream=codec_name,nb_read_frames,pix_fmt,width,height -show_entries format=duration "
        "-of default=nw=1 '" +
        file.string() + "' 2>&1";
    std::map<std::string, std::string> kv;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return kv;
    char line[512];
    while (std::fgets(line, sizeof line, p)) {
        std::string s(line);
        while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
        const auto eq = s.find('=');
        if (eq != std::string::npos)
            kv[s.substr(0, eq)] = s.substr(eq + 1);
        else
            kv["error"] += s;
    }
    kv["exit"] = std::to_string(pclose(p));
    return kv;
}

}  // namespace granflow::render::test
