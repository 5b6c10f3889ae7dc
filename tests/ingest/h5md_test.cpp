// SPDX-License-Identifier: MIT
// H5MD: explicit and fixed-mode step/time, missing or short step/time, particle groups, box
// and image unwrapping, id fill values, 2-D positions and malformed files, written here.
#include <gtest/gtest.h>

#include "TestFiles.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::Storage;
using plume::test::TempDir;

namespace {

void header(H5Builder& b) {
    b.group("/h5md");
    b.attributeArray("/h5md", "version", {1, 1}, H5T_STD_I32LE);
    b.group("/h5md/creator").stringAttribute("/h5md/creator", "name", "plume tests");
}

// A time-dependent element with explicit step and time (none when empty).
void element(H5Builder& b, const std::string& path, const std::vector<double>& value,
             std::vector<hsize_t> dims, hid_t type, const std::vector<double>& steps,
             const std::vector<double>& times, const Storage& storage = {}) {
    b.numbers(path + "/value", value, std::move(dims), type, storage);
    if (!steps.empty()) b.numbers(path + "/step", steps, {}, H5T_STD_I64LE);
    if (!times.empty()) b.numbers(path + "/time", times, {}, H5T_IEEE_F64LE);
}

// T frames of N particles in 3-D: particle i of frame t at (i + 10 t, -i, t).
std::vector<double> frames(std::size_t t, std::size_t n) {
    std::vector<double> v;
    for (std::size_t f = 0; f < t; ++f)
        for (std::size_t i = 0; i < n; ++i)
            v.insert(v.end(), {double(i + 10 * f), -double(i), double(f)});
    return v;
}

bool contains(const std::vector<std::string>& lines, const std::string& what) {
    for (const std::string& l : lines)
        if (l.find(what) != std::string::npos) return true;
    return false;
}

}  // namespace

TEST(H5md, ExplicitStepTimeAndElementsSampledAtOtherSteps) {
    TempDir dir;
    const std::string path = dir.file("explicit.h5");
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/atoms/position", frames(3, 4), {3, 4, 3}, H5T_IEEE_F64LE,
                {0, 10, 20}, {0, 0.5, 1.0});
        std::vector<double> vel(2 * 4 * 3);
        for (std::size_t i = 0; i < vel.size(); ++i) vel[i] = double(i);
        element(b, "/particles/atoms/velocity", vel, {2, 4, 3}, H5T_IEEE_F32LE, {0, 20}, {0, 1.0});
        element(b, "/particles/atoms/energy", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, {3, 4},
                H5T_IEEE_F32LE, {}, {});
        b.hardLink("/particles/atoms/energy/step", "/particles/atoms/position/step");
        b.numbers("/particles/atoms/species", {1, 1, 2, 2}, {}, H5T_STD_I32LE);
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.layout(), "H5MD");
    ASSERT_EQ(ds.stepCount(), 3u);
    EXPECT_DOUBLE_EQ(ds.step(1).time, 0.5);
    EXPECT_TRUE(ds.step(1).timeFromFile);
    EXPECT_EQ(ds.step(2).location, "/particles/atoms/position/value[2]");
    EXPECT_EQ(ds.step(1).attributeNames, (std::vector<std::string>{"energy", "species"}));
    EXPECT_EQ(ds.step(2).attributeNames,
              (std::vector<std::string>{"energy", "species", "velocity"}));
    const ParticleStep s = ds.readStep(2, {.allAttributes = true});
    EXPECT_DOUBLE_EQ(s.position(3).x, 23.0);
    EXPECT_DOUBLE_EQ(s.position(3).z, 2.0);
    EXPECT_EQ(s.attribute("velocity")->values[0], 12.0f);  // frame 1 of velocity = step 20
    EXPECT_EQ(s.attribute("energy")->values, (std::vector<float>{9, 10, 11, 12}));
    EXPECT_EQ(s.attribute("species")->values, (std::vector<float>{1, 1, 2, 2}));
    EXPECT_THROW(ds.readStep(1, {.attributes = {"velocity"}}), IngestError);
    EXPECT_EQ(ds.identity(), Identity::Index);
}

