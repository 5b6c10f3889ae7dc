// SPDX-License-Identifier: MIT
// The CPU bake: particles binned by the 8^3 block they fall in (KdeBins); each candidate block
// gathers the particles of the blocks around it into its 512 voxels (KdeBlockKernel.inl, one
// build per instruction set, the widest the CPU runs chosen here). Blocks are independent, so
// TBB spreads them over the cores, and each block sums its particles in a fixed order: the
// result does not depend on the thread count or the schedule. (It may differ in the last bits
// between instruction sets: baseline x86-64 has no FMA.)
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "KdeBinnedStats.h"
#include "KdeBins.h"
#include "KdeBlockKernel.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/kernels/GridEstimate.h"
#include "plume/kernels/HugePages.h"
#include "plume/kernels/Kde.h"

namespace plume::kernels {

namespace detail {

namespace {

struct Kernel {
    KdeBlockFn fn;
    KdePlacer placer;
    const char* name;
};

Kernel chooseKernel() {
    __builtin_cpu_init();
    const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                        __builtin_cpu_supports("fma");
    const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    const char* want = std::getenv("PLUME_KDE_ISA");
    if (want && std::strcmp(want, "sse2") == 0)
        return {sse2::bakeBlock, {sse2::boundParticles, sse2::placeParticles}, "sse2"};
    if (want && std::strcmp(want, "avx2") == 0 && avx2)
        return {avx2::bakeBlock, {avx2::boundParticles, avx2::placeParticles}, "avx2"};
    if (avx512)
        return {avx512::bakeBlock, {avx512::boundParticles, avx512::placeParticles}, "avx512"};
    if (avx2) return {avx2::bakeBlock, {avx2::boundParticles, avx2::placeParticles}, "avx2"};
    return {sse2::bakeBlock, {sse2::boundParticles, sse2::placeParticles}, "sse2"};
}

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Scratch {
    std::vector<KdeCell> cells;
    HugeArray<float> lists;  // written before read: no zero fill (it is MBs per thread at r/4)
};

}  // namespace

KdeBlocks bakeBinnedWithStats(std::span<const float> xyz, const KdeSettings& s,
                              std::size_t* skipped, KdeBakeStats* stats) {
    if (!(s.radius > 0) || !(s.voxelSize > 0))
        throw plume::Error("bakeBinned: radius and voxel size must be positive");
    KdeBakeStats local;
    KdeBakeStats& st = stats ? *stats : local;
    st = {};
    const Kernel kernel = chooseKernel();
    st.isa = kernel.name;
    auto t0 = std::chrono::steady_clock::now();
    const double h = s.voxelSize, R = s.radius / h;
    const int reach = int(std::ceil(R / 8.0));
    const KdeBins bins(xyz, h, reach, kernel.placer);
    if (skipped) *skipped = bins.skipped();
    st.binSeconds = since(t0);
    KdeBlocks out;
    const auto& candidates = bins.candidates();
    const std::size_t nb = candidates.size(), V = KdeBlocks::kVoxels;
    st.candidates = nb;
    if (nb == 0) return out;

    t0 = std::chrono::steady_clock::now();
    KdeKernelParams params;
    params.scale = float(1.0 / R);
    params.gradient = s.gradient;
    params.gradScale = -6.0 / (R * h);
    const double threads = double(tbb::this_task_arena::max_concurrency());
    const double gridBytes = double(nb) * bytesPerBlock(s.gradient);
    if (s.maxBytes > 0 && gridBytes > s.maxBytes)
        throw plume::Error("the grid needs " + formatBytes(gridBytes) + " (" + std::to_string(nb) +
                           " blocks of 8^3 voxels), more than the limit of " +
                           formatBytes(s.maxBytes) + ": raise " + s.limitFlag +
                           " or coarsen --voxel");
    std::vector<float> density, gradient;
    resizeHuge(density, nb * V);
    if (s.gradient) resizeHuge(gradient, 3 * nb * V);
    std::vector<KdeBlockStats> blockStats(nb);
    tbb::enumerable_thread_specific<Scratch> scratch;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, nb, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
            Scratch& sc = scratch.local();
            for (std::size_t c = range.begin(); c != range.end(); ++c) {
                const auto& B = candidates[c];
                sc.cells.clear();
                std::size_t total = 0;
                for (int dx = -reach; dx <= reach; ++dx)
                    for (int dy = -reach; dy <= reach; ++dy)
                        for (int dz = -reach; dz <= reach; ++dz) {
                            const auto [first, last] =
                                bins.range(std::int64_t(B[0]) + dx, std::int64_t(B[1]) + dy,
                                           std::int64_t(B[2]) + dz);
                            if (first == last) continue;
                            sc.cells.push_back(
                                {bins.x() + first,
                                 bins.y() + first,
                                 bins.z() + first,
                                 last - first,
                                 {8.0f * float(dx), 8.0f * float(dy), 8.0f * float(dz)}});
                            total += last - first;
                        }
                const std::size_t capacity = (total + 47) / 16 * 16;
                if (capacity > std::size_t(UINT32_MAX) / 18)
                    throw plume::Error("bakeBinned: too many particles near one block");
                // The scratch lists are 18 floats per particle near the block, per thread: many
                // coincident particles need more of it than the whole grid.
                const double scratchBytes =
                    18.0 * double(capacity) * sizeof(float) * 1.25 * threads;
                if (s.maxBytes > 0 && scratchBytes + gridBytes > s.maxBytes)
                    throw plume::Error(
                        std::to_string(total) + " particles lie within the kernel's reach of one " +
                        "block: the bake would need " + formatBytes(scratchBytes + gridBytes) +
                        " of grid and scratch memory, more than the limit of " +
                        formatBytes(s.maxBytes) + ": raise " + s.limitFlag +
                        " (coincident particles need this too)");
                if (sc.lists.size() < 18 * capacity)
                    sc.lists.reset(18 * capacity + 18 * capacity / 4);
                blockStats[c] = kernel.fn(sc.cells.data(), std::uint32_t(sc.cells.size()), params,
                                          sc.lists.data(), std::uint32_t(capacity), &density[c * V],
                                          s.gradient ? &gradient[3 * c * V] : nullptr);
            }
        });
    st.blockSeconds = since(t0);

