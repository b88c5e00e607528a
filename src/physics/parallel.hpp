// Splitting a loop over [0, n) into contiguous chunks, one per thread (OpenMP), or running it as
// one chunk when there is one thread or too little work to pay for waking a team. Every loop run
// this way computes each element independently of the chunking, and the chunk results are
// combined with an exact, order-free operation (max, min, or), so the result is the same bits
// whatever the number of threads.
#pragma once
#include <algorithm>
#include <array>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace granflow::physics {

inline constexpr int kMaxThreads = 64;
// Below this many elements a loop runs on the calling thread only: a team's start and barrier
// cost about a microsecond, more than ~500 elements of our loops take.
inline constexpr int kMinParallel = 512;

// f(begin, end) -> T for each chunk; results folded with combine(T, T).
template <class T, class F, class C>
T parallel_reduce(int n, int threads, T init, F&& f, C&& combine) {
    threads = std::clamp(threads, 1, kMaxThreads);
    if (threads == 1 || n < kMinParallel) return combine(init, f(0, n));
    std::array<T, kMaxThreads> part;
    part.fill(init);
    int used = 1;
#pragma omp parallel num_threads(threads)
    {
        int t = 0, nt = 1;
#ifdef _OPENMP
        t = omp_get_thread_num();
        nt = omp_get_num_threads();
#endif
        const int b = static_cast<int>(static_cast<long>(n) * t / nt);
        const int e = static_cast<int>(static_cast<long>(n) * (t + 1) / nt);
        part[t] = f(b, e);
        if (t == 0) used = nt;
    }
    T acc = init;
    for (int t = 0; t < used; ++t) acc = combine(acc, part[t]);
    return acc;
}

template <class F>
void parallel_for(int n, int threads, F&& f) {
    parallel_reduce(
        n, threads, 0,
        [&](int b, int e) {
            f(b, e);
            return 0;
        },
        [](int a, int) { return a; });
}

}  // namespace granflow::physics
