// SPDX-License-Identifier: MIT
// plume bake end to end: a demo sequence baked into a cache, read back as OpenVDB files, and
// the errors a user can run into.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>

#include "CliRun.h"

using plume::test::countFiles;
using plume::test::runPlume;
using plume::test::scratch;

namespace {

// A small karman demo shared by the tests (written once).
const std::string& demoFile() {
    static const std::string path = [] {
        const auto dir = scratch() / "bake-demo";
        const auto r =
            runPlume("demo karman --particles 3000 --steps 4 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

}  // namespace

TEST(BakeCli, BakesEveryStepThenServesThemFromTheCache) {
    const auto cache = scratch() / "bake-cache-1";
    auto r = runPlume("bake " + demoFile() + " --backend tbb --stats --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked 4 steps, 0 from the cache, 0 failed"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("from file"), std::string::npos) << r.out;  // the demo's SeedVolume
    EXPECT_NE(r.out.find("backend  tbb"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("over all 4 steps"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("density (u16 bricks)"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 4u);  // the compact playback form, by default
    EXPECT_EQ(countFiles(cache, ".vdb"), 0u);             // the exchange form only when asked for

    r = runPlume("bake " + demoFile() + " --steps 1:2 --gradient --cache " + cache.string());
    EXPECT_EQ(r.rc, 2) << "a baked gradient needs the vdb form";
    EXPECT_NE(r.err.find("--volume-format vdb"), std::string::npos) << r.err;

    r = runPlume("bake " + demoFile() +
                 " --backend tbb --steps 1:2 --gradient --volume-format vdb --cache " +
                 cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("baked 2 steps, 0 from the cache"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".gradient.vdb"), 2u);
    EXPECT_EQ(countFiles(cache, ".density.vdb"), 2u);

    r = runPlume("bake " + demoFile() + " --steps 1:2 --gradient --volume-format vdb --cache " +
                 cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("baked 0 steps, 2 from the cache"), std::string::npos) << r.out;
}

TEST(BakeCli, KnobsReachThePlan) {
    const auto cache = scratch() / "bake-cache-2";
    const auto r = runPlume("bake " + demoFile() +
                            " --steps 0 --k 6 --voxel r/2 --seed-volume box:0,0,0,1,1,1 --cache " +
                            cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("k = 6"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("(r/2)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("V = 1 from user (box:0,0,0,1,1,1)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("baked 1 steps"), std::string::npos) << r.out;
}

TEST(BakeCli, BadArgumentsAreClearErrors) {
    const auto cache = (scratch() / "bake-cache-3").string();
    struct Case {
        std::string args, says;
        int rc;  // 1: a value that does not fit; 2: a malformed command line (docs/CLI.md)
    };
    for (const Case& c : std::vector<Case>{
             {"--steps 9", "outside the sequence", 1},
             {"--steps 2:1", "outside the sequence", 1},
             {"--steps x", "expected i, a:b", 2},
             {"--backend cuda", "unknown backend 'cuda'", 2},
             {"--seed-volume sphere:1,2", "a sphere needs 4 numbers", 2},
             {"--voxel r/0", "N must be positive", 1},
             {"--voxel -1", "--voxel -1", 1},
             {"--k 0", "--k must be positive", 1},
         }) {
        SCOPED_TRACE(c.args);
        const auto r = runPlume("bake " + demoFile() + " " + c.args + " --cache " + cache);
        EXPECT_EQ(r.rc, c.rc);
        EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    }
    const auto r = runPlume("bake " + (scratch() / "nope.h5part").string() + " --cache " + cache);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("nope.h5part"), std::string::npos) << r.err;
    EXPECT_EQ(countFiles(cache, ".vdb") + countFiles(cache, ".bin"), 0u);
}

TEST(BakeCli, BakesTheLammpsRunWithoutASeedVolume) {
    const auto cache = scratch() / "bake-cache-4";
    const auto r = runPlume("bake " + plume::test::data("sim/droplets.h5md") +
                            " --steps 0:1 --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("first step's extent"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("24%"), std::string::npos)
        << r.err;  // a plan warning: stderr, as in every command
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 2u);
}

// Issue 18 item 1: --demo on every command that reads a sequence (bake and play, as render and
// view); the demo is written into the cache folder on first use.
TEST(BakeCli, TakesADemoInsteadOfAFile) {
    const std::string cache = (scratch() / "bake-demo-cache").string();
    const auto r =
        runPlume("bake --demo karman --steps 0:1 --backend tbb --quiet --cache " + cache);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("writing the karman demo"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("baked 2 steps"), std::string::npos) << r.out;
    const auto p = runPlume("play --headless --demo karman --steps 0:1 --cache " + cache);
    ASSERT_EQ(p.rc, 0) << p.out << p.err;
    EXPECT_NE(p.out.find("played 2 steps"), std::string::npos) << p.out;
    EXPECT_EQ(p.out.find("writing the karman demo"), std::string::npos) << p.out;  // written once
    // plume info too: the same file; its JSON on stdout stays JSON.
    const auto i = runPlume("info --demo karman --json --cache " + cache);
    ASSERT_EQ(i.rc, 0) << i.out << i.err;
    const auto doc = nlohmann::json::parse(i.out);
    ASSERT_EQ(doc.size(), 1u);
    EXPECT_NE(doc[0]["file"].get<std::string>().find("demo-files/karman.h5part"), std::string::npos)
        << i.out;
    EXPECT_EQ(doc[0]["layout"], "H5Part") << i.out;
    EXPECT_EQ(runPlume("info --demo karman " + demoFile() + " --cache " + cache).rc,
              2);  // not both
    const auto fresh =
        runPlume("info --demo jet --json --cache " + (scratch() / "info-demo-fresh").string());
    EXPECT_NE(fresh.err.find("writing the jet demo"), std::string::npos)
        << fresh.err;  // the note: stderr
    EXPECT_NO_THROW((void)nlohmann::json::parse(fresh.out)) << fresh.out;
}

// A demo file a killed first run left (or an older plume wrote) is written again, not served.
TEST(BakeCli, AnUnreadableDemoFileIsWrittenAgain) {
    const auto cache = scratch() / "bake-demo-stale";
    std::filesystem::create_directories(cache / "demo-files");
    { std::ofstream(cache / "demo-files" / "karman.h5part") << "half a file"; }
    const auto r =
        runPlume("bake --demo karman --steps 0:0 --backend tbb --quiet --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("rewriting (older or unreadable) the karman demo"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("baked 1 steps"), std::string::npos) << r.out;
}

TEST(BakeCli, TheSameFileNamedAnotherWayIsTheSameSource) {
    // Relative to the working folder, absolute, or through a symlinked parent: one cache key
    // (the members' paths were once hashed as given, so each spelling baked the file again).
    const auto cache = scratch() / "bake-cache-names";
    const auto link = scratch() / "bake-demo-link";
    std::filesystem::create_directory_symlink(std::filesystem::path(demoFile()).parent_path(),
                                              link);
    auto r = runPlume("bake " + std::filesystem::relative(demoFile()).string() +
                      " --quiet --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("baked 4 steps, 0 from the cache"), std::string::npos) << r.out;
    for (const std::string& name : {demoFile(), (link / "karman.h5part").string()}) {
        r = runPlume("bake " + name + " --quiet --cache " + cache.string());
        ASSERT_EQ(r.rc, 0) << r.err;
        EXPECT_NE(r.out.find("baked 0 steps, 4 from the cache"), std::string::npos) << name << "\n"
                                                                                    << r.out;
    }
}
