// SPDX-License-Identifier: MIT
// What a CPU bake did, for benchmarks and tests (private to kernels/ and its tests).
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include "plume/kernels/Kde.h"

namespace plume::kernels::detail {

/// What one bakeBinned call did, for benchmarks: the kernel chosen, pairs evaluated, phase times.
struct KdeBakeStats {
    const char* isa = "";
    std::uint64_t lanes = 0;     ///< particle-voxel pairs evaluated (SIMD lanes)
    std::size_t candidates = 0;  ///< blocks visited (those within reach of a particle)
    double binSeconds = 0;       ///< binning and candidate blocks
    double blockSeconds = 0;     ///< the per-block kernel over all candidates
    double assembleSeconds = 0;  ///< dropping empty blocks, the output arrays
};

/// bakeBinned, also filling `stats`. The environment variable PLUME_KDE_ISA (sse2, avx2,
/// avx512) forces a kernel for tests; by default the widest the CPU runs.
KdeBlocks bakeBinnedWithStats(std::span<const float> xyz, const KdeSettings& settings,
                              std::size_t* skipped, KdeBakeStats* stats);

}  // namespace plume::kernels::detail
