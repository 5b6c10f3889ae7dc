// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "plume/Check.h"
#include "plume/Error.h"
#include "plume/kernels/Kde.h"

namespace plume::kernels {

double kernelRadius(double seedVolume, std::size_t count, double k) noexcept {
    if (!(seedVolume > 0) || count == 0 || !std::isfinite(seedVolume)) return 0.0;
    return k * std::cbrt(3.0 * seedVolume / (4.0 * std::numbers::pi * static_cast<double>(count)));
}

double kernelIntegral(double radius) noexcept {
    return 64.0 * std::numbers::pi * radius * radius * radius / 315.0;
}

void densityAtPoints(std::span<const double> particles, double radius,
                     std::span<const double> points, std::span<double> density,
                     std::span<double> gradient) {
    const std::size_t m = points.size() / 3;
    PLUME_CHECK_EQ(density.size(), m);
    if (!gradient.empty()) PLUME_CHECK_EQ(gradient.size(), 3 * m);
    const double r2 = radius * radius;
    for (std::size_t p = 0; p < m; ++p) {
        double rho = 0, g[3] = {0, 0, 0};
        for (std::size_t i = 0; i + 2 < particles.size(); i += 3) {
            const double d[3] = {points[3 * p] - particles[i], points[3 * p + 1] - particles[i + 1],
                                 points[3 * p + 2] - particles[i + 2]};
            const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if (d2 > r2) continue;
            const double q = 1.0 - d2 / r2;
            rho += q * q * q;
            for (int c = 0; c < 3; ++c) g[c] += -6.0 / r2 * q * q * d[c];
        }
        density[p] = rho;
        if (!gradient.empty())
            for (int c = 0; c < 3; ++c) gradient[3 * p + std::size_t(c)] = g[c];
    }
}

float KdeBlocks::densityAt(std::int32_t i, std::int32_t j, std::int32_t k) const noexcept {
    const std::array<std::int32_t, 3> o = {i & ~(kDim - 1), j & ~(kDim - 1), k & ~(kDim - 1)};
    for (std::size_t b = 0; b < origins.size(); ++b)
        if (origins[b] == o)
            return density[b * kVoxels +
                           std::size_t(((i - o[0]) << 6) | ((j - o[1]) << 3) | (k - o[2]))];
    return 0.0f;
}

void KdeBlocks::sortBlocks() {
    std::vector<std::size_t> order(origins.size());
    for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return origins[a] < origins[b]; });
    KdeBlocks sorted;
    sorted.maxDensity = maxDensity;
    sorted.activeVoxels = activeVoxels;
    const std::size_t g = gradient.empty() ? 0 : 3 * kVoxels;
    for (std::size_t b : order) {
        sorted.origins.push_back(origins[b]);
        sorted.density.insert(sorted.density.end(), density.begin() + std::ptrdiff_t(b * kVoxels),
                              density.begin() + std::ptrdiff_t((b + 1) * kVoxels));
        if (g)
            sorted.gradient.insert(sorted.gradient.end(), gradient.begin() + std::ptrdiff_t(b * g),
                                   gradient.begin() + std::ptrdiff_t((b + 1) * g));
    }
    *this = std::move(sorted);
}

KdeBlocks bakeReference(std::span<const double> particles, const KdeSettings& s) {
    if (!(s.radius > 0) || !(s.voxelSize > 0))
        throw plume::Error("bakeReference: radius and voxel size must be positive");
    struct Block {
        std::array<double, KdeBlocks::kVoxels> rho{};
        std::array<double, 3 * KdeBlocks::kVoxels> grad{};
    };
    std::map<std::array<std::int32_t, 3>, Block> blocks;
    const double h = s.voxelSize, r2 = s.radius * s.radius;
    for (std::size_t i = 0; i + 2 < particles.size(); i += 3) {
        const double p[3] = {particles[i], particles[i + 1], particles[i + 2]};
        std::int32_t lo[3], hi[3];
        for (int c = 0; c < 3; ++c) {
            lo[c] = static_cast<std::int32_t>(std::ceil((p[c] - s.radius) / h));
            hi[c] = static_cast<std::int32_t>(std::floor((p[c] + s.radius) / h));
        }
        for (std::int32_t x = lo[0]; x <= hi[0]; ++x)
            for (std::int32_t y = lo[1]; y <= hi[1]; ++y)
                for (std::int32_t z = lo[2]; z <= hi[2]; ++z) {
                    const double d[3] = {x * h - p[0], y * h - p[1], z * h - p[2]};
                    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if (d2 >= r2) continue;  // the kernel is 0 at distance r
                    const double q = 1.0 - d2 / r2;
                    Block& b = blocks[{x & ~7, y & ~7, z & ~7}];
                    const std::size_t v = std::size_t(((x & 7) << 6) | ((y & 7) << 3) | (z & 7));
                    b.rho[v] += q * q * q;
                    for (int c = 0; c < 3; ++c)
                        b.grad[3 * v + std::size_t(c)] += -6.0 / r2 * q * q * d[c];
                }
    }
    KdeBlocks out;
    for (const auto& [origin, b] : blocks) {
        out.origins.push_back(origin);
        for (double v : b.rho) {
            out.density.push_back(static_cast<float>(v));
            if (v > 0) ++out.activeVoxels;
            out.maxDensity = std::max(out.maxDensity, v);
        }
        if (s.gradient)
            for (double g : b.grad) out.gradient.push_back(static_cast<float>(g));
    }
    return out;
}

}  // namespace plume::kernels
