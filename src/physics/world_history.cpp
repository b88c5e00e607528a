// The spring's contact history and the rolling resistance's beside it (World::save_history ..
// World::rolling_history; world.hpp says how they are kept and carried over a list build).
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "physics/world.hpp"
#include "physics/world_impl.hpp"

namespace granflow::physics {

// The history of the current list's contacts, by key (the grains' ids, the walls' indices), sorted:
// what remap_history() reads after the next build. Only contacts with a history are kept. When
// the saved entries are still pending (loaded from a checkpoint, not yet put on a list), they are
// the history.
namespace {
// The nonzero values of one history layer by key (sorted when `sorted`).
template <class Values>
void entries_of(const std::vector<std::pair<std::uint64_t, std::uint64_t>>& keys,
                const Values& values, std::vector<HistoryEntry>& out, bool sorted = true) {
    out.clear();
    for (std::size_t k = 0; k < keys.size() && k < values.size(); ++k)
        if (values[k] != 0) out.push_back({keys[k].first, keys[k].second, values[k]});
    if (sorted)
        std::sort(out.begin(), out.end(), [](const HistoryEntry& u, const HistoryEntry& v) {
            return u.a < v.a || (u.a == v.a && u.b < v.b);
        });
}

// Saved entries by key for remap_history: open addressing with linear probing in a table of a
// power of two at least twice the entries (keys are unique), so each lookup is a probe or two
// where a binary search of the sorted entries took a dozen dependent cache misses. The value
// found is the same whichever way it is looked up.
class HistoryTable {
  public:
    explicit HistoryTable(const std::vector<HistoryEntry>& v) {
        std::size_t size = 16;
        while (size < 2 * v.size()) size *= 2;
        mask_ = size - 1;
        slot_.assign(size, Slot{});
        for (const HistoryEntry& e : v) {
            std::size_t at = hash(e.a, e.b);
            while (slot_[at].used) at = (at + 1) & mask_;
            slot_[at] = {e.a, e.b, e.xi, true};
        }
    }
    double find(std::uint64_t a, std::uint64_t b) const {
        for (std::size_t at = hash(a, b);; at = (at + 1) & mask_) {
            const Slot& s = slot_[at];
            if (!s.used) return 0.0;
            if (s.a == a && s.b == b) return s.xi;
        }
    }

