// SPDX-License-Identifier: MIT
// One step's baked products in memory: what the disk cache loads and stores, the streaming
// cache holds and the renderer uploads. The density as flat 8^3 blocks (the OpenVDB leaf
// layout; .vdb on disk) or in its compact playback form (bricks: BrickVolume.h); no OpenVDB
// types: the .vdb form exists only at the disk boundary.
#pragma once
#include <cstddef>
#include <optional>

#include "plume/cache/BrickVolume.h"
#include "plume/cache/ParticleSet.h"
#include "plume/cache/TrajectoryArrows.h"
#include "plume/kernels/Kde.h"
#include "plume/kernels/Occlusion.h"

namespace plume::cache {

/// The parameters the density and gradient depend on; nothing else enters their cache key.
struct DensityParams {
    double radius = 0;
    double voxelSize = 0;
    std::array<double, 3> frameOrigin{0, 0, 0};
    bool operator==(const DensityParams&) const = default;
};

struct BakedStep {
    kernels::KdeBlocks blocks;  ///< density, and the gradient when `hasGradient()` (the vdb form)
    std::optional<BrickVolume> bricks;  ///< the density in its compact playback form, instead
    kernels::GridFrame frame;
    kernels::BakeMetadata meta;
    bool hasGradient = false;  ///< the gradient was baked (an empty step has no voxels to hold it)
    std::optional<ParticleSet> particles;  ///< the particles themselves, when the scene draws them
    std::optional<TrajectoryArrows> arrows;  ///< clustered pathlines, when the scene draws arrows
    std::optional<kernels::OcclusionGrid>
        occlusion;  ///< ambient occlusion, when the scene enables it

    /// Whether it holds any density (either form).
    bool hasVolume() const noexcept {
        return blocks.blockCount() > 0 || (bricks && !bricks->empty());
    }
    /// Active voxels of the density (either form).
    std::uint64_t activeVoxels() const noexcept {
        return bricks ? bricks->activeVoxels : blocks.activeVoxels;
    }

    /// Bytes held in memory (what a memory budget counts).
    std::size_t bytes() const noexcept {
        return sizeof(*this) + (bricks ? bricks->bytes() - sizeof(BrickVolume) : 0) +
               blocks.origins.capacity() * sizeof(blocks.origins[0]) +
               (blocks.density.capacity() + blocks.gradient.capacity()) * sizeof(float) +
               (particles ? particles->bytes() - sizeof(ParticleSet) : 0) +
               (arrows ? arrows->bytes() - sizeof(TrajectoryArrows) : 0) +
               (occlusion ? occlusion->bytes() - sizeof(kernels::OcclusionGrid) : 0);
    }
};

}  // namespace plume::cache
