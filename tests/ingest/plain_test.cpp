// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "TestFiles.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::TempDir;

namespace {

OpenOptions plain(PlainLayout layout) {
    OpenOptions o;
    o.plain = std::move(layout);
    return o;
}

// [T][N][3] with value = 100 t + 10 i + c.
std::vector<double> stacked(std::size_t steps, std::size_t n) {
    std::vector<double> v;
    for (std::size_t t = 0; t < steps; ++t)
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t c = 0; c < 3; ++c) v.push_back(100.0 * t + 10.0 * i + c);
    return v;
}

}  // namespace

TEST(Plain, StackedDatasetsWithIdsTimeAndAttributes) {
    TempDir dir;
    const std::string path = dir.file("stacked.h5");
    {
        H5Builder b(path);
        b.doubles("/sim/pos", stacked(3, 4), {3, 4, 3});
        b.int64s("/sim/ids", {0, 1, 2, 3, 3, 2, 1, 0, 1, 0, 3, 2}, {3, 4});
        b.doubles("/sim/t", {0.0, 0.5, 1.0});
        b.floats("/sim/rho", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, {3, 4});
        std::vector<float> vel(3 * 4 * 3, 1.0f);
        vel[3 * 4 * 2 + 3 * 1 + 2] = 9.0f;  // step 2, particle 1, z
        b.floats("/sim/vel", vel, {3, 4, 3});
    }
    const Dataset ds = Dataset::open(
        path,
        plain({"/sim/pos", "/sim/ids", "/sim/t", {{"rho", "/sim/rho"}, {"vel", "/sim/vel"}}}));
    EXPECT_EQ(ds.layout(), "plain");
    ASSERT_EQ(ds.stepCount(), 3u);
    EXPECT_DOUBLE_EQ(ds.step(1).time, 0.5);
    EXPECT_EQ(ds.identity(), Identity::Ids);
    const ParticleStep s = ds.readStep(2, {.allAttributes = true});
    ASSERT_EQ(s.count(), 4u);
    EXPECT_DOUBLE_EQ(s.position(3).x, 230.0);
    EXPECT_DOUBLE_EQ(s.position(3).z, 232.0);
    EXPECT_EQ(s.ids, (std::vector<std::int64_t>{1, 0, 3, 2}));
    EXPECT_EQ(s.attribute("rho")->values, (std::vector<float>{9, 10, 11, 12}));
    EXPECT_EQ(s.attribute("vel")->components, 3);
    EXPECT_FLOAT_EQ(s.attribute("vel")->values[5], 9.0f);
}

TEST(Plain, GroupOfStepsInNaturalOrderWithSharedIds) {
    TempDir dir;
    const std::string path = dir.file("group.h5");
    {
        H5Builder b(path);
        b.doubles("/frames/f10", {10, 0, 0, 11, 0, 0}, {2, 3});
        b.doubles("/frames/f2", {2, 0, 0, 3, 0, 0}, {2, 3});
        b.doubles("/frames/f1", {1, 0, 0, 2, 0, 0}, {2, 3});
        b.int64s("/idlist", {42, 43});
    }
    const Dataset ds = Dataset::open(path, plain({"/frames", "/idlist", "", {}}));
    ASSERT_EQ(ds.stepCount(), 3u);
    EXPECT_EQ(ds.step(0).location, "/frames/f1");
    EXPECT_EQ(ds.step(2).location, "/frames/f10");
    EXPECT_DOUBLE_EQ(ds.readStep(2).position(1).x, 11.0);
    EXPECT_EQ(ds.readStep(1).ids, (std::vector<std::int64_t>{42, 43}));
}

TEST(Plain, SingleStepAndTwoDimensionalPositions) {
    TempDir dir;
    const std::string path = dir.file("one.h5");
    {
        H5Builder b(path);
        b.doubles("/xy", {1, 2, 3, 4, 5, 6}, {3, 2});
    }
    const Dataset ds = Dataset::open(path, plain({"/xy", "", "", {}}));
    ASSERT_EQ(ds.stepCount(), 1u);
    const ParticleStep s = ds.readStep(0);
    ASSERT_EQ(s.count(), 3u);
    EXPECT_DOUBLE_EQ(s.position(2).y, 6.0);
    EXPECT_DOUBLE_EQ(s.position(2).z, 0.0);
    EXPECT_EQ(ds.identity(), Identity::Index);
}

TEST(Plain, PlainLayoutIsNeverDetected) {
    TempDir dir;
    const std::string path = dir.file("nolayout.h5");
    {
        H5Builder b(path);
        b.doubles("/pos", stacked(2, 2), {2, 2, 3});
    }
    try {
        Dataset::open(path);
        FAIL();
    } catch (const IngestError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("no particle layout recognised"), std::string::npos) << msg;
        EXPECT_NE(msg.find("--positions"), std::string::npos) << msg;
        EXPECT_NE(msg.find("pos"), std::string::npos) << "lists what is there: " << msg;
    }
}

TEST(Plain, BadShapesAndPathsAreClearErrors) {
    TempDir dir;
    const std::string path = dir.file("bad.h5");
    {
        H5Builder b(path);
        b.doubles("/pos", stacked(2, 2), {2, 2, 3});
        b.doubles("/pos4", std::vector<double>(16, 0.0), {2, 2, 4});
        b.doubles("/flat", {1, 2, 3});
        b.doubles("/t3", {0, 1, 2});
        b.floats("/short", std::vector<float>(6, 1.0f), {1, 2, 3});
        b.floats("/wrongrows", {1, 2, 3, 4, 5, 6}, {3, 2});  // 3 rows for 2 particles
    }
    auto expectError = [&](PlainLayout layout, const std::string& object, const std::string& what) {
        try {
            Dataset::open(path, plain(std::move(layout)));
            ADD_FAILURE() << "expected an error about " << what;
        } catch (const IngestError& e) {
            EXPECT_EQ(e.object(), object) << e.what();
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    expectError({"/missing", "", "", {}}, "/missing", "no such");
    expectError({"/flat", "", "", {}}, "/flat", "rank 1");
    expectError({"/pos", "", "/t3", {}}, "/t3", "3 values for 2 steps");
    expectError({"/pos", "", "", {{"a", "/short"}}}, "/short", "1 steps, positions have 2");

    const Dataset four = Dataset::open(path, plain({"/pos4", "", "", {}}));
    ASSERT_TRUE(four.step(0).problem);
    EXPECT_THROW(four.readStep(0), IngestError);

    // An attribute with the wrong row count makes those steps unreadable, with the reason.
    const Dataset rows = Dataset::open(path, plain({"/pos", "", "", {{"w", "/wrongrows"}}}));
    ASSERT_TRUE(rows.step(0).problem);
    EXPECT_NE(rows.step(0).problem->find("one row per particle"), std::string::npos);
}
