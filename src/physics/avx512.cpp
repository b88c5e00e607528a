// The code compiled with AVX-512 code generation, and the only such code of the build (CMake gives
// this file GRANFLOW_AVX512_FLAGS: -mavx512f -mavx512cd -mavx512vl -mavx512dq -mavx512bw and a
// tuning; -ffp-contract=off stays, as everywhere): the AVX-512 pair kernels (the viscous law's
// and the spring's) and record packing (pair_kernel.hpp) and the isa_avx512 copies of the
// integrator's loops (integrate.hpp). Nothing here may be called unless avx512_kernel_supported().
// An inline function this file emits is taken by the linker for every caller of that name, so this
// file defines only names that involve AVX-512 (simd::, avx512, isa_avx512), never an inline
// function baseline code also calls (tests/check_avx512_symbols.sh checks the object's symbols).
#include "physics/integrate.hpp"
#include "physics/pair_kernel.hpp"

#if !defined(GRANFLOW_PAIR_KERNEL_AVX512_BODY)
#error "avx512.cpp must be compiled with AVX-512 F and VL enabled"
#endif

namespace granflow::physics {

template <class Normal, bool Friction, bool Mixed, bool Fma>
int pair_kernel_avx512(const PairArrays<Normal>& a, int k0, int k1) {
    if constexpr (Mixed)
        return a.frec ? pair_kernel_avx512_mixed_impl<Normal, Friction, true, Fma>(a, k0, k1)
                      : pair_kernel_avx512_mixed_impl<Normal, Friction, false, Fma>(a, k0, k1);
    else
        return a.rec ? pair_kernel_avx512_impl<Normal, Friction, true, Fma>(a, k0, k1)
                     : pair_kernel_avx512_impl<Normal, Friction, false, Fma>(a, k0, k1);
}
#define GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, M, A) \
    template int pair_kernel_avx512<N, F, M, A>(const PairArrays<N>&, int, int);
#define GRANFLOW_PAIR_KERNEL_INSTANCE(N, F)             \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, false, false) \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, false, true)  \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, true, false)  \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, true, true)
// The list pair_kernel.hpp declares: every law of the law table, friction on and off.
#define GRANFLOW_PAIR_KERNEL_INSTANCE_LAW(name, N, p, q) \
    GRANFLOW_PAIR_KERNEL_INSTANCE(N, true)               \
    GRANFLOW_PAIR_KERNEL_INSTANCE(N, false)
GRANFLOW_NORMAL_LAWS(GRANFLOW_PAIR_KERNEL_INSTANCE_LAW)
#undef GRANFLOW_PAIR_KERNEL_INSTANCE_LAW
#undef GRANFLOW_PAIR_KERNEL_INSTANCE
#undef GRANFLOW_PAIR_KERNEL_INSTANCE_C

template <class Normal, bool Rolling, bool Mixed>
int pair_kernel_spring_avx512(const PairArrays<Normal>& a, const SpringHistory& h, int k0, int k1) {
    if constexpr (Mixed)
        return a.frec ? pair_kernel_spring_avx512_mixed_impl<Normal, Rolling, true>(a, h, k0, k1)
                      : pair_kernel_spring_avx512_mixed_impl<Normal, Rolling, false>(a, h, k0, k1);
    else
        return a.rec ? pair_kernel_spring_avx512_impl<Normal, Rolling, true>(a, h, k0, k1)
                     : pair_kernel_spring_avx512_impl<Normal, Rolling, false>(a, h, k0, k1);
}
// The list pair_kernel.hpp declares: every law of the law table, with and without rolling, in
// double and mixed precision.
#define GRANFLOW_SPRING_KERNEL_INSTANCE_C(N, R, M)                                              \
    template int pair_kernel_spring_avx512<N, R, M>(const PairArrays<N>&, const SpringHistory&, \
                                                    int, int);
#define GRANFLOW_SPRING_KERNEL_INSTANCE_LAW(name, N, p, q) \
    GRANFLOW_SPRING_KERNEL_INSTANCE_C(N, false, false)     \
    GRANFLOW_SPRING_KERNEL_INSTANCE_C(N, true, false)      \
    GRANFLOW_SPRING_KERNEL_INSTANCE_C(N, false, true)      \
    GRANFLOW_SPRING_KERNEL_INSTANCE_C(N, true, true)
GRANFLOW_NORMAL_LAWS(GRANFLOW_SPRING_KERNEL_INSTANCE_LAW)
#undef GRANFLOW_SPRING_KERNEL_INSTANCE_LAW
#undef GRANFLOW_SPRING_KERNEL_INSTANCE_C

#define GRANFLOW_INTEGRATE_INSTANCE(...) template __VA_ARGS__;
GRANFLOW_INTEGRATE_INSTANCES(GRANFLOW_INTEGRATE_INSTANCE)
#undef GRANFLOW_INTEGRATE_INSTANCE

void pack_records_avx512(double* q, const Grains& g, int b, int e) {
    const double* __restrict x = g.x.data();
    const double* __restrict y = g.y.data();
    const double* __restrict px = g.px.data();
    const double* __restrict py = g.py.data();
    const double* __restrict pw = g.pw.data();
    const double* __restrict r = g.r.data();
    constexpr std::ptrdiff_t stride = GrainRecords::kStride;
    int i = b;
    // Six field vectors transposed into eight records in registers, then the rest one by one.
    for (; i + 8 <= e; i += 8)
        simd::store_records(q + stride * i, x + i, y + i, px + i, py + i, pw + i, r + i);
    for (; i < e; ++i) {
        double* __restrict o = q + stride * i;
        o[0] = x[i];
        o[1] = y[i];
        o[2] = px[i];
        o[3] = py[i];
        o[4] = pw[i];
        o[5] = r[i];
    }
}

void pack_frecords_avx512(FloatRecords& q, const Grains& g, const double* x0, const double* y0,
                          int b, int e) {
    using simd::V16;
    const double* __restrict x = g.x.data();
    const double* __restrict y = g.y.data();
    const double* __restrict px = g.px.data();
    const double* __restrict py = g.py.data();
    const double* __restrict pw = g.pw.data();
    const double* __restrict r = g.r.data();
    float* __restrict rec = q.records();
    float* __restrict out[FloatRecords::kFields];
    for (int k = 0; k < FloatRecords::kFields; ++k) out[k] = q.field(k);
    // Sixteen grains per round (each record is on a 32-byte boundary, wherever the range starts),
    // the rest one by one.
    int i = b;
    auto cvt = [](const double* p, int at) {
        return simd::to_float(simd::V8(_mm512_loadu_pd(p + at)),
                              simd::V8(_mm512_loadu_pd(p + at + 8)));
    };
    auto cvt_diff = [](const double* p, const double* p0, int at) {
        return simd::to_float(
            simd::V8(_mm512_sub_pd(_mm512_loadu_pd(p + at), _mm512_loadu_pd(p0 + at))),
            simd::V8(_mm512_sub_pd(_mm512_loadu_pd(p + at + 8), _mm512_loadu_pd(p0 + at + 8))));
    };
    for (; i + 16 <= e; i += 16) {
        const V16 f[6] = {cvt_diff(x, x0, i), cvt_diff(y, y0, i), cvt(px, i),
                          cvt(py, i),         cvt(pw, i),         cvt(r, i)};
        for (int k = 0; k < FloatRecords::kFields; ++k) _mm512_storeu_ps(out[k] + i, f[k].v);
        simd::store_frecords(rec + static_cast<std::ptrdiff_t>(FloatRecords::kStride) * i, f);
    }
    q.pack_plain(g, x0, y0, i, e);
}

}  // namespace granflow::physics
