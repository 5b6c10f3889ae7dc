// SPDX-License-Identifier: MIT
// Sub-brick classification (issue 20): each 8^3 brick in 2 x 2 x 2 parts of 4^3 voxels, each
// with the density range of its 5^3 texels (local 0..4 or 4..8 per axis: every trilinear sample
// inside the part reads only those), so that the march and the ray bounds skip the transparent
// parts of a brick that is not transparent as a whole. The GPU's page entry carries the mask:
//   0 (empty block), else (atlas x + 1) | (y + 1) << 8 | (z + 1) << 16 | mask << 24,
// mask bit (px | py << 1 | pz << 2) set where that part is transparent; a brick whose eight parts
// are transparent (mask 0xff) is skipped whole. The atlas place is stored plus one so that a
// present brick's entry is never 0 (at most 227 bricks an axis: cache/src/BrickVolume.cpp).
// shaders/volume.frag decodes the same layout. Private to render/.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

namespace plume::cache {
struct BrickVolume;
}  // namespace plume::cache

namespace plume::render {

constexpr std::uint32_t kPartMaskShift = 24;
constexpr std::uint32_t kAllPartsTransparent = 0xffu;

/// Per brick slot, the raw density range of each of its eight 4^3 parts: index 8 * slot + part,
/// part = px | py << 1 | pz << 2 (px = 1: local x in [4, 8)).
struct BrickPartRanges {
    std::vector<float> lo, hi;
    std::size_t slots() const noexcept { return lo.size() / 8; }
};

/// The parts' ranges from the bricks' texels as the GPU samples them (decoded codes for the
/// quantised forms). Empty without bricks.
BrickPartRanges brickPartRanges(const cache::BrickVolume& v);

/// The page table as the shader reads it, without masks: (atlas place + 1) per axis in 8 bits
/// for a brick slot s + 1 (`page`), 0 for an empty block. Throws plume::Error when the atlas has
/// more than 255 bricks along an axis.
std::vector<std::uint32_t> packedPage(const std::vector<std::uint32_t>& page,
                                      const std::array<int, 3>& slots);

/// `packed` with each present block's part mask (`masks`, per brick slot) in its high byte;
/// `page` is the unpacked table (slot + 1). `wholeBricks`, `parts`: how many bricks are skipped
/// whole and how many parts of the other bricks are skipped.
std::vector<std::uint32_t> withPartMasks(const std::vector<std::uint32_t>& packed,
                                         const std::vector<std::uint32_t>& page,
                                         const std::vector<std::uint8_t>& masks,
                                         std::size_t& wholeBricks, std::size_t& parts);

/// The cells the ray bounds separate: the parts' grid (2 x the page table per axis, 4 voxels a
/// cell) where it fits the bounds' face code (at most 1022 cells a side), else the blocks'
/// (8 voxels a cell, parts not told apart). A cell is 1 where the march samples it, else 0
/// (RayBounds' convention: 0 skipped, non-zero without the high bit sampled).
struct SampledCells {
    std::vector<std::uint32_t> cells;
    std::array<int, 3> dim{0, 0, 0};
    int voxels = 8;  ///< cell side in voxels
};
SampledCells sampledCells(const std::vector<std::uint32_t>& marked, const std::array<int, 3>& dim,
                          bool parts);

}  // namespace plume::render
