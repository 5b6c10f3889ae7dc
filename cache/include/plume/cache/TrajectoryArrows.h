// SPDX-License-Identifier: MIT
// One step's trajectory arrows (first paper, sections 2.5 and 4.4): the reference pathline of
// each kept cluster, in the bake plan's frame, and what the clustering counted. A cached
// product like the density: computed only when a scene turns arrows on (cache/Arrows.h).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace plume::cache {

/// What the arrows of a step depend on besides the source, the step and the frame: their key.
struct ArrowParams {
    std::size_t window = 3;  ///< steps ending at the current one (>= 2)
    double minLength = 0;    ///< arc length over the window below which a pathline is dropped
    double threshold = 0;    ///< squared length: similarity < threshold joins a cluster
    std::size_t minClusterSize = 1;  ///< smaller clusters are dropped
    bool operator==(const ArrowParams&) const = default;
};

struct TrajectoryArrows {
    ArrowParams params;
    std::size_t window = 0;  ///< positions per arrow: min(params.window, step + 1)
    /// Arrow a, position s (oldest first, the last is the current step) at
    /// xyz[3 * (a * window + s)], relative to the frame origin (world units).
    std::vector<float> xyz;
    std::vector<std::uint32_t> members;  ///< per arrow: pathlines in its cluster
    std::size_t pathlines = 0;           ///< matched over the whole window
    std::size_t missing =
        0;  ///< current particles absent (or ids repeated) in a step of the window
    std::size_t tooShort = 0;         ///< dropped by the length filter
    std::size_t clusters = 0;         ///< formed
    std::size_t droppedClusters = 0;  ///< below the minimum size
    std::size_t inDroppedClusters = 0;

    std::size_t count() const noexcept { return members.size(); }
    std::size_t bytes() const noexcept {
        return sizeof(*this) + xyz.capacity() * sizeof(float) +
               members.capacity() * sizeof(std::uint32_t);
    }
};

}  // namespace plume::cache
