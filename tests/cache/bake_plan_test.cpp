// SPDX-License-Identifier: MIT
// From a dataset to the bake's parameters: the radius rule and its sources, the voxel rule,
// the grid frame, and step coordinates in that frame (exact at large offsets).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/H5PartWriter.h"
#include "plume/kernels/Bake.h"
#include "plume/kernels/Kde.h"

using namespace plume;

namespace {

std::string writeCloud(const test::TempDir& dir, const std::vector<double>& xyz,
                       std::optional<double> seedVolume, bool emptyFirst = false) {
    const std::string path = dir.file("cloud.h5part");
    ingest::H5PartWriter w(path);
    if (seedVolume) w.setFileAttribute("SeedVolume", *seedVolume);
    std::size_t s = 0;
    if (emptyFirst) w.writeStep(s++, 0.0, std::span<const double>(), {});
    w.writeStep(s++, 1.0, std::span<const double>(xyz), {});
    w.commit();
    return path;
}

std::vector<double> cube(double lo, double size, int n) {  // n^3 lattice points
    std::vector<double> xyz;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
                for (int c : {i, j, k}) xyz.push_back(lo + size * c / (n - 1));
    return xyz;
}

}  // namespace

TEST(BakePlan, RadiusFromTheFilesSeedVolume) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 5), 2.0));
    const auto plan = ingest::planBake(ds);
    EXPECT_EQ(plan.seedVolumeFrom, "file");
    EXPECT_EQ(plan.seedCount, 125u);
    EXPECT_DOUBLE_EQ(plan.radius, kernels::kernelRadius(2.0, 125, 12.0));
    EXPECT_DOUBLE_EQ(plan.voxelSize, plan.radius / 4);
    EXPECT_TRUE(plan.warnings.empty());
}

TEST(BakePlan, UserRegionsOverrideTheFile) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 5), 2.0));
    ingest::BakePlanOptions o;
    o.k = 8;
    o.seedRegion = ingest::SeedRegion::parse("sphere:0,0,0,0.5");
    auto plan = ingest::planBake(ds, o);
    EXPECT_NEAR(plan.seedVolume, 4.0 / 3.0 * std::numbers::pi * 0.125, 1e-15);
    EXPECT_DOUBLE_EQ(plan.radius, kernels::kernelRadius(plan.seedVolume, 125, 8.0));
    o.seedRegion = ingest::SeedRegion::parse("box:0,0,0,2,1,0.5");
    EXPECT_DOUBLE_EQ(ingest::planBake(ds, o).seedVolume, 1.0);
    o.seedRegion = ingest::SeedRegion::parse("0.25");
    EXPECT_DOUBLE_EQ(ingest::planBake(ds, o).seedVolume, 0.25);
    o.voxelSize = 0.01;
    EXPECT_DOUBLE_EQ(ingest::planBake(ds, o).voxelSize, 0.01);
    o.radius = 0.3;
    plan = ingest::planBake(ds, o);
    EXPECT_DOUBLE_EQ(plan.radius, 0.3);
    EXPECT_EQ(plan.seedVolumeFrom, "radius given");
}

TEST(BakePlan, BadRegionsAndKnobsAreClearErrors) {
    for (const char* bad : {"", "-1", "0", "nan", "inf", "box:0,0,0,1,1", "box:0,0,0,1,1,x",
                            "sphere:0,0,0", "sphere:0,0,0,0", "cylinder:1", "1e400", "2 m3"}) {
        SCOPED_TRACE(bad);
        try {
            ingest::SeedRegion::parse(bad);
            ADD_FAILURE() << "accepted";
        } catch (const plume::Error& e) {
            EXPECT_NE(std::string(e.what()).find("--seed-volume"), std::string::npos) << e.what();
        }
    }
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 3), 1.0));
    EXPECT_THROW(ingest::planBake(ds, {.k = 0}), plume::Error);
    EXPECT_THROW(ingest::planBake(ds, {.k = std::nan("")}), plume::Error);
    EXPECT_THROW(ingest::planBake(ds, {.voxelSize = -1.0}), plume::Error);
    EXPECT_THROW(ingest::planBake(ds, {.radius = 0.0}), plume::Error);
}

