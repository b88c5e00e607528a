// RGB8 images as the renderer produces them, their PNG files (libpng), and their comparison.
// Invariants: Image::pixels has exactly 3*width*height bytes, rows stored top row first, each
// pixel r,g,b. Files are written to "<path>.part" and renamed onto <path> only on success, so a
// reader never sees a half-written file. All errors are std::runtime_error naming the path.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace granflow::render {

struct Rgb {
    std::uint8_t r = 0, g = 0, b = 0;
    friend bool operator==(const Rgb&, const Rgb&) = default;
};

struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> pixels;  // 3*width*height, top row first

    Image() = default;
    Image(int w, int h, Rgb fill = {});
    Rgb at(int x, int y) const;  // x from left, y from top; no bounds check beyond assert
    void set(int x, int y, Rgb c);
    bool empty() const { return width == 0 || height == 0; }
};

// PNG through libpng (8-bit RGB). read_png converts grey/palette/alpha images to RGB8
// (alpha is composited on black by libpng's simplified API).
void write_png(const std::string& path, const Image& image);
Image read_png(const std::string& path);

struct ImageDiff {
    int max_channel_diff = 0;    // largest |a-b| over all pixels and channels, 0..255
    double fraction_over = 0.0;  // fraction of pixels where some channel differs by > tol
    double mean_abs_diff = 0.0;  // mean |a-b| over all pixels and channels
};

// Throws if the sizes differ.
ImageDiff compare(const Image& a, const Image& b, int channel_tol);

// A picture of where a and b differ: a faded grey copy of a, with pixels whose difference
// exceeds channel_tol in red (brighter = larger difference). Throws if the sizes differ.
Image difference_image(const Image& a, const Image& b, int channel_tol);

// For `granflow imgdiff A B`: reads both PNGs, prints the metrics to stdout, returns 0 when the
// fraction of pixels differing by more than tol is <= max_fraction, 1 otherwise (also 1 when the
// sizes differ), 2 with a message on stderr when a file cannot be read (as the program's other
// commands exit 2 on bad input).
int imgdiff_main(const std::string& a, const std::string& b, int tol, double max_fraction);

}  // namespace granflow::render