  private:
    struct Slot {
        std::uint64_t a = 0, b = 0;
        double xi = 0;
        bool used = false;
    };
    std::size_t hash(std::uint64_t a, std::uint64_t b) const {
        // A multiplicative mix of both ids (Knuth's constant 2^64 / phi), its high bits.
        const std::uint64_t h = (a * 0x9E3779B97F4A7C15ULL) ^ (b + 0x632BE59BD9B4E019ULL);
        return static_cast<std::size_t>((h * 0x9E3779B97F4A7C15ULL) >> 32) & mask_;
    }
    std::vector<Slot> slot_;
    std::size_t mask_ = 0;
};
}  // namespace

// The saved entries of a list build are put on the next list by remap_history, which looks them up
// by key in a HistoryTable: they need no order (entries_of unsorted). Nothing reads them between
// the two (both run within one list build).
void World::save_history() {
    if (history_pending_) return;
    entries_of(hkey_, hxi_, saved_pairs_, false);
    entries_of(wkey_, wxi_, saved_walls_, false);
    saved_rpairs_.clear();
    saved_rwalls_.clear();
    if (cfg_.rolling) {
        entries_of(hkey_, hroll_, saved_rpairs_, false);
        entries_of(wkey_, wroll_, saved_rwalls_, false);
    }
    history_pending_ = true;
}

void World::history_entries(std::vector<HistoryEntry>& pairs,
                            std::vector<HistoryEntry>& walls) const {
    if (history_pending_) {
        pairs = saved_pairs_;
        walls = saved_walls_;
        return;
    }
    entries_of(hkey_, hxi_, pairs);
    entries_of(wkey_, wxi_, walls);
}

void World::rolling_entries(std::vector<HistoryEntry>& pairs,
                            std::vector<HistoryEntry>& walls) const {
    if (history_pending_) {
        pairs = saved_rpairs_;
        walls = saved_rwalls_;
        return;
    }
    pairs.clear();
    walls.clear();
    if (!cfg_.rolling) return;
    entries_of(hkey_, hroll_, pairs);
    entries_of(wkey_, wroll_, walls);
}

double detail::find_history(const std::vector<HistoryEntry>& v, std::uint64_t a, std::uint64_t b) {
    auto it = std::lower_bound(
        v.begin(), v.end(), std::pair{a, b},
        [](const HistoryEntry& e, const std::pair<std::uint64_t, std::uint64_t>& k) {
            return e.a < k.first || (e.a == k.first && e.b < k.second);
        });
    return it != v.end() && it->a == a && it->b == b ? it->xi : 0.0;
}

// The keys of the list just built and the saved history put on them (0 for a new contact).
void World::remap_history() {
    const Grains& g = grains;
    const std::size_t np = list_.nbr_.size(), nw = list_.wall_.size();
    hkey_.resize(np);
    hxi_.assign(np, 0.0);
    {
        const HistoryTable saved(saved_pairs_);
        for (std::size_t k = 0; k < np; ++k) {
            const std::uint64_t a = g.id[list_.first_[k]], b = g.id[list_.nbr_[k]];
            hkey_[k] = {std::min(a, b), std::max(a, b)};
            if (!saved_pairs_.empty()) hxi_[k] = saved.find(hkey_[k].first, hkey_[k].second);
        }
    }
    wkey_.resize(nw);
    wxi_.assign(nw, 0.0);
    {
        const HistoryTable saved(saved_walls_);
        for (std::size_t q = 0; q < nw; ++q) {
            wkey_[q] = {g.id[list_.wall_first_[q]], static_cast<std::uint64_t>(list_.wall_[q])};
            if (!saved_walls_.empty()) wxi_[q] = saved.find(wkey_[q].first, wkey_[q].second);
        }
    }
    if (cfg_.rolling) {
        hroll_.assign(np, 0.0);
        wroll_.assign(nw, 0.0);
        if (!saved_rpairs_.empty()) {
            const HistoryTable saved(saved_rpairs_);
            for (std::size_t k = 0; k < np; ++k)
                hroll_[k] = saved.find(hkey_[k].first, hkey_[k].second);
        }
        if (!saved_rwalls_.empty()) {
            const HistoryTable saved(saved_rwalls_);
            for (std::size_t q = 0; q < nw; ++q)
                wroll_[q] = saved.find(wkey_[q].first, wkey_[q].second);
        }
    }
    saved_pairs_.clear();
    saved_walls_.clear();
    saved_rpairs_.clear();
    saved_rwalls_.clear();
    history_pending_ = false;
    size_history(0);
}

// Room for the new values of the list's pairs and `extra` more (a team's cross pairs) and of its
// wall candidates.
void World::size_history(std::size_t extra) {
    const std::size_t np = list_.nbr_.size() + extra, nw = list_.wall_.size();
    if (hxi_next_.size() < np) hxi_next_.resize(np);
    if (hxi_.size() < np) hxi_.resize(np);
    if (wxi_next_.size() < nw) wxi_next_.resize(nw);
    if (cfg_.rolling) {
        if (hroll_next_.size() < np) hroll_next_.resize(np);
        if (hroll_.size() < np) hroll_.resize(np);
        if (wroll_next_.size() < nw) wroll_next_.resize(nw);
        if (wroll_.size() < nw) wroll_.resize(nw);
    }
}

double World::history(std::uint64_t a, std::uint64_t b, bool wall) const {
    std::vector<HistoryEntry> pairs, walls;
    history_entries(pairs, walls);
    return wall ? detail::find_history(walls, a, b)
                : detail::find_history(pairs, std::min(a, b), std::max(a, b));
}

double World::rolling_history(std::uint64_t a, std::uint64_t b, bool wall) const {
    std::vector<HistoryEntry> pairs, walls;
    rolling_entries(pairs, walls);
    return wall ? detail::find_history(walls, a, b)
                : detail::find_history(pairs, std::min(a, b), std::max(a, b));
}

}  // namespace granflow::physics
