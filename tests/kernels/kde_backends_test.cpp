// SPDX-License-Identifier: MIT
// Every grid backend against the float64 reference: |drho| <= 1e-5 max rho and
// |dgrad| <= 1e-4 max |grad|, block for block.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "KdeCompare.h"
#include "plume/kernels/Kde.h"

using namespace plume::kernels;

using plume::kernels::test::expectMatchesGolden;
using plume::kernels::test::expectSameGrid;
using plume::kernels::test::gradientAt;
using plume::kernels::test::toDouble;

TEST(KdeBackends, BinnedMatchesTheGoldenValuesAsGivenAndShiftedBy1e6) {
    expectMatchesGolden(
        [](std::span<const float> xyz, const KdeSettings& s) { return bakeBinned(xyz, s); });
}

TEST(KdeBackends, BinnedTwoParticlesExactlyRApart) {
    // Each sees only itself at its own centre; the midpoint gets two equal halves.
    const double h = 0.025, r = 0.2;
    const std::vector<float> two = {0.0f, 0.0f, 0.0f, float(r), 0.0f, 0.0f};
    const KdeBlocks b = bakeBinned(two, {r, h, true});
    EXPECT_NEAR(b.densityAt(0, 0, 0), 1.0, 1e-6);
    EXPECT_NEAR(b.densityAt(8, 0, 0), 1.0, 1e-6);
    EXPECT_NEAR(b.densityAt(4, 0, 0), 2 * std::pow(1 - 0.25, 3), 1e-6);
    EXPECT_NEAR(gradientAt(b, 4, 0, 0)[0], 0.0, 1e-4);  // symmetric: the x gradient cancels
    expectSameGrid(b, bakeReference(std::vector<double>(two.begin(), two.end()), {r, h, true}),
                   true, "two particles r apart");
}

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
            for (int z = 0; z < 12; ++z)
                lattice.insert(lattice.end(), {x * 0.1f, y * 0.1f, z * 0.1f});
    const KdeSettings s{0.3, 0.05, true};
    expectSameGrid(bakeBinned(lattice, s), bakeReference(toDouble(lattice), s), true, "lattice");
    const std::vector<float> one = {0.4f, -0.7f, 1.3f};
    expectSameGrid(bakeBinned(one, s), bakeReference(toDouble(one), s), true, "one particle");
}

TEST(KdeBackends, ParticlesOnBlockBoundariesAndCoincidentParticles) {
    const double h = 0.1;
    // Exactly on block corners and faces (multiples of 8 h), and negative coordinates.
    std::vector<float> edge = {0.0f,  0.0f, 0.0f,  0.8f, 0.0f, 0.0f,
                               -0.8f, 0.8f, -1.6f, 0.8f, 0.8f, 0.8f};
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
