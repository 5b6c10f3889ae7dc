// SPDX-License-Identifier: MIT
// Blocks to OpenVDB grids and back: names, classes, transform, metadata, sparsity.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "plume/Error.h"
#include "plume/Hash.h"
#include "plume/cache/VdbGrids.h"
#include "plume/kernels/Kde.h"

using namespace plume::kernels;
using namespace plume::cache;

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
    meta.maxDensity = blocks.maxDensity, meta.particles = 300, meta.version = "x",
    meta.source = "src";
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
                    const double dx = i * h - xyz[3 * p], dy = j * h - xyz[3 * p + 1],
                                 dz = k * h - xyz[3 * p + 2];
                    if (dx * dx + dy * dy + dz * dz < r * r * (1 - 1e-6))
                        expected.insert({i, j, k});
                }
    std::set<openvdb::Coord> active;
    for (auto it = d->cbeginValueOn(); it; ++it) {
        active.insert(it.getCoord());
        EXPECT_GT(*it, 0.0f);
    }
    for (const auto& c : expected) EXPECT_TRUE(active.count(c)) << c;
    EXPECT_LE(active.size(),
              expected.size() + 8);  // at most a few centres at d ~ r (float rounding)
}

TEST(VdbGrids, AnEmptyBakeIsAnEmptyGrid) {
    const auto d = toDensityGrid({}, {{0, 0, 0}, 1.0}, {});
    EXPECT_TRUE(d->empty());
    EXPECT_THROW(toDensityGrid({}, {{0, 0, 0}, 0.0}, {}), std::exception);
    EXPECT_THROW(toGradientGrid(bakeBinned(std::vector<float>{0, 0, 0}, {1.0, 0.5, false}),
                                {{0, 0, 0}, 0.5}, {}),
                 std::exception);
}

TEST(VdbGrids, ChecksumCatchesChangedActiveAndInactiveVoxelsAndStillReadsTheFirstFormat) {
    const std::vector<float> xyz = {0.0f, 0.0f, 0.0f, 0.05f, 0.01f, 0.0f};
    const KdeBlocks blocks = bakeBinned(xyz, {0.1, 0.02, true});
    const auto d = toDensityGrid(blocks, {{0, 0, 0}, 0.02}, {});
    const auto g = toGradientGrid(blocks, {{0, 0, 0}, 0.02}, {});
    EXPECT_NO_THROW(verifyChecksum(*d));
    EXPECT_NO_THROW(verifyChecksum(*g));
    EXPECT_TRUE(d->getMetadata<openvdb::StringMetadata>("plume_checksum2"));

    // An active value changed.
    auto active = d->deepCopy();
    auto it = active->tree().beginValueOn();
    it.setValue(*it * 1.5f);
    EXPECT_THROW(verifyChecksum(*active), plume::Error);
    // An inactive voxel's stored value changed (the load copies whole leaf buffers).
    auto inactive = d->deepCopy();
    bool changed = false;
    for (auto leaf = inactive->tree().beginLeaf(); leaf && !changed; ++leaf)
        for (openvdb::Index v = 0; v < 512 && !changed; ++v)
            if (!leaf->isValueOn(v)) leaf->buffer().setValue(v, 7.0f), changed = true;
    ASSERT_TRUE(changed);
    EXPECT_THROW(verifyChecksum(*inactive), plume::Error);
    // No checksum at all.
    auto none = d->deepCopy();
    none->removeMeta("plume_checksum2");
    EXPECT_THROW(verifyChecksum(*none), plume::Error);

    // An entry of the first format: byte-wise FNV-1a over (origin, offset, value) of active voxels,
    // computed here independently, stored as plume_checksum.
    std::uint64_t h = 1469598103934665603ull;
    auto fnv = [&](const void* p, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i)
            h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
    };
    for (auto leaf = d->tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord o = leaf->origin();
        fnv(&o, sizeof o);
        for (auto v = leaf->cbeginValueOn(); v; ++v) {
            const openvdb::Index pos = v.pos();
            const float value = *v;
            fnv(&pos, sizeof pos), fnv(&value, sizeof value);
        }
    }
    auto old = d->deepCopy();
    old->removeMeta("plume_checksum2");
    old->insertMeta("plume_checksum", openvdb::StringMetadata(plume::hex16(h)));
    EXPECT_NO_THROW(verifyChecksum(*old));
    old->insertMeta("plume_checksum", openvdb::StringMetadata(plume::hex16(h + 1)));
    EXPECT_THROW(verifyChecksum(*old), plume::Error);
}

TEST(VdbGrids, LoadZeroesInactiveVoxelsWhateverTheBufferHolds) {
    const std::vector<float> xyz = {0.0f, 0.0f, 0.0f};
    const KdeBlocks blocks = bakeBinned(xyz, {0.1, 0.02, true});
    auto d = toDensityGrid(blocks, {{0, 0, 0}, 0.02}, {});
    for (auto leaf = d->tree().beginLeaf(); leaf; ++leaf)
        for (openvdb::Index v = 0; v < 512; ++v)
            if (!leaf->isValueOn(v)) leaf->buffer().setValue(v, 7.0f);
    const KdeBlocks back = fromGrids(*d, nullptr);
    EXPECT_EQ(back.activeVoxels, blocks.activeVoxels);
    EXPECT_EQ(back.maxDensity, blocks.maxDensity);
    for (float v : back.density) EXPECT_NE(v, 7.0f);
}

TEST(VdbGrids, MicrometreVoxelsRoundTripExactly) {
    // OpenVDB refuses a linear transform below 1.44e-5 ("Non-zero scale values required"):
    // such grids are stored at a power-of-two scale, and frameOf gives the frame back bit for bit.
    const std::vector<float> xyz = {0.0f, 0.0f, 0.0f, 2e-7f, -1e-7f, 3e-7f};
    const KdeSettings s{1.2e-6, 3e-7, true};
    const KdeBlocks blocks = bakeBinned(xyz, s);
    ASSERT_GT(blocks.activeVoxels, 0u);
    for (const GridFrame frame :
         {GridFrame{{1e8, -2.5, 0.125}, 3e-7}, GridFrame{{1e-6, 0, 0}, 1e-29}}) {
        BakeMetadata meta;
        meta.radius = 4 * frame.voxelSize, meta.voxelSize = frame.voxelSize, meta.source = "src";
        const auto d = toDensityGrid(blocks, frame, meta);
        const auto g = toGradientGrid(blocks, frame, meta);
        for (const openvdb::GridBase* grid : {static_cast<const openvdb::GridBase*>(d.get()),
                                              static_cast<const openvdb::GridBase*>(g.get())}) {
            const GridFrame f = frameOf(*grid);
            EXPECT_EQ(f.origin, frame.origin);
            EXPECT_EQ(f.voxelSize, frame.voxelSize);
        }
        verifyChecksum(*d);
        EXPECT_EQ(fromGrids(*d, g.get()).activeVoxels, blocks.activeVoxels);
    }
    // Voxels of ordinary size keep world units in the file.
    const auto d = toDensityGrid(blocks, {{0, 0, 0}, 0.03}, {});
    EXPECT_FALSE(d->getMetadata<openvdb::Int64Metadata>("plume_world_scale_log2"));
    EXPECT_DOUBLE_EQ(d->transform().voxelSize().x(), 0.03);
}
