#include "physics/config.hpp"
#include "physics/sources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "physics/laws.hpp"
#include "physics/walls.hpp"

namespace granflow::physics {

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed) {
    for (auto& w : s_) w = splitmix64(seed);
}

std::uint64_t Rng::next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Rng::exponential(double rate) { return -std::log1p(-uniform()) / rate; }

// Independent streams for the fill and the inflow, so that changing one does not shift the other.
Sources::Sources(const scene::Scene& s, World& world)
    : s_(s), fill_rng_(s.seed * 2 + 0), inflow_rng_(s.seed * 2 + 1) {
    fill(world);
    if (s_.inflow.rate > 0) next_arrival_ = world.time + next_gap();
}

// Poisson arrivals: exponential gaps of mean 1/rate (a draw from the inflow stream); a regular
// stream: every gap 1/rate, no draw.
double Sources::next_gap() {
    if (s_.inflow.arrivals == scene::Arrivals::regular) return 1 / s_.inflow.rate;
    return inflow_rng_.exponential(s_.inflow.rate);
}

double Sources::draw_diameter(Rng& rng) const {
    const double p = s_.grains.polydispersity;
    if (p == 0) return s_.grains.diameter;
    return s_.grains.diameter * rng.uniform(1 - p, 1 + p);
}

// No overlap with any grain whose centre is above y_min - 2 r_max (the only ones that can touch).
bool Sources::free_at(const World& w, double x, double y, double r, double y_min) const {
    const Grains& g = w.grains;
    const double reach = y_min - 2 * w.config().r_max;
    for (std::size_t i = 0; i < g.size(); ++i) {
        if (g.y[i] < reach) continue;
        const double dx = g.x[i] - x, dy = g.y[i] - y, rs = g.r[i] + r;
        if (dx * dx + dy * dy < rs * rs) return false;
    }
    return true;
}

void Sources::fill(World& world) {
    if (s_.fill.kind == scene::FillKind::none) return;
    if (s_.fill.kind == scene::FillKind::file) return fill_from_file(world);
    const double W = s_.channel.width;
    // Another geometry: its frame's corner, and only where a grain fits inside the walls
    // (physics/walls.hpp); the plain channel's sites all fit.
    const double x0 = s_.geometry.x0, y0 = s_.geometry.y0;
    const bool plain = s_.geometry.plain();
    const Config& cfg = world.config();
    // The region the reader checked at load (Scene::fill_top, largest_diameter): room for the
    // largest grain between the floor and top.
    const double top = s_.fill_top();
    const std::size_t want = s_.fill.count > 0 ? static_cast<std::size_t>(s_.fill.count)
                                               : std::numeric_limits<std::size_t>::max();
    const double d_max = s_.largest_diameter();
    std::size_t placed = 0;
    auto place = [&](double x, double y, double d) {
        const GrainProps gp = grain_props(s_, d);
        world.grains.add(next_id_++, x, y, 0, 0, gp.r, gp.m, gp.I, world.time);
        ++placed;
    };
    if (s_.fill.kind == scene::FillKind::lattice) {
        // Triangular lattice of spacing d_max + gap, rows from the floor up, every other row
        // shifted by half a spacing; each site a grain of its own drawn diameter.
        const double a = d_max + s_.fill.gap, rowh = a * std::sqrt(3.0) / 2;
        for (int row = 0; placed < want; ++row) {
            const double y = y0 + (d_max / 2 + row * rowh);
            if (y > top - d_max / 2) break;
            const double shift = (row % 2) ? a / 2 : 0;
            for (double x = d_max / 2 + shift; x <= W - d_max / 2 && placed < want; x += a) {
                const double d = draw_diameter(fill_rng_);
                if (plain || fits_walls(cfg, x0 + x, y, d / 2)) place(x0 + x, y, d);
            }
        }
    } else {
        // Random sequential insertion in [r, W - r] x [r, top - r].
        const std::size_t attempts_max = 1000 + 1000 * std::min<std::size_t>(want, 1000000);
        std::size_t attempts = 0;
        while (placed < want && attempts < attempts_max) {
            ++attempts;
            const double d = draw_diameter(fill_rng_), r = d / 2;
            const double x = x0 + fill_rng_.uniform(r, W - r), y = fill_rng_.uniform(y0 + r, top - r);
            if ((plain || fits_walls(cfg, x, y, r)) && free_at(world, x, y, r, -1e300)) place(x, y, d);
            else if (s_.fill.count == 0 && attempts > 200 * (placed + 1)) break;  // "up to a height": full
        }
    }
    if (s_.fill.count > 0 && placed < want) {
        std::ostringstream m;
        m << "does not fit: placed " << placed << " grains below " << top << " m";
        s_.fail("fill.count", std::to_string(s_.fill.count), m.str());
    }
}

