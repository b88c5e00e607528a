#include "physics/neighbours.hpp"

#include <algorithm>
#include <limits>

namespace granflow::physics {

void NeighbourList::build(Grains& g, const Rect& bounds, double r_max, double skin, bool brute_force,
                          const std::vector<Segment>& walls) {
    const double reach = 2 * r_max + skin;
    const int n = static_cast<int>(g.size());
    row_.assign(n + 1, 0);
    nbr_.clear();
    auto near = [&](int i, int j) {
        const double dx = g.x[i] - g.x[j], dy = g.y[i] - g.y[j], c = g.r[i] + g.r[j] + skin;
        return dx * dx + dy * dy < c * c;
    };
    if (brute_force) {
        for (int i = 0; i < n; ++i) {
            for (int j = i + 1; j < n; ++j)
                if (near(i, j)) nbr_.push_back(j);
            row_[i + 1] = static_cast<int>(nbr_.size());
        }
    } else {
        cells_.build(g, bounds, reach);
        g.permute(cells_.order());
        cells_.renumber_to_order();
        // Grains are now numbered in cell order and the half stencil (own cell after i, E, and the
        // row above) only reaches cells later in that order, so every pair comes as (i, j > i)
        // with i ascending: the rows fill in one pass.
        int current = 0;
        cells_.for_each_pair([&](int i, int j) {
            if (!near(i, j)) return;
            while (current < i) row_[++current] = static_cast<int>(nbr_.size());
            nbr_.push_back(j);
        });
        while (current < n) row_[++current] = static_cast<int>(nbr_.size());
    }
    first_.resize(nbr_.size());
    for (int i = 0; i < n; ++i)
        for (int k = row_[i]; k < row_[i + 1]; ++k) first_[k] = i;
    // Transpose by counting sort: pair indices ascending within each j.
    in_row_.assign(n + 1, 0);
    for (int j : nbr_) ++in_row_[j + 1];
    for (int j = 0; j < n; ++j) in_row_[j + 1] += in_row_[j];
    in_pair_.resize(nbr_.size());
    std::vector<int> fill(in_row_.begin(), in_row_.end() - 1);
    for (int k = 0; k < static_cast<int>(nbr_.size()); ++k) in_pair_[fill[nbr_[k]]++] = k;

    // Walls within r_i + skin. Most grains are far from every wall: a segment's bounding box,
    // widened by a little more than that reach, rejects them without the exact test (a point
    // outside the widened box is farther than the reach from the segment, so the list is the same).
    struct Box {
        double x0, y0, x1, y1;
    };
    std::vector<Box> box(walls.size());
    for (std::size_t s = 0; s < walls.size(); ++s)
        box[s] = {std::min(walls[s].x0, walls[s].x1), std::min(walls[s].y0, walls[s].y1),
                  std::max(walls[s].x0, walls[s].x1), std::max(walls[s].y0, walls[s].y1)};
    wall_row_.assign(n + 1, 0);
    wall_.clear();
    for (int i = 0; i < n; ++i) {
        const double c = g.r[i] + skin, wide = 1.001 * c;
        const double xi = g.x[i], yi = g.y[i];
        for (int s = 0; s < static_cast<int>(walls.size()); ++s) {
            const Box& b = box[s];
            if (xi < b.x0 - wide || xi > b.x1 + wide || yi < b.y0 - wide || yi > b.y1 + wide) continue;
            double dx, dy;
            if (nearest_on_segment(walls[s], xi, yi, dx, dy) < c * c) wall_.push_back(s);
        }
        wall_row_[i + 1] = static_cast<int>(wall_.size());
    }

    x0_ = g.x;
    y0_ = g.y;
    skin_ = skin;
    generation_ = g.generation;
    ++builds_;
}

double NeighbourList::max_displacement2(const Grains& g) const {
    if (g.size() != x0_.size() || g.generation != generation_) return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
        const double dx = g.x[i] - x0_[i], dy = g.y[i] - y0_[i];
        worst = std::max(worst, dx * dx + dy * dy);
    }
    return worst;
}

}  // namespace granflow::physics
