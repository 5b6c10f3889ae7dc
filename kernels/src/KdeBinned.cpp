// SPDX-License-Identifier: MIT
// The CPU bake: particles binned by the 8^3 block they fall in; each candidate block gathers
// the particles of the blocks around it and scatters them over its own 512 voxels, which
// stay in L1. Blocks are independent, so TBB spreads them over the cores and the result does
// not depend on scheduling (each block sums its cells in a fixed order).
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "plume/Error.h"
#include "plume/kernels/Kde.h"

namespace plume::kernels {

namespace {

constexpr int kBits = 21;
constexpr std::int64_t kBias = std::int64_t(1) << (kBits - 1);
constexpr std::uint64_t kMask = (std::uint64_t(1) << kBits) - 1;

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (std::uint64_t(x + kBias) << (2 * kBits)) | (std::uint64_t(y + kBias) << kBits) |
           std::uint64_t(z + kBias);
}

std::array<std::int32_t, 3> unpack(std::uint64_t key) {
    return {std::int32_t(std::int64_t((key >> (2 * kBits)) & kMask) - kBias),
            std::int32_t(std::int64_t((key >> kBits) & kMask) - kBias),
            std::int32_t(std::int64_t(key & kMask) - kBias)};
}

// Particles sorted by block, positions relative to their block's corner in voxel units
// (in [0, 8)), so float keeps full precision however large the grid.
struct Bins {
    std::vector<std::uint64_t> keys;   // one per occupied block, ascending
    std::vector<std::uint32_t> begin;  // keys.size() + 1 offsets into x, y, z
    std::vector<float> x, y, z;
    std::size_t skipped = 0;
};

Bins binParticles(std::span<const float> xyz, double h) {
    // Local coordinates are computed in input order (sequential reads) and travel with the
    // key through the sort: gathering them afterwards by index was a cache miss per particle.
    struct Entry {
        std::uint64_t key;
        float x, y, z;
        bool operator<(const Entry& o) const noexcept { return key < o.key; }
    };
    const std::size_t n = xyz.size() / 3;
    std::vector<Entry> order;
    order.reserve(n);
    Bins bins;
    const double invH = 1.0 / h, limit = double(kBias - 2);
    for (std::size_t i = 0; i < n; ++i) {
        const double u[3] = {double(xyz[3 * i]) * invH, double(xyz[3 * i + 1]) * invH,
                             double(xyz[3 * i + 2]) * invH};
        const double b[3] = {std::floor(u[0] / 8.0), std::floor(u[1] / 8.0), std::floor(u[2] / 8.0)};
        if (!(std::abs(b[0]) < limit && std::abs(b[1]) < limit && std::abs(b[2]) < limit)) {
            ++bins.skipped;  // beyond +-2^20 blocks (or not finite): no grid can hold it
            continue;
        }
        order.push_back({pack(std::int64_t(b[0]), std::int64_t(b[1]), std::int64_t(b[2])),
                         float(u[0] - 8.0 * b[0]), float(u[1] - 8.0 * b[1]), float(u[2] - 8.0 * b[2])});
    }
    // Equal keys keep no particular order, but a block's sum is taken over its particles in
    // sorted order, and std::stable_sort would cost more: sort by (key, position) instead so
    // the result does not depend on the sort's scheduling.
    tbb::parallel_sort(order.begin(), order.end(), [](const Entry& a, const Entry& b) {
        if (a.key != b.key) return a.key < b.key;
        if (a.x != b.x) return a.x < b.x;
        if (a.y != b.y) return a.y < b.y;
        return a.z < b.z;
    });
    const std::size_t m = order.size();
    bins.x.resize(m), bins.y.resize(m), bins.z.resize(m);
    for (std::size_t s = 0; s < m; ++s) {
        if (s == 0 || order[s].key != order[s - 1].key) {
            bins.keys.push_back(order[s].key);
            bins.begin.push_back(std::uint32_t(s));
        }
        bins.x[s] = order[s].x, bins.y[s] = order[s].y, bins.z[s] = order[s].z;
    }
    bins.begin.push_back(std::uint32_t(m));
    return bins;
}

struct BlockResult {
    bool active = false;
    std::size_t activeVoxels = 0;
    double maxDensity = 0;
};

}  // namespace

