// SPDX-License-Identifier: MIT
// Ambient occlusion as a cached product of a step (issue 8): computed only when the scene
// enables it, from the step's density (or, when the scene asked for no density, from one baked
// for the AO alone at the AO voxel and then dropped), stored beside the density entries as one
// small binary file per step (magic, version, key, checksum; written atomically), held in
// memory as BakedStep::occlusion.
#pragma once
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/cache/OcclusionParams.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Occlusion.h"

namespace plume::cache {

class DiskCache;

/// The voxel of the density the AO is computed from: h itself, or 2h for an AO-only density.
inline double occlusionDensityVoxel(const DensityParams& d, const OcclusionParams& o) noexcept {
    return o.fromStepDensity ? d.voxelSize : 2 * d.voxelSize;
}

/// Where step `step`'s AO lives in `disk`.
std::filesystem::path occlusionPath(const DiskCache& disk, const ingest::SourceIdentity& source,
                                    const DensityParams& density, const OcclusionParams& ao,
                                    std::size_t step);

/// The stored AO of `step`, or nothing when absent; a damaged, stale or foreign file adds a
/// warning naming it and gives nothing (the caller recomputes and overwrites it).
std::optional<kernels::OcclusionGrid> loadOcclusion(const DiskCache& disk,
                                                    const ingest::SourceIdentity& source,
                                                    const DensityParams& density,
                                                    const OcclusionParams& ao, std::size_t step,
                                                    std::vector<std::string>* warnings = nullptr);

/// Writes `grid` atomically; returns the bytes written. Throws plume::Error naming the file.
std::size_t storeOcclusion(const DiskCache& disk, const ingest::SourceIdentity& source,
                           const DensityParams& density, const OcclusionParams& ao,
                           std::size_t step, const kernels::OcclusionGrid& grid);

}  // namespace plume::cache