TEST(H5md, FixedModeStepAndTime) {
    TempDir dir;
    const std::string path = dir.file("fixed.h5");
    {
        H5Builder b(path);
        header(b);
        b.numbers("/particles/p/position/value", frames(4, 2), {4, 2, 3}, H5T_IEEE_F32LE);
        b.scalar("/particles/p/position/step", 5, H5T_STD_I64LE);
        b.attribute("/particles/p/position/step", "offset", 100);
        b.scalar("/particles/p/position/time", 0.25);
        b.attribute("/particles/p/position/time", "offset", 1.0);
        b.numbers("/particles/p/mass/value", {1, 2, 3, 4}, {2, 2}, H5T_IEEE_F32LE);
        b.scalar("/particles/p/mass/step", 10, H5T_STD_I64LE);  // every other frame
        b.attribute("/particles/p/mass/step", "offset", 100);
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 4u);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(ds.step(i).time, 1.0 + 0.25 * double(i));
    EXPECT_EQ(ds.step(2).attributeNames, (std::vector<std::string>{"mass"}));  // step 110
    EXPECT_TRUE(ds.step(1).attributeNames.empty());
    EXPECT_EQ(ds.readStep(2, {.attributes = {"mass"}}).attribute("mass")->values,
              (std::vector<float>{3, 4}));
    EXPECT_FLOAT_EQ(float(ds.readStep(3).position(1).x), 31.0f);
}

TEST(H5md, MissingOrShortStepAndTime) {
    TempDir dir;
    const std::string none = dir.file("none.h5"), shorter = dir.file("short.h5");
    {
        H5Builder b(none);
        b.numbers("/particles/all/position/value", frames(3, 2), {3, 2, 3}, H5T_IEEE_F64LE);
    }
    {
        H5Builder b(shorter);
        header(b);
        element(b, "/particles/all/position", frames(3, 2), {3, 2, 3}, H5T_IEEE_F64LE, {0, 1},
                {0, 0.1, 0.2});
    }
    const Dataset a = Dataset::open(none);
    ASSERT_EQ(a.stepCount(), 3u);
    EXPECT_FALSE(a.step(2).timeFromFile);
    EXPECT_DOUBLE_EQ(a.step(2).time, 2.0);
    EXPECT_TRUE(contains(a.warnings(), "no /h5md group"));
    EXPECT_TRUE(contains(a.warnings(), "has no time: the frame index stands in"));
    const Dataset b = Dataset::open(shorter);
    ASSERT_EQ(b.stepCount(), 2u);
    EXPECT_DOUBLE_EQ(b.step(1).time, 0.1);
    EXPECT_TRUE(contains(b.warnings(), "position/step has 2 entries for 3 frames"));
}

TEST(H5md, ParticleGroupsAreListedAndSelected) {
    TempDir dir;
    const std::string path = dir.file("groups.h5");
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/solvent/position", frames(2, 5), {2, 5, 3}, H5T_IEEE_F32LE, {0, 1},
                {0, 1});
        element(b, "/particles/colloid/position", frames(2, 1), {2, 1, 3}, H5T_IEEE_F64LE, {0, 1},
                {0, 1});
        b.group("/particles/notes");  // no position: not a particle group
    }
    const Dataset first = Dataset::open(path);
    EXPECT_EQ(first.step(0).count, 1u);  // "colloid" sorts first
    OpenOptions pick;
    pick.group = "solvent";
    EXPECT_EQ(Dataset::open(path, pick).step(0).count, 5u);
    bool listed = false;
    for (const auto& [k, v] : first.properties())
        listed = listed || (k == "particle groups" && v == "colloid (1), solvent (5)");
    EXPECT_TRUE(listed);
    pick.group = "notes";
    try {
        Dataset::open(path, pick);
        FAIL();
    } catch (const IngestError& e) {
        EXPECT_NE(std::string(e.what()).find(
                      "no particle group 'notes' (the file has: colloid, solvent)"),
                  std::string::npos)
            << e.what();
    }
    pick.group.clear();
    pick.species = "colloid";
    EXPECT_THROW(Dataset::open(path, pick), IngestError) << "--species is openPMD's";
}

