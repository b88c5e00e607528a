// Small helpers shared inside granflow_render (not part of its public API).
#pragma once
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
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

// One row of n RGBA pixels as RGB: four pixels (16 bytes) at a time packed into three 32-bit words
// (12 bytes) with shifts, which the compiler keeps in registers, instead of 3 n byte stores (the
// byte loop was the largest part of the readback in perf: 7% of render_bench's samples). The
// bytes are the same: each output byte is the same input byte, only moved. memcpy keeps the
// loads and stores free of alignment and aliasing assumptions.
inline void rgba_row_to_rgb(const std::uint8_t* src, std::uint8_t* dst, int n) {
    static_assert(std::endian::native == std::endian::little, "the packing below is little-endian");
    int x = 0;
    for (; x + 4 <= n; x += 4, src += 16, dst += 12) {
        std::uint32_t p[4];
        std::memcpy(p, src, 16);
        const std::uint32_t w[3] = {(p[0] & 0x00ffffffu) | (p[1] << 24),
                                    ((p[1] >> 8) & 0x0000ffffu) | (p[2] << 16),
                                    ((p[2] >> 16) & 0x000000ffu) | (p[3] << 8)};
        std::memcpy(dst, w, 12);
    }
    for (; x < n; ++x, src += 4, dst += 3) {
        dst[0] = src[0];
        dst[1] = src[1];
        dst[2] = src[2];
    }
}

}  // namespace granflow::render
