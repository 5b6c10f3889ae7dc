// SPDX-License-Identifier: MIT
// The occlusion bake (Occlusion.h): the density averaged down to the AO voxel, then per AO
// voxel K rays marched through that coarse density at half-voxel steps (trilinear), all in
// float. Blocks are independent: TBB over them, one result whatever the schedule.
#include "plume/kernels/Occlusion.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>

#include "ClShared.h"
#include "plume/Error.h"

namespace plume::kernels {

namespace {

constexpr int kDim = OcclusionGrid::kDim;
constexpr int kVox = OcclusionGrid::kVoxels;

std::int32_t floorDiv(std::int32_t a, std::int32_t b) {
    const std::int32_t q = a / b;
    return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

/// Block coordinates (voxel index / 8) -> block number: a dense table over the bounding box
/// when it is small, else a hash map keyed by the bake's leaf keys (ClShared.h).
class BlockTable {
  public:
    BlockTable() = default;
    explicit BlockTable(std::span<const std::array<std::int32_t, 3>> blockCoords) {
        if (blockCoords.empty()) return;
        std::array<std::int32_t, 3> lo = blockCoords[0], hi = blockCoords[0];
        for (const auto& b : blockCoords)
            for (int a = 0; a < 3; ++a)
                lo[a] = std::min(lo[a], b[a]), hi[a] = std::max(hi[a], b[a]);
        std::int64_t cells = 1;
        for (int a = 0; a < 3; ++a) mDim[a] = std::int64_t(hi[a]) - lo[a] + 1, cells *= mDim[a];
        mLo = lo;
        mDense = cells <= (std::int64_t(1) << 22);
        if (mDense) {
            mTable.assign(std::size_t(cells), -1);
            for (std::size_t n = 0; n < blockCoords.size(); ++n)
                mTable[denseIndex(blockCoords[n])] = std::int32_t(n);
        } else {
            mMap.reserve(blockCoords.size());
            for (std::size_t n = 0; n < blockCoords.size(); ++n) {
                const auto& b = blockCoords[n];
                if (!shared::plume_leaf_in_range(b[0], b[1], b[2]))
                    throw plume::Error("ambient occlusion: block (" + std::to_string(b[0]) + ", " +
                                       std::to_string(b[1]) + ", " + std::to_string(b[2]) +
                                       ") lies beyond +-2^20 blocks, where blocks cannot be keyed");
                mMap.emplace(shared::plume_pack_leaf(b[0], b[1], b[2]), std::int32_t(n));
            }
        }
    }
    /// Block number of block coordinates (bx, by, bz), or -1.
    std::int32_t find(std::int32_t bx, std::int32_t by, std::int32_t bz) const noexcept {
        if (mDense) {
            const std::int64_t x = std::int64_t(bx) - mLo[0], y = std::int64_t(by) - mLo[1],
                               z = std::int64_t(bz) - mLo[2];
            if (x < 0 || y < 0 || z < 0 || x >= mDim[0] || y >= mDim[1] || z >= mDim[2]) return -1;
            return mTable[std::size_t((x * mDim[1] + y) * mDim[2] + z)];
        }
        if (!shared::plume_leaf_in_range(bx, by, bz)) return -1;  // no block is stored there
        const auto it = mMap.find(shared::plume_pack_leaf(bx, by, bz));
        return it == mMap.end() ? -1 : it->second;
    }

  private:
    std::size_t denseIndex(const std::array<std::int32_t, 3>& b) const {
        return std::size_t(
            ((std::int64_t(b[0]) - mLo[0]) * mDim[1] + (std::int64_t(b[1]) - mLo[1])) * mDim[2] +
            (std::int64_t(b[2]) - mLo[2]));
    }
    std::array<std::int32_t, 3> mLo{0, 0, 0};
    std::array<std::int64_t, 3> mDim{0, 0, 0};
    bool mDense = true;
    std::vector<std::int32_t> mTable;
    std::unordered_map<std::uint64_t, std::int32_t> mMap;
};

std::vector<std::array<std::int32_t, 3>> blockCoordsOf(
    std::span<const std::array<std::int32_t, 3>> origins) {
    std::vector<std::array<std::int32_t, 3>> out(origins.size());
    for (std::size_t n = 0; n < origins.size(); ++n)
        for (int a = 0; a < 3; ++a) out[n][a] = floorDiv(origins[n][a], kDim);
    return out;
}

/// A sparse float grid in 8^3 blocks with a block table: the coarse density.
struct CoarseGrid {
    std::vector<std::array<std::int32_t, 3>> coords;  // block coordinates
    std::vector<float> values;
    BlockTable table;

    float voxel(std::int32_t i, std::int32_t j, std::int32_t k) const noexcept {
        const std::int32_t b = table.find(i >> 3, j >> 3, k >> 3);
        if (b < 0) return 0.f;
        return values[std::size_t(b) * kVox +
                      std::size_t(((i & 7) << 6) | ((j & 7) << 3) | (k & 7))];
    }
    /// Trilinear at continuous voxel coordinates (voxel centres at integers).
    float sample(float x, float y, float z) const noexcept {
        const float fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
        const auto i = std::int32_t(fx), j = std::int32_t(fy), k = std::int32_t(fz);
        const float u = x - fx, v = y - fy, w = z - fz;
        // Fast path: all eight corners in one block.
        if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
            const std::int32_t b = table.find(i >> 3, j >> 3, k >> 3);
            if (b < 0) return 0.f;
            const float* p = values.data() + std::size_t(b) * kVox +
                             std::size_t(((i & 7) << 6) | ((j & 7) << 3) | (k & 7));
            const float c00 = p[0] + w * (p[1] - p[0]), c01 = p[8] + w * (p[9] - p[8]);
            const float c10 = p[64] + w * (p[65] - p[64]), c11 = p[72] + w * (p[73] - p[72]);
            const float c0 = c00 + v * (c01 - c00), c1 = c10 + v * (c11 - c10);
            return c0 + u * (c1 - c0);
        }
        float c[8];
        for (int n = 0; n < 8; ++n) c[n] = voxel(i + (n >> 2), j + ((n >> 1) & 1), k + (n & 1));
        const float c00 = c[0] + w * (c[1] - c[0]), c01 = c[2] + w * (c[3] - c[2]);
        const float c10 = c[4] + w * (c[5] - c[4]), c11 = c[6] + w * (c[7] - c[6]);
        const float c0 = c00 + v * (c01 - c00), c1 = c10 + v * (c11 - c10);
        return c0 + u * (c1 - c0);
    }
};

/// The density averaged over coarsen^3 voxels: coarse voxel I covers fine voxels
/// coarsen * I .. coarsen * I + coarsen - 1.
CoarseGrid coarsenDensity(const KdeBlocks& density, int c) {
    CoarseGrid g;
    const auto fineCoords = blockCoordsOf(density.origins);
    const BlockTable fine(fineCoords);
    g.coords.reserve(fineCoords.size());
    for (const auto& b : fineCoords)
        g.coords.push_back({floorDiv(b[0], c), floorDiv(b[1], c), floorDiv(b[2], c)});
    std::sort(g.coords.begin(), g.coords.end());
    g.coords.erase(std::unique(g.coords.begin(), g.coords.end()), g.coords.end());
    g.values.assign(g.coords.size() * kVox, 0.f);
    const float scale = 1.f / float(c * c * c);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, g.coords.size()), [&](const auto& range) {
        for (std::size_t n = range.begin(); n < range.end(); ++n) {
            float* out = g.values.data() + n * kVox;
            const auto& cb = g.coords[n];
            // The c^3 fine blocks under this coarse block; fine voxel (x, y, z) of fine block
            // (cb * c + d) is fine index (cb * c + d) * 8 + (x, y, z); its coarse voxel inside
            // this block is ((d * 8 + (x, y, z)) / c).
            for (int dx = 0; dx < c; ++dx)
                for (int dy = 0; dy < c; ++dy)
                    for (int dz = 0; dz < c; ++dz) {
                        const std::int32_t f =
                            fine.find(cb[0] * c + dx, cb[1] * c + dy, cb[2] * c + dz);
                        if (f < 0) continue;
                        const float* src = density.density.data() + std::size_t(f) * kVox;
                        for (int x = 0; x < kDim; ++x)
                            for (int y = 0; y < kDim; ++y)
                                for (int z = 0; z < kDim; ++z) {
                                    const int X = (dx * kDim + x) / c, Y = (dy * kDim + y) / c,
                                              Z = (dz * kDim + z) / c;
                                    out[(X << 6) | (Y << 3) | Z] +=
                                        scale * src[(x << 6) | (y << 3) | z];
                                }
                    }
        }
    });
    g.table = BlockTable(g.coords);
    return g;
}

