// A scene: plain structs with every value resolved to SI. The reader (reader.hpp) fills them from
// a TOML file and `--set` overrides, validating every key; nothing downstream reads the file again.
// Keys are documented in docs/SCENE.md; each struct member below names its key.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "scene/law_table.hpp"

namespace granflow::scene {

// A bad scene: the message names the place (file:line or --set), key, value and what is allowed.
// key() and value() are that key and its value as the message writes them, when the error is
// about one key (empty otherwise: a file that cannot be read, a malformed --set); unknown() whether
// it is an unknown key or section; line() its line in the file (0: none, a --set or a default).
class SceneError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
    SceneError(const std::string& message, std::string key, std::string value = {},
               bool unknown = false, int line = 0)
        : std::runtime_error(message),
          key_(std::move(key)),
          value_(std::move(value)),
          unknown_(unknown),
          line_(line) {}
    const std::string& key() const { return key_; }
    const std::string& value() const { return value_; }
    bool unknown() const { return unknown_; }
    int line() const { return line_; }

  private:
    std::string key_, value_;
    bool unknown_ = false;
    int line_ = 0;
};

// contact.tangential: the paper's viscous law capped by Coulomb, or a Cundall-Strack spring.
enum class TangentialLaw { viscous, spring };
// contact.rolling: no rolling resistance, or the spring-dashpot-slider of LAMMPS's pair granular
// "rolling sds" (physics/laws.hpp, rolling_*).
enum class RollingLaw { none, sds };
enum class Shape { bead, disk };
enum class FillKind { none, lattice, random, file };
// How the renderer colours grains (render.color); the app maps it onto render::ColourMode, since
// the scene part must not depend on the renderer.
enum class ColourBy { contact, contacts, chain, speed, none, force };
// The unit of the force mode's colour bar (render.force_unit).
enum class ForceUnit { newton, mg };

const char* to_string(NormalLaw);
const char* to_string(TangentialLaw);
const char* to_string(RollingLaw);
const char* to_string(Shape);
const char* to_string(FillKind);
const char* to_string(ColourBy);
const char* to_string(ForceUnit);

struct Grains {
    double diameter = 0.002;  // grains.diameter, m: the reference diameter d
    double mass = 1e-6;       // grains.mass, kg: mass of a grain of diameter d
    Shape shape =
        Shape::bead;  // grains.shape: bead I=(2/5)mr^2, mass ~ d^3; disk I=(1/2)mr^2, mass ~ d^2
    double polydispersity = 0.0;  // grains.polydispersity: diameters uniform in d*(1 -+ p)
};

// Grain-grain contact (MODEL.md "Contact forces").
struct Contact {
    NormalLaw normal = NormalLaw::hertz;  // contact.normal
    double k_n = 0;      // contact.k_n: F = k_n delta^p, SI unit depends on the law
    double gamma_n = 0;  // contact.gamma_n: F = gamma_n v_n delta^q
    double gamma_s = 0;  // contact.gamma_s: tangential viscous coefficient, kg/s
    double mu = 0.4;     // contact.mu: Coulomb cap
    TangentialLaw tangential = TangentialLaw::viscous;  // contact.tangential
    double k_t_ratio = 2.0 / 7.0;  // contact.k_t_ratio: k_t / k_n of the spring (physics/laws.hpp)
    RollingLaw rolling = RollingLaw::none;  // contact.rolling
    double k_roll = 0;      // contact.k_roll, N/m: the rolling spring (LAMMPS's k_roll)
    double gamma_roll = 0;  // contact.gamma_roll, kg/s: its dashpot (LAMMPS's gamma_roll)
    double mu_roll = 0;     // contact.mu_roll: its slider's cap, mu_roll F_n (LAMMPS's mu_roll)
};

// Grain-wall contact: linear spring, linear dashpot, tangential law as between grains.
struct Wall {
    double k_n = 0;  // wall.k_n, N/m
    bool damping_from_restitution = false;
    double gamma = 0;              // wall.gamma, kg/s (given, or solved from the restitution)
    double restitution = 0;        // wall.restitution (target, when given)
    double restitution_speed = 0;  // wall.restitution_speed, m/s: impact speed of the target
    double mu = 0.4;  // wall.mu: Coulomb cap of the tangential force (default contact.mu)
};

// The channel: side walls x = 0 and x = width from y = 0 to y = length; a floor at y = 0 with a
// centred opening (opening = 0 closes it).
struct Channel {
    double width = 0;    // channel.width, m
    double length = 0;   // channel.length, m
    double opening = 0;  // channel.opening, m
};

