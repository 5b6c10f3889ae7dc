// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "TestFiles.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"
#include "plume/ingest/H5PartWriter.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::TempDir;

namespace {

std::vector<double> line(std::size_t n, double x0) {
    std::vector<double> xyz;
    for (std::size_t i = 0; i < n; ++i) xyz.insert(xyz.end(), {x0 + double(i), 2.0 * i, -1.0});
    return xyz;
}

bool contains(const std::vector<std::string>& lines, const std::string& what) {
    for (const std::string& l : lines)
        if (l.find(what) != std::string::npos) return true;
    return false;
}

}  // namespace

TEST(H5Part, StepsInNumericOrderWhateverThePaddingAndGaps) {
    TempDir dir;
    const std::string path = dir.file("order.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#10", line(3, 10), 1.0);
        plume::test::addH5PartStep(b, "/Step#002", line(3, 2), 0.2);
        plume::test::addH5PartStep(b, "/Step#1", line(3, 1), 0.1);
        plume::test::addH5PartStep(b, "/Step#0007", line(3, 7), 0.7);
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.layout(), "H5Part");
    ASSERT_EQ(ds.stepCount(), 4u);
    const double times[] = {0.1, 0.2, 0.7, 1.0};
    const char* groups[] = {"/Step#1", "/Step#002", "/Step#0007", "/Step#10"};
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_DOUBLE_EQ(ds.step(i).time, times[i]);
        EXPECT_TRUE(ds.step(i).timeFromFile);
        EXPECT_EQ(ds.step(i).location, groups[i]);
    }
    EXPECT_DOUBLE_EQ(ds.readStep(3).position(0).x, 10.0);
}

TEST(H5Part, CoordinateNamesAreCaseInsensitiveAndCoordsNIsAccepted) {
    TempDir dir;
    const std::string path = dir.file("names.h5part");
    {
        H5Builder b(path);
        b.group("/Step#0");
        b.floats("/Step#0/Coords_0", {1, 2}).floats("/Step#0/COORDS_1", {3, 4});
        b.floats("/Step#0/coords_2", {5, 6});
        b.group("/Step#1");
        b.floats("/Step#1/X", {1}).floats("/Step#1/Y", {2}).floats("/Step#1/z", {3});
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 2u);
    const ParticleStep s0 = ds.readStep(0);
    ASSERT_EQ(s0.count(), 2u);
    EXPECT_DOUBLE_EQ(s0.position(1).x, 2.0);
    EXPECT_DOUBLE_EQ(s0.position(1).y, 4.0);
    EXPECT_DOUBLE_EQ(s0.position(1).z, 6.0);
    EXPECT_DOUBLE_EQ(ds.readStep(1).position(0).z, 3.0);
    // No TimeValue: the index stands in, and the user is told.
    EXPECT_FALSE(ds.step(1).timeFromFile);
    EXPECT_DOUBLE_EQ(ds.step(1).time, 1.0);
    EXPECT_TRUE(contains(ds.warnings(), "TimeValue"));
}

TEST(H5Part, VectorPartsAreJoinedOnlyWhenComplete) {
    TempDir dir;
    const std::string path = dir.file("vectors.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", line(2, 0), 0);
        b.floats("/Step#0/velocity_0", {1, 2}).floats("/Step#0/velocity_1", {3, 4});
        b.floats("/Step#0/velocity_2", {5, 6});
        b.floats("/Step#0/part_0", {7, 8}).floats("/Step#0/part_2", {9, 10});
        b.doubles("/Step#0/mass", {0.5, 0.25});
    }
    const Dataset ds = Dataset::open(path);
    std::vector<std::string> names;
    for (const AttributeInfo& a : ds.attributes()) names.push_back(a.name);
    EXPECT_EQ(names, (std::vector<std::string>{"mass", "part_0", "part_2", "velocity"}));
    const ParticleStep s = ds.readStep(0, {.allAttributes = true});
    const AttributeData* v = s.attribute("velocity");
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->components, 3);
    EXPECT_EQ(v->values, (std::vector<float>{1, 3, 5, 2, 4, 6}));
    EXPECT_EQ(s.attribute("mass")->values, (std::vector<float>{0.5f, 0.25f}));
}

TEST(H5Part, OnlyRequestedAttributesAreRead) {
    TempDir dir;
    const std::string path = dir.file("req.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", line(2, 0), 0);
        b.floats("/Step#0/a", {1, 2}).floats("/Step#0/b", {3, 4});
    }
    const Dataset ds = Dataset::open(path);
    const ParticleStep none = ds.readStep(0);
    EXPECT_TRUE(none.attributes.empty());
    const ParticleStep justB = ds.readStep(0, {.attributes = {"b"}});
    ASSERT_EQ(justB.attributes.size(), 1u);
    EXPECT_EQ(justB.attributes[0].name, "b");
    try {
        ds.readStep(0, {.attributes = {"nope"}});
        FAIL() << "an unknown attribute must be an error";
    } catch (const IngestError& e) {
        EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("a, b"), std::string::npos) << e.what();
    }
}

