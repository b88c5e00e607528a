// Pass 1 of the force computation (World::forces_impl): the force of each listed pair, stored by
// pair. One formula, pair_math(), written over the value type: the portable kernel runs it on
// doubles in a loop the compiler vectorises; with AVX-512 the kernel below runs it on eight pairs
// at a time, loading the first grains' data from a contiguous window and the second grains' from
// packed per-grain records (GrainRecords) instead of gathering them array by array.
// Every lane computes the scalar formula with the same IEEE operations in the same order, so
// either kernel gives the same bits for any split of the pairs into threads and lanes (tested:
// tests/test_pair_kernel.cpp compares them on random pairs).
//
// The numerics choices (scene [numerics]) are template flags of the kernels: Mixed runs the
// formula in float from float inputs (pair_math_mixed; sixteen lanes of simd::V16 in the AVX-512
// kernel reading FloatRecords, outputs in float), Fma its fused multiply-adds (mul_add,
// laws.hpp); each choice gives the same bits in both kernels (tests/test_pair_kernel.cpp).
//
// Run-time dispatch: the AVX-512 kernel and the record packing are compiled in
// avx512.cpp alone, with AVX-512 code generation whatever the build's target; the
// rest of the build stays at the x86-64 baseline unless GRANFLOW_NATIVE is on. pair_kernel()
// calls it when avx512_kernel() says the CPU (and the OS) has the instructions, checked once.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "physics/grains.hpp"
#include "physics/laws.hpp"
#include "physics/records.hpp"
#include "physics/simd.hpp"

namespace granflow::physics {

template <class Normal>
struct PairArrays {
    const double *x, *y, *px, *py, *pw, *r;
    const int *first, *nbr;  // pair k is (first[k], nbr[k]); first[] ascending
    int n;                   // grains
    double *pfx, *pfy, *pti, *ptj;
    Normal law;
    double gs, mu;
    const double* rec;  // GrainRecords of the same grains for the AVX-512 kernel, or nullptr
    // The outputs of the mixed-precision kernels (numerics.precision = "mixed"), per pair in
    // single precision, instead of pfx .. ptj; set by the caller after of().
    float *qfx = nullptr, *qfy = nullptr, *qti = nullptr, *qtj = nullptr;
    // Their inputs besides the grains' arrays: the neighbour list's reference positions (x0, y0,
    // NeighbourList::x0()), each pair's reference difference (drx[k], dry[k] = fl(x0_i - x0_j),
    // fl(y0_i - y0_j): NeighbourList::drx_), and the FloatRecords of the grains for the AVX-512
    // kernel (or nullptr: it reads the double arrays, as without GrainRecords).
    const double *x0 = nullptr, *y0 = nullptr;
    const float *drx = nullptr, *dry = nullptr;
    const FloatRecords* frec = nullptr;

