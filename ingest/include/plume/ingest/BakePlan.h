// SPDX-License-Identifier: MIT
// From a dataset to what the bake needs: the kernel radius by the paper's rule (fixed for the
// whole sequence), the voxel size, the grid frame, and one step's particles in that frame.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/ParticleStep.h"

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
    double k = 12.0;                      ///< r = k * r0
    std::optional<double> voxelSize;      ///< world units; default radius / voxelsPerRadius
    double voxelsPerRadius = 4.0;         ///< the default voxel rule: h = r / 4
    std::optional<SeedRegion> seedRegion; ///< overrides the file's recorded seeding volume
    std::optional<double> radius;         ///< overrides the rule entirely
};

/// Fixed for a whole sequence, so radius, cache keys and colours stay stable.
struct BakePlan {
    double k = 12.0;
    double radius = 0;       ///< world units
    double voxelSize = 0;    ///< world units
    double seedVolume = 0;   ///< V of the rule
    std::string seedVolumeFrom;  ///< "file", "user (...)", "first step's bounding box", "radius given"
    std::size_t seedCount = 0;   ///< N of the rule (the first non-empty step's particle count)
    /// World position of voxel (0, 0, 0)'s centre: the first step's centre snapped to the
    /// voxel lattice, so step coordinates stay small and exact in float.
    std::array<double, 3> frameOrigin{0, 0, 0};
    std::vector<std::string> warnings;
};

/// Derives the plan from the dataset's first step and the options. Throws plume::Error when no
/// radius can be derived (no particles, a flat first step without --seed-volume, bad values).
BakePlan planBake(const Dataset& dataset, const BakePlanOptions& options = {});

/// The step's positions relative to the plan's frame origin, in world units (float xyz
/// triples): the input of every KDE backend (they take voxel size and radius in the same units).
void bakeInput(const ParticleStep& step, const BakePlan& plan, std::vector<float>& xyz);

}  // namespace plume::ingest
