// SPDX-License-Identifier: MIT
// What a scene or a command asks of every step: a comparable set of products. The baker
// (StepBaker) computes exactly these and nothing else; two requests that compare equal need the
// same cache, so the viewer reopens its streaming cache only when the set changes. Plain values:
// no dataset, no file formats.
//
//   product     in memory                on disk (BinaryEntry envelope)    computed from
//   density     BakedStep::blocks        stepNNNNNN.density.vdb            the step's positions
//    (bricks)   BakedStep::bricks        stepNNNNNN.bricks-u16.bin         the same, compact form
//   gradient    BakedStep::blocks        stepNNNNNN.gradient.vdb           with the density (eq. 2)
//   particles   BakedStep::particles     - (the HDF5 file is their cache)  the step's rows
//   occlusion   BakedStep::occlusion     stepNNNNNN.ao-KEY.bin             the density (or its own)
//   arrows      BakedStep::arrows        stepNNNNNN.arrows-KEY.bin         a window of steps
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BrickVolume.h"
#include "plume/cache/OcclusionParams.h"
#include "plume/cache/ParticleSet.h"
#include "plume/cache/TrajectoryArrows.h"

namespace plume::cache {

enum class ProductKind { Density, Gradient, Particles, Occlusion, Arrows };
/// "density", "gradient", "particles", "ambient occlusion", "arrows".
const char* productKindName(ProductKind kind) noexcept;

struct ProductRequest {
    bool density = true;    ///< eq. 1 on the bake plan's grid
    bool gradient = false;  ///< eq. 2, baked with the density (needs `density`, vdb form only)
    /// The density's form: the OpenVDB grids (nothing: blocks in memory, .vdb on disk, the
    /// exchange form) or the compact playback bricks in these texels (no gradient: the renderer
    /// shades them from central differences). The commands default to U16 (BakeFlags).
    std::optional<TexelFormat> bricks;
    std::optional<ParticleRequest> particles;  ///< positions, ids and these attributes
    /// Ambient occlusion; from the step's density when `density`, else from one of its own
    /// (StepBaker sets `fromStepDensity` to match).
    std::optional<OcclusionParams> occlusion;
    std::optional<ArrowParams> arrows;  ///< trajectory arrows over a window of steps

    bool operator==(const ProductRequest&) const = default;

    /// The products asked for, in the order the baker computes them.
    std::vector<ProductKind> kinds() const;
    bool has(ProductKind kind) const;
    /// "density + gradient + particles (colour speed)", or "nothing".
    std::string describe() const;
    /// Why this request cannot be served (a gradient without a density), or nothing.
    std::optional<std::string> problem() const;
};

}  // namespace plume::cache
