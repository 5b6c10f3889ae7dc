// SPDX-License-Identifier: MIT
// One exit-code rule for every command (docs/CLI.md, "Exit status"): 0 ok; 1 a problem in the
// data or a value that does not fit it; 2 a malformed command line; 70 only for a bug. Each
// case also checks that the message names the flag, file or object and the cause. Then the
// hard scales: coincident particles, a denormal extent, a huge offset with a tiny extent, a
// radius below one voxel, a runaway particle.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "CliRun.h"
#include "plume/ingest/H5PartWriter.h"

using namespace plume::test;

namespace {

struct Case {
    std::string args;
    int rc;
    std::vector<std::string> says;  ///< every one must appear in stderr (or stdout)
};

void expectAll(const std::vector<Case>& cases) {
    for (const Case& c : cases) {
        SCOPED_TRACE(c.args);
        const Result r = runPlume(c.args);
        EXPECT_EQ(r.rc, c.rc) << r.out << r.err;
        for (const std::string& s : c.says)
            EXPECT_TRUE(r.err.find(s) != std::string::npos || r.out.find(s) != std::string::npos)
                << "missing '" << s << "' in:\n"
                << r.err << r.out;
        EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    }
}

// An H5Part file of one step with these positions (and SeedVolume when given).
std::string cloud(const std::string& name, const std::vector<double>& xyz,
                  std::optional<double> seedVolume) {
    const std::string path = (scratch() / name).string();
    plume::ingest::H5PartWriter w(path);
    if (seedVolume) w.setFileAttribute("SeedVolume", *seedVolume);
    w.writeStep(0, 0.0, std::span<const double>(xyz), {});
    w.commit();
    return path;
}

std::vector<double> unitCube(std::size_t n, double offset = 0, double size = 1) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> xyz(3 * n);
    for (double& v : xyz) v = offset + size * u(rng);
    return xyz;
}

const std::string& cubeFile() {
    static const std::string path = cloud("exit-cube.h5part", unitCube(500), 1.0);
    return path;
}

std::string cache(const std::string& name) {
    return " --cache " + (scratch() / name).string();
}

}  // namespace

TEST(ExitCodes, HelpAndVersionAreSuccess) {
    expectAll({{"--version", 0, {}}, {"bake --help", 0, {"--max-grid"}}, {"--help", 0, {}}});
}

TEST(ExitCodes, MalformedCommandLinesAreTwoInEveryCommand) {
    const std::string f = cubeFile();
    std::vector<Case> cases = {
        {"", 2, {"subcommand"}},
        {"frobnicate", 2, {"frobnicate"}},
        {"info", 2, {"FILE"}},
        {"bake", 2, {"FILE or --demo"}},
        {"bake " + f + " --demo karman", 2, {"not both"}},
        {"play --headless", 2, {"FILE or --demo"}},
        {"render -o x.png", 2, {"FILE or --demo"}},
        {"view", 2, {"FILE or --demo"}},
        {"info " + f + " --limit abc --query x", 2, {"--limit", "abc"}},
        {"info " + f + " --query 'speed >'", 2, {"--query", "at column 8"}},
        {"info " + f + " --steps 1", 2, {"go with --query"}},
        {"info " + f + " --max-read lots", 2, {"--max-read", "lots"}},
        {"info " + f + " --attribute rho",
         2,
         {"--ids, --time and --attribute belong to the plain layout"}},
        {"demo nosuch --out " + (scratch() / "exit-demo").string(),
         2,
         {"unknown demo 'nosuch'", "karman"}},
        {"demo karman --particles many", 2, {"--particles", "many"}},
        {"bake " + f + " --k", 2, {"--k"}},
        {"bake " + f + " --k abc", 2, {"--k", "abc"}},
        {"bake " + f + " --steps x", 2, {"--steps 'x'", "expected i, a:b"}},
        {"bake " + f + " --backend cuda", 2, {"unknown backend 'cuda'"}},
        {"bake " + f + " --voxel r/x", 2, {"--voxel 'r/x'"}},
        {"bake " + f + " --seed-volume sphere:1,2",
         2,
         {"--seed-volume", "a sphere needs 4 numbers"}},
        {"bake " + f + " --max-grid big", 2, {"--max-grid 'big'"}},
        {"render " + f + " --size 100 -o x.png", 2, {"--size '100'", "WxH"}},
        {"render " + f + " --shading toon -o x.png", 2, {"unknown shading 'toon'"}},
        {"render " + f + " --colour-map jet -o x.png", 2, {"unknown colour map 'jet'"}},
        {"render " + f + " --emphasis 1,2 -o x.png", 2, {"--emphasis '1,2'"}},
        {"render " + f + " --step 0 --steps 0:1 -o x.png",
         2,
         {"--step and --steps exclude each other"}},
        {"render " + f + " --query 'nan(' -o x.png", 2, {"--query", "at column 5"}},
        {"view " + f + " --memory lots", 2, {"--memory 'lots'"}},
        {"view " + f + " --query 'x <'", 2, {"--query"}},
        {"play " + f, 2, {"needs --headless"}},
        {"play " + f + " --headless --fps abc", 2, {"--fps", "abc"}},
        {"play " + f + " --headless --loop --pingpong", 2, {"exclude each other"}},
        {"play " + f + " --headless --memory 12 parsecs", 2, {"parsecs"}},
    };
    for (const std::string cmd : {"info", "demo", "bake", "render", "view", "play"})
        cases.push_back({cmd + " " + f + " --no-such-flag", 2, {"--no-such-flag"}});
    expectAll(cases);
}

