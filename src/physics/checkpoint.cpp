#include "physics/checkpoint.hpp"

#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace granflow::physics {

namespace {

constexpr char kMagic[8] = {'G', 'F', 'P', 'H', 'Y', 'S', '0', '1'};

template <class T>
void put(std::ostream& o, const T& v) {
    o.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T, class A>
void put_vec(std::ostream& o, const std::vector<T, A>& v) {
    put<std::uint64_t>(o, v.size());
    o.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
T get(std::istream& i) {
    T v{};
    if (!i.read(reinterpret_cast<char*>(&v), sizeof v))
        throw std::runtime_error("checkpoint truncated");
    return v;
}
template <class T, class A>
void get_vec(std::istream& i, std::vector<T, A>& v, std::uint64_t max = 1ULL << 32) {
    const auto n = get<std::uint64_t>(i);
    if (n > max)
        throw std::runtime_error("checkpoint damaged (an array of " + std::to_string(n) +
                                 " entries)");
    v.resize(n);
    if (!i.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))))
        throw std::runtime_error("checkpoint truncated");
}

}  // namespace

void Checkpoint::save(std::ostream& o, const World& w, const Sources& src) {
    o.write(kMagic, sizeof kMagic);
    const Grains& g = w.grains;
    put(o, w.time);
    put(o, w.steps);
    put(o, g.generation);
    for (const Doubles* v : g.doubles()) put_vec(o, *v);
    put_vec(o, g.id);
    // The neighbour list: whether it is current, and the positions it was built from.
    const NeighbourList& nl = w.list_;
    const bool current = nl.matches(g);
    put<std::uint8_t>(o, current ? 1 : 0);
    if (current) {
        put_vec(o, nl.x0_);
        put_vec(o, nl.y0_);
    }
    put(o, src.inflow_rng_.s_);
    put(o, src.fill_rng_.s_);
    put(o, src.next_arrival_);
    put(o, src.next_id_);
    put(o, src.inserted_);
    put(o, src.dropped_);
    put_vec(o, src.exits_);
    if (!o) throw std::runtime_error("writing the checkpoint failed");
}

void Checkpoint::load(std::istream& in, World& w, Sources& src) {
    char magic[sizeof kMagic];
    if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof magic) != 0)
        throw std::runtime_error("not a granflow physics checkpoint");
    Grains& g = w.grains;
    w.time = get<double>(in);
    w.steps = get<std::uint64_t>(in);
    const auto generation = get<std::uint64_t>(in);
    for (Doubles* v : g.doubles()) get_vec(in, *v);
    get_vec(in, g.id);
    const std::size_t n = g.x.size();
    for (const Doubles* v : g.doubles())
        if (v->size() != n)
            throw std::runtime_error("checkpoint damaged (arrays of different lengths)");
    if (g.id.size() != n) throw std::runtime_error("checkpoint damaged (ids)");
    const bool current = get<std::uint8_t>(in) != 0;
    NeighbourList& nl = w.list_;
    if (current) {
        Doubles x0, y0;
        get_vec(in, x0);
        get_vec(in, y0);
        if (x0.size() != n || y0.size() != n) throw std::runtime_error("checkpoint damaged (list)");
        // Rebuild the list from the positions it was built from, on a copy holding them.
        Grains ref = g;
        ref.x = x0;
        ref.y = y0;
        const Config& c = w.cfg_;
        nl.build(ref, c.bounds, c.r_max, c.brute_force ? 0.0 : c.skin, c.brute_force, c.walls);
        if (ref.id != g.id)
            throw std::runtime_error("checkpoint: the neighbour list did not rebuild in order");
        g.generation = generation;
        nl.generation_ = generation;
    } else {
        g.generation = generation;
        nl.generation_ = ~0ULL;  // rebuilt at the next step, as in the run that wrote it
    }
    w.min_y_ = -std::numeric_limits<double>::infinity();
    for (auto& word : src.inflow_rng_.s_) word = get<std::uint64_t>(in);
    for (auto& word : src.fill_rng_.s_) word = get<std::uint64_t>(in);
    src.next_arrival_ = get<double>(in);
    src.next_id_ = get<std::uint64_t>(in);
    src.inserted_ = get<std::uint64_t>(in);
    src.dropped_ = get<std::uint64_t>(in);
    get_vec(in, src.exits_);
}

}  // namespace granflow::physics
