// SPDX-License-Identifier: MIT
// Blocks to OpenVDB grids and back: names, classes, transform, metadata, sparsity.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "plume/kernels/VdbGrids.h"

using namespace plume::kernels;

TEST(VdbGrids, RoundTripKeepsValuesFrameAndMetadata) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    std::vector<float> xyz(3 * 300);
    for (float& v : xyz) v = u(rng);
    const KdeSettings s{0.12, 0.03, true};
    KdeBlocks blocks = bakeBinned(xyz, s);
    const GridFrame frame{{1e8, -2.5, 0.125}, 0.03};
    BakeMetadata meta;
    meta.step = 7, meta.time = 1.5, meta.radius = 0.12, meta.k = 12, meta.voxelSize = 0.03;
    meta.maxDensity = blocks.maxDensity, meta.particles = 300, meta.version = "x", meta.source = "src";
    const auto d = toDensityGrid(blocks, frame, meta);
    const auto g = toGradientGrid(blocks, frame, meta);
    EXPECT_EQ(d->getName(), "density");
    EXPECT_EQ(g->getName(), "gradient");
    EXPECT_EQ(d->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(d->activeVoxelCount(), openvdb::Index64(blocks.activeVoxels));
    EXPECT_EQ(g->activeVoxelCount(), openvdb::Index64(blocks.activeVoxels));
    // Voxel (i, j, k) is at origin + (i, j, k) h.
    const openvdb::Vec3d w = d->transform().indexToWorld(openvdb::Coord(2, -3, 4));
    EXPECT_DOUBLE_EQ(w.x(), 1e8 + 2 * 0.03);
    EXPECT_DOUBLE_EQ(w.y(), -2.5 - 3 * 0.03);
    EXPECT_DOUBLE_EQ(w.z(), 0.125 + 4 * 0.03);
    const BakeMetadata m = metadataOf(*d);
    EXPECT_EQ(m.step, 7);
    EXPECT_EQ(m.time, 1.5);
    EXPECT_EQ(m.maxDensity, blocks.maxDensity);
    EXPECT_EQ(m.particles, 300u);
    EXPECT_EQ(m.source, "src");
    const GridFrame f = frameOf(*d);
    EXPECT_EQ(f.origin, frame.origin);
    EXPECT_EQ(f.voxelSize, frame.voxelSize);

    KdeBlocks back = fromGrids(*d, g.get());
    blocks.sortBlocks(), back.sortBlocks();
    EXPECT_EQ(back.origins, blocks.origins);
    EXPECT_EQ(back.density, blocks.density);
    EXPECT_EQ(back.gradient, blocks.gradient);
    EXPECT_EQ(back.activeVoxels, blocks.activeVoxels);
    EXPECT_EQ(gridChecksum(*d), gridChecksum(*toDensityGrid(back, frame, meta)));
}

TEST(VdbGrids, OnlyVoxelsWithinTheRadiusOfAParticleAreActive) {
    // Two particles: the active set is exactly the voxel centres closer than r to one of them.
    const std::vector<float> xyz = {0.0f, 0.0f, 0.0f, 0.31f, 0.02f, -0.05f};
    const double r = 0.1, h = 0.02;
    const auto d = toDensityGrid(bakeBinned(xyz, {r, h, false}), {{0, 0, 0}, h}, {});
    std::set<openvdb::Coord> expected;
    for (int i = -30; i <= 30; ++i)
        for (int j = -30; j <= 30; ++j)
            for (int k = -30; k <= 30; ++k)
                for (int p = 0; p < 2; ++p) {
                    const double dx = i * h - xyz[3 * p], dy = j * h - xyz[3 * p + 1], dz = k * h - xyz[3 * p + 2];
                    if (dx * dx + dy * dy + dz * dz < r * r * (1 - 1e-6)) expected.insert({i, j, k});
                }
    std::set<openvdb::Coord> active;
    for (auto it = d->cbeginValueOn(); it; ++it) {
        active.insert(it.getCoord());
        EXPECT_GT(*it, 0.0f);
    }
    for (const auto& c : expected) EXPECT_TRUE(active.count(c)) << c;
    EXPECT_LE(active.size(), expected.size() + 8);  // at most a few centres at d ~ r (float rounding)
}

TEST(VdbGrids, AnEmptyBakeIsAnEmptyGrid) {
    const auto d = toDensityGrid({}, {{0, 0, 0}, 1.0}, {});
    EXPECT_TRUE(d->empty());
    EXPECT_THROW(toDensityGrid({}, {{0, 0, 0}, 0.0}, {}), std::exception);
    EXPECT_THROW(toGradientGrid(bakeBinned(std::vector<float>{0, 0, 0}, {1.0, 0.5, false}), {{0, 0, 0}, 0.5}, {}),
                 std::exception);
}
