// The AVX-512 pair kernel against the portable one (physics/pair_kernel.hpp): the same bits for
// every pair, law and friction setting, second grains read from records or gathered, over whole
// lists and over ranges that start and end inside rows and inside blocks of eight, with first
// grains close together (the window path) and far apart (the gather path), and the same
// coincident-centre flag. The portable kernel is the one the physics tests (test_dynamics,
// test_collision) check against analytic results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "physics/pair_kernel.hpp"

using namespace granflow::physics;

namespace {

struct Case {
    Grains g;
    std::vector<int> first, nbr;
};

// n grains in a square of side L (diameter ~1), every pair closer than 1.3 listed in row order;
// `spread` > 1 leaves rows empty between listed ones (first grains far apart in index).
Case make_case(int n, double L, unsigned seed, int spread) {
    Case c;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < n; ++i) {
        const double r = 0.5 * (0.9 + 0.2 * u(rng));
        c.g.add(static_cast<std::uint64_t>(i), L * u(rng), L * u(rng), u(rng) - 0.5, u(rng) - 0.5,
                r, 1.0, 0.1, 0.0);
        c.g.w[i] = 4 * (u(rng) - 0.5);
        c.g.px[i] = c.g.vx[i] + 0.01 * u(rng);
        c.g.py[i] = c.g.vy[i] - 0.01 * u(rng);
        c.g.pw[i] = c.g.w[i];
    }
    // One pair exactly touching and one exactly apart by rounding-free numbers.
    c.g.x[1] = c.g.x[0] + c.g.r[0] + c.g.r[1];
    c.g.y[1] = c.g.y[0];
    for (int i = 0; i < n; i += spread)
        for (int j = i + 1; j < n; ++j) {
            const double dx = c.g.x[i] - c.g.x[j], dy = c.g.y[i] - c.g.y[j];
            if (dx * dx + dy * dy < 1.3 * 1.3) {
                c.first.push_back(i);
                c.nbr.push_back(j);
            }
        }
    return c;
}

// The kernel's arrays for case c: its grains, its pairs, outputs in f (four blocks of the pair
// count), records rec (nullptr: the gather path), gamma_s 0.7 and mu 0.5.
template <class Normal>
PairArrays<Normal> arrays_of(const Case& c, const Normal& law, std::vector<double>& f,
                             const double* rec) {
    const std::size_t np = c.first.size();
    return PairArrays<Normal>::of(c.g, c.first.data(), c.nbr.data(), f.data(), f.data() + np,
                                  f.data() + 2 * np, f.data() + 3 * np, law, 0.7, 0.5, rec);
}

// The same for the mixed-precision kernels: float outputs in q (four blocks of the pair count).
template <class Normal>
PairArrays<Normal> mixed_arrays_of(const Case& c, const Normal& law, std::vector<float>& q,
                                   const double* rec) {
    const std::size_t np = c.first.size();
    PairArrays<Normal> pa = PairArrays<Normal>::of(c.g, c.first.data(), c.nbr.data(), nullptr,
                                                   nullptr, nullptr, nullptr, law, 0.7, 0.5, rec);
    pa.qfx = q.data();
    pa.qfy = q.data() + np;
    pa.qti = q.data() + 2 * np;
    pa.qtj = q.data() + 3 * np;
    return pa;
}

