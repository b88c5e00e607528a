// The mark of Frame::marked (the arch grains of a clog): in every colour mode a marked grain shows
// the cyan ring inside its rim, its centre keeps the mode's fill, and an unmarked grain is drawn
// exactly as without marks. Positions are projected by the test's own camera rule (camera.hpp),
// not by the renderer's code. Also mark_ids (ids to indices) and the range check.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "render/renderer.hpp"
#include "test_util.hpp"

namespace granflow::render {
namespace {

// The camera rule of camera.hpp for a domain without camera region: the domain grown by 5% of
// its larger side, scaled to fit, centred.
struct Projection {
    double x0, y1, s;
    Projection(const Rect& d, int w, int h) {
        const double m = 0.05 * std::max(d.x1 - d.x0, d.y1 - d.y0);
        s = std::min(w / (d.x1 - d.x0 + 2 * m), h / (d.y1 - d.y0 + 2 * m));
        x0 = 0.5 * (d.x0 + d.x1) - 0.5 * w / s;
        y1 = 0.5 * (d.y0 + d.y1) + 0.5 * h / s;
    }
    // The pixel holding the point dx, dy pixels from the world point (x, y).
    std::pair<int, int> pixel(double x, double y, double dx = 0, double dy = 0) const {
        return {static_cast<int>(std::floor((x - x0) * s + dx)),
                static_cast<int>(std::floor((y1 - y) * s + dy))};
    }
};

// The mark's core colour, with room for anti-aliasing: no colour mode draws a grain or line this
// saturated a cyan (the nearest, the contact palette's sky blue 86,180,233, fails r < 40).
bool is_mark_cyan(Rgb c) {
    return c.r < 40 && c.g > 200 && c.b > 220;
}

std::string str(Rgb c) {
    return std::to_string(c.r) + "," + std::to_string(c.g) + "," + std::to_string(c.b);
}

// Four grains of radius 2.5 mm (about 22 px at 400x300): a touching pair (0, 1) and two free
// ones (2, 3), each with an id 100 + index.
Frame four_grains() {
    Frame f;
    f.domain = {0.0, 0.0, 0.040, 0.030};
    const double r = 0.0025;
    test::add_grain(f, 0.010, 0.012, r, 0.0, -0.1);
    test::add_grain(f, 0.010 + 1.96 * r, 0.012, r, 0.0, -0.2);
    test::add_grain(f, 0.010, 0.024, r, 0.1, 0.0);
    test::add_grain(f, 0.028, 0.024, r, 0.0, 0.0);
    test::fill_contacts(f);
    for (std::uint64_t k = 0; k < 4; ++k) f.id.push_back(100 + k);
    f.has_forces = true;  // no contact forces: the force mode draws its grains only
    return f;
}

TEST(RenderMark, MarkedGrainShowsTheRingInEveryModeAndOthersDoNot) {
    static Renderer renderer(400, 300);
    const Frame plain = four_grains();
    Frame marked = plain;
    marked.marked = {0, 2};  // one in contact, one free
    const Projection cam(plain.domain, 400, 300);
    // The ring lies inside the rim, over the outer half of the radius or so (renderer.hpp): at
    // 0.775 r from the centre (17 px, the middle of the cyan band at this size) it is cyan, at
    // the centre it is not there at all.
    const double r_px = 0.0025 * cam.s;
    ASSERT_GT(r_px, 20.0);  // large enough for the band to be several pixels wide
    const double at = 0.775 * r_px;
    const double dirs[4][2] = {{at, 0}, {-at, 0}, {0, at}, {0, -at}};
    for (ColourMode mode : {ColourMode::contact, ColourMode::contacts, ColourMode::chain,
                            ColourMode::speed, ColourMode::none, ColourMode::force}) {
        SCOPED_TRACE(to_string(mode));
        RenderOptions o;
        o.mode = mode;
        o.width = 400;
        o.height = 300;
        o.show_legend = false;
        o.show_window = false;
        const Image a = renderer.render(plain, o);
        const Image b = renderer.render(marked, o);
        for (std::size_t i = 0; i < 4; ++i) {
            const bool is_marked = i == 0 || i == 2;
            for (const auto& d : dirs) {
                const auto [px, py] = cam.pixel(plain.x[i], plain.y[i], d[0], d[1]);
                EXPECT_EQ(is_mark_cyan(b.at(px, py)), is_marked)
                    << "grain " << i << " at " << px << "," << py << ": " << str(b.at(px, py));
                EXPECT_FALSE(is_mark_cyan(a.at(px, py))) << "grain " << i << " unmarked";
            }
            // The centre keeps the mode's fill.
            const auto [cx, cy] = cam.pixel(plain.x[i], plain.y[i]);
            EXPECT_EQ(b.at(cx, cy), a.at(cx, cy)) << "grain " << i;
        }
        // An unmarked grain's whole square is drawn as without marks (grain 3, far from the
        // others; grain 1's square is crossed by grain 0's ring, which is drawn over it).
        const auto [x0, y0] = cam.pixel(plain.x[3], plain.y[3], -r_px - 2, -r_px - 2);
        const auto [x1, y1] = cam.pixel(plain.x[3], plain.y[3], r_px + 2, r_px + 2);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) ASSERT_EQ(b.at(x, y), a.at(x, y)) << x << "," << y;
    }
}

TEST(RenderMark, NothingMarkedDrawsTheSamePicture) {
    static Renderer renderer(320, 240);
    Frame f = test::sample_frame();
    RenderOptions o;
    o.mode = ColourMode::chain;
    const Image a = renderer.render(f, o);
    f.marked = {3};
    const Image marked = renderer.render(f, o);
    f.marked.clear();
    const Image b = renderer.render(f, o);
    EXPECT_EQ(a.pixels, b.pixels);
    EXPECT_NE(a.pixels, marked.pixels);
}

TEST(RenderMark, MarkIdsFindsTheGrainsById) {
    Frame f = four_grains();
    EXPECT_EQ(mark_ids(f, {103, 100, 999, 100}), 1u);  // 999 is not in the frame
    EXPECT_EQ(f.marked, (std::vector<std::int32_t>{0, 3}));
    EXPECT_EQ(mark_ids(f, {}), 0u);
    EXPECT_TRUE(f.marked.empty());
    f.id.clear();  // a frame without ids marks nothing
    EXPECT_EQ(mark_ids(f, {100, 101}), 2u);
    EXPECT_TRUE(f.marked.empty());
}

TEST(RenderMark, OutOfRangeIndexThrows) {
    static Renderer renderer(64, 48);
    Frame f = four_grains();
    f.marked = {4};
    RenderOptions o;
    EXPECT_THROW(renderer.render(f, o), std::invalid_argument);
    f.marked = {-1};
    EXPECT_THROW(renderer.render(f, o), std::invalid_argument);
}

}  // namespace
}  // namespace granflow::render
