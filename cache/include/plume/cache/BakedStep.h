// SPDX-License-Identifier: MIT
// One step's baked products in memory: what the disk cache loads and stores, the streaming
// cache holds and the renderer uploads. Flat 8^3 blocks (the OpenVDB leaf layout), no OpenVDB
// types: the .vdb form exists only at the disk boundary.
#pragma once
#include <cstddef>
#include <optional>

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
    kernels::KdeBlocks blocks;   ///< density, and the gradient when `hasGradient()`
    kernels::GridFrame frame;
    kernels::BakeMetadata meta;
    bool hasGradient = false;  ///< the gradient was baked (an empty step has no voxels to hold it)
    std::optional<ParticleSet> particles;  ///< the particles themselves, when the scene draws them
    std::optional<TrajectoryArrows> arrows;  ///< clustered pathlines, when the scene draws arrows
    std::optional<kernels::OcclusionGrid> occlusion;  ///< ambient occlusion, when the scene enables it

    /// Bytes held in memory (what a memory budget counts).
    std::size_t bytes() const noexcept {
        return sizeof(*this) + blocks.origins.capacity() * sizeof(blocks.origins[0]) +
               (blocks.density.capacity() + blocks.gradient.capacity()) * sizeof(float) +
               (particles ? particles->bytes() - sizeof(ParticleSet) : 0) +
               (arrows ? arrows->bytes() - sizeof(TrajectoryArrows) : 0) +
               (occlusion ? occlusion->bytes() - sizeof(kernels::OcclusionGrid) : 0);
    }
};

}  // namespace plume::cache
