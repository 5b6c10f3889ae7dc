// SPDX-License-Identifier: MIT
// Trajectory arrows end to end: `plume render --arrows` (and the scene key) draws them and keeps
// their entry beside the .vdb files; without them nothing arrow-related is written; in spheres
// mode too; bad scene values are errors naming the key.
#include <gtest/gtest.h>

#include <fstream>

#include "CliRun.h"
#include "TestFiles.h"
#include "plume/render/Image.h"

using plume::test::runPlume;
using plume::test::scratch;

namespace {

const std::string& arrowsDemo() {
    static const std::string path = [] {
        const auto dir = scratch() / "arrows-demo";
        const auto r =
            runPlume("demo karman --particles 6000 --steps 4 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

std::size_t arrowEntries(const std::filesystem::path& root) {
    std::size_t n = 0;
    if (std::filesystem::exists(root))
        for (const auto& e : std::filesystem::recursive_directory_iterator(root))
            n += e.path().filename().string().find(".arrows-") != std::string::npos;
    return n;
}

std::size_t pixelsDiffering(const std::filesystem::path& a, const std::filesystem::path& b) {
    const auto x = plume::render::readPng(a), y = plume::render::readPng(b);
    std::size_t n = 0;
    for (std::size_t i = 0; i + 3 < x.rgba.size() && i < y.rgba.size(); i += 4)
        n += std::abs(int(x.rgba[i]) - int(y.rgba[i])) +
                 std::abs(int(x.rgba[i + 1]) - int(y.rgba[i + 1])) >
             30;
    return n;
}

}  // namespace

TEST(ArrowsCli, DrawnOnlyWhenAskedAndCachedBesideTheGrids) {
    const auto cache = scratch() / "arrows-cache";
    const auto plain = scratch() / "no-arrows.png", with = scratch() / "arrows.png";
    const std::string common =
        " --step 3 --size 200x150 --elevation 60 --azimuth -90 --cache " + cache.string();
    auto r = runPlume("render " + arrowsDemo() + common + " -o " + plain.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(r.out.find(": arrows "), std::string::npos) << r.out;
    EXPECT_EQ(arrowEntries(cache), 0u);

    r = runPlume("render " + arrowsDemo() + common + " --arrows -o " + with.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find(": arrows "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("6000 pathlines"), std::string::npos) << r.out;
    EXPECT_EQ(arrowEntries(cache), 1u);
    EXPECT_GT(pixelsDiffering(plain, with), 100u);  // the arrows are in the picture

    // Other thresholds from a scene file: another entry; the first is kept.
    const auto scene = scratch() / "arrows-scene.json";
    std::ofstream(scene)
        << R"({"arrows": {"enabled": true, "threshold": 0.5, "minClusterSize": 2, "window": 2}})";
    r = runPlume("render " + arrowsDemo() + common + " --scene " + scene.string() + " -o " +
                 with.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("window 2 of 2, threshold 0.5"), std::string::npos) << r.out;
    EXPECT_EQ(arrowEntries(cache), 2u);
}

TEST(ArrowsCli, AlsoInSpheresMode) {
    const auto cache = scratch() / "arrows-cache-spheres";
    const auto png = scratch() / "arrows-spheres.png";
    const auto r =
        runPlume("render " + arrowsDemo() + " --step 3 --size 160x120 --mode spheres --arrows -o " +
                 png.string() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find(": arrows "), std::string::npos) << r.out;
    EXPECT_EQ(arrowEntries(cache), 1u);
}

TEST(ArrowsCli, BadSceneValuesNameTheKey) {
    const auto scene = scratch() / "bad-arrows.json";
    for (const char* bad :
         {R"({"arrows": {"window": 1}})", R"({"arrows": {"threshold": -1}})",
          R"({"arrows": {"minClusterSize": 2.5}})", R"({"arrows": {"size": 3}})"}) {
        std::ofstream(scene) << bad;
        const auto r = runPlume("render " + arrowsDemo() + " --scene " + scene.string() + " -o " +
                                (scratch() / "x.png").string());
        EXPECT_NE(r.rc, 0) << bad;
        EXPECT_NE(r.err.find("'arrows."), std::string::npos) << bad << ": " << r.err;
    }
}

TEST(ArrowsCli, ABadStepInTheWindowIsAWarningAndThePictureIsStillWritten) {
    // Steps 0 and 2 are fine; step 1 has no z: the arrows of step 2 cannot be made.
    const std::string file = (scratch() / "arrows-bad-window.h5part").string();
    {
        plume::test::H5Builder b(file);
        std::vector<double> xyz;
        for (int i = 0; i < 300; ++i)
            xyz.insert(xyz.end(), {0.01 * (i % 10), 0.01 * (i / 10 % 10), 0.01 * (i / 100)});
        plume::test::addH5PartStep(b, "/Step#0", xyz, 0.0);
        b.group("/Step#1")
            .doubles("/Step#1/x", std::vector<double>(300, 0.0))
            .doubles("/Step#1/y", std::vector<double>(300, 0.0));
        b.attribute("/Step#1", "TimeValue", 1.0);
        plume::test::addH5PartStep(b, "/Step#2", xyz, 2.0);
        b.close();
    }
    const auto png = scratch() / "arrows-bad-window.png";
    std::filesystem::remove(png);
    const auto r = runPlume("render " + file + " --step 2 --arrows --radius 0.05 --size 96x64 -o " +
                            png.string() + " --cache " + (scratch() / "arrows-cache-bad").string());
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("step 2: no trajectory arrows"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("step 1"), std::string::npos)
        << r.err;  // the IngestError names the bad step
    EXPECT_TRUE(std::filesystem::exists(png));
}
