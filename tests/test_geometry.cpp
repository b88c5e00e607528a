// Scenes beyond the channel (physics/walls.hpp, docs/SCENE.md "Geometry"): references computed
// here independently of the engine (Coulomb on an incline with rolling, the nearest point of a
// segment, the hopper's walls as lines), and every geometry error.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "physics/config.hpp"
#include "physics/sources.hpp"
#include "physics/walls.hpp"
#include "physics/world.hpp"
#include "scene/reader.hpp"

using namespace granflow;

namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

// The paper's laws (the reader's defaults), grains of d = 2 mm, 1e-6 kg; geometry appended.
scene::Scene scene_of(const std::string& geometry, const std::string& time = "dt = { reduced = 1e-4 }\nuntil = 1.0\n") {
    return scene::parse_scene(geometry + "\n[time]\n" + time, "geometry_test.toml");
}

constexpr double kD = 0.002, kR = 0.001, kM = 1e-6;

// A bead at rest on a wall inclined at theta to the horizontal, with the wall's friction mu and
// the scene's tangential dashpot: the distance travelled along the incline in T seconds.
double slide_distance(double theta_deg, double mu, double T) {
    const double th = theta_deg * M_PI / 180, len = 0.3;
    const std::string walls =
        "[gravity]\ng = 9.8\n[contact]\ntangential = \"viscous\"\n"
        "[geometry]\nshape = \"none\"\n"
        "[sink]\nenabled = false\n[window]\nenabled = false\n"
        "[[walls]]\nname = \"incline\"\npoints = [[0, 0], [" +
        num(len * std::cos(th)) + ", " + num(-len * std::sin(th)) + "]]\nmu = " + num(mu) + "\n";
    const scene::Scene s = scene_of(walls);
    physics::World w(physics::configure(s));
    // Resting at its static overlap m g cos(theta) / k_wall (linear wall spring).
    const double delta = kM * s.gravity * std::cos(th) / s.wall.k_n;
    const double ex = std::cos(th), ey = -std::sin(th), nx = std::sin(th), ny = std::cos(th);
    const double u = 0.05, h = kR - delta;
    const double x0 = u * ex + h * nx, y0 = u * ey + h * ny;
    w.grains.add(0, x0, y0, 0, 0, kR, kM, 0.4 * kM * kR * kR, 0);
    w.compute_forces();
    w.advance(static_cast<std::uint64_t>(std::llround(T / s.dt)), {});
    return (w.grains.x[0] - x0) * ex + (w.grains.y[0] - y0) * ey;
}

}  // namespace

// Coulomb with rolling (Goldstein; any mechanics text: a round body of moment of inertia
// I = k m r^2 on an incline rolls without slipping while tan(theta) <= mu (1 + 1/k), with
// acceleration g sin(theta) / (1 + k); beyond that it slides with g (sin(theta) - mu cos(theta))).
// For a bead k = 2/5, so at 30 degrees (tan = 0.577) mu = 0.4 rolls (limit 1.4) and mu = 0.1
// slides (limit 0.35); mu = 0 is frictionless, g sin(theta). The tangential law is the viscous one
// (given: shape "none" defaults to the spring), viscous below the cap (no spring), so "sticking"
// holds the contact point to the slip speed F_t / gamma_s = 0.0036 sqrt(g d) here; over 0.1 s that
// and the start from rest (the slip settles in about m / gamma_s = tau / 40) change the distance by
// less than 1%: tolerance 1.5%.
TEST(Geometry, BeadOnInclinedWallRollsOrSlidesAsCoulombPredicts) {
    const double g = 9.8, th = 30 * M_PI / 180, T = 0.1;
    const double roll = g * std::sin(th) / 1.4;
    const double slide = g * (std::sin(th) - 0.1 * std::cos(th));
    const double free = g * std::sin(th);
    EXPECT_NEAR(slide_distance(30, 0.4, T), roll * T * T / 2, 0.015 * roll * T * T / 2);
    EXPECT_NEAR(slide_distance(30, 0.1, T), slide * T * T / 2, 0.015 * slide * T * T / 2);
    EXPECT_NEAR(slide_distance(30, 0.0, T), free * T * T / 2, 0.015 * free * T * T / 2);
}

