// SPDX-License-Identifier: MIT
// One block of the CPU bake, as a gather. The block's 512 voxels are 32 tiles of 2 x 2 x 4;
// each tile gets its own list of particles, those within r of its box (the block's list, within
// r of the block, is filtered per 4^3 sub-block, which is split among its four tiles), and sums
// them with SIMD across particles, one z row of voxels at a time, in registers. A 2x2x4 box keeps
// ~66 % of the pairs it evaluates in reach at r = 8 voxels, ~46 % at 4. Coordinates are scaled
// by 1 / R (R = r / h), so q = 1 - |e|^2.
//
// Included once per instruction set with PLUME_KDE_ISA naming the namespace; uses nothing
// from the standard library that could be instantiated here (see KdeBlockKernel.h).
#ifndef PLUME_KDE_ISA
#error "define PLUME_KDE_ISA (the namespace of this instruction set's kernel)"
#endif

#include <cstdint>

#include "KdeAccumulate.inl"
#include "KdeBlockKernel.h"
#include "KdeSimd.inl"

namespace plume::kernels::detail::PLUME_KDE_ISA {

namespace {

// Block of one coordinate: floor by hand after the range test (branch-free, so the loops below
// vectorise with -fno-trapping-math), in double as the voxel index is.
constexpr std::int32_t kBlockBias = 1 << 20;
constexpr double kBlockLimit = double(kBlockBias - 2);

inline std::int32_t blockOf(float p, double invH, int& ok) {
    const double v = double(p) * invH * 0.125;
    const bool in = __builtin_fabs(v) < kBlockLimit + 1;  // false for NaN
    const double w = in ? v : 0.0;
    std::int32_t f = std::int32_t(w);
    f -= double(f) > w;
    ok &= int(in) & int(f > 2 - kBlockBias) & int(f < kBlockBias - 2);
    return f;
}

}  // namespace

KdeBounds boundParticles(const float* __restrict xyz, std::size_t n, double invH) {
    std::int32_t lo0 = kBlockBias, lo1 = kBlockBias, lo2 = kBlockBias, hi0 = -kBlockBias, hi1 = -kBlockBias,
                 hi2 = -kBlockBias;
    std::uint64_t skipped = 0;
    for (std::size_t i = 0; i < n; ++i) {
        int ok = 1;
        const std::int32_t f0 = blockOf(xyz[3 * i], invH, ok), f1 = blockOf(xyz[3 * i + 1], invH, ok),
                           f2 = blockOf(xyz[3 * i + 2], invH, ok);
        skipped += std::uint64_t(1 - ok);
        // Selects by mask: GCC 12 does not vectorise this loop with ?: here.
        const std::int32_t m = -ok, lo = kBlockBias & ~m, hi = -kBlockBias & ~m;
        const std::int32_t l0 = (f0 & m) | lo, l1 = (f1 & m) | lo, l2 = (f2 & m) | lo;
        const std::int32_t h0 = (f0 & m) | hi, h1 = (f1 & m) | hi, h2 = (f2 & m) | hi;
        lo0 = l0 < lo0 ? l0 : lo0, hi0 = h0 > hi0 ? h0 : hi0;
        lo1 = l1 < lo1 ? l1 : lo1, hi1 = h1 > hi1 ? h1 : hi1;
        lo2 = l2 < lo2 ? l2 : lo2, hi2 = h2 > hi2 ? h2 : hi2;
    }
    return {{lo0, lo1, lo2}, {hi0, hi1, hi2}, skipped};
}

void placeParticles(const float* __restrict xyz, std::size_t n, double invH, const std::int64_t* lo,
                    const std::int64_t* dims, std::uint64_t* __restrict index, float* __restrict lx,
                    float* __restrict ly, float* __restrict lz) {
    const std::int64_t lo0 = lo[0], lo1 = lo[1], lo2 = lo[2], d1 = dims[1], d2 = dims[2];
    for (std::size_t i = 0; i < n; ++i) {
        int ok = 1;
        const std::int32_t f0 = blockOf(xyz[3 * i], invH, ok), f1 = blockOf(xyz[3 * i + 1], invH, ok),
                           f2 = blockOf(xyz[3 * i + 2], invH, ok);
        const std::uint64_t c = std::uint64_t(((f0 - lo0) * d1 + (f1 - lo1)) * d2 + (f2 - lo2));
        index[i] = c | (std::uint64_t(0) - std::uint64_t(1 - ok));  // ~0 when not placed
    }
    if (lx)
        for (std::size_t i = 0; i < n; ++i) {
            int ok = 1;
            const std::int32_t f0 = blockOf(xyz[3 * i], invH, ok), f1 = blockOf(xyz[3 * i + 1], invH, ok),
                               f2 = blockOf(xyz[3 * i + 2], invH, ok);
            lx[i] = float(double(xyz[3 * i]) * invH - 8.0 * double(f0));
            ly[i] = float(double(xyz[3 * i + 1]) * invH - 8.0 * double(f1));
            lz[i] = float(double(xyz[3 * i + 2]) * invH - 8.0 * double(f2));
        }
}

KdeBlockStats bakeBlock(const KdeCell* cells, std::uint32_t cellCount, const KdeKernelParams& params, float* scratch,
                        std::uint32_t capacity, float* density, float* gradient) {
    const float s = params.scale;
    List block{scratch, scratch + capacity, scratch + 2 * std::size_t(capacity), 0};
    List sub{scratch + 3 * std::size_t(capacity), scratch + 4 * std::size_t(capacity), scratch + 5 * std::size_t(capacity), 0};
    float* const tileBase = scratch + 6 * std::size_t(capacity);
    {
        const float lo[3] = {0, 0, 0}, hi[3] = {7 * s, 7 * s, 7 * s};
        for (std::uint32_t c = 0; c < cellCount; ++c)
            filter<true>(cells[c].x, cells[c].y, cells[c].z, cells[c].count, cells[c].offset, s, lo, hi, block);
    }
    KdeBlockStats stats;
    for (int b = 0; b < 8; ++b) {
        const int sx = (b >> 2) * 4, sy = ((b >> 1) & 1) * 4, sz = (b & 1) * 4;
        sub.n = 0;
        const float slo[3] = {float(sx) * s, float(sy) * s, float(sz) * s};
        const float shi[3] = {float(sx + 3) * s, float(sy + 3) * s, float(sz + 3) * s};
        filter<false>(block.x, block.y, block.z, block.n, nullptr, 1, slo, shi, sub);
        // The sub-block's four 2 x 2 x 4 tiles: x0 in {sx, sx + 2}, y0 in {sy, sy + 2}.
        const ListSet tiles{tileBase, (sub.n + 47) / 16 * 16};
        std::uint32_t tileCount[4] = {0, 0, 0, 0};
        if (sub.n) {
            const float xr[2][2] = {{float(sx) * s, float(sx + 1) * s}, {float(sx + 2) * s, float(sx + 3) * s}};
            const float yr[2][2] = {{float(sy) * s, float(sy + 1) * s}, {float(sy + 2) * s, float(sy + 3) * s}};
            const float zr[1][2] = {{float(sz) * s, float(sz + 3) * s}};
            split<2, 2, 1>(sub, xr, yr, zr, tiles, tileCount);
        }
        for (int t = 0; t < 4; ++t) {
            const int x0 = sx + 2 * (t >> 1), y0 = sy + 2 * (t & 1), z0 = sz;
            List tile = tiles[t];
            tile.n = tileCount[t];
            TileSums sums = {};
            if (tile.n) {
                // Pad to whole vectors with points far outside (their terms are exactly 0), and one
                // vector more for the accumulation's look-ahead.
                const std::uint32_t padded = (tile.n + 15) / 16 * 16;
                for (std::uint32_t j = tile.n; j < padded + 16; ++j) tile.x[j] = tile.y[j] = tile.z[j] = kFar;
                tile.n = padded;
                if (params.gradient)
                    accumulate<true>(tile, x0, y0, z0, s, sums);
                else
                    accumulate<false>(tile, x0, y0, z0, s, sums);
                stats.lanes += std::uint64_t(kLanes) * tile.n;
            }
            for (int l = 0; l < kLanes; ++l) {
                const int v = ((x0 + (l >> 3)) << 6) | ((y0 + ((l >> 2) & 1)) << 3) | (z0 + (l & 3));
                const double rho = sums.rho[l];
                density[v] = float(rho);
                if (rho > 0) {
                    ++stats.active;
                    if (rho > stats.maxDensity) stats.maxDensity = rho;
                }
                if (params.gradient)
                    for (int c = 0; c < 3; ++c) gradient[3 * v + c] = float(params.gradScale * sums.g[c][l]);
            }
        }
    }
    return stats;
}

}  // namespace plume::kernels::detail::PLUME_KDE_ISA
