// SPDX-License-Identifier: MIT
// What a bake will allocate, bounded before anything is: the refusal of `--voxel r/128` or of
// 2e8 particles at one point with the figure, instead of std::bad_alloc in the middle.
#pragma once
#include <array>
#include <cstddef>
#include <string>

namespace plume::kernels {

/// The smallest voxel size and kernel radius a bake accepts (world units): the backends take
/// float coordinates in world units, which lose their precision below ~1e-38.
inline constexpr double kMinScale = 1e-30;
/// The widest cloud a grid frame holds, in voxels: the backends place particles within
/// +-2^23 voxels of the frame's origin.
inline constexpr double kMaxSpanVoxels = double(1 << 24);

/// An upper bound of one bake's grid.
struct GridEstimate {
    double blocks = 0;       ///< 8^3 blocks a backend may allocate (the binned bake's candidates)
    double bytes = 0;        ///< their values (density, and gradient when asked) and bookkeeping
    double spanVoxels = 0;   ///< the cloud's widest axis, in voxels
    bool fromCount = false;  ///< true: bounded by particles x blocks per kernel ball, not the box
};

/// `particles` inside a box of `span` (world units, may be flat) with kernel radius `radius`
/// and voxel size `voxelSize`: the candidate blocks are at most those within reach of each
/// particle, N (2 ceil(r / 8h) + 1)^3, and at most those of the box widened by that reach,
/// whichever is fewer.
GridEstimate estimateGrid(double particles, const std::array<double, 3>& span, double radius,
                          double voxelSize, bool gradient) noexcept;

/// Bytes of one 8^3 block (values and bookkeeping), with or without the gradient.
double bytesPerBlock(bool gradient) noexcept;

}  // namespace plume::kernels