// The force of a wall on a grain touching a segment's end or a polyline's corner from outside
// points from that point to the centre, with the linear wall law's magnitude k (r - dist) at rest
// (no damping); a disk obstacle's from its centre, k (r + R - dist). The nearest points are
// computed here by hand.
TEST(Geometry, ForceAtSegmentEndCornerAndDiskPointsFromTheNearestPoint) {
    const std::string text =
        "[gravity]\ng = 9.8\n[geometry]\nshape = \"none\"\n[sink]\nenabled = false\n"
        "[window]\nenabled = false\n"
        "[[walls]]\nname = \"bar\"\npoints = [[0, 0], [0.01, 0]]\n"
        "[[walls]]\nname = \"box\"\npoints = [[0.03, 0], [0.05, 0], [0.05, 0.02], [0.03, 0.02]]\n"
        "closed = true\n"
        "[[obstacles]]\nname = \"disk\"\ndisk = { x = 0.08, y = 0.05, diameter = 0.004 }\n";
    const scene::Scene s = scene_of(text);
    physics::Config c = physics::configure(s);
    c.gravity = 0;
    struct Case {
        double px, py, cx, cy, reach;  // the touched point and the centre, reach r + R
    };
    // Beyond the bar's end at (0.01, 0); beyond the box's corner (0.05, 0.02); beside the disk.
    const double a = 0.0006, b = 0.0005;
    const Case cases[] = {{0.01, 0, 0.01 + a, -b, kR},
                          {0.05, 0.02, 0.05 + b, 0.02 + a, kR},
                          {0.08, 0.05, 0.08 - 0.0025, 0.05 + 0.0004, kR + 0.002}};
    for (const Case& k : cases) {
        physics::World w(c);
        w.grains.add(0, k.cx, k.cy, 0, 0, kR, kM, 0.4 * kM * kR * kR, 0);
        w.compute_forces();
        const double dx = k.cx - k.px, dy = k.cy - k.py, dist = std::hypot(dx, dy);
        const double f = s.wall.k_n * (k.reach - dist);
        // Rounding only: the forces are sums of a few products of these numbers.
        EXPECT_NEAR(w.grains.fx[0], f * dx / dist, 1e-9 * f) << k.px << " " << k.py;
        EXPECT_NEAR(w.grains.fy[0], f * dy / dist, 1e-9 * f) << k.px << " " << k.py;
    }
}

// Every grain of a hopper fill lies inside the walls: its disk on the inner side of both inclines
// and of the vertical walls, and above the opening's line, checked against the hopper's walls
// written here as lines (not the engine's segments).
TEST(Geometry, HopperFillLeavesNoGrainOutsideTheWalls) {
    for (const char* kind : {"lattice", "random"}) {
        const double W = 30 * kD, D = 6 * kD, V = 10 * kD, th = 55 * M_PI / 180;
        const scene::Scene s = scene_of(
            std::string("[grains]\npolydispersity = 0.2\n[geometry]\nshape = \"hopper\"\nwidth = ") + num(W) +
            "\nopening = " + num(D) + "\nangle = 55\nvertical = " + num(V) +
            "\ngate = 0.5\n[window]\nenabled = false\n[fill]\nkind = \"" + kind +
            "\"\nheight = " + num(0.9 * ((W - D) / 2 * std::tan(th) + V)) + "\n");
        physics::World w(physics::configure(s));
        physics::Sources src(s, w);
        const physics::Grains& g = w.grains;
        ASSERT_GT(g.size(), 200u) << kind;
        const double a = (W - D) / 2, n1 = std::sin(th), n2 = std::cos(th);
        for (std::size_t i = 0; i < g.size(); ++i) {
            const double x = g.x[i], y = g.y[i], r = g.r[i], eps = 1e-12;
            // Left incline through (a, 0) with inward normal (sin, cos); right one mirrored.
            EXPECT_GE((x - a) * n1 + y * n2, r - eps) << kind << " grain " << i;
            EXPECT_GE((W - a - x) * n1 + y * n2, r - eps) << kind << " grain " << i;
            EXPECT_GE(x, r - eps);
            EXPECT_LE(x, W - r + eps);
            EXPECT_GE(y, r - eps);  // above the gate over the opening
        }
    }
}

