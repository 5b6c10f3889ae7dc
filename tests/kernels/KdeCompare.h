// SPDX-License-Identifier: MIT
// Comparison of a grid bake with the float64 reference, shared by the backend tests.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "plume/kernels/Kde.h"

namespace plume::kernels::test {

/// Worst differences found by expectSameGrid, relative to the reference's max rho / max |grad|.
struct GridDifference {
    double rho = 0;
    double grad = 0;
};

// Compares voxel by voxel over the union of both grids' blocks (a missing block reads 0):
// |drho| <= 1e-5 max rho and |dgrad| <= 1e-4 max |grad|.
// Voxels at distance ~r hold ~1e-20 and may be active in one grid and not in the other
// (float vs double rounding of |p - p_i| at r, e.g. a particle exactly 6 voxels from a
// voxel centre): counts agree to 0.1 % or 16 voxels.
inline GridDifference expectSameGrid(const KdeBlocks& got, const KdeBlocks& ref, bool gradient, const char* what) {
    EXPECT_NEAR(double(got.activeVoxels), double(ref.activeVoxels),
                std::max(16.0, 1e-3 * double(ref.activeVoxels))) << what;
    EXPECT_NEAR(got.maxDensity, ref.maxDensity, 1e-6 * ref.maxDensity) << what;
    double maxGrad = 0;
    for (float g : ref.gradient) maxGrad = std::max(maxGrad, double(std::abs(g)));
    auto index = [](const KdeBlocks& b) {
        std::map<std::array<std::int32_t, 3>, std::size_t> m;
        for (std::size_t i = 0; i < b.blockCount(); ++i) m[b.origins[i]] = i;
        return m;
    };
    const auto gi = index(got), ri = index(ref);
    std::set<std::array<std::int32_t, 3>> all;
    for (const auto& [o, i] : gi) all.insert(o);
    for (const auto& [o, i] : ri) all.insert(o);
    auto value = [](const KdeBlocks& b, const auto& idx, const std::array<std::int32_t, 3>& o,
                    std::size_t v, int c) -> double {
        const auto it = idx.find(o);
        if (it == idx.end()) return 0.0;
        const std::size_t i = it->second * KdeBlocks::kVoxels + v;
        return c < 0 ? b.density[i] : b.gradient[3 * i + std::size_t(c)];
    };
    double worstRho = 0, worstGrad = 0;
    for (const auto& o : all)
        for (std::size_t v = 0; v < KdeBlocks::kVoxels; ++v) {
            worstRho = std::max(worstRho, std::abs(value(got, gi, o, v, -1) - value(ref, ri, o, v, -1)));
            if (gradient)
                for (int c = 0; c < 3; ++c)
                    worstGrad = std::max(worstGrad, std::abs(value(got, gi, o, v, c) - value(ref, ri, o, v, c)));
        }
    EXPECT_LE(worstRho, 1e-5 * ref.maxDensity) << what;
    if (gradient) {
        EXPECT_LE(worstGrad, 1e-4 * maxGrad) << what;
    }
    return {ref.maxDensity > 0 ? worstRho / ref.maxDensity : worstRho, maxGrad > 0 ? worstGrad / maxGrad : worstGrad};
}

inline std::vector<double> toDouble(const std::vector<float>& f) { return {f.begin(), f.end()}; }

}  // namespace plume::kernels::test
