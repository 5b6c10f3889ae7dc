// SPDX-License-Identifier: MIT
#include "plume/cache/TiledBake.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>

#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/kernels/GridEstimate.h"

namespace plume::cache {

namespace {

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

constexpr double kMaxVoxel = double(1 << 23);  // the backends place particles within this

/// Particles per 8-voxel slab along one axis, over the slabs seen (grown at either end).
struct SlabCounts {
    std::int64_t base = 0;
    std::vector<std::uint64_t> counts;
    void add(std::int64_t slab) {
        if (counts.empty()) base = slab, counts.assign(1, 0);
        if (slab < base) {
            counts.insert(counts.begin(), std::size_t(base - slab), 0);
            base = slab;
        } else if (std::size_t(slab - base) >= counts.size()) {
            counts.resize(std::size_t(slab - base) + 1, 0);
        }
        ++counts[std::size_t(slab - base)];
    }
};

/// Streams step `step` once, handing `fn` each particle a backend can place, in the plan's
/// frame exactly as ingest::bakeInput puts it; returns the step's record, and counts the others.
template <class Fn>
ingest::StreamedStep forEachPlaced(const ingest::Dataset& dataset, std::size_t step,
                                   const ingest::BakePlan& plan, std::size_t& unplaceable, Fn fn) {
    const double invH = 1.0 / plan.voxelSize;
    std::vector<float> xyz;
    return dataset.streamStep(step, [&](const glm::dvec3& origin, std::span<const float> off) {
        ingest::bakeInput(origin, off, plan, xyz);
        for (std::size_t i = 0; i < xyz.size(); i += 3) {
            const double v[3] = {double(xyz[i]) * invH, double(xyz[i + 1]) * invH,
                                 double(xyz[i + 2]) * invH};
            if (std::fabs(v[0]) < kMaxVoxel && std::fabs(v[1]) < kMaxVoxel &&
                std::fabs(v[2]) < kMaxVoxel)
                fn(&xyz[i], v);
            else
                ++unplaceable;
        }
    });
}

double keptBytesOf(const kernels::KdeBlocks& b, bool gradient) {
    return double(b.blockCount()) * kernels::bytesPerBlock(gradient);
}

}  // namespace

double heldBakeBytes(double particles, const ingest::BakePlan& plan, bool gradient) noexcept {
    // Rows (12 B offsets + 8 B ids), the bake's xyz (12 B), the binned copy and the grid.
    const double grid = plan.estimate.blocks * kernels::bytesPerBlock(gradient);
    return particles * (20.0 + kBakeBytesPerParticle) + grid;
}

TileCut cutStep(const ingest::Dataset& dataset, std::size_t step, const ingest::BakePlan& plan,
                const kernels::KdeSettings& settings, double memoryBytes,
                const std::string& limitFlag, double maxTileBytes) {
    TileCut cut;
    TiledBakeStats& st = cut.stats;
    const double h = plan.voxelSize, R = settings.radius / h;
    double tileBudget = memoryBytes > 0 ? memoryBytes / 2 : std::numeric_limits<double>::infinity();
    if (maxTileBytes > 0) tileBudget = std::min(tileBudget, maxTileBytes);
    st.tileBytes = tileBudget;

    // Pass 1: count the particles per slab along each axis, and the cloud's span.
    std::array<SlabCounts, 3> slabs;
    std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    const auto t0 = std::chrono::steady_clock::now();
    cut.step =
        forEachPlaced(dataset, step, plan, cut.unplaceable, [&](const float*, const double* v) {
            for (std::size_t a = 0; a < 3; ++a) {
                slabs[a].add(std::int64_t(std::floor((v[a] + 0.5) / 8.0)));
                lo[a] = std::min(lo[a], v[a]);
                hi[a] = std::max(hi[a], v[a]);
            }
        });
    st.readSeconds += since(t0);
    st.passes = 1;
    if (cut.step.count == cut.unplaceable) return cut;  // no tiles: nothing to bake

    // The axis with the most slabs cuts the finest; slabs join into tiles while they fit.
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (slabs[std::size_t(a)].counts.size() > slabs[std::size_t(axis)].counts.size()) axis = a;
    st.axis = cut.axis = axis;
    const SlabCounts& s = slabs[std::size_t(axis)];
    cut.base = s.base;
    const std::size_t n = s.counts.size();
    std::vector<std::uint64_t> prefix(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + s.counts[i];
    const std::size_t halo = std::size_t(std::ceil((R + 1.0) / 8.0));
    std::array<double, 3> span{};
    for (int a = 0; a < 3; ++a)
        span[std::size_t(a)] = (hi[std::size_t(a)] - lo[std::size_t(a)]) * h;
    auto tileOf = [&](std::size_t first, std::size_t last) {
        TileCut::Tile t{first, last, 0, 0};
        const std::size_t a = first > halo ? first - halo : 0, b = std::min(n - 1, last + halo);
        t.particles = std::size_t(prefix[b + 1] - prefix[a]);
        std::array<double, 3> box = span;
        box[std::size_t(axis)] = std::min(
            span[std::size_t(axis)], double(last - first + 1) * 8.0 * h + 2.0 * settings.radius);
        t.bytes =
            double(t.particles) * kBakeBytesPerParticle +
            kernels::estimateGrid(double(t.particles), box, settings.radius, h, settings.gradient)
                .bytes;
        return t;
    };
    const TileCut::Tile whole = tileOf(0, n - 1);
    if (whole.bytes <= tileBudget) {
        cut.tiles.push_back(whole);
        return cut;
    }
    for (std::size_t first = 0; first < n;) {
        TileCut::Tile t = tileOf(first, first);
        if (t.bytes > tileBudget)
            throw plume::Error("one slab of 8 voxels holds " + std::to_string(t.particles) +
                               " particles with its halo, whose bake needs about " +
                               formatBytes(t.bytes) + ", more than the " + formatBytes(tileBudget) +
                               " a slab may take of the bound: raise " + limitFlag +
                               " or coarsen --voxel");
        while (t.last + 1 < n) {
            const TileCut::Tile wider = tileOf(first, t.last + 1);
            if (wider.bytes > tileBudget) break;
            t = wider;
        }
        if (prefix[t.last + 1] > prefix[t.first]) cut.tiles.push_back(t);  // owns particles
        first = t.last + 1;
    }
    return cut;
}

kernels::BakeOutcome bakeTile(const ingest::Dataset& dataset, std::size_t step,
                              const ingest::BakePlan& plan, const kernels::KdeSettings& settings,
                              kernels::Backend backend, const TileCut& cut, std::size_t k,
                              double memoryBytes, double keptBytes, TiledBakeStats& st) {
    const TileCut::Tile& t = cut.tiles.at(k);
    const bool one = cut.tiles.size() == 1;
    const int axis = cut.axis;
    const double R = settings.radius / plan.voxelSize;
    const double ownLo = double((cut.base + std::int64_t(t.first)) * 8);
    const double ownHi = double((cut.base + std::int64_t(t.last) + 1) * 8);
    const double keepLo = ownLo - R - 1.0, keepHi = ownHi - 1.0 + R + 1.0;
    std::vector<float> xyz;
    xyz.reserve(3 * t.particles);
    auto t0 = std::chrono::steady_clock::now();
    std::size_t skipped = 0;  // counted by the first pass already
    forEachPlaced(dataset, step, plan, skipped, [&](const float* p, const double* v) {
        if (one || (v[axis] >= keepLo && v[axis] <= keepHi)) xyz.insert(xyz.end(), p, p + 3);
    });
    st.readSeconds += since(t0);
    ++st.passes;
    st.largestTile = std::max(st.largestTile, xyz.size() / 3);
    st.estimatedPeakBytes = std::max(st.estimatedPeakBytes, t.bytes);
    // The kernels refuse a slab whose real grid and scratch (per thread, by the particles near
    // one block: not cut by slabs) exceed what the bound has left besides its particles.
    kernels::KdeSettings ts = settings;
    if (memoryBytes > 0) {
        const double left =
            std::max(0.0, memoryBytes - keptBytes - double(xyz.size() / 3) * kBakeBytesPerParticle);
        ts.maxBytes = settings.maxBytes > 0 ? std::min(settings.maxBytes, left) : left;
    }
    t0 = std::chrono::steady_clock::now();
    kernels::BakeOutcome b = kernels::bake(backend, xyz, ts);
    st.bakeSeconds += since(t0);
    ++st.tiles;
    if (one) return b;
    // Keep the blocks it owns (its halo's are a neighbour's), in place.
    kernels::KdeBlocks& blocks = b.blocks;
    const std::size_t V = kernels::KdeBlocks::kVoxels, g = blocks.gradient.empty() ? 0 : 3 * V;
    std::size_t kept = 0;
    blocks.activeVoxels = 0;
    blocks.maxDensity = 0;
    for (std::size_t i = 0; i < blocks.blockCount(); ++i) {
        const double o = double(blocks.origins[i][std::size_t(axis)]);
        if (o < ownLo || o >= ownHi) continue;
        if (kept != i) {
            blocks.origins[kept] = blocks.origins[i];
            std::copy_n(blocks.density.begin() + std::ptrdiff_t(i * V), V,
                        blocks.density.begin() + std::ptrdiff_t(kept * V));
            if (g)
                std::copy_n(blocks.gradient.begin() + std::ptrdiff_t(i * g), g,
                            blocks.gradient.begin() + std::ptrdiff_t(kept * g));
        }
        for (std::size_t v = 0; v < V; ++v) {
            const float rho = blocks.density[kept * V + v];
            if (rho > 0) ++blocks.activeVoxels;
            blocks.maxDensity = std::max(blocks.maxDensity, double(rho));
        }
        ++kept;
    }
    blocks.origins.resize(kept);
    blocks.density.resize(kept * V);
    if (g) blocks.gradient.resize(kept * g);
    return b;
}

namespace {

void appendTile(kernels::KdeBlocks& all, kernels::KdeBlocks&& tile) {
    if (all.blockCount() == 0) {
        all = std::move(tile);
        return;
    }
    all.origins.insert(all.origins.end(), tile.origins.begin(), tile.origins.end());
    all.density.insert(all.density.end(), tile.density.begin(), tile.density.end());
    all.gradient.insert(all.gradient.end(), tile.gradient.begin(), tile.gradient.end());
    all.activeVoxels += tile.activeVoxels;
    all.maxDensity = std::max(all.maxDensity, tile.maxDensity);
    tile = {};
}

}  // namespace

TiledBake mergeTiles(const TileCut& cut, const TileFn& tile, bool gradient, double memoryBytes,
                     const std::string& limitFlag) {
    TiledBake out;
    out.step = cut.step;
    out.stats = cut.stats;
    out.baked.skipped = cut.unplaceable;
    if (cut.tiles.empty()) {
        out.baked.device = "none (no particles)";
        return out;
    }
    kernels::KdeBlocks& all = out.baked.blocks;
    for (std::size_t k = 0; k < cut.tiles.size(); ++k) {
        kernels::BakeOutcome b = tile(k, keptBytesOf(all, gradient), out.stats);
        out.baked.used = b.used;
        out.baked.device = b.device;
        appendTile(all, std::move(b.blocks));
        const double kept = keptBytesOf(all, gradient);
        if (memoryBytes > 0 && kept > memoryBytes / 2)
            throw plume::Error("the step's grid has grown to " + formatBytes(kept) + " after " +
                               std::to_string(k + 1) + " of " + std::to_string(cut.tiles.size()) +
                               " slabs, more than half of " + formatBytes(memoryBytes) +
                               ": raise " + limitFlag + " or coarsen --voxel");
    }
    if (cut.tiles.size() > 1) all.sortBlocks();
    return out;
}

TiledBake bakeBounded(const ingest::Dataset& dataset, std::size_t step,
                      const ingest::BakePlan& plan, const kernels::KdeSettings& settings,
                      kernels::Backend backend, double memoryBytes, const std::string& limitFlag,
                      double maxTileBytes) {
    const TileCut cut =
        cutStep(dataset, step, plan, settings, memoryBytes, limitFlag, maxTileBytes);
    kernels::KdeSettings ts = settings;
    ts.limitFlag = limitFlag;
    return mergeTiles(
        cut,
        [&](std::size_t k, double kept, TiledBakeStats& stats) {
            return bakeTile(dataset, step, plan, ts, backend, cut, k, memoryBytes, kept, stats);
        },
        settings.gradient, memoryBytes, limitFlag);
}

}  // namespace plume::cache
