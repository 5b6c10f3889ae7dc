// SPDX-License-Identifier: MIT
// The baked step as OpenVDB grids: what goes into the disk cache's .vdb files and what any
// OpenVDB tool (Houdini, Blender) reads. The file format is the cache's (kernels computes on
// arrays and knows no format). Include only where a translation unit works with .vdb files
// (DiskCache.cpp, its tests, the NanoVDB and accuracy benchmarks): OpenVDB headers cost
// minutes of build on two cores.
#pragma once
#include <openvdb/openvdb.h>

#include <array>
#include <cstdint>
#include <string>

#include "plume/kernels/Kde.h"

namespace plume::cache {

/// Calls openvdb::initialize() once per process (thread-safe).
void initializeOpenVdb();

/// A FloatGrid named `density`: one active voxel per voxel of `blocks` with density > 0,
/// raw density, background 0, class FOG_VOLUME, with `meta` attached.
openvdb::FloatGrid::Ptr toDensityGrid(const kernels::KdeBlocks& blocks,
                                      const kernels::GridFrame& frame,
                                      const kernels::BakeMetadata& meta);
/// A Vec3SGrid named `gradient` on the same active voxels (world-space d rho / dx).
/// Throws plume::Error when `blocks` holds no gradient.
openvdb::Vec3SGrid::Ptr toGradientGrid(const kernels::KdeBlocks& blocks,
                                       const kernels::GridFrame& frame,
                                       const kernels::BakeMetadata& meta);

/// Back from grids to blocks (leaf for leaf; gradient optional, must share the topology).
kernels::KdeBlocks fromGrids(const openvdb::FloatGrid& density, const openvdb::Vec3SGrid* gradient);
kernels::GridFrame frameOf(const openvdb::GridBase& grid);
/// Reads the `plume_*` metadata; throws plume::Error naming what is missing.
kernels::BakeMetadata metadataOf(const openvdb::GridBase& grid);

/// The checksum written as `plume_checksum2`: WordHash over every leaf's origin, value mask
/// and whole value buffer (inactive voxels included, so a load may copy buffers whole).
std::uint64_t gridChecksum(const openvdb::FloatGrid& grid);
std::uint64_t gridChecksum(const openvdb::Vec3SGrid& grid);
/// Throws plume::Error ("checksum mismatch") unless the grid's stored checksum matches its
/// contents: `plume_checksum2`, or for entries written before it `plume_checksum` (byte-wise
/// FNV-1a over active voxels). A grid with neither fails.
void verifyChecksum(const openvdb::FloatGrid& grid);
void verifyChecksum(const openvdb::Vec3SGrid& grid);

}  // namespace plume::cache
