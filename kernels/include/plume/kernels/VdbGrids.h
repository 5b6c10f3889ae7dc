// SPDX-License-Identifier: MIT
// The baked step as OpenVDB grids: what goes into the disk cache's .vdb files and what any
// OpenVDB tool (Houdini, Blender) reads. Include only where a translation unit works with
// .vdb files: OpenVDB headers cost minutes of build on two cores.
#pragma once
#include <openvdb/openvdb.h>

#include <array>
#include <cstdint>
#include <string>

#include "plume/kernels/Kde.h"

namespace plume::kernels {

/// Calls openvdb::initialize() once per process (thread-safe).
void initializeOpenVdb();

/// A FloatGrid named `density`: one active voxel per voxel of `blocks` with density > 0,
/// raw density, background 0, class FOG_VOLUME, with `meta` attached.
openvdb::FloatGrid::Ptr toDensityGrid(const KdeBlocks& blocks, const GridFrame& frame,
                                      const BakeMetadata& meta);
/// A Vec3SGrid named `gradient` on the same active voxels (world-space d rho / dx).
/// Throws plume::Error when `blocks` holds no gradient.
openvdb::Vec3SGrid::Ptr toGradientGrid(const KdeBlocks& blocks, const GridFrame& frame,
                                       const BakeMetadata& meta);

/// Back from grids to blocks (leaf for leaf; gradient optional, must share the topology).
KdeBlocks fromGrids(const openvdb::FloatGrid& density, const openvdb::Vec3SGrid* gradient);
GridFrame frameOf(const openvdb::GridBase& grid);
/// Reads the `plume_*` metadata; throws plume::Error naming what is missing.
BakeMetadata metadataOf(const openvdb::GridBase& grid);

/// FNV-1a over every leaf's origin, value mask and values: written as `plume_checksum` and
/// checked on load, so a damaged file is rebaked rather than shown.
std::uint64_t gridChecksum(const openvdb::FloatGrid& grid);
std::uint64_t gridChecksum(const openvdb::Vec3SGrid& grid);

}  // namespace plume::kernels
