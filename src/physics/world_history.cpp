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
void World::save_history() {
    if (history_pending_) return;
    history_entries(saved_pairs_, saved_walls_);
    rolling_entries(saved_rpairs_, saved_rwalls_);
    history_pending_ = true;
}

namespace {
// The nonzero values of one history layer by key, sorted.
template <class Values>
void entries_of(const std::vector<std::pair<std::uint64_t, std::uint64_t>>& keys,
                const Values& values, std::vector<HistoryEntry>& out) {
    out.clear();
    for (std::size_t k = 0; k < keys.size() && k < values.size(); ++k)
        if (values[k] != 0) out.push_back({keys[k].first, keys[k].second, values[k]});
    std::sort(out.begin(), out.end(), [](const HistoryEntry& u, const HistoryEntry& v) {
        return u.a < v.a || (u.a == v.a && u.b < v.b);
    });
}
}  // namespace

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
    for (std::size_t k = 0; k < np; ++k) {
        const std::uint64_t a = g.id[list_.first_[k]], b = g.id[list_.nbr_[k]];
        hkey_[k] = {std::min(a, b), std::max(a, b)};
        if (!saved_pairs_.empty())
            hxi_[k] = detail::find_history(saved_pairs_, hkey_[k].first, hkey_[k].second);
    }
    wkey_.resize(nw);
    wxi_.assign(nw, 0.0);
    for (std::size_t q = 0; q < nw; ++q) {
        wkey_[q] = {g.id[list_.wall_first_[q]], static_cast<std::uint64_t>(list_.wall_[q])};
        if (!saved_walls_.empty())
            wxi_[q] = detail::find_history(saved_walls_, wkey_[q].first, wkey_[q].second);
    }
    if (cfg_.rolling) {
        hroll_.assign(np, 0.0);
        wroll_.assign(nw, 0.0);
        if (!saved_rpairs_.empty())
            for (std::size_t k = 0; k < np; ++k)
                hroll_[k] = detail::find_history(saved_rpairs_, hkey_[k].first, hkey_[k].second);
        if (!saved_rwalls_.empty())
            for (std::size_t q = 0; q < nw; ++q)
                wroll_[q] = detail::find_history(saved_rwalls_, wkey_[q].first, wkey_[q].second);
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
