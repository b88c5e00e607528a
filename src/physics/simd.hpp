// Eight doubles in one AVX-512 register, with the few operations the pair kernel's laws use
// (physics/laws.hpp is written once over the value type). Each operation is the IEEE operation
// of the scalar code lane by lane (add, subtract, multiply, divide and square root are correctly
// rounded in both; negation flips the sign bit; the selects reproduce the scalar ternaries,
// NaN included), so a lane computes the same bits as the scalar loop. Only with AVX-512F.
#pragma once
#if defined(__AVX512F__)
#include <immintrin.h>

#define GRANFLOW_SIMD_AVX512 1

namespace granflow::physics::simd {

struct V8 {
    __m512d v;
    V8() = default;
    V8(double d) : v(_mm512_set1_pd(d)) {}  // NOLINT: broadcast, as a scalar constant reads
    explicit V8(__m512d x) : v(x) {}
};

inline V8 operator+(V8 a, V8 b) {
    return V8(_mm512_add_pd(a.v, b.v));
}
inline V8 operator-(V8 a, V8 b) {
    return V8(_mm512_sub_pd(a.v, b.v));
}
inline V8 operator*(V8 a, V8 b) {
    return V8(_mm512_mul_pd(a.v, b.v));
}
inline V8 operator/(V8 a, V8 b) {
    return V8(_mm512_div_pd(a.v, b.v));
}
inline V8 operator-(V8 a) {
    return V8(_mm512_castsi512_pd(
        _mm512_xor_si512(_mm512_castpd_si512(a.v), _mm512_set1_epi64(INT64_MIN))));
}
// The masked forms with every lane on: the plain intrinsics start from _mm512_undefined_pd(),
// which GCC 12 reports as maybe-uninitialized.
inline V8 sqrt(V8 a) {
    return V8(_mm512_maskz_sqrt_pd(0xFF, a.v));
}
inline V8 gather(const double* p, __m256i idx) {
    return V8(_mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, idx, p, 8));
}
inline __m512i widen(__m256i i) {
    return _mm512_maskz_cvtepi32_epi64(0xFF, i);
}
// Lanes where a < b (ordered: false for a NaN), as the scalar `a < b`.
inline __mmask8 less(V8 a, V8 b) {
    return _mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ);
}
inline __mmask8 is_zero(V8 a) {
    return _mm512_cmp_pd_mask(a.v, _mm512_setzero_pd(), _CMP_EQ_OQ);
}
// m ? a : b per lane.
inline V8 select(__mmask8 m, V8 a, V8 b) {
    return V8(_mm512_mask_blend_pd(m, b.v, a.v));
}

// A fused multiply-add a * b + c rounded once (IEEE 754 fusedMultiplyAdd, as std::fma), for the
// formula's FMA choice (pair_kernel.hpp, mul_add).
inline V8 fma(V8 a, V8 b, V8 c) {
    return V8(_mm512_fmadd_pd(a.v, b.v, c.v));
}