// A closed gate lets nothing out; once removed (at the first step at or after its time) grains
// leave, none before that time; the walls the World reports (and the renderer draws) lose it.
TEST(Geometry, ClosedGateHoldsAndItsRemovalLetsGrainsOut) {
    const scene::Scene s = scene_of(
        "[geometry]\nshape = \"silo\"\nwidth = { reduced = 12 }\nheight = { reduced = 20 }\n"
        "opening = { reduced = 5 }\ngate = 0.1\n[window]\nenabled = false\n"
        "[fill]\nkind = \"lattice\"\ncount = 60\n",
        "dt = { reduced = 1e-4 }\nuntil = 0.4\n");
    physics::World w(physics::configure(s));
    physics::Sources src(s, w);
    ASSERT_EQ(w.walls().size(), 5u);  // left, right, floor_left, floor_right, gate
    w.compute_forces();
    const auto steps = static_cast<std::uint64_t>(std::llround(s.until / s.dt));
    bool removed_in_time = false;
    w.advance(steps, [&] {
        src.after_step(w);
        if (w.time < 0.1) EXPECT_EQ(w.walls().size(), 5u);
        else if (w.walls().size() == 4u && w.time - s.dt < 0.1) removed_in_time = true;
        return true;
    });
    EXPECT_TRUE(removed_in_time);
    EXPECT_EQ(w.walls().size(), 4u);
    ASSERT_GT(src.exits().size(), 5u);
    for (const auto& e : src.exits()) EXPECT_GT(e.t_exit, 0.1);
}

// A grain whose centre reaches the far side of a wall is stopped by the step guard, with the
// wall's name: here moved by hand across a hopper incline by less than skin / 2, so the list
// (which recorded its side) stays valid.
TEST(Geometry, GrainCrossingAWallIsCaughtByTheStepGuard) {
    const scene::Scene s = scene_of(
        "[gravity]\ng = 9.8\n[geometry]\nshape = \"hopper\"\nwidth = 0.06\nopening = 0.012\n"
        "angle = 45\nvertical = 0.02\n[window]\nenabled = false\n",
        "dt = 1e-6\nuntil = 0.01\n");
    physics::World w(physics::configure(s));
    // 0.02 d inside the left incline (x + y = 0.024 through (0.024, 0)), at mid-height.
    const double nrm = std::sqrt(0.5), off = 0.02 * kD;
    const double mx = 0.012, my = 0.012;
    w.grains.add(0, mx + off * nrm, my + off * nrm, 0, 0, kR, kM, 0.4 * kM * kR * kR, 0);
    w.compute_forces();
    w.grains.x[0] = mx - off * nrm;  // now 0.02 d behind it: moved 0.04 d < skin / 2 = 0.05 d
    w.grains.y[0] = my - off * nrm;
    try {
        w.step();
        FAIL() << "no error";
    } catch (const physics::PhysicsError& e) {
        EXPECT_NE(std::string(e.what()).find("crossed the wall \"incline_left\""), std::string::npos)
            << e.what();
    }
}

// The same bits on one and two threads in a general geometry (capsules, gate removal, crossing
// guard, the team's split), with a system above the team's 1000 grains.
TEST(Geometry, HopperStepsGiveTheSameBitsOnOneAndTwoThreads) {
    const scene::Scene s = scene_of(
        "[grains]\npolydispersity = 0.1\n[geometry]\nshape = \"hopper\"\nwidth = { reduced = 40 }\n"
        "opening = { reduced = 7 }\nangle = 60\nvertical = { reduced = 20 }\ngate = 0.0004\n"
        "[[obstacles]]\ndisk = { x = { reduced = 20 }, y = { reduced = 10 }, diameter = { reduced = 4 } }\n"
        "[window]\nenabled = false\n[fill]\nkind = \"lattice\"\nheight = { reduced = 46 }\n",
        "dt = { reduced = 1e-4 }\nuntil = 0.01\n");
    std::vector<double> x[2];
    for (int t = 1; t <= 2; ++t) {
        physics::Config c = physics::configure(s);
        c.threads = t;
        physics::World w(c);
        physics::Sources src(s, w);
        ASSERT_GT(w.grains.size(), 1000u);
        w.compute_forces();
        w.advance(400, [&] {
            src.after_step(w);
            return true;
        });
        EXPECT_EQ(w.walls().size(), 4u + 1u);  // the gate is gone, the disk stays
        x[t - 1].assign(w.grains.x.begin(), w.grains.x.end());
    }
    EXPECT_EQ(x[0], x[1]);
}

