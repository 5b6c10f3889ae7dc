// SPDX-License-Identifier: MIT
#include "OpenClBins.h"

#include <sys/mman.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include "plume/Error.h"

namespace plume::kernels::clbake {

void adviseHugePages(void* p, std::size_t bytes) noexcept {
    constexpr std::uintptr_t kHuge = std::uintptr_t(1) << 21;
    const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t e = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
    if (e > a) ::madvise(reinterpret_cast<void*>(a), e - a, MADV_HUGEPAGE);
}

namespace {

// Leaf coordinates and leaf-local position (voxels) of a particle; false when it cannot be
// placed. The placeable range is bakeBinned's: within +-(2^20 - 2) leaves, and finite.
inline bool placeParticle(const float* p, double invH, std::int64_t leaf[3], float local[3]) {
    constexpr double limit = double(kBias - 2);
    double u[3];
    for (int c = 0; c < 3; ++c) {
        u[c] = double(p[c]) * invH;
        const double v = u[c] * 0.125;
        if (!(std::abs(v) < limit + 1)) return false;  // also NaN
        // floor without a libm call (std::floor is one without SSE4.1)
        std::int64_t b = std::int64_t(v);
        b -= double(b) > v;
        if (!(std::abs(double(b)) < limit)) return false;
        leaf[c] = b;
    }
    for (int c = 0; c < 3; ++c) local[c] = float(u[c] - 8.0 * double(leaf[c]));
    return true;
}

// Cell of a leaf-local position with K cells per leaf axis: (column (x, y), z), cells 8 / K
// voxels wide (a coordinate that rounded up to 8 belongs to the last cell).
inline std::pair<std::uint32_t, std::uint32_t> cellOf(const float local[3], int K) {
    const float scale = float(K) * 0.125f;
    std::uint32_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::uint32_t(std::min(K - 1, int(local[a] * scale)));
    return {c[0] * std::uint32_t(K) + c[1], c[2]};
}

}  // namespace

// Sorts the particles into the order the kernel reads them: leaf columns (x, y) ascending;
// within one, cell column by cell column; within a cell column, leaf z ascending, then cell z;
// within a cell, input order. A cell column's particles are then contiguous across leaves, so
// a sub-block reads one range per column of cells. Two counting sorts, so that each scatter
// writes to few places at a time: by leaf (input chunks in parallel), then within each leaf
// column (leaf columns in parallel).
Bins binParticles(std::span<const float> xyz, double h, int cellsPerAxis) {
    const std::size_t n = xyz.size() / 3;
    if (n >= std::size_t(0xffffffffu))
        throw plume::Error("bakeOpenCl: more than 2^32 - 2 particles");
    const double invH = 1.0 / h;
    Bins bins;
    auto chunkRange = [n](std::size_t c, std::size_t chunks) {
        return std::pair<std::size_t, std::size_t>{n * c / chunks, n * (c + 1) / chunks};
    };

    // Pass 1: each particle's leaf key; each chunk's distinct leaves.
    HostArray<std::uint64_t> slot(n);  // leaf key, then leaf index
    const std::size_t chunks = std::clamp<std::size_t>(n / 65536, 1, 16);
    std::vector<std::vector<std::uint64_t>> distinct(chunks);
    std::vector<std::size_t> skipped(chunks, 0);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        LeafTable seen;
        std::uint64_t last = kEmpty;
        const auto [b, e] = chunkRange(c, chunks);
        for (std::size_t i = b; i < e; ++i) {
            std::int64_t leaf[3];
            float local[3];
            if (!placeParticle(&xyz[3 * i], invH, leaf, local)) {
                slot[i] = kEmpty, ++skipped[c];
                continue;
            }
            slot[i] = plume_pack_leaf(leaf[0], leaf[1], leaf[2]);
            if (slot[i] != last && seen.find(slot[i]) < 0) {
                seen.findOrInsert(slot[i], 0);
                distinct[c].push_back(slot[i]);
            }
            last = slot[i];
        }
    });
    std::vector<std::uint64_t> keys;
    for (std::size_t c = 0; c < chunks; ++c) {
        bins.skipped += skipped[c];
        keys.insert(keys.end(), distinct[c].begin(), distinct[c].end());
    }
    if (bins.skipped == n) return bins;
    // Packed keys sort like (x, y, z): the leaves ascending, a leaf column's leaves adjacent.
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    const std::size_t L = keys.size();
    bins.leaves.resize(L);
    for (std::size_t l = 0; l < L; ++l) {
        bins.leaves[l] = unpackLeaf(keys[l]);
        bins.table.findOrInsert(keys[l], std::int32_t(l));
    }
    bins.lo = bins.hi = bins.leaves[0];
    for (const auto& l : bins.leaves)
        for (int c = 0; c < 3; ++c)
            bins.lo[c] = std::min(bins.lo[c], l[c]), bins.hi[c] = std::max(bins.hi[c], l[c]);

    // Pass 2: leaf index of each particle, counted per chunk.
    std::vector<std::vector<std::uint32_t>> count(chunks);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        count[c].assign(L, 0);
        std::uint64_t lastKey = kEmpty, leaf = 0;
        const auto [b, e] = chunkRange(c, chunks);
        for (std::size_t i = b; i < e; ++i) {
            if (slot[i] == kEmpty) continue;
            if (slot[i] != lastKey)
                lastKey = slot[i], leaf = std::uint64_t(bins.table.find(slot[i]));
            slot[i] = leaf;
            ++count[c][leaf];
        }
    });
    std::vector<std::uint32_t> leafStart(L + 1);
    std::uint32_t total = 0;
    for (std::size_t l = 0; l < L; ++l) {
        leafStart[l] = total;
        for (std::size_t c = 0; c < chunks; ++c) {
            const std::uint32_t k = count[c][l];
            count[c][l] = total;  // chunk c's cursor into leaf l
            total += k;
        }
    }
    leafStart[L] = total;

    // Pass 3: by leaf, input order within a leaf.
    constexpr std::size_t P = PLUME_KDE_PARTICLE_FLOATS;
    HostArray<float> byLeaf(P * std::size_t(total));
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        std::vector<std::uint32_t>& cursor = count[c];
        const auto [b, e] = chunkRange(c, chunks);
        for (std::size_t i = b; i < e; ++i) {
            if (slot[i] == kEmpty) continue;
            std::int64_t leaf[3];
            float local[3];
            placeParticle(&xyz[3 * i], invH, leaf, local);
            float* p = byLeaf.data() + P * std::size_t(cursor[slot[i]]++);
            p[0] = local[0], p[1] = local[1], p[2] = local[2], p[3] = float(leaf[2]);
        }
    });

    // Pass 4: within each leaf column, by (cell column, leaf, cell z); stable.
    std::vector<std::size_t> groups;  // first leaf of each leaf column, then L
    for (std::size_t l = 0; l < L; ++l)
        if (l == 0 || bins.leaves[l][0] != bins.leaves[l - 1][0] ||
            bins.leaves[l][1] != bins.leaves[l - 1][1])
            groups.push_back(l);
    groups.push_back(L);
    const std::uint32_t K = std::uint32_t(cellsPerAxis), columns = K * K;
    // kde.cl indexes cellRange with 32-bit arithmetic (plume_cell_range_start).
    if (std::uint64_t(L) * columns * (K + 1) >= (std::uint64_t(1) << 32))
        throw plume::Error("bakeOpenCl: " + std::to_string(L) +
                           " occupied leaves are too many for 32-bit cell offsets");
    bins.cellsPerAxis = cellsPerAxis;
    bins.cellRange.assign(L * columns * (K + 1), 0);
    bins.particles = HostArray<float>(P * std::size_t(total));
    tbb::parallel_for(std::size_t(0), groups.size() - 1, [&](std::size_t g) {
        const std::size_t l0 = groups[g], l1 = groups[g + 1], nl = l1 - l0;
        std::vector<std::uint32_t> cursor(nl * columns * K, 0);  // (column, leaf, z)
        auto bin = [nl, K, cellsPerAxis](std::size_t leafInGroup, const float* local) {
            const auto [column, z] = cellOf(local, cellsPerAxis);
            return (column * nl + leafInGroup) * K + z;
        };
        const float* src = byLeaf.data();
        for (std::size_t l = l0; l < l1; ++l)
            for (std::uint32_t p = leafStart[l]; p < leafStart[l + 1]; ++p)
                ++cursor[bin(l - l0, src + P * p)];
        std::uint32_t at = leafStart[l0];
        for (std::uint32_t col = 0; col < columns; ++col)
            for (std::size_t l = l0; l < l1; ++l) {
                std::uint32_t* range = bins.cellRange.data() +
                                       shared::plume_cell_range_start(std::uint32_t(l), col, K);
                for (std::uint32_t z = 0; z < K; ++z) {
                    std::uint32_t& c = cursor[(col * nl + (l - l0)) * K + z];
                    range[z] = at;
                    const std::uint32_t k = c;
                    c = at;
                    at += k;
                }
                range[K] = at;
            }
        float* dst = bins.particles.data();
        for (std::size_t l = l0; l < l1; ++l)
            for (std::uint32_t p = leafStart[l]; p < leafStart[l + 1]; ++p) {
                const float* q = src + P * p;
                std::memcpy(dst + P * std::size_t(cursor[bin(l - l0, q)]++), q, P * sizeof(float));
            }
    });
    return bins;
}