// Sixteen floats in one AVX-512 register: the mixed-precision kernel's pair arithmetic
// (numerics.precision = "mixed"). The same operations as V8 lane by lane, each the IEEE single
// operation of the scalar float code (correctly rounded add, subtract, multiply, divide, square
// root and fused multiply-add), so a lane computes the bits of the portable float loop.
struct V16 {
    __m512 v;
    V16() = default;
    // Broadcast; a double constant is first rounded to float, as float(d) does in scalar code.
    V16(double d) : v(_mm512_set1_ps(static_cast<float>(d))) {}  // NOLINT: as a scalar constant
    explicit V16(__m512 x) : v(x) {}
};
inline V16 operator+(V16 a, V16 b) {
    return V16(_mm512_add_ps(a.v, b.v));
}
inline V16 operator-(V16 a, V16 b) {
    return V16(_mm512_sub_ps(a.v, b.v));
}
inline V16 operator*(V16 a, V16 b) {
    return V16(_mm512_mul_ps(a.v, b.v));
}
inline V16 operator/(V16 a, V16 b) {
    return V16(_mm512_div_ps(a.v, b.v));
}
inline V16 operator-(V16 a) {
    return V16(_mm512_castsi512_ps(
        _mm512_xor_si512(_mm512_castps_si512(a.v), _mm512_set1_epi32(INT32_MIN))));
}
inline V16 sqrt(V16 a) {
    return V16(_mm512_maskz_sqrt_ps(0xFFFF, a.v));
}
inline V16 fma(V16 a, V16 b, V16 c) {
    return V16(_mm512_fmadd_ps(a.v, b.v, c.v));
}
inline __mmask16 less(V16 a, V16 b) {
    return _mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ);
}
inline __mmask16 is_zero(V16 a) {
    return _mm512_cmp_ps_mask(a.v, _mm512_setzero_ps(), _CMP_EQ_OQ);
}
inline V16 select(__mmask16 m, V16 a, V16 b) {
    return V16(_mm512_mask_blend_ps(m, b.v, a.v));
}
// Sixteen floats from two vectors of eight doubles (lanes 0-7 from lo, 8-15 from hi), each rounded
// to nearest as static_cast<float> rounds a double.
inline V16 to_float(V8 lo, V8 hi) {
    // (the masked forms with every lane on, as above: lanes 8-15 of the cast are replaced)
    return V16(_mm512_maskz_insertf32x8(0xFFFF,
                                        _mm512_castps256_ps512(_mm512_maskz_cvtpd_ps(0xFF, lo.v)),
                                        _mm512_maskz_cvtpd_ps(0xFF, hi.v), 1));
}
// The halves of sixteen floats (lanes 0-7, Half 0; 8-15, Half 1) as eight doubles, exactly.
// (Masked forms with every lane on: GCC 12's unmasked ones read an undefined vector that
// -Wmaybe-uninitialized flags.)
template <int Half>
inline V8 to_double(V16 a) {
    return V8(_mm512_maskz_cvtps_pd(0xFF, _mm512_maskz_extractf32x8_ps(0xFF, a.v, Half)));
}
// The same split for sixteen indices: eight of them as the gathers of V8 take them.
template <int Half>
inline __m256i half_indices(__m512i idx) {
    return _mm512_maskz_extracti32x8_epi32(0xFF, idx, Half);
}
inline V16 positive(V16 x) {
    return select(less(V16(0.0), x), x, V16(0.0));
}
inline V16 clamp_sym(V16 v, V16 cap) {
    const V16 lo = -cap;
    return select(less(v, lo), lo, select(less(cap, v), cap, v));
}

// Fields 0-5 of the eight 64-byte records rec + 8 idx[l] (GrainRecords), lane l of f[k] being
// field k of record idx[l]: eight loads and a transpose in registers (14 two-source permutes
// after 8 unpacks).
struct Fields6 {
    V8 f[6];
};
inline Fields6 transpose_records(const double* rec, __m256i idx) {
    alignas(32) int at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), idx);
    __m512d rr[8];
    for (int l = 0; l < 8; ++l) rr[l] = _mm512_load_pd(rec + 8 * static_cast<long>(at[l]));
    // t[2p] = fields 0, 2, 4, 6 of records 2p and 2p+1 interleaved; t[2p+1] = fields 1, 3, 5, 7.
    __m512d t[8];
    for (int p = 0; p < 4; ++p) {
        t[2 * p] = _mm512_maskz_unpacklo_pd(0xFF, rr[2 * p], rr[2 * p + 1]);
        t[2 * p + 1] = _mm512_maskz_unpackhi_pd(0xFF, rr[2 * p], rr[2 * p + 1]);
    }
    const __m512i pair01 = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
    const __m512i pair2 = _mm512_setr_epi64(4, 5, 12, 13, 4, 5, 12, 13);
    const __m512i low = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
    const __m512i high = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
    Fields6 o;
    for (int odd = 0; odd < 2; ++odd) {  // fields 0, 2, 4, then 1, 3, 5
        const __m512d a = _mm512_permutex2var_pd(t[odd], pair01, t[2 + odd]);
        const __m512d b = _mm512_permutex2var_pd(t[4 + odd], pair01, t[6 + odd]);
        const __m512d c = _mm512_permutex2var_pd(t[odd], pair2, t[2 + odd]);
        const __m512d d = _mm512_permutex2var_pd(t[4 + odd], pair2, t[6 + odd]);
        o.f[odd] = V8(_mm512_permutex2var_pd(a, low, b));
        o.f[2 + odd] = V8(_mm512_permutex2var_pd(a, high, b));
        o.f[4 + odd] = V8(_mm512_permutex2var_pd(c, low, d));
    }
    return o;
}