KdeBlocks bakeBinned(std::span<const float> xyz, const KdeSettings& s, std::size_t* skipped) {
    if (!(s.radius > 0) || !(s.voxelSize > 0))
        throw plume::Error("bakeBinned: radius and voxel size must be positive");
    const double h = s.voxelSize, R = s.radius / h, R2 = R * R;
    const Bins bins = binParticles(xyz, h);
    if (skipped) *skipped = bins.skipped;
    KdeBlocks out;
    if (bins.keys.empty()) return out;

    // Candidate blocks: every block within reach of an occupied one.
    const int reach = int(std::ceil(R / 8.0));
    std::vector<std::uint64_t> candidates;
    candidates.reserve(bins.keys.size() * std::size_t((2 * reach + 1) * (2 * reach + 1) * (2 * reach + 1)));
    for (std::uint64_t key : bins.keys) {
        const auto o = unpack(key);
        for (int dx = -reach; dx <= reach; ++dx)
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dz = -reach; dz <= reach; ++dz)
                    candidates.push_back(pack(o[0] + dx, o[1] + dy, o[2] + dz));
    }
    tbb::parallel_sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());

    const std::size_t nb = candidates.size(), V = KdeBlocks::kVoxels;
    std::vector<float> density(nb * V), gradient(s.gradient ? 3 * nb * V : 0);
    std::vector<BlockResult> results(nb);
    const double gradScale = -6.0 / (R2 * h);
    const float Rf = float(R), R2f = float(R2), invR2 = float(1.0 / R2);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nb, 4), [&](const tbb::blocked_range<std::size_t>& range) {
        // Float accumulators in L1, flushed into double every kFlush particles: float speed,
        // and the rounding of a long sum (10^6 coincident particles) stays below 1e-5.
        constexpr int kFlush = 64;
        alignas(64) float rho[512], gx[512], gy[512], gz[512];
        std::vector<double> sum(V), gsum(s.gradient ? 3 * V : 0);
        auto clearFloats = [&] {
            std::fill(std::begin(rho), std::end(rho), 0.0f);
            if (s.gradient) {
                std::fill(std::begin(gx), std::end(gx), 0.0f);
                std::fill(std::begin(gy), std::end(gy), 0.0f);
                std::fill(std::begin(gz), std::end(gz), 0.0f);
            }
        };
        auto flush = [&] {
            for (std::size_t v = 0; v < V; ++v) sum[v] += rho[v];
            if (s.gradient)
                for (std::size_t v = 0; v < V; ++v)
                    gsum[3 * v] += gx[v], gsum[3 * v + 1] += gy[v], gsum[3 * v + 2] += gz[v];
            clearFloats();
        };
        for (std::size_t c = range.begin(); c != range.end(); ++c) {
            std::fill(sum.begin(), sum.end(), 0.0);
            std::fill(gsum.begin(), gsum.end(), 0.0);
            clearFloats();
            int pending = 0;
            const auto B = unpack(candidates[c]);
            for (int dx = -reach; dx <= reach; ++dx)
                for (int dy = -reach; dy <= reach; ++dy)
                    for (int dz = -reach; dz <= reach; ++dz) {
                        const std::uint64_t key = pack(B[0] + dx, B[1] + dy, B[2] + dz);
                        const auto it = std::lower_bound(bins.keys.begin(), bins.keys.end(), key);
                        if (it == bins.keys.end() || *it != key) continue;
                        const std::size_t cell = std::size_t(it - bins.keys.begin());
                        const float ox = 8.0f * float(dx), oy = 8.0f * float(dy), oz = 8.0f * float(dz);
                        for (std::uint32_t p = bins.begin[cell]; p < bins.begin[cell + 1]; ++p) {
                            const float vx = ox + bins.x[p], vy = oy + bins.y[p], vz = oz + bins.z[p];
                            const int i0 = std::max(0, int(std::ceil(vx - Rf))), i1 = std::min(7, int(std::floor(vx + Rf)));
                            if (i0 > i1) continue;
                            // Distance from the particle to the block's z extent: rows whose
                            // chord misses [0, 7] are skipped before the vector loop.
                            const float cz = vz - std::clamp(vz, 0.0f, 7.0f), cz2 = cz * cz;
                            bool touched = false;
                            for (int i = i0; i <= i1; ++i) {
                                const float ex = float(i) - vx, remX = R2f - ex * ex - cz2;
                                if (remX <= 0) continue;
                                const float wy = std::sqrt(R2f - ex * ex);
                                const int j0 = std::max(0, int(std::ceil(vy - wy))), j1 = std::min(7, int(std::floor(vy + wy)));
                                for (int j = j0; j <= j1; ++j) {
                                    const float ey = float(j) - vy, exy = ex * ex + ey * ey;
                                    if (exy + cz2 >= R2f) continue;
                                    touched = true;
                                    const int row = (i << 6) | (j << 3);
                                    float* r = rho + row;
                                    if (!s.gradient) {
                                        for (int k = 0; k < 8; ++k) {
                                            const float ez = float(k) - vz;
                                            const float q = std::max(0.0f, 1.0f - (exy + ez * ez) * invR2);
                                            r[k] += q * q * q;
                                        }
                                    } else {
                                        float *rx = gx + row, *ry = gy + row, *rz = gz + row;
                                        for (int k = 0; k < 8; ++k) {
                                            const float ez = float(k) - vz;
                                            const float q = std::max(0.0f, 1.0f - (exy + ez * ez) * invR2);
                                            const float q2 = q * q;
                                            r[k] += q2 * q;
                                            rx[k] += q2 * ex, ry[k] += q2 * ey, rz[k] += q2 * ez;
                                        }
                                    }
                                }
                            }
                            if (touched && ++pending == kFlush) flush(), pending = 0;
                        }
                    }
            if (pending) flush();
            BlockResult& res = results[c];
            for (std::size_t v = 0; v < V; ++v) {
                density[c * V + v] = float(sum[v]);
                if (sum[v] > 0) ++res.activeVoxels, res.maxDensity = std::max(res.maxDensity, sum[v]);
            }
            res.active = res.activeVoxels > 0;
            if (s.gradient && res.active)
                for (std::size_t v = 0; v < 3 * V; ++v) gradient[3 * c * V + v] = float(gradScale * gsum[v]);
        }
    });

    for (std::size_t c = 0; c < nb; ++c) {
        if (!results[c].active) continue;
        out.origins.push_back(unpack(candidates[c]));
        for (auto& o : out.origins.back()) o *= 8;
        out.density.insert(out.density.end(), density.begin() + std::ptrdiff_t(c * V),
                           density.begin() + std::ptrdiff_t((c + 1) * V));
        if (s.gradient)
            out.gradient.insert(out.gradient.end(), gradient.begin() + std::ptrdiff_t(3 * c * V),
                                gradient.begin() + std::ptrdiff_t(3 * (c + 1) * V));
        out.activeVoxels += results[c].activeVoxels;
        out.maxDensity = std::max(out.maxDensity, results[c].maxDensity);
    }
    return out;
}

}  // namespace plume::kernels