TEST(H5Part, PerStepCountsAndDatasetLists) {
    TempDir dir;
    const std::string path = dir.file("varying.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", line(4, 0), 0);
        b.floats("/Step#0/a", {1, 2, 3, 4});
        plume::test::addH5PartStep(b, "/Step#1", line(2, 0), 1);
        b.floats("/Step#1/b", {5, 6});
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.step(0).count, 4u);
    EXPECT_EQ(ds.step(1).count, 2u);
    EXPECT_EQ(ds.step(0).attributeNames, (std::vector<std::string>{"a"}));
    EXPECT_EQ(ds.step(1).attributeNames, (std::vector<std::string>{"b"}));
    EXPECT_EQ(ds.attributes().size(), 2u);
    EXPECT_EQ(ds.readStep(1, {.attributes = {"b"}}).attribute("b")->values,
              (std::vector<float>{5, 6}));
    try {
        ds.readStep(1, {.attributes = {"a"}});
        FAIL();
    } catch (const IngestError& e) {
        EXPECT_EQ(e.step(), std::optional<std::size_t>(1));
        EXPECT_NE(std::string(e.what()).find("(step 1)"), std::string::npos) << e.what();
    }
    // No ids and a changing count: identity by index, with a warning.
    EXPECT_EQ(ds.identity(), Identity::Index);
    EXPECT_TRUE(contains(ds.warnings(), "matched across steps by row"));
    EXPECT_EQ(ds.readStep(1).ids, (std::vector<std::int64_t>{0, 1}));
    EXPECT_FALSE(ds.readStep(1).idsFromFile);
}

TEST(H5Part, IdsGiveIdentity) {
    TempDir dir;
    const std::string path = dir.file("ids.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", line(3, 0), 0);
        b.int64s("/Step#0/id", {7, 5, 9});
        plume::test::addH5PartStep(b, "/Step#1", line(2, 0), 1);
        b.int64s("/Step#1/ID", {9, 7});
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.identity(), Identity::Ids);
    EXPECT_FALSE(contains(ds.warnings(), "matched across steps by row"));
    const ParticleStep s = ds.readStep(1);
    EXPECT_TRUE(s.idsFromFile);
    EXPECT_EQ(s.ids, (std::vector<std::int64_t>{9, 7}));
    for (const AttributeInfo& a : ds.attributes()) EXPECT_NE(a.name, "id");
}

TEST(H5Part, NonFinitePositionsAreDroppedWithTheirIdsAndAttributes) {
    TempDir dir;
    const std::string path = dir.file("nan.h5part");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    {
        H5Builder b(path);
        b.group("/Step#0");
        b.doubles("/Step#0/x", {0, 1, nan, 3, 4, 5});
        b.doubles("/Step#0/y", {0, 0, 0, 0, -inf, 0});
        b.doubles("/Step#0/z", {0, 0, 0, 0, 0, 1e30});  // a runaway, still representable
        b.int64s("/Step#0/id", {10, 11, 12, 13, 14, 15});
        b.floats("/Step#0/speed", {0, 1, 2, 3, 4, 5});
    }
    const Dataset ds = Dataset::open(path);
    const ParticleStep s = ds.readStep(0, {.attributes = {"speed"}});
    EXPECT_EQ(s.count(), 4u);
    EXPECT_EQ(s.droppedNonFinite, 2u);
    EXPECT_EQ(s.ids, (std::vector<std::int64_t>{10, 11, 13, 15}));
    EXPECT_EQ(s.attribute("speed")->values, (std::vector<float>{0, 1, 3, 5}));
    EXPECT_FALSE(s.problem());
    EXPECT_TRUE(contains(s.warnings, "2 particles with a NaN/Inf position dropped"));
    EXPECT_DOUBLE_EQ(s.bounds.hi.z, 1e30);
    // The runaway does not cost the others their precision.
    EXPECT_DOUBLE_EQ(s.position(1).x, 1.0);
    EXPECT_DOUBLE_EQ(s.position(1).z, 0.0);
    for (float f : s.offsets) EXPECT_TRUE(std::isfinite(f));
}

TEST(H5Part, EmptyStepIsAnEmptyStep) {
    TempDir dir;
    const std::string path = dir.file("empty.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", {}, 0);
        plume::test::addH5PartStep(b, "/Step#1", line(1, 0), 1);
    }
    const Dataset ds = Dataset::open(path);
    const ParticleStep s = ds.readStep(0);
    EXPECT_EQ(s.count(), 0u);
    EXPECT_TRUE(s.bounds.empty());
    EXPECT_FALSE(s.problem());
    EXPECT_TRUE(ds.firstStepBounds().empty());
    EXPECT_FALSE(ds.allStepsBounds().empty());
}