    // The arrays of grains g, pairs (first[k], nbr[k]), outputs per pair.
    static PairArrays of(const Grains& g, const int* first, const int* nbr, double* fx, double* fy,
                         double* ti, double* tj, const Normal& law, double gs, double mu,
                         const double* rec) {
        return {g.x.data(),  g.y.data(),  g.px.data(),
                g.py.data(), g.pw.data(), g.r.data(),
                first,       nbr,         static_cast<int>(g.size()),
                fx,          fy,          ti,
                tj,          law,         gs,
                mu,          rec};
    }
};

template <class T>
struct PairForce {
    T fx, fy, ti, tj;  // force on the first grain, torques on both
};

// What pair_math computes on the way, for the contact list (World::contact_forces): the unit
// normal n (from the second grain to the first), the overlap, the normal force along n and the
// tangential force along t = (-n_y, n_x) on the first grain. The kernels pass NoPairDetail, whose
// keep() does nothing, so their arithmetic is the formula's alone.
struct NoPairDetail {
    template <class T>
    void keep(const T&, const T&, const T&, const T&, const T&) {}
};
template <class T>
struct PairDetail {
    T nx{}, ny{}, delta{}, fn{}, ft{};
    void keep(const T& nx_, const T& ny_, const T& delta_, const T& fn_, const T& ft_) {
        nx = nx_;
        ny = ny_;
        delta = delta_;
        fn = fn_;
        ft = ft_;
    }
};

// One pair, first grain i, second j (MODEL.md "Contact forces", laws.hpp for the conventions),
// from the pair's relative position (dx, dy) = x_i - x_j and velocity (dvx, dvy) = v_i - v_j:
// n from j to i, overlap delta = r_i + r_j - |x_i - x_j|, normal force law(delta, v_n) along n,
// tangential force (viscous, capped by Coulomb) along t = (-n_y, n_x). Pairs apart (not
// touching) give exact zeros; coincident centres (d2 == 0 while touching) are flagged in `bad`.
// T is double or simd::V8 (numerics.precision = "double"), float or simd::V16 ("mixed": the
// caller forms the relative position from the pair's reference difference and the grains'
// displacements since the list's build, pair_math_mixed, so the overlap keeps its precision
// relative to the diameter however large the coordinates are; docs/ACCURACY.md).
// With Fma (numerics.fma = true) these products are fused with the sum that follows them, each
// one fma: d2 = fma(dx, dx, dy dy); v_n = fma(dvx, n_x, dvy n_y); the law's k delta - gamma v_n
// = fma(k, delta, -(gamma v_n)) (laws.hpp); v_s's fma(dvx, t_x, dvy t_y) - fma(a_i, w_i, a_j w_j);
// f_x = fma(f_t, t_x, f_n n_x), f_y = fma(f_t, t_y, f_n n_y). Without, each operation is rounded
// as written.
template <bool Friction, bool Fma, class T, class Normal, class Mask, class Detail = NoPairDetail>
inline PairForce<T> pair_math_rel(T dx, T dy, T ri, T rj, T dvx, T dvy, T pwi, T pwj,
                                  const Normal& law, double gs, double mu, Mask& bad,
                                  Detail&& detail = Detail{}) {
    PairForce<T> o;
    const T rs = ri + rj;
    const T d2 = mul_add<Fma>(dx, dx, dy * dy);
    const auto touch = less(d2, rs * rs);
    bad = static_cast<Mask>(touch & is_zero(d2));
    using std::sqrt;
    const T dist = sqrt(d2);
    const T inv = T(1.0) / select(less(T(0.0), dist), dist, T(1.0));
    const T nx = dx * inv, ny = dy * inv;
    const T delta = select(touch, rs - dist, T(0.0));
    const T fn =
        select(touch, law.template force<Fma>(delta, mul_add<Fma>(dvx, nx, dvy * ny)), T(0.0));
    o.fx = fn * nx;
    o.fy = fn * ny;
    if constexpr (Friction) {
        // The contact point is the middle of the overlap: lever arms a_i = r_i - delta/2 and
        // a_j = r_j - delta/2 add up to the distance of the centres, so the pair's torques
        // cancel its orbital torque and angular momentum is conserved exactly.
        const T ai = ri - T(0.5) * delta, aj = rj - T(0.5) * delta;
        const T tx = -ny, ty = nx;
        const T vs = mul_add<Fma>(dvx, tx, dvy * ty) - mul_add<Fma>(ai, pwi, aj * pwj);
        const T ft = tangential(vs, gs, mu, fn);  // 0 when fn = 0 (cap mu fn)
        o.fx = add_mul<Fma>(o.fx, ft, tx);
        o.fy = add_mul<Fma>(o.fy, ft, ty);
        // Torque of f t applied at -a_i n on i and of -f t at +a_j n on j: -a f on both.
        o.ti = -ai * ft;
        o.tj = -aj * ft;
        detail.keep(nx, ny, delta, fn, ft);
    } else {
        detail.keep(nx, ny, delta, fn, T(0.0));
    }
    return o;
}

// The same from the two grains' positions and velocities, all in T (the double choice).
template <bool Friction, bool Fma = false, class T, class Normal, class Mask,
          class Detail = NoPairDetail>
inline PairForce<T> pair_math(T xi, T yi, T ri, T pxi, T pyi, T pwi, T xj, T yj, T rj, T pxj, T pyj,
                              T pwj, const Normal& law, double gs, double mu, Mask& bad,
                              Detail&& detail = Detail{}) {
    return pair_math_rel<Friction, Fma>(xi - xj, yi - yj, ri, rj, pxi - pxj, pyi - pyj, pwi, pwj,
                                        law, gs, mu, bad, std::forward<Detail>(detail));
}

// The mixed-precision pair of grains i and j (numerics.precision = "mixed"): each grain's
// displacement since the list's build and its predicted velocity, spin and radius rounded to
// float (what FloatRecords holds), the relative position as the pair's reference difference
// (drx, dry: fl(x0_i - x0_j), fl(y0_i - y0_j)) plus the difference of the displacements, the
// relative velocity as the difference of the rounded velocities, and the rest of the formula in
// float (pair_math_rel). The portable kernel's arithmetic, and the tests' reference for the
// sixteen-lane kernel.
struct MixedGrain {
    float ux, uy, px, py, pw, r;
};
inline MixedGrain mixed_grain(double x, double y, double x0, double y0, double px, double py,
                              double pw, double r) {
    return {static_cast<float>(x - x0), static_cast<float>(y - y0), static_cast<float>(px),
            static_cast<float>(py),     static_cast<float>(pw),     static_cast<float>(r)};
}
template <bool Friction, bool Fma, class Normal>
inline PairForce<float> pair_math_mixed(const MixedGrain& i, const MixedGrain& j, float drx,
                                        float dry, const Normal& law, double gs, double mu,
                                        bool& bad) {
    return pair_math_rel<Friction, Fma>(drx + (i.ux - j.ux), dry + (i.uy - j.uy), i.r, j.r,
                                        i.px - j.px, i.py - j.py, i.pw, j.pw, law, gs, mu, bad);
}

// Forces of pairs [k0, k1) of the list, portable, with the outputs in P: double (pair_math, into
// a.pfx .. a.ptj) or float (numerics.precision = "mixed": pair_math_mixed from the double arrays
// and a.x0, a.y0, a.drx, a.dry, into a.qfx .. a.qtj, the scalar reference of the sixteen-lane
// kernel, the same bits). Returns 1 if two touching
// grains share a centre.
template <class P, class Normal, bool Friction, bool Fma>
int pair_kernel_portable_in(const PairArrays<Normal>& a, int k0, int k1) {
    constexpr bool mixed = std::is_same_v<P, float>;
    const double* __restrict x = a.x;
    const double* __restrict y = a.y;
    const double* __restrict px = a.px;
    const double* __restrict py = a.py;
    const double* __restrict pw = a.pw;
    const double* __restrict r = a.r;
    const int* __restrict first = a.first;
    const int* __restrict nbr = a.nbr;
    const double* __restrict x0 = a.x0;
    const double* __restrict y0 = a.y0;
    const float* __restrict drx = a.drx;
    const float* __restrict dry = a.dry;
    P* __restrict pfx;
    P* __restrict pfy;
    P* __restrict pti;
    P* __restrict ptj;
    if constexpr (mixed) {
        pfx = a.qfx, pfy = a.qfy, pti = a.qti, ptj = a.qtj;
    } else {
        pfx = a.pfx, pfy = a.pfy, pti = a.pti, ptj = a.ptj;
    }
    const Normal law = a.law;
    const double gs = a.gs, mu = a.mu;
    int coincident = 0;
#pragma omp simd reduction(| : coincident)
    for (int k = k0; k < k1; ++k) {
        const int i = first[k], j = nbr[k];
        // Without friction the spins are not read.
        const double pwi = Friction ? pw[i] : 0.0, pwj = Friction ? pw[j] : 0.0;
        bool bad = false;
        PairForce<P> o;
        if constexpr (mixed)
            o = pair_math_mixed<Friction, Fma>(
                mixed_grain(x[i], y[i], x0[i], y0[i], px[i], py[i], pwi, r[i]),
                mixed_grain(x[j], y[j], x0[j], y0[j], px[j], py[j], pwj, r[j]), drx[k], dry[k], law,
                gs, mu, bad);
        else
            o = pair_math<Friction, Fma>(x[i], y[i], r[i], px[i], py[i], pwi, x[j], y[j], r[j],
                                         px[j], py[j], pwj, law, gs, mu, bad);
        coincident |= bad ? 1 : 0;
        if constexpr (Friction) {
            pti[k] = o.ti;
            ptj[k] = o.tj;
        }
        pfx[k] = o.fx;
        pfy[k] = o.fy;
    }
    return coincident;
}
template <class Normal, bool Friction, bool Fma = false>
int pair_kernel_portable(const PairArrays<Normal>& a, int k0, int k1) {
    return pair_kernel_portable_in<double, Normal, Friction, Fma>(a, k0, k1);
}
template <class Normal, bool Friction, bool Fma>
int pair_kernel_portable_mixed(const PairArrays<Normal>& a, int k0, int k1) {
    return pair_kernel_portable_in<float, Normal, Friction, Fma>(a, k0, k1);
}

// The pair formula of the Cundall-Strack spring (contact.tangential = "spring", laws.hpp): the
// same normal force and lever arms as pair_math, the tangential force from the contact's stored
// displacement, written once over the value type (double in the portable kernel and the contact
// list, simd::V8 in the AVX-512 kernel) from the pair's relative position (dx, dy) = x_i - x_j and
// velocity (dvx, dvy): each lane computes the scalar code's IEEE operations in its order, and a
// pair apart (or with coincident centres, flagged in `bad`) gives exact zeros. Update: the force
// loop (xi_out = spring_update(xi_in, ...)); otherwise the contact list, where xi_in is the stored
// displacement of the last force evaluation and xi_out = xi_in. A pair apart gives xi_out = 0: the
// history of an open contact is zero. In double precision, products and sums rounded as written
// (numerics.fma is refused with the spring).
template <bool Update, class T, class Normal, class Mask, class Detail = NoPairDetail>
inline PairForce<T> pair_math_spring_rel(T dx, T dy, T ri, T rj, T dvx, T dvy, T pwi, T pwj,
                                         const Normal& law, double gs, double mu, double kt_ratio,
                                         double dt, T xi_in, T& xi_out, Mask& bad,
                                         Detail&& detail = Detail{}) {
    const T zero(0.0);
    const T rs = ri + rj;
    const T d2 = dx * dx + dy * dy;
    const auto near = less(d2, rs * rs);
    bad = static_cast<Mask>(near & is_zero(d2));
    // Touching with distinct centres and a positive overlap: d2 < rs^2, d2 != 0 (d2 >= 0, a sum of
    // squares) and dist < rs. The last is not implied by the first: d2 < fl(rs^2) allows dist =
    // fl(sqrt(d2)) to round to rs or one unit in the last place above it (fl(rs^2) may round up),
    // an overlap of 0 or less, whose stiffness k_t would be 0 or a NaN and the spring's
    // truncation a division by it; such a pair is apart. (In float, the mixed kernels, this
    // happens in dense packs.) A mask is a plain integer, so the tests are the laws' comparisons.
    auto touch = static_cast<Mask>(near & less(zero, d2));
    auto apart = [&] {
        xi_out = zero;
        detail.keep(zero, zero, zero, zero, zero);
        return PairForce<T>{zero, zero, zero, zero};
    };
    if constexpr (std::is_arithmetic_v<T>)  // one pair: skip the formula when apart
        if (!touch) return apart();
    using std::sqrt;
    const T dist = sqrt(d2);
    touch = static_cast<Mask>(touch & less(dist, rs));
    if constexpr (std::is_arithmetic_v<T>)
        if (!touch) return apart();
    const T safe = select(touch, dist, T(1.0));  // dist where they touch (no division by 0)
    const T nx = dx / safe, ny = dy / safe;
    const T delta = rs - dist;
    const T fn = law.template force<false>(delta, dvx * nx + dvy * ny);
    const T ai = ri - T(0.5) * delta, aj = rj - T(0.5) * delta;  // as pair_math
    const T tx = -ny, ty = nx;
    const T vs = dvx * tx + dvy * ty - (ai * pwi + aj * pwj);
    const T kt = T(kt_ratio) * law.stiffness(delta);
    const T cap = T(mu) * fn, gst = T(gs);
    const T s = Update ? spring_update(xi_in, vs, T(dt), kt, gst, cap) : xi_in;
    const T ft = spring_force(s, vs, kt, gst, cap);
    xi_out = select(touch, s, zero);
    PairForce<T> o;
    o.fx = select(touch, fn * nx + ft * tx, zero);
    o.fy = select(touch, fn * ny + ft * ty, zero);
    o.ti = select(touch, -ai * ft, zero);
    o.tj = select(touch, -aj * ft, zero);
    detail.keep(select(touch, nx, zero), select(touch, ny, zero), select(touch, delta, zero),
                select(touch, fn, zero), select(touch, ft, zero));
    return o;
}

// The same from the two grains' positions and velocities (the portable kernel, the contact list).
template <bool Update, class Normal, class Detail = NoPairDetail>
inline PairForce<double> pair_math_spring(double xi, double yi, double ri, double pxi, double pyi,
                                          double pwi, double xj, double yj, double rj, double pxj,
                                          double pyj, double pwj, const Normal& law, double gs,
                                          double mu, double kt_ratio, double dt, double xi_in,
                                          double& xi_out, bool& bad, Detail&& detail = Detail{}) {
    return pair_math_spring_rel<Update>(xi - xj, yi - yj, ri, rj, pxi - pxj, pyi - pyj, pwi, pwj,
                                        law, gs, mu, kt_ratio, dt, xi_in, xi_out, bad,
                                        std::forward<Detail>(detail));
}

// The history arrays of the spring kernel, in the neighbour list's order: pair k's stored
// displacement is xi_in[pair[k]] (pair null: xi_in[k], read as a stream; a team's cross pairs
// name the list pair they repeat), its new one goes to xi_out[k], beside the pair's force.
struct SpringHistory {
    const double* xi_in;
    const int* pair;
    double* xi_out;
    double kt_ratio, dt;
    // With Rolling (contact.rolling = "sds"): the rolling displacements, read and written as xi.
    const double* roll_in = nullptr;
    double* roll_out = nullptr;
    RollingLaw roll{};
};

// The rolling torques of a pair (laws.hpp, rolling_torque, R_eff = r_i r_j / (r_i + r_j)) added
// to o; its new rolling displacement, 0 when the grains do not touch (delta is 0 then). Over the
// value type, as pair_math_spring_rel.
template <bool Update, class T>
inline void add_rolling(PairForce<T>& o, const RollingLaw& law, T ri, T rj, T pwi, T pwj,
                        const PairDetail<T>& d, double dt, T roll_in, T& roll_out) {
    const T zero(0.0);
    const auto touch = less(zero, d.delta);
    T out;
    const T t =
        rolling_torque<Update>(law, ri * rj / (ri + rj), pwi, pwj, d.fn, T(dt), roll_in, out);
    roll_out = select(touch, out, zero);
    o.ti = select(touch, o.ti + t, o.ti);
    o.tj = select(touch, o.tj - t, o.tj);
}

// Forces of pairs [k0, k1) with the spring (and with Rolling the rolling resistance), portable,
// in P: double (the positions' and velocities' differences in double, outputs in a.pfx .. a.ptj)
// or float (numerics.precision = "mixed": the inputs pair_math_mixed forms, the pair's reference
// difference plus the grains' rounded displacements since the list's build, the rounded
// velocities, spins and radii; outputs in a.qfx .. a.qtj). Either way the history stays in its
// double arrays (so the checkpoint keeps its format): in float the stored displacement is rounded
// on the way in and the new one, a float, is stored exactly. The float loop is the tests'
// reference for the sixteen-lane kernel (the same bits). Returns 1 if two touching grains share a
// centre.
template <class P, class Normal, bool Rolling>
int pair_kernel_spring_portable_in(const PairArrays<Normal>& a, const SpringHistory& h, int k0,
                                   int k1) {
    constexpr bool mixed = std::is_same_v<P, float>;
    P* out[4];
    if constexpr (mixed)
        out[0] = a.qfx, out[1] = a.qfy, out[2] = a.qti, out[3] = a.qtj;
    else
        out[0] = a.pfx, out[1] = a.pfy, out[2] = a.pti, out[3] = a.ptj;
    int coincident = 0;
    for (int k = k0; k < k1; ++k) {
        const int i = a.first[k], j = a.nbr[k];
        P dx, dy, ri, rj, dvx, dvy, pwi, pwj;
        if constexpr (mixed) {
            const MixedGrain gi =
                mixed_grain(a.x[i], a.y[i], a.x0[i], a.y0[i], a.px[i], a.py[i], a.pw[i], a.r[i]);
            const MixedGrain gj =
                mixed_grain(a.x[j], a.y[j], a.x0[j], a.y0[j], a.px[j], a.py[j], a.pw[j], a.r[j]);
            dx = a.drx[k] + (gi.ux - gj.ux), dy = a.dry[k] + (gi.uy - gj.uy);
            ri = gi.r, rj = gj.r, dvx = gi.px - gj.px, dvy = gi.py - gj.py;
            pwi = gi.pw, pwj = gj.pw;
        } else {
            dx = a.x[i] - a.x[j], dy = a.y[i] - a.y[j];
            ri = a.r[i], rj = a.r[j], dvx = a.px[i] - a.px[j], dvy = a.py[i] - a.py[j];
            pwi = a.pw[i], pwj = a.pw[j];
        }
        bool bad = false;
        const int hk = h.pair ? h.pair[k] : k;
        std::conditional_t<Rolling, PairDetail<P>, NoPairDetail> d;
        P xi_out = 0;
        PairForce<P> o = pair_math_spring_rel<true>(dx, dy, ri, rj, dvx, dvy, pwi, pwj, a.law, a.gs,
                                                    a.mu, h.kt_ratio, h.dt,
                                                    static_cast<P>(h.xi_in[hk]), xi_out, bad, d);
        h.xi_out[k] = xi_out;
        if constexpr (Rolling) {
            P roll_out = 0;
            add_rolling<true>(o, h.roll, ri, rj, pwi, pwj, d, h.dt, static_cast<P>(h.roll_in[hk]),
                              roll_out);
            h.roll_out[k] = roll_out;
        }
        coincident |= bad ? 1 : 0;
        out[0][k] = o.fx;
        out[1][k] = o.fy;
        out[2][k] = o.ti;
        out[3][k] = o.tj;
    }
    return coincident;
}
template <class Normal, bool Rolling = false>
int pair_kernel_spring_portable(const PairArrays<Normal>& a, const SpringHistory& h, int k0,
                                int k1) {
    return pair_kernel_spring_portable_in<double, Normal, Rolling>(a, h, k0, k1);
}
template <class Normal, bool Rolling = false>
int pair_kernel_spring_portable_mixed(const PairArrays<Normal>& a, const SpringHistory& h, int k0,
                                      int k1) {
    return pair_kernel_spring_portable_in<float, Normal, Rolling>(a, h, k0, k1);
}

#if defined(GRANFLOW_SIMD_AVX512) && defined(__AVX512VL__)
#define GRANFLOW_PAIR_KERNEL_AVX512_BODY 1
// The grains of the eight pairs of block b (lanes outside [k0, k1) off in the returned mask, and
// repeating the first active lane's pair, computed and never stored), for the spring's kernel: the
// loads of pair_kernel_avx512_impl (which keeps its own copy, so that the viscous law's code is
// compiled as it was):
// fields 0-5 (x, y, px, py, pw, r) of the first grains in i, of the second grains in j, from
// records (Records) or gathers; without Spin the spins are never read (zeros). vi, vj: the
// lanes' grains. The block must overlap [k0, k1).
template <bool Records, bool Spin, class Normal>
[[gnu::always_inline]] inline __mmask8 load_block8(const PairArrays<Normal>& a, int b, int k0,
                                                   int k1, simd::Fields6& i, simd::Fields6& j) {
    using simd::V8;
    const int n = a.n;
    const int k = b < k0 ? k0 : b, last = (b + 8 < k1 ? b + 8 : k1) - 1;  // active lanes
    const auto m = static_cast<__mmask8>(((1u << (last - b + 1)) - 1) & ~((1u << (k - b)) - 1));
    const __m256i vi = _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.first[k]), m, a.first + b);
    const __m256i vj = _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.nbr[k]), m, a.nbr + b);
    const double* arrays[6] = {a.x, a.y, a.px, a.py, a.pw, a.r};
    auto fields = [&](auto&& load) {
        simd::Fields6 o;
        for (int f = 0; f < 6; ++f) o.f[f] = (f == 4 && !Spin) ? V8(0.0) : load(arrays[f]);
        return o;
    };
    const int lo = a.first[k] < n - 16 ? a.first[k] : n - 16;  // window [lo, lo + 16)
    if (lo >= 0 && a.first[last] - lo < 16) {
        const __m512i idx = simd::widen(_mm256_sub_epi32(vi, _mm256_set1_epi32(lo)));
        i = fields([&](const double* p) {
            return V8(
                _mm512_permutex2var_pd(_mm512_loadu_pd(p + lo), idx, _mm512_loadu_pd(p + lo + 8)));
        });
    } else {
        i = fields([&](const double* p) { return simd::gather(p, vi); });
    }
    if constexpr (Records)
        j = simd::transpose_records(a.rec, vj);
    else
        j = fields([&](const double* p) { return simd::gather(p, vj); });
    return m;
}