// Walls beyond the channel (docs/SCENE.md, "Geometry"): a ready-made shape ([geometry]) that
// expands into named segments, plus walls and obstacles listed in the scene. The expansion and
// the geometric checks live in physics/walls.hpp; the reader checks each value's range.
enum class ShapeKind { channel, silo, hopper, none };
const char* to_string(ShapeKind);

// A wall's own contact law (unset members take the scene's [wall] law and contact.mu).
struct WallMaterial {
    bool has_damping = false;       // restitution or gamma given
    bool from_restitution = false;  // gamma solved from restitution at restitution_speed
    double gamma = 0;               // kg/s
    double restitution = 0;         // target grain-wall restitution
    double restitution_speed = 0;   // m/s
    bool has_mu = false;
    double mu = 0;  // Coulomb cap of the wall's tangential force
};

// One entry of [[walls]] or [[obstacles]]: a segment or polyline through `points` (closed joins
// the last point to the first), or a disk of `radius` around points[0] (obstacles only).
struct WallSpec {
    std::string key;                            // "walls[1]", "obstacles[0]": what an error names
    std::string name;                           // name (default: the key)
    std::vector<std::array<double, 2>> points;  // m
    bool closed = false;
    bool disk = false;
    double radius = 0;  // m, disks
    double remove_at =
        -1;  // remove_at, s: a gate, removed at the first step at or after it; < 0: never
    WallMaterial material;
};

struct Geometry {
    ShapeKind shape = ShapeKind::channel;       // geometry.shape
    double width = 0, height = 0, opening = 0;  // geometry.width, .height, .opening, m
    double angle = 0;     // geometry.angle, degrees to the horizontal (hopper)
    double vertical = 0;  // geometry.vertical, m: vertical walls above the hopper's inclines
    double gate = -1;     // geometry.gate, s: a gate over the opening, removed then; < 0: none
    // channel.floor_thickness, m (the channel shape only): 0 the floor is a line at y = 0; > 0 a
    // slab from y = 0 down to -floor_thickness, its opening a slot with vertical sides. Kept here
    // since it makes the channel a general geometry (plain() is false).
    double floor_thickness = 0;
    WallMaterial
        material;  // geometry.mu, .restitution (.restitution_speed) or .gamma: the shape's walls
    std::vector<WallSpec> walls;      // [[walls]]
    std::vector<WallSpec> obstacles;  // [[obstacles]]
    // Lower left corner of the walls' bounding box (0, 0 for the shapes); channel.width and
    // channel.length hold its size.
    double x0 = 0, y0 = 0;
    // Only the paper's channel: the engine's original wall path, bits and checks.
    bool plain() const {
        return shape == ShapeKind::channel && walls.empty() && obstacles.empty() &&
               floor_thickness == 0;
    }
};

// How inflow arrivals are spaced in time (inflow.arrivals): a Poisson process (exponential gaps,
// mean 1/rate), or a regular stream (every gap 1/rate). Either way positions are random in the
// band.
enum class Arrivals { poisson, regular };
const char* to_string(Arrivals);

struct Inflow {
    double rate = 0;                        // inflow.rate, grains/s (0: no inflow)
    Arrivals arrivals = Arrivals::poisson;  // inflow.arrivals
    double speed = 0;                       // inflow.speed, m/s downwards
    double speed_spread =
        0;                  // inflow.speed_spread, m/s: each arrival's downward speed uniform in
                            // [speed - spread, speed + spread]; at most speed (none starts upward)
    double band = 0;        // inflow.band, m: inserted at random y in [length - band, length]
    int max_attempts = 20;  // inflow.max_attempts: positions tried before an arrival is dropped
};

struct Fill {
    FillKind kind = FillKind::none;  // fill.kind
    int count = 0;                   // fill.count: grains (0: fill up to fill.height)
    double height = 0;               // fill.height, m
    double gap = 0;                  // fill.gap, m: lattice spacing beyond the largest diameter
    std::string file;  // fill.file: state.csv of an earlier run (kind "file"), resolved path
};

struct Sink {
    double depth =
        0;  // sink.depth, m: a grain whose centre is this far below the lowest wall point exits
    bool enabled = true;  // sink.enabled: false keeps every grain (a closed container)
};

// The paper's observation window: 9.5 d x 8 d directly above the opening.
struct Window {
    bool enabled = true;  // window.enabled: false leaves the window columns NaN, uncomputed
    double width = 0, height = 0;  // window.width, window.height, m
    double x_center = 0;           // window.x_center, m
    double y_bottom = 0;           // window.y_bottom, m
    double contact_gap =
        0;  // window.contact_gap, m: window contacts are pairs closer than r_i + r_j + gap
};

