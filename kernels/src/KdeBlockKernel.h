// SPDX-License-Identifier: MIT
// The per-block kernel of the CPU bake, compiled once per instruction set (KdeBlockKernel.inl
// included by KdeBlockKernel{Avx512,Avx2,Sse2}.cpp) and chosen at run time. Only plain types
// cross this face: a TU built with -mavx512f must not instantiate inline or template code
// (std::vector, ...) that the linker could pick for a baseline caller.
#pragma once
#include <cstddef>
#include <cstdint>

namespace plume::kernels::detail {

/// The particles of one block near the baked one: local coordinates (voxels, from that block's
/// corner) and the offset from that corner to the baked block's corner.
struct KdeCell {
    const float* x;
    const float* y;
    const float* z;
    std::uint32_t count;
    float offset[3];
};

struct KdeKernelParams {
    float scale = 1;        ///< 1 / R, R the radius in voxels: scaled, the kernel is (1 - |e|^2)^3
    bool gradient = false;  ///< also eq. 2
    double gradScale = 0;   ///< -6 / (R h): turns the sum of q^2 e (scaled e) into eq. 2
};

struct KdeBlockStats {
    std::uint32_t active = 0;  ///< voxels with density > 0
    double maxDensity = 0;
    std::uint64_t lanes = 0;  ///< particle-voxel pairs evaluated (SIMD lanes, in reach or not)
};

/// Bakes one 8^3 block from the particles of `cells`: 512 densities in leaf order (x * 64 +
/// y * 8 + z) into `density` and, with params.gradient, 3 * 512 gradient components into
/// `gradient`. `scratch` holds 18 * capacity floats, capacity >= 32 + the cells' particle count,
/// a multiple of 16.
using KdeBlockFn = KdeBlockStats (*)(const KdeCell* cells, std::uint32_t cellCount,
                                     const KdeKernelParams& params, float* scratch,
                                     std::uint32_t capacity, float* density, float* gradient);

/// Where particles fall: block b = floor(p / (8 h)) per axis, computed in double from the
/// float input. A particle beyond +-(2^20 - 2) blocks on an axis, or not finite, is not placed.
struct KdeBounds {
    std::int32_t lo[3], hi[3];  ///< bounding box of the placed particles' blocks
    std::uint64_t skipped;      ///< particles not placed
};

/// The bounds of particles [0, n) of `xyz` (triples), for 1 / h = `invH`.
using KdeBoundFn = KdeBounds (*)(const float* xyz, std::size_t n, double invH);

/// For particles [0, n): index[i] = ((bx - lo0) * dims1 + by - lo1) * dims2 + bz - lo2, or ~0 when
/// not placed (KdeBins' dense grid; lo = -2^20, dims = 2^21 gives its packed sparse key); with
/// lx, ly, lz not null, also the position in the block in voxels (in [0, 8)).
using KdePlaceFn = void (*)(const float* xyz, std::size_t n, double invH, const std::int64_t* lo,
                            const std::int64_t* dims, std::uint64_t* index, float* lx, float* ly,
                            float* lz);

#define PLUME_KDE_DECLARE(isa)                                                             \
    namespace isa {                                                                        \
    KdeBlockStats bakeBlock(const KdeCell*, std::uint32_t, const KdeKernelParams&, float*, \
                            std::uint32_t, float*, float*);                                \
    KdeBounds boundParticles(const float*, std::size_t, double);                           \
    void placeParticles(const float*, std::size_t, double, const std::int64_t*,            \
                        const std::int64_t*, std::uint64_t*, float*, float*, float*);      \
    }
PLUME_KDE_DECLARE(avx512)
PLUME_KDE_DECLARE(avx2)
PLUME_KDE_DECLARE(sse2)
#undef PLUME_KDE_DECLARE

}  // namespace plume::kernels::detail
