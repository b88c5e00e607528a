// Dump tests: write/read round trip (every field, exact doubles), contact pairs recomputed from
// overlap, a render from a dump equal to the render of the original, and strict errors naming
// file and line for truncated or garbage files.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "render/dump.hpp"
#include "render/renderer.hpp"
#include "test_util.hpp"

namespace granflow::render {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void spit(const fs::path& p, const std::string& s) {
    std::ofstream(p) << s;
}

// Expects read_dump(path) to throw a runtime_error whose message names the file and `line`.
void expect_dump_error(const fs::path& path, int line) {
    try {
        read_dump(path.string());
        ADD_FAILURE() << "no exception for " << path;
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path.string() + ":" + std::to_string(line) + ":"), std::string::npos)
            << msg;
    }
}

TEST(Dump, RoundTrip) {
    const auto dir = test::temp_dir("dump");
    Frame f = test::sample_frame();
    f.vx[3] = 1.0 / 3.0;  // not exactly representable in short decimal
    const fs::path path = dir / "frame.xyz";
    write_dump(path.string(), f);
    EXPECT_FALSE(fs::exists(path.string() + ".part"));
    const Frame g = read_dump(path.string());
    EXPECT_EQ(g.time, f.time);
    EXPECT_EQ(g.x, f.x);
    EXPECT_EQ(g.y, f.y);
    EXPECT_EQ(g.radius, f.radius);
    EXPECT_EQ(g.vx, f.vx);
    EXPECT_EQ(g.vy, f.vy);
    EXPECT_EQ(g.contacts, f.contacts);
    EXPECT_EQ(g.mean_sin2, f.mean_sin2);
    EXPECT_EQ(g.contact_pairs, f.contact_pairs);  // recomputed by overlap
    ASSERT_EQ(g.walls.size(), f.walls.size());
    for (std::size_t k = 0; k < f.walls.size(); ++k) {
        EXPECT_EQ(g.walls[k].x0, f.walls[k].x0);
        EXPECT_EQ(g.walls[k].y1, f.walls[k].y1);
    }
    EXPECT_EQ(g.domain.x1, f.domain.x1);
    EXPECT_EQ(g.domain.y1, f.domain.y1);
    EXPECT_TRUE(g.has_window);
    EXPECT_EQ(g.window.x0, f.window.x0);
    EXPECT_EQ(g.window.y1, f.window.y1);
    EXPECT_EQ(g.channel_width, f.channel_width);
    EXPECT_EQ(g.grain_diameter, f.grain_diameter);
    EXPECT_EQ(g.n_channel, f.n_channel);
    EXPECT_EQ(g.outflow_rate, f.outflow_rate);
    EXPECT_EQ(g.window_contacts, f.window_contacts);

    // The header is extended XYZ.
    const std::string text = slurp(path);
    EXPECT_EQ(text.substr(0, text.find('\n')), std::to_string(f.x.size()));
    EXPECT_NE(text.find("Properties=id:I:1:pos:R:2:radius:R:1:velo:R:2:contacts:I:1:mean_sin2:R:1"),
              std::string::npos);
    EXPECT_NE(text.find("Lattice=\""), std::string::npos);
}

TEST(Dump, RenderFromDumpDrawsContactLines) {
    const auto dir = test::temp_dir("dump_render");
    const Frame f = test::sample_frame();
    write_dump((dir / "f.xyz").string(), f);
    const Frame g = read_dump((dir / "f.xyz").string());
    Renderer r(160, 120);
    RenderOptions o;
    o.mode = ColourMode::chain;
    const ImageDiff d = compare(r.render(g, o), r.render(f, o), 0);
    EXPECT_EQ(d.max_channel_diff, 0);
    Frame no_lines = f;
    no_lines.contact_pairs.clear();
    EXPECT_GT(compare(r.render(g, o), r.render(no_lines, o), 0).fraction_over, 0.001);
}

TEST(Dump, FindContactPairsMatchesBruteForce) {
    Frame f;
    // A random-ish loose packing: a jittered lattice with varied radii.
    for (int i = 0; i < 30; ++i)
        for (int j = 0; j < 20; ++j)
            test::add_grain(f, i * 1.0 + 0.13 * ((i * 7 + j * 3) % 5),
                            j * 1.0 + 0.11 * ((i * 5 + j * 11) % 7), 0.45 + 0.03 * ((i + j) % 4));
    test::fill_contacts(f);  // brute force, i < j, sorted
    ASSERT_GT(f.contact_pairs.size(), 50u);
    EXPECT_EQ(find_contact_pairs(f.x, f.y, f.radius), f.contact_pairs);
}

TEST(Dump, TruncatedFile) {
    const auto dir = test::temp_dir("dump_trunc");
    const Frame f = test::sample_frame();
    write_dump((dir / "f.xyz").string(), f);
    const std::string text = slurp(dir / "f.xyz");
    // Cut after the 5th grain line (line 7): line 8 is missing.
    std::size_t pos = 0;
    for (int k = 0; k < 7; ++k) pos = text.find('\n', pos) + 1;
    spit(dir / "cut.xyz", text.substr(0, pos));
    expect_dump_error(dir / "cut.xyz", 8);
    // Cut in the middle of a line (line 6 keeps only a few columns).
    spit(dir / "cut2.xyz", text.substr(0, pos - 30));
    expect_dump_error(dir / "cut2.xyz", 7);
    // Only the count.
    spit(dir / "cut3.xyz", "19\n");
    expect_dump_error(dir / "cut3.xyz", 2);
    spit(dir / "empty.xyz", "");
    expect_dump_error(dir / "empty.xyz", 1);
}

TEST(Dump, GarbageFile) {
    const auto dir = test::temp_dir("dump_garbage");
    spit(dir / "g1.xyz", "hello world\nfoo\n");
    expect_dump_error(dir / "g1.xyz", 1);
    const Frame f = test::sample_frame();
    write_dump((dir / "f.xyz").string(), f);
    std::string text = slurp(dir / "f.xyz");
    // A bad number on grain line 3 (file line 5).
    std::size_t pos = 0;
    for (int k = 0; k < 4; ++k) pos = text.find('\n', pos) + 1;
    std::string bad = text;
    bad.replace(bad.find(' ', pos) + 1, 1, "x");
    spit(dir / "g2.xyz", bad);
    expect_dump_error(dir / "g2.xyz", 5);
    // Extra content after the last grain.
    spit(dir / "g3.xyz", text + "1 2 3\n");
    expect_dump_error(dir / "g3.xyz", static_cast<int>(f.x.size()) + 3);
    // No Properties key.
    spit(dir / "g4.xyz", "1\nTime=0\n0 0 0 1 0 0 0 0\n");
    expect_dump_error(dir / "g4.xyz", 2);
    // Missing file.
    EXPECT_THROW(read_dump((dir / "nope.xyz").string()), std::runtime_error);
}

}  // namespace
}  // namespace granflow::render
