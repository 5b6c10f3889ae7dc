// SPDX-License-Identifier: MIT
// From a dataset to what the bake needs: the kernel radius by the paper's rule (fixed for the
// whole sequence), the voxel size, the grid frame, and one step's particles in that frame.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/Extent.h"
#include "plume/ingest/ParticleStep.h"
#include "plume/kernels/GridEstimate.h"
#include "plume/kernels/Kde.h"

namespace plume::ingest {

/// The seeding region the user names instead of (or over) the file's record.
struct SeedRegion {
    enum class Shape { Volume, Box, Sphere } shape = Shape::Volume;
    double volume = 0;  ///< the region's volume (for Box and Sphere computed from them)
    std::string text;   ///< as the user wrote it, for messages and metadata

    /// "0.25" (a volume), "box:x0,y0,z0,x1,y1,z1" or "sphere:cx,cy,cz,r". Throws plume::Error.
    static SeedRegion parse(const std::string& text);
};

struct BakePlanOptions {
    double k = 12.0;                       ///< r = k * r0
    std::optional<double> voxelSize;       ///< world units; default radius / voxelsPerRadius
    double voxelsPerRadius = 4.0;          ///< the default voxel rule: h = r / 4
    std::optional<SeedRegion> seedRegion;  ///< overrides the file's recorded seeding volume
    std::optional<double> radius;          ///< overrides the rule entirely
    /// Refuse a plan whose first step's grid may exceed this many bytes (and, through the
    /// plan, any step's bake: KdeSettings::maxBytes); 0: no limit.
    double maxGridBytes = 0;
    std::string limitFlag = "--max-grid";  ///< the flag that raises the limit, for messages
    /// Keep a first-step grid beyond `maxGridBytes` in BakePlan::gridProblem instead of
    /// refusing the plan: a sequence already in the disk cache plays without a bake, and the
    /// first bake refuses (StepBaker) unless it is bounded by streaming (TiledBake.h).
    bool deferGridCheck = false;
};

/// Fixed for a whole sequence, so radius, cache keys and colours stay stable.
struct BakePlan {
    double k = 12.0;
    double radius = 0;           ///< world units
    double voxelSize = 0;        ///< world units
    double seedVolume = 0;       ///< V of the rule
    std::string seedVolumeFrom;  ///< "file", "user (...)", "first step's extent", "radius given"
    std::size_t seedCount = 0;   ///< N of the rule (the first non-empty step's particle count)
    /// World position of voxel (0, 0, 0)'s centre: the first step's centre snapped to the
    /// voxel lattice, so step coordinates stay small and exact in float.
    std::array<double, 3> frameOrigin{0, 0, 0};
    /// The first readable step's robust extent (Extent.h): the radius rule's V when no
    /// seeding volume is known, and the frame origin's centre.
    Extent extent;
    /// The first step's grid, bounded before the bake (density only; the gradient is 4x).
    kernels::GridEstimate estimate;
    double maxGridBytes = 0;  ///< the limit every bake of this plan checks (0: none)
    std::string limitFlag;    ///< the flag that raises it
    /// Why the first step's grid exceeds the limit (the refusal planBake makes without
    /// deferGridCheck); empty when it fits.
    std::string gridProblem;
    std::vector<std::string> warnings;

    /// kernels::KdeSettings for this plan: r, h, the gradient and the memory limit.
    kernels::KdeSettings settings(bool gradient) const;
};

/// Derives the plan from the dataset's first step and the options. Throws plume::Error when no
/// radius can be derived (no particles, a flat first step without --seed-volume, bad values),
/// for degenerate scales (zero, denormal or non-finite volumes, radii and voxels; a cloud wider
/// than a grid holds) naming the value and the flag, and when the first step's grid may exceed
/// `maxGridBytes`.
BakePlan planBake(const Dataset& dataset, const BakePlanOptions& options = {});

/// The step's positions relative to the plan's frame origin, in world units (float xyz
/// triples): the input of every KDE backend (they take voxel size and radius in the same units).
void bakeInput(const ParticleStep& step, const BakePlan& plan, std::vector<float>& xyz);
/// The same for one chunk of a streamed step (Dataset::streamStep): offsets from `origin`.
void bakeInput(const glm::dvec3& origin, std::span<const float> offsets, const BakePlan& plan,
               std::vector<float>& xyz);

}  // namespace plume::ingest