// Neighbour search: a Verlet list of pairs within r_i + r_j + skin, rebuilt when a grain has moved
// skin / 2. Exact for any skin (only speed changes).
struct Neighbours {
    double skin = 0;  // neighbours.skin, m
};

// [numerics]: the arithmetic of the pair forces and how the equations of motion are stepped
// (docs/SCENE.md "Numerics", docs/ACCURACY.md for what each choice costs in accuracy). The
// defaults are the double formula as written, stepped by velocity Verlet.
// numerics.integrator: velocity Verlet (second order, the default) or semi-implicit (symplectic)
// Euler (first order, one kick per step; physics/integrate.hpp).
enum class Precision { double_, mixed };
const char* to_string(Precision);
enum class Integrator { verlet, symplectic_euler };
const char* to_string(Integrator);
struct Numerics {
    Precision precision = Precision::double_;  // numerics.precision: "double" | "mixed"
    bool fma = false;  // numerics.fma: fused multiply-adds in the pair formula
    Integrator integrator = Integrator::verlet;  // numerics.integrator
};

// The pictures of an event the run finds as it goes (the dense-state onset, a clog), with the
// renderer: a snapshot at it and a movie from `before` seconds before to `after` seconds after it.
// Frames are kept from the run as it goes, since the event is known only some time after it
// began (one onset.window, one clog.time). Read from the event's section ([onset], [clog]).
struct EventPictures {
    bool snapshot = true;          // <section>.snapshot
    bool movie = true;             // <section>.movie
    double before = 0.5;           // <section>.before, s
    double after = 0.5;            // <section>.after, s
    double movie_interval = 0.01;  // <section>.movie_interval, s between frames
    int height = 720;              // <section>.height, pixels
};

// The dense-state onset criterion (measure/onset.hpp, docs/REPRODUCTION.md).
struct Onset {
    double window = 0.5;            // onset.window, s
    double rise_fraction = 0.1;     // onset.rise_fraction, of inflow.rate
    double outflow_fraction = 0.9;  // onset.outflow_fraction, of inflow.rate
    double contacts_level = 1.2;    // onset.contacts_level
    // End the run at the step its onset is found (one window after the onset time): an ensemble
    // that asks only whether and when runs turn dense need not simulate the dense state.
    bool stop = false;  // onset.stop
    // With the renderer: onset_snapshot.png, the Figure 5-style contact-mode picture of the
    // region above the opening at the onset time, and onset_movie.mp4 (chain mode, contact lines).
    EventPictures pictures;
};

// Clogs of the flow through the opening ([clog]; measure/clogs.hpp, docs/SCENE.md "Clogging").
// Detection is on when a clog is possible: a shape with an opening (channel, silo, hopper with
// opening > 0), the sink enabled and gravity.g > 0; Scene::clog_detection() says so.
enum class ClogRestart { off, remove_arch };
const char* to_string(ClogRestart);
struct Clog {
    double time = 0;  // clog.time, s: no exit for this long with grains above the opening is a clog
    ClogRestart restart = ClogRestart::off;  // clog.restart: how a detected clog's arch is broken
    // With the renderer (app/outputs.hpp): clog_<index>.png at each clog, the region over the
    // opening with the arch grains ringed; clog_movie.mp4 around the first clog. The movie keeps a
    // frame every movie_interval for the whole run, so it is off by default.
    EventPictures pictures{true, false};
};

// Checkpoints of a run (DIR/checkpoint.bin), for `granflow run --resume`.
struct CheckpointKeys {
    double interval = 0;  // checkpoint.interval, s of simulated time; 0: only on interrupt
};

struct Output {
    double interval = 0;        // output.interval, s: timeseries sampling
    double outflow_window = 0;  // output.outflow_window, s: sliding window of outflow_rate
    double mean_from = 0;       // output.mean_from, s: summary means over [mean_from, end]
};

// How a picture looks (snapshots, movie frames, PNG sequences): [render].
struct Render {
    int width = 0;      // render.width, pixels; 0: from the camera region's aspect at this height
    int height = 1280;  // render.height, pixels
    std::array<int, 3> background{245, 245, 240};  // render.background, "#rrggbb"
    ColourBy color = ColourBy::contact;            // render.color
    bool camera_channel = true;  // render.camera = "channel": the whole channel plus a 5% margin
    double camera_x0 = 0, camera_y0 = 0, camera_x1 = 0,
           camera_y1 = 0;   // render.camera = { x0, .. }, m
    bool contacts = false;  // render.contacts: lines between the centres of touching grains
    bool window = true;     // render.window: outline of the observation window
    bool overlay = true;    // render.overlay: time, width, counts, outflow, window contact number
    bool legend = true;     // render.legend: palette or colour bar of the colour mode
    double speed_max = 0;  // render.speed_max, m/s at the top of the speed bar; 0: each frame's max
    double force_max = 0;  // render.force_max, N at the top of the force bar; 0: each frame's max
    ForceUnit force_unit = ForceUnit::mg;  // render.force_unit: the force bar in m g or in N
};

