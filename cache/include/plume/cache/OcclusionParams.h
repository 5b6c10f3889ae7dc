// SPDX-License-Identifier: MIT
// The parameters of the ambient-occlusion product: plain values (no dataset, no file formats),
// so that a scene can name them without pulling in the ingest layer.
#pragma once
#include <string>

#include "plume/kernels/Occlusion.h"

namespace plume::cache {

/// What the AO of a step depends on besides the density parameters: all of it enters the key.
struct OcclusionParams {
    int samples = 16;
    double distance = 0;    ///< world units (> 0)
    double extinction = 0;  ///< sigma (kernels::sphereExtinction x strength)
    /// true: from the step's own density (voxel h, coarsened 2x); false: from a density baked
    /// for the AO alone at voxel 2h (coarsen 1). Both give an AO voxel of 2h.
    bool fromStepDensity = true;
    bool operator==(const OcclusionParams&) const = default;

    kernels::OcclusionSettings settings() const noexcept {
        return {samples, distance, extinction, fromStepDensity ? 2 : 1};
    }
    /// 16 hex digits over every field (bit-exact).
    std::string key() const;
};

}  // namespace plume::cache