TEST(H5md, ImageUnwrapsWithStaticCuboidTriclinicAndTimeDependentBoxes) {
    TempDir dir;
    // Two particles, two frames: wrapped positions inside the box, image counts across it.
    const std::vector<double> pos = {1, 2, 3, 9, 9, 9, 1, 2, 3, 9, 9, 9};
    const std::vector<double> img = {0, 0, 0, 1, -1, 2, 2, 0, 0, -1, 0, 0};
    auto write = [&](const std::string& path, auto&& box) {
        H5Builder b(path);
        header(b);
        element(b, "/particles/a/position", pos, {2, 2, 3}, H5T_IEEE_F32LE, {0, 1}, {0, 1});
        element(b, "/particles/a/image", img, {2, 2, 3}, H5T_STD_I32LE, {0, 1}, {0, 1});
        b.group("/particles/a/box");
        b.attributeArray("/particles/a/box", "dimension", {3}, H5T_STD_I32LE, true);
        b.stringArrayAttribute("/particles/a/box", "boundary",
                               {"periodic", "periodic", "periodic"});
        box(b);
    };
    write(dir.file("cuboid.h5"), [](H5Builder& b) {
        b.doubles("/particles/a/box/edges", {10, 20, 30});
    });
    write(dir.file("triclinic.h5"), [](H5Builder& b) {
        b.doubles("/particles/a/box/edges", {10, 0, 0, 5, 10, 0, 0, 0, 10}, {3, 3});
    });
    write(dir.file("moving.h5"), [](H5Builder& b) {
        element(b, "/particles/a/box/edges", {10, 10, 10, 11, 11, 11}, {2, 3}, H5T_IEEE_F64LE,
                {0, 1}, {0, 1});
    });
    const ParticleStep c = Dataset::open(dir.file("cuboid.h5")).readStep(0);
    EXPECT_DOUBLE_EQ(c.position(1).x, 19.0);
    EXPECT_DOUBLE_EQ(c.position(1).y, -11.0);
    EXPECT_DOUBLE_EQ(c.position(1).z, 69.0);
    const ParticleStep t = Dataset::open(dir.file("triclinic.h5")).readStep(0);
    EXPECT_DOUBLE_EQ(t.position(1).x, 9 + 10 - 5.0);  // + a - b, b = (5, 10, 0)
    EXPECT_DOUBLE_EQ(t.position(1).y, 9 - 10.0);
    EXPECT_DOUBLE_EQ(t.position(1).z, 9 + 20.0);
    const Dataset moving = Dataset::open(dir.file("moving.h5"));
    const ParticleStep m = moving.readStep(1);
    EXPECT_DOUBLE_EQ(m.position(0).x, 1 + 2 * 11.0);
    EXPECT_DOUBLE_EQ(m.position(1).x, 9 - 11.0);
    bool described = false;
    for (const auto& [k, v] : moving.properties())
        described =
            described || (k == "box" && v.find("time-dependent, 2 frames") != std::string::npos);
    EXPECT_TRUE(described);
}

TEST(H5md, ImageWithoutABoxLeavesPositionsWrapped) {
    TempDir dir;
    const std::string path = dir.file("nobox.h5");
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/a/position", {1, 2, 3}, {1, 1, 3}, H5T_IEEE_F64LE, {0}, {0});
        element(b, "/particles/a/image", {1, 1, 1}, {1, 1, 3}, H5T_STD_I32LE, {0}, {0});
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_TRUE(contains(ds.warnings(), "image without box edges"));
    EXPECT_DOUBLE_EQ(ds.readStep(0).position(0).x, 1.0);
}