// The same forces, eight pairs at a time. The first grains of eight consecutive pairs are
// consecutive rows of the list, so their indices usually lie within 16 of each other: their data
// comes from two contiguous loads and one permute per array (otherwise from gathers). The second
// grains are scattered over the neighbouring cells: their eight records are loaded and transposed
// in registers. Blocks are the pairs [b, b + 8) with b a multiple of 8, so that the pair arrays are
// read and written in whole cache lines wherever the range starts (a thread's range starts at its
// first row); lanes outside [k0, k1) are masked (they repeat the first active lane's pair, computed
// and never stored); each pair's arithmetic is the same in any lane.
template <class Normal, bool Friction, bool Records, bool Fma = false>
int pair_kernel_avx512_impl(const PairArrays<Normal>& a, int k0, int k1) {
    using simd::V8;
    const int n = a.n;
    __mmask8 coincident = 0;
    for (int b = k0 / 8 * 8; b < k1; b += 8) {
        const int k = b < k0 ? k0 : b, last = (b + 8 < k1 ? b + 8 : k1) - 1;  // active lanes
        const auto m = static_cast<__mmask8>(((1u << (last - b + 1)) - 1) & ~((1u << (k - b)) - 1));
        // Masked-off lanes repeat the first active lane's pair.
        const __m256i vi = _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.first[k]), m, a.first + b);
        const __m256i vj = _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.nbr[k]), m, a.nbr + b);
        // Fields 0-5 (x, y, px, py, pw, r) of the pairs' grains, each loaded by load(array);
        // without friction the spins are never read.
        const double* arrays[6] = {a.x, a.y, a.px, a.py, a.pw, a.r};
        auto fields = [&](auto&& load) {
            simd::Fields6 o;
            for (int f = 0; f < 6; ++f) o.f[f] = (f == 4 && !Friction) ? V8(0.0) : load(arrays[f]);
            return o;
        };
        const int lo = a.first[k] < n - 16 ? a.first[k] : n - 16;  // window [lo, lo + 16)
        simd::Fields6 i;
        if (lo >= 0 && a.first[last] - lo < 16) {
            const __m512i idx = simd::widen(_mm256_sub_epi32(vi, _mm256_set1_epi32(lo)));
            i = fields([&](const double* p) {
                return V8(_mm512_permutex2var_pd(_mm512_loadu_pd(p + lo), idx,
                                                 _mm512_loadu_pd(p + lo + 8)));
            });
        } else {
            i = fields([&](const double* p) { return simd::gather(p, vi); });
        }
        const simd::Fields6 j = Records
                                    ? simd::transpose_records(a.rec, vj)
                                    : fields([&](const double* p) { return simd::gather(p, vj); });
        __mmask8 bad = 0;
        const PairForce<V8> o =
            pair_math<Friction, Fma>(i.f[0], i.f[1], i.f[5], i.f[2], i.f[3], i.f[4], j.f[0], j.f[1],
                                     j.f[5], j.f[2], j.f[3], j.f[4], a.law, a.gs, a.mu, bad);
        coincident |= bad & m;
        _mm512_mask_storeu_pd(a.pfx + b, m, o.fx.v);
        _mm512_mask_storeu_pd(a.pfy + b, m, o.fy.v);
        if constexpr (Friction) {
            _mm512_mask_storeu_pd(a.pti + b, m, o.ti.v);
            _mm512_mask_storeu_pd(a.ptj + b, m, o.tj.v);
        }
    }
    return coincident != 0;
}