TEST(ExitCodes, BadFilesAndValuesThatDoNotFitAreOne) {
    const std::string f = cubeFile(), c = cache("exit-cache-1");
    const std::string missing = (scratch() / "missing.h5part").string();
    const std::string text = (scratch() / "exit-notes.h5");
    std::ofstream(text) << "not hdf5";
    const std::string blocked = (scratch() / "exit-notes.h5/sub").string();  // below a file
    const std::string png = " -o " + (scratch() / "exit.png").string();
    expectAll({
        {"info " + missing, 1, {missing, "no such file"}},
        {"info " + text, 1, {text, "not an HDF5 file"}},
        {"bake " + missing + c, 1, {missing}},
        {"render " + text + png + c, 1, {text, "not an HDF5 file"}},
        {"view " + missing + c, 1, {missing}},
        {"play " + missing + " --headless" + c, 1, {missing}},
        {"info " + f + " --query 'x < 0' --steps 0:9",
         1,
         {"--steps '0:9' is outside the sequence", "0..0"}},
        {"info " + f + " --query 'pressure > 1'", 1, {"no attribute 'pressure'"}},
        {"bake " + f + " --steps 3" + c, 1, {"--steps '3' is outside the sequence"}},
        {"bake " + f + " --steps 2:1" + c, 1, {"outside the sequence"}},
        {"render " + f + " --step 9" + png + c, 1, {"outside the sequence"}},
        {"play " + f + " --headless --steps 4" + c, 1, {"outside the sequence"}},
        {"play " + f + " --headless --fps 0" + c, 1, {"--fps must be positive"}},
        {"render " + f + " --scene /nonexistent.json" + png + c, 1, {"/nonexistent.json"}},
        // Paths that cannot be made: named, with the cause, never an internal error.
        {"demo karman --particles 100 --steps 2 --quiet --out " + blocked, 1, {blocked}},
        {"bake " + f + " --cache " + blocked, 1, {blocked}},
    });
}

