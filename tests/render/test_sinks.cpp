// Output tests: PNG round trip and errors, image comparison metrics, the PNG sequence sink, and
// MP4 validity checked by ffprobe (codec, frame count, pixel format, size, duration), including
// odd frame sizes (padded to even), the colours decoded by ffmpeg, and a movie finalised by the
// destructor.
#include <gtest/gtest.h>
#include <zlib.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "probe.hpp"
#include "render/image.hpp"
#include "render/sink.hpp"
#include "test_util.hpp"

namespace granflow::render {
namespace {

namespace fs = std::filesystem;

Image gradient(int w, int h, int phase) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.set(x, y,
                    {static_cast<std::uint8_t>((x * 255) / std::max(1, w - 1)),
                     static_cast<std::uint8_t>((y * 255) / std::max(1, h - 1)),
                     static_cast<std::uint8_t>((phase * 20) % 256)});
    return img;
}

TEST(Png, RoundTrip) {
    const auto dir = test::temp_dir("png");
    const Image img = gradient(37, 21, 3);
    const std::string path = (dir / "a.png").string();
    write_png(path, img);
    EXPECT_FALSE(fs::exists(path + ".part"));
    const Image back = read_png(path);
    ASSERT_EQ(back.width, 37);
    ASSERT_EQ(back.height, 21);
    EXPECT_EQ(back.pixels, img.pixels);
}

// The file's structure checked against the PNG specification (ISO/IEC 15948:2004, 5.2-5.3,
// 11.2) with zlib, independently of the writer's libdeflate: the signature; IHDR, sRGB, IDAT...,
// IEND in that order; every chunk's CRC-32 over its type and data; the IDAT stream inflated to
// the rows, each led by filter type 0, equal to the pixels.
TEST(Png, ChunksCrcsAndStreamMatchTheSpecification) {
    const auto dir = test::temp_dir("png_spec");
    Image img = gradient(301, 203, 5);
    for (int y = 40; y < 160; ++y)  // a flat block, as a picture's background
        for (int x = 20; x < 250; ++x) img.set(x, y, {245, 245, 240});
    const std::string path = (dir / "b.png").string();
    write_png(path, img);
    std::ifstream in(path, std::ios::binary);
    const std::vector<unsigned char> f((std::istreambuf_iterator<char>(in)),
                                       std::istreambuf_iterator<char>());
    const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    ASSERT_GE(f.size(), 8u);
    EXPECT_TRUE(std::equal(sig, sig + 8, f.begin()));
    auto u32 = [&](std::size_t at) {
        return (std::uint32_t{f[at]} << 24) | (std::uint32_t{f[at + 1]} << 16) |
               (std::uint32_t{f[at + 2]} << 8) | std::uint32_t{f[at + 3]};
    };
    std::vector<std::string> types;
    std::vector<unsigned char> stream;
    for (std::size_t at = 8; at < f.size();) {
        ASSERT_LE(at + 12, f.size());
        const std::size_t n = u32(at);
        ASSERT_LE(at + 12 + n, f.size());
        const std::string type(f.begin() + static_cast<long>(at) + 4,
                               f.begin() + static_cast<long>(at) + 8);
        const uLong crc = crc32(0L, f.data() + at + 4, static_cast<uInt>(n + 4));
        EXPECT_EQ(crc, u32(at + 8 + n)) << type;
        const unsigned char* d = f.data() + at + 8;
        if (type == "IHDR") {
            ASSERT_EQ(n, 13u);
            EXPECT_EQ(u32(at + 8), 301u);
            EXPECT_EQ(u32(at + 12), 203u);
            EXPECT_EQ(std::vector<int>(d + 8, d + 13), (std::vector<int>{8, 2, 0, 0, 0}));
        }
        if (type == "sRGB") {
            EXPECT_EQ(std::vector<int>(d, d + n), std::vector<int>{0});
        }
        if (type == "IDAT") stream.insert(stream.end(), d, d + n);
        types.push_back(type);
        at += 12 + n;
    }
    ASSERT_GE(types.size(), 4u);
    EXPECT_EQ(types[0], "IHDR");
    EXPECT_EQ(types[1], "sRGB");
    EXPECT_EQ(types.back(), "IEND");
    for (std::size_t k = 2; k + 1 < types.size(); ++k) EXPECT_EQ(types[k], "IDAT");
    const std::size_t row = 301 * 3;
    std::vector<unsigned char> rows(203 * (row + 1) + 1);
    uLongf got = rows.size();
    ASSERT_EQ(uncompress(rows.data(), &got, stream.data(), stream.size()), Z_OK);
    ASSERT_EQ(got, 203 * (row + 1));
    for (std::size_t y = 0; y < 203; ++y) {
        EXPECT_EQ(rows[y * (row + 1)], 0) << "row " << y << "'s filter type";
        EXPECT_TRUE(std::equal(img.pixels.begin() + static_cast<long>(y * row),
                               img.pixels.begin() + static_cast<long>((y + 1) * row),
                               rows.begin() + static_cast<long>(y * (row + 1) + 1)))
            << "row " << y;
    }
}

TEST(Png, ErrorsNameThePath) {
    const auto dir = test::temp_dir("png_err");
    try {
        read_png((dir / "missing.png").string());
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
    }
    {
        std::FILE* f = std::fopen((dir / "garbage.png").string().c_str(), "wb");
        std::fputs("this is not a png", f);
        std::fclose(f);
    }
    EXPECT_THROW(read_png((dir / "garbage.png").string()), std::runtime_error);
    try {
        write_png((dir / "no_such_dir" / "x.png").string(), gradient(4, 4, 0));
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("x.png"), std::string::npos) << e.what();
    }
}