// The spring's forces (pair_math_spring_rel on simd::V8), eight pairs at a time, the grains loaded
// as pair_kernel_avx512_impl loads them (load_block8). The history is in the list's order, so the
// block's stored displacements are one masked load of eight (a team's cross pairs gather theirs
// through h.pair) and its new ones one masked store beside the forces; with Rolling the rolling
// displacements the same way. Each lane computes pair_kernel_spring_portable's bits.
template <class Normal, bool Rolling, bool Records>
int pair_kernel_spring_avx512_impl(const PairArrays<Normal>& a, const SpringHistory& h, int k0,
                                   int k1) {
    using simd::V8;
    __mmask8 coincident = 0;
    auto stored = [&](const double* in, int b, __mmask8 m) {
        if (!h.pair) return V8(_mm512_maskz_loadu_pd(m, in + b));
        const int k = b < k0 ? k0 : b;
        return simd::gather(in,
                            _mm256_mask_loadu_epi32(_mm256_set1_epi32(h.pair[k]), m, h.pair + b));
    };
    for (int b = k0 / 8 * 8; b < k1; b += 8) {
        simd::Fields6 i, j;
        const __mmask8 m = load_block8<Records, true>(a, b, k0, k1, i, j);
        __mmask8 bad = 0;
        V8 xi_out;
        std::conditional_t<Rolling, PairDetail<V8>, NoPairDetail> d;
        PairForce<V8> o = pair_math_spring_rel<true>(i.f[0] - j.f[0], i.f[1] - j.f[1], i.f[5],
                                                     j.f[5], i.f[2] - j.f[2], i.f[3] - j.f[3],
                                                     i.f[4], j.f[4], a.law, a.gs, a.mu, h.kt_ratio,
                                                     h.dt, stored(h.xi_in, b, m), xi_out, bad, d);
        if constexpr (Rolling) {
            V8 roll_out;
            add_rolling<true>(o, h.roll, i.f[5], j.f[5], i.f[4], j.f[4], d, h.dt,
                              stored(h.roll_in, b, m), roll_out);
            _mm512_mask_storeu_pd(h.roll_out + b, m, roll_out.v);
        }
        coincident |= bad & m;
        _mm512_mask_storeu_pd(h.xi_out + b, m, xi_out.v);
        _mm512_mask_storeu_pd(a.pfx + b, m, o.fx.v);
        _mm512_mask_storeu_pd(a.pfy + b, m, o.fy.v);
        _mm512_mask_storeu_pd(a.pti + b, m, o.ti.v);
        _mm512_mask_storeu_pd(a.ptj + b, m, o.tj.v);
    }
    return coincident != 0;
}