// The mixed-precision kernels (numerics.precision = "mixed", with and without fma): sixteen
// lanes against the portable float loop, bit for bit.
template <class Normal, bool Friction, bool Fma>
void expect_same_bits_mixed(const Case& c, const Normal& law, int k0, int k1, bool records) {
    const int np = static_cast<int>(c.first.size());
    GrainRecords rec;
    rec.resize(c.g.size());
    rec.pack(c.g, 0, static_cast<int>(c.g.size()));
    std::vector<float> a(4 * static_cast<std::size_t>(np), -1.0f), b = a;
    const double* r = records ? rec.data() : nullptr;
    const int ca =
        pair_kernel_avx512<Normal, Friction, true, Fma>(mixed_arrays_of(c, law, a, r), k0, k1);
    const int cb =
        pair_kernel_portable_mixed<Normal, Friction, Fma>(mixed_arrays_of(c, law, b, r), k0, k1);
    EXPECT_EQ(ca, cb);
    for (int k = 0; k < 4 * np; ++k)
        ASSERT_EQ(std::memcmp(&a[k], &b[k], sizeof(float)), 0)
            << "mixed" << (Fma ? "+fma" : "") << ", array " << k / np << ", pair " << k % np
            << " (range " << k0 << ", " << k1 << (records ? ", records" : ", gathers")
            << "): " << a[k] << " against " << b[k];
}

template <class Normal, bool Friction, bool Fma = false>
void expect_same_bits(const Case& c, const Normal& law, int k0, int k1, bool records) {
    const int np = static_cast<int>(c.first.size());
    GrainRecords rec;
    rec.resize(c.g.size());
    rec.pack(c.g, 0, static_cast<int>(c.g.size()));
    std::vector<double> a(4 * static_cast<std::size_t>(np), -1.0), b = a;
    const double* r = records ? rec.data() : nullptr;
    const int ca = pair_kernel_avx512<Normal, Friction, false, Fma>(arrays_of(c, law, a, r), k0, k1);
    const int cb = pair_kernel_portable<Normal, Friction, Fma>(arrays_of(c, law, b, r), k0, k1);
    EXPECT_EQ(ca, cb);
    // Bit for bit (memcmp: also tells -0.0 from 0.0), untouched slots included.
    for (int k = 0; k < 4 * np; ++k)
        ASSERT_EQ(std::memcmp(&a[k], &b[k], sizeof(double)), 0)
            << "array " << k / np << ", pair " << k % np << " (range " << k0 << ", " << k1
            << (records ? ", records" : ", gathers") << "): " << a[k] << " against " << b[k];
}

template <class Normal>
void check_law(const Normal& law) {
    for (int spread : {1, 7, 40}) {
        const Case c = make_case(400, 14.0, 17u + static_cast<unsigned>(spread), spread);
        const int np = static_cast<int>(c.first.size());
        ASSERT_GT(np, 50);
        for (auto [k0, k1] : {std::pair{0, np}, std::pair{3, np - 5}, std::pair{13, 14},
                              std::pair{8, 16}, std::pair{5, 12}, std::pair{16, 33},
                              std::pair{9, 40}}) {
            for (bool records : {true, false}) {
                expect_same_bits<Normal, true>(c, law, k0, k1, records);
                expect_same_bits<Normal, false>(c, law, k0, k1, records);
                expect_same_bits<Normal, true, true>(c, law, k0, k1, records);
                expect_same_bits<Normal, false, true>(c, law, k0, k1, records);
                expect_same_bits_mixed<Normal, true, false>(c, law, k0, k1, records);
                expect_same_bits_mixed<Normal, false, false>(c, law, k0, k1, records);
                expect_same_bits_mixed<Normal, true, true>(c, law, k0, k1, records);
                expect_same_bits_mixed<Normal, false, true>(c, law, k0, k1, records);
            }
        }
    }
}

}  // namespace

TEST(PairKernel, SameBitsAsThePortableKernel) {
    if (!avx512_kernel_supported())
        GTEST_SKIP() << "no AVX-512 kernel here: " << pair_kernel_description();
    check_law(HertzB{2.0e5, 3.0});
    check_law(HertzA{2.0e5, 3.0});
    check_law(Linear{1.0e4, 2.0});
}