TEST(H5md, FillValuedIdsMarkRowsThatAreNotParticles) {
    TempDir dir;
    const std::string path = dir.file("fill.h5");
    const Storage gz{{1, 5}, 6, true, -1.0};
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/a/position", frames(3, 5), {3, 5, 3}, H5T_IEEE_F32LE, {0, 1, 2},
                {0, 1, 2}, {{1, 5, 3}, 6, true, {}});
        element(b, "/particles/a/id", {4, 3, 2, 1, 0, 7, -1, 9, -1, 8, -1, -1, -1, -1, -1}, {3, 5},
                H5T_STD_I64LE, {0, 1, 2}, {}, gz);
        element(b, "/particles/a/charge", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14},
                {3, 5}, H5T_IEEE_F32LE, {0, 1, 2}, {});
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.identity(), Identity::Ids);
    EXPECT_EQ(ds.step(0).count, 5u);
    EXPECT_EQ(ds.step(1).count, 3u);
    EXPECT_EQ(ds.step(2).count, 0u);
    const ParticleStep s = ds.readStep(1, {.attributes = {"charge"}});
    ASSERT_EQ(s.count(), 3u);
    EXPECT_EQ(s.ids, (std::vector<std::int64_t>{7, 9, 8}));
    EXPECT_DOUBLE_EQ(s.position(1).x, 12.0);  // raw row 2
    EXPECT_DOUBLE_EQ(s.position(2).x, 14.0);  // raw row 4
    EXPECT_EQ(s.attribute("charge")->values, (std::vector<float>{5, 7, 9}));
    EXPECT_EQ(ds.readStep(2).count(), 0u);
    EXPECT_EQ(ds.readStep(0).ids, (std::vector<std::int64_t>{4, 3, 2, 1, 0}));
}

TEST(H5md, FillValueMaskAcrossReadChunks) {
    TempDir dir;
    const std::string path = dir.file("big.h5");
    const std::size_t n = (std::size_t(1) << 20) + 300;
    std::vector<double> pos(3 * n), ids(n);
    std::vector<double> expectX;
    for (std::size_t i = 0; i < n; ++i) {
        pos[3 * i] = double(i);
        const bool hole = i % 1000 == 7 || (i > (1u << 20) - 50 && i < (1u << 20) + 50);
        ids[i] = hole ? -1.0 : double(i);
        if (!hole) expectX.push_back(double(i));
    }
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/a/position", pos, {1, n, 3}, H5T_IEEE_F32LE, {0}, {0});
        element(b, "/particles/a/id", ids, {1, n}, H5T_STD_I32LE, {0}, {}, {{}, 0, false, -1.0});
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.step(0).count, expectX.size());
    const ParticleStep s = ds.readStep(0);
    ASSERT_EQ(s.count(), expectX.size());
    for (std::size_t k = 0; k < s.count(); k += 997) {
        EXPECT_NEAR(s.position(k).x, expectX[k], 0.07) << k;
        EXPECT_EQ(s.ids[k], std::int64_t(expectX[k])) << k;
    }
    EXPECT_EQ(s.ids.back(), std::int64_t(n - 1));
}

TEST(H5md, TwoDimensionalPositionsHaveZAtZero) {
    TempDir dir;
    const std::string path = dir.file("2d.h5");
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/a/position", {1, 2, 3, 4}, {1, 2, 2}, H5T_IEEE_F64LE, {0}, {0});
    }
    const ParticleStep s = Dataset::open(path).readStep(0);
    EXPECT_DOUBLE_EQ(s.position(1).x, 3.0);
    EXPECT_DOUBLE_EQ(s.position(1).y, 4.0);
    EXPECT_DOUBLE_EQ(s.position(1).z, 0.0);
}