// The grains of pairs [b, b + 8) restricted to [k0, k1), N fields from the double arrays `from`
// (each indexed by grain): the first grains from a window of 16 or gathered, the second grains
// gathered, as pair_kernel_avx512_impl loads them without records. Returns the active lanes (none
// when the block misses the range); inactive lanes repeat an active pair's grains (or pair k0's).
template <int N, class Normal>
[[gnu::always_inline]] inline __mmask8 load_pairs8_doubles(const PairArrays<Normal>& a,
                                                           const double* const (&from)[N], int b,
                                                           int k0, int k1, simd::V8 (&i)[N],
                                                           simd::V8 (&j)[N]) {
    using simd::V8;
    const int lo_k = b < k0 ? k0 : b, hi_k = b + 8 < k1 ? b + 8 : k1;
    const bool any = lo_k < hi_k;
    const int k = any ? lo_k : k0, last = any ? hi_k - 1 : k0;
    const auto m =
        static_cast<__mmask8>(any ? ((1u << (last - b + 1)) - 1) & ~((1u << (k - b)) - 1) : 0u);
    const __m256i vi = _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.first[k]), m, a.first + b);
    const __m256i vj = _mm256_mask_loadu_epi32(_mm256_set1_epi32(a.nbr[k]), m, a.nbr + b);
    const int n = a.n;
    const int lo = a.first[k] < n - 16 ? a.first[k] : n - 16;  // window [lo, lo + 16)
    if (lo >= 0 && a.first[last] - lo < 16) {
        const __m512i idx = simd::widen(_mm256_sub_epi32(vi, _mm256_set1_epi32(lo)));
        for (int f = 0; f < N; ++f)
            i[f] = V8(_mm512_permutex2var_pd(_mm512_loadu_pd(from[f] + lo), idx,
                                             _mm512_loadu_pd(from[f] + lo + 8)));
    } else {
        for (int f = 0; f < N; ++f) i[f] = simd::gather(from[f], vi);
    }
    for (int f = 0; f < N; ++f) j[f] = simd::gather(from[f], vj);
    return m;
}

