// SPDX-License-Identifier: MIT
// Ambient occlusion from the baked density (the second paper's AO, without its 256 bytes per
// particle and hours of precomputation): a sparse grid at a coarser voxel than the density,
// each voxel holding the obscurance
//
//     A(p) = 1 - (1/K) sum_k exp(-sigma * integral_0^D rho(p + t d_k) dt)
//
// over K directions d_k spread evenly over the sphere (a Fibonacci lattice), D the ray length.
// With sigma = pi a^2 / kernelIntegral(r) (sphereExtinction), sigma * rho is the extinction
// coefficient n * pi a^2 of spheres of radius a at the number density n that the KDE estimates,
// so exp(-tau) is the chance that a ray of length D misses every sphere of a random cloud of
// that density: A estimates the fraction of directions blocked within D, the quantity that
// tools/bench/bench_ao.cpp measures with rays against the actual spheres. Stored as uint8
// (1/255 steps) in 8^3 blocks; both render modes sample it (spheres at the particle centre,
// the volume per ray sample). No OpenVDB types.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "plume/kernels/Kde.h"

namespace plume::kernels {

struct OcclusionSettings {
    int samples = 16;       ///< K directions (1..1024)
    double distance = 0;    ///< D, world units (> 0)
    double extinction = 0;  ///< sigma, per (raw density x world length); see sphereExtinction
    int coarsen = 2;        ///< AO voxel = coarsen x density voxel (1..8); 2: 1/8 of the voxels
};

/// sigma for spheres of radius `sphereRadius` and a KDE of radius `kernelRadius`:
/// pi a^2 / (64 pi r^3 / 315). 0 when either is not positive.
double sphereExtinction(double kernelRadius, double sphereRadius) noexcept;

/// The occlusion grid: A in [0, 1] as uint8 (value / 255), voxel (i, j, k) centred at
/// frame.origin + (i, j, k) * frame.voxelSize. Voxels in no block, and blocks' voxels where
/// the density is 0, hold 0 (unoccluded).
struct OcclusionGrid {
    static constexpr int kDim = 8;
    static constexpr int kVoxels = kDim * kDim * kDim;

    GridFrame frame;
    std::vector<std::array<std::int32_t, 3>> origins;  ///< sorted (x, then y, then z)
    std::vector<std::uint8_t> values;                  ///< kVoxels per block
    std::size_t computedVoxels = 0;                    ///< voxels whose rays were cast

    std::size_t blockCount() const noexcept { return origins.size(); }
    bool empty() const noexcept { return origins.empty(); }
    std::size_t bytes() const noexcept {
        return sizeof(*this) + origins.capacity() * sizeof(origins[0]) + values.capacity();
    }
    /// A at voxel (i, j, k) in [0, 1]; 0 outside every block. Binary search over the blocks.
    float at(std::int32_t i, std::int32_t j, std::int32_t k) const noexcept;
};

/// Bakes the occlusion grid from `density` (frame `densityFrame`). TBB over blocks. An empty
/// density gives an empty grid. Throws plume::Error on settings out of range.
OcclusionGrid bakeOcclusion(const KdeBlocks& density, const GridFrame& densityFrame,
                            const OcclusionSettings& settings);

/// A at a world point, trilinear between voxel centres (0 outside the grid); a non-finite
/// point gives 0.
float occlusionAt(const OcclusionGrid& grid, const std::array<double, 3>& point) noexcept;

/// A at many points (xyz float triples relative to `origin`, e.g. a ParticleStep's offsets and
/// origin), as uint8 (0 unoccluded .. 255 fully): the sphere renderer's per-particle term,
/// 1 byte per particle. `out` must hold xyz.size() / 3 values. TBB.
void occlusionAtPoints(const OcclusionGrid& grid, const std::array<double, 3>& origin,
                       std::span<const float> xyz, std::span<std::uint8_t> out);

/// The K unit directions used for `samples` (a Fibonacci lattice on the sphere), xyz triples.
std::vector<float> occlusionDirections(int samples);

}  // namespace plume::kernels