TEST(H5md, MalformedPositionsAreRefusedWithTheObjectNamed) {
    TempDir dir;
    const std::string other = dir.file("other.h5");
    {
        H5Builder b(other);
        b.doubles("/v", {1, 2, 3}, {1, 1, 3});
    }
    struct Case {
        const char* name;
        void (*write)(H5Builder&, const std::string&);
        const char* reason;
    };
    const Case cases[] = {
        {"rank",
         [](H5Builder& b, const std::string&) {
             b.doubles("/particles/a/position/value", {1, 2, 3}, {3});
         },
         "has rank 1"},
        {"dim",
         [](H5Builder& b, const std::string&) {
             b.doubles("/particles/a/position/value", {1, 2, 3, 4}, {1, 1, 4});
         },
         "has D = 4"},
        {"strings",
         [](H5Builder& b, const std::string&) {
             b.group("/particles/a/position");
             b.strings("/particles/a/position/value", {"a", "b"});
         },
         "holds strings"},
        {"group", [](H5Builder& b, const std::string&) { b.group("/particles/a/position/value"); },
         "is a group where a dataset was expected"},
        {"empty", [](H5Builder& b, const std::string&) { b.group("/particles/a/position"); },
         "has no value dataset"},
        {"external",
         [](H5Builder& b, const std::string& o) {
             b.group("/particles/a/position");
             b.externalLink("/particles/a/position/value", o, "/v");
         },
         "external link"},
        {"nogroup", [](H5Builder& b, const std::string&) { b.group("/particles/a/velocity"); },
         "no particle group with a position element"},
    };
    for (const Case& c : cases) {
        const std::string path = dir.file(std::string(c.name) + ".h5");
        {
            H5Builder b(path);
            header(b);
            c.write(b, other);
        }
        try {
            Dataset::open(path).readStep(0);
            ADD_FAILURE() << c.name << " was accepted";
        } catch (const IngestError& e) {
            EXPECT_EQ(e.file(), path);
            EXPECT_NE(std::string(e.what()).find(c.reason), std::string::npos) << e.what();
        }
    }
}

TEST(H5md, MalformedOptionalElementsAreSkippedWithAWarning) {
    TempDir dir;
    const std::string path = dir.file("skip.h5");
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/a/position", frames(1, 3), {1, 3, 3}, H5T_IEEE_F64LE, {0}, {0});
        b.group("/particles/a/id");  // empty, as VMD writes it
        element(b, "/particles/a/force", {1, 2}, {1, 2}, H5T_IEEE_F32LE, {0}, {});  // wrong N
        b.strings("/particles/a/name", {"a", "b", "c"});
        b.group("/particles/a/box").doubles("/particles/a/box/edges", {1, 2});  // 2 of 3 values
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.identity(), Identity::Index);
    EXPECT_TRUE(ds.attributes().empty());
    EXPECT_TRUE(contains(ds.warnings(), "/particles/a/id: has no value dataset"));
    EXPECT_TRUE(contains(ds.warnings(), "force/value: has 2 rows, position has 3"));
    EXPECT_TRUE(contains(ds.warnings(), "holds strings"));
    EXPECT_TRUE(contains(ds.warnings(), "the box is ignored"));
    EXPECT_EQ(ds.readStep(0).count(), 3u);
}

TEST(H5md, FlippedBytesNeverCrash) {
    TempDir dir;
    const std::string path = dir.file("good.h5");
    {
        H5Builder b(path);
        header(b);
        element(b, "/particles/a/position", frames(3, 40), {3, 40, 3}, H5T_IEEE_F32LE, {0, 1, 2},
                {0, 1, 2}, {{1, 40, 3}, 4, true, {}});
        element(b, "/particles/a/image", std::vector<double>(360, 1), {3, 40, 3}, H5T_STD_I32LE,
                {0, 1, 2}, {});
        std::vector<double> ids(120);
        for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = i % 7 == 0 ? -1.0 : double(i);
        element(b, "/particles/a/id", ids, {3, 40}, H5T_STD_I64LE, {0, 1, 2}, {},
                {{}, 0, false, -1.0});
        b.group("/particles/a/box").doubles("/particles/a/box/edges", {10, 10, 10});
    }
    EXPECT_GT(plume::test::flippedCopiesRefused(path, 90, 12), 0);
}