TEST(BakePlan, WithoutASeedVolumeTheBoundingBoxStandsInWithAWarning) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(-1, 2, 5), std::nullopt));
    const auto plan = ingest::planBake(ds);
    EXPECT_EQ(plan.seedVolumeFrom, "first step's extent");
    EXPECT_NEAR(plan.seedVolume, 8.0, 1e-12);
    ASSERT_EQ(plan.warnings.size(), 1u);
    EXPECT_NE(plan.warnings[0].find("24%"), std::string::npos);
}

TEST(BakePlan, AFlatFirstStepNeedsASeedVolume) {
    test::TempDir dir;
    std::vector<double> flat;
    for (int i = 0; i < 10; ++i) flat.insert(flat.end(), {double(i), double(i % 3), 0.0});
    const auto ds = ingest::Dataset::open(writeCloud(dir, flat, std::nullopt));
    try {
        ingest::planBake(ds);
        ADD_FAILURE() << "a flat step gave a radius";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find("--seed-volume"), std::string::npos) << e.what();
    }
    EXPECT_GT(ingest::planBake(ds, {.seedRegion = ingest::SeedRegion::parse("3")}).radius, 0.0);
}

TEST(BakePlan, AnEmptyFirstStepUsesTheFirstWithParticles) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 4), 1.0, true));
    const auto plan = ingest::planBake(ds);
    EXPECT_EQ(plan.seedCount, 64u);
    ASSERT_EQ(plan.warnings.size(), 1u);
    EXPECT_NE(plan.warnings[0].find("step 1"), std::string::npos);
}

TEST(BakePlan, HugeOffsetsWithTinyExtentsStayExactInTheFrame) {
    // A cloud 1e-3 wide at 1e8: the frame origin sits at its centre on the voxel lattice,
    // and the coordinates handed to the backends are small and exact to float precision.
    test::TempDir dir;
    const double base = 1e8;
    const auto lattice = cube(base, 1e-3, 6);
    const auto ds = ingest::Dataset::open(writeCloud(dir, lattice, 1e-9));
    const auto plan = ingest::planBake(ds);
    EXPECT_NEAR(plan.frameOrigin[0], base + 5e-4, plan.voxelSize);
    EXPECT_DOUBLE_EQ(std::round(plan.frameOrigin[0] / plan.voxelSize) * plan.voxelSize,
                     plan.frameOrigin[0]);
    const auto step = ds.readStep(0);
    std::vector<float> xyz;
    ingest::bakeInput(step, plan, xyz);
    ASSERT_EQ(xyz.size(), lattice.size());
    for (std::size_t i = 0; i < xyz.size(); ++i) {
        const double want = lattice[i] - plan.frameOrigin[i % 3];
        ASSERT_NEAR(double(xyz[i]), want, 1e-6 * plan.voxelSize + 1e-12) << i;
        ASSERT_LT(std::abs(xyz[i]), 1e-3f);
    }
}

TEST(BakePlan, AVoxelLargerThanTheRadiusWarns) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 4), 1.0));
    const auto plan = ingest::planBake(ds, {.voxelSize = 10.0});
    ASSERT_FALSE(plan.warnings.empty());
    EXPECT_NE(plan.warnings.back().find("undersampled"), std::string::npos);
}

TEST(BakePlan, ARunawayParticleDoesNotSetTheRadiusOrTheFrame) {
    // One particle at 1e6 among 200 in the unit cube: the bounding box made r = 1.27e6.
    test::TempDir dir;
    auto xyz = cube(0, 1, 6);  // 216 lattice points
    xyz.insert(xyz.end(), {1e6, 0.5, 0.5});
    const auto ds = ingest::Dataset::open(writeCloud(dir, xyz, std::nullopt));
    const auto plan = ingest::planBake(ds);
    EXPECT_EQ(plan.seedVolumeFrom, "first step's extent");
    // The side the outlier lies beyond is a float offset from the origin: exact to 1e-7.
    EXPECT_NEAR(plan.seedVolume, 1.0, 1e-7);
    EXPECT_NEAR(plan.radius, kernels::kernelRadius(1.0, 217, 12.0), 1e-7);
    EXPECT_EQ(plan.extent.outliers, 1u);
    EXPECT_NEAR(plan.frameOrigin[0], 0.5, plan.voxelSize);
    bool named = false;
    for (const auto& w : plan.warnings)
        named = named || w.find("1 particle of 217 (row 216)") != std::string::npos;
    EXPECT_TRUE(named) << "the outlier is named in a warning";
    // Without outliers the extent is the bounding box, and nothing changes.
    const auto clean = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 6), std::nullopt));
    EXPECT_EQ(ingest::planBake(clean).extent.box.hi, clean.firstStepBounds().hi);
}

