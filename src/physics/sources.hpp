// Where grains come from and where they go: the initial fill, the inflow at the top and the sink
// below the opening. All randomness comes from Rng streams seeded from the scene's seed, so a
// scene and seed give the same grains on every run of the same build.
#pragma once
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace granflow::physics {

// xoshiro256** (Blackman and Vigna 2018), seeded through splitmix64: small, fast, and the same
// sequence on every platform (std::uniform_real_distribution is not specified bit-for-bit).
class Rng {
public:
    explicit Rng(std::uint64_t seed);
    std::uint64_t next();
    double uniform();                     // [0, 1) with 53 random bits
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    double exponential(double rate);      // inverse CDF, -ln(1 - u) / rate

private:
    friend struct Checkpoint;
    std::uint64_t s_[4];
};

struct Exit {
    std::uint64_t id;
    double t_insert, t_exit, x;
};

// The per-grain state file every run writes (state.csv) and fill.kind = "file" reads.
inline constexpr const char* kStateHeader = "id,x,y,vx,vy,w,r,m";
void write_state(std::ostream& out, const Grains& g, const std::function<std::string(double)>& fmt);

class Sources {
public:
    // Places the initial fill (if any) into the world. Throws SceneError if it does not fit.
    Sources(const scene::Scene& s, World& world);

    // After each step: grains below the sink leave (exit recorded); inflow arrivals due by the
    // world's time are inserted.
    void after_step(World& world);

    std::uint64_t inserted() const { return inserted_; }
    std::uint64_t dropped() const { return dropped_; }
    const std::vector<Exit>& exits() const { return exits_; }

private:
    friend struct Checkpoint;
    double draw_diameter(Rng& rng) const;
    bool free_at(const World& w, double x, double y, double r, double y_min) const;
    void fill(World& world);
    void fill_from_file(World& world);
    void insert_arrival(World& world);
    double next_gap();  // time to the next arrival (inflow.arrivals)

    const scene::Scene& s_;
    Rng fill_rng_, inflow_rng_;
    double next_arrival_ = 0;
    std::uint64_t next_id_ = 0, inserted_ = 0, dropped_ = 0;
    std::vector<Exit> exits_;
};

}  // namespace granflow::physics
