// The code compiled with AVX-512 code generation, and the only such code of the build (CMake gives
// this file GRANFLOW_AVX512_FLAGS: -mavx512f -mavx512cd -mavx512vl -mavx512dq -mavx512bw and a
// tuning; -ffp-contract=off stays, as everywhere): the AVX-512 pair kernel and record packing
// (pair_kernel.hpp) and the isa_avx512 copies of the integrator's loops (integrate.hpp). Nothing
// here may be called unless avx512_kernel_supported(). An inline function this file emits is taken
// by the linker for every caller of that name, so this file defines only names that involve AVX-512
// (simd::, avx512, isa_avx512), never an inline function baseline code also calls
// (tests/check_avx512_symbols.sh checks the object's symbols).
#include "physics/integrate.hpp"
#include "physics/pair_kernel.hpp"

#if !defined(GRANFLOW_PAIR_KERNEL_AVX512_BODY)
#error "avx512.cpp must be compiled with AVX-512 F and VL enabled"
#endif

namespace granflow::physics {

template <class Normal, bool Friction, bool Mixed, bool Fma>
int pair_kernel_avx512(const PairArrays<Normal>& a, int k0, int k1) {
    if constexpr (Mixed)
        return a.rec ? pair_kernel_avx512_mixed_impl<Normal, Friction, true, Fma>(a, k0, k1)
                     : pair_kernel_avx512_mixed_impl<Normal, Friction, false, Fma>(a, k0, k1);
    else
        return a.rec ? pair_kernel_avx512_impl<Normal, Friction, true, Fma>(a, k0, k1)
                     : pair_kernel_avx512_impl<Normal, Friction, false, Fma>(a, k0, k1);
}
#define GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, M, A) \
    template int pair_kernel_avx512<N, F, M, A>(const PairArrays<N>&, int, int);
#define GRANFLOW_PAIR_KERNEL_INSTANCE(N, F)            \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, false, false) \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, false, true)  \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, true, false)  \
    GRANFLOW_PAIR_KERNEL_INSTANCE_C(N, F, true, true)
GRANFLOW_PAIR_KERNEL_LAWS(GRANFLOW_PAIR_KERNEL_INSTANCE)
#undef GRANFLOW_PAIR_KERNEL_INSTANCE
#undef GRANFLOW_PAIR_KERNEL_INSTANCE_C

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

}  // namespace granflow::physics
