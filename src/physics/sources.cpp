#include "physics/sources.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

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
    if (s_.inflow.rate > 0) next_arrival_ = world.time + inflow_rng_.exponential(s_.inflow.rate);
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
    const double top = s_.fill.height > 0 ? s_.fill.height : s_.channel.length - s_.inflow.band;
    const std::size_t want = s_.fill.count > 0 ? static_cast<std::size_t>(s_.fill.count)
                                               : std::numeric_limits<std::size_t>::max();
    const double d_max = s_.grains.diameter * (1 + s_.grains.polydispersity);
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
            const double y = d_max / 2 + row * rowh;
            if (y > top - d_max / 2) break;
            const double shift = (row % 2) ? a / 2 : 0;
            for (double x = d_max / 2 + shift; x <= W - d_max / 2 && placed < want; x += a)
                place(x, y, draw_diameter(fill_rng_));
        }
    } else {
        // Random sequential insertion in [r, W - r] x [r, top - r].
        const std::size_t attempts_max = 1000 + 1000 * std::min<std::size_t>(want, 1000000);
        std::size_t attempts = 0;
        while (placed < want && attempts < attempts_max) {
            ++attempts;
            const double d = draw_diameter(fill_rng_), r = d / 2;
            const double x = fill_rng_.uniform(r, W - r), y = fill_rng_.uniform(r, top - r);
            if (free_at(world, x, y, r, -1e300)) place(x, y, d);
            else if (s_.fill.count == 0 && attempts > 200 * (placed + 1)) break;  // "up to a height": full
        }
    }
    if (s_.fill.count > 0 && placed < want) {
        std::ostringstream m;
        m << "does not fit: placed " << placed << " grains below " << top << " m";
        s_.fail("fill.count", std::to_string(s_.fill.count), m.str());
    }
}

// A state.csv (written by every run): header "id,x,y,vx,vy,w,r,m", SI, one grain a line.
void Sources::fill_from_file(World& world) {
    std::ifstream in(s_.fill.file);
    if (!in) s_.fail("fill.file", s_.fill.file, "cannot be read");
    std::string line;
    std::getline(in, line);
    if (line != kStateHeader)
        s_.fail("fill.file", s_.fill.file, "line 1 must be the header " + std::string(kStateHeader));
    std::set<std::uint64_t> ids;
    const double I_factor = s_.grains.shape == scene::Shape::bead ? 0.4 : 0.5;
    for (long lineno = 2; std::getline(in, line); ++lineno) {
        if (line.empty()) continue;
        double v[8];
        unsigned long long id = 0;
        char tail = 0;
        const int got = std::sscanf(line.c_str(), "%llu,%lf,%lf,%lf,%lf,%lf,%lf,%lf %c", &id, &v[1], &v[2], &v[3],
                                    &v[4], &v[5], &v[6], &v[7], &tail);
        bool ok = got == 8;
        for (int k = 1; k < 8 && ok; ++k) ok = std::isfinite(v[k]);
        ok = ok && v[6] > 0 && v[7] > 0;
        if (!ok)
            s_.fail("fill.file", s_.fill.file + ":" + std::to_string(lineno),
                    "each line must be id,x,y,vx,vy,w,r,m with finite numbers and r, m > 0");
        if (!ids.insert(id).second)
            s_.fail("fill.file", s_.fill.file + ":" + std::to_string(lineno), "grain id " + std::to_string(id) + " repeats");
        world.grains.add(id, v[1], v[2], v[3], v[4], v[6], v[7], I_factor * v[7] * v[6] * v[6], world.time);
        world.grains.w.back() = v[5];
        next_id_ = std::max<std::uint64_t>(next_id_, id + 1);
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
    const double L = s_.channel.length, W = s_.channel.width;
    const double y_lo = L - s_.inflow.band + r, y_hi = L - r;
    for (int a = 0; a < s_.inflow.max_attempts; ++a) {
        const double x = inflow_rng_.uniform(r, W - r);
        const double y = inflow_rng_.uniform(y_lo, y_hi);
        if (free_at(world, x, y, r, y_lo - r)) {
            const GrainProps gp = grain_props(s_, d);
            world.grains.add(next_id_++, x, y, 0, -s_.inflow.speed, gp.r, gp.m, gp.I, world.time);
            ++inserted_;
            return;
        }
    }
    ++dropped_;
}

void Sources::after_step(World& world) {
    Grains& g = world.grains;
    const double y_exit = -s_.sink.depth;
    for (std::size_t i = 0; world.min_y() < y_exit && i < g.size();) {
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
            next_arrival_ += inflow_rng_.exponential(s_.inflow.rate);
        }
    }
}

}  // namespace granflow::physics
