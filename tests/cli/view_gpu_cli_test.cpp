// SPDX-License-Identifier: MIT
// `plume view --gpu-memory` (issue 15 item 3) under Xvfb: the line the viewer prints on leaving
// after --frames counts the resident volumes within the budget and the uploads (a loop over steps
// that fit uploads each step once); a budget smaller than one step says so once on stderr and
// still shows the step; a malformed budget is a usage error naming the flag.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <string>

#include "CliRun.h"

using plume::test::coverage;
using plume::test::runPlume;
using plume::test::scratch;

namespace {

const std::string& demo() {
    static const std::string path = [] {
        const auto dir = scratch() / "gpu-demo";
        const auto r =
            runPlume("demo karman --particles 4000 --steps 3 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

/// `plume view` under Xvfb with `flags`; stdout and stderr apart.
plume::test::Result view(const std::string& flags) {
    const auto out = scratch() / "view-gpu.out", err = scratch() / "view-gpu.err";
    const std::string cmd = "xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(PLUME_BINARY) +
                            " view " + demo() + " " + flags + " >" + out.string() + " 2>" +
                            err.string();
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, plume::test::slurp(out),
            plume::test::slurp(err)};
}

struct GpuLine {
    std::size_t steps = 0, uploads = 0, shownResident = 0;
    double residentMiB = 0;
    std::string budget;  ///< as printed: "64.00 MiB"
};

/// "viewer: GPU: N steps resident, X MiB of Y MiB, uploads U (mean M ms), S shown without
/// upload, ..."
bool parseGpuLine(const std::string& out, GpuLine& g) {
    const std::regex re(
        R"(viewer: GPU: (\d+) steps? resident, ([0-9.]+) MiB of ([^,]+), uploads (\d+) \(mean [0-9.]+ ms\), (\d+) shown without upload)");
    std::smatch m;
    if (!std::regex_search(out, m, re)) return false;
    g.steps = std::stoul(m[1]), g.residentMiB = std::stod(m[2]), g.budget = m[3];
    g.uploads = std::stoul(m[4]), g.shownResident = std::stoul(m[5]);
    return true;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
}

}  // namespace

TEST(ViewGpuMemory, ALoopOverStepsThatFitUploadsEachOnceWithinTheBudget) {
    const auto cache = scratch() / "gpu-cache-1";
    // Baked first, so that both steps are on disk when the loop starts.
    const auto bake = runPlume("bake " + demo() + " --steps 0:1 --cache " + cache.string());
    ASSERT_EQ(bake.rc, 0) << bake.err;
    const auto r = view(
        "--steps 0:1 --play --fps 30 --frames 90 --no-preview --gpu-memory 64MiB "
        "--cache " +
        cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    GpuLine g;
    ASSERT_TRUE(parseGpuLine(r.out, g)) << r.out;
    EXPECT_EQ(g.budget, "64.00 MiB");
    EXPECT_LE(g.residentMiB, 64.0);
    EXPECT_GE(g.steps, 1u);
    EXPECT_LE(g.steps, 2u);
    EXPECT_LE(g.uploads, 2u) << "a step that fits was uploaded again";
    EXPECT_GE(g.shownResident, 1u) << "90 frames at 30 steps/s loop over two steps";
    EXPECT_EQ(r.err.find("--gpu-memory"), std::string::npos) << r.err;
}

TEST(ViewGpuMemory, ABudgetSmallerThanAStepSaysSoOnceAndStillShowsIt) {
    const auto png = scratch() / "gpu-small.png";
    const auto r = view(
        "--steps 0:1 --play --fps 30 --frames 40 --no-preview --gpu-memory 1KiB "
        "--screenshot " +
        png.string() + " --cache " + (scratch() / "gpu-cache-2").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(occurrences(r.err, "more than --gpu-memory"), 1u) << r.err;
    EXPECT_TRUE(std::regex_search(r.err, std::regex(R"(needs [0-9.]+ [KMG]iB on the GPU)")))
        << r.err;
    GpuLine g;
    ASSERT_TRUE(parseGpuLine(r.out, g)) << r.out;
    EXPECT_EQ(g.steps, 1u);
    EXPECT_EQ(g.budget, "1.00 KiB");
    EXPECT_GT(coverage(png), 0.01) << "the step is still shown";
}

TEST(ViewGpuMemory, AMalformedBudgetIsAUsageErrorNamingTheFlag) {
    const auto r = runPlume("view " + demo() + " --gpu-memory lots");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--gpu-memory"), std::string::npos) << r.err;
    const auto help = runPlume("view --help");
    EXPECT_NE(help.out.find("--gpu-memory"), std::string::npos);
    EXPECT_NE(help.out.find("512MiB"), std::string::npos) << "the default is shown";
}
