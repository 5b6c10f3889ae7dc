// SPDX-License-Identifier: MIT
// The paper's gather (sec. 4.1) with nanoflann: one k-d tree over the particles, then one
// radius search per voxel whose hits are summed into eq. 1 and eq. 2 as they are found.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdint>

#include <nanoflann.hpp>

#include "BakePeers.h"

namespace plume::bench {

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// nanoflann's dataset interface over interleaved float triples.
struct Cloud {
    std::span<const float> xyz;
    std::size_t kdtree_get_point_count() const { return xyz.size() / 3; }
    float kdtree_get_pt(std::uint32_t i, std::size_t d) const {
        return xyz[3 * std::size_t(i) + d];
    }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
        return false;  // let nanoflann compute it
    }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud,
                                                 3, std::uint32_t>;

// A result set that sums each neighbour into eq. 1 / eq. 2 instead of storing it.
struct KernelSum {
    const float* xyz;
    float px, py, pz;  // the query (voxel centre)
    float r2, invR2;
    bool gradient;
    double rho = 0, gx = 0, gy = 0, gz = 0;
    std::size_t found = 0;

    void init() {}
    std::size_t size() const { return found; }
    bool full() const { return true; }
    float worstDist() const { return r2; }
    bool addPoint(float d2, std::uint32_t i) {
        if (d2 >= r2) return true;  // the kernel is 0 at distance r
        ++found;
        const float q = 1.0f - d2 * invR2;
        rho += double(q * q * q);
        if (gradient) {
            const float q2 = q * q, *p = xyz + 3 * std::size_t(i);
            gx += double(q2 * (px - p[0])), gy += double(q2 * (py - p[1])),
                gz += double(q2 * (pz - p[2]));
        }
        return true;
    }
};

}  // namespace

struct KdTreeGather::Impl {
    Cloud cloud;
    std::unique_ptr<Tree> tree;
    double buildSeconds = 0;
};

KdTreeGather::KdTreeGather(std::span<const float> xyz, std::size_t leafSize) : mImpl(new Impl) {
    mImpl->cloud.xyz = xyz;
    const double t0 = now();
    mImpl->tree = std::make_unique<Tree>(3, mImpl->cloud,
                                         nanoflann::KDTreeSingleIndexAdaptorParams(leafSize));
    mImpl->buildSeconds = now() - t0;
}

KdTreeGather::~KdTreeGather() = default;

double KdTreeGather::buildSeconds() const noexcept {
    return mImpl->buildSeconds;
}

double KdTreeGather::gather(const plume::kernels::KdeBlocks& activeSet,
                            const plume::kernels::KdeSettings& s,
                            plume::kernels::KdeBlocks& out) const {
    using plume::kernels::KdeBlocks;
    constexpr std::size_t V = KdeBlocks::kVoxels;
    const std::size_t nb = activeSet.blockCount();
    out = KdeBlocks{};
    out.origins = activeSet.origins;
    out.density.assign(nb * V, 0.0f);
    if (s.gradient) out.gradient.assign(3 * nb * V, 0.0f);
    std::vector<double> blockMax(nb, 0.0);
    std::vector<std::size_t> blockActive(nb, 0);
    const float h = float(s.voxelSize), r2 = float(s.radius * s.radius), invR2 = 1.0f / r2;
    const double gradScale = -6.0 / (s.radius * s.radius);
    const nanoflann::SearchParams params(32, 0.0f, false);

    const double t0 = now();
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, nb, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t b = range.begin(); b != range.end(); ++b) {
                const auto& o = activeSet.origins[b];
                for (std::size_t v = 0; v < V; ++v) {
                    if (!(activeSet.density[b * V + v] > 0)) continue;
                    KernelSum sum{mImpl->cloud.xyz.data(),
                                  h * float(o[0] + int(v >> 6)),
                                  h * float(o[1] + int((v >> 3) & 7)),
                                  h * float(o[2] + int(v & 7)),
                                  r2,
                                  invR2,
                                  s.gradient};
                    const float query[3] = {sum.px, sum.py, sum.pz};
                    mImpl->tree->findNeighbors(sum, query, params);
                    out.density[b * V + v] = float(sum.rho);
                    if (sum.rho > 0) ++blockActive[b], blockMax[b] = std::max(blockMax[b], sum.rho);
                    if (s.gradient) {
                        float* g = out.gradient.data() + 3 * (b * V + v);
                        g[0] = float(gradScale * sum.gx), g[1] = float(gradScale * sum.gy),
                        g[2] = float(gradScale * sum.gz);
                    }
                }
            }
        });
    const double t = now() - t0;
    for (std::size_t b = 0; b < nb; ++b)
        out.activeVoxels += blockActive[b], out.maxDensity = std::max(out.maxDensity, blockMax[b]);
    return t;
}

}  // namespace plume::bench