TEST(ExitCodes, DegenerateScalesAreOneAndNameTheValueAndTheFlag) {
    const std::string f = cubeFile(), c = cache("exit-cache-2");
    std::vector<double> denormal = unitCube(300, 0.0, 1e-310);
    const std::string tiny = cloud("exit-denormal.h5part", denormal, std::nullopt);
    const std::string seedDenormal = cloud("exit-seed-denormal.h5part", unitCube(300), 1e-310);
    const std::string png = " -o " + (scratch() / "exit-scale.png").string();
    expectAll({
        {"bake " + f + " --voxel 1e-9" + c, 1, {"voxels of h = 1e-09", "coarsen --voxel"}},
        {"bake " + f + " --voxel 0" + c, 1, {"--voxel 0", "not positive"}},
        {"bake " + f + " --voxel 1e-320" + c, 1, {"--voxel 9.99989e-321", "denormal"}},
        {"bake " + f + " --voxel nan" + c, 1, {"--voxel nan", "not finite"}},
        {"bake " + f + " --k 1e-30" + c, 1, {"radius rule gives r = ", "raise --k"}},
        {"bake " + f + " --k 0" + c, 1, {"--k 0", "positive"}},
        {"bake " + f + " --radius 1e-30" + c, 1, {"--radius", "h = r/4 = 2.5e-31"}},
        {"bake " + f + " --radius 1e-31" + c, 1, {"--radius 1e-31", "below 1e-30"}},
        {"bake " + f + " --radius -1" + c, 1, {"--radius -1", "not positive"}},
        {"bake " + f + " --seed-volume 1e-300" + c,
         1,
         {"user (1e-300)", "raise --k, or give --radius"}},
        {"bake " + f + " --seed-volume 0" + c, 1, {"--seed-volume '0'", "positive"}},
        {"bake " + tiny + c, 1, {tiny, "extent", "no usable volume", "--seed-volume or --radius"}},
        {"bake " + seedDenormal + c, 1, {seedDenormal, "SeedVolume", "denormal"}},
        {"render " + f + " --voxel 1e-9" + png + c, 1, {"coarsen --voxel"}},
        {"play " + f + " --headless --radius 1e-31" + c, 1, {"--radius 1e-31"}},
        {"view " + f + " --k 1e-30" + c, 1, {"raise --k"}},
        // Memory, estimated before anything is allocated: the figure and the flag to change.
        {"bake " + f + " --voxel r/128 --max-grid 64MiB" + c,
         1,
         {"the first step's grid would need up to", "blocks of 8^3 voxels",
          "more than the limit of 64.00 MiB", "raise --max-grid"}},
        {"play " + f + " --headless --memory 4KiB" + c, 1, {"raise --memory"}},
    });
}

TEST(ExitCodes, CoincidentParticlesBakeExactlyOrAreRefusedWithTheFigure) {
    // 20,000 particles at one point (a small stand-in for 2e8 declared at one point): the
    // density there is exactly the count; with a small --max-grid the bake's scratch memory
    // is refused before it is allocated, naming the flag.
    std::vector<double> xyz;
    for (int i = 0; i < 20000; ++i) xyz.insert(xyz.end(), {0.0, 0.0, 0.0});
    const std::string f = cloud("exit-coincident.h5part", xyz, 1.0);
    Result r = runPlume("bake " + f + " --backend tbb" + cache("exit-cache-3"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("max rho  20000 over all 1 steps"), std::string::npos) << r.out;
    r = runPlume("bake " + f + " --backend tbb --max-grid 1MiB --force" + cache("exit-cache-3"));
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("20000 particles lie within the kernel's reach of one block"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("raise --max-grid"), std::string::npos) << r.err;
    // Without a seeding volume a single point has no extent to derive r from.
    const std::string bare = cloud("exit-coincident-bare.h5part", xyz, std::nullopt);
    r = runPlume("bake " + bare + cache("exit-cache-3"));
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("has no usable volume"), std::string::npos) << r.err;
    r = runPlume("bake " + bare + " --radius 0.1 --backend tbb" + cache("exit-cache-3"));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("max rho  20000"), std::string::npos) << r.out;
}