std::uint8_t quantise(float a) {
    return std::uint8_t(std::lround(std::clamp(a, 0.f, 1.f) * 255.f));
}

}  // namespace

double sphereExtinction(double kernelRadius, double sphereRadius) noexcept {
    if (!(kernelRadius > 0) || !(sphereRadius > 0)) return 0;
    return std::numbers::pi * sphereRadius * sphereRadius / kernelIntegral(kernelRadius);
}

std::vector<float> occlusionDirections(int samples) {
    std::vector<float> d;
    d.reserve(std::size_t(std::max(samples, 0)) * 3);
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < samples; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / samples, s = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = golden * k;
        d.push_back(float(s * std::cos(phi)));
        d.push_back(float(s * std::sin(phi)));
        d.push_back(float(z));
    }
    return d;
}

float OcclusionGrid::at(std::int32_t i, std::int32_t j, std::int32_t k) const noexcept {
    const std::array<std::int32_t, 3> o{i & ~7, j & ~7, k & ~7};
    const auto it = std::lower_bound(origins.begin(), origins.end(), o);
    if (it == origins.end() || *it != o) return 0.f;
    const std::size_t b = std::size_t(it - origins.begin());
    return values[b * kVox + std::size_t(((i & 7) << 6) | ((j & 7) << 3) | (k & 7))] / 255.f;
}