// The inputs of the mixed-precision kernels for the sixteen pairs of block b (lanes outside
// [k0, k1) off in the returned mask, repeating the first active lane's pair), in float from the
// start: fields 0 ux, 1 uy, 2 px, 3 py, 4 pw, 5 r of the first (gi) and second (gj) grains and the
// pairs' reference differences (a.drx, a.dry). With records (Records: FloatRecords' field arrays
// and records, src = mixed_sources(a)) the first grains' fields come from the field arrays (a
// window of 32 floats and a permute per field, or gathers) and the second grains' from the records
// (sixteen 32-byte loads and a transpose in registers); without, both from the double arrays and
// the list's reference positions, rounded here as FloatRecords::pack rounds them
// (load_pairs8_doubles, eight pairs at a time). The block must overlap [k0, k1).
struct MixedSources {
    const float* field[FloatRecords::kFields] = {};  // FloatRecords' field arrays
    const float* records = nullptr;                  // and its records
};
template <bool Records, class Normal>
MixedSources mixed_sources(const PairArrays<Normal>& a) {
    MixedSources o;
    if constexpr (Records) {
        for (int f = 0; f < FloatRecords::kFields; ++f) o.field[f] = a.frec->field(f);
        o.records = a.frec->records();
    }
    return o;
}
template <bool Records, class Normal>
[[gnu::always_inline]] inline __mmask16 load_block16_mixed(const PairArrays<Normal>& a,
                                                           const MixedSources& src, int b, int k0,
                                                           int k1, simd::V16 (&gi)[6],
                                                           simd::V16 (&gj)[6], simd::V16& drx,
                                                           simd::V16& dry) {
    using simd::to_float;
    using simd::V16;
    using simd::V8;
    const int k = b < k0 ? k0 : b, last = (b + 16 < k1 ? b + 16 : k1) - 1;  // active lanes
    const auto m = static_cast<__mmask16>(((1u << (last - b + 1)) - 1) & ~((1u << (k - b)) - 1));
    if constexpr (Records) {
        const __m512i vi = _mm512_mask_loadu_epi32(_mm512_set1_epi32(a.first[k]), m, a.first + b);
        const __m512i vj = _mm512_mask_loadu_epi32(_mm512_set1_epi32(a.nbr[k]), m, a.nbr + b);
        const int n = a.n;
        const int lo = a.first[k] < n - 32 ? a.first[k] : n - 32;  // window [lo, lo + 32)
        if (lo >= 0 && a.first[last] - lo < 32) {
            const __m512i idx = _mm512_sub_epi32(vi, _mm512_set1_epi32(lo));
            for (int f = 0; f < 6; ++f) {
                const float* p = src.field[f] + lo;
                gi[f] =
                    V16(_mm512_permutex2var_ps(_mm512_loadu_ps(p), idx, _mm512_loadu_ps(p + 16)));
            }
        } else {
            for (int f = 0; f < 6; ++f)
                gi[f] =
                    V16(_mm512_mask_i32gather_ps(_mm512_setzero_ps(), 0xFFFF, vi, src.field[f], 4));
        }
        const simd::Fields6F t = simd::transpose_frecords(src.records, vj);
        for (int f = 0; f < 6; ++f) gj[f] = t.f[f];
    } else {
        const double* const from[8] = {a.x, a.y, a.px, a.py, a.pw, a.r, a.x0, a.y0};
        V8 i0[8], j0[8], i1[8], j1[8];
        load_pairs8_doubles<8>(a, from, b, k0, k1, i0, j0);
        load_pairs8_doubles<8>(a, from, b + 8, k0, k1, i1, j1);
        gi[0] = to_float(i0[0] - i0[6], i1[0] - i1[6]);
        gi[1] = to_float(i0[1] - i0[7], i1[1] - i1[7]);
        gj[0] = to_float(j0[0] - j0[6], j1[0] - j1[6]);
        gj[1] = to_float(j0[1] - j0[7], j1[1] - j1[7]);
        for (int f = 2; f < 6; ++f) {
            gi[f] = to_float(i0[f], i1[f]);
            gj[f] = to_float(j0[f], j1[f]);
        }
    }
    drx = V16(_mm512_maskz_loadu_ps(m, a.drx + b));
    dry = V16(_mm512_maskz_loadu_ps(m, a.dry + b));
    return m;
}