// Fields 0-5 of the sixteen 32-byte float records rec + 8 idx[l] (FloatRecords), lane l of f[k]
// being field k of record idx[l]: records l and l + 8 loaded into the halves of one register,
// then the 8 x 8 transpose of both halves at once (8 unpacks, 8 shuffles) and one two-source
// permute per field to put the four-record groups in lane order.
// The lanes of transpose_frecords' last step (and store_frecords' first): the four-float groups
// at 128-bit lanes (0, 2) of a and b interleaved as a0 b0 a2 b2, from element `at` (0: fields
// 0-3 of the records, 4: fields 4-7) of each group.
inline __m512i frecord_groups(int at) {
    return _mm512_maskz_add_epi32(
        0xFFFF, _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27),
        _mm512_set1_epi32(at));
}
struct Fields6F {
    V16 f[6];
};
inline Fields6F transpose_frecords(const float* rec, __m512i idx) {
    // The records' offsets in floats, 8 idx, taken in the register: each load then addresses
    // rec + at[l] with the scale of a float, without a shift per record.
    alignas(64) int at[16];
    _mm512_store_si512(reinterpret_cast<__m512i*>(at), _mm512_maskz_slli_epi32(0xFFFF, idx, 3));
    __m512 z[8];
    for (int l = 0; l < 8; ++l)
        z[l] = _mm512_maskz_insertf32x8(0xFFFF, _mm512_castps256_ps512(_mm256_load_ps(rec + at[l])),
                                        _mm256_load_ps(rec + at[l + 8]), 1);
    // (The masked forms with every lane on, as above.) In each 128-bit lane of z: fields 0-3
    // (lanes 0, 2) or 4-7 (lanes 1, 3) of one record.
    __m512 t[8];
    for (int p = 0; p < 4; ++p) {
        t[2 * p] = _mm512_maskz_unpacklo_ps(0xFFFF, z[2 * p], z[2 * p + 1]);
        t[2 * p + 1] = _mm512_maskz_unpackhi_ps(0xFFFF, z[2 * p], z[2 * p + 1]);
    }
    // s[q] (q = 0..3): field q (lanes 0, 2) and q + 4 (lanes 1, 3) of records 0-3 | 8-11; s[4 + q]
    // the same of records 4-7 | 12-15.
    __m512 s[8];
    for (int h = 0; h < 2; ++h) {
        s[4 * h + 0] = _mm512_maskz_shuffle_ps(0xFFFF, t[4 * h], t[4 * h + 2], 0x44);
        s[4 * h + 1] = _mm512_maskz_shuffle_ps(0xFFFF, t[4 * h], t[4 * h + 2], 0xEE);
        s[4 * h + 2] = _mm512_maskz_shuffle_ps(0xFFFF, t[4 * h + 1], t[4 * h + 3], 0x44);
        s[4 * h + 3] = _mm512_maskz_shuffle_ps(0xFFFF, t[4 * h + 1], t[4 * h + 3], 0xEE);
    }
    const __m512i lo = frecord_groups(0), hi = frecord_groups(4);
    Fields6F o;
    for (int q = 0; q < 4; ++q)
        o.f[q] = V16(_mm512_maskz_permutex2var_ps(0xFFFF, s[q], lo, s[4 + q]));
    for (int q = 0; q < 2; ++q)
        o.f[4 + q] = V16(_mm512_maskz_permutex2var_ps(0xFFFF, s[q], hi, s[4 + q]));
    return o;
}

