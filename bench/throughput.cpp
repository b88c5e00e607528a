// Throughput of the engine on a fixed state: grain-steps per second over a fixed number of steps
// after a warm-up, the steps including the sources (inflow, sink) as in a run, no logging.
// Usage: bench_throughput SCENE.toml [--steps N] [--warmup W] [--repeat R] [--threads T]
//        [--set KEY=VALUE]...
// (--set as granflow run's: scene overrides, e.g. numerics.precision=mixed,
// numerics.integrator or a wider channel). Each
// line ends with the process's peak resident memory so far (getrusage ru_maxrss, KiB), the
// seconds the fill took (Sources) and the first World::compute_forces (the first neighbour-list
// build with its cell sort, and one force evaluation), and a forced rebuild after the timed
// steps with its force evaluation; none of them in the timed steps.
#include <sys/resource.h>
#include <time.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "physics/config.hpp"
#include "physics/sources.hpp"
#include "physics/world.hpp"
#include "scene/reader.hpp"

using namespace granflow;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: %s SCENE.toml [--steps N] [--warmup W] [--repeat R] [--threads T] "
                     "[--set KEY=VALUE]...\n",
                     argv[0]);
        return 2;
    }
    long steps = 5000, warmup = 500, repeat = 1, threads = 1;
    std::vector<std::string> sets;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--steps"))
            steps = std::atol(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--warmup"))
            warmup = std::atol(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--repeat"))
            repeat = std::atol(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--threads"))
            threads = std::atol(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--set"))
            sets.emplace_back(argv[i + 1]);
        else {
            std::fprintf(stderr, "bench_throughput: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    try {
        const scene::Scene s = scene::load_scene(argv[1], sets);
        for (long r = 0; r < repeat; ++r) {
            physics::Config cfg = physics::configure(s);
            cfg.threads = static_cast<int>(threads);
            const auto s0 = std::chrono::steady_clock::now();
            physics::World w(cfg);
            physics::Sources src(s, w);  // places the fill
            const auto s1 = std::chrono::steady_clock::now();
            w.compute_forces();  // the first neighbour-list build (cell sort, search) and forces
            const auto s2 = std::chrono::steady_clock::now();
            const double fill_sec = std::chrono::duration<double>(s1 - s0).count();
            const double first_sec = std::chrono::duration<double>(s2 - s1).count();
            // As in granflow run: one advance() call, the sources after each step.
            w.advance(static_cast<std::uint64_t>(warmup), [&] {
                src.after_step(w);
                return true;
            });
            double gs = static_cast<double>(w.grains.size());
            const auto builds0 = w.neighbours().builds();
            // CPU time too: on a shared machine the wall time counts the other processes' turns.
            timespec c0{}, c1{};
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
            const auto t0 = std::chrono::steady_clock::now();
            long done = 0;
            w.advance(static_cast<std::uint64_t>(steps), [&] {
                src.after_step(w);
                if (++done < steps) gs += static_cast<double>(w.grains.size());
                return true;
            });
            const double sec =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
            const double cpu = static_cast<double>(c1.tv_sec - c0.tv_sec) +
                               1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
            // One more list build on the state as it is now, forced (a new generation makes
            // every list stale, as the sources' insertions do), with its force evaluation: what
            // a rebuild costs once the arrays are allocated and touched, unlike the first (CPU seconds).
            ++w.grains.generation;
            // (process CPU time: compute_forces runs on this thread alone)
            timespec r0{}, r1{};
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &r0);
            w.compute_forces();
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &r1);
            const double rebuild_sec = static_cast<double>(r1.tv_sec - r0.tv_sec) +
                                       1e-9 * static_cast<double>(r1.tv_nsec - r0.tv_nsec);
            rusage ru{};
            getrusage(RUSAGE_SELF, &ru);
            std::printf(
                "grains %zu  steps %ld  seconds %.4f  grain_steps_per_second %.4g  "
                "ns_per_grain_step %.2f"
                "  list_builds %llu  listed_pairs %zu  cpu_seconds %.4f  max_rss_kib %ld"
                "  fill_seconds %.4f  first_forces_seconds %.5f  rebuild_seconds %.5f\n",
                w.grains.size(), steps, sec, gs / sec, 1e9 * sec / gs,
                static_cast<unsigned long long>(w.neighbours().builds() - builds0),
                w.neighbours().pairs(), cpu, ru.ru_maxrss, fill_sec, first_sec, rebuild_sec);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_throughput: %s\n", e.what());
        return 2;
    }
    return 0;
}
