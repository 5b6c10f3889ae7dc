// SPDX-License-Identifier: MIT
// The transfer function (colour map + eq. 3) in the two forms the raycasters need beyond a
// per-sample lookup (issue 20):
// - the pre-integration table (Engel, Kraus, Ertl 2001): for a ray segment of `step` voxels
//   whose normalised density runs linearly from rho_f (front sample) to rho_b (back sample), the
//   premultiplied colour and the opacity the continuous emission-absorption integral gives,
//   with the per-voxel opacity of eq. 3 as extinction tau(rho) = -ln(1 - alpha(rho));
// - per-brick transparency: which bricks' density range maps to (almost) no opacity, so the
//   march may jump over them like over empty blocks.
// Shared by the GPU raycaster (uploaded as textures) and the CPU reference (sampled directly).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "plume/render/ColourMap.h"
#include "plume/render/Emphasis.h"

namespace plume::cache {
struct BrickVolume;
}  // namespace plume::cache

namespace plume::render {

using cache::BrickVolume;
struct BrickPartRanges;

struct PreintegrationTable {
    int n = 0;                ///< entries per axis; entry k is rho = k / (n - 1)
    double step = 1;          ///< segment length in voxels
    std::vector<float> rgba;  ///< premultiplied r, g, b, alpha; index 4 * (back * n + front)

    /// Bilinear lookup at (front, back) in [0, 1], as GL_LINEAR filters the texture.
    std::array<double, 4> at(double front, double back) const noexcept;
};

/// Builds the table at `n` entries per axis (n >= 2). Each segment is integrated exactly for a
/// piecewise-linear extinction and colour between the n density nodes (the trapezoid rule per
/// node interval, composited front to back): O(n^3 / 3) exponentials, ~40 ms at n = 256.
PreintegrationTable buildPreintegrationTable(const ColourMap& map, const EmphasisRange& e,
                                             double step, int n = 256);

/// The same segment integral by brute force in double precision (`substeps` point samples of
/// eq. 3 and the colour map, each composited with its opacity corrected to its length): the
/// tests' independent check of the table.
std::array<double, 4> integrateSegment(const ColourMap& map, const EmphasisRange& e, double step,
                                       double front, double back, int substeps);

/// Pre-integrated silhouettes: the first s in [0, 1] along a segment (front to back) where the
/// density, linear from rhoFront to rhoBack, lies inside the range of emphasis and n . v, linear
/// from dotFront to dotBack, has magnitude below `threshold` (open sets); -1 when nowhere.
double silhouetteStart(double rhoFront, double rhoBack, double dotFront, double dotBack,
                       const EmphasisRange& e, double threshold) noexcept;
/// Whether the linear model comes near that condition (the curvature between two samples can
/// hide a grazing edge): the raycasters then test the segment in Scene::silhouetteRefine parts
/// with real samples.
bool silhouetteCandidate(double rhoFront, double rhoBack, double dotFront, double dotBack,
                         const EmphasisRange& e, double threshold) noexcept;
// shaders/volume.frag has the same functions.

/// The opacity a ray gathers at most through one 8^3 block whose normalised density stays in
/// [lo, hi]: eq. 3's maximum over the range (checked at 1/1024 of the range and both ends) over
/// the block's longest chord, 8 sqrt(3) voxels.
double blockOpacityBound(double lo, double hi, const EmphasisRange& e);

/// Per brick slot (BrickVolume::page value - 1): 1 where all eight of the brick's 4^3 parts are
/// transparent (transparentParts), else 0. Empty without bricks.
std::vector<std::uint8_t> transparentBricks(const BrickVolume& v, const EmphasisRange& e,
                                            double invReference, double threshold);

/// Per brick slot, the mask of its transparent 4^3 parts (bit px | py << 1 | pz << 2,
/// BrickParts.h): a part is transparent where its raw density range, times `invReference`,
/// bounds the opacity a ray gathers through a whole block (8 sqrt(3) voxels: the same per-voxel
/// test as a brick's, so a part is held to the brick's accuracy) below `threshold`; a threshold
/// of 0 marks only parts that are exactly transparent.
std::vector<std::uint8_t> transparentParts(const BrickPartRanges& r, const EmphasisRange& e,
                                           double invReference, double threshold);

}  // namespace plume::render