OcclusionGrid bakeOcclusion(const KdeBlocks& density, const GridFrame& densityFrame,
                            const OcclusionSettings& s) {
    if (s.samples < 1 || s.samples > 1024)
        throw plume::Error("ambient occlusion: samples must be 1..1024, not " +
                           std::to_string(s.samples));
    if (s.coarsen < 1 || s.coarsen > 8)
        throw plume::Error("ambient occlusion: coarsen must be 1..8, not " +
                           std::to_string(s.coarsen));
    if (!(s.distance > 0) || !std::isfinite(s.distance))
        throw plume::Error("ambient occlusion: distance must be positive and finite");
    if (!(s.extinction >= 0) || !std::isfinite(s.extinction))
        throw plume::Error("ambient occlusion: extinction must be finite and >= 0");
    if (!(densityFrame.voxelSize > 0))
        throw plume::Error("ambient occlusion: the density grid has no voxel size");
    OcclusionGrid out;
    const int c = s.coarsen;
    const double h = densityFrame.voxelSize, H = c * h;
    for (int a = 0; a < 3; ++a) out.frame.origin[a] = densityFrame.origin[a] + 0.5 * (c - 1) * h;
    out.frame.voxelSize = H;
    if (density.blockCount() == 0) return out;

    const CoarseGrid coarse = coarsenDensity(density, c);
    out.origins.resize(coarse.coords.size());
    for (std::size_t n = 0; n < coarse.coords.size(); ++n)
        for (int a = 0; a < 3; ++a) out.origins[n][a] = coarse.coords[n][a] * kDim;
    out.values.assign(coarse.coords.size() * kVox, 0);

    // Rays in coarse voxel units: nSteps midpoint samples of length dt each.
    const float D = float(s.distance / H);
    const int nSteps = std::max(2, int(std::ceil(2.0 * D)));
    const float dt = D / float(nSteps);
    const float tauScale = float(s.extinction * (s.distance / nSteps));  // sigma * world step
    const std::vector<float> dirs = occlusionDirections(s.samples);
    const int K = s.samples;
    const float invK = 1.f / float(K);
    std::vector<std::size_t> computed(coarse.coords.size(), 0);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, coarse.coords.size()), [&](const auto& range) {
            for (std::size_t n = range.begin(); n < range.end(); ++n) {
                const float* rho = coarse.values.data() + n * kVox;
                std::uint8_t* dst = out.values.data() + n * kVox;
                const auto& o = out.origins[n];
                std::size_t count = 0;
                for (int v = 0; v < kVox; ++v) {
                    if (!(rho[v] > 0.f)) continue;
                    ++count;
                    const float px = float(o[0] + (v >> 6)), py = float(o[1] + ((v >> 3) & 7)),
                                pz = float(o[2] + (v & 7));
                    float visible = 0.f;
                    for (int k = 0; k < K; ++k) {
                        const float dx = dirs[3 * k], dy = dirs[3 * k + 1], dz = dirs[3 * k + 2];
                        float sum = 0.f;
                        for (int j = 0; j < nSteps; ++j) {
                            const float t = (float(j) + 0.5f) * dt;
                            sum += coarse.sample(px + t * dx, py + t * dy, pz + t * dz);
                        }
                        visible += std::exp(-tauScale * sum);
                    }
                    dst[v] = quantise(1.f - visible * invK);
                }
                computed[n] = count;
            }
        });
    for (const std::size_t n : computed) out.computedVoxels += n;
    return out;
}

