// Small helpers shared inside granflow_render (not part of its public API).
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace granflow::render {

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
