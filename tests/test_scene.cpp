// Scene validation: each kind of bad input gives one SceneError naming place, key, value and what
// is allowed; good input resolves to the expected SI values.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "physics/world.hpp"
#include "scene/reader.hpp"

using namespace granflow;

namespace {

// The error message of parsing text (plus overrides), or "" when it parses.
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
        auto s = scene::parse_scene(text, "bad.toml", sets);
        physics::configure(s);
    } catch (const scene::SceneError& e) {
        return e.what();
    }
    return "";
}

void expect_has(const std::string& msg, std::initializer_list<const char*> parts) {
    EXPECT_FALSE(msg.empty()) << "expected an error";
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "missing '" << p << "' in: " << msg;
}

}  // namespace

TEST(Scene, PaperValuesInReducedUnits) {
    auto s = test::paper_scene();
    const double d = 0.002, m = 1e-6, g = 4.9, tau = std::sqrt(d / g);
    // MODEL.md's table: dt = 5e-5 tau = 1.0102e-6 s, W = 24 d, D = 9.5 d.
    EXPECT_NEAR(s.dt, 1.0102e-6, 1e-10);
    EXPECT_DOUBLE_EQ(s.channel.width, 24 * d);
    EXPECT_DOUBLE_EQ(s.channel.opening, 9.5 * d);
    // Hertz (reading B) stiffness: k = 1e5 m g / d^(3/2); damping gamma_n = 80 m sqrt(g/d) / d^(1/2).
    EXPECT_NEAR(s.contact.k_n, 1e5 * m * g / std::pow(d, 1.5), 1e-9 * s.contact.k_n);
    EXPECT_NEAR(s.contact.gamma_n, 80 * m / tau / std::sqrt(d), 1e-9 * s.contact.gamma_n);
    EXPECT_NEAR(s.contact.gamma_s, 40 * m / tau, 1e-12);
    EXPECT_EQ(s.contact.normal, scene::NormalLaw::hertz);
}

TEST(Scene, SetOverridesAndIsValidated) {
    auto s = test::paper_scene({"channel.width=0.05", "contact.normal=linear", "inflow.rate=100"});
    EXPECT_DOUBLE_EQ(s.channel.width, 0.05);
    EXPECT_EQ(s.contact.normal, scene::NormalLaw::linear);
    EXPECT_DOUBLE_EQ(s.inflow.rate, 100);
    expect_has(error_of(test::paper_text(), {"channel.width=-1"}),
               {"--set channel.width=-1", "channel.width", "-1", "must be > 0"});
    expect_has(error_of(test::paper_text(), {"channel.widht=1"}), {"channel.widht", "unknown key", "width"});
    expect_has(error_of(test::paper_text(), {"nonsense"}), {"--set nonsense", "key=value"});
}

TEST(Scene, UnknownKeyNamesLineAndAllowedKeys) {
    auto msg = error_of(test::paper_text() + "[contact]\nmu = 0.4\nmuu = 0.5\n");
    expect_has(msg, {"bad.toml:10", "contact.muu", "0.5", "unknown key", "gamma_n"});
    expect_has(error_of(test::paper_text() + "[chanel]\nwidth = 1\n"), {"chanel", "unknown section", "channel"});
}

TEST(Scene, WrongType) {
    expect_has(error_of(test::paper_text() + "[contact]\nmu = \"high\"\n"),
               {"bad.toml:9", "contact.mu", "high", "expected a number"});
    expect_has(error_of(test::paper_text() + "[contact]\nnormal = 3\n"), {"contact.normal", "expected a string"});
    expect_has(error_of(test::paper_text() + "[contact]\nnormal = \"hooke\"\n"),
               {"contact.normal", "hooke", "\"hertz\" \"hertz_literal\" \"linear\""});
    expect_has(error_of(test::paper_text() + "[inflow]\nmax_attempts = 2.5\n"), {"inflow.max_attempts", "integer"});
    expect_has(error_of(test::paper_text() + "[contact]\nmu = { reduced = 1 }\n"), {"contact.mu", "expected a number"});
}

TEST(Scene, MissingRequired) {
    expect_has(error_of("[channel]\nwidth = 0.048\nlength = 0.3\n[time]\ndt = 1e-6\nuntil = 1\n"),
               {"missing required key 'channel.opening'"});
    expect_has(error_of("[channel]\nwidth = 0.048\nlength = 0.3\nopening = 0.01\n[time]\nuntil = 1\n"),
               {"missing required key 'time.dt'"});
}

TEST(Scene, OutOfRange) {
    expect_has(error_of(test::paper_text(), {"channel.width=-0.048"}), {"channel.width", "-0.048", "must be > 0"});
    expect_has(error_of(test::paper_text(), {"channel.opening=0.048"}),
               {"channel.opening", "0.048", "must be in [0, channel.width)"});
    expect_has(error_of(test::paper_text(), {"channel.opening=0.06"}), {"channel.opening", "must be in [0"});
    expect_has(error_of(test::paper_text(), {"grains.polydispersity=0.7"}), {"grains.polydispersity", "[0, 0.5)"});
    expect_has(error_of(test::paper_text(), {"contact.mu=nan"}), {"contact.mu", "finite"});
    expect_has(error_of(test::paper_text(), {"wall.gamma=1", "wall.restitution=0.5"}), {"either wall.gamma or wall.restitution"});
}

TEST(Scene, DtTooLargeForTheContactLaw) {
    // The paper's collision lasts about 0.0137 tau at the largest impact speed (MODEL.md numbers,
    // analytic Hertz time): dt = 0.01 tau leaves about one step per collision.
    auto msg = error_of(test::paper_text("dt = { reduced = 0.01 }\nuntil = 1\n"));
    expect_has(msg, {"bad.toml:6", "time.dt", "too large for the contact law", "steps"});
    // The paper's step passes.
    EXPECT_EQ(error_of(test::paper_text()), "");
}

TEST(Scene, InflowFasterThanTheTopCanTake) {
    auto msg = error_of(test::paper_text() + "[inflow]\nrate = 200000\nspeed = 0.4\n");
    expect_has(msg, {"inflow.rate", "200000", "faster than the top can take"});
    EXPECT_EQ(error_of(test::paper_text() + "[inflow]\nrate = 2000\nspeed = 0.4\n"), "");
}

TEST(Scene, MalformedTomlAndMissingFile) {
    expect_has(error_of("[channel\nwidth = 1\n"), {"bad.toml:1", "malformed TOML"});
    try {
        scene::load_scene("/nonexistent/scene.toml");
        FAIL() << "expected an error";
    } catch (const scene::SceneError& e) {
        expect_has(e.what(), {"/nonexistent/scene.toml", "cannot read"});
    }
}

TEST(Scene, WallRestitutionSolvedAtLoad) {
    auto s = test::paper_scene();
    auto c = physics::configure(s);
    // MODEL.md: a linear wall spring with the grain's full mass needs gamma_wall of about 37
    // reduced units (m / tau) for e = 0.83; the no-attraction clip of our law raises it slightly.
    const double reduced = c.laws.wall_gamma / (s.grains.mass / std::sqrt(s.grains.diameter / s.gravity));
    EXPECT_GT(reduced, 35);
    EXPECT_LT(reduced, 42);
}