// libpng's own errors (here its "Write Error" when the file is full: the .part file is a link to
// /dev/full) come back as the exception, naming the path, and leave no picture behind.
TEST(Png, AWriteErrorNamesThePathAndTheCause) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
    const auto dir = test::temp_dir("png_full");
    const std::string path = (dir / "x.png").string();
    fs::create_symlink("/dev/full", path + ".part");
    Image noisy(200, 200);
    std::uint32_t v = 1;  // incompressible, so that the file is more than stdio buffers
    for (std::uint8_t& b : noisy.pixels)
        b = static_cast<std::uint8_t>((v = v * 1664525u + 1013904223u) >> 24);
    try {
        write_png(path, noisy);
        FAIL() << "writing to /dev/full succeeded";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("x.png"), std::string::npos) << what;
        EXPECT_NE(what.find("write failed: No space left on device"), std::string::npos) << what;
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_FALSE(fs::is_symlink(path + ".part"));
}

TEST(ImageCompare, Metrics) {
    Image a(10, 10, {100, 100, 100});
    Image b = a;
    b.set(0, 0, {100, 150, 100});  // one pixel off by 50 in one channel
    b.set(1, 0, {105, 100, 100});  // one pixel off by 5
    const ImageDiff d = compare(a, b, 10);
    EXPECT_EQ(d.max_channel_diff, 50);
    EXPECT_DOUBLE_EQ(d.fraction_over, 0.01);
    EXPECT_DOUBLE_EQ(d.mean_abs_diff, 55.0 / 300.0);
    EXPECT_DOUBLE_EQ(compare(a, b, 4).fraction_over, 0.02);
    const Image diff = difference_image(a, b, 10);
    EXPECT_GT(diff.at(0, 0).r, 128);
    EXPECT_EQ(diff.at(0, 0).g, 0);
    EXPECT_EQ(diff.at(1, 0).r, diff.at(1, 0).g);  // under tolerance: grey
    EXPECT_THROW(compare(a, Image(10, 11), 0), std::runtime_error);
}

TEST(ImageCompare, ImgdiffMain) {
    const auto dir = test::temp_dir("imgdiff");
    Image a(10, 10, {100, 100, 100});
    Image b = a;
    b.set(3, 3, {0, 0, 0});
    write_png((dir / "a.png").string(), a);
    write_png((dir / "b.png").string(), b);
    EXPECT_EQ(imgdiff_main((dir / "a.png").string(), (dir / "a.png").string(), 0, 0.0), 0);
    EXPECT_EQ(imgdiff_main((dir / "a.png").string(), (dir / "b.png").string(), 0, 0.0), 1);
    EXPECT_EQ(imgdiff_main((dir / "a.png").string(), (dir / "b.png").string(), 0, 0.02), 0);
    EXPECT_EQ(imgdiff_main((dir / "a.png").string(), (dir / "nope.png").string(), 0, 1.0), 2);
}