namespace {
// The error a scene gives when loaded and configured (SceneError's message), or "" if none.
std::string error_of(const std::string& geometry, const std::string& time = "dt = { reduced = 1e-4 }\nuntil = 1.0\n") {
    try {
        const scene::Scene s = scene_of(geometry, time);
        physics::configure(s);
    } catch (const scene::SceneError& e) {
        return e.what();
    }
    return "";
}
const std::string kSilo =
    "[geometry]\nshape = \"silo\"\nwidth = { reduced = 20 }\nheight = { reduced = 30 }\n"
    "opening = { reduced = 6 }\n";
}  // namespace

TEST(Geometry, EveryGeometryErrorNamesItsKey) {
    // The valid base scene gives none.
    EXPECT_EQ(error_of(kSilo), "");
    // A segment of zero length.
    EXPECT_NE(error_of(kSilo + "[[walls]]\nname = \"baffle\"\npoints = [[0.01, 0.03], [0.01, 0.03], [0.02, 0.03]]\n")
                  .find("walls[0].points = (0.01, 0.03): segment 0 of \"baffle\" has zero length"),
              std::string::npos);
    // Walls that leave no opening for the sink.
    const std::string closed = "[geometry]\nshape = \"none\"\n[window]\nenabled = false\n"
                               "[[walls]]\npoints = [[0, 0.05], [0, 0], [0.04, 0], [0.04, 0.05]]\n";
    EXPECT_NE(error_of(closed).find("walls = (the listed walls): the walls leave no opening"),
              std::string::npos)
        << error_of(closed);
    EXPECT_EQ(error_of(closed + "[sink]\nenabled = false\n"), "");
    // An obstacle overlapping a wall.
    EXPECT_NE(error_of(kSilo + "[[obstacles]]\nname = \"disk\"\ndisk = { x = 0.001, y = 0.02, diameter = 0.004 }\n")
                  .find("obstacles[0] = \"disk\": overlaps the wall \"left\""),
              std::string::npos);
    // An obstacle overlapping the fill (a fill file's grain inside it) is the fill's error,
    // checked when the fill is placed (test below); a hopper angle outside (0, 90).
    for (const char* angle : {"0", "90", "-10", "120"})
        EXPECT_NE(error_of("[geometry]\nshape = \"hopper\"\nwidth = 0.04\nopening = 0.01\nangle = " +
                           std::string(angle) + "\n")
                      .find("geometry.angle = " + std::string(angle) +
                            ": must be in (0, 90) degrees"),
                  std::string::npos)
            << angle;
    // A gate time after time.until, for the shape's gate and a listed wall's.
    EXPECT_NE(error_of(kSilo + "gate = 2\n").find("geometry.gate = 2: must be at most time.until = 1 s"),
              std::string::npos);
    EXPECT_NE(error_of(kSilo + "[[walls]]\npoints = [[0.01, 0.03], [0.02, 0.03]]\nremove_at = 1.5\n")
                  .find("walls[0].remove_at = 1.5: must be at most time.until"),
              std::string::npos);
    // A window or an inflow band outside the walls (a window 9.5 d wide on the floor sits on a
    // hopper's inclines; a hopper without a vertical part has no room for the band). The default
    // window lies on the opening, as wide as it.
    const std::string hopper = "[geometry]\nshape = \"hopper\"\nwidth = { reduced = 30 }\n"
                               "opening = { reduced = 4 }\nangle = 60\n";
    EXPECT_EQ(error_of(hopper), "");
    EXPECT_NE(error_of(hopper + "[window]\nwidth = { reduced = 9.5 }\n")
                  .find("window.y_bottom = 0: the observation window"),
              std::string::npos)
        << error_of(hopper + "[window]\nwidth = { reduced = 9.5 }\n");
    EXPECT_NE(error_of(hopper + "[window]\nenabled = false\n[inflow]\nrate = 100\n")
                  .find("inflow.band = 0.008: the inflow band"),
              std::string::npos)
        << error_of(hopper + "[window]\nenabled = false\n[inflow]\nrate = 100\n");
    // Keys of another shape are refused, and so are the channel's with a shape.
    EXPECT_NE(error_of(kSilo + "angle = 30\n").find("geometry.angle = 30: has no effect with geometry.shape = \"silo\""),
              std::string::npos);
    EXPECT_NE(error_of(kSilo + "[channel]\nwidth = 0.5\n").find("channel.width = 0.5: has no effect"),
              std::string::npos);
}

