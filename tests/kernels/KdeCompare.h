// SPDX-License-Identifier: MIT
// Comparison of a grid bake with the float64 reference, shared by the backend tests.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <string>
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
inline GridDifference expectSameGrid(const KdeBlocks& got, const KdeBlocks& ref, bool gradient,
                                     const char* what) {
    EXPECT_NEAR(double(got.activeVoxels), double(ref.activeVoxels),
                std::max(16.0, 1e-3 * double(ref.activeVoxels)))
        << what;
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
            worstRho =
                std::max(worstRho, std::abs(value(got, gi, o, v, -1) - value(ref, ri, o, v, -1)));
            if (gradient)
                for (int c = 0; c < 3; ++c)
                    worstGrad = std::max(
                        worstGrad, std::abs(value(got, gi, o, v, c) - value(ref, ri, o, v, c)));
        }
    EXPECT_LE(worstRho, 1e-5 * ref.maxDensity) << what;
    if (gradient) {
        EXPECT_LE(worstGrad, 1e-4 * maxGrad) << what;
    }
    return {ref.maxDensity > 0 ? worstRho / ref.maxDensity : worstRho,
            maxGrad > 0 ? worstGrad / maxGrad : worstGrad};
}

inline std::vector<double> toDouble(const std::vector<float>& f) {
    return {f.begin(), f.end()};
}

/// Gradient of voxel (i, j, k), 0 when the voxel is in no block.
inline std::array<double, 3> gradientAt(const KdeBlocks& b, std::int32_t i, std::int32_t j,
                                        std::int32_t k) {
    const std::array<std::int32_t, 3> o = {i & ~7, j & ~7, k & ~7};
    for (std::size_t n = 0; n < b.blockCount(); ++n)
        if (b.origins[n] == o) {
            const std::size_t v =
                n * 512 + std::size_t(((i - o[0]) << 6) | ((j - o[1]) << 3) | (k - o[2]));
            return {b.gradient[3 * v], b.gradient[3 * v + 1], b.gradient[3 * v + 2]};
        }
    return {0, 0, 0};
}

/// Checks a backend against the independent float64 values of eq. 1-2 in
/// $PLUME_TEST_DATA/golden/kde_eq1_eq2_eq3.json, on the particles as given and shifted by 1e6.
inline void expectMatchesGolden(
    const std::function<KdeBlocks(std::span<const float>, const KdeSettings&)>& bake) {
    std::ifstream in(std::string(PLUME_TEST_DATA) + "/golden/kde_eq1_eq2_eq3.json");
    ASSERT_TRUE(in) << "missing golden file";
    const auto g = nlohmann::json::parse(in);
    const double r = g["radius"];
    const std::size_t m = g["probes"].size();
    double maxRho = 0, maxGrad = 0;
    for (std::size_t p = 0; p < m; ++p) {
        maxRho = std::max(maxRho, g["density"][p].get<double>());
        for (int c = 0; c < 3; ++c)
            maxGrad = std::max(maxGrad, std::abs(g["gradient"][p][c].get<double>()));
    }
    // Each probe becomes voxel (0, 0, 0) of a grid whose frame origin is the probe: positions
    // are a double origin plus float offsets, as ingest stores them.
    for (double shift : {0.0, 1e6}) {
        double worstRho = 0, worstGrad = 0;
        for (std::size_t p = 0; p < m; ++p) {
            std::array<double, 3> origin;
            for (int c = 0; c < 3; ++c) origin[c] = g["probes"][p][c].get<double>() + shift;
            std::vector<float> offsets;
            for (const auto& row : g["particles"])
                for (int c = 0; c < 3; ++c)
                    offsets.push_back(float(row[c].get<double>() + shift - origin[c]));
            const KdeBlocks b = bake(offsets, {r, r / 4, true});
            EXPECT_NEAR(b.densityAt(0, 0, 0), g["density"][p].get<double>(), 1e-5 * maxRho)
                << "probe " << p << " shift " << shift;
            worstRho =
                std::max(worstRho, std::abs(b.densityAt(0, 0, 0) - g["density"][p].get<double>()));
            const auto grad = gradientAt(b, 0, 0, 0);
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(grad[std::size_t(c)], g["gradient"][p][c].get<double>(), 1e-4 * maxGrad)
                    << "probe " << p << " axis " << c << " shift " << shift;
                worstGrad = std::max(
                    worstGrad, std::abs(grad[std::size_t(c)] - g["gradient"][p][c].get<double>()));
            }
        }
        std::printf(
            "    golden, shift %-25g max |drho| = %.2e max rho, max |dgrad| = %.2e max |grad|\n",
            shift, worstRho / maxRho, worstGrad / maxGrad);
    }
}

}  // namespace plume::kernels::test