// The inverse: records rec + 8 l of grains l = 0..15 (32-byte aligned) from their fields 0-5 in
// lanes (slots 6 and 7 zero), by the steps of transpose_frecords backwards.
inline void store_frecords(float* rec, const V16 (&f)[6]) {
    const __m512i lo = frecord_groups(0), hi = frecord_groups(4);
    const __m512 zero = _mm512_setzero_ps();
    __m512 s[8];
    for (int q = 0; q < 4; ++q) {
        const __m512 upper = q < 2 ? f[4 + q].v : zero;  // field q + 4 (6 and 7 are zero)
        s[q] = _mm512_maskz_permutex2var_ps(0xFFFF, f[q].v, lo, upper);
        s[4 + q] = _mm512_maskz_permutex2var_ps(0xFFFF, f[q].v, hi, upper);
    }
    for (int h = 0; h < 2; ++h) {
        const __m512 t0 = _mm512_maskz_shuffle_ps(0xFFFF, s[4 * h], s[4 * h + 1], 0x44);
        const __m512 t2 = _mm512_maskz_shuffle_ps(0xFFFF, s[4 * h], s[4 * h + 1], 0xEE);
        const __m512 t1 = _mm512_maskz_shuffle_ps(0xFFFF, s[4 * h + 2], s[4 * h + 3], 0x44);
        const __m512 t3 = _mm512_maskz_shuffle_ps(0xFFFF, s[4 * h + 2], s[4 * h + 3], 0xEE);
        // Records 4h + (0, 1) from (t0, t1), 4h + (2, 3) from (t2, t3), each with the record 8
        // further in the upper half.
        const __m512 z[4] = {_mm512_maskz_shuffle_ps(0xFFFF, t0, t1, 0x88),
                             _mm512_maskz_shuffle_ps(0xFFFF, t0, t1, 0xDD),
                             _mm512_maskz_shuffle_ps(0xFFFF, t2, t3, 0x88),
                             _mm512_maskz_shuffle_ps(0xFFFF, t2, t3, 0xDD)};
        for (int l = 0; l < 4; ++l) {
            const int at = 4 * h + l;
            _mm256_store_ps(rec + 8 * at, _mm512_maskz_extractf32x8_ps(0xFF, z[l], 0));
            _mm256_store_ps(rec + 8 * (at + 8), _mm512_maskz_extractf32x8_ps(0xFF, z[l], 1));
        }
    }
}

// The inverse: eight records at out (64-byte aligned) from fields 0-5 of eight consecutive grains
// (a[k] + 0 .. 7 for field k); slots 6 and 7 are zero.
inline void store_records(double* out, const double* f0, const double* f1, const double* f2,
                          const double* f3, const double* f4, const double* f5) {
    const __m512d a0 = _mm512_loadu_pd(f0), a1 = _mm512_loadu_pd(f1), a2 = _mm512_loadu_pd(f2),
                  a3 = _mm512_loadu_pd(f3), a4 = _mm512_loadu_pd(f4), a5 = _mm512_loadu_pd(f5);
    // t[0] = fields 0, 1 of grains 0, 2, 4, 6 (pairs); t[1] the same of grains 1, 3, 5, 7; t[2],
    // t[3] fields 2, 3; t[4], t[5] fields 4, 5.
    const __m512d t[6] = {
        _mm512_maskz_unpacklo_pd(0xFF, a0, a1), _mm512_maskz_unpackhi_pd(0xFF, a0, a1),
        _mm512_maskz_unpacklo_pd(0xFF, a2, a3), _mm512_maskz_unpackhi_pd(0xFF, a2, a3),
        _mm512_maskz_unpacklo_pd(0xFF, a4, a5), _mm512_maskz_unpackhi_pd(0xFF, a4, a5)};
    const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
    const __m512i hi = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    for (int odd = 0; odd < 2; ++odd) {
        // Fields 0-3 of grains (odd, 2 + odd) and (4 + odd, 6 + odd).
        const __m512d u0 = _mm512_permutex2var_pd(t[odd], lo, t[2 + odd]);
        const __m512d u1 = _mm512_permutex2var_pd(t[odd], hi, t[2 + odd]);
        const __m512d w = t[4 + odd];
        const __m512d g[4] = {
            _mm512_maskz_permutex2var_pd(0x3F, u0, _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 0, 0), w),
            _mm512_maskz_permutex2var_pd(0x3F, u0, _mm512_setr_epi64(4, 5, 6, 7, 10, 11, 0, 0), w),
            _mm512_maskz_permutex2var_pd(0x3F, u1, _mm512_setr_epi64(0, 1, 2, 3, 12, 13, 0, 0), w),
            _mm512_maskz_permutex2var_pd(0x3F, u1, _mm512_setr_epi64(4, 5, 6, 7, 14, 15, 0, 0), w)};
        for (int k = 0; k < 4; ++k) _mm512_store_pd(out + 8 * (2 * k + odd), g[k]);
    }
}

// The laws' selects (laws.hpp has the scalar versions; found by argument-dependent lookup from
// the law templates).
inline V8 positive(V8 x) {
    return select(less(0.0, x), x, 0.0);
}
inline V8 clamp_sym(V8 v, V8 cap) {
    const V8 lo = -cap;
    return select(less(v, lo), lo, select(less(cap, v), cap, v));
}

}  // namespace granflow::physics::simd

#endif
