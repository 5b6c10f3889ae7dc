// SPDX-License-Identifier: MIT
// A baked step in the GPU's sparse form: 8^3 blocks as bricks of 9^3 texels (one apron layer
// on the high side copied from the neighbours, so hardware trilinear filtering never reads
// across bricks) in a 3D atlas, and a page table over the active blocks' bounding box
// (0 = empty block, else brick slot + 1) that also drives empty-space skipping. The CPU
// reference raycaster samples exactly these arrays.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "plume/cache/BakedStep.h"

namespace plume::render {

struct BrickVolume {
    static constexpr int kBrick = 9;  // 8 voxels + 1 apron

    std::array<double, 3> origin{0, 0, 0};  ///< world position of voxel (0, 0, 0)
    double voxelSize = 1;
    std::array<int, 3> blockLo{0, 0, 0};   ///< block coordinates of page (0, 0, 0)
    std::array<int, 3> pageDim{0, 0, 0};   ///< blocks per axis
    std::vector<std::uint32_t> page;       ///< x fastest: (z * dy + y) * dx + x
    std::array<int, 3> slots{0, 0, 0};     ///< bricks per atlas axis
    std::vector<float> density;            ///< atlas texels, x fastest, raw density
    std::vector<float> gradient;           ///< 3 per texel, or empty
    /// Per brick slot: the raw density range of its 9^3 texels (apron included), which bounds
    /// every trilinear sample inside the block: transfer-function-aware skipping reads these.
    std::vector<float> brickMin, brickMax;
    std::size_t bricks = 0;

    std::array<int, 3> atlasSize() const noexcept {
        return {slots[0] * kBrick, slots[1] * kBrick, slots[2] * kBrick};
    }
    bool empty() const noexcept { return bricks == 0; }
    /// Density at voxel (i, j, k) (0 outside every block), for the CPU reference.
    float voxel(int i, int j, int k, int component = 0) const noexcept;
    /// Trilinear sample at a point in voxel units (as the GPU filters the atlas).
    double sample(const double u[3], int component = 0) const noexcept;
    /// The brick slot + 1 of the block holding voxel-space point u, 0 when empty.
    std::uint32_t pageAt(const double u[3]) const noexcept;
};

/// Builds the bricks of `step` (density, and gradient when it has one). Throws plume::Error when
/// the active region's page table would exceed 2^26 blocks or the atlas a 2048^3 texture.
BrickVolume buildBrickVolume(const cache::BakedStep& step);

}  // namespace plume::render
