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
    EXPECT_EQ(plan.seedVolumeFrom, "first step's bounding box");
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
    EXPECT_DOUBLE_EQ(std::round(plan.frameOrigin[0] / plan.voxelSize) * plan.voxelSize, plan.frameOrigin[0]);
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