TEST(H5Part, StepsLargerThanOneChunkStreamCorrectly) {
    TempDir dir;
    const std::string path = dir.file("big.h5part");
    const std::size_t n = (std::size_t(1) << 20) + 5;
    std::vector<double> xyz(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        xyz[3 * i] = double(i);
        xyz[3 * i + 1] = double(i % 7);
        xyz[3 * i + 2] = 0.5;
    }
    xyz[3 * (n - 2)] = std::numeric_limits<double>::quiet_NaN();  // in the second chunk
    {
        H5PartWriter w(path);
        std::vector<std::int64_t> ids(n);
        for (std::size_t i = 0; i < n; ++i) ids[i] = std::int64_t(i) * 3;
        w.writeStep(0, 0.0, std::span<const double>(xyz), ids);
        w.commit();
    }
    const ParticleStep s = Dataset::open(path).readStep(0);
    ASSERT_EQ(s.count(), n - 1);
    EXPECT_EQ(s.ids.back(), std::int64_t(n - 1) * 3);
    EXPECT_EQ(s.ids[n - 3], std::int64_t(n - 3) * 3);
    EXPECT_DOUBLE_EQ(s.position(n - 2).x, double(n - 1));
    EXPECT_NEAR(s.position(1000).x, 1000.0, 1e-1);
}

TEST(H5Part, WriterRoundTripsAndCommitsAtomically) {
    TempDir dir;
    const std::string path = dir.file("rt.h5part");
    {
        H5PartWriter w(path);
        const std::vector<float> xyz = {1, 2, 3, 4, 5, 6};
        const std::vector<float> v = {1, 0, 0, 0, 1, 0};
        const H5PartWriter::Field fields[] = {{"v", 3, v}};
        w.writeStep(0, 0.5, std::span<const float>(xyz), std::vector<std::int64_t>{4, 2}, fields);
        w.setFileAttribute("SeedVolume", 2.5);
        EXPECT_FALSE(std::filesystem::exists(path)) << "visible before commit";
        w.commit();
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_TRUE(ds.seedVolume());
    EXPECT_DOUBLE_EQ(*ds.seedVolume(), 2.5);
    const ParticleStep s = ds.readStep(0, {.allAttributes = true});
    EXPECT_EQ(s.ids, (std::vector<std::int64_t>{4, 2}));
    EXPECT_EQ(s.attribute("v")->values, (std::vector<float>{1, 0, 0, 0, 1, 0}));
    EXPECT_DOUBLE_EQ(s.position(1).z, 6.0);
    EXPECT_DOUBLE_EQ(ds.step(0).time, 0.5);
    {
        H5PartWriter abandoned(dir.file("never.h5part"));
        abandoned.writeStep(0, 0.0, std::span<const float>(std::vector<float>{1, 2, 3}), {});
    }
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename(), "rt.h5part") << "left behind: " << e.path();
}

TEST(H5Part, ReadingNeverWritesTheSource) {
    TempDir dir;
    const std::string path = dir.file("ro.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", line(5, 0), 0);
        b.floats("/Step#0/a", {1, 2, 3, 4, 5});
    }
    const auto before = plume::test::fileBytes(path);
    const auto mtime = std::filesystem::last_write_time(path);
    {
        const Dataset ds = Dataset::open(path);
        ds.readStep(0, {.allAttributes = true});
        ds.allStepsBounds();
    }
    EXPECT_EQ(plume::test::fileBytes(path), before);
    EXPECT_EQ(std::filesystem::last_write_time(path), mtime);
}

TEST(H5Part, SourceIdentityChangesWhenTheFileChanges) {
    TempDir dir;
    const std::string path = dir.file("id.h5part");
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", line(5, 0), 0);
    }
    const std::string k1 = Dataset::open(path).source().key();
    EXPECT_EQ(Dataset::open(path).source().key(), k1);
    {
        H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", line(6, 0), 0);
    }
    EXPECT_NE(Dataset::open(path).source().key(), k1);
}

TEST(H5Part, ASeedVolumeThatIsNoVolumeIsIgnoredWithAWarning) {
    for (const double bad : {0.0, -2.0, std::numeric_limits<double>::quiet_NaN()}) {
        SCOPED_TRACE(bad);
        TempDir dir;
        const std::string path = dir.file("seed.h5part");
        {
            H5PartWriter w(path);
            w.writeStep(0, 0.0, std::span<const float>(std::vector<float>{0, 0, 0, 1, 1, 1}),
                        std::vector<std::int64_t>{1, 2});
            w.setFileAttribute("SeedVolume", bad);
            w.commit();
        }
        const Dataset ds = Dataset::open(path);
        EXPECT_FALSE(ds.seedVolume());
        bool warned = false;
        for (const std::string& w : ds.warnings())
            warned |=
                w.find("SeedVolume") != std::string::npos && w.find("ignored") != std::string::npos;
        EXPECT_TRUE(warned);
    }
}