    // Drop the blocks without a voxel > 0, moving the others down in place.
    t0 = std::chrono::steady_clock::now();
    std::size_t kept = 0;
    for (std::size_t c = 0; c < nb; ++c) {
        const KdeBlockStats& b = blockStats[c];
        st.lanes += b.lanes;
        if (b.active == 0) continue;
        out.origins.push_back({8 * candidates[c][0], 8 * candidates[c][1], 8 * candidates[c][2]});
        if (kept != c) {
            std::copy_n(density.begin() + std::ptrdiff_t(c * V), V,
                        density.begin() + std::ptrdiff_t(kept * V));
            if (s.gradient)
                std::copy_n(gradient.begin() + std::ptrdiff_t(3 * c * V), 3 * V,
                            gradient.begin() + std::ptrdiff_t(3 * kept * V));
        }
        ++kept;
        out.activeVoxels += b.active;
        out.maxDensity = std::max(out.maxDensity, b.maxDensity);
    }
    density.resize(kept * V);
    gradient.resize(s.gradient ? 3 * kept * V : 0);
    out.density = std::move(density);
    out.gradient = std::move(gradient);
    st.assembleSeconds = since(t0);
    return out;
}

}  // namespace detail

KdeBlocks bakeBinned(std::span<const float> xyz, const KdeSettings& settings,
                     std::size_t* skipped) {
    return detail::bakeBinnedWithStats(xyz, settings, skipped, nullptr);
}

}  // namespace plume::kernels
