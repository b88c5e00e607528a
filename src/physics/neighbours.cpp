#include "physics/neighbours.hpp"

#include <algorithm>
#include <limits>

namespace granflow::physics {

void NeighbourList::build(Grains& g, const Rect& bounds, double r_max, double skin,
                          bool brute_force, const std::vector<Segment>& walls) {
    if (brute_force) {
        build_brute_force(g, skin, walls);
        return;
    }
    begin(g, bounds, r_max, skin, walls, 1);
    g.permute(order());
    search(g, 0);
    finish(g);
}

void NeighbourList::build_brute_force(const Grains& g, double skin,
                                      const std::vector<Segment>& walls) {
    const int n = static_cast<int>(g.size());
    skin_ = skin;
    walls_ = &walls;
    boxes();
    parts_.assign(1, {});
    row_.assign(n + 1, 0);
    wall_row_.assign(n + 1, 0);
    Part& p = parts_[0];
    // row_[i + 1] and wall_row_[i + 1] hold grain i's counts until finish() sums them.
    for (int i = 0; i < n; ++i) {
        const std::size_t before = p.nbr.size(), walls_before = p.wall.size();
        for (int j = i + 1; j < n; ++j)
            if (near(g, i, j)) p.nbr.push_back(j);
        add_walls(g, i, p);
        row_[i + 1] = static_cast<int>(p.nbr.size() - before);
        wall_row_[i + 1] = static_cast<int>(p.wall.size() - walls_before);
    }
    finish(g);
}

void NeighbourList::boxes() {
    const std::vector<Segment>& walls = *walls_;
    box_.resize(walls.size());
    for (std::size_t s = 0; s < walls.size(); ++s) {
        const double r = s < wall_radius_.size() ? wall_radius_[s] : 0.0;
        box_[s] = {std::min(walls[s].x0, walls[s].x1) - r, std::min(walls[s].y0, walls[s].y1) - r,
                   std::max(walls[s].x0, walls[s].x1) + r, std::max(walls[s].y0, walls[s].y1) + r};
    }
}

void NeighbourList::begin(const Grains& g, const Rect& bounds, double r_max, double skin,
                          const std::vector<Segment>& walls, int parts) {
    const int n = static_cast<int>(g.size());
    skin_ = skin;
    walls_ = &walls;
    boxes();
    cells_.build(g, bounds, 2 * r_max + skin);
    order_ = cells_.order();
    // After the caller's permute(order()), grain k is the k-th in cell order.
    cells_.renumber_to_order();
    parts_.resize(static_cast<std::size_t>(parts));
    for (Part& p : parts_) {
        p.nbr.clear();
        p.wall.clear();
        p.side.clear();
    }
    row_.assign(n + 1, 0);
    wall_row_.assign(n + 1, 0);
}

// Walls within r_i + skin. Most grains are far from every wall: a segment's bounding box, widened
// by a little more than that reach, rejects them without the exact test (a point outside the
// widened box is farther than the reach from the segment, so the list is the same).
void NeighbourList::add_walls(const Grains& g, int i, Part& out) const {
    const std::vector<Segment>& walls = *walls_;
    const double xi = g.x[i], yi = g.y[i];
    const bool capsules = !wall_radius_.empty();
    for (int s = 0; s < static_cast<int>(walls.size()); ++s) {
        const Box& b = box_[s];
        const double c = g.r[i] + skin_ + (capsules ? wall_radius_[s] : 0.0);
        const double wide = 1.001 * (g.r[i] + skin_);
        if (xi < b.x0 - wide || xi > b.x1 + wide || yi < b.y0 - wide || yi > b.y1 + wide) continue;
        double dx, dy;
        if (nearest_on_segment(walls[s], xi, yi, dx, dy) >= c * c) continue;
        out.wall.push_back(s);
        // The side of the line, where the projection falls inside the segment.
        const Segment& w = walls[s];
        const double ex = w.x1 - w.x0, ey = w.y1 - w.y0, len2 = ex * ex + ey * ey;
        const double u = len2 > 0 ? ((xi - w.x0) * ex + (yi - w.y0) * ey) / len2 : -1.0;
        const double cross = ex * (yi - w.y0) - ey * (xi - w.x0);
        out.side.push_back(static_cast<signed char>(u > 0 && u < 1 ? (cross >= 0 ? 1 : -1) : 0));
    }
}

void NeighbourList::search(const Grains& g, int part) {
    const int n = static_cast<int>(g.size());
    const int parts = static_cast<int>(parts_.size());
    const int b = static_cast<int>(static_cast<long>(n) * part / parts);
    const int e = static_cast<int>(static_cast<long>(n) * (part + 1) / parts);
    Part& p = parts_[static_cast<std::size_t>(part)];
    // Grains are numbered in cell order and the half stencil (own cell after i, E, and the row
    // above) only reaches cells later in that order, so every pair comes as (i, j > i), and the
    // parts, taken in order, list the rows in ascending i. row_[i + 1] holds row i's length
    // until finish() sums them.
    for (int i = b; i < e; ++i) {
        const std::size_t before = p.nbr.size(), walls_before = p.wall.size();
        cells_.for_each_partner(i, [&](int j) {
            if (near(g, i, j)) p.nbr.push_back(j);
        });
        add_walls(g, i, p);
        row_[i + 1] = static_cast<int>(p.nbr.size() - before);
        wall_row_[i + 1] = static_cast<int>(p.wall.size() - walls_before);
    }
}

void NeighbourList::finish(const Grains& g) {
    const int n = static_cast<int>(g.size());
    for (int i = 0; i < n; ++i) {
        row_[i + 1] += row_[i];
        wall_row_[i + 1] += wall_row_[i];
    }
    nbr_.clear();
    wall_.clear();
    wall_side_.clear();
    for (const Part& p : parts_) {
        nbr_.insert(nbr_.end(), p.nbr.begin(), p.nbr.end());
        wall_.insert(wall_.end(), p.wall.begin(), p.wall.end());
        wall_side_.insert(wall_side_.end(), p.side.begin(), p.side.end());
    }
    first_.resize(nbr_.size());
    for (int i = 0; i < n; ++i)
        for (int k = row_[i]; k < row_[i + 1]; ++k) first_[k] = i;
    wall_first_.resize(wall_.size());
    for (int i = 0; i < n; ++i)
        for (int q = wall_row_[i]; q < wall_row_[i + 1]; ++q) wall_first_[q] = i;
    // Transpose by counting sort: pair indices ascending within each j.
    in_row_.assign(n + 1, 0);
    for (int j : nbr_) ++in_row_[j + 1];
    for (int j = 0; j < n; ++j) in_row_[j + 1] += in_row_[j];
    in_pair_.resize(nbr_.size());
    fill_.assign(in_row_.begin(), in_row_.end() - 1);
    for (int k = 0; k < static_cast<int>(nbr_.size()); ++k) in_pair_[fill_[nbr_[k]]++] = k;

    x0_ = g.x;
    y0_ = g.y;
    drx_.clear();
    dry_.clear();
    if (reference_differences_) {
        drx_.resize(nbr_.size());
        dry_.resize(nbr_.size());
        for (std::size_t k = 0; k < nbr_.size(); ++k) {
            const int i = first_[k], j = nbr_[k];
            drx_[k] = reference_difference(x0_[i], x0_[j]);
            dry_[k] = reference_difference(y0_[i], y0_[j]);
        }
    }
    generation_ = g.generation;
    ++builds_;
}

double NeighbourList::max_displacement2(const Grains& g) const {
    if (g.size() != x0_.size() || g.generation != generation_)
        return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
        const double dx = g.x[i] - x0_[i], dy = g.y[i] - y0_[i];
        worst = std::max(worst, dx * dx + dy * dy);
    }
    return worst;
}

}  // namespace granflow::physics
