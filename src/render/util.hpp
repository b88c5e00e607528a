// Small helpers shared inside granflow_render (not part of its public API).
#pragma once
#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace granflow::render {

// A number in the files the renderer writes (dumps, VTK, contact tables): the shortest text that
// reads back as the same double, "nan", "inf" or "-inf" (as measure::format_double writes logs).
inline std::string shortest(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

// Renames a finished "<path>.part" onto its final path; throws with both names on failure.
inline void rename_part(const std::string& part, const std::string& path) {
    std::error_code ec;
    std::filesystem::rename(part, path, ec);
    if (ec) {
        const std::string why = ec.message();
        std::filesystem::remove(part, ec);
        throw std::runtime_error("cannot rename " + part + " to " + path + ": " + why);
    }
}

}  // namespace granflow::render
