// SPDX-License-Identifier: MIT
// fp32 peak of this machine: independent FMA chains (enough to cover latency x pipes) on
// every hardware thread at once. The ISA-specific loops carry a target attribute and are
// picked at run time, so the peak is the machine's, not the one our -march allows.
#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "BakePeers.h"

namespace plume::bench {

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// Each chain: a = a * m + c converges to c / (1 - m) = 0.1: no overflow, no denormals. The
// chain loop must be unrolled so that the accumulators live in registers (not unrolled, GCC
// keeps them in memory and the loop measures store forwarding, at less than half the peak).
__attribute__((target("avx512f"))) float loopAvx512(std::int64_t iters) {
    constexpr int kChains = 16;
    __m512 a[kChains];
    for (int j = 0; j < kChains; ++j) a[j] = _mm512_set1_ps(0.5f + 0.01f * float(j));
    const __m512 m = _mm512_set1_ps(0.999f), c = _mm512_set1_ps(1e-4f);
    for (std::int64_t i = 0; i < iters; ++i)
#pragma GCC unroll 16
        for (int j = 0; j < kChains; ++j) a[j] = _mm512_fmadd_ps(a[j], m, c);
    for (int j = 1; j < kChains; ++j) a[0] = _mm512_add_ps(a[0], a[j]);
    alignas(64) float out[16];
    _mm512_store_ps(out, a[0]);
    return out[0] + out[15];
}

__attribute__((target("avx2,fma"))) float loopAvx2(std::int64_t iters) {
    constexpr int kChains = 12;
    __m256 a[kChains];
    for (int j = 0; j < kChains; ++j) a[j] = _mm256_set1_ps(0.5f + 0.01f * float(j));
    const __m256 m = _mm256_set1_ps(0.999f), c = _mm256_set1_ps(1e-4f);
    for (std::int64_t i = 0; i < iters; ++i)
#pragma GCC unroll 16
        for (int j = 0; j < kChains; ++j) a[j] = _mm256_fmadd_ps(a[j], m, c);
    for (int j = 1; j < kChains; ++j) a[0] = _mm256_add_ps(a[0], a[j]);
    alignas(32) float out[8];
    _mm256_store_ps(out, a[0]);
    return out[0] + out[7];
}

// The x86-64 baseline (SSE2): no FMA, a multiply and an add per lane.
float loopSse(std::int64_t iters) {
    constexpr int kChains = 12;
    __m128 a[kChains];
    for (int j = 0; j < kChains; ++j) a[j] = _mm_set1_ps(0.5f + 0.01f * float(j));
    const __m128 m = _mm_set1_ps(0.999f), c = _mm_set1_ps(1e-4f);
    for (std::int64_t i = 0; i < iters; ++i)
#pragma GCC unroll 16
        for (int j = 0; j < kChains; ++j) a[j] = _mm_add_ps(_mm_mul_ps(a[j], m), c);
    for (int j = 1; j < kChains; ++j) a[0] = _mm_add_ps(a[0], a[j]);
    return _mm_cvtss_f32(a[0]);
}

// GFLOP/s of `loop` (flopsPerIter per iteration) run on every hardware thread at once.
template <class Loop>
double measureOnce(Loop loop, double flopsPerIter, double seconds) {
    std::int64_t iters = 1 << 16;
    for (;;) {  // calibrate on one thread to ~seconds / 4
        const double t0 = now();
        volatile float sink = loop(iters);
        (void)sink;
        if (now() - t0 > seconds / 4 || iters > (std::int64_t(1) << 40)) break;
        iters *= 2;
    }
    iters *= 4;
    const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<float> sinks(threads);
    std::vector<std::thread> pool;
    const double t0 = now();
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back([&, t] { sinks[t] = loop(iters); });
    for (auto& th : pool) th.join();
    const double t = now() - t0;
    volatile float keep = sinks[0];
    (void)keep;
    return double(threads) * double(iters) * flopsPerIter / t / 1e9;
}

// A peak is the best the machine can do: the best of eight short tries, so that another
// process taking the cores for a while lowers it less.
template <class Loop>
double measure(Loop loop, double flopsPerIter, double seconds) {
    double best = 0;
    for (int k = 0; k < 8; ++k) best = std::max(best, measureOnce(loop, flopsPerIter, seconds / 8));
    return best;
}

}  // namespace

std::vector<FmaPeak> measureFmaPeaks(double seconds) {
    std::vector<FmaPeak> peaks;
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f"))
        peaks.push_back({"avx512 fma", measure(loopAvx512, 16.0 * 16 * 2, seconds)});
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
        peaks.push_back({"avx2 fma", measure(loopAvx2, 12.0 * 8 * 2, seconds)});
    peaks.push_back({"sse mul+add", measure(loopSse, 12.0 * 4 * 2, seconds)});
    return peaks;
}

}  // namespace plume::bench