// A fill file whose grain lies inside an obstacle is refused when the fill is placed.
TEST(Geometry, FillFileGrainOverlappingAnObstacleIsRefused) {
    const std::string path = ::testing::TempDir() + "geometry_fill_state.csv";
    {
        std::ofstream out(path);
        out << physics::kStateHeader << "\n0,0.02,0.02,0,0,0,0.001,1e-06\n";
    }
    const scene::Scene s = scene_of(kSilo + "[[obstacles]]\nname = \"disk\"\ndisk = { x = 0.02, y = 0.0225, diameter = 0.004 }\n"
                                    "[fill]\nkind = \"file\"\nfile = \"" + path + "\"\n");
    physics::World w(physics::configure(s));
    try {
        physics::Sources src(s, w);
        FAIL() << "no error";
    } catch (const scene::SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("overlaps the obstacle \"disk\" by 0.0005 m"),
                  std::string::npos)
            << e.what();
    }
}

// A wall's own restitution: a bead hitting it head-on at the target speed leaves with that
// restitution (the dashpot solved at load by RK4, solve_wall_gamma; the engine integrates with
// velocity Verlet at 85 steps per collision, whose restitution error grows as (dt/t_c)^2,
// docs/ACCURACY.md: well below the 1% allowed), while the other wall keeps the scene's 0.83.
// The shape's walls take geometry.mu.
TEST(Geometry, EachWallHasItsOwnRestitutionAndFriction) {
    const std::string text =
        "[gravity]\ng = 9.8\n[geometry]\nshape = \"none\"\n[sink]\nenabled = false\n"
        "[window]\nenabled = false\n"
        "[[walls]]\nname = \"soft\"\npoints = [[0, -0.01], [0, 0.01]]\nrestitution = 0.5\n"
        "restitution_speed = 0.8\nmu = 0\n"
        "[[walls]]\nname = \"plain\"\npoints = [[0.05, 0.01], [0.05, -0.01]]\nmu = 0\n";
    const scene::Scene s = scene_of(text);
    physics::Config c = physics::configure(s);
    c.gravity = 0;
    for (const auto& [x0, v0, e] : {std::array<double, 3>{0.01, -0.8, 0.5},
                                    std::array<double, 3>{0.04, 1.0, 0.83}}) {
        physics::World w(c);
        w.grains.add(0, x0, 0, v0, 0, kR, kM, 0.4 * kM * kR * kR, 0);
        w.compute_forces();
        w.advance(static_cast<std::uint64_t>(std::llround(0.02 / s.dt)), {});
        EXPECT_NEAR(-w.grains.vx[0] / v0, e, 0.01 * e) << x0;
    }
    const scene::Scene silo = scene_of(kSilo + "gate = 0.5\nmu = 0.1\n");
    const physics::Config cs = physics::configure(silo);
    ASSERT_EQ(cs.wall_props.size(), 5u);
    for (const physics::WallProps& p : cs.wall_props) EXPECT_EQ(p.mu, 0.1) << p.name;
}

// channel.floor_thickness: the floor a slab from y = 0 down to -t, its opening a slot with
// vertical sides. Two grains start inside the slot, moving towards its sides: every contact with
// a slot side is on the side itself, within the slab (y in [-t, 0]), and the sink lies sink.depth
// below the slab, where both grains leave.
TEST(Geometry, FloorSlabSlotSidesAreTouchedOnlyWithinTheSlab) {
    const double t = 4 * kD;
    const scene::Scene s = scene_of(
        "[channel]\nwidth = { reduced = 24 }\nlength = { reduced = 20 }\nopening = { reduced = 9.5 }\n"
        "floor_thickness = { reduced = 4 }\n");
    ASSERT_FALSE(s.geometry.plain());
    physics::World w(physics::configure(s));
    const physics::Config& c = w.config();
    EXPECT_NEAR(c.sink_y, -t - s.sink.depth, 1e-15);
    int left = -1, right = -1;
    for (std::size_t k = 0; k < c.walls.size(); ++k) {
        if (c.wall_props[k].name == "slot_left") left = static_cast<int>(k);
        if (c.wall_props[k].name == "slot_right") right = static_cast<int>(k);
    }
    ASSERT_GE(left, 0);
    ASSERT_GE(right, 0);
    const double a = (s.channel.width - s.channel.opening) / 2, b = a + s.channel.opening;
    w.grains.add(0, a + 1.5 * kD, -0.3 * kD, -0.3, 0, kR, kM, 0.4 * kM * kR * kR, 0);
    w.grains.add(1, b - 1.5 * kD, -0.3 * kD, 0.3, 0, kR, kM, 0.4 * kM * kR * kR, 0);
    physics::Sources src(s, w);
    w.compute_forces();
    int touched_left = 0, touched_right = 0;
    w.advance(static_cast<std::uint64_t>(std::llround(0.5 / s.dt)), [&] {
        for (const physics::ContactForce& f : w.contact_forces()) {
            if (f.wall != left && f.wall != right) continue;
            (f.wall == left ? touched_left : touched_right)++;
            EXPECT_NEAR(f.x, f.wall == left ? a : b, 1e-12);  // on the side, not its extension
            EXPECT_GE(f.y, -t);
            EXPECT_LE(f.y, 0.0);
        }
        for (std::size_t i = 0; i < w.grains.size(); ++i) {
            if (w.grains.y[i] < -t) continue;  // below the slab: no wall
            EXPECT_GT(w.grains.x[i], a);  // a grain never passes a side within the slab
            EXPECT_LT(w.grains.x[i], b);
        }
        src.after_step(w);
        return w.grains.size() > 0;
    });
    EXPECT_GT(touched_left, 0);
    EXPECT_GT(touched_right, 0);
    // Both left through the sink below the slab, within the slot's x range.
    ASSERT_EQ(src.exits().size(), 2u);
    for (const physics::Exit& e : src.exits()) {
        EXPECT_GT(e.x, a - kR);
        EXPECT_LT(e.x, b + kR);
    }
}

