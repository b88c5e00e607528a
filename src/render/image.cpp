// Image storage, PNG I/O (written here, chunk by chunk, compressed by libdeflate; read through
// libpng's simplified API, png_image, libpng >= 1.6), and image comparison metrics. See image.hpp
// for the invariants.
#include "render/image.hpp"

#include <libdeflate.h>
#include <png.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "render/util.hpp"

namespace granflow::render {

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
    if (w < 0 || h < 0) throw std::invalid_argument("Image: negative size");
    pixels.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
    for (std::size_t i = 0; i < pixels.size(); i += 3) {
        pixels[i] = fill.r;
        pixels[i + 1] = fill.g;
        pixels[i + 2] = fill.b;
    }
}

Rgb Image::at(int x, int y) const {
    assert(x >= 0 && x < width && y >= 0 && y < height);
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
    assert(x >= 0 && x < width && y >= 0 && y < height);
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    pixels[i] = c.r;
    pixels[i + 1] = c.g;
    pixels[i + 2] = c.b;
}

namespace {

// PNG as ISO/IEC 15948:2004 (W3C, "Portable Network Graphics (PNG) Specification (Second
// Edition)") lays it out: the 8-byte signature (5.2), then chunks, each its data's length (4 bytes,
// big-endian), its type (4 letters), the data and the CRC-32 of type and data (5.3; the CRC of ISO
// 3309, the one zlib and gzip use, which libdeflate_crc32 computes). Written here: IHDR (11.2.2:
// width, height, bit depth 8, colour type 2 = RGB, compression method 0, filter method 0, no
// interlace), sRGB (11.3.3.5: rendering intent 0, perceptual), the image data as one zlib stream
// (RFC 1950) in IDAT chunks (11.2.4), each row led by its filter type, 0 = none (9.2), and IEND.
// Compressed by libdeflate at its level 1, whose stream any PNG reader inflates; libpng reads.
void put_u32(unsigned char* p, std::uint32_t v) {
    p[0] = static_cast<unsigned char>(v >> 24);
    p[1] = static_cast<unsigned char>(v >> 16);
    p[2] = static_cast<unsigned char>(v >> 8);
    p[3] = static_cast<unsigned char>(v);
}

bool write_chunk(std::FILE* fp, const char* type, const unsigned char* data, std::size_t n) {
    unsigned char head[8], tail[4];
    put_u32(head, static_cast<std::uint32_t>(n));
    std::memcpy(head + 4, type, 4);
    std::uint32_t crc = libdeflate_crc32(0, head + 4, 4);
    if (n) crc = libdeflate_crc32(crc, data, n);
    put_u32(tail, crc);
    return std::fwrite(head, 1, 8, fp) == 8 && (n == 0 || std::fwrite(data, 1, n, fp) == n) &&
           std::fwrite(tail, 1, 4, fp) == 4;
}

// Writes the image to the open file; on failure returns what failed.
std::string write_png_file(std::FILE* fp, const Image& image) {
    const std::size_t row = static_cast<std::size_t>(image.width) * 3;
    std::vector<unsigned char> rows((row + 1) * static_cast<std::size_t>(image.height));
    for (std::size_t y = 0; y < static_cast<std::size_t>(image.height); ++y) {
        rows[y * (row + 1)] = 0;  // filter type 0: none
        std::memcpy(&rows[y * (row + 1) + 1], image.pixels.data() + y * row, row);
    }
    std::unique_ptr<libdeflate_compressor, void (*)(libdeflate_compressor*)> z(
        libdeflate_alloc_compressor(1), libdeflate_free_compressor);
    if (!z) return "libdeflate: out of memory";
    std::vector<unsigned char> idat(libdeflate_zlib_compress_bound(z.get(), rows.size()));
    const std::size_t n =
        libdeflate_zlib_compress(z.get(), rows.data(), rows.size(), idat.data(), idat.size());
    if (n == 0) return "libdeflate: the compressed image exceeds its bound";
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char ihdr[13] = {};
    put_u32(ihdr, static_cast<std::uint32_t>(image.width));
    put_u32(ihdr + 4, static_cast<std::uint32_t>(image.height));
    ihdr[8] = 8;  // bit depth; then colour type 2, compression, filter and interlace methods 0
    ihdr[9] = 2;
    const unsigned char srgb[1] = {0};
    bool ok = std::fwrite(signature, 1, 8, fp) == 8 && write_chunk(fp, "IHDR", ihdr, 13) &&
              write_chunk(fp, "sRGB", srgb, 1);
    // A chunk's length is at most 2^31 - 1 (5.3): the stream in chunks of 2^30 bytes at most.
    constexpr std::size_t kMaxChunk = std::size_t{1} << 30;
    for (std::size_t at = 0; ok && at < n; at += kMaxChunk)
        ok = write_chunk(fp, "IDAT", idat.data() + at, std::min(kMaxChunk, n - at));
    ok = ok && write_chunk(fp, "IEND", nullptr, 0);
    return ok ? "" : std::string("write failed: ") + std::strerror(errno);
}

}  // namespace

