// SPDX-License-Identifier: MIT
// Binning by block: a counting sort over a dense grid of the occupied blocks' bounding box when
// that grid is small (no comparison sort, O(1) neighbour look-up, candidates by dilation), a
// sort of (key, index) pairs otherwise. Both give the same order: block, then input order.
#include "KdeBins.h"

#include "ClShared.h"
#include "plume/kernels/HugePages.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace plume::kernels::detail {

namespace {

// Block keys are the OpenCL bake's leaf keys (ClShared.h): the same packing, written once.
constexpr std::int64_t kBias = PLUME_LEAF_KEY_BIAS;
constexpr double kLimit = double(kBias - 2);  // blocks beyond +-2^20 cannot be placed
constexpr std::size_t kChunk = 1 << 14;       // particles per parallel task

constexpr std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return shared::plume_pack_leaf(x, y, z);
}

std::array<std::int32_t, 3> unpack(std::uint64_t key) {
    return {shared::plume_unpack_leaf(key, 0), shared::plume_unpack_leaf(key, 1),
            shared::plume_unpack_leaf(key, 2)};
}

constexpr std::uint64_t kNoKey = ~std::uint64_t(0);  // a particle that cannot be placed
constexpr std::size_t kScatter = 4096;  // particles placed per call in the sequential passes

struct Box {
    std::int64_t lo[3] = {kBias, kBias, kBias}, hi[3] = {-kBias, -kBias, -kBias};
    std::size_t skipped = 0;
    void join(const KdeBounds& o) {
        for (int c = 0; c < 3; ++c)
            lo[c] = std::min<std::int64_t>(lo[c], o.lo[c]),
            hi[c] = std::max<std::int64_t>(hi[c], o.hi[c]);
        skipped += std::size_t(o.skipped);
    }
    void join(const Box& o) {
        for (int c = 0; c < 3; ++c)
            lo[c] = std::min(lo[c], o.lo[c]), hi[c] = std::max(hi[c], o.hi[c]);
        skipped += o.skipped;
    }
};

}  // namespace

KdeBins::KdeBins(std::span<const float> xyz, double h, int reach, const KdePlacer& placer) {
    const std::size_t n = xyz.size() / 3;
    const double invH = 1.0 / h;
    const Box box = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, kChunk), Box{},
        [&](const tbb::blocked_range<std::size_t>& r, Box acc) {
            acc.join(placer.bound(&xyz[3 * r.begin()], r.size(), invH));
            return acc;
        },
        [](Box a, const Box& b) { return a.join(b), a; });
    mSkipped = box.skipped;
    if (box.skipped == n) return;
    double cells = 1;
    for (int c = 0; c < 3; ++c) {
        mLo[c] = box.lo[c] - reach;
        mDims[c] = box.hi[c] - box.lo[c] + 1 + 2 * std::int64_t(reach);
        cells *= double(mDims[c]);
    }
    // A grid of a few cells per particle costs less than sorting; a sparse cloud (far-apart
    // clusters) would need a huge one.
    mDense = cells <= double(1 << 18) + 4.0 * double(n);
    if (mDense)
        buildDense(xyz, invH, reach, placer.place);
    else
        buildSparse(xyz, invH, reach, placer.place);
}