// The mixed-precision forces (numerics.precision = "mixed", pair_math_mixed), sixteen pairs at a
// time: the block's inputs (load_block16_mixed), pair_math_rel on simd::V16, and sixteen floats
// stored per output (one cache line: blocks start at multiples of 16 pairs). Each lane computes
// pair_math_mixed's bits.
template <class Normal, bool Friction, bool Records, bool Fma>
int pair_kernel_avx512_mixed_impl(const PairArrays<Normal>& a, int k0, int k1) {
    using simd::V16;
    __mmask16 coincident = 0;
    if (k0 >= k1) return 0;
    const MixedSources src = mixed_sources<Records>(a);
    for (int b = k0 / 16 * 16; b < k1; b += 16) {
        V16 gi[6], gj[6], drx, dry;
        const __mmask16 m = load_block16_mixed<Records>(a, src, b, k0, k1, gi, gj, drx, dry);
        const V16 pwi = Friction ? gi[4] : V16(0.0), pwj = Friction ? gj[4] : V16(0.0);
        __mmask16 bad = 0;
        const PairForce<V16> o = pair_math_rel<Friction, Fma>(
            drx + (gi[0] - gj[0]), dry + (gi[1] - gj[1]), gi[5], gj[5], gi[2] - gj[2],
            gi[3] - gj[3], pwi, pwj, a.law, a.gs, a.mu, bad);
        coincident |= bad & m;
        _mm512_mask_storeu_ps(a.qfx + b, m, o.fx.v);
        _mm512_mask_storeu_ps(a.qfy + b, m, o.fy.v);
        if constexpr (Friction) {
            _mm512_mask_storeu_ps(a.qti + b, m, o.ti.v);
            _mm512_mask_storeu_ps(a.qtj + b, m, o.tj.v);
        }
    }
    return coincident != 0;
}

// The spring in mixed precision (pair_kernel_spring_portable_mixed's arithmetic), sixteen pairs
// at a time: the block's inputs as the mixed kernel loads them (load_block16_mixed), the stored
// displacements as two masked loads of eight doubles rounded to float (a team's cross pairs gather
// theirs through h.pair), pair_math_spring_rel on simd::V16, the new displacements widened
// (exactly) to two stores of eight doubles, the forces sixteen floats each; with Rolling the
// rolling displacements the same way. Each lane computes the portable kernel's bits.
template <class Normal, bool Rolling, bool Records>
int pair_kernel_spring_avx512_mixed_impl(const PairArrays<Normal>& a, const SpringHistory& h,
                                         int k0, int k1) {
    using simd::V16;
    using simd::V8;
    __mmask16 coincident = 0;
    if (k0 >= k1) return 0;
    const MixedSources src = mixed_sources<Records>(a);
    auto stored = [&](const double* in, int b, __mmask16 m) {
        const auto lo = static_cast<__mmask8>(m), hi = static_cast<__mmask8>(m >> 8);
        if (!h.pair)
            return simd::to_float(V8(_mm512_maskz_loadu_pd(lo, in + b)),
                                  V8(_mm512_maskz_loadu_pd(hi, in + b + 8)));
        const int k = b < k0 ? k0 : b;
        const __m512i at = _mm512_mask_loadu_epi32(_mm512_set1_epi32(h.pair[k]), m, h.pair + b);
        return simd::to_float(simd::gather(in, simd::half_indices<0>(at)),
                              simd::gather(in, simd::half_indices<1>(at)));
    };
    auto store = [](double* out, int b, __mmask16 m, V16 v) {
        _mm512_mask_storeu_pd(out + b, static_cast<__mmask8>(m), simd::to_double<0>(v).v);
        _mm512_mask_storeu_pd(out + b + 8, static_cast<__mmask8>(m >> 8), simd::to_double<1>(v).v);
    };
    for (int b = k0 / 16 * 16; b < k1; b += 16) {
        V16 gi[6], gj[6], drx, dry;
        const __mmask16 m = load_block16_mixed<Records>(a, src, b, k0, k1, gi, gj, drx, dry);
        __mmask16 bad = 0;
        V16 xi_out;
        std::conditional_t<Rolling, PairDetail<V16>, NoPairDetail> d;
        PairForce<V16> o = pair_math_spring_rel<true>(drx + (gi[0] - gj[0]), dry + (gi[1] - gj[1]),
                                                      gi[5], gj[5], gi[2] - gj[2], gi[3] - gj[3],
                                                      gi[4], gj[4], a.law, a.gs, a.mu, h.kt_ratio,
                                                      h.dt, stored(h.xi_in, b, m), xi_out, bad, d);
        if constexpr (Rolling) {
            V16 roll_out;
            add_rolling<true>(o, h.roll, gi[5], gj[5], gi[4], gj[4], d, h.dt,
                              stored(h.roll_in, b, m), roll_out);
            store(h.roll_out, b, m, roll_out);
        }
        coincident |= bad & m;
        store(h.xi_out, b, m, xi_out);
        _mm512_mask_storeu_ps(a.qfx + b, m, o.fx.v);
        _mm512_mask_storeu_ps(a.qfy + b, m, o.fy.v);
        _mm512_mask_storeu_ps(a.qti + b, m, o.ti.v);
        _mm512_mask_storeu_ps(a.qtj + b, m, o.tj.v);
    }
    return coincident != 0;
}
#endif