TEST(ExitCodes, HugeOffsetWithATinyExtentBakesAndReloads) {
    // 1,000 particles in a box 1e-6 wide at 1e8 (micrometre voxels: below what OpenVDB's
    // transform takes, so the grid is stored scaled) bake, and load back from the cache.
    const std::string f = cloud("exit-tiny.h5part", unitCube(1000, 1e8, 1e-6), 1e-18);
    const std::string c = cache("exit-cache-4");
    Result r = runPlume("bake " + f + " --backend tbb" + c);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked 1 steps, 0 from the cache, 0 failed"), std::string::npos) << r.out;
    r = runPlume("bake " + f + " --backend tbb --stats" + c);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked 0 steps, 1 from the cache, 0 failed"), std::string::npos)
        << r.out << r.err;
    EXPECT_EQ(r.err.find("rebak"), std::string::npos) << r.err;  // the entry loaded as it was
}

TEST(ExitCodes, ARadiusBelowOneVoxelWarnsAndStaysFinite) {
    const Result r =
        runPlume("bake " + cubeFile() + " --radius 0.01 --voxel 0.1 --backend tbb --stats" +
                 cache("exit-cache-5"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("undersampled"), std::string::npos)
        << r.err;  // plan warnings: stderr, one style
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
}

TEST(ExitCodes, ARunawayParticleIsNamedAndDoesNotSetTheRadius) {
    // One particle at 1e6 among 200 in the unit cube: the bounding box rule gave r = 1.27e6.
    auto xyz = unitCube(199);
    xyz.insert(xyz.end(), {1e6, 0.5, 0.5});
    const std::string f = cloud("exit-runaway.h5part", xyz, std::nullopt);
    Result r = runPlume("info " + f);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("(1 outlier beyond)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 particle of 200 (row 199) lies outside the box"), std::string::npos)
        << r.out;
    r = runPlume("info --json " + f);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["bounds"]["extent"]["outliers"], 1);
    EXPECT_LE(d["bounds"]["extent"]["hi"][0].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(d["bounds"]["first"]["hi"][0].get<double>(), 1e6);
    r = runPlume("bake " + f + " --backend tbb" + cache("exit-cache-6"));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("from first step's extent"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("1 particle of 200 (row 199)"), std::string::npos) << r.err;
    const auto at = r.out.find("kernel   r = ");
    ASSERT_NE(at, std::string::npos);
    const double radius = std::stod(r.out.substr(at + 13));
    EXPECT_GT(radius, 1.0);  // 12 r0 for 200 particles in the unit cube: 1.27 (was 1.27e6)
    EXPECT_LT(radius, 1.3);
}

// Issue 18 item 1 / issue 14: one definition of the scene flags, so `plume view` takes every
// scene flag `plume render` takes (it had none of the volume's).
TEST(SceneFlags, ViewTakesEverySceneFlagRenderTakes) {
    const Result render = runPlume("render --help"), view = runPlume("view --help");
    ASSERT_EQ(render.rc, 0) << render.err;
    ASSERT_EQ(view.rc, 0) << view.err;
    for (const char* flag : {"--colour-map",
                             "--shading",
                             "--emphasis",
                             "--silhouettes",
                             "--no-silhouettes",
                             "--ray-step",
                             "--no-skip",
                             "--skip-opacity",
                             "--no-preintegration",
                             "--jitter",
                             "--no-jitter",
                             "--silhouette-refine",
                             "--arrows",
                             "--ambient-occlusion",
                             "--density-reference",
                             "--mode",
                             "--colour-by",
                             "--sphere-radius",
                             "--depth-silhouettes",
                             "--view",
                             "--zoom"}) {
        EXPECT_NE(render.out.find(flag), std::string::npos) << "render lacks " << flag;
        EXPECT_NE(view.out.find(flag), std::string::npos) << "view lacks " << flag;
    }
    // A bad value is refused the same way by both, before any file is opened.
    const Result r = runPlume("render /nonexistent/x.h5part --shading glossy -o /tmp/x.png");
    const Result v = runPlume("view /nonexistent/x.h5part --shading glossy");
    EXPECT_EQ(r.rc, v.rc);
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(v.err.find("glossy"), std::string::npos) << v.err;
}