TEST(PairKernel, FlagsCoincidentCentresLikeThePortableKernel) {
    if (!avx512_kernel_supported())
        GTEST_SKIP() << "no AVX-512 kernel here: " << pair_kernel_description();
    Case c = make_case(64, 6.0, 5u, 1);
    const int np = static_cast<int>(c.first.size());
    // Put the second grain of a pair in the middle of the list onto its first grain.
    const int k = np / 2;
    c.g.x[c.nbr[k]] = c.g.x[c.first[k]];
    c.g.y[c.nbr[k]] = c.g.y[c.first[k]];
    GrainRecords rec;
    rec.resize(c.g.size());
    rec.pack(c.g, 0, static_cast<int>(c.g.size()));
    std::vector<double> f(4 * static_cast<std::size_t>(np));
    const PairArrays<HertzB> pa = arrays_of(c, HertzB{2.0e5, 3.0}, f, rec.data());
    EXPECT_EQ((pair_kernel_avx512<HertzB, true>(pa, 0, np)), 1);
    EXPECT_EQ((pair_kernel_avx512<HertzB, true>(pa, k, k + 1)), 1);
    EXPECT_EQ((pair_kernel_avx512<HertzB, true>(pa, k + 1, np)), 0);
    EXPECT_EQ((pair_kernel_portable<HertzB, true>(pa, 0, k)), 0);
}

// What the choices change, against the double formula as written (portable kernels, all pairs of
// a case with overlaps up to 0.3 d, grains of diameter ~1 at coordinates up to 14):
// - fma: each fused product skips one rounding, so a pair's force moves by a few units in the
//   last place of the terms it sums. Bound: 1e-13 of the largest force of the case (about 500
//   ulps of double: the law's k delta - gamma v_n cancels, which magnifies the difference near
//   the force's zero, but never beyond the size of the terms). At least one pair must differ, or
//   the fused path is not in use.
// - mixed: single precision rounds each operation to 2^-24 = 6e-8; the formula's ~30 operations,
//   with the cancellation of delta = r_i + r_j - |d| (delta down to 1e-3 d here, so its relative
//   error up to 6e-8 / 1e-3 = 6e-5) bound the error. Tolerance 1e-4 of the largest force of the
//   case, and at least one pair different from double (the float path in use).
template <class Normal, bool Friction>
void check_choice_errors(const Normal& law) {
    const Case c = make_case(400, 14.0, 3u, 1);
    const int np = static_cast<int>(c.first.size());
    std::vector<double> d(4 * static_cast<std::size_t>(np)), f = d;
    std::vector<float> q(4 * static_cast<std::size_t>(np));
    pair_kernel_portable<Normal, Friction>(arrays_of(c, law, d, nullptr), 0, np);
    pair_kernel_portable<Normal, Friction, true>(arrays_of(c, law, f, nullptr), 0, np);
    pair_kernel_portable_mixed<Normal, Friction, false>(mixed_arrays_of(c, law, q, nullptr), 0, np);
    const int arrays = Friction ? 4 : 2;
    double scale = 0;
    for (int k = 0; k < arrays * np; ++k) scale = std::max(scale, std::abs(d[k]));
    ASSERT_GT(scale, 0);
    int fma_diff = 0, mixed_diff = 0;
    for (int k = 0; k < arrays * np; ++k) {
        EXPECT_NEAR(f[k], d[k], 1e-13 * scale) << "fma, array " << k / np << ", pair " << k % np;
        EXPECT_NEAR(static_cast<double>(q[k]), d[k], 1e-4 * scale)
            << "mixed, array " << k / np << ", pair " << k % np;
        fma_diff += f[k] != d[k];
        mixed_diff += static_cast<double>(q[k]) != d[k];
    }
    EXPECT_GT(fma_diff, 0);
    EXPECT_GT(mixed_diff, 0);
}

TEST(PairKernel, ChoicesStayNearTheDoubleFormula) {
    check_choice_errors<HertzB, true>(HertzB{2.0e5, 3.0});
    check_choice_errors<HertzB, false>(HertzB{2.0e5, 3.0});
    check_choice_errors<HertzA, true>(HertzA{2.0e5, 3.0});
    check_choice_errors<Linear, true>(Linear{1.0e4, 2.0});
}