TEST(BakePlan, DegenerateScalesNameTheValueAndTheFlag) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 5), 1.0));
    auto refused = [&](const ingest::BakePlanOptions& o, const std::vector<std::string>& says) {
        try {
            ingest::planBake(ds, o);
            ADD_FAILURE() << "accepted: " << says[0];
        } catch (const plume::Error& e) {
            for (const std::string& s : says)
                EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << e.what();
        }
    };
    refused({.k = 1e-30}, {"radius rule gives r = ", "raise --k"});
    refused({.radius = 1e-30}, {"h = r/4 = 2.5e-31", "--radius"});
    refused({.radius = 4e-324}, {"--radius", "denormal"});
    refused({.radius = INFINITY}, {"--radius inf", "not finite"});
    refused({.voxelSize = 1e-9}, {"voxels of h = 1e-09", "coarsen --voxel"});
    refused({.voxelSize = 1e-320}, {"--voxel", "denormal"});
    refused({.seedRegion = ingest::SeedRegion::parse("1e-300")}, {"user (1e-300)", "raise --k"});
    refused({.voxelsPerRadius = 1e40}, {"h = r/1e+40", "below 1e-30"});
    // A recorded seeding volume that is denormal, and an extent that is.
    const auto bad = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 5), 1e-310));
    EXPECT_THROW(ingest::planBake(bad), plume::Error);
    test::TempDir dir2;
    const auto tiny = ingest::Dataset::open(writeCloud(dir2, cube(0, 1e-310, 7), std::nullopt));
    try {
        ingest::planBake(tiny);
        ADD_FAILURE() << "a denormal extent gave a radius";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no usable volume"), std::string::npos) << e.what();
    }
}

TEST(BakePlan, TheGridIsBoundedBeforeTheBake) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, cube(0, 1, 5), 1.0));
    // The bound holds: the binned bake's blocks never exceed it, at coarse and fine voxels.
    const auto step = ds.readStep(0);
    for (double perRadius : {4.0, 16.0}) {
        const auto plan = ingest::planBake(ds, {.voxelsPerRadius = perRadius});
        std::vector<float> xyz;
        ingest::bakeInput(step, plan, xyz);
        const auto blocks = kernels::bakeBinned(xyz, plan.settings(false));
        EXPECT_GT(plan.estimate.blocks, 0.0);
        EXPECT_LE(double(blocks.blockCount()), plan.estimate.blocks) << perRadius;
        EXPECT_LE(plan.estimate.blocks, 30.0 * double(blocks.blockCount())) << "a useful bound";
    }
    // r/128 beyond a 64 MiB limit is refused with the figure; r/64 and finer warn of the cost.
    try {
        ingest::planBake(ds, {.voxelsPerRadius = 128, .maxGridBytes = 64.0 * 1024 * 1024});
        ADD_FAILURE() << "r/128 accepted";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find("more than the limit of 64.00 MiB: raise --max-grid"),
                  std::string::npos)
            << e.what();
    }
    const auto fine = ingest::planBake(ds, {.voxelsPerRadius = 64});
    ASSERT_FALSE(fine.warnings.empty());
    EXPECT_NE(fine.warnings.back().find("h = r/64: fine voxels cost"), std::string::npos)
        << fine.warnings.back();
    // The limit travels to every step's bake: a tiny one refuses before allocating.
    auto plan = ingest::planBake(ds, {.maxGridBytes = 1e6});
    plan.maxGridBytes = 1000;
    std::vector<float> xyz;
    ingest::bakeInput(step, plan, xyz);
    EXPECT_THROW(kernels::bake(kernels::Backend::Tbb, xyz, plan.settings(true)), plume::Error);
    EXPECT_THROW(kernels::bake(kernels::Backend::Reference, xyz, plan.settings(true)),
                 plume::Error);
}