void write_png(const std::string& path, const Image& image) {
    if (image.empty() || image.pixels.size() != static_cast<std::size_t>(image.width) *
                                                    static_cast<std::size_t>(image.height) * 3)
        throw std::runtime_error("write_png " + path + ": image is empty or inconsistent");
    const std::string part = path + ".part";
    std::FILE* fp = std::fopen(part.c_str(), "wb");
    if (!fp)
        throw std::runtime_error("write_png " + path + ": cannot open " + part + ": " +
                                 std::strerror(errno));
    const std::string failed = write_png_file(fp, image);
    const bool closed = std::fclose(fp) == 0;
    if (!failed.empty() || !closed) {
        const std::string why = failed.empty() ? "writing " + part + " failed" : failed;
        std::remove(part.c_str());
        throw std::runtime_error("write_png " + path + ": " + why);
    }
    rename_part(part, path);
}

Image read_png(const std::string& path) {
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str()))
        throw std::runtime_error("read_png " + path + ": libpng: " + png.message);
    png.format = PNG_FORMAT_RGB;
    Image image(static_cast<int>(png.width), static_cast<int>(png.height));
    if (!png_image_finish_read(&png, nullptr, image.pixels.data(), image.width * 3, nullptr)) {
        const std::string msg = png.message;
        png_image_free(&png);
        throw std::runtime_error("read_png " + path + ": libpng: " + msg);
    }
    return image;
}

static void check_same_size(const Image& a, const Image& b, const char* what) {
    if (a.width != b.width || a.height != b.height)
        throw std::runtime_error(std::string(what) + ": image sizes differ (" +
                                 std::to_string(a.width) + "x" + std::to_string(a.height) + " vs " +
                                 std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
}

ImageDiff compare(const Image& a, const Image& b, int channel_tol) {
    check_same_size(a, b, "compare");
    ImageDiff d;
    const std::size_t n = a.pixels.size();
    if (n == 0) return d;
    std::size_t over = 0;
    double sum = 0.0;
    for (std::size_t i = 0; i < n; i += 3) {
        int pixel_max = 0;
        for (std::size_t c = 0; c < 3; ++c) {
            const int diff = std::abs(int{a.pixels[i + c]} - int{b.pixels[i + c]});
            pixel_max = std::max(pixel_max, diff);
            sum += diff;
        }
        d.max_channel_diff = std::max(d.max_channel_diff, pixel_max);
        if (pixel_max > channel_tol) ++over;
    }
    d.fraction_over = static_cast<double>(over) / static_cast<double>(n / 3);
    d.mean_abs_diff = sum / static_cast<double>(n);
    return d;
}

Image difference_image(const Image& a, const Image& b, int channel_tol) {
    check_same_size(a, b, "difference_image");
    Image out(a.width, a.height);
    for (std::size_t i = 0; i < a.pixels.size(); i += 3) {
        int pixel_max = 0;
        int grey = 0;
        for (std::size_t c = 0; c < 3; ++c) {
            pixel_max = std::max(pixel_max, std::abs(int{a.pixels[i + c]} - int{b.pixels[i + c]}));
            grey += a.pixels[i + c];
        }
        if (pixel_max > channel_tol) {
            // Red, from 128 (just over the tolerance) to 255 (a full-scale difference).
            out.pixels[i] = static_cast<std::uint8_t>(128 + pixel_max / 2);
            out.pixels[i + 1] = 0;
            out.pixels[i + 2] = 0;
        } else {
            const auto faded = static_cast<std::uint8_t>(170 + grey / 3 / 3);  // 170..255
            out.pixels[i] = out.pixels[i + 1] = out.pixels[i + 2] = faded;
        }
    }
    return out;
}

int imgdiff_main(const std::string& a, const std::string& b, int tol, double max_fraction) {
    Image ia, ib;
    try {
        ia = read_png(a);
        ib = read_png(b);
    } catch (const std::exception& e) {
        std::cerr << "imgdiff: " << e.what() << "\n";
        return 2;
    }
    if (ia.width != ib.width || ia.height != ib.height) {
        std::printf("size %dx%d vs %dx%d\ndifferent\n", ia.width, ia.height, ib.width, ib.height);
        return 1;
    }
    const ImageDiff d = compare(ia, ib, tol);
    const bool pass = d.fraction_over <= max_fraction;
    std::printf(
        "size %dx%d\nmax_channel_diff %d\nfraction_over_tol %.6g (tol %d, max %.6g)\n"
        "mean_abs_diff %.6g\n%s\n",
        ia.width, ia.height, d.max_channel_diff, d.fraction_over, tol, max_fraction,
        d.mean_abs_diff, pass ? "same" : "different");
    return pass ? 0 : 1;
}

}  // namespace granflow::render
