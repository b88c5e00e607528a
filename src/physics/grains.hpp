// Grain state as struct-of-arrays. Hot data (position, velocity, spin, force, torque, and the
// predicted velocities the force loop reads) is kept apart from cold data (id, insertion time).
// Removal is swap-remove: the last grain moves into the hole, so indices are not stable; ids are.
#pragma once
#include <cstdint>
#include <vector>

namespace granflow::physics {

struct Grains {
    // hot
    std::vector<double> x, y, vx, vy, w;  // m, m/s, rad/s
    std::vector<double> fx, fy, tq;       // contact force (N) and torque (N m) of the last step
    std::vector<double> px, py, pw;       // velocities predicted at t + dt (see World::step)
    std::vector<double> r, inv_m, inv_I;  // radius, 1/mass, 1/moment of inertia
    // cold
    std::vector<double> m;
    std::vector<std::uint64_t> id;
    std::vector<double> t_insert;

    // Changes whenever a grain is added or removed (indices move): neighbour lists check it.
    std::uint64_t generation = 0;

    std::size_t size() const { return x.size(); }

    void add(std::uint64_t gid, double xi, double yi, double vxi, double vyi, double radius,
             double mass, double inertia, double t) {
        x.push_back(xi);
        y.push_back(yi);
        vx.push_back(vxi);
        vy.push_back(vyi);
        w.push_back(0);
        fx.push_back(0);
        fy.push_back(0);
        tq.push_back(0);
        px.push_back(vxi);
        py.push_back(vyi);
        pw.push_back(0);
        r.push_back(radius);
        inv_m.push_back(1 / mass);
        inv_I.push_back(1 / inertia);
        m.push_back(mass);
        id.push_back(gid);
        t_insert.push_back(t);
        ++generation;
    }

    void swap_remove(std::size_t i) {
        auto sr = [i](auto& v) {
            v[i] = v.back();
            v.pop_back();
        };
        sr(x);
        sr(y);
        sr(vx);
        sr(vy);
        sr(w);
        sr(fx);
        sr(fy);
        sr(tq);
        sr(px);
        sr(py);
        sr(pw);
        sr(r);
        sr(inv_m);
        sr(inv_I);
        sr(m);
        sr(id);
        sr(t_insert);
        ++generation;
    }

    // Reorders every array: grain k of the result is grain order[k] of the input.
    void permute(const std::vector<int>& order) { permute_part(order, 0, 1); }
    // The same for arrays part, part + parts, ... of the kArrays: `parts` threads, one part each,
    // reorder all arrays between them.
    static constexpr int kArrays = 17;
    void permute_part(const std::vector<int>& order, int part, int parts) {
        std::vector<double>* doubles[] = {&x,  &y,  &vx, &vy, &w,     &fx,    &fy, &tq,
                                          &px, &py, &pw, &r,  &inv_m, &inv_I, &m,  &t_insert};
        std::vector<double> scratch;
        for (int a = part; a < kArrays; a += parts) {
            if (a < kArrays - 1) {
                std::vector<double>& v = *doubles[a];
                scratch.resize(order.size());
                for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
                v.swap(scratch);
            } else {
                std::vector<std::uint64_t> ids(order.size());
                for (std::size_t k = 0; k < order.size(); ++k) ids[k] = id[order[k]];
                id.swap(ids);
            }
        }
    }
};

}  // namespace granflow::physics
