// SPDX-License-Identifier: MIT
// plume cache --list / --prune, and every command with a cache it cannot write (issue 12): one
// warning, the work done from memory, no entry left behind.
#include <gtest/gtest.h>

#include <fstream>

#include "CliRun.h"
#include "TestFiles.h"

using plume::test::countFiles;
using plume::test::runPlume;
using plume::test::scratch;

namespace fs = std::filesystem;

namespace {

const std::string& demoFile() {
    static const std::string path = [] {
        const auto dir = scratch() / "cache-demo";
        const auto r =
            runPlume("demo karman --particles 3000 --steps 3 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

}  // namespace

TEST(CacheCli, ListNamesSourcesStepsAndProductsThenPruneRemovesOrphans) {
    const auto cache = scratch() / "cache-list";
    // A copy of the demo: changing it makes its entries orphans.
    const fs::path copy = scratch() / "cache-list-source.h5part";
    fs::copy_file(demoFile(), copy, fs::copy_options::overwrite_existing);
    ASSERT_EQ(runPlume("bake " + copy.string() + " --gradient --volume-format vdb --cache " +
                       cache.string())
                  .rc,
              0);
    ASSERT_EQ(runPlume("bake " + demoFile() + " --steps 0 --cache " + cache.string()).rc, 0);
    auto r = runPlume("cache --list --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("2 sources"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(copy.string()), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("3 steps (3 density, 3 gradient)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 steps (1 u16 bricks)"), std::string::npos)
        << r.out;  // the default form
    EXPECT_EQ(r.out.find("orphaned"), std::string::npos) << r.out;

    r = runPlume("cache --list --json --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("\"gradient\": 3"), std::string::npos) << r.out;

    { std::ofstream(copy, std::ios::app) << "appended"; }  // the source changes
    r = runPlume("cache --list --cache " + cache.string());
    EXPECT_NE(r.out.find("orphaned: " + copy.string() + " changed since it was baked"),
              std::string::npos)
        << r.out;
    r = runPlume("cache --prune --dry-run --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("would remove " + copy.string()), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".gradient.vdb"), 3u);
    r = runPlume("cache --prune --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("removed 1 sources"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".gradient.vdb"), 0u);
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 1u) << "the demo's entry stays";

    r = runPlume("cache --prune --source " + demoFile() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 0u);
}

TEST(CacheCli, BadCacheArgumentsAreClearErrors) {  // malformed command lines: exit 2
    auto r = runPlume("cache --cache " + (scratch() / "x").string());
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("exactly one of --list and --prune"), std::string::npos) << r.err;
    r = runPlume("cache --prune --older-than soon --cache " + (scratch() / "x").string());
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--older-than 'soon'"), std::string::npos) << r.err;
    r = runPlume("cache --list --max-size 1GiB --cache " + (scratch() / "x").string());
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("belong to --prune"), std::string::npos) << r.err;
    r = runPlume("cache --prune --max-size lots --cache " + (scratch() / "x").string());
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("'lots'"), std::string::npos) << r.err;
}

TEST(CacheCli, AnUnwritableCacheIsOneWarningAndTheWorkGoesOnFromMemory) {
    const fs::path blocker = scratch() / "cache-blocker";
    { std::ofstream(blocker) << "a file where the cache folder would be"; }
    const std::string cache = (blocker / "cache").string();  // ENOTDIR, also for root
    const std::vector<char> before = plume::test::fileBytes(demoFile());

    const fs::path png = scratch() / "unwritable-cache.png";
    auto r =
        runPlume("render " + demoFile() + " --step 1 -o " + png.string() + " --cache " + cache);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_TRUE(fs::exists(png));
    EXPECT_EQ(count(r.err, "going on from memory"), 1u) << r.err;
    EXPECT_NE(r.err.find("cannot create the cache folder"), std::string::npos) << r.err;

    r = runPlume("play " + demoFile() + " --headless --fps 1000 --no-prefetch --cache " + cache);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(count(r.err + r.out, "going on from memory"), 1u) << r.out << r.err;

    r = runPlume("bake " + demoFile() + " --cache " + cache);
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_EQ(count(r.err, "going on from memory"), 1u) << r.err;
    EXPECT_NE(r.err.find("not kept"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("baked 3 steps, 0 from the cache, 0 failed"), std::string::npos) << r.out;
    EXPECT_EQ(plume::test::fileBytes(demoFile()), before) << "the source file changed";
}