// DIR/movie.mp4: H.264, one frame per movie.interval of simulated time ([movie]).
struct Movie {
    bool enabled = false;              // movie.enabled
    double interval = 0.01;            // movie.interval, s of simulated time between frames
    double fps = 30;                   // movie.fps
    int crf = 20;                      // movie.crf, x264 quality 0 (lossless) .. 51
    std::string preset = "ultrafast";  // movie.preset, x264 speed/size trade-off
};

// DIR/snapshot_t<time>.png at listed times ([snapshots]).
struct Snapshots {
    std::vector<double> times;  // snapshots.times, s, ascending
};

// DIR/frames/frame_NNNNNN.png, one per frames.interval ([frames]).
struct Frames {
    bool enabled = false;    // frames.enabled
    double interval = 0.01;  // frames.interval, s
};

// DIR/dumps/dump_<step>.xyz, per-grain extended XYZ ([dump]).
struct Dump {
    bool enabled = false;    // dump.enabled
    double interval = 0.01;  // dump.interval, s
};

// DIR/vtk/: VTK XML PolyData for ParaView ([vtk]): grains_<step>.vtp and contacts_<step>.vtp per
// capture, walls.vtp, and the time series series.pvd.
struct Vtk {
    bool enabled = false;    // vtk.enabled
    double interval = 0.01;  // vtk.interval, s
};

// DIR/contacts/contacts_<step>.csv: every contact with its force ([contacts]).
struct ContactList {
    bool enabled = false;    // contacts.enabled
    double interval = 0.01;  // contacts.interval, s
};

struct Scene {
    Grains grains;
    double gravity = 4.9;  // gravity.g, m/s^2 along -y
    Contact contact;
    Wall wall;
    Channel channel;
    Geometry geometry;
    Inflow inflow;
    Fill fill;
    Sink sink;
    Window window;
    Neighbours neighbours;
    Numerics numerics;
    Onset onset;
    Clog clog;
    CheckpointKeys checkpoint;
    Output output;
    Render render;
    Movie movie;
    Snapshots snapshots;
    Frames frames;
    Dump dump;
    Vtk vtk;
    ContactList contact_list;  // [contacts]
    double dt = 0;             // time.dt, s
    double until = 0;          // time.until, s
    std::uint64_t seed = 1;    // run.seed

    std::string source;                        // the scene file's path
    std::map<std::string, std::string> where;  // key -> "file:line" (or "--set") where it was set
    // What the reader found plausible to be a mistake but not an error (a gate that a shortened
    // --until never reaches, a grain density of no material): one message each, naming the keys.
    std::vector<std::string> warnings;

    // An error about key, with the place it was set, its value and what is allowed.
    [[noreturn]] void fail(const std::string& key, const std::string& value,
                           const std::string& allowed) const;

    // Whether clogs are detected (Clog above): an opening of a known shape, the sink and gravity.
    bool clog_detection() const {
        return geometry.shape != ShapeKind::none && channel.opening > 0 && sink.enabled &&
               gravity > 0;
    }

    // Whether any output needs pictures (and so a renderer): movie, snapshots or PNG frames.
    bool renders() const { return movie.enabled || frames.enabled || !snapshots.times.empty(); }

    // The placement rules shared by the reader (which checks them at load) and physics::Sources
    // (which places the grains by them), so that the two cannot disagree.
    // The largest grain diameter, grains.diameter (1 + grains.polydispersity).
    double largest_diameter() const { return grains.diameter * (1 + grains.polydispersity); }
    // Top of a lattice or random fill: fill.height, or channel.length - inflow.band when that is 0.
    // Grains are placed with their disk in [0, W] x [0, fill_top()], so the reader requires
    // fill_top() >= largest_diameter(); the inflow places them in [0, W] x [L - band, L], so it
    // requires band in [largest_diameter(), L].
    // With another geometry, heights count from its lowest wall point, geometry.y0.
    double fill_top() const {
        return geometry.y0 + (fill.height > 0 ? fill.height : channel.length - inflow.band);
    }
};

// "#rrggbb" (or "rrggbb") -> {r, g, b}; false when the text is not six hex digits.
bool parse_hex_colour(const std::string& text, std::array<int, 3>& out);

}  // namespace granflow::scene
