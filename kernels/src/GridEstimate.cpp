// SPDX-License-Identifier: MIT
#include "plume/kernels/GridEstimate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plume/kernels/Kde.h"

namespace plume::kernels {

double bytesPerBlock(bool gradient) noexcept {
    // Density (and three gradient components) per voxel, the origin and the per-block stats.
    return double(KdeBlocks::kVoxels) * sizeof(float) * (gradient ? 4.0 : 1.0) + 64.0;
}

GridEstimate estimateGrid(double particles, const std::array<double, 3>& span, double radius,
                          double voxelSize, bool gradient) noexcept {
    GridEstimate e;
    if (!(particles > 0) || !(radius > 0) || !(voxelSize > 0)) return e;
    const double blockSize = KdeBlocks::kDim * voxelSize;
    const double reach = std::ceil(radius / blockSize);  // in blocks, as the binned bake
    const double perBall = std::pow(2.0 * reach + 1.0, 3.0);
    double box = 1.0;
    for (double s : span) {
        const double width = std::max(0.0, std::isfinite(s) ? s : INFINITY);
        e.spanVoxels = std::max(e.spanVoxels, width / voxelSize);
        box *= std::ceil(width / blockSize) + 1.0 + 2.0 * reach;
    }
    const double byCount = particles * perBall;
    e.fromCount = byCount < box;
    e.blocks = std::min(byCount, box);
    e.bytes = e.blocks * bytesPerBlock(gradient);
    return e;
}

}  // namespace plume::kernels