float occlusionAt(const OcclusionGrid& grid, const std::array<double, 3>& p) noexcept {
    if (grid.empty() || !(grid.frame.voxelSize > 0)) return 0.f;
    double u[3];
    for (int a = 0; a < 3; ++a) {
        u[a] = (p[a] - grid.frame.origin[a]) / grid.frame.voxelSize;
        if (!std::isfinite(u[a]) || std::abs(u[a]) > 1e9) return 0.f;
    }
    const double fx = std::floor(u[0]), fy = std::floor(u[1]), fz = std::floor(u[2]);
    const auto i = std::int32_t(fx), j = std::int32_t(fy), k = std::int32_t(fz);
    const double wx = u[0] - fx, wy = u[1] - fy, wz = u[2] - fz;
    double sum = 0;
    for (int n = 0; n < 8; ++n) {
        const int a = n >> 2, b = (n >> 1) & 1, c = n & 1;
        const double w = (a ? wx : 1 - wx) * (b ? wy : 1 - wy) * (c ? wz : 1 - wz);
        if (w > 0) sum += w * grid.at(i + a, j + b, k + c);
    }
    return float(sum);
}

void occlusionAtPoints(const OcclusionGrid& grid, const std::array<double, 3>& origin,
                       std::span<const float> xyz, std::span<std::uint8_t> out) {
    const std::size_t n = std::min(xyz.size() / 3, out.size());
    if (grid.empty()) {
        std::fill(out.begin(), out.begin() + std::ptrdiff_t(n), std::uint8_t(0));
        return;
    }
    const auto coords = blockCoordsOf(grid.origins);
    const BlockTable table(coords);
    const double H = grid.frame.voxelSize;
    const double shift[3] = {(origin[0] - grid.frame.origin[0]) / H,
                             (origin[1] - grid.frame.origin[1]) / H,
                             (origin[2] - grid.frame.origin[2]) / H};
    auto voxel = [&](std::int32_t i, std::int32_t j, std::int32_t k) -> float {
        const std::int32_t b = table.find(i >> 3, j >> 3, k >> 3);
        if (b < 0) return 0.f;
        return grid
            .values[std::size_t(b) * kVox + std::size_t(((i & 7) << 6) | ((j & 7) << 3) | (k & 7))];
    };
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& range) {
        for (std::size_t p = range.begin(); p < range.end(); ++p) {
            const double x = shift[0] + xyz[3 * p] / H, y = shift[1] + xyz[3 * p + 1] / H,
                         z = shift[2] + xyz[3 * p + 2] / H;
            if (!(std::abs(x) < 1e9 && std::abs(y) < 1e9 && std::abs(z) < 1e9)) {
                out[p] = 0;
                continue;
            }
            const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
            const auto i = std::int32_t(fx), j = std::int32_t(fy), k = std::int32_t(fz);
            const float u = float(x - fx), v = float(y - fy), w = float(z - fz);
            float c[8];
            for (int m = 0; m < 8; ++m) c[m] = voxel(i + (m >> 2), j + ((m >> 1) & 1), k + (m & 1));
            const float c00 = c[0] + w * (c[1] - c[0]), c01 = c[2] + w * (c[3] - c[2]);
            const float c10 = c[4] + w * (c[5] - c[4]), c11 = c[6] + w * (c[7] - c[6]);
            const float c0 = c00 + v * (c01 - c00), c1 = c10 + v * (c11 - c10);
            out[p] = std::uint8_t(std::lround(std::clamp(c0 + u * (c1 - c0), 0.f, 255.f)));
        }
    });
}

}  // namespace plume::kernels
