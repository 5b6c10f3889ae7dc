// SPDX-License-Identifier: MIT
// Kernel density estimation of the first paper (eq. 1 and 2): the numbers every backend and
// every test agrees on. Arrays in, arrays out; no file formats, no OpenVDB types.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace plume::kernels {

/// The paper's radius rule: r = k * r0, r0 the radius of a sphere of volume V / N.
/// Returns 0 when V <= 0 or N == 0 (nothing to estimate).
double kernelRadius(double seedVolume, std::size_t count, double k = 12.0) noexcept;

/// Integral of one kernel (1 - d^2/r^2)^3 over space: 64 pi r^3 / 315.
double kernelIntegral(double radius) noexcept;

/// Eq. 1 and 2 in float64 at arbitrary points, by brute force over all particles (O(N M)):
/// the reference for small inputs. `particles` and `points` hold xyz triples; `density`
/// gets one value per point, `gradient` three (or is empty: no gradient).
void densityAtPoints(std::span<const double> particles, double radius,
                     std::span<const double> points, std::span<double> density,
                     std::span<double> gradient = {});

/// What a grid bake computes.
struct KdeSettings {
    double radius = 0;      ///< r of eq. 1
    double voxelSize = 0;   ///< h: voxel (i, j, k) has its centre at (i, j, k) * h
    bool gradient = false;  ///< also eq. 2
    /// Refuse (plume::Error with the figure) a bake whose grid or scratch memory may exceed
    /// this many bytes, before allocating it; 0: no limit.
    double maxBytes = 0;
    std::string limitFlag = "--max-grid";  ///< the flag that raises maxBytes, for the message
};

/// A sparse grid as 8^3 blocks (OpenVDB leaf layout: offset = x * 64 + y * 8 + z), only the
/// blocks holding a voxel with density > 0. Density is raw (not normalised).
struct KdeBlocks {
    static constexpr int kDim = 8;
    static constexpr int kVoxels = kDim * kDim * kDim;

    std::vector<std::array<std::int32_t, 3>> origins;  ///< voxel index of each block's corner
    std::vector<float> density;                        ///< kVoxels per block
    std::vector<float> gradient;                       ///< 3 * kVoxels per block, or empty
    double maxDensity = 0;
    std::size_t activeVoxels = 0;  ///< voxels with density > 0

    std::size_t blockCount() const noexcept { return origins.size(); }
    /// Density at voxel (i, j, k), 0 when the voxel is in no block.
    float densityAt(std::int32_t i, std::int32_t j, std::int32_t k) const noexcept;
    /// Sorts the blocks by origin so that two bakes compare block by block.
    void sortBlocks();
};

/// Where voxel (0, 0, 0)'s centre lies in world space, and the voxel size: voxel (i, j, k) has
/// its centre at origin + (i, j, k) * voxelSize, as in KdeSettings.
struct GridFrame {
    std::array<double, 3> origin{0, 0, 0};
    double voxelSize = 0;
};

/// What a baked step records about itself (grid metadata, names prefixed `plume_`).
struct BakeMetadata {
    std::int64_t step = 0;
    double time = 0;
    double radius = 0;
    double k = 0;
    double voxelSize = 0;
    double maxDensity = 0;
    std::uint64_t particles = 0;
    std::string version;  ///< plume version that baked it
    std::string source;   ///< the source identity key it was baked from
};

/// Float64 scatter of every particle over its ball of voxels: the reference grid bake.
/// `particles` are xyz triples in the grid's frame. Slow; for tests and the accuracy study.
KdeBlocks bakeReference(std::span<const double> particles, const KdeSettings& settings);

/// The CPU (TBB) bake: particles binned by 8^3 block, each block gathering from the blocks
/// within reach with SIMD (AVX-512, AVX2 or SSE2, the widest the CPU runs; the environment
/// variable PLUME_KDE_ISA=sse2|avx2|avx512 forces one), float partial sums of at most 128 terms
/// added into double. `xyz` are float triples in the grid's frame (a step's offsets).
/// Particles farther than 2^23 voxels from the frame's origin cannot be placed in any grid:
/// they are skipped and counted in `*skipped`. Deterministic: independent of the thread count
/// and the schedule (instruction sets may differ in the last bits).
KdeBlocks bakeBinned(std::span<const float> xyz, const KdeSettings& settings,
                     std::size_t* skipped = nullptr);

}  // namespace plume::kernels
