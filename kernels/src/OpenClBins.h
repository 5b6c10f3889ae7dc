// SPDX-License-Identifier: MIT
// Private to kernels/: the host half of the OpenCL bake. Particles binned in the order kde.cl
// reads them, the leaf hash table it probes, and the candidate leaves. No OpenCL types.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <span>
#include <vector>

#include "ClShared.h"

namespace plume::kernels::clbake {

// Leaf keys, their hash and the layouts kde.cl reads: ClShared.h, shared with the kernel.
constexpr std::int64_t kBias = PLUME_LEAF_KEY_BIAS;
constexpr std::uint64_t kEmpty = PLUME_LEAF_KEY_EMPTY;
using shared::plume_pack_leaf;
using shared::plume_unpack_leaf;

inline std::array<std::int32_t, 3> unpackLeaf(std::uint64_t key) {
    return {plume_unpack_leaf(key, 0), plume_unpack_leaf(key, 1), plume_unpack_leaf(key, 2)};
}

// Asks for transparent huge pages over [p, p + bytes): page faults on fresh memory are a
// large share of a bake here (4 KiB pages in a VM), 2 MiB pages make them rare. Advisory only.
void adviseHugePages(void* p, std::size_t bytes) noexcept;

// Page-aligned storage, not zeroed, that the device can use in place (CL_MEM_USE_HOST_PTR).
template <typename T>
class HostArray {
  public:
    explicit HostArray(std::size_t n = 0) : mSize(n) {
        if (n) {
            const std::size_t align =
                n * sizeof(T) >= (std::size_t(1) << 20) ? std::size_t(1) << 21 : 4096;
            const std::size_t bytes = (n * sizeof(T) + align - 1) / align * align;
            mData.reset(static_cast<T*>(std::aligned_alloc(align, bytes)));
            if (!mData) throw std::bad_alloc();
            if (align > 4096) adviseHugePages(mData.get(), bytes);
        }
    }
    T* data() noexcept { return mData.get(); }
    const T* data() const noexcept { return mData.get(); }
    std::size_t size() const noexcept { return mSize; }
    std::size_t bytes() const noexcept { return mSize * sizeof(T); }
    T& operator[](std::size_t i) noexcept { return mData[i]; }
    const T& operator[](std::size_t i) const noexcept { return mData[i]; }

  private:
    struct Free {
        void operator()(T* p) const noexcept { std::free(p); }
    };
    std::unique_ptr<T[], Free> mData;
    std::size_t mSize = 0;
};

// Open addressing with linear probing; kde.cl's findLeaf probes the same way.
class LeafTable {
  public:
    LeafTable() { rehash(10); }
    /// The value stored for `key`, inserting `value` when the key is new.
    std::int32_t findOrInsert(std::uint64_t key, std::int32_t value) {
        std::uint32_t s = slot(key);
        while (mKeys[s] != kEmpty) {
            if (mKeys[s] == key) return mValues[s];
            s = (s + 1) & mask();
        }
        mKeys[s] = key, mValues[s] = value;
        if (2 * ++mCount > mKeys.size()) rehash(mBits + 1);
        return value;
    }
    /// The value stored for `key`, or -1.
    std::int32_t find(std::uint64_t key) const noexcept {
        for (std::uint32_t s = slot(key);; s = (s + 1) & mask()) {
            if (mKeys[s] == key) return mValues[s];
            if (mKeys[s] == kEmpty) return -1;
        }
    }
    std::size_t size() const noexcept { return mCount; }
    unsigned bits() const noexcept { return mBits; }
    const std::vector<std::uint64_t>& keys() const noexcept { return mKeys; }
    const std::vector<std::int32_t>& values() const noexcept { return mValues; }

  private:
    std::uint32_t mask() const noexcept { return std::uint32_t(mKeys.size() - 1); }
    std::uint32_t slot(std::uint64_t key) const noexcept {
        return shared::plume_leaf_slot(key, mBits);
    }
    void rehash(unsigned bits) {
        std::vector<std::uint64_t> oldKeys = std::move(mKeys);
        std::vector<std::int32_t> oldValues = std::move(mValues);
        mBits = bits;
        mKeys.assign(std::size_t(1) << bits, kEmpty);
        mValues.assign(std::size_t(1) << bits, -1);
        for (std::size_t i = 0; i < oldKeys.size(); ++i) {
            if (oldKeys[i] == kEmpty) continue;
            std::uint32_t s = slot(oldKeys[i]);
            while (mKeys[s] != kEmpty) s = (s + 1) & mask();
            mKeys[s] = oldKeys[i], mValues[s] = oldValues[i];
        }
    }
    std::vector<std::uint64_t> mKeys;
    std::vector<std::int32_t> mValues;
    unsigned mBits = 0;
    std::size_t mCount = 0;
};

struct Bins {
    std::size_t skipped = 0;
    std::vector<std::array<std::int32_t, 3>> leaves;  // occupied leaves, ascending
    std::array<std::int32_t, 3> lo{}, hi{};           // their bounding box (in leaves)
    int cellsPerAxis = 4;  // K: cells per leaf axis (4 or 8), each 8 / K voxels wide
    // Per leaf, per column of cells (K x K columns), K + 1 offsets into particles: the starts
    // of the column's K cells in this leaf and the end of the last (plume_cell_range_start).
    std::vector<std::uint32_t> cellRange;
    // Per particle PLUME_KDE_PARTICLE_FLOATS: leaf-local x, y, z in voxels, and the leaf's z.
    HostArray<float> particles;
    LeafTable table;  // leaf key -> index into leaves
};

/// Bins `xyz` (float triples) for voxel size `h` into cells of 8 / cellsPerAxis voxels (4 or
/// 8 cells per leaf axis); see OpenClBins.cpp for the order.
Bins binParticles(std::span<const float> xyz, double h, int cellsPerAxis);

/// Every leaf within reach R (voxels) of an occupied one, ascending.
std::vector<std::array<std::int32_t, 3>> candidateLeaves(const Bins& bins, double R);

}  // namespace plume::kernels::clbake
