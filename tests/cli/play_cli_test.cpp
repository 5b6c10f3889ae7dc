// SPDX-License-Identifier: MIT
// plume play --headless end to end: cold then warm playback through the disk cache, the budget
// and peak RSS it reports, a damaged entry rebaked and a malformed step shown as an error while
// playback goes on, the playing orders, and the errors a user can run into. No assertion depends
// on timing: stalls are asserted only where they are certain (no prefetch) or absent (none).
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "CliRun.h"
#include "TestFiles.h"

using plume::test::runPlume;
using plume::test::scratch;

namespace {

// A small karman demo shared by the tests (written once).
const std::string& demoFile() {
    static const std::string path = [] {
        const auto dir = scratch() / "play-demo";
        const auto r =
            runPlume("demo karman --particles 3000 --steps 12 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

std::string play(const std::string& file, const std::string& cache, const std::string& more) {
    return "play " + file + " --headless --backend tbb --cache " + cache + " " + more;
}

double number(const std::string& text, const std::string& pattern) {
    std::smatch m;
    if (!std::regex_search(text, m, std::regex(pattern))) {
        ADD_FAILURE() << "no match for " << pattern << " in\n" << text;
        return -1;
    }
    return std::stod(m[1].str());
}

/// Per-step lines (--stats) whose state and source match, e.g. ("ontime|stall", "baked").
std::size_t stepLines(const std::string& out, const std::string& state, const std::string& from) {
    const std::regex line(R"(^\s*\d+\s+\d+ ()" + state + R"()\s+[0-9.]+ ()" + from + R"() .*)");
    std::istringstream in(out);
    std::size_t n = 0;
    for (std::string l; std::getline(in, l);) n += std::regex_match(l, line);
    return n;
}

}  // namespace

TEST(PlayCli, PlaysColdThroughTheBakeThenWarmFromTheDiskCache) {
    const auto cache = (scratch() / "play-cache-1").string();
    auto r = runPlume(play(demoFile(), cache, "--fps 60 --stats"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("played 12 steps"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("0 loaded from disk"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("12 baked"), std::string::npos) << r.out;
    EXPECT_EQ(stepLines(r.out, "ontime|stall", "baked"), 12u)
        << r.out;  // a line per step, each baked
    EXPECT_NE(r.out.find("p50"), std::string::npos);
    EXPECT_NE(r.out.find("peak RSS"), std::string::npos);
    EXPECT_NE(r.out.find("steps baked so far"), std::string::npos) << r.out;  // the reference

    r = runPlume(play(demoFile(), cache, "--fps 60"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("12 loaded from disk"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("0 baked"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("(all steps; frozen while playing)"), std::string::npos) << r.out;
}

TEST(PlayCli, WithoutPrefetchEveryStepStalls) {
    const auto cache = (scratch() / "play-cache-2").string();
    ASSERT_EQ(runPlume("bake " + demoFile() + " --backend tbb --quiet --cache " + cache).rc, 0);
    const auto r = runPlume(play(demoFile(), cache, "--no-prefetch --stats"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("prefetch off"), std::string::npos);
    EXPECT_NE(r.out.find("stalls   12 of 12"), std::string::npos)
        << r.out;  // asked for only when due
    EXPECT_EQ(stepLines(r.out, "stall", "disk"), 12u) << r.out;
    EXPECT_NE(r.out.find("0 hits, 12 misses"), std::string::npos) << r.out;
}

TEST(PlayCli, TheBudgetHoldsAndPeakRssIsReported) {
    const auto cache = (scratch() / "play-cache-3").string();
    // Half a MiB: about half of the 12 compact steps (70 KiB each), so the loop evicts. Baked
    // first: a bake under this budget would need more scratch than it allows.
    ASSERT_EQ(runPlume("bake " + demoFile() + " --backend tbb --quiet --cache " + cache).rc, 0);
    const auto r = runPlume(play(demoFile(), cache, "--memory 512KiB --loop --gpu-memory 256MiB"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("played 24 steps"), std::string::npos) << r.out;  // twice round the loop
    const double peak = number(r.out, R"(cache    peak ([0-9.]+) MiB of 0\.5 MiB)");
    EXPECT_LE(peak, 0.5);
    EXPECT_GT(number(r.out, R"(([0-9]+) evictions)"), 0);
    EXPECT_LT(number(r.out, R"(peak RSS ([0-9.]+) MiB)"), 1024.0);  // generous: a runaway cache
    EXPECT_NE(r.out.find("gpu      budget 256.0 MiB"), std::string::npos) << r.out;
}

TEST(PlayCli, ABudgetSmallerThanOneStepIsAClearError) {
    const auto cache = (scratch() / "play-cache-4").string();
    const auto r = runPlume(play(demoFile(), cache, "--memory 4KiB"));
    EXPECT_EQ(r.rc, 1);
    // The bake is bounded by the budget too: its first slab does not fit (TiledBake.h).
    EXPECT_NE(r.err.find("a slab may take of the bound: raise --memory"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("raise --memory"), std::string::npos) << r.err;
}

TEST(PlayCli, ADamagedCacheEntryIsRebakedDuringPlayback) {
    const auto cache = scratch() / "play-cache-5";
    ASSERT_EQ(
        runPlume("bake " + demoFile() + " --backend tbb --quiet --cache " + cache.string()).rc, 0);
    std::filesystem::path victim;
    for (const auto& e : std::filesystem::recursive_directory_iterator(cache))
        if (e.path().filename() == "step000005.bricks-u16.bin") victim = e.path();
    ASSERT_FALSE(victim.empty());
    std::filesystem::resize_file(victim, std::filesystem::file_size(victim) / 2);
    const auto r = runPlume(play(demoFile(), cache.string(), "--stats"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.err.find("step000005.bricks-u16.bin: unusable cache entry, rebaking"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("11 loaded from disk"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 baked"), std::string::npos) << r.out;
    EXPECT_EQ(stepLines(r.out, "ontime|stall", "baked"), 1u) << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n\s+5\s+5 \w+\s+[0-9.]+ baked )")))
        << r.out;
}

TEST(PlayCli, AMalformedStepIsAnErrorForThatStepAndPlaybackGoesOn) {
    plume::test::TempDir dir;
    const std::string path = dir.file("bad.h5part");
    {
        plume::test::H5Builder b(path);
        b.attribute("/", "SeedVolume", 1.0);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int s = 0; s < 5; ++s) {
            if (s == 2) {
                b.group("/Step#2");
                b.floats("/Step#2/x", {0.1f, 0.2f, 0.3f})
                    .floats("/Step#2/y", {0.1f})
                    .floats("/Step#2/z", {0.5f});
                continue;
            }
            std::vector<double> xyz(3 * 400);
            for (double& v : xyz) v = u(rng);
            plume::test::addH5PartStep(b, "/Step#" + std::to_string(s), xyz, 0.1 * s);
        }
    }
    const auto r = runPlume(play(path, dir.file("cache"), "--stats"));
    EXPECT_EQ(r.rc, 1) << r.out << r.err;  // like plume bake: a step failed
    EXPECT_NE(r.err.find("plume play: step 2:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("mismatched lengths"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("played 5 steps"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("errors   1 steps could not be shown"), std::string::npos) << r.out;
    EXPECT_EQ(stepLines(r.out, "error", "-"), 1u) << r.out;
    EXPECT_EQ(stepLines(r.out, "ontime|stall", "baked"), 4u) << r.out;
}

TEST(PlayCli, PlayingOrdersAndPreload) {
    const auto cache = (scratch() / "play-cache-6").string();
    auto r = runPlume(play(demoFile(), cache, "--backward --steps 2:9 --stats"));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("playing 2..9 backward, 8 frames"), std::string::npos) << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n\s+0\s+9 )")))
        << r.out;  // the first frame
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n\s+7\s+2 )"))) << r.out;  // the last

    r = runPlume(play(demoFile(), cache, "--pingpong --steps 0:3 --stats"));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("ping-pong, 7 frames"), std::string::npos) << r.out;  // 0 1 2 3 2 1 0
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n\s+4\s+2 )"))) << r.out;

    r = runPlume(play(demoFile(), cache, "--loop --frames 6 --steps 10:11"));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("played 6 steps"), std::string::npos) << r.out;

    r = runPlume(play(demoFile(), cache, "--preload --memory 64MiB"));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("preloaded 12 steps"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("stalls   0 of 12"), std::string::npos)
        << r.out;  // nothing left to wait for
    EXPECT_NE(r.out.find("12 hits, 0 misses, 0 evictions"), std::string::npos) << r.out;

    r = runPlume(play(demoFile(), cache, "--preload --memory 256KiB"));
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("the budget holds only"), std::string::npos) << r.err;
}

TEST(PlayCli, BadArgumentsAreClearErrors) {
    const auto cache = (scratch() / "play-cache-7").string();
    struct Case {
        std::string args, says;
    };
    for (const Case& c : std::vector<Case>{
             {"--fps 0", "--fps must be positive"},
             {"--loop --pingpong", "exclude each other"},
             {"--memory lots", "lots"},
             {"--memory 0", "--memory must be more than 0 bytes"},
             {"--steps 40", "outside the sequence"},
             {"--io-threads 0", "--io-threads must be 1..64"},
         }) {
        const auto r = runPlume(play(demoFile(), cache, c.args));
        EXPECT_NE(r.rc, 0) << c.args;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    }
    auto r = runPlume("play " + demoFile() + " --headless --backend cuda --cache " + cache);
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.err.find("unknown backend 'cuda'"), std::string::npos) << r.err;
    r = runPlume("play " + demoFile() + " --cache " + cache);
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("needs --headless"), std::string::npos) << r.err;
}
