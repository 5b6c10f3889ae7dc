// SPDX-License-Identifier: MIT
// A baked step's density in the GPU's sparse form, which is also its compact playback form on
// disk: 8^3 blocks as bricks of 9^3 texels (one apron layer on the high side copied from the
// neighbours, so hardware trilinear filtering never reads across bricks) in a 3D atlas, and a
// page table over the active blocks' bounding box (0 = empty block, else brick slot + 1) that
// also drives empty-space skipping. The renderer uploads these arrays as they are (no per-voxel
// work on load or upload); the CPU reference raycaster samples exactly them.
//
// Texels are float32, or 16- or 8-bit unsigned normalised codes of one scale per step
// (rho = code / codeMax * unit, unit = the step's maximum): the apron then quantises exactly as
// the neighbour it copies, so bricks stay seamless. docs/ACCURACY.md measures each form.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace plume::kernels {
struct KdeBlocks;
struct GridFrame;
}  // namespace plume::kernels

namespace plume::cache {

enum class TexelFormat : std::uint32_t { F32 = 32, U16 = 16, U8 = 8 };
/// "f32", "u16", "u8".
const char* texelFormatName(TexelFormat f) noexcept;
/// Bytes of one density texel.
constexpr std::size_t texelBytes(TexelFormat f) noexcept {
    return std::size_t(f) / 8;
}

struct BrickVolume {
    static constexpr int kBrick = 9;  // 8 voxels + 1 apron

    std::array<double, 3> origin{0, 0, 0};  ///< world position of voxel (0, 0, 0)
    double voxelSize = 1;
    std::array<int, 3> blockLo{0, 0, 0};  ///< block coordinates of page (0, 0, 0)
    std::array<int, 3> pageDim{0, 0, 0};  ///< blocks per axis
    std::vector<std::uint32_t> page;      ///< x fastest: (z * dy + y) * dx + x
    std::array<int, 3> slots{0, 0, 0};    ///< bricks per atlas axis
    TexelFormat format = TexelFormat::F32;
    /// Atlas texels, x fastest: float32 raw density (F32), or codes (U16/U8) in `codes16` /
    /// `codes8`; exactly one of the three is filled.
    std::vector<float> density;
    std::vector<std::uint16_t> codes16;
    std::vector<std::uint8_t> codes8;
    /// Density of a normalised texel of 1 (the GPU's UNORM sample times `unit` is rho): 1 for F32.
    float unit = 1;
    std::vector<float> gradient;  ///< 3 per texel (F32 only, from a baked gradient), or empty
    /// Per brick slot: the density range of its 9^3 texels (apron included, after quantisation),
    /// which bounds every trilinear sample inside the block: transfer-function-aware skipping
    /// reads these.
    std::vector<float> brickMin, brickMax;
    std::size_t bricks = 0;
    std::uint64_t activeVoxels = 0;  ///< of the blocks it was built from
    /// The voxel its opacity is meant for when not its own (0): a preview (Preview.h), coarser
    /// than the exact bake, is drawn as opaque per unit length as the exact step.
    double opacityVoxel = 0;

    std::array<int, 3> atlasSize() const noexcept {
        return {slots[0] * kBrick, slots[1] * kBrick, slots[2] * kBrick};
    }
    std::size_t texelCount() const noexcept {
        const auto a = atlasSize();
        return std::size_t(a[0]) * std::size_t(a[1]) * std::size_t(a[2]);
    }
    bool empty() const noexcept { return bricks == 0; }
    /// The atlas texels as they are uploaded (the array of `format`).
    const void* texels() const noexcept {
        return format == TexelFormat::F32   ? static_cast<const void*>(density.data())
               : format == TexelFormat::U16 ? static_cast<const void*>(codes16.data())
                                            : static_cast<const void*>(codes8.data());
    }
    /// Density of texel t (decoded).
    float texel(std::size_t t) const noexcept {
        return format == TexelFormat::F32   ? density[t]
               : format == TexelFormat::U16 ? float(codes16[t]) * (unit / 65535.0f)
                                            : float(codes8[t]) * (unit / 255.0f);
    }
    /// Density at voxel (i, j, k) (0 outside every block), for the CPU reference.
    float voxel(int i, int j, int k, int component = 0) const noexcept;
    /// Trilinear sample at a point in voxel units (as the GPU filters the atlas).
    double sample(const double u[3], int component = 0) const noexcept;
    /// The brick slot + 1 of the block holding voxel-space point u, 0 when empty.
    std::uint32_t pageAt(const double u[3]) const noexcept;
    /// Bytes held in memory.
    std::size_t bytes() const noexcept {
        return sizeof(*this) + page.capacity() * 4 + density.capacity() * 4 +
               codes16.capacity() * 2 + codes8.capacity() + gradient.capacity() * 4 +
               (brickMin.capacity() + brickMax.capacity()) * 4;
    }
};

/// Builds float32 bricks of `blocks` (density, and the gradient when it holds one). Throws
/// plume::Error when the active region's page table would exceed 2^26 blocks or the atlas a
/// 2048^3 texture.
BrickVolume buildBrickVolume(const kernels::KdeBlocks& blocks, const kernels::GridFrame& frame);
/// `v` in `format` (F32: unchanged), scaled by `maxDensity` (the step's maximum; every texel is
/// at most it). The gradient is dropped: the quantised forms shade from central differences.
BrickVolume quantise(BrickVolume v, TexelFormat format, double maxDensity);

}  // namespace plume::cache
