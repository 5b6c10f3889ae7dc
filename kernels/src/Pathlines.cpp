// SPDX-License-Identifier: MIT
#include "plume/kernels/Pathlines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "plume/Error.h"

namespace plume::kernels {

namespace {

constexpr std::int32_t kUnassigned = -2;
constexpr std::int32_t kTooShort = -1;

/// similarity(i, j) < threshold, summed in the same order as pathlineSimilarity; stops once the
/// partial sum reaches the threshold (adding non-negative terms never lowers a sum, also in
/// floating point), so the answer is exactly that of the full sum.
inline bool within(const float* a, const float* b, std::size_t n, double threshold) noexcept {
    double sum = 0;
    for (std::size_t k = 0; k < n; k += 3) {
        const double dx = double(a[k]) - double(b[k]), dy = double(a[k + 1]) - double(b[k + 1]),
                     dz = double(a[k + 2]) - double(b[k + 2]);
        sum += dx * dx + dy * dy + dz * dz;
        if (!(sum < threshold)) return false;
    }
    return true;
}

void checkInput(const Pathlines& p, const ClusterSettings& s) {
    if (std::isnan(s.threshold) || std::isnan(s.minLength))
        throw plume::Error(
            "pathline clustering: the threshold and the minimum length must be numbers");
    if (p.window == 0 || p.xyz.size() % (3 * p.window) != 0)
        throw plume::Error("pathline clustering: " + std::to_string(p.xyz.size()) +
                           " coordinates are not a whole number of " + std::to_string(p.window) +
                           "-position pathlines");
    if (p.count() >= std::size_t(std::numeric_limits<std::int32_t>::max()))
        throw plume::Error("pathline clustering: more than 2^31 pathlines");
}

/// Length filter (in index order) shared by both implementations.
Clusters start(const Pathlines& p, const ClusterSettings& s) {
    checkInput(p, s);
    Clusters c;
    c.clusterOf.assign(p.count(), kUnassigned);
    for (std::size_t i = 0; i < p.count(); ++i)
        if (!(pathlineLength(p, i) >= s.minLength))
            c.clusterOf[i] = kTooShort, ++c.tooShort;  // NaN fails too
    return c;
}

std::int32_t newCluster(Clusters& c, std::size_t ref) {
    const auto id = std::int32_t(c.reference.size());
    c.reference.push_back(std::uint32_t(ref));
    c.size.push_back(1);
    c.clusterOf[ref] = id;
    return id;
}

void finish(Clusters& c, const ClusterSettings& s) {
    for (std::size_t k = 0; k < c.reference.size(); ++k) {
        if (c.size[k] >= s.minClusterSize)
            c.kept.push_back(std::uint32_t(k));
        else
            c.inDropped += c.size[k];
    }
}

}  // namespace

double pathlineSimilarity(const Pathlines& p, std::size_t i, std::size_t j) noexcept {
    const float* a = &p.xyz[3 * i * p.window];
    const float* b = &p.xyz[3 * j * p.window];
    double sum = 0;
    for (std::size_t k = 0; k < 3 * p.window; k += 3) {
        const double dx = double(a[k]) - double(b[k]), dy = double(a[k + 1]) - double(b[k + 1]),
                     dz = double(a[k + 2]) - double(b[k + 2]);
        sum += dx * dx + dy * dy + dz * dz;
    }
    return sum;
}

double pathlineLength(const Pathlines& p, std::size_t i) noexcept {
    const float* a = &p.xyz[3 * i * p.window];
    double len = 0;
    for (std::size_t s = 1; s < p.window; ++s) {
        const double dx = double(a[3 * s]) - double(a[3 * s - 3]),
                     dy = double(a[3 * s + 1]) - double(a[3 * s - 2]),
                     dz = double(a[3 * s + 2]) - double(a[3 * s - 1]);
        len += std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    return len;
}

Clusters clusterPathlinesBruteForce(const Pathlines& p, const ClusterSettings& s,
                                    std::size_t maxReferences) {
    Clusters c = start(p, s);
    const std::size_t n = p.count(), stride = 3 * p.window;
    for (std::size_t i = 0; i < n && c.reference.size() < maxReferences; ++i) {
        if (c.clusterOf[i] != kUnassigned) continue;
        const std::int32_t id = newCluster(c, i);
        const float* a = &p.xyz[i * stride];
        for (std::size_t j = i + 1; j < n; ++j) {
            if (c.clusterOf[j] != kUnassigned) continue;
            ++c.pairTests;
            if (within(a, &p.xyz[j * stride], stride, s.threshold))
                c.clusterOf[j] = id, ++c.size[std::size_t(id)];
        }
    }
    finish(c, s);
    return c;
}

namespace {

/// Open addressing from a packed cell key to its cell number (in buffers kept by the caller).
class CellTable {
  public:
    CellTable(std::size_t cells, std::vector<std::uint64_t>& keys,
              std::vector<std::uint32_t>& values)
        : mKeys(keys), mCells(values) {
        std::size_t size = 16;
        while (size < 2 * cells) size *= 2;
        mMask = size - 1;
        mKeys.assign(size, kEmpty);
        mCells.assign(size, 0);
    }
    void insert(std::uint64_t key, std::uint32_t cell) {
        std::size_t h = slot(key);
        while (mKeys[h] != kEmpty) h = (h + 1) & mMask;
        mKeys[h] = key, mCells[h] = cell;
    }
    /// The cell of `key`, or -1.
    std::int64_t find(std::uint64_t key) const noexcept {
        for (std::size_t h = slot(key);; h = (h + 1) & mMask) {
            if (mKeys[h] == key) return mCells[h];
            if (mKeys[h] == kEmpty) return -1;
        }
    }

  private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
    std::size_t slot(std::uint64_t key) const noexcept {
        key ^= key >> 33, key *= 0xff51afd7ed558ccdULL, key ^= key >> 33;  // murmur3's finaliser
        return std::size_t(key) & mMask;
    }
    std::size_t mMask = 0;
    std::vector<std::uint64_t>& mKeys;
    std::vector<std::uint32_t>& mCells;
};

/// The hash's buffers, kept per thread between calls: on this VM a fresh page costs ~9 us, more
/// than the clustering of the pathlines it holds (the viewer clusters at every step).
struct Scratch {
    std::vector<std::uint32_t> live, items, begin, end, cellOf, tableCells;
    std::vector<float>
        coords;  // the items' positions, in cell order: candidates are read in sequence
    std::vector<std::uint64_t> cellKey, tableKeys;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
};

constexpr int kCellBits = 20;  // per axis; keys pack three, offset by one so that +-1 never wraps
constexpr double kMaxCells = double(1 << kCellBits) - 4;

std::uint64_t packCell(std::int64_t x, std::int64_t y, std::int64_t z) noexcept {
    return (std::uint64_t(x) << (2 * kCellBits + 2)) | (std::uint64_t(y) << (kCellBits + 1)) |
           std::uint64_t(z);
}

}  // namespace

Clusters clusterPathlines(const Pathlines& p, const ClusterSettings& s) {
    Clusters c = start(p, s);
    const std::size_t n = p.count(), stride = 3 * p.window;
    thread_local Scratch scratch;
    std::vector<std::uint32_t>& live = scratch.live;  // length filter passed, in index order
    live.clear();
    for (std::size_t i = 0; i < n; ++i)
        if (c.clusterOf[i] == kUnassigned) live.push_back(std::uint32_t(i));
    if (!(s.threshold > 0)) {  // nothing is strictly below a threshold <= 0: every pathline alone
        for (std::uint32_t i : live) newCluster(c, i);
        finish(c, s);
        return c;
    }

    // Cells on each pathline's centroid over the window. By Cauchy-Schwarz,
    // |mean(a) - mean(b)|^2 <= similarity(a, b) / window, so a pathline within the threshold of
    // a reference has its centroid within sqrt(threshold / window) of the reference's: with cells
    // at least that wide (plus margins for the rounding of the means and of the division) it lies
    // in one of the 27 cells around the reference's. Wider cells (a huge extent) stay correct.
    // sqrt(window) narrower per axis than cells on one step's positions.
    auto centroid = [&](std::uint32_t i, std::size_t a) {  // the same sum in both passes
        const float* q = &p.xyz[i * stride + a];
        double m = 0;
        for (std::size_t st = 0; st < p.window; ++st) m += double(q[3 * st]);
        return m / double(p.window);
    };
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, maxAbs = 0;
    for (std::size_t k = 0; k < live.size(); ++k)
        for (std::size_t a = 0; a < 3; ++a) {
            const double m = centroid(live[k], a);
            lo[a] = k ? std::min(lo[a], m) : m, hi[a] = k ? std::max(hi[a], m) : m;
            maxAbs = std::max(maxAbs, std::abs(m));
        }
    double cell = std::sqrt(s.threshold / double(p.window)) * (1.0 + 1e-6) + 1e-12 * maxAbs;
    for (int a = 0; a < 3; ++a) cell = std::max(cell, (hi[a] - lo[a]) / kMaxCells);
    const bool oneCell = !std::isfinite(cell);  // an infinite threshold: everything is a candidate
    auto& keyed = scratch.keyed;
    keyed.resize(live.size());
    for (std::size_t k = 0; k < live.size(); ++k) {
        std::int64_t ci[3] = {1, 1, 1};
        if (!oneCell)
            for (std::size_t a = 0; a < 3; ++a)
                ci[a] = 1 + std::int64_t(std::floor((centroid(live[k], a) - lo[a]) / cell));
        keyed[k] = {packCell(ci[0], ci[1], ci[2]), live[k]};
    }
    std::sort(keyed.begin(), keyed.end());  // by cell, then by index

    // Cells as ranges of `items` (index order inside a cell) and of their positions `coords`;
    // `end` shrinks as members leave. Every member left in a cell is unassigned: a pathline joins
    // a cluster only while its cell is scanned (and leaves it then), and a reference leaves its
    // own cell, which is scanned with the reference. So no lookup of a member's state is needed.
    auto &items = scratch.items, &begin = scratch.begin, &end = scratch.end,
         &cellOf = scratch.cellOf;
    auto& cellKey = scratch.cellKey;
    auto& coords = scratch.coords;
    items.resize(keyed.size()), begin.clear(), end.clear(), cellKey.clear();
    cellOf.resize(n);
    coords.resize(keyed.size() * stride);
    for (std::size_t k = 0; k < keyed.size(); ++k) {
        if (k == 0 || keyed[k].first != keyed[k - 1].first) {
            if (k) end.push_back(std::uint32_t(k));
            begin.push_back(std::uint32_t(k));
            cellKey.push_back(keyed[k].first);
        }
        items[k] = keyed[k].second;
        cellOf[keyed[k].second] = std::uint32_t(begin.size() - 1);
        std::copy_n(&p.xyz[std::size_t(keyed[k].second) * stride], stride, &coords[k * stride]);
    }
    if (!keyed.empty()) end.push_back(std::uint32_t(keyed.size()));
    CellTable table(begin.size(), scratch.tableKeys, scratch.tableCells);
    for (std::size_t k = 0; k < begin.size(); ++k) table.insert(cellKey[k], std::uint32_t(k));

    const std::uint64_t one = 1, yOne = one << (kCellBits + 1), xOne = one << (2 * kCellBits + 2);
    for (std::uint32_t i : live) {
        if (c.clusterOf[i] != kUnassigned) continue;
        const std::int32_t id = newCluster(c, i);
        const float* a = &p.xyz[i * stride];
        const std::uint64_t centre = cellKey[cellOf[i]];
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    const std::uint64_t key = centre + std::uint64_t(dx) * xOne +
                                              std::uint64_t(dy) * yOne + std::uint64_t(dz);
                    const std::int64_t found = table.find(key);
                    if (found < 0) continue;
                    const std::size_t cl = std::size_t(found);
                    // Scan the cell, compacting it: members assigned now or earlier leave it.
                    std::uint32_t out = begin[cl];
                    for (std::uint32_t k = begin[cl]; k < end[cl]; ++k) {
                        const std::uint32_t j = items[k];
                        if (j == i) continue;  // the reference leaves its cell
                        ++c.pairTests;
                        const float* q = &coords[std::size_t(k) * stride];
                        if (within(a, q, stride, s.threshold)) {
                            c.clusterOf[j] = id, ++c.size[std::size_t(id)];
                            continue;
                        }
                        if (out != k) std::copy_n(q, stride, &coords[std::size_t(out) * stride]);
                        items[out++] = j;
                    }
                    end[cl] = out;
                }
    }
    finish(c, s);
    return c;
}

}  // namespace plume::kernels
