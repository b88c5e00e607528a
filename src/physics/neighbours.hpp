// Neighbour search.
//
// CellList bins grains into cells no smaller than a given reach by a counting sort and visits
// pairs with a half stencil (own cell, E, NW, N, NE): each unordered pair once, in an order fixed
// by the grain order, so deterministic. Grains outside the grid's rectangle are clamped into its
// edge cells, which keeps every pair within reach (a clamped cell only holds more grains).
//
// NeighbourList is a Verlet list on top of it: every pair closer than r_i + r_j + skin, stored as
// a half list in CSR form (row i holds the j > i ... in list order) plus its transpose, so each
// grain can sum the forces of its pairs in a fixed order whatever thread computed them. It stays
// valid until some grain has moved more than skin / 2 since the build (then no pair outside the
// list can touch) or the set of grains changes. The same holds for the wall segments listed per
// grain (segments within r_i + skin), so the force loop visits only walls a grain may touch. At
// each build the grains are sorted by cell, for memory locality. build(..., brute_force = true)
// lists every pair and every wall for every grain, rebuilt each step: the O(N^2) reference the
// tests compare the cell search against (Config::brute_force).
#pragma once
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "physics/geometry.hpp"
#include "physics/grains.hpp"

namespace granflow::physics {

class CellList {
  public:
    static constexpr int kMaxCells = 1 << 22;
    void build(const Grains& g, const Rect& bounds, double min_cell) {
        x0_ = bounds.x0;
        y0_ = bounds.y0;
        // Cell counts computed in double and capped (cells larger than the reach stay valid), so
        // that no absurd domain makes an int overflow: at most kMaxCells cells in all.
        const double fx = std::floor((bounds.x1 - bounds.x0) / min_cell);
        const double fy = std::floor((bounds.y1 - bounds.y0) / min_cell);
        nx_ = static_cast<int>(std::clamp(fx, 1.0, static_cast<double>(kMaxCells)));
        ny_ = static_cast<int>(std::clamp(fy, 1.0, static_cast<double>(kMaxCells / nx_)));
        inv_hx_ = nx_ / (bounds.x1 - bounds.x0);
        inv_hy_ = ny_ / (bounds.y1 - bounds.y0);
        const std::size_t n = g.size(), nc = static_cast<std::size_t>(nx_) * ny_;
        start_.assign(nc + 1, 0);
        cell_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            int c = cell_of(g.x[i], g.y[i]);
            cell_[i] = c;
            ++start_[c + 1];
        }
        for (std::size_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
        items_.resize(n);
        fill_ = start_;
        for (std::size_t i = 0; i < n; ++i) items_[fill_[cell_[i]]++] = static_cast<int>(i);
    }

    // Grain indices in cell order (row by row, then by index within a cell).
    const std::vector<int>& order() const { return items_; }

    // After the grains were permuted into order(): grain k is now the k-th in cell order, so the
    // bins stay as they are and only the indices change (saves binning a second time).
    void renumber_to_order() {
        std::vector<int>& cell_sorted = fill_;  // scratch
        cell_sorted.resize(items_.size());
        for (std::size_t k = 0; k < items_.size(); ++k) cell_sorted[k] = cell_[items_[k]];
        cell_.swap(cell_sorted);
        for (std::size_t k = 0; k < items_.size(); ++k) items_[k] = static_cast<int>(k);
    }

    // f(j) for each partner j in the half stencil of the grain at position a of order(): the
    // grains after it in its own cell, then those of the cells E, NW, N and NE. After
    // renumber_to_order() position a is grain a.
    template <class F>
    void for_each_partner(int a, F&& f) const {
        const int c = cell_[items_[a]], cx = c % nx_, cy = c / nx_;
        for (int k = a + 1; k < start_[c + 1]; ++k) f(items_[k]);
        if (cx + 1 < nx_) visit_cell(c + 1, f);
        if (cy + 1 < ny_) {
            if (cx > 0) visit_cell(c + nx_ - 1, f);
            visit_cell(c + nx_, f);
            if (cx + 1 < nx_) visit_cell(c + nx_ + 1, f);
        }
    }

    // f(i, j) for each unordered pair of grains in the same or adjacent cells, cell by cell.
    template <class F>
    void for_each_pair(F&& f) const {
        for (int a = 0; a < static_cast<int>(items_.size()); ++a) {
            const int i = items_[a];
            for_each_partner(a, [&](int j) { f(i, j); });
        }
    }

  private:
    // Clamped in double before the conversion, so a grain far outside (or at 1e300, or NaN,
    // which the step guard then reports) is no overflow.
    static double clamp_cell(double c, int n) { return c > 0 ? (c < n - 1 ? c : n - 1.0) : 0.0; }
    int cell_of(double x, double y) const {
        const double cx = clamp_cell(std::floor((x - x0_) * inv_hx_), nx_);
        const double cy = clamp_cell(std::floor((y - y0_) * inv_hy_), ny_);
        return static_cast<int>(cy) * nx_ + static_cast<int>(cx);
    }
    template <class F>
    void visit_cell(int c, F& f) const {
        for (int k = start_[c]; k < start_[c + 1]; ++k) f(items_[k]);
    }

