// SPDX-License-Identifier: MIT
// The payload of a compact playback entry (stepNNNNNN.bricks-FMT.bin): a BrickVolume as flat
// little-endian arrays, laid out so that loading is a read and a copy per array (no per-voxel
// work). The envelope (BinaryEntry.h) checksums it like every entry. Private to the cache.
//   "PLBRICK1", u32 format, f32 unit, f64 origin[3], f64 voxel, i32 blockLo[3], pageDim[3],
//   slots[3], u64 bricks, u64 active voxels, u32 page[], f32 brickMin[], f32 brickMax[], texels.
#pragma once
#include <string>

#include "plume/cache/BrickVolume.h"

namespace plume::cache {

std::string brickPayload(const BrickVolume& v);
/// Throws plume::Error (without the path: callers add it) for a payload that is not a
/// consistent BrickVolume of `format`.
BrickVolume parseBrickPayload(const std::string& payload, TexelFormat format);

}  // namespace plume::cache