void KdeBins::buildDense(std::span<const float> xyz, double invH, int reach, KdePlaceFn place) {
    // Stable counting sort, sequential: placing is vectorised and cheap, so it is done twice
    // (count, then scatter) a chunk at a time rather than keeping each particle's cell in a 4 MB
    // array.
    const std::size_t n = xyz.size() / 3, cells = std::size_t(mDims[0] * mDims[1] * mDims[2]);
    std::vector<std::uint64_t> cell(kScatter);
    std::vector<float> lx(kScatter), ly(kScatter), lz(kScatter);
    mOffsets.assign(cells + 1, 0);
    for (std::size_t b = 0; b < n; b += kScatter) {
        const std::size_t m = std::min(kScatter, n - b);
        place(&xyz[3 * b], m, invH, mLo.data(), mDims.data(), cell.data(), nullptr, nullptr,
              nullptr);
        for (std::size_t j = 0; j < m; ++j)
            if (cell[j] != kNoKey) ++mOffsets[cell[j] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) mOffsets[c + 1] += mOffsets[c];
    const std::size_t m = mOffsets[cells];
    mX.reset(m), mY.reset(m), mZ.reset(m);
    std::vector<std::uint32_t> cursor(mOffsets.begin(), mOffsets.end() - 1);
    for (std::size_t b = 0; b < n; b += kScatter) {
        const std::size_t k = std::min(kScatter, n - b);
        place(&xyz[3 * b], k, invH, mLo.data(), mDims.data(), cell.data(), lx.data(), ly.data(),
              lz.data());
        for (std::size_t j = 0; j < k; ++j) {
            if (cell[j] == kNoKey) continue;
            const std::uint32_t s = cursor[cell[j]]++;
            mX[s] = lx[j], mY[s] = ly[j], mZ[s] = lz[j];
        }
    }
    // Candidates: occupancy dilated by reach along x, y and z (the grid has the margin).
    std::vector<std::uint8_t> flag(cells), next(cells);
    for (std::size_t c = 0; c < cells; ++c) flag[c] = mOffsets[c + 1] > mOffsets[c];
    const std::int64_t stride[3] = {mDims[1] * mDims[2], mDims[2], 1};
    for (int axis = 0; axis < 3; ++axis) {
        for (std::int64_t i = 0; i < mDims[0]; ++i)
            for (std::int64_t j = 0; j < mDims[1]; ++j)
                for (std::int64_t k = 0; k < mDims[2]; ++k) {
                    const std::int64_t at[3] = {i, j, k}, c = (i * mDims[1] + j) * mDims[2] + k;
                    const std::int64_t d0 = std::max<std::int64_t>(-reach, -at[axis]);
                    const std::int64_t d1 =
                        std::min<std::int64_t>(reach, mDims[axis] - 1 - at[axis]);
                    std::uint8_t any = 0;
                    for (std::int64_t d = d0; d <= d1; ++d)
                        any |= flag[std::size_t(c + d * stride[axis])];
                    next[std::size_t(c)] = any;
                }
        flag.swap(next);
    }
    for (std::int64_t i = 0; i < mDims[0]; ++i)
        for (std::int64_t j = 0; j < mDims[1]; ++j)
            for (std::int64_t k = 0; k < mDims[2]; ++k)
                if (flag[std::size_t((i * mDims[1] + j) * mDims[2] + k)])
                    mCandidates.push_back({std::int32_t(mLo[0] + i), std::int32_t(mLo[1] + j),
                                           std::int32_t(mLo[2] + k)});
}

void KdeBins::buildSparse(std::span<const float> xyz, double invH, int reach, KdePlaceFn place) {
    const std::size_t n = xyz.size() / 3;
    struct Entry {
        std::uint64_t key;
        std::uint32_t index;
        float x, y, z;
    };
    HugeArray<Entry> order(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kScatter), [&](const tbb::blocked_range<
                                                                           std::size_t>& r) {
        // With lo = -2^20 and dims = 2^21 the index is the packed key.
        const std::int64_t lo[3] = {-kBias, -kBias, -kBias},
                           dims[3] = {2 * kBias, 2 * kBias, 2 * kBias};
        std::uint64_t key[kScatter];
        float lx[kScatter], ly[kScatter], lz[kScatter];
        place(&xyz[3 * r.begin()], r.size(), invH, lo, dims, key, lx, ly, lz);
        for (std::size_t j = 0; j < r.size(); ++j)
            order[r.begin() + j] = Entry{key[j], std::uint32_t(r.begin() + j), lx[j], ly[j], lz[j]};
    });
    // (key, index) pairs are distinct: the order is the counting sort's, whatever the schedule.
    tbb::parallel_sort(order.data(), order.data() + n, [](const Entry& a, const Entry& b) {
        return a.key != b.key ? a.key < b.key : a.index < b.index;
    });
    const std::size_t m = n - mSkipped;
    mX.reset(m), mY.reset(m), mZ.reset(m);
    for (std::size_t s = 0; s < m; ++s) {
        if (s == 0 || order[s].key != order[s - 1].key) {
            mKeys.push_back(order[s].key);
            mOffsets.push_back(std::uint32_t(s));
        }
        mX[s] = order[s].x, mY[s] = order[s].y, mZ[s] = order[s].z;
    }
    mOffsets.push_back(std::uint32_t(m));
    std::vector<std::uint64_t> near;
    near.reserve(mKeys.size() * std::size_t((2 * reach + 1) * (2 * reach + 1) * (2 * reach + 1)));
    for (std::uint64_t key : mKeys) {
        const auto o = unpack(key);
        for (int dx = -reach; dx <= reach; ++dx)
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dz = -reach; dz <= reach; ++dz) {
                    const std::int64_t c[3] = {std::int64_t(o[0]) + dx, std::int64_t(o[1]) + dy,
                                               std::int64_t(o[2]) + dz};
                    if (std::abs(c[0]) < kBias && std::abs(c[1]) < kBias && std::abs(c[2]) < kBias)
                        near.push_back(pack(c[0], c[1], c[2]));
                }
    }
    tbb::parallel_sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    mCandidates.reserve(near.size());
    for (std::uint64_t key : near) mCandidates.push_back(unpack(key));
}

std::pair<std::uint32_t, std::uint32_t> KdeBins::range(std::int64_t bx, std::int64_t by,
                                                       std::int64_t bz) const noexcept {
    if (mOffsets.empty()) return {0, 0};
    if (mDense) {
        const std::uint64_t i = std::uint64_t(bx - mLo[0]), j = std::uint64_t(by - mLo[1]),
                            k = std::uint64_t(bz - mLo[2]);
        if (i >= std::uint64_t(mDims[0]) || j >= std::uint64_t(mDims[1]) ||
            k >= std::uint64_t(mDims[2]))
            return {0, 0};
        const std::size_t c = std::size_t(
            (std::int64_t(i) * mDims[1] + std::int64_t(j)) * mDims[2] + std::int64_t(k));
        return {mOffsets[c], mOffsets[c + 1]};
    }
    if (std::abs(bx) >= kBias || std::abs(by) >= kBias || std::abs(bz) >= kBias) return {0, 0};
    const std::uint64_t key = pack(bx, by, bz);
    const auto it = std::lower_bound(mKeys.begin(), mKeys.end(), key);
    if (it == mKeys.end() || *it != key) return {0, 0};
    const std::size_t c = std::size_t(it - mKeys.begin());
    return {mOffsets[c], mOffsets[c + 1]};
}

}  // namespace plume::kernels::detail