// With records (a.rec set) the second grains come from them; without, from gathers: records pay
// for themselves only when there are more pairs than grains (packing them costs a pass over the
// grains). Defined, for the laws below, in avx512.cpp; call
// only when avx512_kernel_supported().
template <class Normal, bool Friction, bool Mixed = false, bool Fma = false>
int pair_kernel_avx512(const PairArrays<Normal>& a, int k0, int k1);
#define GRANFLOW_PAIR_KERNEL_EXTERN_C(N, F, M, A) \
    extern template int pair_kernel_avx512<N, F, M, A>(const PairArrays<N>&, int, int);
#define GRANFLOW_PAIR_KERNEL_EXTERN(N, F)             \
    GRANFLOW_PAIR_KERNEL_EXTERN_C(N, F, false, false) \
    GRANFLOW_PAIR_KERNEL_EXTERN_C(N, F, false, true)  \
    GRANFLOW_PAIR_KERNEL_EXTERN_C(N, F, true, false)  \
    GRANFLOW_PAIR_KERNEL_EXTERN_C(N, F, true, true)
// For every law of the law table (scene/law_table.hpp), friction on and off (avx512.cpp
// instantiates the same list).
#define GRANFLOW_PAIR_KERNEL_EXTERN_LAW(name, N, p, q) \
    GRANFLOW_PAIR_KERNEL_EXTERN(N, true)               \
    GRANFLOW_PAIR_KERNEL_EXTERN(N, false)
GRANFLOW_NORMAL_LAWS(GRANFLOW_PAIR_KERNEL_EXTERN_LAW)
#undef GRANFLOW_PAIR_KERNEL_EXTERN_LAW
#undef GRANFLOW_PAIR_KERNEL_EXTERN
#undef GRANFLOW_PAIR_KERNEL_EXTERN_C

// The spring's AVX-512 kernels (pair_kernel_spring_avx512_impl, second grains from records when
// a.rec is set; with Mixed pair_kernel_spring_avx512_mixed_impl, from float records when a.frec
// is set), defined for every law of the law table, with and without Rolling, in avx512.cpp; call
// only when avx512_kernel_supported().
template <class Normal, bool Rolling, bool Mixed = false>
int pair_kernel_spring_avx512(const PairArrays<Normal>& a, const SpringHistory& h, int k0, int k1);
#define GRANFLOW_SPRING_KERNEL_EXTERN_C(N, R, M)                                 \
    extern template int pair_kernel_spring_avx512<N, R, M>(const PairArrays<N>&, \
                                                           const SpringHistory&, int, int);
#define GRANFLOW_SPRING_KERNEL_EXTERN_LAW(name, N, p, q) \
    GRANFLOW_SPRING_KERNEL_EXTERN_C(N, false, false)     \
    GRANFLOW_SPRING_KERNEL_EXTERN_C(N, true, false)      \
    GRANFLOW_SPRING_KERNEL_EXTERN_C(N, false, true)      \
    GRANFLOW_SPRING_KERNEL_EXTERN_C(N, true, true)
GRANFLOW_NORMAL_LAWS(GRANFLOW_SPRING_KERNEL_EXTERN_LAW)
#undef GRANFLOW_SPRING_KERNEL_EXTERN_LAW
#undef GRANFLOW_SPRING_KERNEL_EXTERN_C

// The spring's pair forces (with Rolling its rolling resistance; Mixed: numerics.precision =
// "mixed", outputs in a.qfx .. a.qtj): the AVX-512 kernel where avx512_kernel() says so, else the
// portable one; the same bits.
template <class Normal, bool Rolling = false, bool Mixed = false>
int pair_kernel_spring(const PairArrays<Normal>& a, const SpringHistory& h, int k0, int k1) {
#if defined(GRANFLOW_HAVE_AVX512_KERNEL)
    if (avx512_kernel()) return pair_kernel_spring_avx512<Normal, Rolling, Mixed>(a, h, k0, k1);
#endif
    if constexpr (Mixed)
        return pair_kernel_spring_portable_mixed<Normal, Rolling>(a, h, k0, k1);
    else
        return pair_kernel_spring_portable<Normal, Rolling>(a, h, k0, k1);
}

// Mixed: numerics.precision = "mixed" (outputs in a.qfx .. a.qtj); Fma: numerics.fma = true.
template <class Normal, bool Friction, bool Mixed = false, bool Fma = false>
int pair_kernel(const PairArrays<Normal>& a, int k0, int k1) {
#if defined(GRANFLOW_HAVE_AVX512_KERNEL)
    if (avx512_kernel()) return pair_kernel_avx512<Normal, Friction, Mixed, Fma>(a, k0, k1);
#endif
    if constexpr (Mixed)
        return pair_kernel_portable_mixed<Normal, Friction, Fma>(a, k0, k1);
    else
        return pair_kernel_portable<Normal, Friction, Fma>(a, k0, k1);
}

}  // namespace granflow::physics
