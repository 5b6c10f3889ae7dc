// SPDX-License-Identifier: MIT
// Every grid backend against the float64 reference: |drho| <= 1e-5 max rho and
// |dgrad| <= 1e-4 max |grad|, block for block.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include "plume/kernels/Kde.h"

using namespace plume::kernels;

namespace {

// Compares voxel by voxel over the union of both grids' blocks (a missing block reads 0).
// Voxels at distance ~r hold ~1e-20 and may be active in one grid and not in the other
// (float vs double rounding of |p - p_i| at r, e.g. a particle exactly 6 voxels from a
// voxel centre): counts agree to 0.1 % or 16 voxels.
void expectSameGrid(const KdeBlocks& got, const KdeBlocks& ref, bool gradient, const char* what) {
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
}

std::vector<double> toDouble(const std::vector<float>& f) { return {f.begin(), f.end()}; }

}  // namespace

TEST(KdeBackends, BinnedMatchesTheReferenceOnARandomCloud) {
    std::mt19937 rng(7);
    std::normal_distribution<float> n(0.0f, 0.3f);
    std::vector<float> xyz(3 * 3000);
    for (float& v : xyz) v = n(rng);
    for (double h : {0.25, 0.125}) {
        const KdeSettings s{0.2, 0.2 * h, true};
        expectSameGrid(bakeBinned(xyz, s), bakeReference(toDouble(xyz), s), true, "random cloud");
    }
}

TEST(KdeBackends, BinnedMatchesTheReferenceOnALatticeAndOneParticle) {
    std::vector<float> lattice;
    for (int x = 0; x < 12; ++x)
        for (int y = 0; y < 12; ++y)
            for (int z = 0; z < 12; ++z) lattice.insert(lattice.end(), {x * 0.1f, y * 0.1f, z * 0.1f});
    const KdeSettings s{0.3, 0.05, true};
    expectSameGrid(bakeBinned(lattice, s), bakeReference(toDouble(lattice), s), true, "lattice");
    const std::vector<float> one = {0.4f, -0.7f, 1.3f};
    expectSameGrid(bakeBinned(one, s), bakeReference(toDouble(one), s), true, "one particle");
}

TEST(KdeBackends, ParticlesOnBlockBoundariesAndCoincidentParticles) {
    const double h = 0.1;
    // Exactly on block corners and faces (multiples of 8 h), and negative coordinates.
    std::vector<float> edge = {0.0f, 0.0f, 0.0f, 0.8f, 0.0f, 0.0f, -0.8f, 0.8f, -1.6f, 0.8f, 0.8f, 0.8f};
    const KdeSettings s{0.35, h, true};
    expectSameGrid(bakeBinned(edge, s), bakeReference(toDouble(edge), s), true, "block boundaries");
    std::vector<float> same(3 * 20000, 0.123f);
    const KdeBlocks many = bakeBinned(same, {0.35, h, false});
    const double d = double(0.123f) - 0.1;
    const double expected = 20000 * std::pow(1 - 3 * d * d / (0.35 * 0.35), 3);
    EXPECT_NEAR(many.maxDensity, expected, 1e-5 * expected);  // 20,000 terms summed in one voxel
}

TEST(KdeBackends, RadiusBelowOneVoxelStillConservesTheIntegral) {
    // r = 0.6 h: a handful of voxels per particle; the sum over voxels * h^3 still
    // approximates N * 64 pi r^3 / 315 on average over random sub-voxel positions.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 10.0f);
    std::vector<float> xyz(3 * 20000);
    for (float& v : xyz) v = u(rng);
    const double h = 0.1, r = 0.6 * h;
    const KdeBlocks b = bakeBinned(xyz, {r, h, false});
    double sum = 0;
    for (float v : b.density) sum += v;
    EXPECT_NEAR(sum * h * h * h / (20000 * kernelIntegral(r)), 1.0, 0.02);
    for (float v : b.density) ASSERT_TRUE(std::isfinite(v));
}

TEST(KdeBackends, EmptyInputAndUnplaceableParticles) {
    const KdeBlocks empty = bakeBinned({}, {0.1, 0.01, true});
    EXPECT_EQ(empty.blockCount(), 0u);
    EXPECT_EQ(empty.maxDensity, 0.0);
    std::size_t skipped = 0;
    const std::vector<float> far = {0.0f, 0.0f, 0.0f, 3e30f, 0.0f, 0.0f};
    const KdeBlocks b = bakeBinned(far, {0.1, 0.01, false}, &skipped);
    EXPECT_EQ(skipped, 1u);
    EXPECT_NEAR(b.maxDensity, 1.0, 1e-12);
}