    double x0_ = 0, y0_ = 0, inv_hx_ = 1, inv_hy_ = 1;
    int nx_ = 1, ny_ = 1;
    std::vector<int> start_, fill_, items_, cell_;
};

// The reference difference of a pair from its grains' reference positions: the double
// difference rounded to float once (NeighbourList::drx_, the team's cross pairs).
inline float reference_difference(double a, double b) {
    return static_cast<float>(a - b);
}

class NeighbourList {
  public:
    // Sorts the grains by cell (unless brute force) and lists every pair within r_i + r_j + skin.
    void build(Grains& g, const Rect& bounds, double r_max, double skin, bool brute_force,
               const std::vector<Segment>& walls);

    // The same build in three parts, so that a thread team can share the middle one
    // (World::advance): begin() bins the grains (one thread), the caller then permutes them into
    // order() (Grains::permute_part, any split), search(g, p) lists the pairs and walls of part p
    // of `parts` (each part once, on any thread), finish() joins the parts (one thread). The
    // result does not depend on `parts`. Not for brute force.
    void begin(const Grains& g, const Rect& bounds, double r_max, double skin,
               const std::vector<Segment>& walls, int parts);
    const std::vector<int>& order() const { return order_; }
    void search(const Grains& g, int part);
    void finish(const Grains& g);

    bool valid_for(const Grains& g, double max_disp2) const {
        return g.generation == generation_ && g.size() == x0_.size() &&
               max_disp2 <= 0.25 * skin_ * skin_;
    }
    // Reference positions of the build (for the displacement check fused into the integrator).
    const double* x0() const { return x0_.data(); }
    const double* y0() const { return y0_.data(); }
    bool matches(const Grains& g) const {
        return g.generation == generation_ && g.size() == x0_.size();
    }
    // Largest squared displacement since the build.
    double max_displacement2(const Grains& g) const;

    std::size_t pairs() const { return nbr_.size(); }
    std::uint64_t builds() const { return builds_; }

    // Half list: row i is nbr_[row_[i] .. row_[i+1]), all j > i; each pair once. first_[k] is
    // the row of pair k (so pairs can be processed as one flat, vectorisable loop).
    std::vector<int> row_, nbr_, first_;
    // Transpose: for grain j, in_pair_[in_row_[j] .. in_row_[j+1]) are the pair indices k with
    // nbr_[k] == j, ascending.
    std::vector<int> in_row_, in_pair_;
    // Per pair k, with reference_differences(true) (numerics.precision = "mixed"): the pair's
    // relative position at the build rounded to float, drx_[k] = fl(x0_i - x0_j), dry_[k] =
    // fl(y0_i - y0_j) for (i, j) = (first_[k], nbr_[k]) (reference_difference): the mixed kernel
    // adds the grains' float displacements since the build to it (FloatRecords). Empty otherwise.
    std::vector<float> drx_, dry_;
    void set_reference_differences(bool on) { reference_differences_ = on; }
    bool reference_differences() const { return reference_differences_; }
    // Walls within r_i + skin of grain i: wall_[wall_row_[i] .. wall_row_[i+1]) (segment indices);
    // wall_first_[q] is the grain of candidate q.
    std::vector<int> wall_row_, wall_, wall_first_;
    // Per candidate q: the side of its segment's line the grain's centre was on at the build
    // (+1 left, -1 right), or 0 when its projection fell outside the segment (beside an end).
    // The general wall loop's crossing guard compares the centre's side with it.
    std::vector<signed char> wall_side_;

    // Capsule radii of the walls (a disk obstacle is a zero-length segment with a radius): a
    // wall is listed for grain i within r_i + radius + skin. Empty: all 0 (the paper's channel).
    void set_wall_radii(std::vector<double> radii) { wall_radius_ = std::move(radii); }
    const std::vector<double>& wall_radii() const { return wall_radius_; }

  private:
    friend struct Checkpoint;
    struct Part {
        std::vector<int> nbr, wall;
        std::vector<signed char> side;
    };
    struct Box {
        double x0, y0, x1, y1;
    };
    bool near(const Grains& g, int i, int j) const {
        const double dx = g.x[i] - g.x[j], dy = g.y[i] - g.y[j], c = g.r[i] + g.r[j] + skin_;
        return dx * dx + dy * dy < c * c;
    }
    void build_brute_force(const Grains& g, double skin, const std::vector<Segment>& walls);
    void boxes();
    void add_walls(const Grains& g, int i, Part& out) const;

    CellList cells_;
    std::vector<int> order_, fill_;
    std::vector<Part> parts_;
    std::vector<Box> box_;
    const std::vector<Segment>* walls_ = nullptr;
    std::vector<double> wall_radius_;
    Doubles x0_, y0_;
    bool reference_differences_ = false;
    double skin_ = 0;
    std::uint64_t generation_ = ~0ULL, builds_ = 0;
};

}  // namespace granflow::physics
