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

#include "physics/neighbours.hpp"
#include "physics/pair_kernel.hpp"

using namespace granflow::physics;

namespace {

struct Case {
    Grains g;
    std::vector<int> first, nbr;
    // The mixed kernel's inputs: reference positions (as a neighbour list's x0, up to 0.05 from
    // the positions, a skin's scale) and each pair's reference difference.
    Doubles x0, y0;
    std::vector<float> drx, dry;
    void references(unsigned seed) {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> u(-0.05, 0.05);
        x0.resize(g.size());
        y0.resize(g.size());
        for (std::size_t i = 0; i < g.size(); ++i) {
            x0[i] = g.x[i] + u(rng);
            y0[i] = g.y[i] + u(rng);
        }
        drx.resize(first.size());
        dry.resize(first.size());
        for (std::size_t k = 0; k < first.size(); ++k) {
            drx[k] = reference_difference(x0[first[k]], x0[nbr[k]]);
            dry[k] = reference_difference(y0[first[k]], y0[nbr[k]]);
        }
    }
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
    c.references(seed + 1);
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

// The same for the mixed-precision kernels: float outputs in q (four blocks of the pair count),
// the case's references, float records rec (nullptr: the kernel reads the double arrays).
template <class Normal>
PairArrays<Normal> mixed_arrays_of(const Case& c, const Normal& law, std::vector<float>& q,
                                   const FloatRecords* rec) {
    const std::size_t np = c.first.size();
    PairArrays<Normal> pa =
        PairArrays<Normal>::of(c.g, c.first.data(), c.nbr.data(), nullptr, nullptr, nullptr,
                               nullptr, law, 0.7, 0.5, nullptr);
    pa.qfx = q.data();
    pa.qfy = q.data() + np;
    pa.qti = q.data() + 2 * np;
    pa.qtj = q.data() + 3 * np;
    pa.x0 = c.x0.data();
    pa.y0 = c.y0.data();
    pa.drx = c.drx.data();
    pa.dry = c.dry.data();
    pa.frec = rec;
    return pa;
}

FloatRecords float_records(const Case& c) {
    FloatRecords fr;
    fr.resize(c.g.size());
    fr.pack(c.g, c.x0.data(), c.y0.data(), 0, static_cast<int>(c.g.size()));
    return fr;
}

// The mixed-precision kernels (numerics.precision = "mixed", with and without fma): sixteen
// lanes against the portable float loop, bit for bit.
template <class Normal, bool Friction, bool Fma>
void expect_same_bits_mixed(const Case& c, const Normal& law, int k0, int k1, bool records) {
    const int np = static_cast<int>(c.first.size());
    const FloatRecords fr = float_records(c);
    std::vector<float> a(4 * static_cast<std::size_t>(np), -1.0f), b = a;
    const FloatRecords* r = records ? &fr : nullptr;
    const int ca =
        pair_kernel_avx512<Normal, Friction, true, Fma>(mixed_arrays_of(c, law, a, r), k0, k1);
    const int cb = pair_kernel_portable_mixed<Normal, Friction, Fma>(
        mixed_arrays_of(c, law, b, nullptr), k0, k1);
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
    const int ca =
        pair_kernel_avx512<Normal, Friction, false, Fma>(arrays_of(c, law, a, r), k0, k1);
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
        for (auto [k0, k1] :
             {std::pair{0, np}, std::pair{3, np - 5}, std::pair{13, 14}, std::pair{8, 16},
              std::pair{5, 12}, std::pair{16, 33}, std::pair{9, 40}}) {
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
    check_law(Hertz{2.0e5, 3.0});
    check_law(HertzLiteral{2.0e5, 3.0});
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
    const PairArrays<Hertz> pa = arrays_of(c, Hertz{2.0e5, 3.0}, f, rec.data());
    EXPECT_EQ((pair_kernel_avx512<Hertz, true>(pa, 0, np)), 1);
    EXPECT_EQ((pair_kernel_avx512<Hertz, true>(pa, k, k + 1)), 1);
    EXPECT_EQ((pair_kernel_avx512<Hertz, true>(pa, k + 1, np)), 0);
    EXPECT_EQ((pair_kernel_portable<Hertz, true>(pa, 0, k)), 0);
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
    check_choice_errors<Hertz, true>(Hertz{2.0e5, 3.0});
    check_choice_errors<Hertz, false>(Hertz{2.0e5, 3.0});
    check_choice_errors<HertzLiteral, true>(HertzLiteral{2.0e5, 3.0});
    check_choice_errors<Linear, true>(Linear{1.0e4, 2.0});
}

// FloatRecords::pack with AVX-512 (sixteen grains in registers, the records transposed there)
// against its plain loop, byte for byte, over ranges starting and ending off the blocks of 16.
TEST(PairKernel, FloatRecordsPackLikeThePlainLoop) {
    if (!avx512_kernel_supported())
        GTEST_SKIP() << "no AVX-512 kernel here: " << pair_kernel_description();
    const Case c = make_case(203, 14.0, 11u, 1);
    const int n = static_cast<int>(c.g.size());
    for (auto [b, e] :
         {std::pair{0, n}, std::pair{3, n - 5}, std::pair{16, 48}, std::pair{5, 12}}) {
        FloatRecords a, p;
        a.resize(c.g.size());
        p.resize(c.g.size());
        for (FloatRecords* q : {&a, &p}) {  // every slot defined, so untouched ones compare too
            std::fill(q->records(), q->records() + FloatRecords::kStride * n, -1.0f);
            for (int k = 0; k < FloatRecords::kFields; ++k)
                std::fill(q->field(k), q->field(k) + n, -1.0f);
        }
        a.pack(c.g, c.x0.data(), c.y0.data(), b, e);
        p.pack_plain(c.g, c.x0.data(), c.y0.data(), b, e);
        ASSERT_EQ(std::memcmp(a.records(), p.records(), sizeof(float) * FloatRecords::kStride * n),
                  0)
            << "records, range " << b << ", " << e;
        for (int k = 0; k < FloatRecords::kFields; ++k)
            ASSERT_EQ(std::memcmp(a.field(k), p.field(k), sizeof(float) * n), 0)
                << "field " << k << ", range " << b << ", " << e;
    }
}

// The mixed kernel's relative position is the pair's reference difference plus the grains'
// displacements since the list's build, each a float of the size of a diameter or of the skin,
// so its precision does not depend on where the grains are. The same case moved by 3e4 diameters
// (a float's spacing there, 2e-3, is larger than most of the case's overlaps): the mixed forces
// stay within check_choice_errors' tolerance (1e-4 of the largest force) of the double formula
// evaluated on the moved grains, and so do they at the origin. Rounding the coordinates to float
// instead would miss by up to the force of a 2e-3 overlap (checked: the test fails when
// mixed_grain rounds x and x0 separately).
TEST(PairKernel, MixedPrecisionDoesNotDependOnTheCoordinates) {
    const Hertz law{2.0e5, 3.0};
    for (double shift : {0.0, 3.0e4}) {
        Case c = make_case(400, 14.0, 3u, 1);
        for (std::size_t i = 0; i < c.g.size(); ++i) {
            c.g.x[i] += shift;
            c.g.y[i] += shift;
        }
        c.references(4u);
        const int np = static_cast<int>(c.first.size());
        std::vector<double> d(4 * static_cast<std::size_t>(np));
        std::vector<float> q(4 * static_cast<std::size_t>(np));
        pair_kernel_portable<Hertz, true>(arrays_of(c, law, d, nullptr), 0, np);
        pair_kernel_portable_mixed<Hertz, true, false>(mixed_arrays_of(c, law, q, nullptr), 0, np);
        double scale = 0;
        for (double v : d) scale = std::max(scale, std::abs(v));
        ASSERT_GT(scale, 0);
        for (int k = 0; k < 4 * np; ++k)
            ASSERT_NEAR(static_cast<double>(q[k]), d[k], 1e-4 * scale)
                << "shift " << shift << ", array " << k / np << ", pair " << k % np;
    }
}

// The spring's kernels (contact.tangential = "spring", pair_math_spring_rel): the AVX-512 kernel
// against the portable one, bit for bit, forces, torques and the new stored displacements, with
// and without the rolling resistance, second grains from records or gathered, the history read
// in the list's order or through a team's pair indices (h.pair), over the ranges check_law uses.
// The stored displacements are drawn so that some contacts stick (|k_t xi| below the cap) and
// others slide (xi far beyond it: the truncation), and some are zero (a new contact).
namespace {
struct SpringCase {
    std::vector<double> xi, roll;  // stored displacements, indexed by history slot
    std::vector<int> pair;         // pair k's slot (a team's cross pairs: the list pair repeated)
};
SpringCase spring_case(int np, unsigned seed) {
    SpringCase s;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    // Hertz{2e5, 3} at overlaps ~0.1: k_t = 2/7 k sqrt(delta) ~ 2e4, F_n ~ 6e3, so the cap
    // mu F_n / k_t ~ 0.1: |xi| up to 0.3 sticks or slides; 30 slides.
    for (int k = 0; k < 2 * np; ++k) {
        const int kind = k % 4;
        s.xi.push_back(kind == 0 ? 0.0 : kind == 3 ? 30 * u(rng) : 0.3 * u(rng));
        s.roll.push_back(kind == 1 ? 0.0 : 0.02 * u(rng));
    }
    for (int k = 0; k < np; ++k) s.pair.push_back((k * 7 + 3) % (2 * np));
    return s;
}
// The kernels' history arrays of case sc (indexed: through its pair indices, as a team's cross
// pairs), the new displacements into xi_out and roll_out; k_t / k_n 2/7, dt 1e-3, and a rolling
// law whose cap some contacts reach.
SpringHistory spring_history(const SpringCase& sc, bool indexed, std::vector<double>& xi_out,
                             std::vector<double>& roll_out) {
    SpringHistory h{sc.xi.data(), indexed ? sc.pair.data() : nullptr, xi_out.data(), 2.0 / 7.0,
                    1e-3};
    h.roll_in = sc.roll.data();
    h.roll_out = roll_out.data();
    h.roll = RollingLaw{3.0e3, 0.2, 0.1};
    return h;
}

template <class Normal, bool Rolling>
void expect_same_spring_bits(const Case& c, const SpringCase& sc, const Normal& law, int k0, int k1,
                             bool records, bool indexed) {
    const int np = static_cast<int>(c.first.size());
    GrainRecords rec;
    rec.resize(c.g.size());
    rec.pack(c.g, 0, static_cast<int>(c.g.size()));
    std::vector<double> fa(4 * static_cast<std::size_t>(np), -1.0), fb = fa;
    std::vector<double> xa(np, -1.0), xb = xa, ra = xa, rb = xa;
    auto history = [&](std::vector<double>& xi_out, std::vector<double>& roll_out) {
        return spring_history(sc, indexed, xi_out, roll_out);
    };
    const double* r = records ? rec.data() : nullptr;
    const int ca = pair_kernel_spring_avx512<Normal, Rolling>(arrays_of(c, law, fa, r),
                                                              history(xa, ra), k0, k1);
    const int cb = pair_kernel_spring_portable<Normal, Rolling>(arrays_of(c, law, fb, r),
                                                                history(xb, rb), k0, k1);
    EXPECT_EQ(ca, cb);
    auto where = [&](const char* what, int k) {
        return std::string(what) + " " + std::to_string(k) + " (range " + std::to_string(k0) +
               ", " + std::to_string(k1) + (records ? ", records" : ", gathers") +
               (indexed ? ", indexed" : ", streamed") + (Rolling ? ", rolling)" : ")");
    };
    for (int k = 0; k < 4 * np; ++k)
        ASSERT_EQ(std::memcmp(&fa[k], &fb[k], sizeof(double)), 0)
            << where("force array/pair", k) << ": " << fa[k] << " against " << fb[k];
    if (k0 == 0 && k1 == np && !indexed) {
        // The case has both kinds of contact: stuck ones (xi moved by v_s dt, below 2e-3 here:
        // |v| < 1 and |w| < 2 with dt 1e-3) and sliding ones (xi truncated to the cap, moved by
        // more), so both branches of spring_update are compared.
        int stuck = 0, sliding = 0;
        for (int k = 0; k < np; ++k) {
            if (xb[k] == 0) continue;  // apart
            (std::abs(xb[k] - sc.xi[k]) < 1e-2 ? stuck : sliding) += 1;
        }
        EXPECT_GT(stuck, 10);
        EXPECT_GT(sliding, 10);
    }
    for (int k = 0; k < np; ++k) {
        ASSERT_EQ(std::memcmp(&xa[k], &xb[k], sizeof(double)), 0)
            << where("xi of pair", k) << ": " << xa[k] << " against " << xb[k];
        ASSERT_EQ(std::memcmp(&ra[k], &rb[k], sizeof(double)), 0)
            << where("rolling xi of pair", k) << ": " << ra[k] << " against " << rb[k];
    }
}

// The same in mixed precision (numerics.precision = "mixed"): the sixteen-lane kernel against the
// portable float loop, bit for bit, the new stored displacements being floats stored in the double
// history, first and second grains from float records or from the double arrays.
template <class Normal, bool Rolling>
void expect_same_spring_bits_mixed(const Case& c, const SpringCase& sc, const Normal& law, int k0,
                                   int k1, bool records, bool indexed) {
    const int np = static_cast<int>(c.first.size());
    const FloatRecords fr = float_records(c);
    std::vector<float> qa(4 * static_cast<std::size_t>(np), -1.0f), qb = qa;
    std::vector<double> xa(np, -1.0), xb = xa, ra = xa, rb = xa;
    auto history = [&](std::vector<double>& xi_out, std::vector<double>& roll_out) {
        return spring_history(sc, indexed, xi_out, roll_out);
    };
    const int ca = pair_kernel_spring_avx512<Normal, Rolling, true>(
        mixed_arrays_of(c, law, qa, records ? &fr : nullptr), history(xa, ra), k0, k1);
    const int cb = pair_kernel_spring_portable_mixed<Normal, Rolling>(
        mixed_arrays_of(c, law, qb, nullptr), history(xb, rb), k0, k1);
    EXPECT_EQ(ca, cb);
    auto where = [&](const char* what, int k) {
        return std::string(what) + " " + std::to_string(k) + " (mixed, range " +
               std::to_string(k0) + ", " + std::to_string(k1) +
               (records ? ", records" : ", doubles") + (indexed ? ", indexed" : ", streamed") +
               (Rolling ? ", rolling)" : ")");
    };
    for (int k = 0; k < 4 * np; ++k)
        ASSERT_EQ(std::memcmp(&qa[k], &qb[k], sizeof(float)), 0)
            << where("force array/pair", k) << ": " << qa[k] << " against " << qb[k];
    for (int k = 0; k < np; ++k) {
        ASSERT_EQ(std::memcmp(&xa[k], &xb[k], sizeof(double)), 0)
            << where("xi of pair", k) << ": " << xa[k] << " against " << xb[k];
        ASSERT_EQ(std::memcmp(&ra[k], &rb[k], sizeof(double)), 0)
            << where("rolling xi of pair", k) << ": " << ra[k] << " against " << rb[k];
    }
}
}  // namespace

TEST(PairKernel, SpringSameBitsAsThePortableKernel) {
    if (!avx512_kernel_supported())
        GTEST_SKIP() << "no AVX-512 kernel here: " << pair_kernel_description();
    for (int spread : {1, 7, 40}) {
        const Case c = make_case(400, 14.0, 29u + static_cast<unsigned>(spread), spread);
        const int np = static_cast<int>(c.first.size());
        ASSERT_GT(np, 50);
        const SpringCase sc = spring_case(np, 5u + static_cast<unsigned>(spread));
        for (auto [k0, k1] :
             {std::pair{0, np}, std::pair{3, np - 5}, std::pair{13, 14}, std::pair{8, 16},
              std::pair{5, 12}, std::pair{16, 33}, std::pair{9, 40}})
            for (bool records : {true, false})
                for (bool indexed : {false, true}) {
                    expect_same_spring_bits<Hertz, false>(c, sc, Hertz{2.0e5, 3.0}, k0, k1, records,
                                                          indexed);
                    expect_same_spring_bits<Hertz, true>(c, sc, Hertz{2.0e5, 3.0}, k0, k1, records,
                                                         indexed);
                    expect_same_spring_bits<HertzLiteral, true>(c, sc, HertzLiteral{2.0e5, 3.0}, k0,
                                                                k1, records, indexed);
                    expect_same_spring_bits<Linear, false>(c, sc, Linear{1.0e4, 2.0}, k0, k1,
                                                           records, indexed);
                    expect_same_spring_bits_mixed<Hertz, false>(c, sc, Hertz{2.0e5, 3.0}, k0, k1,
                                                                records, indexed);
                    expect_same_spring_bits_mixed<Hertz, true>(c, sc, Hertz{2.0e5, 3.0}, k0, k1,
                                                               records, indexed);
                    expect_same_spring_bits_mixed<HertzLiteral, true>(
                        c, sc, HertzLiteral{2.0e5, 3.0}, k0, k1, records, indexed);
                    expect_same_spring_bits_mixed<Linear, false>(c, sc, Linear{1.0e4, 2.0}, k0, k1,
                                                                 records, indexed);
                }
    }
}

// The mixed spring against the double spring (portable kernels, all pairs of the case, stuck and
// sliding contacts as spring_case draws them): the float arithmetic of check_choice_errors' mixed
// case (tolerance 1e-4 of the largest force, for the same reason: ~30 float roundings and the
// cancellation in delta) plus the stored displacement rounded to float on the way in (2^-24 of it,
// whose force k_t xi is at most the cap: inside the same tolerance). The new displacements within
// 1e-4 of the largest one: a stuck contact's is xi + v_s dt, a sliding one's (cap - gamma_s v_s) /
// k_t, each a few float roundings of terms no larger than that. At least one value differs from
// double (the float path in use), and the mixed displacements are floats.
TEST(PairKernel, SpringMixedStaysNearTheDoubleSpring) {
    const Case c = make_case(400, 14.0, 3u, 1);
    const int np = static_cast<int>(c.first.size());
    const SpringCase sc = spring_case(np, 5u);
    const Hertz law{2.0e5, 3.0};
    std::vector<double> d(4 * static_cast<std::size_t>(np)), xd(np), xq(np), rd(np), rq(np);
    std::vector<float> q(4 * static_cast<std::size_t>(np));
    auto history = [&](std::vector<double>& xi_out, std::vector<double>& roll_out) {
        return spring_history(sc, false, xi_out, roll_out);
    };
    pair_kernel_spring_portable<Hertz, true>(arrays_of(c, law, d, nullptr), history(xd, rd), 0, np);
    pair_kernel_spring_portable_mixed<Hertz, true>(mixed_arrays_of(c, law, q, nullptr),
                                                   history(xq, rq), 0, np);
    double scale = 0, xscale = 0;
    for (double v : d) scale = std::max(scale, std::abs(v));
    for (double v : xd) xscale = std::max(xscale, std::abs(v));
    ASSERT_GT(scale, 0);
    ASSERT_GT(xscale, 0);
    int diff = 0;
    for (int k = 0; k < 4 * np; ++k) {
        EXPECT_NEAR(static_cast<double>(q[k]), d[k], 1e-4 * scale)
            << "array " << k / np << ", pair " << k % np;
        diff += static_cast<double>(q[k]) != d[k];
    }
    for (int k = 0; k < np; ++k) {
        EXPECT_NEAR(xq[k], xd[k], 1e-4 * xscale) << "xi of pair " << k;
        EXPECT_EQ(static_cast<double>(static_cast<float>(xq[k])), xq[k]) << "xi of pair " << k;
        diff += xq[k] != xd[k];
    }
    EXPECT_GT(diff, 0);
}
