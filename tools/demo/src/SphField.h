// SPDX-License-Identifier: MIT
// Private to the dam-break demo: the SPH velocity field on a grid, for advecting tracers.
#pragma once
#include <cstddef>
#include <vector>

#include "SphModel.h"

namespace plume::demo {

/// Per stored frame, the SPH sums m(x) = sum_j V W(x - x_j) v_j and w(x) = sum_j V W(x - x_j)
/// (V = dx^3, mirror images included) on a grid of spacing dx over the tank. Interpolated
/// trilinearly in space and linearly in time, m / w is the Shepard-normalised fluid velocity
/// and w, about 1 in the water and 0 in the air, says how deep in the water a point is.
/// Sampling a grid costs a few loads where summing the particles would cost ~100 kernels.
class SphField {
    struct Node {
        float value[4];  // m then w
    };

  public:
    SphField(const SphParams& params, const SphFrames& frames);

    struct Sample {
        double velocity[3];
        double weight;
    };

    /// The field at one instant, ready for sampling.
    class Snapshot {
      public:
        /// m / w and w at p (clamped into the tank); the velocity is 0 where w is 0.
        Sample sample(const double* p) const;

      private:
        friend class SphField;
        std::vector<Node> mNodes;
        std::size_t mCount[3] = {0, 0, 0};
        double mInvSpacing = 0.0;
    };

    /// Makes the grids of frames [first, last] ready, building a few beyond in parallel when
    /// `last` is missing, and frees those before `first`.
    void prepare(std::size_t first, std::size_t last);

    /// The field at time (1 - s) t_frame + s t_frame+1 into `out`, reusing its storage; frames
    /// `frame` and `frame + 1` must be prepared. Blending once per instant, not once per
    /// tracer, halves the cost of a sample.
    void blend(std::size_t frame, double s, Snapshot& out) const;

  private:
    std::vector<Node> build(std::size_t frame) const;

    const SphParams mParams;
    const SphFrames& mFrames;
    const WendlandKernel mKernel;
    double mSpacing;
    std::size_t mNodes[3];
    std::vector<std::vector<Node>> mGrids;  // by frame; empty when not prepared
};

}  // namespace plume::demo