TEST(PngSequence, WritesNumberedFiles) {
    const auto dir = test::temp_dir("seq") / "sub";
    PngSequenceSink sink(dir.string(), "f");
    sink.begin(8, 6);
    for (int k = 0; k < 3; ++k) sink.frame(gradient(8, 6, k), 0.1 * k);
    EXPECT_THROW(sink.frame(gradient(9, 6, 0), 0.0), std::invalid_argument);
    sink.end();
    EXPECT_EQ(sink.frames_written(), 3);
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(sink.path_of(k), (dir / ("f_00000" + std::to_string(k) + ".png")).string());
        EXPECT_EQ(read_png(sink.path_of(k)).pixels, gradient(8, 6, k).pixels);
    }
}

TEST(Mp4, ValidH264WithFrameCountAndDuration) {
    const auto dir = test::temp_dir("mp4");
    const fs::path file = dir / "movie.mp4";
    const int n = 12;
    const double fps = 24.0;
    {
        Mp4Options opt;
        opt.fps = fps;
        opt.crf = 23;
        opt.preset = "ultrafast";
        Mp4Sink sink(file.string(), opt);
        sink.begin(160, 120);
        for (int k = 0; k < n; ++k) {
            sink.frame(gradient(160, 120, k), k / fps);
            EXPECT_FALSE(fs::exists(file)) << "the final name appears only when finished";
            EXPECT_TRUE(fs::exists(file.string() + ".part"));
        }
        sink.end();
        EXPECT_EQ(sink.frames_written(), n);
    }
    ASSERT_TRUE(fs::exists(file));
    EXPECT_FALSE(fs::exists(file.string() + ".part"));
    auto kv = test::probe(file);
    EXPECT_EQ(kv["exit"], "0") << kv["error"];
    EXPECT_EQ(kv["codec_name"], "h264");
    EXPECT_EQ(kv["nb_read_frames"], std::to_string(n));
    EXPECT_EQ(kv["pix_fmt"], "yuv420p");
    EXPECT_EQ(kv["width"], "160");
    EXPECT_EQ(kv["height"], "120");
    ASSERT_FALSE(kv["duration"].empty());
    EXPECT_NEAR(std::stod(kv["duration"]), n / fps, 0.5 / fps);
}

TEST(Mp4, OddSizeIsPaddedToEven) {
    const auto dir = test::temp_dir("mp4_odd");
    const fs::path file = dir / "odd.mp4";
    Mp4Options opt;
    opt.preset = "ultrafast";
    Mp4Sink sink(file.string(), opt);
    sink.begin(161, 121);
    EXPECT_EQ(sink.video_width(), 162);
    EXPECT_EQ(sink.video_height(), 122);
    for (int k = 0; k < 3; ++k) sink.frame(gradient(161, 121, k), 0.0);
    EXPECT_THROW(sink.frame(gradient(162, 122, 0), 0.0), std::invalid_argument);
    sink.end();
    auto kv = test::probe(file);
    EXPECT_EQ(kv["width"], "162");
    EXPECT_EQ(kv["height"], "122");
    EXPECT_EQ(kv["nb_read_frames"], "3");
}

// The movie's frames decoded by ffmpeg (its own YUV -> RGB, from the stream's tags) as w x h RGB.
std::vector<Image> decode(const fs::path& file, int w, int h) {
    const std::string cmd =
        "ffmpeg -v error -i '" + file.string() + "' -f rawvideo -pix_fmt rgb24 - 2>/dev/null";
    std::vector<Image> out;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return out;
    Image im(w, h);
    while (std::fread(im.pixels.data(), 1, im.pixels.size(), p) == im.pixels.size())
        out.push_back(im);
    pclose(p);
    return out;
}

