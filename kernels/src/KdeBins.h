// SPDX-License-Identifier: MIT
// Particles binned by the 8^3 block of voxels they fall in, and the blocks a bake visits.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "KdeBlockKernel.h"
#include "plume/kernels/HugePages.h"

namespace plume::kernels::detail {

/// The instruction set's placement kernels (KdeBlockKernel.h).
struct KdePlacer {
    KdeBoundFn bound;
    KdePlaceFn place;
};

/// Particles grouped by block, in ascending block order (x, then y, then z) and, within a block,
/// in input order: the order every sum is taken in, whatever the thread count. Positions are
/// relative to the block's corner in voxel units (in [0, 8)), so float keeps full precision
/// however large the grid.
class KdeBins {
  public:
    /// Bins `xyz` (float triples) for voxel size `h`; the candidates are the blocks within
    /// `reach` blocks of an occupied one. `placer` places them. Particles whose block lies beyond
    /// +-2^20 blocks (or that are not finite) are skipped and counted.
    KdeBins(std::span<const float> xyz, double h, int reach, const KdePlacer& placer);

    /// The particles of block (bx, by, bz): a range into x(), y(), z(); empty if none.
    std::pair<std::uint32_t, std::uint32_t> range(std::int64_t bx, std::int64_t by,
                                                  std::int64_t bz) const noexcept;

    const float* x() const noexcept { return mX.data(); }
    const float* y() const noexcept { return mY.data(); }
    const float* z() const noexcept { return mZ.data(); }
    std::size_t size() const noexcept { return mX.size(); }
    /// Blocks within reach of an occupied one (block coordinates), ascending.
    const std::vector<std::array<std::int32_t, 3>>& candidates() const noexcept {
        return mCandidates;
    }
    std::size_t skipped() const noexcept { return mSkipped; }
    /// True when the blocks are indexed by a dense grid over their bounding box (the usual case),
    /// false when the cloud is too sparse for one and a sorted key list is searched instead.
    bool dense() const noexcept { return mDense; }

  private:
    void buildDense(std::span<const float> xyz, double invH, int reach, KdePlaceFn place);
    void buildSparse(std::span<const float> xyz, double invH, int reach, KdePlaceFn place);

    HugeArray<float> mX, mY, mZ;
    std::vector<std::array<std::int32_t, 3>> mCandidates;
    std::size_t mSkipped = 0;
    bool mDense = true;
    // Dense: cell offsets over the box mLo + [0, mDims) (occupied blocks, widened by reach),
    // x-major. Sparse: mKeys ascending, mOffsets[i] the first particle of mKeys[i].
    std::array<std::int64_t, 3> mLo{}, mDims{};
    std::vector<std::uint32_t> mOffsets;
    std::vector<std::uint64_t> mKeys;
};

}  // namespace plume::kernels::detail
