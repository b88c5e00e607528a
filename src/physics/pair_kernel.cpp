// The pair kernel's run-time choice (pair_kernel.hpp): compiled for the build's baseline target,
// since it runs on every CPU.
#include "physics/pair_kernel.hpp"

#include <cstdlib>
#include <cstring>

namespace granflow::physics {

bool avx512_kernel_supported() {
#if defined(GRANFLOW_HAVE_AVX512_KERNEL)
    // GCC's and Clang's CPU model (libgcc's __cpu_indicator_init) counts a feature only when the
    // OS also saves the AVX-512 registers (XCR0), so this is the whole test.
    static const bool yes =
        __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
        __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512bw");
    return yes;
#else
    return false;
#endif
}

namespace {
bool forced_portable() {
    const char* v = std::getenv("GRANFLOW_PAIR_KERNEL");
    return v && std::strcmp(v, "portable") == 0;
}
}  // namespace

bool avx512_kernel() {
    static const bool yes = avx512_kernel_supported() && !forced_portable();
    return yes;
}

// Every tangential law (viscous, the spring and its rolling resistance) runs the kernel named.
std::string pair_kernel_description() {
    if (avx512_kernel()) return "avx512 (AVX-512 F/CD/VL/DQ/BW, chosen at run time)";
#if defined(GRANFLOW_HAVE_AVX512_KERNEL)
    if (avx512_kernel_supported()) return "portable (GRANFLOW_PAIR_KERNEL=portable)";
    return "portable (this CPU has no AVX-512)";
#else
    return "portable (built without the AVX-512 kernel: not an x86-64 build)";
#endif
}

}  // namespace granflow::physics