// Flat blocks of saturated and grey colours (each 2 x 2 chroma block inside one colour) come back
// from an encoding without loss (crf 0) decoded by ffmpeg within 3 levels a channel: Y' takes 219
// and Cb, Cr 224 of 256 codes for 256 RGB levels, so each of the two conversions (ours to YUV,
// ffmpeg's back) rounds by at most about 0.6 RGB levels a component, and the 8-bit matrices differ
// from BT.601's by < 0.5%; a wrong matrix (BT.709's for 601: 20 levels on pure red), range (full
// for limited: 16-37 levels) or swapped Cb and Cr misses by far more. An odd width repeats the
// last column into the padding, which the decoder's crop hides: the blocks at the right edge
// keep their colour.
TEST(Mp4, ColoursSurviveTheYuvConversion) {
    const std::vector<std::array<std::uint8_t, 3>> colours = {
        {255, 0, 0},    {0, 255, 0},   {0, 0, 255},     {255, 255, 0},   {0, 255, 255},
        {255, 0, 255},  {0, 0, 0},     {255, 255, 255}, {128, 128, 128}, {200, 30, 90},
        {20, 120, 220}, {250, 180, 0}, {60, 60, 61},    {16, 235, 16},   {1, 2, 3}};
    for (const int w : {120, 121}) {
        const int h = 48;
        Image img(w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const auto& c = colours[(std::min(x, 119) / 8 + 15 * (y / 8)) % colours.size()];
                img.set(x, y, {c[0], c[1], c[2]});
            }
        const auto dir = test::temp_dir("mp4_colours");
        const fs::path file = dir / ("c" + std::to_string(w) + ".mp4");
        {
            Mp4Options opt;
            opt.crf = 0;
            opt.preset = "ultrafast";
            Mp4Sink sink(file.string(), opt);
            sink.begin(w, h);
            for (int k = 0; k < 2; ++k) sink.frame(img, k / 25.0);
            sink.end();
        }
        const auto kv = test::probe(file);
        ASSERT_EQ(kv.at("width"), std::to_string(w + (w & 1)));
        const std::vector<Image> back = decode(file, w + (w & 1), h);
        ASSERT_EQ(back.size(), 2u);
        int worst = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) {
                    const int a = img.pixels[3 * (static_cast<std::size_t>(y) * w + x) + c];
                    const int b =
                        back[1].pixels[3 * (static_cast<std::size_t>(y) * (w + (w & 1)) + x) + c];
                    worst = std::max(worst, std::abs(a - b));
                }
        EXPECT_LE(worst, 3) << "width " << w;
    }
}

TEST(Mp4, DestructorFinalisesAnInterruptedMovie) {
    const auto dir = test::temp_dir("mp4_dtor");
    const fs::path file = dir / "interrupted.mp4";
    try {
        Mp4Options opt;
        opt.preset = "ultrafast";
        opt.fps = 10.0;
        Mp4Sink sink(file.string(), opt);
        sink.begin(64, 48);
        for (int k = 0; k < 5; ++k) sink.frame(gradient(64, 48, k), 0.0);
        throw std::runtime_error("simulated failure mid-run");
    } catch (const std::runtime_error&) {
    }
    ASSERT_TRUE(fs::exists(file));
    auto kv = test::probe(file);
    EXPECT_EQ(kv["codec_name"], "h264");
    EXPECT_EQ(kv["nb_read_frames"], "5");
}

TEST(Mp4, ErrorsNameThePath) {
    const auto dir = test::temp_dir("mp4_err");
    const std::string bad = (dir / "no_such_dir" / "m.mp4").string();
    Mp4Sink sink(bad);
    try {
        sink.begin(64, 48);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("m.mp4"), std::string::npos) << e.what();
    }
    EXPECT_THROW(Mp4Sink((dir / "x.mp4").string(), Mp4Options{0.0, 20, "medium"}),
                 std::invalid_argument);
    Mp4Sink bad_preset((dir / "y.mp4").string(), Mp4Options{30.0, 20, "warp-speed"});
    EXPECT_THROW(bad_preset.begin(64, 48), std::runtime_error);
    EXPECT_FALSE(fs::exists(dir / "y.mp4.part"));
}

}  // namespace
}  // namespace granflow::render