// wall.mu on the paper's channel (its original wall loop): a bead launched sliding along a closed
// floor without spin ends up rolling at 5/7 of its speed whatever the (non-zero) Coulomb cap,
// since its angular momentum about the contact point is conserved (I = 2/5 m r^2: v_roll =
// v0 / (1 + I / (m r^2)) = 5/7 v0); with wall.mu = 0 the floor exerts no tangential force, so the
// bead slides on at v0, although the grain-grain contact.mu is 0.4. The default is contact.mu.
TEST(Geometry, WallMuIsTheChannelWallsCoulombCap) {
    const std::string channel =
        "[channel]\nwidth = { reduced = 24 }\nlength = { reduced = 20 }\nopening = 0\n";
    EXPECT_EQ(scene_of(channel + "[contact]\nmu = 0.3\n").wall.mu, 0.3);
    auto final_vx = [&](const std::string& wall_mu) {
        const scene::Scene s = scene_of(channel + "[wall]\nmu = " + wall_mu + "\n");
        EXPECT_TRUE(s.geometry.plain());
        physics::World w(physics::configure(s));
        const double delta = kM * s.gravity / s.wall.k_n;  // resting overlap on the linear wall
        w.grains.add(0, 3 * kD, kR - delta, 0.1, 0, kR, kM, 0.4 * kM * kR * kR, 0);
        w.compute_forces();
        w.advance(static_cast<std::uint64_t>(std::llround(0.1 / s.dt)), {});
        return w.grains.vx[0];
    };
    EXPECT_EQ(final_vx("0"), 0.1);
    // 1e-3 relative: the slip decays with time constant (m / 3.5) / gamma_s ~ 1.4e-4 s, gone
    // long before 0.1 s; what is left is rounding and the normal spring's small oscillation.
    EXPECT_NEAR(final_vx("0.4"), 0.1 * 5 / 7, 1e-4);
    EXPECT_NEAR(final_vx("0.1"), 0.1 * 5 / 7, 1e-4);
}

// An empty list of obstacles is none: `--set obstacles=[]` takes a scene's obstacles away (the
// obstacle study's run without its disk); a list of anything but tables is still an error.
TEST(Geometry, AnEmptyObstacleListIsNone) {
    const std::string text = kSilo + "[[obstacles]]\nname = \"disk\"\ndisk = { x = 0.02, y = 0.0225, diameter = 0.004 }\n"
                                     "[time]\ndt = { reduced = 1e-4 }\nuntil = 1.0\n";
    EXPECT_EQ(scene::parse_scene(text, "o.toml").geometry.obstacles.size(), 1u);
    EXPECT_TRUE(scene::parse_scene(text, "o.toml", {"obstacles=[]"}).geometry.obstacles.empty());
    try {
        scene::parse_scene(text, "o.toml", {"obstacles=[1]"});
        FAIL() << "no error";
    } catch (const scene::SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("expected a list of tables, [[obstacles]] (or [] for none)"), std::string::npos)
            << e.what();
    }
}
