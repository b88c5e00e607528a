// The integrator's per-grain loops: the first half kick and drift, and the second half kick with
// the step guard, of velocity Verlet (world.hpp; the default); or, with Euler = true
// (numerics.integrator = "symplectic_euler"), the one kick and drift of semi-implicit (symplectic)
// Euler and the guard alone. They are element by element (no sum whose order
// could depend on the vector width; the reductions are exact max, min and or), so every target
// gives the same bits. Each is written once and compiled twice, told apart by the tag Isa:
// isa_baseline in world.cpp for the build's target, isa_avx512 in avx512.cpp with AVX-512 code
// generation; drift_any() and kick_any() pick one at run time, as the pair kernel does
// (avx512_kernel(), pair_kernel.hpp).
#pragma once
#include <algorithm>
#include <limits>

#include "physics/geometry.hpp"
#include "physics/pair_kernel.hpp"

namespace granflow::physics {

struct isa_baseline {};
struct isa_avx512 {};

// The hot per-grain arrays of one step, as unaliased pointers so the loops vectorise.
struct StepArrays {
    double *x, *y, *vx, *vy, *w, *px, *py, *pw;
    const double *fx, *fy, *tq, *inv_m, *inv_I, *x0, *y0;
};

// First half kick and drift, with the predicted velocity v(t+dt) = v(t+dt/2) + a(t) dt/2 for
// the velocity-dependent forces; returns the largest squared displacement since the neighbour
// list was built (when Check) for its validity test.
//
// With Euler: semi-implicit (symplectic) Euler, kick then drift (Hairer, Lubich & Wanner,
// Geometric Numerical Integration, 2nd ed. 2006, section I.1.2, "symplectic Euler method";
// Allen & Tildesley, Computer Simulation of Liquids, 2nd ed. 2017, section 3.2.1):
//   v(t+dt) = v(t) + a(x(t), v(t)) dt;  x(t+dt) = x(t) + v(t+dt) dt,
// first order (global error O(dt)), symplectic for conservative forces (bounded energy error
// O(dt)). a(t) is the force the last step computed at x(t) with the velocities it was given,
// which for this scheme are v(t) itself: the predicted velocity written here is v(t+dt), so the
// next force evaluation sees the current velocity (no prediction: the first-order scheme does
// not need one). One kick per step instead of two half kicks; the same force evaluations.
template <class Isa, bool Friction, bool Check, bool Euler = false>
double drift(const StepArrays& a, int b, int e, double dt, double grav) {
    double* __restrict x = a.x;
    double* __restrict y = a.y;
    double* __restrict vx = a.vx;
    double* __restrict vy = a.vy;
    double* __restrict w = a.w;
    double* __restrict px = a.px;
    double* __restrict py = a.py;
    double* __restrict pw = a.pw;
    const double* __restrict fx = a.fx;
    const double* __restrict fy = a.fy;
    const double* __restrict tq = a.tq;
    const double* __restrict inv_m = a.inv_m;
    const double* __restrict inv_I = a.inv_I;
    const double* __restrict x0 = a.x0;
    const double* __restrict y0 = a.y0;
    const double h = 0.5 * dt;
    double disp2 = 0;
#pragma omp simd reduction(max : disp2)
    for (int i = b; i < e; ++i) {
        const double ax = fx[i] * inv_m[i], ay = fy[i] * inv_m[i] - grav;
        if constexpr (Euler) {
            const double nvx = vx[i] + dt * ax, nvy = vy[i] + dt * ay;
            vx[i] = nvx;
            vy[i] = nvy;
            x[i] += dt * nvx;
            y[i] += dt * nvy;
            px[i] = nvx;
            py[i] = nvy;
            if constexpr (Friction) {
                const double nw = w[i] + dt * (tq[i] * inv_I[i]);
                w[i] = nw;
                pw[i] = nw;
            }
        } else {
            const double hvx = vx[i] + h * ax, hvy = vy[i] + h * ay;
            vx[i] = hvx;
            vy[i] = hvy;
            x[i] += dt * hvx;
            y[i] += dt * hvy;
            px[i] = hvx + h * ax;
            py[i] = hvy + h * ay;
            if constexpr (Friction) {
                const double al = tq[i] * inv_I[i];
                const double hw = w[i] + h * al;
                w[i] = hw;
                pw[i] = hw + h * al;
            }
        }
        if constexpr (Check) {
            const double ddx = x[i] - x0[i], ddy = y[i] - y0[i];
            disp2 = std::max(disp2, ddx * ddx + ddy * ddy);
        }
    }
    return disp2;
}

struct KickOut {
    double ymin;  // lowest centre (for the sink)
    int bad;      // a non-finite value or a grain outside the container
};

// Where the step guard lets a centre be: inside the container box, except that below open_below
// (Config::open_below: the grain has left through the opening) only y is checked, since nothing
// confines a falling grain sideways on its way to the sink. Bitwise & and | (no short-circuit
// branches), so the kick's loop vectorises; false for a NaN coordinate.
inline bool guard_inside(double x, double y, const Rect& box, double open_below) {
    return (((x >= box.x0) & (x <= box.x1)) | (y < open_below)) & (y >= box.y0) & (y <= box.y1);
}

// Second half kick, with the step guard: every comparison with a NaN is false, so one range test
// per coordinate (guard_inside) and v * 0 == 0 per velocity catch NaN, infinities and escapes at
// no real cost. With Euler no kick (the drift made the step's one kick): the guard alone, which
// also tests the new forces (f * 0 == 0), since the next drift is the first to use them.
template <class Isa, bool Friction, bool Euler = false>
KickOut kick(const StepArrays& a, int b, int e, double dt, double grav, const Rect& box, double open_below) {
    double* __restrict vx = a.vx;
    double* __restrict vy = a.vy;
    double* __restrict w = a.w;
    const double* __restrict y = a.y;
    const double* __restrict fx = a.fx;
    const double* __restrict fy = a.fy;
    const double* __restrict tq = a.tq;
    const double* __restrict inv_m = a.inv_m;
    const double* __restrict inv_I = a.inv_I;
    const double h = 0.5 * dt;
    const double* __restrict x = a.x;
    double ymin = std::numeric_limits<double>::infinity();
    int bad = 0;
#pragma omp simd reduction(min : ymin) reduction(| : bad)
    for (int i = b; i < e; ++i) {
        double ok;
        if constexpr (Euler) {
            ok = vx[i] * 0 + vy[i] * 0 + fx[i] * 0 + fy[i] * 0;
            if constexpr (Friction) ok += w[i] * 0 + tq[i] * 0;
        } else {
            vx[i] += h * fx[i] * inv_m[i];
            vy[i] += h * (fy[i] * inv_m[i] - grav);
            ok = vx[i] * 0 + vy[i] * 0;
            if constexpr (Friction) {
                w[i] += h * tq[i] * inv_I[i];
                ok += w[i] * 0;
            }
        }
        bad |= static_cast<int>(!(guard_inside(x[i], y[i], box, open_below) & (ok == 0)));
        // std::min's value, written as a select of values: std::min returns a reference, which
        // GCC 12 vectorised as a masked gather from &ymin or &y[i] (half of this loop's time on
        // state B, perf annotate); the same result for every y (a NaN keeps ymin, as before).
        const double yi = y[i];
        ymin = yi < ymin ? yi : ymin;
    }
    return {ymin, bad};
}

#define GRANFLOW_INTEGRATE_INSTANCES(X)                                                         \
    X(double drift<isa_avx512, true, true, false>(const StepArrays&, int, int, double, double))  \
    X(double drift<isa_avx512, true, false, false>(const StepArrays&, int, int, double, double)) \
    X(double drift<isa_avx512, false, true, false>(const StepArrays&, int, int, double, double)) \
    X(double drift<isa_avx512, false, false, false>(const StepArrays&, int, int, double, double)) \
    X(double drift<isa_avx512, true, true, true>(const StepArrays&, int, int, double, double))   \
    X(double drift<isa_avx512, true, false, true>(const StepArrays&, int, int, double, double))  \
    X(double drift<isa_avx512, false, true, true>(const StepArrays&, int, int, double, double))  \
    X(double drift<isa_avx512, false, false, true>(const StepArrays&, int, int, double, double)) \
    X(KickOut kick<isa_avx512, true, false>(const StepArrays&, int, int, double, double, const Rect&, double)) \
    X(KickOut kick<isa_avx512, false, false>(const StepArrays&, int, int, double, double, const Rect&, double)) \
    X(KickOut kick<isa_avx512, true, true>(const StepArrays&, int, int, double, double, const Rect&, double)) \
    X(KickOut kick<isa_avx512, false, true>(const StepArrays&, int, int, double, double, const Rect&, double))
#if defined(GRANFLOW_HAVE_AVX512_KERNEL)
#define GRANFLOW_INTEGRATE_EXTERN(...) extern template __VA_ARGS__;
GRANFLOW_INTEGRATE_INSTANCES(GRANFLOW_INTEGRATE_EXTERN)
#undef GRANFLOW_INTEGRATE_EXTERN
#endif

// The step's loops for the scene's integrator (Config::integrator: `euler` picks the symplectic
// Euler instances; one test per call, not per grain) and the machine's instruction set.
template <bool Friction, bool Check>
double drift_any(const StepArrays& a, int b, int e, double dt, double grav, bool euler) {
#if defined(GRANFLOW_HAVE_AVX512_KERNEL)
    if (avx512_kernel())
        return euler ? drift<isa_avx512, Friction, Check, true>(a, b, e, dt, grav)
                     : drift<isa_avx512, Friction, Check, false>(a, b, e, dt, grav);
#endif
    return euler ? drift<isa_baseline, Friction, Check, true>(a, b, e, dt, grav)
                 : drift<isa_baseline, Friction, Check, false>(a, b, e, dt, grav);
}

template <bool Friction>
KickOut kick_any(const StepArrays& a, int b, int e, double dt, double grav, const Rect& box, double open_below,
                 bool euler) {
#if defined(GRANFLOW_HAVE_AVX512_KERNEL)
    if (avx512_kernel())
        return euler ? kick<isa_avx512, Friction, true>(a, b, e, dt, grav, box, open_below)
                     : kick<isa_avx512, Friction, false>(a, b, e, dt, grav, box, open_below);
#endif
    return euler ? kick<isa_baseline, Friction, true>(a, b, e, dt, grav, box, open_below)
                 : kick<isa_baseline, Friction, false>(a, b, e, dt, grav, box, open_below);
}

}  // namespace granflow::physics