// Every leaf that a particle of an occupied leaf can reach (distance < R from one of its voxel
// centres), ascending.
std::vector<std::array<std::int32_t, 3>> candidateLeaves(const Bins& bins, double R) {
    // Gap between a particle of leaf A (in [8A, 8A + 8]) and the voxel centres of leaf A + d
    // (in [8(A + d), 8(A + d) + 7]), per axis.
    auto gap = [](int d) { return d > 0 ? 8.0 * d - 8.0 : d < 0 ? -8.0 * d - 7.0 : 0.0; };
    const int reach = int(std::ceil(R / 8.0)) + 1;
    std::vector<std::array<std::int32_t, 3>> offsets;
    for (int dx = -reach; dx <= reach; ++dx)
        for (int dy = -reach; dy <= reach; ++dy)
            for (int dz = -reach; dz <= reach; ++dz) {
                const double g2 = gap(dx) * gap(dx) + gap(dy) * gap(dy) + gap(dz) * gap(dz);
                if (g2 < R * R) offsets.push_back({dx, dy, dz});
            }
    std::vector<std::array<std::int32_t, 3>> out;
    // Dense marks over the widened bounding box when it is small (the usual case), else a sort.
    std::array<std::int64_t, 3> lo, dims;
    std::int64_t cells = 1;
    for (int c = 0; c < 3; ++c) {
        lo[c] = std::int64_t(bins.lo[c]) - reach;
        dims[c] = std::int64_t(bins.hi[c]) - bins.lo[c] + 1 + 2 * reach;
        cells *= dims[c];
    }
    if (cells <= std::max<std::int64_t>(1 << 22, 64 * std::int64_t(bins.leaves.size()))) {
        std::vector<std::uint8_t> mark(std::size_t(cells), 0);
        for (const auto& l : bins.leaves)
            for (const auto& d : offsets)
                mark[std::size_t(((l[0] + d[0] - lo[0]) * dims[1] + (l[1] + d[1] - lo[1])) *
                                     dims[2] +
                                 (l[2] + d[2] - lo[2]))] = 1;
        for (std::int64_t x = 0; x < dims[0]; ++x)
            for (std::int64_t y = 0; y < dims[1]; ++y)
                for (std::int64_t z = 0; z < dims[2]; ++z)
                    if (mark[std::size_t((x * dims[1] + y) * dims[2] + z)])
                        out.push_back({std::int32_t(x + lo[0]), std::int32_t(y + lo[1]),
                                       std::int32_t(z + lo[2])});
        return out;
    }
    out.reserve(bins.leaves.size() * offsets.size());
    for (const auto& l : bins.leaves)
        for (const auto& d : offsets) out.push_back({l[0] + d[0], l[1] + d[1], l[2] + d[2]});
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

}  // namespace plume::kernels::clbake