namespace {
std::string num(double v) {
    std::ostringstream s;
    s.precision(8);
    s << v;
    return s.str();
}

// One grain line of a state.csv: id,x,y,vx,vy,w,r,m (SI) and the line it is on.
struct FileGrain {
    unsigned long long id;
    long line;
    double x, y, vx, vy, w, r, m;
};

std::string file_line(const scene::Scene& s, long lineno) { return s.fill.file + ":" + std::to_string(lineno); }

// Line `lineno` as a grain: eight fields, finite, with r, m > 0.
FileGrain read_file_grain(const scene::Scene& s, const std::string& line, long lineno) {
    double v[8];
    unsigned long long id = 0;
    char tail = 0;
    const int got = std::sscanf(line.c_str(), "%llu,%lf,%lf,%lf,%lf,%lf,%lf,%lf %c", &id, &v[1], &v[2], &v[3],
                                &v[4], &v[5], &v[6], &v[7], &tail);
    bool ok = got == 8;
    for (int k = 1; k < 8 && ok; ++k) ok = std::isfinite(v[k]);
    ok = ok && v[6] > 0 && v[7] > 0;
    if (!ok)
        s.fail("fill.file", file_line(s, lineno),
               "each line must be id,x,y,vx,vy,w,r,m with finite numbers and r, m > 0");
    return {id, lineno, v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
}

std::string describe(const FileGrain& g) {
    return "grain " + std::to_string(g.id) + " at x = " + num(g.x) + " m, y = " + num(g.y) +
           " m (r = " + num(g.r) + " m)";
}

// A file's grain on its own (Sources::fill_from_file): r at most r_max, its disk in the
// container, its centre in the channel or inside the walls.
void check_file_grain(const scene::Scene& s, const Config& c, const FileGrain& g) {
    const Rect& box = c.container;
    const double W = s.channel.width, D = s.channel.opening;
    const double open0 = (W - D) / 2, open1 = (W + D) / 2;
    const std::string at = file_line(s, g.line);
    const double x = g.x, y = g.y, r = g.r;
    const std::string grain = describe(g);
    if (r > c.r_max * (1 + 1e-12))
        s.fail("fill.file", at,
               "grain " + std::to_string(g.id) + " has r = " + num(r) +
                   " m, larger than this scene's grains allow: at most grains.diameter "
                   "(1 + grains.polydispersity) / 2 = " +
                   num(c.r_max) +
                   " m (the neighbour search, the step guard and channel.width = " + num(W) +
                   " m are sized for it; give the grains.diameter and "
                   "grains.polydispersity of the file's grains)");
    if (!(x - r >= box.x0 && x + r <= box.x1 && y - r >= box.y0 && y + r <= box.y1))
        s.fail("fill.file", at,
               grain + " is outside the container the run's step guard enforces: " +
                   "its disk must lie in x in [" + num(box.x0) + ", " + num(box.x1) +
                   "] m, y in [" + num(box.y0) + ", " + num(box.y1) +
                   "] m, so its centre in x in [" + num(box.x0 + r) + ", " + num(box.x1 - r) +
                   "] m, y in [" + num(box.y0 + r) + ", " + num(box.y1 - r) + "] m");
    const bool over_opening = D > 0 && x > open0 && x < open1;
    if (!s.geometry.plain()) {
        // Inside the walls, or below the lowest wall point on its way to the sink.
        if (!inside_walls(c, x, y) && !(y < c.sink_y + s.sink.depth && y >= c.sink_y))
            s.fail("fill.file", at,
                   grain + " is outside the walls (docs/SCENE.md, Geometry: inside is where "
                           "the horizontal rays to the left and right both meet a wall, "
                           "outside every obstacle), and not below the lowest wall point on "
                           "its way to the sink (y >= " + num(c.sink_y) + " m)");
    } else if (x < 0 || x > W || (y < 0 && !over_opening) || y < -s.sink.depth)
        s.fail(
            "fill.file", at,
            grain +
                " is outside the channel: a centre must be between the side walls (x in [0, " +
                num(W) + "] m) and at or above the floor (y >= 0)" +
                (D > 0 ? ", or over the opening (x in (" + num(open0) + ", " + num(open1) +
                             ") m) on its way to the sink (y >= -sink.depth = " +
                             num(-s.sink.depth) + " m)"
                       : std::string(" (the floor is closed: channel.opening = 0)")));
}

// The overlap limits of a file's grains (Sources::fill_from_file): each grain against the walls
// and the grains read before it, kept in cells of 2 r_max (every r <= r_max once checked): an
// overlapping pair is in the same or adjacent cells.
class FileOverlaps {
public:
    FileOverlaps(const scene::Scene& s, const Config& c) : s_(s), c_(c) {
        // The speed time.dt was checked for (derive() falls back to 1 m/s when nothing moves).
        const double v_impact = derive(s_, c_).impact_speed;
        v_check_ = v_impact > 0 ? v_impact : 1.0;
        double q = 0.5;
        exponents(c_.laws.normal, p_, q);
        why_ = "the overlap a collision reaches at the largest expected impact speed " + num(v_check_) +
               " m/s, which time.dt is checked for (docs/SCENE.md)";
        cell_ = 2 * c_.r_max * (1 + 1e-9);
    }

    // The walls first, then the grains read so far.
    void check(const FileGrain& g) const {
        const std::string at = file_line(s_, g.line);
        const double x = g.x, y = g.y, r = g.r, m = g.m;
        const std::string grain = describe(g);
        for (std::size_t k = 0; k < c_.walls.size(); ++k) {
            double dx = 0, dy = 0;
            const double dist = std::sqrt(nearest_on_segment(c_.walls[k], x, y, dx, dy));
            const bool props = !c_.wall_props.empty();
            const double reach = r + (props ? c_.wall_props[k].radius : 0.0);
            if (reach - dist > wall_limit(r, m))
                s_.fail("fill.file", at,
                        grain + " overlaps " +
                            (props ? (c_.wall_props[k].obstacle ? "the obstacle \"" : "the wall \"") +
                                         c_.wall_props[k].name + "\""
                                   : std::string("a wall")) +
                            " by " + num(reach - dist) + " m, more than the " +
                            num(wall_limit(r, m)) + " m allowed: " + why_ + ", at most r / 2");
        }
        for (long long cx = cell_of(x) - 1; cx <= cell_of(x) + 1; ++cx)
            for (long long cy = cell_of(y) - 1; cy <= cell_of(y) + 1; ++cy) {
                auto it = cells_.find({cx, cy});
                if (it == cells_.end()) continue;
                for (std::size_t k : it->second) {
                    const FileGrain& o = seen_[k];
                    const double dist = std::hypot(x - o.x, y - o.y),
                                 lim = pair_limit(r, m, o.r, o.m);
                    if (r + o.r - dist <= lim) continue;
                    const std::string pair =
                        "grains " + std::to_string(o.id) + " (line " + std::to_string(o.line) +
                        ") and " + std::to_string(g.id) + " (line " + std::to_string(g.line) + ")";
                    s_.fail("fill.file", at,
                            pair +
                                (dist == 0 ? " have the same centre (x = " + num(x) +
                                                 " m, y = " + num(y) + " m): "
                                           : " ") +
                                "overlap by " + num(r + o.r - dist) + " m, more than the " +
                                num(lim) + " m allowed: " + why_ +
                                ", at most half the smaller diameter");
                }
            }
    }

    void add(const FileGrain& g) {
        cells_[{cell_of(g.x), cell_of(g.y)}].push_back(seen_.size());
        seen_.push_back(g);
    }

private:
    double pair_limit(double ri, double mi, double rj, double mj) const {
        const double p = p_, v_check = v_check_;
        const double m_eff = mi * mj / (mi + mj);
        const double collision =
            std::pow((p + 1) * m_eff * v_check * v_check / (2 * c_.laws.k_n), 1 / (p + 1));
        return std::min(collision, std::min(ri, rj));  // half the smaller diameter
    }
    double wall_limit(double r, double m) const {
        return std::min(v_check_ * std::sqrt(m / c_.laws.wall_k), r / 2);
    }
    long long cell_of(double v) const {
        return static_cast<long long>(std::floor(std::clamp(v / cell_, -1e15, 1e15)));
    }

    const scene::Scene& s_;
    const Config& c_;
    double v_check_ = 1.0, p_ = 1.5, cell_ = 0;
    std::string why_;
    std::vector<FileGrain> seen_;
    std::map<std::pair<long long, long long>, std::vector<std::size_t>> cells_;
};
}  // namespace

// A state.csv (written by every run): header "id,x,y,vx,vy,w,r,m", SI, one grain a line. Each
// grain must be one this scene's run can hold, checked here before any step so that a bad file is
// a scene error naming its line (exit 2, nothing left), never a failed run:
//  - r at most the scene's largest radius (Config::r_max): the neighbour search (cells of
//    2 r_max + skin), the step guard's margins and channel.width > the largest diameter assume it;
//  - its disk inside the container the step guard enforces (Config::container, the same Rect);
//  - its centre in the channel: between the side walls, at or above the floor except over the
//    opening, where it may be on its way to the sink (y >= -sink.depth): a centre behind a wall is
//    pushed further out by it, one below the sink has already left;
//  - no overlap deeper than a collision reaches at the largest expected impact speed v (derive(),
//    the speed time.dt is checked for, at least kMinStepsPerCollision steps per collision): grains
//    created overlapping by delta push apart with the stored energy k delta^(p+1) / (p+1), the
//    kinetic energy (1/2) m_eff v'^2 of a collision at v'; a deeper overlap is a collision faster
//    than the step was checked for (two grains 0.1 um apart flew off at 5.4 m/s). So delta <=
//    ((p+1) m_eff v^2 / (2 k))^(1/(p+1)) (laws.hpp, collision_time), and never more than half the
//    smaller diameter (beyond it the smaller grain's centre lies inside the other); against a wall
//    (linear, k_wall, the grain's mass) delta <= v sqrt(m / k_wall), at most r / 2 (the grain and
//    its mirror image then overlap by half a diameter). In the paper's scene the limits are about
//    0.08 d and 0.05 d; a run's own state.csv stays well below (measured on a flowing, packed 24 d
//    channel: at most 0.03 d between grains and 0.005 d at a wall).
void Sources::fill_from_file(World& world) {
    std::ifstream in(s_.fill.file);
    if (!in) s_.fail("fill.file", s_.fill.file, "cannot be read");
    std::string line;
    std::getline(in, line);
    if (line != kStateHeader)
        s_.fail("fill.file", s_.fill.file, "line 1 must be the header " + std::string(kStateHeader));
    std::set<std::uint64_t> ids;
    const double I_factor = s_.grains.shape == scene::Shape::bead ? 0.4 : 0.5;
    const Config& c = world.config();
    FileOverlaps overlaps(s_, c);
    // Line by line: a bad file's first error is that of its first bad line.
    for (long lineno = 2; std::getline(in, line); ++lineno) {
        if (line.empty()) continue;
        const FileGrain g = read_file_grain(s_, line, lineno);
        if (!ids.insert(g.id).second)
            s_.fail("fill.file", file_line(s_, lineno), "grain id " + std::to_string(g.id) + " repeats");
        check_file_grain(s_, c, g);
        overlaps.check(g);
        overlaps.add(g);
        world.grains.add(g.id, g.x, g.y, g.vx, g.vy, g.r, g.m, I_factor * g.m * g.r * g.r, world.time);
        world.grains.w.back() = g.w;
        next_id_ = std::max<std::uint64_t>(next_id_, g.id + 1);
    }
}

void write_state(std::ostream& out, const Grains& g, const std::function<std::string(double)>& fmt) {
    out << kStateHeader << "\n";
    for (std::size_t i = 0; i < g.size(); ++i)
        out << g.id[i] << ',' << fmt(g.x[i]) << ',' << fmt(g.y[i]) << ',' << fmt(g.vx[i]) << ',' << fmt(g.vy[i])
            << ',' << fmt(g.w[i]) << ',' << fmt(g.r[i]) << ',' << fmt(g.m[i]) << '\n';
}

void Sources::insert_arrival(World& world) {
    const double d = draw_diameter(inflow_rng_), r = d / 2;
    const double L = s_.geometry.y0 + s_.channel.length, W = s_.channel.width;
    const double x0 = s_.geometry.x0;
    const bool plain = s_.geometry.plain();
    const double y_lo = L - s_.inflow.band + r, y_hi = L - r;
    for (int a = 0; a < s_.inflow.max_attempts; ++a) {
        const double x = x0 + inflow_rng_.uniform(r, W - r);
        const double y = inflow_rng_.uniform(y_lo, y_hi);
        if ((plain || fits_walls(world.config(), x, y, r)) && free_at(world, x, y, r, y_lo - r)) {
            const GrainProps gp = grain_props(s_, d);
            // inflow.speed_spread: the downward speed uniform in [speed - spread, speed + spread],
            // drawn (from the inflow stream) only when the spread is set.
            const double v0 = s_.inflow.speed, sp = s_.inflow.speed_spread;
            const double v = sp > 0 ? inflow_rng_.uniform(v0 - sp, v0 + sp) : v0;
            world.grains.add(next_id_++, x, y, 0, -v, gp.r, gp.m, gp.I, world.time);
            ++inserted_;
            return;
        }
    }
    ++dropped_;
}

void Sources::after_step(World& world) {
    Grains& g = world.grains;
    // sink.depth below the lowest wall point (Config::sink_y; the channel's floor is at 0).
    const double y_exit = s_.geometry.plain() ? -s_.sink.depth : world.config().sink_y;
    for (std::size_t i = 0; s_.sink.enabled && world.min_y() < y_exit && i < g.size();) {
        if (g.y[i] < y_exit) {
            exits_.push_back({g.id[i], g.t_insert[i], world.time, g.x[i]});
            g.swap_remove(i);
        } else {
            ++i;
        }
    }
    if (s_.inflow.rate > 0) {
        while (next_arrival_ <= world.time) {
            insert_arrival(world);
            next_arrival_ += next_gap();
        }
    }
}

}  // namespace granflow::physics
