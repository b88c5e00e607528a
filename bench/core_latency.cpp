// Core-to-core latency: two threads pinned to two CPUs pass a counter back and forth on one
// cache line; the time per round trip is twice the time a written line takes to reach the other
// core. A thread team pays it at each meeting and for every line one thread writes and another
// reads (World::advance), so bench/threads.sh prints it beside each two-thread reading: on this
// kind of VM it has been measured at 107 and at 450-490 ns within the same hour, and the team's
// speed-up follows it (bench/RESULTS.md).
// Usage: bench_core_latency [CPU_A CPU_B] [ROUND_TRIPS]   (defaults 0 1 200000)
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {
bool pin(int cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}
alignas(64) std::atomic<long> ball{0};
}  // namespace

int main(int argc, char** argv) {
    const int a = argc > 2 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
    const long n = argc > 3 ? std::atol(argv[3]) : 200000;
    if (n <= 0) {
        std::fprintf(stderr, "bench_core_latency: ROUND_TRIPS must be > 0\n");
        return 2;
    }
    bool pinned_b = true;
    std::thread other([&] {
        pinned_b = pin(b);
        for (long i = 0; i < n; ++i) {
            while (ball.load(std::memory_order_acquire) != 2 * i + 1) {
            }
            ball.store(2 * i + 2, std::memory_order_release);
        }
    });
    if (!pin(a)) {
        std::fprintf(stderr, "bench_core_latency: cannot pin to CPU %d\n", a);
        ball.store(-1);  // (the other thread never sees its turn: let the process end)
        std::_Exit(2);
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < n; ++i) {
        ball.store(2 * i + 1, std::memory_order_release);
        while (ball.load(std::memory_order_acquire) != 2 * i + 2) {
        }
    }
    const auto t1 = std::chrono::steady_clock::now();
    other.join();
    if (!pinned_b) {
        std::fprintf(stderr, "bench_core_latency: cannot pin to CPU %d\n", b);
        return 2;
    }
    std::printf("cpus %d %d  round_trips %ld  round_trip_ns %.0f\n", a, b, n,
                std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(n));
    return 0;
}
